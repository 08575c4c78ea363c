"""Tracking of a constant operating point by state feedback (book chapter 4, Section 3):

    u = u_d - K (x - x_d),   clipped at ``u_min`` (dilution rates are not negative)

reading the state it declares (``state_names``), or, as the law of an observer-based controller,
the observer's estimate (``from_estimates``: u = u_d - K (x̂ - x_d), (4.40b)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Controller


@dataclass(frozen=True)
class TrackingGains:
    """No tunable gain: K, x_d, u_d are the scenario's (the book's printed or a synthesis)."""


class TrackingFeedback(Controller):
    signal_units = {"rho": "1/day"}

    def __init__(
        self,
        K: np.ndarray,
        xd: np.ndarray,
        ud: np.ndarray,
        state_names: tuple[str, ...],
        u_names: tuple[str, ...],
        u_min: float = 0.0,
        synthesis: dict | None = None,
    ) -> None:
        self.K, self.xd, self.ud = (np.asarray(a, float) for a in (K, xd, ud))
        self.reads, self.commands, self.u_min = tuple(state_names), tuple(u_names), u_min
        self.synthesis = synthesis

    def reset(self, t0: float, y0: np.ndarray, r0: np.ndarray) -> None:
        self._rho = float(self.ud.sum())

    def law(self, x: np.ndarray) -> np.ndarray:
        u = np.maximum(self.ud - self.K @ (x - self.xd), self.u_min)
        self._rho = float(u.sum())
        return u

    def __call__(self, t: float, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        return self.law(y)

    def from_estimates(
        self, t: float, y: np.ndarray, r: np.ndarray, estimates: dict[str, np.ndarray]
    ) -> np.ndarray:
        return self.law(estimates["x_hat"])

    def signals(self) -> dict[str, float]:
        return {"rho": self._rho}
