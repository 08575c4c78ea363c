"""Chapter 5: chained-form (wheeled mobile robot) tracking with a finite-time disturbance
observer and recursive terminal sliding mode control (see README.md beside this file).

* ``ch05.b1`` - the book benchmark as printed (5.29)-(5.32): f = 2(1 - x1^2) x2 - x1. It diverges
  (the uncontrolled zero dynamics on sigma1 = 0, README#g22): the run stops at |state| > 1e6 and
  records when;
* ``ch05.b0`` - the same with f = 0 (well-posed);
* ``ch05.m1`` / ``ch05.m2`` - the controller on a MuJoCo differential-drive robot whose ground
  drifts sideways (the chapter's d), through the Pinocchio reduced dynamics; m2 adds a 2 N push;
* ``ch05.ideal`` - the same controller on the ideal chained plant with the same drift.
Book plant: (5.1) + the dynamic extension (5.3), RK4 at h = 1e-4 s, the controller sampled at h.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial
from math import cos, sin

import numpy as np

from controllers.diffdrive import ChainedTorqueAdapter, KanayamaGains, KanayamaTracker
from controllers.recursive_tsmc import Oracle, RecursiveTSMC, TSMCGains

from ...challenges import control_period
from ...errors import ScenarioError
from ...plants import ForceChannel, MujocoPlant, OdePlant, PlantSpec, SignalGroup
from ...rig import Rig, Setup, View
from ...run import Run
from ...scenario import ControllerDef, ScenarioDef, register
from ...signals import Constant, Pulse, TimeFunction
from ...unicycle import from_chained
from .model import ChainedDynamics, ChainedReference, disturbance, drift
from .robot_model import SCENE, DriftingDeck, ReducedDiffDrive

X0 = (1.0, 0.0, -1.0, 2.0, -1.0)  # xe(0) = [1, 0, -1] with xd(0) = 0; u1(0) = 2, u2(0) = -1
NAMES = ("x1", "x2", "x3", "u1", "u2")
NO_REFERENCE = Constant((), ())  # the reference model lives in the controller: none recorded
XE0_ROBOT = (0.3, 0.0, -0.2)  # chained errors at t = 0 (xd(0) = 0): rad, m, m
REF_SCALE = (0.5, 0.2)  # Omega (rad/s), V (m/s)


@dataclass(frozen=True)
class ChainedContext:
    """What the chapter's controller factories get: the control period, whether the book's
    drift f is on, the reference model's initial state and input scales (5.2), the true
    disturbance (d, d', d'') for mode ``oracle`` (None where it is not offered: on the robot),
    and the robot's reduced dynamics (None on the chained plants)."""

    Ts: float
    with_drift: bool
    xd0: np.ndarray
    oracle: Oracle | None
    ref_scale: tuple[float, float] = (1.0, 1.0)
    reduced: ReducedDiffDrive | None = None

    def robot(self) -> ReducedDiffDrive:
        """The robot's reduced dynamics (the torque-driven controllers run on the robot only)."""
        if self.reduced is None:
            raise ScenarioError("this controller drives wheel torques: it runs on ch05.m1, m2")
        return self.reduced

    def reference(self) -> ChainedReference:
        return ChainedReference(self.with_drift, self.xd0, self.ref_scale)


@dataclass(frozen=True)
class BenchmarkSettings:
    """The chained-form benchmark's settings (ch05.b0, b1). Each field's doc is its line in ``show``."""

    h: float = field(
        default=1e-4,
        metadata={"doc": "RK4 step = control period (s)", "minimum": 0.0, "exclusive": True},
    )
    state_bound: float = field(
        default=1e6,
        metadata={
            "doc": "divergence bound |state| (the book run blows up)",
            "minimum": 0.0,
            "exclusive": True,
        },
    )


def chained_spec(unit: str, w_unit: str) -> PlantSpec:
    """x = [x1, x2, x3, u1, u2] measured whole, inputs (v1, v2), w = d."""
    return PlantSpec(
        u=SignalGroup.of(("v1", "v2"), unit),
        w=SignalGroup.of(("d",), w_unit),
        y=SignalGroup.of(NAMES, unit),
        state=SignalGroup.of(NAMES, unit),
    )


def build_book(s: BenchmarkSettings, with_drift: bool) -> Setup:
    h = control_period(s.h)
    plant = OdePlant(
        chained_spec("1", "1"),
        ChainedDynamics(with_drift).rhs,
        lambda t, x, u: x.copy(),
        np.array(X0),
        s.h,
    )
    rig = Rig(
        plant=plant,
        Ts=h,
        horizon=4.0,
        reference=NO_REFERENCE,
        disturbance=TimeFunction(("d",), lambda t: np.array([disturbance(t)[0]])),
        state_bound=s.state_bound,
        truth={"d": lambda t: disturbance(t)[0]},
    )
    return Setup(rig, ChainedContext(h, with_drift, np.zeros(3), disturbance))


def _tsmc(ctx: ChainedContext, gains: TSMCGains) -> RecursiveTSMC:
    return RecursiveTSMC(
        gains, ctx.Ts, ctx.reference(), partial(drift, on=ctx.with_drift), ctx.oracle
    )


CONTROLLERS = (
    ControllerDef("tsmc", "chapter 5: finite-time DOB + recursive terminal SMC", TSMCGains, _tsmc),
)
register(
    ScenarioDef(
        name="ch05.b1",
        doc="ch05 B1: book benchmark as printed (diverges)",
        chapter="ch05",
        params=BenchmarkSettings,
        build=lambda s: build_book(s, True),
        controllers=CONTROLLERS,
        default_controller="tsmc",
    )
)
register(
    ScenarioDef(
        name="ch05.b0",
        doc="ch05 B0: the benchmark with f = 0 (well-posed)",
        chapter="ch05",
        params=BenchmarkSettings,
        build=lambda s: build_book(s, False),
        controllers=CONTROLLERS,
        default_controller="tsmc",
    )
)


# ------------------------------------------------------------------------------ MuJoCo robot
ROBOT_DEFAULTS = (("beta", 0.2), ("mode", "filter"), ("obs", "sat"), ("z0_offset", 0.05))


@dataclass(frozen=True)
class RobotSettings:
    """The MuJoCo robot's and its ideal plant's settings (ch05.m1, m2, ideal). Each field's doc is its line in ``show``."""

    control_hz: float = field(
        default=1000.0, metadata={"doc": "control rate (Hz)", "minimum": 0.0, "exclusive": True}
    )
    physics_dt: float = field(
        default=1e-3, metadata={"doc": "MuJoCo timestep (s)", "minimum": 0.0, "exclusive": True}
    )
    drift_scale: float = field(
        default=0.05, metadata={"doc": "d_M = drift_scale d(t): lateral drift of the deck (m/s)"}
    )
    push_force: float = field(
        default=0.0, metadata={"doc": "world force (F, F, 0) N on the chassis for t in [5, 5.5] s"}
    )
    state_bound: float = field(
        default=1e4,
        metadata={"doc": "divergence bound on |state|", "minimum": 0.0, "exclusive": True},
    )


def drift_speed(s: RobotSettings) -> Callable[[float], float]:
    """d_M(t) = drift_scale d(t) (m/s), d of (5.30)."""
    scale = s.drift_scale
    return lambda t: scale * disturbance(t)[0]


def build_robot(s: RobotSettings) -> Setup:
    """M1/M2: the robot on a deck whose lateral drift v_lat = -d_M(t) is the chapter's d."""
    x, y, th = from_chained(*XE0_ROBOT)
    F = s.push_force
    qpos0 = np.zeros(11)
    qpos0[:7] = [x, y, 0.0499, cos(th / 2), 0.0, 0.0, sin(th / 2)]
    plant = MujocoPlant(
        SCENE,
        actuators=["tau_R", "tau_L"],
        physics_dt=s.physics_dt,
        qpos0=qpos0,
        perturbations=[DriftingDeck(drift_speed(s))],
        disturbances=[
            ForceChannel("push_x", "xfrc:chassis:fx", "N"),
            ForceChannel("push_y", "xfrc:chassis:fy", "N"),
        ],
    )
    Ts = control_period(1.0 / s.control_hz)
    rig = Rig(
        plant=plant,
        Ts=Ts,
        horizon=10.0,
        reference=NO_REFERENCE,
        disturbance=Pulse(("push_x", "push_y"), (F, F), 5.0, 0.5),
        state_bound=s.state_bound,
    )
    view = View(
        paths={
            "reference": ("signals/ref_x", "signals/ref_y"),
            "trail": ("state/root_x", "state/root_y"),
        },
        events=(("push", 5.0),) if F else (),
    )
    return Setup(
        rig, ChainedContext(Ts, False, np.zeros(3), None, REF_SCALE, ReducedDiffDrive()), view
    )


def build_ideal(s: RobotSettings) -> Setup:
    """The same controller on the ideal plant (5.1) + (5.3), f = 0, d = d_M, at the same rate."""
    step = 1.0 / s.control_hz
    Ts = control_period(step)
    plant = OdePlant(
        chained_spec("SI", "m/s"),
        ChainedDynamics(False).rhs,
        lambda t, x, u: x.copy(),
        np.array(XE0_ROBOT + (0.0, 0.0)),
        step,
    )
    d_M = drift_speed(s)
    rig = Rig(
        plant=plant,
        Ts=Ts,
        horizon=10.0,
        reference=NO_REFERENCE,
        disturbance=TimeFunction(("d",), lambda t: np.array([d_M(t)])),
        truth={"d": d_M},
    )
    return Setup(rig, ChainedContext(Ts, False, np.zeros(3), None, REF_SCALE))


def _robot_tsmc(ctx: ChainedContext, gains: TSMCGains) -> ChainedTorqueAdapter:
    return ChainedTorqueAdapter(_tsmc(ctx, gains), ctx.robot())


def _kanayama(ctx: ChainedContext, gains: KanayamaGains) -> KanayamaTracker:
    return KanayamaTracker(ctx.reference(), ctx.robot(), ctx.Ts, gains)


ROBOT_CONTROLLERS = (
    ControllerDef(
        "tsmc",
        "chapter 5: DOB + recursive TSMC through the reduced dynamics",
        TSMCGains,
        _robot_tsmc,
    ),
    ControllerDef(
        "kanayama", "baseline: Kanayama tracking + wheel-speed loop", KanayamaGains, _kanayama
    ),
)


def robot_metrics(run: Run) -> dict[str, float]:
    """The largest chained-form tracking errors after the transient (t >= 2 s, or the second
    half of a shorter run) and the peak wheel torque."""
    late = run.t >= min(2.0, run.t[-1] / 2)
    return {
        name: float(np.max(np.abs(run[f"signals/{name}"][late]))) for name in ("x1e", "x2e", "x3e")
    } | {"peak_|tau|_Nm": float(np.max(np.abs(run.stack("u", list(run.arrays["u"])))))}


#: the units of :func:`robot_metrics`
ROBOT_METRIC_UNITS = (("x1e", "rad"), ("x2e", "m"), ("x3e", "m"), ("peak_|tau|_Nm", "N*m"))


register(
    ScenarioDef(
        name="ch05.m1",
        doc="ch05 M1: MuJoCo differential-drive robot on a drifting deck",
        chapter="ch05",
        params=RobotSettings,
        build=build_robot,
        controllers=ROBOT_CONTROLLERS,
        default_controller="tsmc",
        comparison=("tsmc", "kanayama"),
        defaults=ROBOT_DEFAULTS,
        metrics=robot_metrics,
        metric_units=ROBOT_METRIC_UNITS,
    )
)
register(
    ScenarioDef(
        name="ch05.m2",
        doc="ch05 M2: M1 with a 2 N push at 5 s",
        chapter="ch05",
        params=RobotSettings,
        build=build_robot,
        controllers=ROBOT_CONTROLLERS,
        default_controller="tsmc",
        comparison=("tsmc", "kanayama"),
        defaults=ROBOT_DEFAULTS + (("push_force", 2.0),),
        metrics=robot_metrics,
        metric_units=ROBOT_METRIC_UNITS,
    )
)
register(
    ScenarioDef(
        name="ch05.ideal",
        doc="ch05: the M1 controller on the ideal chained plant",
        chapter="ch05",
        params=RobotSettings,
        build=build_ideal,
        controllers=CONTROLLERS,
        default_controller="tsmc",
        comparison=(),
        defaults=ROBOT_DEFAULTS,
    )
)
