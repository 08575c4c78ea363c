"""Chapter 10 (RECONSTRUCTED: the source has only the chapter's headings; this project rebuilds
it from the standard literature, see README.md beside this file): lateral vehicle dynamics as an
LPV bicycle model, a steering actuator fault and a yaw-rate sensor fault estimated by an LPV
unknown input observer.

``ch10.book``: 40 s, v_x(t) = 20 + 4 sin(2 pi t / 40), open-loop steering, f_a = 0.01 rad on
[10, 30) s, f_s = 0.02 rad/s from 20 s, accelerometer and gyro noise. The UIO (and a Luenberger
baseline at 20 m/s) run as monitors beside the open-loop steering profile.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from controllers.detector import ThresholdDetector
from controllers.lpv_uio import LPVUnknownInputObserver
from controllers.luenberger import LuenbergerObserver
from controllers.open_loop import OpenLoopGains, OpenLoopProfile

from ...challenges import PhysicalParameter, control_period, plant_parameters
from ...errors import ScenarioError
from ...metrics import detection_delay, false_alarms
from ...plants import OdePlant, PlantSpec, SignalGroup
from ...rig import Rig, Setup, View
from ...run import Run
from ...scenario import ControllerDef, ScenarioDef, register
from ...signals import Actuators, AdditiveBias, Constant, GaussianNoise, Sensors
from ...synthesis import decay_rate_state_feedback, design_lpv_uio
from ...synthesis.uio import UIODesign
from .model import CBAR, Bicycle, Ebar, SpeedProfile, VehicleModel, VehicleParams, steering

RECONSTRUCTED_NOTE = "reconstruction: the source has only the chapter's headings"
ZETA0 = (0.3, 0.02, 0.0, 0.0)
T_FA, T_FA_END, T_FS = 10.0, 30.0, 20.0
#: the largest detection delay of a fault (s): the ledger's detection row and the atlas's criterion
DETECTION_DELAY = 0.1
#: what param.<name> scales in the plant (the UIO keeps the nominal model)
PARAMETERS = (
    PhysicalParameter("vehicle.mass", "m", "kg", "vehicle mass"),
    PhysicalParameter("vehicle.yaw_inertia", "Iz", "kg*m^2", "yaw moment of inertia"),
    PhysicalParameter(
        "front_tyres.cornering_stiffness", "Cf", "N/rad", "front cornering stiffness"
    ),
    PhysicalParameter("rear_tyres.cornering_stiffness", "Cr", "N/rad", "rear cornering stiffness"),
)


@dataclass(frozen=True)
class VehicleContext:
    """What the controller factories get: the UIO design (gains and certificate) and the
    sample period."""

    design: UIODesign
    Ts: float


@dataclass(frozen=True)
class VehicleSettings:
    """The vehicle scenario's settings (ch10.book). Each field's doc is its line in ``show``."""

    alpha: float = field(
        default=0.5, metadata={"doc": "decay rate of the UIO error (1/s)", "minimum": 0.0}
    )
    v_min: float = field(
        default=15.0,
        metadata={"doc": "lower speed of the polytope (m/s)", "minimum": 0.0, "exclusive": True},
    )
    v_max: float = field(
        default=25.0,
        metadata={"doc": "upper speed of the polytope (m/s)", "minimum": 0.0, "exclusive": True},
    )
    v_mean: float = field(
        default=20.0,
        metadata={"doc": "mean longitudinal speed (m/s)", "minimum": 0.0, "exclusive": True},
    )
    v_amp: float = field(
        default=4.0,
        metadata={"doc": "amplitude of the speed sinusoid, period 40 s (m/s)", "minimum": 0.0},
    )
    dt: float = field(
        default=1e-3,
        metadata={"doc": "sample period = plant RK4 step (s)", "minimum": 0.0, "exclusive": True},
    )
    fa: float = field(default=0.01, metadata={"doc": "steering actuator fault on [10, 30) s (rad)"})
    fs: float = field(default=0.02, metadata={"doc": "yaw-rate sensor fault from 20 s (rad/s)"})
    noise: bool = field(
        default=True, metadata={"doc": "accelerometer (0.05 m/s^2) and gyro (0.001 rad/s) noise"}
    )
    stiffness_scale: float = field(
        default=1.0,
        metadata={
            "doc": "plant cornering stiffnesses / nominal (robustness: 0.9)",
            "minimum": 0.0,
            "exclusive": True,
        },
    )
    tau_e: float = field(
        default=0.1,
        metadata={"doc": "low-pass time constant of the fault estimates (s)", "minimum": 0.0},
    )
    h_a: float = field(
        default=2.5e-3,
        metadata={"doc": "detection threshold on the steering fault (rad)", "minimum": 0.0},
    )
    h_s: float = field(
        default=5e-3,
        metadata={"doc": "detection threshold on the gyro fault (rad/s)", "minimum": 0.0},
    )


def nominal(s: VehicleSettings) -> VehicleModel:
    return VehicleModel(VehicleParams(v_min=s.v_min, v_max=s.v_max))


def build(s: VehicleSettings) -> Setup:
    model = nominal(s)
    p_plant = plant_parameters(model.p.scaled_stiffness(s.stiffness_scale))
    speed = SpeedProfile(s.v_mean, s.v_amp)
    lo, hi = speed.mean - speed.amplitude, speed.mean + speed.amplitude
    if lo < model.p.v_min or hi > model.p.v_max:
        raise ScenarioError(
            f"speed profile [{lo:g}, {hi:g}] m/s (v_mean, v_amp) leaves the "
            f"polytope [{model.p.v_min:g}, {model.p.v_max:g}] m/s (v_min, v_max)"
        )
    bike = Bicycle(p_plant, speed)
    dt = control_period(s.dt)
    spec = PlantSpec(
        u=SignalGroup.of(("delta",), "rad"),
        w=SignalGroup.of((), ""),
        y=SignalGroup(("a_y", "r", "v_x"), ("m/s^2", "rad/s", "m/s")),
        state=SignalGroup(("v_y", "r"), ("m/s", "rad/s")),
    )
    plant = OdePlant(spec, bike.rhs, bike.output, np.zeros(2), s.dt)
    fa = AdditiveBias("delta", T_FA, s.fa, T_FA_END)
    fs = AdditiveBias("r", T_FS, s.fs)
    noise = GaussianNoise(np.array([0.05, 0.001]), channels=("a_y", "r")) if s.noise else None
    design = design_lpv_uio(model.vertex_matrices(), Ebar(model.p), CBAR, s.alpha)
    h = np.array([s.h_a, s.h_s], dtype=float)
    uio = LPVUnknownInputObserver(
        design, model, dt, np.array(ZETA0), s.tau_e, ThresholdDetector(h, 2.0)
    )
    v0 = 20.0
    A0, C0 = model.A(v0), model.C(v0)
    L, _ = decay_rate_state_feedback(A0.T, C0.T, 2.0)  # observer gain by duality
    luen = LuenbergerObserver(
        A0, model.B, C0, model.D, -L.T, dt, ThresholdDetector(np.array([5 * 0.05, 5e-3]), 2.0)
    )
    rig = Rig(
        plant=plant,
        Ts=dt,
        horizon=40.0,
        reference=Constant(("delta_ref",), (0.0,)),
        sensors=Sensors(noise, [fs]),
        actuators=Actuators(faults=[fa]),
        state_bound=1e3,
        truth={"f_a": fa.value_at, "f_s": fs.value_at, "v_x": speed},
    )
    # an observer chapter: the estimates "track" the truth (metrics = estimation errors)
    view = View(
        tracking=[
            ("signals/uio.vy_hat", "state/v_y"),
            ("signals/uio.r_hat", "state/r"),
            ("signals/uio.fa_lp", "signals/truth.f_a"),
            ("signals/uio.fs_lp", "signals/truth.f_s"),
        ],
        events=(("steering fault", T_FA), ("gyro fault", T_FS), ("steering fault ends", T_FA_END)),
    )
    return Setup(rig, VehicleContext(design, dt), view, monitors=[uio, luen])


def detection(run: Run, monitor: str = "uio") -> dict[str, Any]:
    """A monitor's detection delays of the steering and the gyro fault (None: never detected)
    and its false alarms before each (alarm onsets)."""
    t = run.t
    return {
        "delay_a": detection_delay(t, run[f"signals/{monitor}.alarm_a"], T_FA),
        "delay_s": detection_delay(t, run[f"signals/{monitor}.alarm_s"], T_FS),
        "false_a": false_alarms(t, run[f"signals/{monitor}.alarm_a"], T_FA),
        "false_s": false_alarms(t, run[f"signals/{monitor}.alarm_s"], T_FS),
    }


def figures_of_merit(run: Run) -> dict[str, float]:
    """Each monitor's detection delays (s; infinite when it never detects) and false alarms:
    ``uio_delay_a``, ``luenberger_false_s``, ... (what the atlas's criteria bound)."""
    out: dict[str, float] = {}
    for monitor in ("uio", "luenberger"):
        if f"{monitor}.alarm_a" not in run.arrays["signals"]:
            continue
        for name, v in detection(run, monitor).items():
            out[f"{monitor}_{name}"] = float("inf") if v is None else float(v)
    return out


def _open_loop(ctx: VehicleContext, gains: OpenLoopGains) -> OpenLoopProfile:
    return OpenLoopProfile(lambda t: np.array([steering(t)]), ("delta",))


CONTROLLERS = (
    ControllerDef(
        "open_loop", "open-loop steering delta(t) = 0.02 sin(2 pi 0.2 t)", OpenLoopGains, _open_loop
    ),
)
register(
    ScenarioDef(
        name="ch10.book",
        doc=f"ch10 ({RECONSTRUCTED_NOTE}): LPV UIO fault estimation",
        chapter="ch10",
        parameters=PARAMETERS,
        metrics=figures_of_merit,
        params=VehicleSettings,
        build=build,
        controllers=CONTROLLERS,
        default_controller="open_loop",
    )
)
