"""Proof scenario of the core: a double pendulum as an MJCF plant (``demo.pendulum.mujoco``)
and as an ODE plant with the same parameters (``demo.pendulum.ode``); the controllers get their
model from Pinocchio, built from the same MJCF, and run on either plant through one loop."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...challenges import PhysicalParameter, control_period, plant_parameters
from ...nominal import Mismatch, NominalModel
from ...plants import ForceChannel, MujocoPlant, OdePlant, Plant, PlantSpec, SignalGroup
from ...rig import Rig, Setup, View
from ...robot import BASELINES, RobotContext
from ...scenario import ScenarioDef, register
from ...signals import GaussianNoise, Pulse, Sensors, Sinusoid
from . import scalar_loop  # noqa: F401 (registers demo.scalar)
from .model import JOINTS, MJCF, Q0, DoublePendulum


@dataclass(frozen=True)
class PendulumSettings:
    """The double pendulum's settings (MuJoCo and ODE alike). Each field's doc is its line in ``show``."""

    Ts: float = field(
        default=0.01, metadata={"doc": "control period (s)", "minimum": 0.0, "exclusive": True}
    )
    physics_dt: float = field(
        default=0.001,
        metadata={"doc": "MuJoCo step / ODE RK4 step (s)", "minimum": 0.0, "exclusive": True},
    )
    damping: float = field(
        default=0.0,
        metadata={"doc": "joint viscous damping in the plant (N*m*s/rad)", "minimum": 0.0},
    )
    mass_scale: float = field(
        default=1.0,
        metadata={
            "doc": "nominal model masses / plant masses (mismatch)",
            "minimum": 0.0,
            "exclusive": True,
        },
    )
    push: float = field(
        default=0.0, metadata={"doc": "torque pulse on both joints at t = 1 s for 0.1 s (N*m)"}
    )
    noise_std: float = field(
        default=0.0, metadata={"doc": "std of the joint sensor noise (rad, rad/s)", "minimum": 0.0}
    )
    state_bound: float = field(
        default=1e3,
        metadata={"doc": "divergence bound on |state|", "minimum": 0.0, "exclusive": True},
    )


#: what param.<name> scales in the ODE plant (the MuJoCo plant exposes its MJCF's)
ODE_PARAMETERS = tuple(
    PhysicalParameter(f"link{i}.{attr}", f"{field}{i}", unit, f"{doc} {i}")
    for i in (1, 2)
    for attr, field, unit, doc in (
        ("mass", "m", "kg", "mass of link"),
        ("inertia", "I", "kg*m^2", "inertia of link about its centre of mass"),
    )
)


def _common(plant: Plant, s: PendulumSettings) -> Setup:
    nominal = NominalModel.from_mjcf(MJCF, Mismatch(mass_scale=s.mass_scale))
    noise = GaussianNoise(np.full(4, s.noise_std)) if s.noise_std > 0 else None
    rig = Rig(
        plant=plant,
        Ts=control_period(s.Ts),
        horizon=5.0,
        reference=Sinusoid(("q1d", "q2d"), (0.4, 0.3), (1.5, 2.0), offset=tuple(Q0)),
        disturbance=Pulse(("tau_d1", "tau_d2"), (s.push, s.push), 1.0, 0.1),
        sensors=Sensors(noise=noise),
        state_bound=s.state_bound,
    )
    context = RobotContext(nominal, rig.Ts, ("q1", "q2"), ("q1_dot", "q2_dot"), ("tau1", "tau2"))
    view = View(
        tracking=[("y/q1", "r/q1d"), ("y/q2", "r/q2d")], ghost={"q1": "r/q1d", "q2": "r/q2d"}
    )
    return Setup(rig, context, view)


def build_mujoco(s: PendulumSettings) -> Setup:
    plant = MujocoPlant(
        MJCF,
        physics_dt=s.physics_dt,
        qpos0=Q0,
        disturbances=[
            ForceChannel("tau_d1", "qfrc:q1", "N*m"),
            ForceChannel("tau_d2", "qfrc:q2", "N*m"),
        ],
    )
    for j in JOINTS:
        plant.set_joint_damping(j, s.damping)
    return _common(plant, s)


def build_ode(s: PendulumSettings) -> Setup:
    model = plant_parameters(DoublePendulum(damping=s.damping))
    spec = PlantSpec(
        u=SignalGroup.of(("tau1", "tau2"), "N*m"),
        w=SignalGroup.of(("tau_d1", "tau_d2"), "N*m"),
        y=SignalGroup(("q1", "q2", "q1_dot", "q2_dot"), ("rad",) * 2 + ("rad/s",) * 2),
        state=SignalGroup(("q1", "q2", "q1_dot", "q2_dot"), ("rad",) * 2 + ("rad/s",) * 2),
    )
    plant = OdePlant(
        spec,
        model.rhs,
        lambda t, x, u: x.copy(),
        np.concatenate([Q0, [0, 0]]),
        step=s.physics_dt,
    )
    return _common(plant, s)


for _name, _build, _doc in (
    ("demo.pendulum.mujoco", build_mujoco, "proof: double pendulum, MJCF plant, Pinocchio model"),
    ("demo.pendulum.ode", build_ode, "proof: double pendulum, ODE plant with the same parameters"),
):
    register(
        ScenarioDef(
            name=_name,
            doc=_doc,
            chapter="demo",
            params=PendulumSettings,
            build=_build,
            controllers=BASELINES,
            default_controller="computed_torque",
            parameters=ODE_PARAMETERS if _build is build_ode else (),
        )
    )
