"""Discrete Kalman filter on the observer interface.

For x(k+1) = A x(k) + B u(k) + B_d w(k), y(k) = C x(k) + v(k), E[w wᵀ] = Λw, E[v vᵀ] = Λv
(book eqs 3.11-3.20, predict/update form, Joseph covariance update):

    correct:  K = Ψ⁻ Cᵀ (C Ψ⁻ Cᵀ + Λv)⁻¹,  x̂ = x̂⁻ + K (y - C x̂⁻),  Ψ = (I - KC) Ψ⁻ (I - KC)ᵀ + K Λv Kᵀ
    predict:  x̂⁻ = A x̂ + B u,  Ψ⁻ = A Ψ Aᵀ + B_d Λw B_dᵀ

The estimate may carry leading batch axes (independent episodes sharing one covariance, as their
gains are the same). The initial estimate is x̂(0|-1) = ``x_hat0`` plus, with ``init_std`` > 0, a
Gaussian draw from the run's seed.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import solve_discrete_are

from .base import Observer


class KalmanFilter(Observer):
    """One filter; ``reads`` and ``reads_u`` name its measurements and inputs."""

    def __init__(
        self,
        name: str,
        A: np.ndarray,
        B: np.ndarray,
        Bd: np.ndarray,
        C: np.ndarray,
        Lw: np.ndarray,
        Lv: np.ndarray,
        x_hat0: np.ndarray,
        Psi0: np.ndarray,
        reads: tuple[str, ...],
        reads_u: tuple[str, ...],
        init_std: float = 0.0,
    ) -> None:
        self.name, self.reads, self.reads_u = name, tuple(reads), tuple(reads_u)
        self.A, self.B, self.C = (np.atleast_2d(np.asarray(M, float)) for M in (A, B, C))
        Bd = np.asarray(Bd, float).reshape(len(self.A), -1)
        self.Qw = Bd @ np.atleast_2d(Lw) @ Bd.T
        self.Lv = np.atleast_2d(np.asarray(Lv, float))
        self.x_hat0, self.Psi0 = np.asarray(x_hat0, float), np.asarray(Psi0, float)
        self.init_std = float(init_std)
        self.initial_error = np.zeros_like(self.x_hat0)
        self.rng: np.random.Generator | None = None
        self.signal_units = {"x_hat": "pu", "trace_Psi": "pu^2"}

    def reseed(self, seed: np.random.SeedSequence) -> None:
        self.rng = np.random.default_rng(seed)

    def drawn(self) -> dict[str, list[float]]:
        """The initial estimate's drawn offset from ``x_hat0`` (ground truth of the run)."""
        return {"initial_offset": self.initial_error.tolist()}

    def reset(self, t0: float, y0: np.ndarray) -> None:
        offset: float | np.ndarray = 0.0
        if self.init_std > 0:
            if self.rng is None:
                raise ValueError(
                    f"Kalman filter '{self.name}' draws its initial estimate but "
                    f"has no generator (reseed)"
                )
            offset = self.rng.standard_normal(self.x_hat0.shape) * self.init_std
        self.initial_error = np.broadcast_to(offset, self.x_hat0.shape).copy()
        self.x_prior, self.Psi_prior = self.x_hat0 + offset, self.Psi0.copy()
        self._out: dict[str, float | np.ndarray] = {}

    def estimates(self) -> dict[str, np.ndarray]:
        return {"x_hat": self.x_prior}

    def correct(self, y: np.ndarray) -> np.ndarray:
        """x̂(k|k) from y(k) (3.14), (3.18), (3.20); stores Ψ(k|k) and the gain."""
        P, C = self.Psi_prior, self.C
        K = np.linalg.solve(C @ P @ C.T + self.Lv, C @ P).T
        G = np.eye(len(P)) - K @ C
        self.gain = K
        self.Psi = G @ P @ G.T + K @ self.Lv @ K.T
        self.x_post = self.x_prior + (np.asarray(y, float) - self.x_prior @ C.T) @ K.T
        return self.x_post

    def predict(self, u: np.ndarray) -> None:
        """x̂(k+1|k), Ψ(k+1|k) with the input held over the step (3.11), (3.13)."""
        self.x_prior = self.x_post @ self.A.T + np.asarray(u, float) @ self.B.T
        self.Psi_prior = self.A @ self.Psi @ self.A.T + self.Qw

    def update(self, t: float, y: np.ndarray, u: np.ndarray) -> None:
        x = self.correct(y)
        self._out = {"x_hat": x.copy(), "trace_Psi": float(np.trace(self.Psi))}
        self.predict(u)

    def signals(self) -> dict[str, float | np.ndarray]:
        return self._out


def steady_state_gain(
    A: np.ndarray, C: np.ndarray, Qw: np.ndarray, Lv: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The stationary gain and posterior covariance of the filter, from the discrete algebraic
    Riccati equation of the prior covariance P = A P Aᵀ - A P Cᵀ (C P Cᵀ + Λv)⁻¹ C P Aᵀ + Qw."""
    P = solve_discrete_are(A.T, C.T, Qw, Lv)
    K = P @ C.T @ np.linalg.inv(C @ P @ C.T + Lv)
    G = np.eye(len(A)) - K @ C
    return K, G @ P @ G.T + K @ Lv @ K.T
