"""Chapter 10's robustness atlas: the LPV unknown-input observer against a Luenberger observer
with the same thresholds, both beside the same runs (README#atlas)."""

from ...atlas import Axis, ChapterAtlas, Design, declare
from ...survival import Bound, Survival
from .scenarios import DETECTION_DELAY


def detects(monitor: str) -> Survival:
    """The criterion on one monitor's alarms."""
    return Survival(
        f"{monitor}: both faults detected within 0.1 s, no false alarm before them",
        (
            Bound(
                (f"scenario.{monitor}_delay_a", f"scenario.{monitor}_delay_s"),
                "<=",
                DETECTION_DELAY,
                "s",
            ),
            Bound((f"scenario.{monitor}_false_a", f"scenario.{monitor}_false_s"), "<=", 0.0),
        ),
    )


declare(
    ChapterAtlas(
        chapter="ch10",
        scenario="ch10.book",
        survival=detects("uio"),
        why="The 0.1 s delay and no false alarm are the chapter's detection row.",
        design=Design("LPV UIO", "open_loop", survival=detects("uio")),
        baseline=Design("Luenberger observer", "open_loop", survival=detects("luenberger")),
        axes=(
            Axis("delay.observation", extreme=100, resolution=1, integer=True, unit="periods"),
            Axis("param.*_tyres.cornering_stiffness", extreme=0.3, resolution=0.02, unit="x"),
            Axis("param.vehicle.mass", extreme=2.0, resolution=0.05, unit="x"),
            Axis("noise.scale", extreme=10.0, resolution=0.25, seeds=3, unit="x"),
            Axis("dropout.p", extreme=0.95, resolution=0.05, seeds=3),
            Axis("rate.scale", extreme=20, resolution=1, integer=True, unit="x"),
        ),
        grid=("param.*_tyres.cornering_stiffness", "noise.scale"),
    )
)
