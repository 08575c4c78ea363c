"""Chapter 8: magnetic attitude control of a microsatellite, baseline SMC against the
disturbance-observer-based SMC (see README.md beside this file). An ODE plant only; the
recording replays the attitude on ``assets/mjcf/ch08_spacecraft.xml``.

``ch08.s1`` baseline; ``ch08.s2`` the DOB takes over at 0.5 T; ``ch08.v1``-``v5`` the variants
(kq = 2.5e-3; ideal: no disturbance and J = Jn; constant τ; Ts = 0.05 s; i = 97.5°).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from controllers.magnetic_smc import MagneticSMC, MagneticSMCGains

from ...challenges import PhysicalParameter, control_period, plant_parameters
from ...plants import OdePlant, PlantSpec, SignalGroup
from ...plants.ode import CompiledRhs
from ...rig import Rig, Setup, View
from ...run import Run
from ...scenario import ControllerDef, ScenarioDef, register
from ...signals import Actuators, Constant, Saturation
from .environment import Environment
from .measures import (
    MERIT_UNITS,
    PERIOD,
    attitude_error_deg,
    figures_of_merit,
    true_lumped_disturbance,
)
from .model import DISTURBANCES, Inertia, diagnostics, measure, plant_params, rhs, rhs_steps

Q0 = np.array([0.123, 0.707, 0.0, 0.696])
#: what param.<name> scales in the plant (the controller keeps the nominal Jn and bounds)
PARAMETERS = (
    *(
        PhysicalParameter(f"spacecraft.J{i}", f"J{i}", "kg*m^2", f"principal inertia J{i}")
        for i in (1, 2, 3)
    ),
    PhysicalParameter("atmosphere.density", "rho", "kg/m^3", "atmospheric density (drag)"),
    PhysicalParameter("spacecraft.residual_dipole", "m_res", "A*m^2", "residual magnetic dipole"),
)
W0 = np.array([5.0, 7.0, 6.0]) * 1e-2 * np.pi / 180  # Table 8.1, deg/s -> rad/s
MJCF = "ch08_spacecraft.xml"  # the 3-D view (and the MuJoCo cross-check) of the spacecraft


@dataclass(frozen=True)
class SpacecraftContext:
    """What the controller factories get: the nominal inertia (and the bounds of its
    uncertainty), the environment model the design's bounds come from, the bound S on the
    environmental torques, and the control period."""

    inertia: Inertia
    env: Environment
    S: float
    Ts: float


@dataclass(frozen=True)
class SpacecraftSettings:
    """The spacecraft scenarios' settings. Each field's doc is its line in ``show``."""

    orbits: float = field(
        default=3.0,
        metadata={
            "doc": "horizon in orbital periods T = 5939 s",
            "minimum": 0.0,
            "exclusive": True,
        },
    )
    Ts: float = field(
        default=0.1,
        metadata={"doc": "control period = RK4 step (s)", "minimum": 0.0, "exclusive": True},
    )
    inclination_deg: float = field(default=87.0, metadata={"doc": "orbit inclination (deg) [R]"})
    disturbances: bool = field(
        default=True, metadata={"doc": "the four environmental torques (off: ideal case V2)"}
    )
    ideal_inertia: bool = field(
        default=False, metadata={"doc": "plant inertia J = Jn (ideal case V2)"}
    )
    m_max: float = field(
        default=0.0,
        metadata={"doc": "per-axis dipole limit (A m^2); 0: none, as in the book", "minimum": 0.0},
    )


def environment(s: SpacecraftSettings) -> Environment:
    env = Environment(inclination_deg=s.inclination_deg)
    if not s.disturbances:
        env = replace(env, rho=0.0, A_sol=0.0, m_res=(0.0, 0.0, 0.0), gravity_gradient=False)
    return env


def replay_qpos(run: Run) -> np.ndarray:
    """Free-joint qpos (x, y, z, w, x, y, z) of the attitude: MuJoCo's quaternion is
    (q4, q1, q2, q3)."""
    q = run.stack("state", ["q4", "q1", "q2", "q3"])
    return np.column_stack([np.zeros((len(run.t), 3)), q])


@dataclass(frozen=True)
class PrincipalInertia:
    """The plant's principal inertias (kg m^2), what ``param.spacecraft.J<i>`` scales."""

    J1: float
    J2: float
    J3: float


def plant_inertia(inertia: Inertia, J: np.ndarray) -> np.ndarray:
    """``J`` with its principal inertias scaled as the challenges ask: D J D with
    D = diag(sqrt(J_i' / J_i)), so J_ii' = J_ii scale_i and J stays positive definite (the
    design's bounds, and its reaching condition (8.48a), stay the nominal inertia's)."""
    nominal = PrincipalInertia(inertia.J1, inertia.J2, inertia.J3)
    actual = plant_parameters(nominal)
    scale = np.sqrt([actual.J1 / nominal.J1, actual.J2 / nominal.J2, actual.J3 / nominal.J3])
    return J if np.all(scale == 1.0) else scale[:, None] * J * scale[None, :]


def build(s: SpacecraftSettings) -> Setup:
    inertia, env = Inertia(), environment(s)
    J = plant_inertia(inertia, inertia.Jn if s.ideal_inertia else inertia.J_true())
    p = plant_params(J, plant_parameters(env))
    Jn = inertia.Jn
    names = ("q1", "q2", "q3", "q4", "w1", "w2", "w3")
    units = ("1",) * 4 + ("rad/s",) * 3
    spec = PlantSpec(
        u=SignalGroup.of(("M1", "M2", "M3"), "A*m^2"),
        w=SignalGroup.of((), ""),
        y=SignalGroup(names + ("B1", "B2", "B3"), units + ("T",) * 3),
        state=SignalGroup(names, units),
        truth=SignalGroup.of(DISTURBANCES + ("T_unc",), "N*m"),
    )

    def truth(t: np.ndarray, X: np.ndarray, U: np.ndarray, W: np.ndarray) -> dict[str, np.ndarray]:
        rows = diagnostics(t, X, U, p, Jn)  # (N, 5, 3)
        return {name: rows[:, i] for i, name in enumerate(DISTURBANCES + ("T_unc",))}

    Ts = control_period(s.Ts)
    plant = OdePlant(
        spec,
        CompiledRhs(rhs, p, steps=rhs_steps),
        lambda t, x, u: measure(t, x, p),
        np.concatenate([Q0 / np.linalg.norm(Q0), W0]),
        s.Ts,
        truth=truth,
    )
    m_max = s.m_max
    actuators = (
        Actuators(Saturation(np.full(3, -m_max), np.full(3, m_max))) if m_max > 0 else Actuators()
    )
    bounds = env.bounds(inertia.Jmax, inertia.Jmin, inertia.L2)

    def derived(run: Run) -> dict[str, np.ndarray]:
        """The attitude error angle and the true continuous lumped disturbance T*_d (8.31)."""
        return {
            "error_angle_deg": attitude_error_deg(run),
            "dipole_norm": np.linalg.norm(run.stack("u", ["M1", "M2", "M3"]), axis=1),
            "T_star_d": true_lumped_disturbance(run, s.ideal_inertia),
        }

    rig = Rig(
        plant=plant,
        Ts=Ts,
        horizon=s.orbits * PERIOD,
        reference=Constant(("q1r", "q2r", "q3r"), (0.0, 0.0, 0.0)),
        actuators=actuators,
        state_bound=10.0,
    )
    view = View(
        tracking=[(f"y/q{i}", f"r/q{i}r") for i in (1, 2, 3)],
        derived=derived,
        derived_units={"error_angle_deg": "deg", "dipole_norm": "A*m^2", "T_star_d": "N*m"},
        scene=(MJCF, replay_qpos),
        time_display=("orbit", PERIOD),
        panels=("signals/error_angle_deg", "signals/dipole_norm"),
    )
    return Setup(rig, SpacecraftContext(inertia, env, bounds["S"], Ts), view)


def _controller(dob: bool) -> Callable[[SpacecraftContext, MagneticSMCGains], MagneticSMC]:
    def make(ctx: SpacecraftContext, gains: MagneticSMCGains) -> MagneticSMC:
        return MagneticSMC(ctx.inertia, ctx.env, ctx.S, ctx.Ts, gains, dob)

    return make


CONTROLLERS = (
    ControllerDef(
        "baseline",
        "magnetic SMC of [6] with the state-dependent gain (8.54)",
        MagneticSMCGains,
        _controller(False),
    ),
    ControllerDef(
        "dob",
        "DOB-based magnetic SMC, taking over at t_switch_T (default 0.5 T)",
        MagneticSMCGains,
        _controller(True),
    ),
)
VARIANTS = {
    "ch08.s1": ("S1: baseline controller, 3 T", "baseline", ()),
    "ch08.s2": ("S2: DOB-based controller from 0.5 T", "dob", ()),
    "ch08.v1": ("V1: kq = 2.5e-3 (the table's s(t0))", "dob", (("kq", 2.5e-3),)),
    "ch08.v2": (
        "V2: ideal, no disturbance, J = Jn",
        "dob",
        (("disturbances", False), ("ideal_inertia", True)),
    ),
    "ch08.v3": ("V3: constant filter time constant", "dob", (("tau_constant", True),)),
    "ch08.v4": ("V4: Ts = 0.05 s", "dob", (("Ts", 0.05),)),
    "ch08.v5": ("V5: inclination 97.5 deg", "dob", (("inclination_deg", 97.5),)),
}


for _name, (_doc, _ctrl, _defaults) in VARIANTS.items():
    register(
        ScenarioDef(
            name=_name,
            doc=f"ch08 {_doc}",
            chapter="ch08",
            parameters=PARAMETERS,
            params=SpacecraftSettings,
            build=build,
            controllers=CONTROLLERS,
            default_controller=_ctrl,
            comparison=("baseline", "dob"),
            defaults=_defaults,
            metrics=figures_of_merit,
            metric_units=MERIT_UNITS,
        )
    )
