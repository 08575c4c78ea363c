"""Chapter 6: two-link flexible arm (lumped links, this project's reconstruction of the book's
assumed-modes model, README.md#g1), composite NDO-SMC + backstepping control.

* ``ch06.s1`` / ``ch06.s2`` - the "book" ODE plant (lumped model, M and h from Pinocchio on the
  same MJCF), payload 0.145 / 0.3 kg, RK4 at the control step 2e-4 s (the book's controller is
  continuous; here it is sampled at the integration step, a slow test bounds the difference);
* ``ch06.s3`` - the same MJCF stepped by MuJoCo (RK4, 1e-4 s), the controller's model from
  Pinocchio; ``ch06.s4`` its N = 1 (one spring per link) variant;
* ``ch06.v1`` - vibration check: hold at 0 from an initial deflection, no disturbance;
* ``ch06.a-*`` - ablations (eps readings, fast part off, delta_bar = 0, where d enters).
The disturbance (6.64) d = 0.1 sin t enters kinematically, theta' = omega + d.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from controllers.computed_torque import ComputedTorqueGains
from controllers.ndo_smc_backstepping import CompositeFlexibleControl, CompositeGains
from controllers.pd import PDGains, PDGravity
from controllers.rigid_computed_torque import RigidComputedTorque

from ...challenges import PhysicalParameter, control_period, plant_parameters
from ...nominal import NominalModel
from ...plants import ForceChannel, MujocoPlant, OdePlant, Plant, PlantSpec, SignalGroup
from ...plants.base import Disturbance
from ...rig import Rig, Setup, View
from ...run import Run
from ...scenario import ControllerDef, ScenarioDef, register
from ...signals import Constant, SineWave, Trajectory, Zero
from .model import ArmParams, LumpedArmDynamics, mjcf_file, reference, tip_deflection

THETA0 = (0.1, 0.1)
DELTA0_V1 = (0.01, 0.0, 0.05, 0.0)
W_NAMES = ("d1", "d2")


@dataclass(frozen=True)
class ArmSettings:
    """The flexible arm's settings (MuJoCo and ODE alike). Each field's doc is its line in ``show``."""

    payload: float = field(
        default=0.145, metadata={"doc": "payload mass at the tip of link 2 (kg)", "minimum": 0.0}
    )
    N: int = field(
        default=2,
        metadata={
            "doc": "rigid segments per link (2: the book's 4 flexible coordinates)",
            "minimum": 1,
        },
    )
    control_dt: float = field(
        default=1e-4, metadata={"doc": "control period (s)", "minimum": 0.0, "exclusive": True}
    )
    physics_dt: float = field(
        default=1e-4,
        metadata={"doc": "MuJoCo timestep / ODE RK4 step (s)", "minimum": 0.0, "exclusive": True},
    )
    disturbance: str = field(
        default="kinematic",
        metadata={
            "doc": "where d = 0.1 sin t enters: kinematic (theta' = omega "
            "+ d), torque (matched variant) or none",
            "choices": ("kinematic", "torque", "none"),
        },
    )
    hold: bool = field(
        default=False,
        metadata={"doc": "V1: hold theta_d = 0 from theta(0) = 0 with an initial deflection"},
    )
    state_bound: float = field(
        default=100.0,
        metadata={"doc": "divergence bound on |state|", "minimum": 0.0, "exclusive": True},
    )


def params(s: ArmSettings) -> ArmParams:
    return ArmParams(N=s.N, payload=s.payload)


def _initial(p: ArmParams, hold: bool) -> np.ndarray:
    q0 = np.zeros(p.n)
    if hold:
        q0[p.flexible] = DELTA0_V1 if p.N == 2 else (DELTA0_V1[0], DELTA0_V1[2])
    else:
        q0[p.rigid] = THETA0
    return q0


def _disturbance(s: ArmSettings) -> Disturbance:
    if s.disturbance == "none" or s.hold:
        return Zero(W_NAMES)
    return SineWave(W_NAMES, (0.1, 0.1), (1.0, 1.0))  # (6.64): d = 0.1 sin t on both links


@dataclass(frozen=True)
class FlexibleArmContext:
    """What the chapter's controller factories get: the nominal (Pinocchio) model, the lumped
    arm's parameters and the control period. Every joint's position signal is its name, its
    rate ``<name>_dot``; the inputs are the hub torques ``tau1``, ``tau2``."""

    nominal: NominalModel
    params: ArmParams
    Ts: float

    @property
    def q_names(self) -> tuple[str, ...]:
        return tuple(self.params.joint_names())

    @property
    def v_names(self) -> tuple[str, ...]:
        return tuple(f"{j}_dot" for j in self.params.joint_names())


U_NAMES = ("tau1", "tau2")
#: what param.<name> scales in the ODE plant (a MuJoCo plant exposes its MJCF's parameters)
ODE_PARAMETERS = (
    PhysicalParameter("link1.mass", "m1", "kg", "mass of link 1"),
    PhysicalParameter("link2.mass", "m2", "kg", "mass of link 2"),
    PhysicalParameter("payload.mass", "payload", "kg", "tip payload"),
    PhysicalParameter("joint1.stiffness", "Ks1", "N*m/rad", "joint 1 stiffness Ks1"),
    PhysicalParameter("joint2.stiffness", "Ks2", "N*m/rad", "joint 2 stiffness Ks2"),
    PhysicalParameter("hub1.damping", "Beq1", "N*m*s/rad", "hub 1 viscous damping Beq1"),
    PhysicalParameter("hub2.damping", "Beq2", "N*m*s/rad", "hub 2 viscous damping Beq2"),
)
REFERENCE = Trajectory(("theta1d", "theta2d"), reference)  # (6.63)


def _setup(plant: Plant, p: ArmParams, nominal: NominalModel, s: ArmSettings) -> Setup:
    hold = s.hold
    ref = Constant(("theta1d", "theta2d"), (0.0, 0.0)) if hold else REFERENCE
    truth = {} if hold or s.disturbance == "none" else {"d": lambda t: np.full(2, 0.1 * np.sin(t))}
    rig = Rig(
        plant=plant,
        Ts=control_period(s.control_dt),
        horizon=3.0 if hold else 12.0,
        reference=ref,
        disturbance=_disturbance(s),
        state_bound=s.state_bound,
        truth=truth,
    )

    def derived(run: Run) -> dict[str, np.ndarray]:
        psi, w = tip_deflections(run, p)
        return {"psi1": psi[:, 0], "psi2": psi[:, 1], "w1": w[:, 0], "w2": w[:, 1]}

    view = View(
        tracking=[("y/theta1", "r/theta1d"), ("y/theta2", "r/theta2d")],
        derived=derived,
        derived_units={"psi1": "rad", "psi2": "rad", "w1": "m", "w2": "m"},
        panels=("signals/psi1", "signals/psi2", "signals/d_hat"),
    )
    return Setup(rig, FlexibleArmContext(nominal, p, rig.Ts), view)


def build_mujoco(s: ArmSettings) -> Setup:
    p = params(s)
    path = mjcf_file(p)
    kind = "qpos" if s.disturbance == "kinematic" else "qfrc"
    plant = MujocoPlant(
        path,
        physics_dt=s.physics_dt,
        qpos0=_initial(p, s.hold),
        disturbances=[
            ForceChannel(n, f"{kind}:theta{i}", "rad/s" if kind == "qpos" else "N*m")
            for i, n in enumerate(W_NAMES, 1)
        ],
    )
    return _setup(plant, p, NominalModel.from_mjcf(path), s)


def build_ode(s: ArmSettings) -> Setup:
    p = params(s)
    nominal = NominalModel.from_mjcf(mjcf_file(p))
    actual = plant_parameters(p)
    plant_model = nominal if actual == p else NominalModel.from_mjcf(mjcf_file(actual))
    dyn = LumpedArmDynamics(actual, plant_model, s.disturbance == "kinematic")
    names = tuple(p.joint_names())
    spec = PlantSpec(
        u=SignalGroup.of(("tau1", "tau2"), "N*m"),
        w=SignalGroup.of(W_NAMES, "rad/s" if s.disturbance == "kinematic" else "N*m"),
        y=SignalGroup(names + tuple(f"{j}_dot" for j in names), ("rad",) * p.n + ("rad/s",) * p.n),
        state=SignalGroup(
            names + tuple(f"{j}_dot" for j in names), ("rad",) * p.n + ("rad/s",) * p.n
        ),
    )
    x0 = np.concatenate([_initial(p, s.hold), np.zeros(p.n)])
    plant = OdePlant(spec, dyn.rhs, lambda t, x, u: x.copy(), x0, s.physics_dt)
    return _setup(plant, p, nominal, s)


def _composite(ctx: FlexibleArmContext, gains: CompositeGains) -> CompositeFlexibleControl:
    p = ctx.params
    return CompositeFlexibleControl(
        ctx.nominal,
        p.rigid,
        p.flexible,
        p.K_f,
        p.D_r,
        ctx.q_names,
        ctx.v_names,
        U_NAMES,
        ctx.Ts,
        gains,
    )


def _rigid_ct(ctx: FlexibleArmContext, gains: ComputedTorqueGains) -> RigidComputedTorque:
    p = ctx.params
    return RigidComputedTorque(
        ctx.nominal, p.rigid, p.flexible, p.D_r, ctx.q_names, ctx.v_names, U_NAMES, gains
    )


def _joint_pd(ctx: FlexibleArmContext, gains: PDGains) -> PDGravity:
    """PD on the hub angles only; no gravity in the horizontal plane."""
    return PDGravity(
        lambda q: np.zeros(2), ("theta1", "theta2"), ("theta1_dot", "theta2_dot"), U_NAMES, gains
    )


CONTROLLERS = (
    ControllerDef(
        "composite", "chapter 6: NDO-SMC (slow) + backstepping (fast)", CompositeGains, _composite
    ),
    ControllerDef(
        "rigid_ct",
        "baseline: rigid computed torque, flexibility ignored",
        ComputedTorqueGains,
        _rigid_ct,
    ),
    ControllerDef("joint_pd", "baseline: joint PD on the hub angles", PDGains, _joint_pd),
)
COMPARISON = ("composite", "composite:fast=false", "rigid_ct", "joint_pd")


def tip_deflections(run: Run, p: ArmParams) -> tuple[np.ndarray, np.ndarray]:
    """psi_1, psi_2 (rad), the angle of each link tip in its hub frame, and w_1, w_2 (m), its
    lateral offset, at every sample."""
    names = p.joint_names()
    psi, w = np.zeros((len(run.t), 2)), np.zeros((len(run.t), 2))
    for i, L in enumerate((p.L1, p.L2)):
        alphas = run.stack("state", [n for n in names if n.startswith(f"alpha{i + 1}")])
        psi[:, i], w[:, i] = tip_deflection(p, alphas, L)
    return psi, w


def figures_of_merit(run: Run) -> dict[str, float]:
    psi = np.abs(np.column_stack([run["signals/psi1"], run["signals/psi2"]]))
    u = run.stack("u", ["tau1", "tau2"])
    e = np.abs(run.stack("y", ["theta1", "theta2"]) - run.stack("r", ["theta1d", "theta2d"]))
    late = run.t >= min(2.0, run.t[-1] / 2)
    w = np.abs(np.column_stack([run["signals/w1"], run["signals/w2"]]))
    return {
        "peak_|psi1|_rad": float(psi[:, 0].max()),
        "peak_|psi2|_rad": float(psi[:, 1].max()),
        "peak_|w1|_mm": 1e3 * float(w[:, 0].max()),
        "peak_|w2|_mm": 1e3 * float(w[:, 1].max()),
        "late_|e|_rad": float(e[late].max()),
        "peak_|tau1|_Nm": float(np.abs(u[:, 0]).max()),
        "peak_|tau2|_Nm": float(np.abs(u[:, 1]).max()),
    }


VARIANTS = {
    "ch06.s1": (
        "S1: book ODE, payload 0.145 kg",
        build_ode,
        (("control_dt", 2e-4), ("physics_dt", 2e-4)),
    ),
    "ch06.s2": (
        "S2: book ODE, payload 0.3 kg",
        build_ode,
        (("control_dt", 2e-4), ("physics_dt", 2e-4), ("payload", 0.3)),
    ),
    "ch06.s3": ("S3: MuJoCo lumped arm, Pinocchio model", build_mujoco, ()),
    "ch06.s4": ("S4: MuJoCo, one spring per link (N = 1)", build_mujoco, (("N", 1),)),
    "ch06.v1": (
        "V1: vibration check, hold from an initial deflection",
        build_mujoco,
        (("hold", True),),
    ),
    "ch06.a-eps-joint": (
        "ablation: eps = 1/min k_ij (literal reading)",
        build_mujoco,
        (("eps_rule", "joint"), ("duration", 6.0)),
    ),
    "ch06.a-eps1": ("ablation: eps = 1", build_mujoco, (("eps", 1.0), ("duration", 6.0))),
    "ch06.a-fast-off": (
        "ablation: fast part off",
        build_mujoco,
        (("fast", False), ("duration", 6.0)),
    ),
    "ch06.a-no-quasi-steady": (
        "ablation: delta_bar = 0",
        build_mujoco,
        (("quasi_steady", False), ("duration", 6.0)),
    ),
    "ch06.a-torque-d": (
        "ablation: d as a joint torque",
        build_mujoco,
        (("disturbance", "torque"), ("duration", 6.0)),
    ),
    "ch06.a-no-d": (
        "ablation: no disturbance",
        build_mujoco,
        (("disturbance", "none"), ("duration", 6.0)),
    ),
}
for _name, (_doc, _build, _defaults) in VARIANTS.items():
    register(
        ScenarioDef(
            name=_name,
            doc=f"ch06 {_doc}",
            chapter="ch06",
            params=ArmSettings,
            build=_build,
            controllers=CONTROLLERS,
            default_controller="composite",
            comparison=COMPARISON,
            defaults=_defaults,
            metrics=figures_of_merit,
            parameters=ODE_PARAMETERS if _build is build_ode else (),
        )
    )
