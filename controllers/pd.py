"""Baseline: joint PD with gravity compensation from the nominal model.

    u = -kp e - kd ė + g0(q),   e = q - qd
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .base import Controller


@dataclass(frozen=True)
class PDGains:
    kp: float = field(default=20.0, metadata={"doc": "position gain (N*m/rad)", "minimum": 0.0})
    kd: float = field(default=2.0, metadata={"doc": "velocity gain (N*m*s/rad)", "minimum": 0.0})


class PDGravity(Controller):
    """Joint-space PD plus the nominal gravity torque."""

    signal_units = {"e": "rad", "e_dot": "rad/s"}

    def __init__(self, gravity: Callable[[np.ndarray], np.ndarray], q_index: np.ndarray,
                 v_index: np.ndarray, gains: PDGains) -> None:
        self.gravity = gravity
        self.q_index, self.v_index = np.asarray(q_index), np.asarray(v_index)
        self.gains = gains
        n = len(self.q_index)
        self._e, self._ed = np.zeros(n), np.zeros(n)

    def reset(self, t0: float, y0: np.ndarray, r0: np.ndarray) -> None:
        self._e[:] = 0.0
        self._ed[:] = 0.0

    def __call__(self, t: float, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        q, v = y[self.q_index], y[self.v_index]
        self._e = q - r[0]
        self._ed = v - r[1]
        return -self.gains.kp * self._e - self.gains.kd * self._ed + self.gravity(q)

    def signals(self) -> dict[str, np.ndarray]:
        return {"e": self._e, "e_dot": self._ed}
