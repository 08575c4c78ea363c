"""Chapter 9's attitude controller: a PID on the Euler angles at the modulation period with a
bounded least-squares thrust allocation (the book's pseudo-inverse gives negative ON times).

    integ += Θ Ts,   τ_c = -(K_p Θ + K_d w + K_i integ)
    u = argmin_{0 <= u <= 1} ||W (M u - [τ_c; F_ref(t)])||² + 1e-4 ||u||²,  W = diag(1, 1, 1, .3, .3, .3)

K_p = diag(J) ωn², K_d = diag(J) 2 ζ ωn, K_i = diag(J) 0.2 ωn³ (per axis). It runs at every
``period`` (a multiple of the loop's sample time) and holds its ON times in between.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import lsq_linear

from .base import Controller


@dataclass(frozen=True)
class AttitudeGains:
    wn: float = field(
        default=0.08,
        metadata={"doc": "PID natural frequency (rad/s)", "minimum": 0.0, "exclusive": True},
    )
    zeta: float = field(default=0.8, metadata={"doc": "PID damping ratio", "minimum": 0.0})


class PIDAllocation(Controller):
    """Reads the Euler angles and the rates (``theta_names`` then ``rate_names``), commands
    the ON times ``u_names``."""

    signal_units = {"tau_c": "N*m", "F_ref": "N"}

    def __init__(
        self,
        gains: AttitudeGains,
        inertia_diag: np.ndarray,
        M: np.ndarray,
        force_demand: Callable[[float], np.ndarray],
        period: float,
        Ts: float,
        theta_names: tuple[str, ...],
        rate_names: tuple[str, ...],
        u_names: tuple[str, ...],
    ) -> None:
        wn, z = gains.wn, gains.zeta
        self.Kp, self.Kd = inertia_diag * wn**2, inertia_diag * 2 * z * wn
        self.Ki = inertia_diag * 0.2 * wn**3
        self.M, self.F_ref, self.period = M, force_demand, period
        self.every = int(round(period / Ts))
        if abs(self.every * Ts - period) > 1e-9 * period:
            raise ValueError(f"the modulation period {period} s is not a multiple of {Ts} s")
        self.W = np.diag([1.0, 1, 1, 0.3, 0.3, 0.3])
        self.stacked = np.vstack([self.W @ M, 1e-2 * np.eye(M.shape[1])])
        self.reads = tuple(theta_names) + tuple(rate_names)
        self.commands = tuple(u_names)

    def reset(self, t0: float, y0: np.ndarray, r0: np.ndarray) -> None:
        self.integ, self.k = np.zeros(3), 0
        self.u = np.zeros(len(self.commands))
        self.tau, self.F = np.zeros(3), np.zeros(3)

    def __call__(self, t: float, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        if self.k % self.every == 0:
            theta, w = y[:3], y[3:6]
            self.integ = self.integ + theta * self.period
            self.tau = -(self.Kp * theta + self.Kd * w + self.Ki * self.integ)
            self.F = self.F_ref(t)
            target = np.concatenate(
                [self.W @ np.concatenate([self.tau, self.F]), np.zeros(len(self.commands))]
            )
            self.u = lsq_linear(self.stacked, target, bounds=(0.0, 1.0), method="bvls").x
        self.k += 1
        return self.u.copy()

    def signals(self) -> dict[str, np.ndarray]:
        return {"tau_c": self.tau, "F_ref": self.F}
