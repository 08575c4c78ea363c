"""Chapter 7: three-DOF arm, adaptive global SMC (see README.md beside this file).

* ``ch07.book`` - the book's ODE plant (formula model + ΔB, Δn, friction, τ1) with the same
  formula model as the controller's nominal B0, n0; fixed step h = control period, RK4.
* ``ch07.mujoco`` - the MJCF arm (armature kr^2 Im, joint damping fd, frictionloss fs) stepped
  by MuJoCo; τ1 through named ``qfrc`` channels, Δn (and optionally ΔB q̈ from the previous step)
  as a plant-side model error; the controller's B0, n0 from Pinocchio built from the same MJCF.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from controllers.adaptive_global_smc import AdaptiveGlobalSMC, AdaptiveGlobalSMCGains
from controllers.smc import SlidingModeControl, SMCGains

from ...challenges import PhysicalParameter, control_period, plant_parameters
from ...nominal import Mismatch, NominalModel
from ...plants import ForceChannel, MujocoPlant, OdePlant, Plant, PlantSpec, SignalGroup
from ...plants.base import Disturbance
from ...rig import Rig, Setup, View
from ...robot import BASELINES, RigidModel, RobotContext
from ...scenario import ControllerDef, ScenarioDef, register
from ...signals import Sinusoid, TimeFunction, Zero
from .model import (
    MODELS,
    Arm3BookDynamics,
    Arm3Formula,
    Arm3Params,
    MujocoModelError,
    Perturbations,
    mjcf_file,
    tau1,
)

Q0 = (-0.1, -0.3, 0.2)  # book
#: what param.<name> scales in the book's ODE plant (the MuJoCo arm exposes its MJCF's)
BOOK_PARAMETERS = (
    *(
        PhysicalParameter(f"{part}{i}.{attr}", f"{field}{i}", unit, f"{doc} {i}")
        for i in (1, 2, 3)
        for part, attr, field, unit, doc in (
            ("link", "mass", "ml", "kg", "mass of link"),
            ("link", "inertia", "Il", "kg*m^2", "inertia of link"),
            ("motor", "mass", "mm", "kg", "mass of motor"),
            ("motor", "inertia", "Im", "kg*m^2", "rotor inertia of motor"),
        )
    ),
    PhysicalParameter("joints.viscous_friction", "fd", "N*m*s/rad", "viscous friction fd"),
    PhysicalParameter("joints.coulomb_friction", "fs", "N*m", "Coulomb friction fs"),
)
HORIZON = 12.0  # Figs 7.2, 7.3, 7.5
W_NAMES = ("tau_d1", "tau_d2", "tau_d3")
Q_SENSORS, V_SENSORS = ("q1", "q2", "q3"), ("q1_dot", "q2_dot", "q3_dot")
U_NAMES = ("u1", "u2", "u3")
REFERENCE = Sinusoid(
    ("q1d", "q2d", "q3d"), (0.4, 0.35, 0.3), (2.0, 2.0, 2.0), phase=(np.pi / 2, 0.0, 0.0)
)  # qd = [0.4 cos 2t, 0.35 sin 2t, 0.3 sin 2t]


@dataclass(frozen=True)
class ArmSettings:
    """The settings every chapter-7 arm scenario shares. Each field's doc is its line in ``show``."""

    kr: float = field(
        default=100.0,
        metadata={
            "doc": "gear ratio of every joint (assumed: the book gives none)",
            "minimum": 0.0,
            "exclusive": True,
        },
    )
    friction: bool = field(
        default=True, metadata={"doc": "viscous fd and Coulomb fs friction in the plant"}
    )
    tau1: bool = field(
        default=True, metadata={"doc": "external disturbance τ1(t) on all three joints"}
    )
    dn: bool = field(default=True, metadata={"doc": "Δn(q, q̇) in the plant"})
    state_bound: float = field(
        default=1e3,
        metadata={"doc": "divergence bound on |state|", "minimum": 0.0, "exclusive": True},
    )


@dataclass(frozen=True)
class BookArmSettings(ArmSettings):
    """The book-formula arm's settings (ch07.book). Each field's doc is its line in ``show``."""

    model: str = field(
        default="consistent",
        metadata={"doc": "formula model of plant and nominal", "choices": MODELS},
    )
    rotor_cross: bool = field(
        default=True, metadata={"doc": "keep the kr*Im rotor couplings (consistent model only)"}
    )
    h: float = field(
        default=1e-3,
        metadata={"doc": "control period = RK4 step (s)", "minimum": 0.0, "exclusive": True},
    )
    dB: bool = field(default=True, metadata={"doc": "ΔB(q) q̈ in the plant"})


@dataclass(frozen=True)
class MujocoArmSettings(ArmSettings):
    """The MuJoCo arm's settings (ch07.mujoco). Each field's doc is its line in ``show``."""

    control_hz: float = field(
        default=1000.0, metadata={"doc": "control rate (Hz)", "minimum": 0.0, "exclusive": True}
    )
    physics_dt: float = field(
        default=1e-3, metadata={"doc": "MuJoCo timestep (s)", "minimum": 0.0, "exclusive": True}
    )
    mismatch: float = field(
        default=1.0,
        metadata={
            "doc": "nominal masses and inertias / plant's (Pinocchio model)",
            "minimum": 0.0,
            "exclusive": True,
        },
    )
    use_dB: bool = field(
        default=False, metadata={"doc": "add -ΔB(q) q̈ with the previous step's q̈ (README#mujoco)"}
    )


def _disturbance(s: ArmSettings) -> Disturbance:
    if not s.tau1:
        return Zero(W_NAMES)

    def applied(t: float) -> np.ndarray:
        v = -tau1(t)  # the torque the disturbance applies is -τ1 on every joint
        return np.array((v, v, v))

    return TimeFunction(W_NAMES, applied)


def _common(plant: Plant, nominal: RigidModel, s: ArmSettings, Ts: float) -> Setup:
    rig = Rig(
        plant=plant,
        Ts=Ts,
        horizon=HORIZON,
        reference=REFERENCE,
        disturbance=_disturbance(s),
        state_bound=s.state_bound,
    )
    view = View(
        tracking=[(f"y/q{i}", f"r/q{i}d") for i in (1, 2, 3)],
        ghost={f"q{i}": f"r/q{i}d" for i in (1, 2, 3)},
    )
    return Setup(rig, RobotContext(nominal, Ts, Q_SENSORS, V_SENSORS, U_NAMES), view)


def build_book(s: BookArmSettings) -> Setup:
    params = Arm3Params(kr=s.kr)
    nominal = Arm3Formula(params, s.model, s.rotor_cross)
    actual = plant_parameters(params)
    formula = nominal if actual == params else Arm3Formula(actual, s.model, s.rotor_cross)
    dyn = Arm3BookDynamics(formula, Perturbations(s.friction, s.tau1, s.dB, s.dn))
    names = ("q1", "q2", "q3")
    spec = PlantSpec(
        u=SignalGroup.of(U_NAMES, "N*m"),
        w=SignalGroup.of(W_NAMES, "N*m"),
        y=SignalGroup(Q_SENSORS + V_SENSORS, ("rad",) * 3 + ("rad/s",) * 3),
        state=SignalGroup(names + tuple(f"{n}_dot" for n in names), ("rad",) * 3 + ("rad/s",) * 3),
        truth=SignalGroup(("D",), ("rad/s^2",)),
    )
    h = s.h
    plant = OdePlant(
        spec,
        dyn.rhs,
        lambda t, x, u: x.copy(),
        np.array(Q0 + (0.0,) * 3),
        h,
        truth=lambda t, X, U, W: {
            "D": np.array([dyn.lumped_D(x, u, w) for x, u, w in zip(X, U, W)])
        },
    )
    return _common(plant, nominal, s, control_period(h))


def build_mujoco(s: MujocoArmSettings) -> Setup:
    path = mjcf_file(s.kr)
    model_error = [MujocoModelError(s.dn, s.use_dB)] if (s.dn or s.use_dB) else []
    plant = MujocoPlant(
        path,
        physics_dt=s.physics_dt,
        qpos0=Q0,
        disturbances=[ForceChannel(n, f"qfrc:q{i}", "N*m") for i, n in enumerate(W_NAMES, 1)],
        perturbations=model_error,
    )
    if not s.friction:
        for j in ("q1", "q2", "q3"):
            plant.set_joint_damping(j, 0.0)
            plant.set_joint_frictionloss(j, 0.0)
    nominal = NominalModel.from_mjcf(path, Mismatch(mass_scale=s.mismatch))
    return _common(plant, nominal, s, control_period(1.0 / s.control_hz))


def _agsmc(ctx: RobotContext, gains: AdaptiveGlobalSMCGains) -> AdaptiveGlobalSMC:
    nom = ctx.nominal
    return AdaptiveGlobalSMC(nom.M, nom.bias, ctx.q_names, ctx.v_names, ctx.u_names, ctx.Ts, gains)


def _smc(ctx: RobotContext, gains: SMCGains) -> SlidingModeControl:
    nom = ctx.nominal
    return SlidingModeControl(nom.M, nom.bias, ctx.q_names, ctx.v_names, ctx.u_names, gains)


CONTROLLERS = (
    ControllerDef(
        "agsmc", "chapter 7: adaptive global SMC (presets P1-P4)", AdaptiveGlobalSMCGains, _agsmc
    ),
    ControllerDef("smc", "baseline: plain reaching-phase SMC, fixed gain", SMCGains, _smc),
    BASELINES[0],  # computed torque
)
COMPARISON = ("agsmc:preset=P1", "agsmc:preset=P2", "agsmc:preset=P3", "smc", "computed_torque")
register(
    ScenarioDef(
        name="ch07.book",
        parameters=BOOK_PARAMETERS,
        doc="ch07: 3-DOF arm, book ODE plant, adaptive global SMC",
        chapter="ch07",
        params=BookArmSettings,
        build=build_book,
        controllers=CONTROLLERS,
        default_controller="agsmc",
        comparison=COMPARISON,
    )
)
PRINTED_LAW = (
    "The book's printed law is --set preset=P1: it does not track (max |e| about "
    "0.14 rad on [4, 12] s here; chapters/ch07_manipulator/README.md#g4). The default "
    "P2 is this project's per-joint reconstruction."
)
register(
    ScenarioDef(
        name="ch07.mujoco",
        doc="ch07: 3-DOF arm in MuJoCo, Pinocchio nominal model (P2 by default)",
        chapter="ch07",
        params=MujocoArmSettings,
        build=build_mujoco,
        controllers=CONTROLLERS,
        default_controller="agsmc",
        comparison=COMPARISON,
        defaults=(("preset", "P2"),),
        note=PRINTED_LAW,
    )
)
