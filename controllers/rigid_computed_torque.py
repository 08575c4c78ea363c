"""Baseline for the flexible arm: computed torque on the rigid model, ignoring flexibility.

    tau = Bbar_r (theta_d'' - kd e2 - kp e1) + Hbar_r + D_r omega_theta

with Bbar_r, Hbar_r of the nominal model at the rigid configuration (delta = 0, omega_delta = 0).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .base import Controller
from .computed_torque import ComputedTorqueGains

if TYPE_CHECKING:
    from obs_mujoco.nominal import NominalModel


class RigidComputedTorque(Controller):
    signal_units = {"e": "rad"}

    def __init__(
        self,
        nominal: NominalModel,
        rigid: np.ndarray,
        flexible: np.ndarray,
        D_r: np.ndarray,
        q_names: tuple[str, ...],
        v_names: tuple[str, ...],
        u_names: tuple[str, ...],
        gains: ComputedTorqueGains,
    ) -> None:
        """``q_names``, ``v_names``: every joint's signals in the nominal model's order."""
        self.nominal, self.r, self.f = nominal, np.asarray(rigid), np.asarray(flexible)
        self.D_r = np.asarray(D_r, float)
        self.reads, self.commands = tuple(q_names) + tuple(v_names), tuple(u_names)
        self.n = len(q_names)
        self.gains = gains
        self._e = np.zeros(2)

    def reset(self, t0: float, y0: np.ndarray, r0: np.ndarray) -> None:
        self._e = np.zeros(2)

    def __call__(self, t: float, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        q, v = y[: self.n].copy(), y[self.n :].copy()
        q[self.f] = 0.0
        v[self.f] = 0.0
        M, h = self.nominal.M(q), self.nominal.bias(q, v)
        theta, omega = q[self.r], v[self.r]
        self._e = theta - r[0]
        a = r[2] - self.gains.kd * (omega - r[1]) - self.gains.kp * self._e
        return M[np.ix_(self.r, self.r)] @ a + h[self.r] + self.D_r * omega

    def signals(self) -> dict[str, np.ndarray]:
        return {"e": self._e}
