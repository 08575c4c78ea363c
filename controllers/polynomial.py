"""Chapter 1: the polynomial observer (1.5) and the polynomial feedback (1.7), on the observer
and controller interfaces.

    x̂' = Σ_k A_k x̂^[k] + B u + Σ_k L_k (y^[k] - (C x̂)^[k]),   u = -Σ_k K_k x^[k]   (x or x̂)

The book's observer is continuous; here it runs at the control period, y and u held over the
period, integrated by RK4 in ``substeps`` steps. A decentralised observer (R1.12) is one
:class:`PolynomialObserver` per subsystem on its own measurement and input, run side by side
(:class:`DecentralizedObserver`): no local observer sees another subsystem.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from obs_mujoco.synthesis.kronecker import polynomial_field

from .base import Controller, Observer


@dataclass(frozen=True)
class PolynomialGains:
    """No tunable gain: K_k, L_k are the scenario's synthesis."""


@njit(cache=True)
def _cubic(A1: np.ndarray, A2: np.ndarray, A3: np.ndarray, x: np.ndarray) -> np.ndarray:
    x2 = np.outer(x, x).ravel()
    return A1 @ x + A2 @ x2 + A3 @ np.outer(x, x2).ravel()


@njit(cache=True)
def _observer_rate(
    A1: np.ndarray,
    A2: np.ndarray,
    A3: np.ndarray,
    B: np.ndarray,
    C: np.ndarray,
    L1: np.ndarray,
    L2: np.ndarray,
    L3: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    u: np.ndarray,
) -> np.ndarray:
    """(1.5): Σ_k A_k x̂^[k] + B u + Σ_k L_k (y^[k] - (C x̂)^[k])."""
    return _cubic(A1, A2, A3, x) + B @ u + _cubic(L1, L2, L3, y) - _cubic(L1, L2, L3, C @ x)


@njit(cache=True)
def _observer_steps(
    A1: np.ndarray,
    A2: np.ndarray,
    A3: np.ndarray,
    B: np.ndarray,
    C: np.ndarray,
    L1: np.ndarray,
    L2: np.ndarray,
    L3: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    u: np.ndarray,
    h: float,
    n: int,
) -> np.ndarray:
    """n classical RK4 steps of (1.5), y and u held."""
    for _ in range(n):
        k1 = _observer_rate(A1, A2, A3, B, C, L1, L2, L3, x, y, u)
        k2 = _observer_rate(A1, A2, A3, B, C, L1, L2, L3, x + 0.5 * h * k1, y, u)
        k3 = _observer_rate(A1, A2, A3, B, C, L1, L2, L3, x + 0.5 * h * k2, y, u)
        k4 = _observer_rate(A1, A2, A3, B, C, L1, L2, L3, x + h * k3, y, u)
        x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return x


class PolynomialObserver(Observer):
    """(1.5) on the model (A_k, B, C) with injections L_k; reads ``y_names`` and ``u_names``;
    estimates ``x_hat`` (from ``x_hat0``)."""

    signal_units = {"x_hat": "state units"}

    def __init__(
        self,
        A: tuple[np.ndarray, ...],
        B: np.ndarray,
        C: np.ndarray,
        L: tuple[np.ndarray, ...],
        y_names: tuple[str, ...],
        u_names: tuple[str, ...],
        Ts: float,
        x_hat0: np.ndarray | None = None,
        substeps: int = 1,
        name: str = "obs",
    ) -> None:
        self.A, self.B, self.C, self.L = A, np.asarray(B, float), np.asarray(C, float), L
        self.reads, self.reads_u, self.name = tuple(y_names), tuple(u_names), name
        self.x_hat0 = np.zeros(self.B.shape[0]) if x_hat0 is None else np.asarray(x_hat0, float)
        self.h, self.substeps = Ts / substeps, substeps
        n, p = self.B.shape[0], self.C.shape[0]
        full = [np.zeros((n, n**k)) for k in (1, 2, 3)]
        inj = [np.zeros((n, p**k)) for k in (1, 2, 3)]
        for k, (Ak, Lk) in enumerate(zip(A, L)):
            full[k], inj[k] = np.asarray(Ak, float), np.asarray(Lk, float)
        self._matrices = (*full, self.B, self.C, *inj)

    def reset(self, t0: float, y0: np.ndarray) -> None:
        self.x_hat = self.x_hat0.copy()
        self._out = self.x_hat.copy()

    def estimates(self) -> dict[str, np.ndarray]:
        return {"x_hat": self.x_hat}

    def update(self, t: float, y: np.ndarray, u: np.ndarray) -> None:
        self._out = self.x_hat.copy()
        self.x_hat = _observer_steps(
            *self._matrices,
            self.x_hat,
            np.asarray(y, float),
            np.asarray(u, float),
            self.h,
            self.substeps,
        )

    def signals(self) -> dict[str, np.ndarray]:
        return {"x_hat": self._out}


class DecentralizedObserver(Observer):
    """Local observers side by side (R1.12); ``x_hat`` is their estimates concatenated in the
    order of ``parts``."""

    signal_units = {"x_hat": "state units"}

    def __init__(self, parts: list[PolynomialObserver], name: str = "obs") -> None:
        self.parts, self.name = parts, name
        self.reads = tuple(n for p in parts for n in p.reads)
        self.reads_u = tuple(n for p in parts for n in p.reads_u)
        self._y = np.cumsum([0] + [len(p.reads) for p in parts])
        self._u = np.cumsum([0] + [len(p.reads_u) for p in parts])

    def reset(self, t0: float, y0: np.ndarray) -> None:
        for i, p in enumerate(self.parts):
            p.reset(t0, y0[self._y[i] : self._y[i + 1]])

    def estimates(self) -> dict[str, np.ndarray]:
        return {"x_hat": np.concatenate([p.x_hat for p in self.parts])}

    def update(self, t: float, y: np.ndarray, u: np.ndarray) -> None:
        for i, p in enumerate(self.parts):
            p.update(t, y[self._y[i] : self._y[i + 1]], u[self._u[i] : self._u[i + 1]])

    def signals(self) -> dict[str, np.ndarray]:
        return {"x_hat": np.concatenate([p.signals()["x_hat"] for p in self.parts])}


class PolynomialFeedback(Controller):
    """u = -Σ_k K_k x^[k] (1.7) on the state it reads (``state_names``), or, as the law of an
    observer-based controller, on the estimate (:meth:`from_estimates`)."""

    def __init__(
        self,
        K: tuple[np.ndarray, ...],
        state_names: tuple[str, ...],
        u_names: tuple[str, ...],
        synthesis: dict | None = None,
    ) -> None:
        self.K, self.reads, self.commands = K, tuple(state_names), tuple(u_names)
        self.synthesis = synthesis

    def reset(self, t0: float, y0: np.ndarray, r0: np.ndarray) -> None:
        pass

    def law(self, x: np.ndarray) -> np.ndarray:
        return -polynomial_field(list(self.K), x)

    def __call__(self, t: float, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        return self.law(y)

    def from_estimates(
        self, t: float, y: np.ndarray, r: np.ndarray, estimates: dict[str, np.ndarray]
    ) -> np.ndarray:
        return self.law(estimates["x_hat"])
