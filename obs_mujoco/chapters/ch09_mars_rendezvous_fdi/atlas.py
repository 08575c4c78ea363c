"""Chapter 9's robustness atlas: the UIO bank and GLR detector beside the PID, under the
thruster fault of ch09.fault (README#atlas). The chapter has no FDI baseline."""

from ...atlas import Axis, ChapterAtlas, Design, declare
from ...survival import Bound, Survival
from .fdi import DETECTION_WINDOW

declare(
    ChapterAtlas(
        chapter="ch09",
        scenario="ch09.fault",
        survival=Survival(
            "the fault is detected within 10 s and isolated correctly, with no false alarm",
            (
                Bound(("scenario.delay",), "<=", DETECTION_WINDOW, "s"),
                Bound(("scenario.detected", "scenario.correct"), ">=", 1.0),
                Bound(("scenario.false_alarm",), "<=", 0.0),
            ),
        ),
        why="The 10 s window is the chapter's Monte Carlo criterion (its ledger's).",
        design=Design("UIO bank + GLR", "pid"),
        baseline=None,
        axes=(
            Axis("delay.action", extreme=100, resolution=1, integer=True, unit="periods"),
            Axis("delay.observation", extreme=100, resolution=1, integer=True, unit="periods"),
            Axis("param.chaser.inertia", extreme=2.0, resolution=0.05, unit="x"),
            Axis("limit.scale", extreme=0.05, resolution=0.02, unit="x"),
            Axis("dropout.p", extreme=0.95, resolution=0.05, seeds=3),
            Axis("noise.w_x", extreme=1e-3, resolution=2e-5, seeds=3, unit="rad/s"),
        ),
        grid=("delay.action", "param.chaser.inertia"),
    )
)
