"""Chapter 9: thruster fault detection and isolation on the Mars Sample Return chaser (see
README.md beside this file). The plant is integrated by RK4 at 0.01 s; the FDI monitors run at
every 0.01 s sample, the attitude controller at 0.1 s (it holds its ON times in between).

* ``ch09.nominal`` - nominal truth, no noise, no fault, 60 s;
* ``ch09.fault`` - a single thruster fault (``thruster``, ``fault`` stuck_open / stuck_closed /
  loss, ``fault_time``); ``level`` 1 draws a Monte Carlo truth from the seed and ``noise`` adds
  the IMU noise. The detection threshold is ``threshold`` (calibrated, README#threshold).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from controllers.open_loop import OpenLoopGains, OpenLoopProfile
from controllers.thruster_attitude import AttitudeGains, PIDAllocation
from controllers.thruster_fdi import InnovationGLR, PadeFilter, UIOBank

from ...challenges import PhysicalParameter, plant_parameters
from ...errors import ScenarioError
from ...rig import Derived, Rig, Setup, View
from ...run import Run
from ...scenario import FLAG, ONE_OF, ControllerDef, ScenarioDef, register
from ...signals import (
    Actuators,
    Constant,
    GaussianNoise,
    LossOfEffectiveness,
    Saturation,
    Sensors,
    Stuck,
)
from .design import bank, kalman_detector, pade_step
from .fdi import FINE_SETS, alarm_time, diagnosis, isolate
from .model import DT, DUTY, IMU_STD, RATE_NAMES, SETS, THETA_NAMES, TS, U_NAMES, Chaser
from .plant import ChaserPlant

GLR_WINDOW = 200  # samples (2 s)
#: the GLR threshold: 1.5 x the largest statistic of 12 fault-free Monte Carlo runs
#: (calibrated by ``obs-mujoco reproduce ch09``, README#threshold)
THRESHOLD = 60.0
LOSS = 0.5  # the partial-loss fraction lambda
#: what param.<name> scales in the plant (the FDI designs keep the nominal chaser)
PARAMETERS = (
    PhysicalParameter("chaser.mass", "m", "kg", "mass of the chaser"),
    PhysicalParameter("chaser.inertia", "J", "kg*m^2", "inertia matrix of the hub"),
    PhysicalParameter("arrays.inertia", "J_sa", "kg*m^2", "inertia of each solar array"),
    PhysicalParameter("slosh.mass", "m_s", "kg", "sloshing masses of the two tanks"),
    PhysicalParameter("modes.damping", "xi", "1", "damping ratios of the flexible modes"),
)


def force_demand(t: float) -> np.ndarray:
    """F_ref(t) of the forced translation (N): keeps thrusters firing (README#controller)."""
    return np.array(
        [
            1.5 + 0.5 * np.sin(2 * np.pi * t / 120),
            0.4 * np.sin(2 * np.pi * t / 90),
            0.3 * np.cos(2 * np.pi * t / 150),
        ]
    )


@dataclass(frozen=True)
class ChaserContext:
    """The nominal chaser (what the controller and the observers know) and the sample time."""

    nominal: Chaser
    Ts: float


@dataclass(frozen=True)
class ChaserSettings:
    """The chaser scenarios' settings (ch09.nominal, ch09.fault). Each field's doc is its line in ``show``."""

    thruster: int = field(default=5, metadata={"doc": "the faulty thruster (1-12)", "minimum": 1})
    fault: str = field(
        default="stuck_open",
        metadata={"doc": "the fault", "choices": ("none", "stuck_open", "stuck_closed", "loss")},
    )
    fault_time: float = field(default=30.0, metadata={"doc": "fault onset (s)", "minimum": 0.0})
    level: int = field(
        default=0,
        metadata={"doc": "truth: 0 nominal, 1 a Monte Carlo draw from the seed", "choices": (0, 1)},
    )
    noise: bool = field(default=False, metadata={"doc": "IMU noise (1e-5 rad/s per sample)"})
    threshold: float = field(
        default=THRESHOLD,
        metadata={"doc": "GLR detection threshold h", "minimum": 0.0, "exclusive": True},
    )


def _faults(s: ChaserSettings) -> list:
    k, kind, t0 = s.thruster, s.fault, s.fault_time
    if kind == "none":
        return []
    if not 1 <= k <= 12:
        raise ScenarioError(f"setting 'thruster' must be 1-12, got {k}")
    if kind == "loss":
        return [LossOfEffectiveness(U_NAMES[k - 1], t0, 1 - LOSS)]
    return [Stuck(U_NAMES[k - 1], t0, 1.0 if kind == "stuck_open" else 0.0)]


def _derived(s: ChaserSettings) -> Derived:
    """The alarm (0/1) and the isolated fine set (index into S2..S23, NaN before the alarm)."""

    def derived(run: Run) -> dict[str, np.ndarray]:
        if "detector.glr" not in run.arrays["signals"]:
            return {}
        t_a = alarm_time(run, s.threshold)
        alarm = np.zeros(len(run.t)) if t_a is None else (run.t >= t_a).astype(float)
        isolated = np.full(len(run.t), np.nan)
        if t_a is not None:
            t_f = s.fault_time if s.fault != "none" else None
            iso = isolate(run, t_a, t_f)
            isolated[run.t >= t_a + 5.0] = FINE_SETS.index(iso.decision)
        return {"alarm": alarm, "isolated": isolated}

    return derived


def build(s: ChaserSettings) -> Setup:
    plant = ChaserPlant(s.level, plant_parameters(Chaser()))
    noise = GaussianNoise(np.full(3, IMU_STD), channels=RATE_NAMES) if s.noise else None
    rig = Rig(
        plant=plant,
        Ts=DT,
        horizon=60.0,
        reference=Constant(("theta_ref",), (0.0,)),
        sensors=Sensors(noise=noise),
        actuators=Actuators(Saturation(np.zeros(12), np.ones(12)), _faults(s)),
        state_bound=1e6,
    )
    nominal = Chaser()
    members = [(m.name, m.Phi, m.Gamma, m.design.L2) for m in bank()]
    kf = kalman_detector()
    monitors = [
        UIOBank(members, PadeFilter(*pade_step()), RATE_NAMES, U_NAMES),
        InnovationGLR(
            kf.Ad,
            kf.Bu,
            kf.C,
            kf.K,
            kf.W,
            PadeFilter(*pade_step()),
            GLR_WINDOW,
            RATE_NAMES,
            U_NAMES,
        ),
    ]
    faulty = s.fault != "none"
    view = View(
        derived=_derived(s),
        panels=("signals/detector.glr", "signals/alarm"),
        overlays=(("UIO output error norms", tuple(f"signals/uio.norm_{n}" for n in SETS)),),
        categories=(("signals/isolated", FINE_SETS),),
        thresholds=(
            (
                "signals/detector.glr",
                s.threshold,
                f"threshold h = {s.threshold:g}",
            ),
        ),
        log=("signals/detector.glr",),
        emphasis=(f"u/u{s.thruster}",) if faulty else (),
        events=((f"{s.fault} u{s.thruster}", s.fault_time),) if faulty else (),
    )
    return Setup(rig, ChaserContext(nominal, DT), view, monitors)


def _pid(ctx: ChaserContext, gains: AttitudeGains) -> PIDAllocation:
    return PIDAllocation(
        gains,
        np.diag(ctx.nominal.J_eq).copy(),
        ctx.nominal.thrust_matrix(),
        force_demand,
        TS,
        ctx.Ts,
        THETA_NAMES,
        RATE_NAMES,
        U_NAMES,
    )


CONTROLLERS = (
    ControllerDef(
        "pid",
        "PID attitude hold + bounded least-squares thrust allocation (0.1 s)",
        AttitudeGains,
        _pid,
    ),
    ControllerDef(
        "open_loop",
        "all thrusters off",
        OpenLoopGains,
        lambda ctx, g: OpenLoopProfile(lambda t: np.zeros(12), U_NAMES),
    ),
)
#: the units of :func:`diagnosis` (the run summary and campaign reports)
DIAGNOSIS_UNITS = (
    ("glr_max", ""),
    ("alarm", "s"),
    ("false_alarm", FLAG),
    ("detected", FLAG),
    ("delay", "s"),
    ("decision", ONE_OF + "|".join(FINE_SETS)),
    ("correct", FLAG),
    ("isolation_time", "s"),
    ("effect", DUTY),
    ("s1_consistent", FLAG),
)
register(
    ScenarioDef(
        name="ch09.nominal",
        doc="ch09 MSR chaser (rebuilt), nominal truth, no fault",
        chapter="ch09",
        parameters=PARAMETERS,
        params=ChaserSettings,
        build=build,
        controllers=CONTROLLERS,
        default_controller="pid",
        comparison=("pid",),
        defaults=(("fault", "none"),),
        metrics=diagnosis,
        metric_units=DIAGNOSIS_UNITS,
    )
)
register(
    ScenarioDef(
        name="ch09.fault",
        doc="ch09 MSR chaser (rebuilt), one thruster fault, UIO bank and GLR detector",
        chapter="ch09",
        parameters=PARAMETERS,
        params=ChaserSettings,
        build=build,
        controllers=CONTROLLERS,
        default_controller="pid",
        comparison=("pid",),
        metrics=diagnosis,
        metric_units=DIAGNOSIS_UNITS,
    )
)
