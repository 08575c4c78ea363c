"""Baseline: joint PD with gravity compensation from the nominal model.

u = -kp e - kd ė + g0(q),   e = q - qd
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .base import JointErrorTracking


@dataclass(frozen=True)
class PDGains:
    kp: float = field(default=20.0, metadata={"doc": "position gain (N*m/rad)", "minimum": 0.0})
    kd: float = field(default=2.0, metadata={"doc": "velocity gain (N*m*s/rad)", "minimum": 0.0})


class PDGravity(JointErrorTracking):
    """Joint-space PD plus the nominal gravity torque."""

    def __init__(
        self,
        gravity: Callable[[np.ndarray], np.ndarray],
        q_names: tuple[str, ...],
        v_names: tuple[str, ...],
        u_names: tuple[str, ...],
        gains: PDGains,
    ) -> None:
        super().__init__(q_names, v_names, u_names)
        self.gravity = gravity
        self.gains = gains

    def __call__(self, t: float, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        q, _ = self.errors(y, r)
        return -self.gains.kp * self._e - self.gains.kd * self._ed + self.gravity(q)
