"""Low-Earth-orbit environment for attitude chapters (chapter 8's README.md#g2-g4, all **reconstructed**
[R] except the orbital period): circular Kepler orbit, tilted-dipole geomagnetic field from the
IGRF-13 (2020.0) degree-1 coefficients rotating with the Earth, a fixed Sun with a cylindrical
shadow, and the gravity-gradient, aerodynamic, solar-pressure and residual-dipole torques.

Compiled with numba: every function works on float64 arrays and plain floats. ``env`` is the
parameter vector built by :func:`environment` (indices in ``ENV``).
"""

from __future__ import annotations

from dataclasses import dataclass
from math import acos, cos, pi, sin, sqrt

import numpy as np
from numba import njit

from ...rotations import cross

MU = 3.986004418e14  # m^3/s^2
R_E = 6378.137e3  # m (shadow)
OMEGA_E = 7.2921150e-5  # rad/s
IGRF_A = 6371.2e3  # m
IGRF_G10, IGRF_G11, IGRF_H11 = -29404.8e-9, -1450.9e-9, 4652.5e-9  # T
M_EARTH = IGRF_A**3 * np.array([IGRF_G11, IGRF_H11, IGRF_G10])  # dipole in Earth-fixed axes, T m^3
P_SUN = 4.56e-6  # N/m^2

ENV = {
    name: i
    for i, name in enumerate(
        (
            "n",
            "r_o",
            "v_o",
            "incl",
            "raan",
            "u0",
            "theta_g0",
            "rho",
            "cd_area",
            "rcp_ax",
            "rcp_ay",
            "rcp_az",
            "solar_area",
            "rcp_sx",
            "rcp_sy",
            "rcp_sz",
            "mres_x",
            "mres_y",
            "mres_z",
            "gg_on",
        )
    )
}


@dataclass(frozen=True)
class Environment:
    """[R] values of the reconstruction (README#g2-g4) (T = 5939 s is the book's)."""

    period: float = 5939.0
    inclination_deg: float = 87.0
    raan: float = 0.0
    u0: float = 0.0
    theta_g0: float = 0.0
    rho: float = 1.0e-13
    C_D: float = 2.2
    A_aero: float = 0.35
    r_cp_aero: tuple[float, float, float] = (0.03, -0.02, 0.05)
    A_sol: float = 0.35
    rho_s: float = 0.6
    r_cp_sol: tuple[float, float, float] = (0.03, -0.02, 0.05)
    m_res: tuple[float, float, float] = (0.3, 0.3, 0.3)
    gravity_gradient: bool = True

    @property
    def n(self) -> float:
        return 2 * pi / self.period

    @property
    def r_o(self) -> float:
        return (MU / self.n**2) ** (1 / 3)

    @property
    def v_o(self) -> float:
        return sqrt(MU / self.r_o)

    def vector(self) -> np.ndarray:
        """The ``env`` array of the compiled functions."""
        return np.array(
            [
                self.n,
                self.r_o,
                self.v_o,
                np.radians(self.inclination_deg),
                self.raan,
                self.u0,
                self.theta_g0,
                self.rho,
                0.5 * self.C_D * self.A_aero,
                *self.r_cp_aero,
                P_SUN * self.A_sol * (1 + self.rho_s),
                *self.r_cp_sol,
                *self.m_res,
                1.0 if self.gravity_gradient else 0.0,
            ]
        )

    def bounds(self, Jmax: float, Jmin: float, L2: float) -> dict[str, float]:
        """Infinity-norm bounds of the four torques (fixed formulas, README#g4) and their sum S."""
        b_max = 2 * np.linalg.norm(M_EARTH) / self.r_o**3
        out = {
            "gg": (3 * MU / (2 * self.r_o**3)) * (Jmax - Jmin + 2 * L2) * self.gravity_gradient,
            "aero": 0.5
            * self.rho
            * self.C_D
            * self.A_aero
            * self.v_o**2
            * float(np.linalg.norm(self.r_cp_aero)),
            "solar": P_SUN * self.A_sol * (1 + self.rho_s) * float(np.linalg.norm(self.r_cp_sol)),
            "mag": float(np.linalg.norm(self.m_res)) * b_max,
        }
        out["S"] = sum(out.values())
        return out


@njit(cache=True)
def attitude_matrix(q: np.ndarray, q4: float) -> np.ndarray:
    """A(q) = (q4^2 - q^T q) I + 2 q q^T - 2 q4 [q x]: N components -> B components (R-1)."""
    A = np.empty((3, 3))
    d = q4 * q4 - (q[0] * q[0] + q[1] * q[1] + q[2] * q[2])
    for i in range(3):
        for j in range(3):
            A[i, j] = 2 * q[i] * q[j] + (d if i == j else 0.0)
    A[0, 1] += 2 * q4 * q[2]
    A[0, 2] -= 2 * q4 * q[1]
    A[1, 0] -= 2 * q4 * q[2]
    A[1, 2] += 2 * q4 * q[0]
    A[2, 0] += 2 * q4 * q[1]
    A[2, 1] -= 2 * q4 * q[0]
    return A


@njit(cache=True)
def orbit(t: float, env: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inertial position and velocity on the circular orbit."""
    u = env[5] + env[0] * t
    cO, sO, ci, si = cos(env[4]), sin(env[4]), cos(env[3]), sin(env[3])
    cu, su = cos(u), sin(u)
    r = env[1] * np.array([cO * cu - sO * su * ci, sO * cu + cO * su * ci, su * si])
    v = env[2] * np.array([-cO * su - sO * cu * ci, -sO * su + cO * cu * ci, cu * si])
    return r, v


@njit(cache=True)
def field_inertial(t: float, r: np.ndarray, env: np.ndarray) -> np.ndarray:
    """Tilted dipole rotating with the Earth: B_N = (3 (m.r^) r^ - m) / |r|^3 (R-2)."""
    th = env[6] + OMEGA_E * t
    c, s = cos(th), sin(th)
    m = np.array([c * M_EARTH[0] - s * M_EARTH[1], s * M_EARTH[0] + c * M_EARTH[1], M_EARTH[2]])
    rn = sqrt(r[0] ** 2 + r[1] ** 2 + r[2] ** 2)
    rh = r / rn
    return (3 * (m[0] * rh[0] + m[1] * rh[1] + m[2] * rh[2]) * rh - m) / rn**3


@njit(cache=True)
def sunlit(r: np.ndarray) -> float:
    """Cylindrical shadow with the Sun along +n1: 0 in eclipse, 1 in sunlight."""
    if r[0] < 0.0 and sqrt(r[1] ** 2 + r[2] ** 2) < R_E:
        return 0.0
    return 1.0


@njit(cache=True)
def torques(
    r: np.ndarray, v: np.ndarray, A: np.ndarray, J: np.ndarray, B: np.ndarray, env: np.ndarray
) -> np.ndarray:
    """Rows: T_gg (R-3), T_aero (R-4), T_solar (R-5), T_mag (R-6), body frame, N m, at the
    orbit position r, velocity v (inertial), attitude A, true inertia J and body field B."""
    out = np.zeros((4, 3))
    rn = sqrt(r[0] ** 2 + r[1] ** 2 + r[2] ** 2)
    if env[19] > 0:
        rb = A @ (r / rn)
        out[0] = (3 * MU / rn**3) * cross(rb, J @ rb)
    vb = A @ v
    f_aero = -env[7] * env[8] * sqrt(vb[0] ** 2 + vb[1] ** 2 + vb[2] ** 2) * vb
    out[1] = cross(env[9:12], f_aero)
    sun_b = A @ np.array([1.0, 0.0, 0.0])
    f_sol = -sunlit(r) * env[12] * sun_b
    out[2] = cross(env[13:16], f_sol)
    out[3] = cross(env[16:19], B)
    return out


def error_angle(q4: np.ndarray) -> np.ndarray:
    """Attitude error angle 2 acos|q4| (rad)."""
    return 2 * np.arccos(np.clip(np.abs(q4), 0.0, 1.0))


__all__ = [
    "Environment",
    "acos",
    "attitude_matrix",
    "error_angle",
    "field_inertial",
    "orbit",
    "sunlit",
    "torques",
]
