"""Chapter 5 on the MuJoCo robot: the chained-form controller (or a baseline giving desired
velocities) turned into wheel torques through the Pinocchio reduced dynamics (chapters/ch05_mobile_robot/README.md).

Measured: chassis position and quaternion (world), wheel encoder rates. Odometry gives
v = r (phi_R' + phi_L')/2 and omega = r (phi_R' - phi_L')/b (relative to the ground the wheels
roll on); (5.31c) gives the chained state. The chained controller returns (v1, v2); with
(5.Ea) the demanded accelerations are omega' = v1, v' = v2 + x3'_hat u1 + x3 v1, so
eta' = ((v' + b/2 omega')/r, (v' - b/2 omega')/r) and tau = M_red eta' + h_red(eta), clipped.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from math import cos, sin
from typing import Protocol

import numpy as np

from obs_mujoco.rotations import unwrap, yaw
from obs_mujoco.unicycle import from_chained, to_chained

from .base import Controller
from .recursive_tsmc import RecursiveTSMC, ReferenceModel

TAU_MAX = 3.0
#: what both controllers read: chassis position (x, y), chassis quaternion (w, x, y, z) and the
#: right and left wheel rates
READS = (
    "chassis_pos_0",
    "chassis_pos_1",
    "chassis_quat_0",
    "chassis_quat_1",
    "chassis_quat_2",
    "chassis_quat_3",
    "wR",
    "wL",
)
COMMANDS = ("tau_R", "tau_L")


class WheelDynamics(Protocol):
    """The robot's reduced (rolling, no-slip) dynamics on the nominal model."""

    r: float  # wheel radius (m)
    b: float  # track (m)

    def torques(self, eta_dot: np.ndarray, eta: np.ndarray) -> np.ndarray: ...
    def wheel_rates(self, v: float, omega: float) -> np.ndarray: ...


class _Odometry:
    """Pose with an unwrapped yaw, and (v, omega) from the wheel encoders (``READS`` order)."""

    def __init__(self, r: float, b: float) -> None:
        self.theta, self.r, self.b = 0.0, r, b

    def __call__(
        self, y: np.ndarray, first: bool = False
    ) -> tuple[float, float, float, float, float]:
        raw = yaw(y[2:6])
        self.theta = raw if first else unwrap(self.theta, raw)
        wR, wL = y[6], y[7]
        return (
            float(y[0]),
            float(y[1]),
            self.theta,
            self.r * (wR + wL) / 2,
            self.r * (wR - wL) / self.b,
        )


class ChainedTorqueAdapter(Controller):
    """Drives the robot with a chained-form controller (``RecursiveTSMC``)."""

    signal_units = {"tau_R": "N*m", "tau_L": "N*m"}
    reads, commands = READS, COMMANDS

    def __init__(self, inner: RecursiveTSMC, reduced: WheelDynamics) -> None:
        self.inner, self.reduced = inner, reduced
        self.odometry = _Odometry(reduced.r, reduced.b)
        self._out: dict[str, float] = {}

    def reset(self, t0: float, y0: np.ndarray, r0: np.ndarray) -> None:
        chained = to_chained(*self.odometry(y0, first=True))
        self.inner.reset(t0, chained, r0)

    def __call__(self, t: float, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        px, py, th, v, om = self.odometry(y)
        x = to_chained(px, py, th, v, om)
        v1, v2 = self.inner(t, x, r)
        s = self.inner.signals()
        u1, x3 = x[3], x[2]
        omega_dot = v1
        v_dot = v2 + s["x3_dot_hat"] * u1 + x3 * v1  # (5.Ea)
        eta_dot = self.reduced.wheel_rates(v_dot, omega_dot)
        tau = np.clip(self.reduced.torques(eta_dot, np.array([y[6], y[7]])), -TAU_MAX, TAU_MAX)
        xd = self.inner.reference.xd
        ref_x, ref_y, _ = from_chained(*xd)
        self._out = dict(s, u1=u1, u2=x[4], v_odo=v, omega_odo=om, ref_x=ref_x, ref_y=ref_y)
        return tau

    def signals(self) -> dict[str, float]:
        return self._out


@dataclass(frozen=True)
class KanayamaGains:
    """Kanayama et al. (1990) tracking gains, and the wheel-speed loop bandwidth."""

    Kx: float = field(default=3.0, metadata={"doc": "longitudinal gain (1/s)", "minimum": 0.0})
    Ky: float = field(default=20.0, metadata={"doc": "lateral gain (1/m^2)", "minimum": 0.0})
    Kth: float = field(default=6.0, metadata={"doc": "heading gain (1/m)", "minimum": 0.0})
    k_wheel: float = field(default=30.0, metadata={"doc": "wheel-speed loop (1/s)", "minimum": 0.0})


class KanayamaTracker(Controller):
    """Baseline: Kanayama's unicycle tracker on the same reference path, then a wheel-speed loop
    through the reduced dynamics. With the pose error (e_x, e_y, e_th) in the robot frame:
        v = v_r cos e_th + Kx e_x,  omega = omega_r + v_r (Ky e_y + Kth sin e_th)
    and tau = M_red k_wheel (eta(v, omega) - eta) + h_red(eta)."""

    signal_units = {"e_x": "m", "e_y": "m", "e_th": "rad"}
    reads, commands = READS, COMMANDS

    def __init__(
        self, reference: ReferenceModel, reduced: WheelDynamics, Ts: float, gains: KanayamaGains
    ) -> None:
        self.reference, self.reduced, self.Ts, self.g = reference, reduced, Ts, gains
        self.odometry = _Odometry(reduced.r, reduced.b)
        self._out: dict[str, float] = {}

    def reset(self, t0: float, y0: np.ndarray, r0: np.ndarray) -> None:
        self.reference.reset()
        self.odometry(y0, first=True)

    def __call__(self, t: float, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        px, py, th, _, _ = self.odometry(y)
        xd = self.reference.xd
        u1d, u2d = self.reference.inputs(t)
        xr, yr, thr = from_chained(*xd)
        v_r, om_r = u2d[0] + xd[2] * u1d[0], u1d[0]  # (5.31c) inverse map
        c, s = cos(th), sin(th)
        ex, ey = c * (xr - px) + s * (yr - py), -s * (xr - px) + c * (yr - py)
        eth = thr - th
        g = self.g
        v = v_r * cos(eth) + g.Kx * ex
        om = om_r + v_r * (g.Ky * ey + g.Kth * sin(eth))
        eta = np.array([y[6], y[7]])
        tau = self.reduced.torques(g.k_wheel * (self.reduced.wheel_rates(v, om) - eta), eta)
        x = to_chained(px, py, th, 0.0, 0.0)
        self._out = {
            "e_x": ex,
            "e_y": ey,
            "e_th": eth,
            "x1e": th - xd[0],
            "x2e": x[1] - xd[1],
            "x3e": x[2] - xd[2],
            "ref_x": xr,
            "ref_y": yr,
        }
        self.reference.advance(t, self.Ts)
        return np.clip(tau, -TAU_MAX, TAU_MAX)

    def signals(self) -> dict[str, float]:
        return self._out
