"""Chapter 8: rigid microsatellite with three magnetorquers (README.md beside this file).

    J ω' + ω × (J ω) = T_d + M_c × B    (8.1), (8.7)
    q' = ½ (q4 ω + q × ω),  q4' = -½ qᵀω   (8.8), scalar-last quaternion of B relative to N

The plant uses the true inertia J = Jn + ΔJ (a reconstructed realisation [R], README#g5); the controller only Jn.
Compiled with numba: ``rhs`` is integrated by :func:`obs_mujoco.plants.rk4.rk4_steps`.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import sqrt

import numpy as np
from numba import njit

from ...errors import ModelError
from ...plants.rk4 import rk4_steps
from ...rotations import cross
from .environment import Environment, attitude_matrix, field_inertial, orbit, torques

#: the four environmental torques, in the order the plant's diagnostics report them
DISTURBANCES = ("T_gg", "T_aero", "T_solar", "T_mag")


@dataclass(frozen=True)
class Inertia:
    """Jn = diag(J1, J2, J3) (8.3), uncertainty bounds (8.5) and the [R] realisation of ΔJ."""

    J1: float = 2.904
    J2: float = 3.428
    J3: float = 1.275
    dJ1_bar: float = 0.1
    dJ2_bar: float = 0.06
    delta: tuple[float, float, float] = (0.1, -0.1, 0.1)
    delta_jk: tuple[tuple[float, ...], ...] = (
        (0.06, 0.06, -0.06),
        (0.06, -0.06, 0.06),
        (-0.06, 0.06, 0.06),
    )

    def __post_init__(self) -> None:
        if not sqrt(3) * self.L2 < self.L1:
            raise ModelError(
                f"reaching condition L1 > sqrt(3) L2 fails (8.48a): L1 = {self.L1:.4g}, "
                f"sqrt(3) L2 = {sqrt(3) * self.L2:.4g}"
            )

    @property
    def Jn(self) -> np.ndarray:
        return np.diag([self.J1, self.J2, self.J3])

    @property
    def Jmax(self) -> float:
        return max(self.J1, self.J2, self.J3)

    @property
    def Jmin(self) -> float:
        return min(self.J1, self.J2, self.J3)

    @property
    def L1(self) -> float:
        """(8.49a)"""
        return (1 - self.dJ1_bar) * self.Jmin

    @property
    def L2(self) -> float:
        """(8.49b)"""
        return (self.dJ1_bar + self.dJ2_bar + self.dJ1_bar * self.dJ2_bar) * self.Jmax

    def J_true(self) -> np.ndarray:
        """Jn + ΔJ1 + ΔJ2 (8.2)-(8.4)."""
        dJ1 = np.diag(np.array(self.delta) * [self.J1, self.J2, self.J3])
        dJ2 = (1 + self.dJ1_bar) * self.Jmax * np.array(self.delta_jk)
        return self.Jn + dJ1 + dJ2


@njit(cache=True)
def environment_torques(
    t: float, x: np.ndarray, p: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(J, J^-1, body field B, the four disturbance torques (4, 3)) at time t and state x;
    p = [J (9), J^-1 (9), env]."""
    J = p[0:9].reshape((3, 3))
    Jinv = p[9:18].reshape((3, 3))
    env = p[18:]
    A = attitude_matrix(x[0:3], x[3])
    r, v = orbit(t, env)
    B = A @ field_inertial(t, r, env)
    return J, Jinv, B, torques(r, v, A, J, B, env)


@njit(cache=True)
def rhs(t: float, x: np.ndarray, M: np.ndarray, p: np.ndarray) -> np.ndarray:
    """x = [q1, q2, q3, q4, ω1, ω2, ω3]; (8.1), (8.8) with T_mc = M × B."""
    J, Jinv, B, T = environment_torques(t, x, p)
    q, q4, w = x[0:3], x[3], x[4:7]
    Td = T[0] + T[1] + T[2] + T[3]
    wdot = Jinv @ (Td + cross(M, B) - cross(w, J @ w))
    out = np.empty(7)
    out[0:3] = 0.5 * (q4 * w + cross(q, w))
    out[3] = -0.5 * (q[0] * w[0] + q[1] * w[1] + q[2] * w[2])
    out[4:7] = wdot
    return out


@njit(cache=True)
def rhs_steps(
    t0: float, x: np.ndarray, M: np.ndarray, p: np.ndarray, h: float, n: int
) -> np.ndarray:
    """``n`` RK4 steps of :func:`rhs`, the quaternion renormalised after each (machine code kept
    in numba's cache between processes)."""
    return rk4_steps(rhs, t0, x, M, p, h, n, 0, 4)


@njit(cache=True)
def measure(t: float, x: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Ideal sensors: q, q4, ω and the body field B = A(q) B_N (magnetometer)."""
    env = p[18:]
    r, _ = orbit(t, env)
    out = np.empty(10)
    out[0:7] = x
    out[7:10] = attitude_matrix(x[0:3], x[3]) @ field_inertial(t, r, env)
    return out


@njit(cache=True)
def diagnostics(
    t: np.ndarray, X: np.ndarray, U: np.ndarray, p: np.ndarray, Jn: np.ndarray
) -> np.ndarray:
    """(N, 5, 3): T_gg, T_aero, T_solar, T_mag and T_unc (8.18) at every sample of a run."""
    out = np.zeros((len(t), 5, 3))
    for k in range(len(t)):
        out[k] = diagnostics_at(t[k], X[k], U[k], p, Jn)
    return out


@njit(cache=True)
def diagnostics_at(
    t: float, x: np.ndarray, M: np.ndarray, p: np.ndarray, Jn: np.ndarray
) -> np.ndarray:
    """Rows: T_gg, T_aero, T_solar, T_mag, T_unc (8.18) with the input M held at t."""
    J, Jinv, B, T = environment_torques(t, x, p)
    w = x[4:7]
    out = np.zeros((5, 3))
    out[0:4] = T
    Td = out[0] + out[1] + out[2] + out[3]
    dJ = J - Jn
    out[4] = -cross(w, dJ @ w) - dJ @ (Jinv @ (-cross(w, J @ w) + Td + cross(M, B)))
    return out


def plant_params(J: np.ndarray, env: Environment) -> np.ndarray:
    return np.concatenate([J.ravel(), np.linalg.inv(J).ravel(), env.vector()])
