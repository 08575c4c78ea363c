"""Baseline: plain (reaching-phase) sliding mode control with a fixed switching gain.

    s = ė + λe (per joint),   u = n0(q, q̇) - B0(q) (-q̈d + λė + k s + K sgn(s))

so that ṡ = D - k s - K sgn(s): s reaches 0 in finite time when K > max|D_i|.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .base import Controller


@dataclass(frozen=True)
class SMCGains:
    lam: float = field(
        default=3.0, metadata={"doc": "λ of s = ė + λe", "minimum": 0.0, "exclusive": True}
    )
    k: float = field(default=2.5, metadata={"doc": "proportional gain", "minimum": 0.0})
    K: float = field(default=2.0, metadata={"doc": "fixed switching gain", "minimum": 0.0})


class SlidingModeControl(Controller):
    """Per-joint sliding mode control on the nominal model, fixed gain, pure sgn."""

    signal_units = {"s": "rad/s", "e": "rad"}

    def __init__(
        self,
        B0: Callable[[np.ndarray], np.ndarray],
        n0: Callable[[np.ndarray, np.ndarray], np.ndarray],
        q_names: tuple[str, ...],
        v_names: tuple[str, ...],
        u_names: tuple[str, ...],
        gains: SMCGains,
    ) -> None:
        self.B0, self.n0 = B0, n0
        self.reads, self.commands = tuple(q_names) + tuple(v_names), tuple(u_names)
        self.n = len(q_names)
        self.gains = gains
        self._s = np.zeros(self.n)
        self._e = np.zeros(self.n)

    def reset(self, t0: float, y0: np.ndarray, r0: np.ndarray) -> None:
        self._s[:] = 0.0

    def __call__(self, t: float, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        g = self.gains
        q, v = y[: self.n], y[self.n :]
        e, ed = q - r[0], v - r[1]
        s = ed + g.lam * e
        self._s, self._e = s, e
        return self.n0(q, v) - self.B0(q) @ (-r[2] + g.lam * ed + g.k * s + g.K * np.sign(s))

    def signals(self) -> dict[str, np.ndarray]:
        return {"s": self._s, "e": self._e}
