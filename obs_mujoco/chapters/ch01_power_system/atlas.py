"""Chapter 1's robustness atlas: the polynomial observer-based excitation control of the
three-machine system against its linear counterpart (README#atlas)."""

from ...atlas import Axis, ChapterAtlas, Design, declare
from ...survival import Bound, Survival

#: the kick damped to 0.01 rad by 10 s: max |Δδ1|, |Δδ2| over the last second
ANGLE_BOUND, LAST_SECOND = 0.01, 9.0

declare(
    ChapterAtlas(
        chapter="ch01",
        scenario="ch01.ps",
        survival=Survival(
            "the kick is damped: |Δδ1| and |Δδ2| below 0.01 rad over [9, 10] s",
            (Bound(("state/d_delta1.max", "state/d_delta2.max"), "<=", ANGLE_BOUND, "rad"),),
        ),
        why=(
            "The book's simulation damps the rotor angles within the 10 s it shows; 0.01 rad "
            "over the last second says the kick has died out."
        ),
        design=Design("polynomial observer-based", "obs_poly"),
        baseline=Design("linear observer-based", "obs_lin"),
        axes=(
            Axis("delay.action", extreme=400, resolution=4, integer=True, unit="periods"),
            Axis("param.machine*.inertia", extreme=0.1, resolution=0.02, unit="x"),
            Axis("param.machine*.damping", extreme=0.01, resolution=0.02, unit="x"),
            Axis("rate.scale", extreme=200, resolution=2, integer=True, unit="x"),
            Axis("dropout.p", extreme=0.95, resolution=0.05, seeds=3),
            Axis("noise.d_omega1", extreme=0.05, resolution=1e-3, seeds=3, unit="rad/s"),
        ),
        grid=("delay.action", "param.machine*.inertia"),
        settings=(("metrics_from", LAST_SECOND),),
    )
)
