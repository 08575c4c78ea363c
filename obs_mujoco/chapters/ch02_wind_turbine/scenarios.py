"""Chapter 2: TS pitch control of the NREL 5-MW turbine in full load (see README.md beside this
file). A one-state drive train (plus the pitch actuator and the speed filter) integrated by RK4 at
0.01 s; the controllers run at 100 Hz with the pitch command held; the wind is the named
exogenous channel ``v``.

* ``ch02.s1`` - wind steps 15 -> 18 m/s at 20 s, back to 15 at 80 s, 140 s (Figs 2.9-2.10);
* ``ch02.s2`` - the same, compared over the slow / nominal / fast designs (Fig 2.11);
* ``ch02.s3`` - a staircase 14 -> 24 -> 14 m/s in 40-s steps, 440 s;
* ``ch02.s4`` - 18 m/s with the wind estimate started 2 m/s low, 60 s.
"""

from __future__ import annotations

from bisect import bisect_right
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial

import numpy as np

from controllers.base import ObserverBased
from controllers.ts_wind import (
    GainScheduledPI,
    GSPIGains,
    TSGains,
    TSIntegralControl,
    TSvLaw,
    TSWindObserver,
)

from ...challenges import PhysicalParameter, control_period, plant_parameters
from ...plants import OdePlant, PlantSpec, SignalGroup
from ...rig import Rig, Setup, View
from ...run import Run
from ...scenario import ControllerDef, ScenarioDef, register
from ...signals import Constant, TimeFunction
from . import design
from .model import RPM, TAU_WIND, TSModel, Turbine, ts_model

DT = 0.01
#: what param.<name> scales in the turbine plant (the drive train is rigid: no stiffness)
PARAMETERS = (
    PhysicalParameter("rotor.inertia", "J_r", "kg*m^2", "rotor inertia J_r"),
    PhysicalParameter("generator.inertia", "J_g", "kg*m^2", "generator inertia J_g"),
    PhysicalParameter("air.density", "rho", "kg/m^3", "air density ρ"),
    PhysicalParameter("pitch.time_constant", "tau_beta", "s", "pitch actuator time constant"),
    PhysicalParameter("pitch.rate_limit", "beta_rate", "rad/s", "pitch rate limit"),
)


def steps(levels: tuple[float, ...], times: tuple[float, ...]) -> Callable[[float], float]:
    """v(t) = levels[k] for times[k-1] <= t < times[k] (levels[0] before times[0])."""
    edges = [float(e) for e in times]
    return lambda t: float(levels[bisect_right(edges, t)])


WINDS = {
    "s1": (steps((15.0, 18.0, 15.0), (20.0, 80.0)), 140.0),
    "s3": (
        steps(
            (14.0, 16, 18, 20, 22, 24, 22, 20, 18, 16, 14), tuple(20.0 + 40 * k for k in range(10))
        ),
        440.0,
    ),
    "s4": (steps((18.0,), ()), 60.0),
}


@dataclass(frozen=True)
class TurbineContext:
    """What the controller factories get: the turbine, its TS model, the observer's wind model
    (``corrected`` or the book-``literal`` (2.55)), the wind estimate's start and the period."""

    turbine: Turbine
    ts: TSModel
    wind_model: str
    v_hat0: float
    Ts: float


@dataclass(frozen=True)
class TurbineSettings:
    """The wind-turbine scenarios' settings (ch02.s1-s4). Each field's doc is its line in ``show``."""

    wind_model: str = field(
        default="corrected",
        metadata={
            "doc": "observer wind model: corrected or literal (2.55)",
            "choices": ("corrected", "literal"),
        },
    )
    tau_beta: float = field(
        default=0.1,
        metadata={"doc": "pitch actuator time constant (s)", "minimum": 0.0, "exclusive": True},
    )
    torque: str = field(
        default="constant_torque",
        metadata={
            "doc": "generator torque in full load",
            "choices": ("constant_torque", "constant_power"),
        },
    )
    v_hat0_offset: float = field(
        default=0.0, metadata={"doc": "initial wind estimate minus the initial wind (m/s)"}
    )


def derived(run: Run) -> dict[str, np.ndarray]:
    """Rotor speed in rpm and pitch in degrees, as the book plots them."""
    return {"rotor_rpm": run["state/w"] * RPM, "pitch_deg": np.degrees(run["state/beta"])}


def build(s: TurbineSettings, case: str) -> Setup:
    turbine = Turbine(tau_beta=s.tau_beta, torque=s.torque)
    wind, horizon = WINDS[case]
    v0 = wind(0.0)
    spec = PlantSpec(
        u=SignalGroup.of(("beta_c",), "rad"),
        w=SignalGroup.of(("v",), "m/s"),
        y=SignalGroup(("dw_m", "beta_m"), ("rad/s", "rad")),
        state=SignalGroup(("w", "beta", "w_f"), ("rad/s", "rad", "rad/s")),
    )
    x0 = np.array([turbine.w_rated, turbine.beta0(v0), turbine.w_rated])
    actual = plant_parameters(turbine)
    plant = OdePlant(spec, actual.rhs, actual.output, x0, DT)
    Ts = control_period(DT)
    rig = Rig(
        plant=plant,
        Ts=Ts,
        horizon=horizon,
        reference=Constant(("dw_ref",), (0.0,)),
        disturbance=TimeFunction(("v",), lambda t: np.array([wind(t)])),
        state_bound=1e3,
    )
    view = View(
        tracking=[("y/dw_m", "r/dw_ref")],
        derived=derived,
        derived_units={"rotor_rpm": "rpm", "pitch_deg": "deg"},
        panels=("signals/rotor_rpm", "signals/pitch_deg"),
    )
    ctx = TurbineContext(
        turbine,
        ts_model(s.torque),
        s.wind_model,
        v0 + s.v_hat0_offset,
        Ts,
    )
    return Setup(rig, ctx, view)


def _ts_v_obs(ctx: TurbineContext, gains: TSGains) -> ObserverBased:
    obs_design = design.observer(gains.design)
    ctrl_design = design.control("ts_v", gains.design)
    obs = TSWindObserver(
        ctx.ts, obs_design["L"], TAU_WIND, ctx.Ts, ctx.v_hat0, literal=ctx.wind_model == "literal"
    )
    law = TSvLaw(ctx.ts, np.array([k.ravel()[0] for k in ctrl_design["K"]]))
    ctrl = ObserverBased(obs, law, ("dw_m",), ("beta_c",), law.signal_units, law.signals)
    ctrl.synthesis = {
        "design": gains.design,
        "gamma": ctrl_design["gamma"],
        "eps": obs_design["eps"],
        "observer_status": obs_design["status"],
    }
    return ctrl


def _ts_i(ctx: TurbineContext, gains: TSGains) -> TSIntegralControl:
    d = design.control("ts_i", gains.design)
    ctrl = TSIntegralControl(ctx.ts, d["K"], ctx.Ts)
    ctrl.synthesis = {"design": gains.design, "gamma": d["gamma"]}
    return ctrl


def _gs_pi(ctx: TurbineContext, gains: GSPIGains) -> GainScheduledPI:
    return GainScheduledPI(ctx.turbine.N_g, ctx.Ts, gains)


CONTROLLERS = (
    ControllerDef(
        "ts_v_obs",
        "chapter 2: TS-v&obs, PDC feedback and feedforward scheduled on the TS wind observer",
        TSGains,
        _ts_v_obs,
    ),
    ControllerDef(
        "ts_i",
        "chapter 2: TS-I, PDC feedback with integral state, scheduled on the pitch-inferred wind",
        TSGains,
        _ts_i,
    ),
    ControllerDef(
        "gs_pi", "baseline: the NREL 5-MW gain-scheduled PI (Jonkman et al.)", GSPIGains, _gs_pi
    ),
)
DESIGN_SET = tuple(f"{c}:design={d}" for c in ("ts_v_obs", "ts_i") for d in design.DESIGNS)
for _name, _case, _doc, _cmp, _defaults in (
    (
        "ch02.s1",
        "s1",
        "S1: wind steps 15 -> 18 -> 15 m/s (Figs 2.9, 2.10)",
        ("ts_v_obs", "ts_i", "gs_pi"),
        (),
    ),
    ("ch02.s2", "s1", "S2: S1 over the slow / nominal / fast designs (Fig 2.11)", DESIGN_SET, ()),
    ("ch02.s3", "s3", "S3: wind staircase 14 -> 24 -> 14 m/s", ("ts_v_obs", "ts_i", "gs_pi"), ()),
    (
        "ch02.s4",
        "s4",
        "S4: 18 m/s, the wind estimate started 2 m/s low",
        ("ts_v_obs",),
        (("v_hat0_offset", -2.0),),
    ),
):
    register(
        ScenarioDef(
            name=_name,
            doc=f"ch02 {_doc}",
            chapter="ch02",
            parameters=PARAMETERS,
            params=TurbineSettings,
            build=partial(build, case=_case),
            controllers=CONTROLLERS,
            default_controller="ts_v_obs",
            comparison=_cmp,
            defaults=_defaults,
        )
    )
