"""Baseline: computed-torque (inverse dynamics) control on a nominal rigid-body model.

    u = M0(q) (q̈d - kd ė - kp e) + n0(q, q̇),   e = q - qd

evaluated as one inverse-dynamics call of the nominal model (RNEA for Pinocchio), so that, when
the nominal model is exact, ë + kd ė + kp e = 0. No internal states.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .base import JointErrorTracking


@dataclass(frozen=True)
class ComputedTorqueGains:
    kp: float = field(default=100.0, metadata={"doc": "position gain (1/s^2)", "minimum": 0.0})
    kd: float = field(default=20.0, metadata={"doc": "velocity gain (1/s)", "minimum": 0.0})


class ComputedTorque(JointErrorTracking):
    """Inverse-dynamics tracking of ``r = [qd, qd_dot, qd_ddot]``."""

    def __init__(
        self,
        inverse_dynamics: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray],
        q_names: tuple[str, ...],
        v_names: tuple[str, ...],
        u_names: tuple[str, ...],
        gains: ComputedTorqueGains,
    ) -> None:
        super().__init__(q_names, v_names, u_names)
        self.inverse_dynamics = inverse_dynamics
        self.gains = gains

    def __call__(self, t: float, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        q, v = self.errors(y, r)
        g = self.gains
        return self.inverse_dynamics(q, v, r[2] - g.kd * self._ed - g.kp * self._e)
