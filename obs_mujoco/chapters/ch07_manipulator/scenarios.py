"""Chapter 7: three-DOF arm, adaptive global SMC (see README.md beside this file).

* ``ch07.book`` - the book's ODE plant (formula model + ΔB, Δn, friction, τ1) with the same
  formula model as the controller's nominal B0, n0; fixed step h = control period, RK4.
* ``ch07.mujoco`` - the MJCF arm (armature kr^2 Im, joint damping fd, frictionloss fs) stepped
  by MuJoCo; τ1 through named ``qfrc`` channels, Δn (and optionally ΔB q̈ from the previous step)
  as a plant-side model error; the controller's B0, n0 from Pinocchio built from the same MJCF.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from controllers.adaptive_global_smc import AdaptiveGlobalSMC, AdaptiveGlobalSMCGains
from controllers.smc import SlidingModeControl, SMCGains

from ...nominal import Mismatch, NominalModel
from ...plants import ForceChannel, MujocoPlant, OdePlant, Plant, PlantSpec, SignalGroup
from ...plants.base import Disturbance
from ...rig import Rig, Setup, View
from ...robot import BASELINES, RigidModel, RobotContext
from ...scenario import ControllerDef, ScenarioDef, Setting, register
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
HORIZON = 12.0  # Figs 7.2, 7.3, 7.5
W_NAMES = ("tau_d1", "tau_d2", "tau_d3")
Q_SENSORS, V_SENSORS = ("q1", "q2", "q3"), ("q1_dot", "q2_dot", "q3_dot")
U_NAMES = ("u1", "u2", "u3")
REFERENCE = Sinusoid(
    ("q1d", "q2d", "q3d"), (0.4, 0.35, 0.3), (2.0, 2.0, 2.0), phase=(np.pi / 2, 0.0, 0.0)
)  # qd = [0.4 cos 2t, 0.35 sin 2t, 0.3 sin 2t]

COMMON = (
    Setting(
        "kr",
        100.0,
        "gear ratio of every joint (assumed: the book gives none)",
        minimum=0.0,
        exclusive=True,
    ),
    Setting("friction", True, "viscous fd and Coulomb fs friction in the plant"),
    Setting("tau1", True, "external disturbance τ1(t) on all three joints"),
    Setting("dn", True, "Δn(q, q̇) in the plant"),
    Setting("state_bound", 1e3, "divergence bound on |state|", minimum=0.0, exclusive=True),
)
BOOK_SETTINGS = COMMON + (
    Setting("model", "consistent", "formula model of plant and nominal", choices=MODELS),
    Setting("rotor_cross", True, "keep the kr*Im rotor couplings (consistent model only)"),
    Setting("h", 1e-3, "control period = RK4 step (s)", minimum=0.0, exclusive=True),
    Setting("dB", True, "ΔB(q) q̈ in the plant"),
)
MUJOCO_SETTINGS = COMMON + (
    Setting("control_hz", 1000.0, "control rate (Hz)", minimum=0.0, exclusive=True),
    Setting("physics_dt", 1e-3, "MuJoCo timestep (s)", minimum=0.0, exclusive=True),
    Setting(
        "mismatch",
        1.0,
        "nominal masses and inertias / plant's (Pinocchio model)",
        minimum=0.0,
        exclusive=True,
    ),
    Setting("use_dB", False, "add -ΔB(q) q̈ with the previous step's q̈ (README#mujoco)"),
)


def _disturbance(s: dict[str, Any]) -> Disturbance:
    if not s["tau1"]:
        return Zero(W_NAMES)

    def applied(t: float) -> np.ndarray:
        v = -tau1(t)  # the torque the disturbance applies is -τ1 on every joint
        return np.array((v, v, v))

    return TimeFunction(W_NAMES, applied)


def _common(plant: Plant, nominal: RigidModel, s: dict[str, Any], Ts: float) -> Setup:
    rig = Rig(
        plant=plant,
        Ts=Ts,
        horizon=HORIZON,
        reference=REFERENCE,
        disturbance=_disturbance(s),
        state_bound=float(s["state_bound"]),
    )
    view = View(
        tracking=[(f"y/q{i}", f"r/q{i}d") for i in (1, 2, 3)],
        ghost={f"q{i}": f"r/q{i}d" for i in (1, 2, 3)},
    )
    return Setup(rig, RobotContext(nominal, Ts, Q_SENSORS, V_SENSORS, U_NAMES), view)


def build_book(s: dict[str, Any]) -> Setup:
    nominal = Arm3Formula(Arm3Params(kr=float(s["kr"])), str(s["model"]), bool(s["rotor_cross"]))
    dyn = Arm3BookDynamics(
        nominal, Perturbations(bool(s["friction"]), bool(s["tau1"]), bool(s["dB"]), bool(s["dn"]))
    )
    names = ("q1", "q2", "q3")
    spec = PlantSpec(
        u=SignalGroup.of(U_NAMES, "N*m"),
        w=SignalGroup.of(W_NAMES, "N*m"),
        y=SignalGroup(Q_SENSORS + V_SENSORS, ("rad",) * 3 + ("rad/s",) * 3),
        state=SignalGroup(names + tuple(f"{n}_dot" for n in names), ("rad",) * 3 + ("rad/s",) * 3),
        truth=SignalGroup(("D",), ("rad/s^2",)),
    )
    h = float(s["h"])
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
    return _common(plant, nominal, s, h)


def build_mujoco(s: dict[str, Any]) -> Setup:
    path = mjcf_file(float(s["kr"]))
    model_error = (
        [MujocoModelError(bool(s["dn"]), bool(s["use_dB"]))] if (s["dn"] or s["use_dB"]) else []
    )
    plant = MujocoPlant(
        path,
        physics_dt=float(s["physics_dt"]),
        qpos0=Q0,
        disturbances=[ForceChannel(n, f"qfrc:q{i}", "N*m") for i, n in enumerate(W_NAMES, 1)],
        perturbations=model_error,
    )
    if not s["friction"]:
        for j in ("q1", "q2", "q3"):
            plant.set_joint_damping(j, 0.0)
            plant.set_joint_frictionloss(j, 0.0)
    nominal = NominalModel.from_mjcf(path, Mismatch(mass_scale=float(s["mismatch"])))
    return _common(plant, nominal, s, 1.0 / float(s["control_hz"]))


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
        "ch07.book",
        "ch07: 3-DOF arm, book ODE plant, adaptive global SMC",
        "ch07",
        BOOK_SETTINGS,
        build_book,
        CONTROLLERS,
        "agsmc",
        COMPARISON,
    )
)
PRINTED_LAW = (
    "The book's printed law is --set preset=P1: it does not track (max |e| about "
    "0.14 rad on [4, 12] s here; chapters/ch07_manipulator/README.md#g4). The default "
    "P2 is this project's per-joint reconstruction."
)
register(
    ScenarioDef(
        "ch07.mujoco",
        "ch07: 3-DOF arm in MuJoCo, Pinocchio nominal model (P2 by default)",
        "ch07",
        MUJOCO_SETTINGS,
        build_mujoco,
        CONTROLLERS,
        "agsmc",
        COMPARISON,
        (("preset", "P2"),),
        note=PRINTED_LAW,
    )
)
