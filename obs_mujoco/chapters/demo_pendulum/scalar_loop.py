"""Proof scenario of the robustness atlas: a sampled integrator ``x' = b u`` under ``u = -k x``
(``demo.scalar``), whose margins are known in closed form. With the input held over the period
Ts, ``x_(k+1) = x_k - g x_(k-d)``, g = Ts k b and d the action delay in periods: the loop
neither grows nor decays at g = 2 without delay (so the plant's gain b may grow by 2 / (Ts k b)
= 4 at the defaults), and for g = 0.5 it keeps decaying up to d = 2 periods (the critical g of
z^(d+1) - z^d + g is 2 sin(pi / (4 d + 2)): 0.618 at d = 2, 0.445 at d = 3)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from controllers.static_feedback import StaticFeedback, StaticGains

from ...atlas import Axis, ChapterAtlas, Design, declare
from ...challenges import PhysicalParameter, control_period, plant_parameters
from ...plants import OdePlant, PlantSpec, SignalGroup
from ...rig import Rig, Setup, View
from ...scenario import ControllerDef, NoSettings, ScenarioDef, register
from ...signals import Constant
from ...survival import Bound, Survival

TS = 0.1  # s, the control period and the RK4 step
HORIZON = 20.0  # s, 200 periods
X0 = 1.0


@dataclass(frozen=True)
class Integrator:
    """``x' = b u``."""

    b: float = field(default=1.0, metadata={"doc": "input gain b"})

    def rhs(self, t: float, x: np.ndarray, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        return self.b * u


@dataclass(frozen=True)
class ScalarContext:
    """What the controller factory gets: the control period."""

    Ts: float


def build(s: NoSettings) -> Setup:
    plant_model = plant_parameters(Integrator())
    spec = PlantSpec(
        u=SignalGroup.of(("u",), "1"),
        w=SignalGroup.of((), ""),
        y=SignalGroup.of(("x",), "1"),
        state=SignalGroup.of(("x",), "1"),
    )
    plant = OdePlant(spec, plant_model.rhs, lambda t, x, u: x.copy(), np.array([X0]), TS)
    Ts = control_period(TS)
    rig = Rig(plant=plant, Ts=Ts, horizon=HORIZON, reference=Constant(("x_ref",), (0.0,)))
    return Setup(rig, ScalarContext(Ts), View(tracking=[("y/x", "r/x_ref")]))


def _static(ctx: ScalarContext, gains: StaticGains) -> StaticFeedback:
    return StaticFeedback(gains, ("x",), ("u",))


register(
    ScenarioDef(
        name="demo.scalar",
        doc="proof: a sampled integrator under u = -k x, margins known in closed form",
        chapter="demo",
        params=NoSettings,
        build=build,
        controllers=(ControllerDef("static", "u = -k x", StaticGains, _static),),
        default_controller="static",
        parameters=(PhysicalParameter("plant.gain", "b", "1", "input gain b of x' = b u"),),
    )
)
declare(
    ChapterAtlas(
        chapter="demo",
        scenario="demo.scalar",
        survival=Survival(
            "the loop does not grow: |x| stays within its initial 1 over the second half",
            (Bound(("y/x.max",), "<=", X0),),
        ),
        why="the loop's stability margin, whose boundaries the module doc derives",
        design=Design("k = 5", "static"),
        baseline=Design("k = 2.5", "static", (("k", 2.5),)),
        axes=(
            Axis("param.plant.gain", extreme=8.0, resolution=0.01, unit="x"),
            Axis("delay.action", extreme=6, resolution=1, integer=True, unit="periods"),
            Axis("rate.scale", extreme=8, resolution=1, integer=True, unit="x"),
            Axis("dropout.p", extreme=0.9, resolution=0.05, seeds=5),
            Axis("noise.x", extreme=2.0, resolution=0.05, seeds=5, unit="1"),
        ),
        grid=("param.plant.gain", "delay.action"),
    )
)
