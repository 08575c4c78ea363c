"""Chapter 2's robustness atlas: the TS observer-based PDC against the gain-scheduled PI on the
wind steps of Fig 2.9 (README#atlas)."""

from ...atlas import Axis, ChapterAtlas, Design, declare
from ...survival import Bound, Survival
from .model import RPM

#: rotor overspeed below 1.5 rpm over the whole run (rad/s on the filtered speed error)
OVERSPEED_BOUND = 1.5 / RPM

declare(
    ChapterAtlas(
        chapter="ch02",
        scenario="ch02.s1",
        survival=Survival(
            "the rotor keeps its speed: the filtered speed error stays below 1.5 rpm",
            (Bound(("y/dw_m.max",), "<=", OVERSPEED_BOUND, "rad/s"),),
        ),
        why=(
            "Fig 2.9's rotor speed stays within about 1 rpm of rated through the wind steps; "
            "1.5 rpm keeps that with margin (0.083 rad/s = 0.8 rpm here)."
        ),
        design=Design("TS observer-based PDC", "ts_v_obs"),
        baseline=Design("gain-scheduled PI", "gs_pi"),
        axes=(
            Axis("delay.action", extreme=200, resolution=2, integer=True, unit="periods"),
            Axis("param.rotor.inertia", extreme=0.2, resolution=0.02, unit="x"),
            Axis("param.pitch.time_constant", extreme=20.0, resolution=0.25, unit="x"),
            Axis("rate.scale", extreme=50, resolution=1, integer=True, unit="x"),
            Axis("dropout.p", extreme=0.95, resolution=0.05, seeds=3),
            Axis("noise.dw_m", extreme=0.05, resolution=1e-3, seeds=3, unit="rad/s"),
        ),
        grid=("delay.action", "param.rotor.inertia"),
        settings=(("metrics_from", 0.0),),
    )
)
