"""Chapter 2: full-load pitch control of the NREL 5-MW reference turbine. The book's turbine
model section is lost: the plant is the standard rigid one-mass drive train of that turbine
(README.md#g1), its TS model the linearisations on a grid of wind speeds (README#g7).

    J w' = T_a(w, beta, v) - N_g T_g,   T_a = 1/2 rho pi R^2 v^3 Cp(lambda, beta) / w    (P1)-(P2)
    beta' = clip((clip(beta_c) - beta) / tau_beta, +-beta_rate)                         (P3)
    w_f' = 2 pi f_c (w - w_f)                                                             (P4)

State x = [w, beta, w_f] (rad/s, rad, rad/s); input the pitch command; the wind v is a named
exogenous channel; measured: dw_m = w_f - w_rated and beta_m = beta.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from functools import cached_property, lru_cache
from math import pi

import numpy as np
from scipy.interpolate import RectBivariateSpline
from scipy.optimize import brentq

from ...errors import ModelError
from ...plants.mujoco_plant import ASSETS

CP_FILE = ASSETS.parent / "data" / "Cp_Ct_Cq.NREL5MW.txt"
CP_SHA256 = "a8d9c2d88bd1d9073287256b042d7752d2202a01e611c08e283b9109504caf5b"
RPM = 60 / (2 * pi)


@lru_cache(maxsize=1)
def cp_table() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(TSR (26,), pitch in rad (36,), Cp (26, 36)) from the vendored ROSCO table (hash
    checked)."""
    data = CP_FILE.read_bytes()
    if hashlib.sha256(data).hexdigest() != CP_SHA256:
        raise ModelError(
            f"{CP_FILE}: not the NREL 5-MW table this chapter was built on (SHA-256 differs)"
        )
    lines = data.decode().splitlines()
    row = {l.strip(): i for i, l in enumerate(lines)}

    def after(heading: str) -> np.ndarray:
        """The numbers on the line after the first line starting with ``heading``."""
        at = next(i for i, line in enumerate(lines) if line.startswith(heading))
        return np.array(lines[at + 1].split(), float)

    pitch, tsr = after("# Pitch"), after("# TSR")
    start = row["# Power coefficient"] + 2
    cp = np.array([lines[start + k].split() for k in range(len(tsr))], float)
    return tsr, np.radians(pitch), cp


@dataclass(frozen=True)
class Turbine:
    """NREL 5-MW (Jonkman et al. 2009) with the project's pitch-actuator lag (README#g13)."""

    rho: float = 1.225
    R: float = 63.0
    N_g: float = 97.0
    J_r: float = 38759227.0
    J_g: float = 534.116
    w_rated: float = 12.1 / RPM
    T_g_rated: float = 43093.55
    eta_g: float = 0.944
    P_el_rated: float = 5.0e6
    beta_min: float = 0.0
    beta_max: float = np.radians(90.0)
    beta_rate: float = np.radians(8.0)
    tau_beta: float = 0.1
    f_c: float = 0.25
    torque: str = "constant_torque"

    @property
    def J(self) -> float:
        return self.J_r + self.N_g**2 * self.J_g

    @cached_property
    def cp_spline(self) -> RectBivariateSpline:
        tsr, pitch, cp = cp_table()
        return RectBivariateSpline(tsr, pitch, cp, kx=3, ky=3)

    def Cp(self, lam: float, beta: float) -> float:
        """Bicubic spline of the table, arguments clipped to its range (min/max: np.clip's
        value, without its cost on a scalar)."""
        tsr, pitch, _ = cp_table()
        return float(
            self.cp_spline(min(max(lam, tsr[0]), tsr[-1]), min(max(beta, pitch[0]), pitch[-1]))[
                0, 0
            ]
        )

    def T_a(self, w: float, beta: float, v: float) -> float:
        """Aerodynamic torque (P2), N m on the low-speed shaft."""
        return 0.5 * self.rho * pi * self.R**2 * v**3 * self.Cp(w * self.R / v, beta) / w

    def T_gen(self, w: float) -> float:
        """Generator torque on the low-speed shaft: constant (P5) or constant power."""
        if self.torque == "constant_power":
            return self.P_el_rated / (self.eta_g * w)
        return self.N_g * self.T_g_rated

    def rhs(self, t: float, x: np.ndarray, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """(P1), (P3), (P4); u = [beta_c], w = [v]."""
        om, beta, om_f = x
        target = min(max(float(u[0]), self.beta_min), self.beta_max)
        rate = min(max((target - beta) / self.tau_beta, -self.beta_rate), self.beta_rate)
        return np.array(
            [
                (self.T_a(om, beta, float(w[0])) - self.T_gen(om)) / self.J,
                rate,
                2 * pi * self.f_c * (om - om_f),
            ]
        )

    def output(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        return np.array([x[2] - self.w_rated, x[1]])

    def beta0(self, v: float) -> float:
        """Full-load equilibrium pitch at rated speed (Brent on [-1, 29] deg)."""

        def surplus(b: float) -> float:
            return self.T_a(self.w_rated, b, v) - self.T_gen(self.w_rated)

        return float(brentq(surplus, np.radians(-1.0), np.radians(29.0), xtol=1e-12))


@dataclass(frozen=True)
class TSModel:
    """The TS model (2.49): on the grid v_0,i the slopes a_i (1/s), b_i (1/s^2 per rad),
    b_d,i (1/(m s)) of d(dw)/dt at (w_rated, beta_0,i, v_0,i), triangular memberships."""

    v0: np.ndarray
    beta0: np.ndarray
    a: np.ndarray
    b: np.ndarray
    bd: np.ndarray

    @classmethod
    def linearise(cls, T: Turbine, grid: np.ndarray) -> TSModel:
        dw, db, dv = 1e-4, 1e-4, 1e-3
        beta0 = np.array([T.beta0(v) for v in grid])

        def f(w: float, b: float, v: float) -> float:
            return (T.T_a(w, b, v) - T.T_gen(w)) / T.J

        wr = T.w_rated
        a = np.array(
            [(f(wr + dw, b, v) - f(wr - dw, b, v)) / (2 * dw) for b, v in zip(beta0, grid)]
        )
        bb = np.array(
            [(f(wr, b + db, v) - f(wr, b - db, v)) / (2 * db) for b, v in zip(beta0, grid)]
        )
        bd = np.array(
            [(f(wr, b, v + dv) - f(wr, b, v - dv)) / (2 * dv) for b, v in zip(beta0, grid)]
        )
        return cls(np.asarray(grid, float), beta0, a, bb, bd)

    @property
    def N(self) -> int:
        return len(self.v0)

    def weights(self, v: float) -> np.ndarray:
        """h_i(v) = max(0, 1 - |v_s - v_0,i| / dv), v_s clipped to the grid (at most two rules)."""
        vs = min(max(v, self.v0[0]), self.v0[-1])
        return np.maximum(0.0, 1.0 - np.abs(vs - self.v0) / (self.v0[1] - self.v0[0]))

    def wind_from_pitch(self, beta: float) -> float:
        """Phi^-1: the wind whose equilibrium pitch is beta (piecewise linear, clipped)."""
        return float(np.interp(beta, self.beta0, self.v0))

    # the synthesis matrices of Table 2.1
    def ts_v(self) -> tuple[list, list, list]:
        """TS-v: A_i = a_i, B_i = b_i, D_i = b_d,i (scalars)."""
        return (
            [np.array([[a]]) for a in self.a],
            [np.array([[b]]) for b in self.b],
            [np.array([[d]]) for d in self.bd],
        )

    def ts_i(self) -> tuple[list, list, list]:
        """TS-I (2.54): x = [dw, x_I], A_i = [[a_i, 0], [1, 0]], B_i = [b_i; 0], D_i = [b_d,i; 0]."""
        return (
            [np.array([[a, 0.0], [1.0, 0.0]]) for a in self.a],
            [np.array([[b], [0.0]]) for b in self.b],
            [np.array([[d], [0.0]]) for d in self.bd],
        )

    def ts_obs(self, tau: float) -> list[np.ndarray]:
        """TS-obs (2.55): x = [dw, v], A_i = [[a_i, b_d,i], [0, -1/tau]]."""
        return [np.array([[a, d], [0.0, -1.0 / tau]]) for a, d in zip(self.a, self.bd)]


GRID = np.arange(14.0, 26.0)  # m/s
TAU_WIND = 4.0  # s, the observer's wind model (Section 4.3)


@lru_cache(maxsize=4)
def ts_model(torque: str = "constant_torque") -> TSModel:
    return TSModel.linearise(Turbine(torque=torque), GRID)
