"""Chapter 4: LPV observer with Lipschitz-type (DMVT) nonlinearities (book eqs 4.40a, c, d):

    x̂' = A(ρ) x̂ + Σ_i G_i γ_i(ϑ̂) + B u + E q_c + L(ρ) (y - C x̂)
    ϑ̂ = H x̂ + K(ρ) (y - C x̂),   L(ρ) = L0 + ρ L1,   K(ρ) = K0 + ρ K1,   A(ρ) = A0 + ρ A1

with ρ = u1 + u2 of the applied input and q_c the measured gas flow. The book's observer is
continuous; here it runs at the control period with y, q_c and u held over the period and is
integrated by RK4 in ``substeps`` steps (its fast modes, about 440 1/day with the book's gains,
need a step well below 2.8/440 day). γ is evaluated at max(ϑ̂, 0).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .base import Observer


@dataclass(frozen=True)
class LPVModel:
    """The observer's design model: A(ρ) = A0 + ρ A1, B, E (of the measured input q_c), G
    (columns G_i), the selector H of the nonlinearities' arguments ϑ, γ(ϑ), and C."""

    A0: np.ndarray
    A1: np.ndarray
    B: np.ndarray
    E: np.ndarray
    G: np.ndarray
    H: np.ndarray
    gamma: Callable[[np.ndarray], np.ndarray]
    C: np.ndarray


class LPVObserver(Observer):
    """Reads the measured outputs ``y_names`` then the measured input ``qc_name``; reads the two
    dilution rates ``u_names``. Estimates ``x_hat``."""

    name = "obs"
    signal_units = {"x_hat": "mixed (state units)", "rho": "1/day"}

    def __init__(
        self,
        model: LPVModel,
        L0: np.ndarray,
        L1: np.ndarray,
        x_hat0: np.ndarray,
        Ts: float,
        y_names: tuple[str, ...],
        qc_name: str,
        u_names: tuple[str, ...],
        K0: np.ndarray | None = None,
        K1: np.ndarray | None = None,
        substeps: int = 10,
    ) -> None:
        self.m, self.L0, self.L1 = model, np.asarray(L0, float), np.asarray(L1, float)
        p, k = model.C.shape[0], model.H.shape[0]
        self.K0 = np.zeros((k, p)) if K0 is None else np.asarray(K0, float)
        self.K1 = np.zeros((k, p)) if K1 is None else np.asarray(K1, float)
        self.x_hat0, self.h, self.n = np.asarray(x_hat0, float), Ts / substeps, substeps
        self.reads, self.reads_u = tuple(y_names) + (qc_name,), tuple(u_names)

    def reset(self, t0: float, y0: np.ndarray) -> None:
        self.x_hat = self.x_hat0.copy()
        self._out: dict[str, float | np.ndarray] = {}

    def estimates(self) -> dict[str, np.ndarray]:
        return {"x_hat": self.x_hat}

    def rhs(self, x: np.ndarray, y: np.ndarray, qc: float, u: np.ndarray) -> np.ndarray:
        """(4.40a, c) at the held y, q_c and u."""
        m, rho = self.m, float(u.sum())
        innovation = y - m.C @ x
        theta = np.maximum(m.H @ x + (self.K0 + rho * self.K1) @ innovation, 0.0)
        return (
            (m.A0 + rho * m.A1) @ x
            + m.G @ m.gamma(theta)
            + m.B @ u
            + m.E * qc
            + (self.L0 + rho * self.L1) @ innovation
        )

    def update(self, t: float, y: np.ndarray, u: np.ndarray) -> None:
        self._out = {"x_hat": self.x_hat.copy(), "rho": float(u.sum())}
        ym, qc, h, x = y[:-1], float(y[-1]), self.h, self.x_hat
        for _ in range(self.n):
            k1 = self.rhs(x, ym, qc, u)
            k2 = self.rhs(x + 0.5 * h * k1, ym, qc, u)
            k3 = self.rhs(x + 0.5 * h * k2, ym, qc, u)
            k4 = self.rhs(x + h * k3, ym, qc, u)
            x = x + (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4)
        self.x_hat = x

    def signals(self) -> dict[str, float | np.ndarray]:
        return self._out
