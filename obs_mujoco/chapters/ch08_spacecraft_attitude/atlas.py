"""Chapter 8's robustness atlas: the DOB-based magnetic SMC against the baseline SMC
(README#atlas)."""

from ...atlas import Axis, ChapterAtlas, Design, declare
from ...survival import Bound, Survival

#: the attitude error at the end of the run
POINTING_BOUND = 5.0  # deg

declare(
    ChapterAtlas(
        chapter="ch08",
        scenario="ch08.s2",
        survival=Survival(
            "the spacecraft keeps pointing: the final attitude error below 5 deg",
            (Bound(("scenario.final_error_deg",), "<=", POINTING_BOUND, "deg"),),
        ),
        why=(
            "Figs 8.15-8.16 show an attitude error that settles to a few degrees with "
            "magnetic torquers only (2.8 deg at the end here); 5 deg says the design still "
            "points."
        ),
        design=Design("DOB-based SMC", "dob"),
        baseline=Design("baseline SMC", "baseline"),
        axes=(
            Axis("delay.action", extreme=40, resolution=1, integer=True, unit="periods"),
            Axis("param.spacecraft.J*", extreme=3.0, resolution=0.05, unit="x"),
            Axis("param.spacecraft.residual_dipole", extreme=20.0, resolution=0.5, unit="x"),
            Axis("rate.scale", extreme=20, resolution=1, integer=True, unit="x"),
            Axis("dropout.p", extreme=0.95, resolution=0.05, seeds=3),
            Axis("noise.w1", extreme=1e-3, resolution=2e-5, seeds=3, unit="rad/s"),
        ),
        grid=("delay.action", "param.spacecraft.J*"),
    )
)
