"""Proof scenario of the core: a double pendulum as an MJCF plant (``demo.pendulum.mujoco``)
and as an ODE plant with the same parameters (``demo.pendulum.ode``); the controllers get their
model from Pinocchio, built from the same MJCF, and run on either plant through one loop."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..claims import Claim, Outcome, declare
from ..figures import plot_overlay
from ..run import Run
from ..scenario import Scenario
from ..nominal import Mismatch, NominalModel
from ..plants import ForceChannel, MujocoPlant, OdePlant, PlantSpec, SignalGroup
from ..robot import BASELINES, robot_context
from ..scenario import ScenarioDef, Setting, Setup, register
from ..signals import GaussianNoise, Pulse, Sensors, Sinusoid

MJCF = "demo_double_pendulum.xml"
JOINTS = ("q1", "q2")
Q0 = np.array([-np.pi / 2, 0.0])  # hanging straight down


@dataclass(frozen=True)
class DoublePendulum:
    """Two links in the vertical plane (gravity -y): link i has mass m_i, centre of mass at l_i
    from its joint, inertia I_i about it; a1 is the length of link 1. Same numbers as the MJCF."""

    m1: float = 1.0
    m2: float = 0.8
    a1: float = 0.5
    l1: float = 0.25
    l2: float = 0.2
    I1: float = 0.02
    I2: float = 0.01
    g: float = 9.81
    damping: float = 0.0

    def M(self, q: np.ndarray) -> np.ndarray:
        """Lagrangian inertia matrix."""
        c2 = np.cos(q[1])
        b22 = self.I2 + self.m2 * self.l2 ** 2
        b12 = b22 + self.m2 * self.a1 * self.l2 * c2
        b11 = (self.I1 + self.m1 * self.l1 ** 2 + b22 + self.m2 * self.a1 ** 2
               + 2 * self.m2 * self.a1 * self.l2 * c2)
        return np.array([[b11, b12], [b12, b22]])

    def bias(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Coriolis/centrifugal plus gravity torques C(q, q̇) q̇ + g(q)."""
        h = self.m2 * self.a1 * self.l2 * np.sin(q[1])
        c1, c12 = np.cos(q[0]), np.cos(q[0] + q[1])
        cor = np.array([-h * (2 * v[0] * v[1] + v[1] ** 2), h * v[0] ** 2])
        grav = np.array([(self.m1 * self.l1 + self.m2 * self.a1) * self.g * c1
                         + self.m2 * self.l2 * self.g * c12, self.m2 * self.l2 * self.g * c12])
        return cor + grav

    def rhs(self, t: float, x: np.ndarray, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """x = [q, q̇]: M(q) q̈ = u + w - C q̇ - g - damping q̇."""
        q, v = x[:2], x[2:]
        qdd = np.linalg.solve(self.M(q), u + w - self.bias(q, v) - self.damping * v)
        return np.concatenate([v, qdd])


SETTINGS = (
    Setting("Ts", 0.01, "control period (s)", minimum=0.0, exclusive=True),
    Setting("physics_dt", 0.001, "MuJoCo step / ODE RK4 step (s)", minimum=0.0, exclusive=True),
    Setting("damping", 0.0, "joint viscous damping in the plant (N*m*s/rad)", minimum=0.0),
    Setting("mass_scale", 1.0, "nominal model masses / plant masses (mismatch)", minimum=0.0,
            exclusive=True),
    Setting("push", 0.0, "torque pulse on both joints at t = 1 s for 0.1 s (N*m)"),
    Setting("noise_std", 0.0, "std of the joint sensor noise (rad, rad/s)", minimum=0.0),
    Setting("state_bound", 1e3, "divergence bound on |state|", minimum=0.0, exclusive=True),
)


def _common(plant, s: dict) -> Setup:
    nominal = NominalModel.from_mjcf(MJCF, Mismatch(mass_scale=float(s["mass_scale"])))
    ctx = robot_context(plant, nominal, ["q1", "q2"], ["q1_dot", "q2_dot"])
    sensors = Sensors()
    if s["noise_std"] > 0:
        rng = np.random.default_rng(np.random.SeedSequence(int(s["seed"])))
        sensors = Sensors(noise=GaussianNoise(np.full(4, float(s["noise_std"])), rng))
    return Setup(
        plant=plant,
        reference=Sinusoid(("q1d", "q2d"), (0.4, 0.3), (1.5, 2.0), offset=tuple(Q0)),
        reference_names=("q1d", "q2d"),
        Ts=float(s["Ts"]), horizon=5.0, context=ctx,
        disturbance=Pulse(("tau_d1", "tau_d2"), (s["push"], s["push"]), 1.0, 0.1),
        sensors=sensors, state_bound=float(s["state_bound"]),
        tracking=[("y/q1", "r/q1d"), ("y/q2", "r/q2d")],
        ghost={"q1": "r/q1d", "q2": "r/q2d"},
    )


def build_mujoco(s: dict) -> Setup:
    plant = MujocoPlant(MJCF, physics_dt=float(s["physics_dt"]), qpos0=Q0,
                        disturbances=[ForceChannel("tau_d1", "qfrc:q1", "N*m"),
                                      ForceChannel("tau_d2", "qfrc:q2", "N*m")])
    for j in JOINTS:
        plant.set_joint_damping(j, float(s["damping"]))
    return _common(plant, s)


def build_ode(s: dict) -> Setup:
    model = DoublePendulum(damping=float(s["damping"]))
    spec = PlantSpec(u=SignalGroup.of(("tau1", "tau2"), "N*m"),
                     w=SignalGroup.of(("tau_d1", "tau_d2"), "N*m"),
                     y=SignalGroup(("q1", "q2", "q1_dot", "q2_dot"), ("rad",) * 2 + ("rad/s",) * 2),
                     state=SignalGroup(("q1", "q2", "q1_vel", "q2_vel"),
                                       ("rad",) * 2 + ("rad/s",) * 2))
    plant = OdePlant(spec, model.rhs, lambda t, x, u: x.copy(), np.concatenate([Q0, [0, 0]]),
                     step=float(s["physics_dt"]))
    return _common(plant, s)


for _name, _build, _doc in (
        ("demo.pendulum.mujoco", build_mujoco, "proof: double pendulum, MJCF plant, Pinocchio model"),
        ("demo.pendulum.ode", build_ode, "proof: double pendulum, ODE plant with the same parameters")):
    register(ScenarioDef(_name, _doc, "demo", SETTINGS, _build, BASELINES, "computed_torque"))


# ------------------------------------------------------------------------------------ claims
def _max_state_gap(runs: dict[str, Run]) -> Outcome:
    a, b = runs["mujoco"], runs["ode"]
    gap = max(float(np.max(np.abs(a.arrays["state"][n] - b.arrays["state"][n])))
              for n in a.arrays["state"])
    return Outcome(f"max |x_mujoco - x_ode| = {gap:.2e}", gap < 1e-9)


def _tracks(runs: dict[str, Run]) -> Outcome:
    run = runs["mujoco"]
    late = run.t >= 3.0
    err = float(np.max(np.abs(run["signals/e"][late])))
    return Outcome(f"max |e| on [3, 5] s = {err:.2e} rad", err < 5e-3)


def _overlay(runs: dict[str, Run], path: Path) -> Path:
    return plot_overlay(runs, ["state/q1", "state/q2", "u/tau1", "u/tau2"], path,
                        "double pendulum: MuJoCo against the ODE plant")


_PAIR = (("mujoco", Scenario("demo.pendulum.mujoco", "computed_torque")),
         ("ode", Scenario("demo.pendulum.ode", "computed_torque")))
declare("demo", Claim("D1", "MuJoCo (RK4, 1 ms) and the ODE plant (RK4, 1 ms) give the same "
                            "closed loop", None, _PAIR, _max_state_gap, _overlay))
declare("demo", Claim("D2", "computed torque on the exact Pinocchio model, sampled at "
                            "100 Hz, tracks within 5e-3 rad after 3 s", None, _PAIR[:1], _tracks))
