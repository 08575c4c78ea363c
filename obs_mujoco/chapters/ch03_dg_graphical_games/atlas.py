"""Chapter 3's robustness atlas: the learned distributed policy against the initial gains,
noise-free T6 (README#atlas)."""

from ...atlas import Axis, ChapterAtlas, Design, declare
from ...survival import Bound, Survival

#: the units synchronised with the leader within 0.05 pu over the second half
SYNC_BOUND = 0.05
UNITS = (1, 2, 3, 4, 5)

declare(
    ChapterAtlas(
        chapter="ch03",
        scenario="ch03.t6",
        survival=Survival(
            "the units stay synchronised: every unit within 0.05 pu of the leader over the "
            "second half",
            (Bound(tuple(f"y/v{i}_a.max" for i in UNITS), "<=", SYNC_BOUND, "pu"),),
        ),
        why=(
            "The book shows the units synchronising to the leader with no number; 0.05 pu is "
            "five times the measurement noise the chapter assumes."
        ),
        design=Design("learned policy", "pi"),
        baseline=Design("initial gains", "initial"),
        axes=(
            Axis("delay.action", extreme=40, resolution=1, integer=True, unit="periods"),
            Axis("delay.observation", extreme=40, resolution=1, integer=True, unit="periods"),
            Axis("param.units.input_gain", extreme=0.05, resolution=0.02, unit="x"),
            Axis("dropout.p", extreme=0.95, resolution=0.05, seeds=3),
            Axis("noise.v1_a", extreme=0.2, resolution=0.005, seeds=3, unit="pu"),
        ),
        grid=("delay.action", "param.units.input_gain"),
    )
)
