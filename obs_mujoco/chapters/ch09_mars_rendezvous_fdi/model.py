"""Chapter 9's chaser (README.md beside this file): rigid hub, two flexible solar arrays (4 modes
each), two sloshing tanks, 12 on/off thrusters. The book gives the model structure (9.1)-(9.28),
not its numbers: every parameter and the thruster geometry are this project's
(README#g2, README#g3).

State x = [w (3), q (8), q' (8), x_s1 (3), x_s2 (3), x_s1' (3), x_s2' (3)] (31, the book's order)
plus the Euler angles Θ (3-2-1) of (9.45). Explicit form (9.22)-(9.27) with the arrays' translational
participation set to zero:

    J_eq w' = L (D q' + K q) - w x (J w) + Σ_i r_i x (l_i x_si' + k_i x_si) + T_p + T_d
    q''  = L^T w' - (D q' + K q)
    x_si'' = -γ - 2 w x x_si' - w x (w x (r_i + x_si)) - w' x (r_i + x_si) - (l_i x_si' + k_i x_si)/m_i
    γ = (F_p + F_d) / m_eq,   T_p = M_T u,   F_p = M_F u   (9.13)-(9.14)
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from numba import njit

from ...plants.rk4 import rk4_steps

N_STATE = 31
F_MAX = 10.0  # N (book)
TS = 0.1  # s, control / modulation period
DT = 0.01  # s, integration and observer step
TAU0 = 0.025  # s, nominal delay of the Pade model
TAU_BAR = 0.05  # s, delay bound
IMU_STD = 1e-5  # rad/s per 0.01 s sample
ORBIT_PERIOD = 7450.0  # s (a = 3919.6 km around Mars)
PHI = (1 + 5**0.5) / 2
SETS = {
    "S1": (1, 2, 3, 4),
    "S2": (5, 12),
    "S3": (6, 11),
    "S4": (7, 10),
    "S5": (8, 9),
    "S14": (1, 4),
    "S23": (2, 3),
}
#: the unit of a thruster command and of what it delivers: the fraction of full thrust, 0..1
DUTY = "duty"
FINE_SETS = ("S2", "S3", "S4", "S5", "S14", "S23")
THETA_NAMES = ("theta_x", "theta_y", "theta_z")
RATE_NAMES = ("w_x", "w_y", "w_z")
U_NAMES = tuple(f"u{k}" for k in range(1, 13))


def skew(v: np.ndarray) -> np.ndarray:
    """S(v) with S(v) x = v x x."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def thruster_geometry() -> tuple[np.ndarray, np.ndarray]:
    """Positions p_k (w.r.t. the geometric centre, m) and unit directions d_k (README#g3): S1 on
    the rear face firing +x; each pair (k, k') at p_k' = -p_k with d_k' = -d_k, its moment line
    an icosahedron axis, canted by psi so that the 12 columns positively span R^6."""
    a, b, c = 1.2, 0.85, 0.85 / PHI
    p = [np.array([-a, b, c]), np.array([-a, -b, c]), np.array([-a, b, -c]), np.array([-a, -b, -c])]
    d = [np.array([1.0, 0, 0])] * 4
    pairs = {
        "S2": ((1, PHI, 0), (-PHI, 1, 0), (0, 0, 1), 330.0),
        "S3": ((-1, PHI, 0), (PHI, 1, 0), (0, 0, 1), 150.0),
        "S4": ((PHI, 0, 1), (-1, 0, PHI), (0, 1, 0), 210.0),
        "S5": ((-PHI, 0, 1), (1, 0, PHI), (0, 1, 0), 30.0),
    }
    pos, dirs = dict(enumerate(p, 1)), dict(enumerate(d, 1))
    for name, (t, up, wp, psi) in pairs.items():
        t, up, wp = (np.array(v, float) / np.linalg.norm(v) for v in (t, up, wp))
        dk = np.cos(np.radians(psi)) * up + np.sin(np.radians(psi)) * wp
        pk = np.cross(dk, t)
        k, k2 = SETS[name]
        pos[k], dirs[k] = pk, dk
        pos[k2], dirs[k2] = -pk, -dk
    return np.array([pos[k] for k in range(1, 13)]), np.array([dirs[k] for k in range(1, 13)])


P_NOM, D_NOM = thruster_geometry()


@dataclass(frozen=True)
class Chaser:
    """The chaser's parameters (nominal values of README#parameters; :meth:`perturbed` draws a
    Monte Carlo truth)."""

    m: float = 2500.0
    m_sa: float = 60.0  # each array
    J: np.ndarray = field(
        default_factory=lambda: np.array([[3200.0, -40, 60], [-40, 2600, 30], [60, 30, 3000]])
    )
    J_sa: tuple[np.ndarray, np.ndarray] = field(
        default_factory=lambda: (np.diag([1820.0, 20, 1820]), np.diag([1820.0, 20, 1820]))
    )
    w0: np.ndarray = field(default_factory=lambda: np.tile([0.8, 2.2, 4.5, 7.5], 2))
    xi: np.ndarray = field(default_factory=lambda: np.full(8, 0.005))
    L: np.ndarray = field(default_factory=lambda: np.hstack([_L1, np.diag([1.0, -1, 1]) @ _L1]))
    com: np.ndarray = field(default_factory=lambda: np.array([0.10, 0, 0]))
    tanks: np.ndarray = field(default_factory=lambda: np.array([[0.2, 0.6, 0], [0.2, -0.6, 0]]))
    m_s: np.ndarray = field(default_factory=lambda: np.array([100.0, 100.0]))
    slosh_w: np.ndarray = field(default_factory=lambda: np.array([0.5, 0.5]))
    slosh_zeta: np.ndarray = field(default_factory=lambda: np.array([0.02, 0.02]))
    positions: np.ndarray = field(default_factory=lambda: P_NOM.copy())
    directions: np.ndarray = field(default_factory=lambda: D_NOM.copy())
    delay: float = 0.02  # s, the true delay (whole steps of DT)
    Td0: np.ndarray = field(default_factory=lambda: np.zeros(3))
    Td1: float = 0.0

    @property
    def J_eq(self) -> np.ndarray:
        """J + L L^T + Σ J_SAi (9.23)."""
        return self.J + self.L @ self.L.T + self.J_sa[0] + self.J_sa[1]

    @property
    def m_eq(self) -> float:
        return self.m + 2 * self.m_sa

    @property
    def r(self) -> np.ndarray:
        """Tank centres w.r.t. the CoM."""
        return self.tanks - self.com

    @property
    def l_s(self) -> np.ndarray:
        return 2 * self.slosh_zeta * self.slosh_w * self.m_s

    @property
    def k_s(self) -> np.ndarray:
        return self.slosh_w**2 * self.m_s

    def thrust_matrix(self, com: np.ndarray | None = None) -> np.ndarray:
        """M = [M_T; M_F] (9.15), 6 x 12: M_F[:, k] = F d_k, M_T[:, k] = (p_k - c) x F d_k."""
        c = self.com if com is None else com
        F = F_MAX * self.directions
        return np.vstack([np.cross(self.positions - c, F).T, F.T])

    def parameters(self) -> np.ndarray:
        """The parameter array of :func:`chaser_rhs`."""
        D, K = 2 * self.xi * self.w0, self.w0**2
        return np.concatenate(
            [
                self.J.ravel(),
                np.linalg.inv(self.J_eq).ravel(),
                self.L.ravel(),
                D,
                K,
                self.r.ravel(),
                self.l_s,
                self.k_s,
                self.m_s,
                [self.m_eq],
                self.thrust_matrix().ravel(),
                self.Td0,
                [self.Td1, 2 * np.pi / ORBIT_PERIOD],
            ]
        )

    def perturbed(self, rng: np.random.Generator) -> Chaser:
        """A Monte Carlo truth (README#uncertainty): inertia, arrays, CoM, modes, participation,
        sloshing, thruster alignment, delay and disturbance torque drawn uniformly."""
        u = rng.uniform
        J = self.J.copy()
        J[np.diag_indices(3)] *= 1 + u(-0.1, 0.1, 3)
        for i, j in ((0, 1), (0, 2), (1, 2)):
            J[i, j] = J[j, i] = J[i, j] + u(-20, 20)
        dirs, pos = self.directions.copy(), self.positions + u(-0.005, 0.005, (12, 3))
        for k in range(12):
            axis = rng.normal(size=3)
            dirs[k] = _rotate(dirs[k], axis / np.linalg.norm(axis), np.radians(u(0, 0.5)))
        return replace(
            self,
            J=J,
            J_sa=tuple(Js * (1 + u(-0.1, 0.1)) for Js in self.J_sa),
            com=self.com + u(-0.05, 0.05, 3),
            w0=self.w0 * (1 + u(-0.1, 0.1, 8)),
            xi=self.xi * np.exp(u(np.log(0.5), np.log(2), 8)),
            L=self.L * (1 + u(-0.2, 0.2, self.L.shape)),
            m_s=self.m_s * (1 + u(-0.2, 0.2, 2)),
            slosh_w=self.slosh_w * (1 + u(-0.2, 0.2, 2)),
            slosh_zeta=self.slosh_zeta * np.exp(u(np.log(0.5), np.log(2), 2)),
            positions=pos,
            directions=dirs,
            delay=float(rng.choice([0.0, 0.01, 0.02, 0.03, 0.04, 0.05])),
            Td0=u(-5e-4, 5e-4, 3),
            Td1=u(0, 2e-4),
        )


_L1: np.ndarray = np.array([[30.0, 3, 1, 8], [2, 1, 6, 0.5], [1.5, 24, 0.5, 2]])


def _rotate(v: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' rotation of v about a unit axis."""
    return (
        v * np.cos(angle)
        + np.cross(axis, v) * np.sin(angle)
        + axis * (axis @ v) * (1 - np.cos(angle))
    )


@njit(cache=True)
def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


@njit(cache=True)
def chaser_rhs(t: float, x: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
    """(9.22)-(9.27) and the Euler kinematics (9.45); x = [31 states, Θ], u = 12 ON times."""
    J = p[0:9].reshape(3, 3)
    Jeq_inv = p[9:18].reshape(3, 3)
    L = p[18:42].reshape(3, 8)
    D, K = p[42:50], p[50:58]
    r = p[58:64].reshape(2, 3)
    l_s, k_s, m_s = p[64:66], p[66:68], p[68:70]
    m_eq = p[70]
    M = p[71:143].reshape(6, 12)
    Td = p[143:146] + p[146] * np.sin(p[147] * t + np.array([0.0, 1.0, 2.0]))
    w, q, qd = x[0:3], x[3:11], x[11:19]
    xs = (x[19:22], x[22:25])
    xsd = (x[25:28], x[28:31])
    th = x[31:34]
    thrust = M @ u
    modal = D * qd + K * q
    torque = L @ modal - _cross(w, J @ w) + thrust[:3] + Td
    for i in range(2):
        torque += _cross(r[i], l_s[i] * xsd[i] + k_s[i] * xs[i])
    wd = Jeq_inv @ torque
    gamma = thrust[3:] / m_eq
    out = np.empty(34)
    out[0:3] = wd
    out[3:11] = qd
    out[11:19] = L.T @ wd - modal
    for i in range(2):
        ri = r[i] + xs[i]
        out[19 + 3 * i : 22 + 3 * i] = xsd[i]
        out[25 + 3 * i : 28 + 3 * i] = (
            -gamma
            - 2.0 * _cross(w, xsd[i])
            - _cross(w, _cross(w, ri))
            - _cross(wd, ri)
            - (l_s[i] * xsd[i] + k_s[i] * xs[i]) / m_s[i]
        )
    sx, cx = np.sin(th[0]), np.cos(th[0])
    sy, cy = np.sin(th[1]), np.cos(th[1])
    out[31] = w[0] + (sx * sy * w[1] + cx * sy * w[2]) / cy
    out[32] = cx * w[1] - sx * w[2]
    out[33] = (sx * w[1] + cx * w[2]) / cy
    return out


@njit(cache=True)
def chaser_steps(
    t0: float, x: np.ndarray, u: np.ndarray, p: np.ndarray, h: float, n: int
) -> np.ndarray:
    """``n`` RK4 steps of :func:`chaser_rhs` (cached machine code)."""
    return rk4_steps(chaser_rhs, t0, x, u, p, h, n, -1, -1)


def linear_model(p: Chaser) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(9.32) at w = 0: x' = A x + B [T; F], y = C x (C = [I_3 0]); the w-row substituted
    into the q' and x_s' rows (README#g9)."""
    Jinv = np.linalg.inv(p.J_eq)
    D, K = 2 * p.xi * p.w0, p.w0**2
    Fw = np.zeros((3, N_STATE))  # J_eq w' = Fw x + T
    Fw[:, 3:11] = p.L * K
    Fw[:, 11:19] = p.L * D
    for i in range(2):
        S = skew(p.r[i])
        Fw[:, 19 + 3 * i : 22 + 3 * i] = p.k_s[i] * S
        Fw[:, 25 + 3 * i : 28 + 3 * i] = p.l_s[i] * S
    wrow, wB = Jinv @ Fw, np.hstack([Jinv, np.zeros((3, 3))])
    A, B = np.zeros((N_STATE, N_STATE)), np.zeros((N_STATE, 6))
    A[0:3], B[0:3] = wrow, wB
    A[3:11, 11:19] = np.eye(8)
    A[11:19] = p.L.T @ wrow
    A[11:19, 3:11] -= np.diag(K)
    A[11:19, 11:19] -= np.diag(D)
    B[11:19] = p.L.T @ wB
    for i in range(2):
        S = skew(p.r[i])
        rows, pos, vel = (
            slice(25 + 3 * i, 28 + 3 * i),
            slice(19 + 3 * i, 22 + 3 * i),
            slice(25 + 3 * i, 28 + 3 * i),
        )
        A[pos, vel] = np.eye(3)
        A[rows] = S @ wrow
        A[rows, pos] -= (p.k_s[i] / p.m_s[i]) * np.eye(3)
        A[rows, vel] -= (p.l_s[i] / p.m_s[i]) * np.eye(3)
        B[rows] = S @ wB
        B[rows, 3:6] -= np.eye(3) / p.m_eq
    C = np.zeros((3, N_STATE))
    C[:, :3] = np.eye(3)
    return A, B, C
