"""Chapter 5's robustness atlas: the recursive TSMC on the MuJoCo robot of a drifting deck
against Kanayama's tracker (README#atlas)."""

from ...atlas import Axis, ChapterAtlas, Design, declare
from ...survival import Bound, Survival

#: |x1e|, |x2e|, |x3e| over the last half: the book's figures show them converging to 0; the
#: robot on a drifting deck keeps x2e, x3e near 0.12 m, rad, so 0.2 says "still bounded"
ERROR_BOUND = 0.2

declare(
    ChapterAtlas(
        chapter="ch05",
        scenario="ch05.m1",
        survival=Survival(
            "the errors stay bounded: |x1e|, |x2e|, |x3e| below 0.2 over the last half",
            (Bound(("scenario.x1e", "scenario.x2e", "scenario.x3e"), "<=", ERROR_BOUND),),
        ),
        why=(
            "The book shows convergence to 0 on its ideal plant; on the drifting deck x2e and "
            "x3e stay near 0.12, so the bound asks for boundedness with margin."
        ),
        design=Design("recursive TSMC", "tsmc"),
        baseline=Design("Kanayama tracker", "kanayama"),
        axes=(
            Axis("delay.action", extreme=200, resolution=2, integer=True, unit="periods"),
            Axis("param.chassis.mass", extreme=5.0, resolution=0.1, unit="x"),
            Axis("rate.scale", extreme=100, resolution=1, integer=True, unit="x"),
            Axis("dropout.p", extreme=0.95, resolution=0.05, seeds=3),
            Axis("drift_scale", extreme=0.5, resolution=0.01, unit="m/s per unit d"),
            Axis("push_force", extreme=30.0, resolution=0.5, unit="N"),
        ),
        grid=("delay.action", "drift_scale"),
    )
)
