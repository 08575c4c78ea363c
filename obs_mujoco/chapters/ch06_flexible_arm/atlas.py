"""Chapter 6's robustness atlas: the composite (slow + fast) control against rigid computed
torque on the book's ODE arm (README#atlas)."""

from ...atlas import Axis, ChapterAtlas, Design, declare
from ...survival import Bound, Survival

#: tracking within 0.1 rad from 2 s on, both joints
TRACKING_BOUND, FROM = 0.1, 2.0
DURATION = 6.0  # s, half the book's 12 s: the bound's window [2, 6] s holds the tracking

declare(
    ChapterAtlas(
        chapter="ch06",
        scenario="ch06.s1",
        survival=Survival(
            "the arm tracks: |θ1 - θ1d| and |θ2 - θ2d| below 0.1 rad from 2 s on",
            (Bound(("y/theta1.max", "y/theta2.max"), "<=", TRACKING_BOUND, "rad"),),
        ),
        why=(
            "The book's Table 6.4 gives tracking times of 0.3 and 0.4 s (0.28 / 0.64 s here); "
            "0.1 rad from 2 s on asks that the arm still tracks, with margin. The tip "
            "deflection is not bounded: the lumped link 2 already leaves Fig 6.7's ranges "
            "(the ledger's Fig 6.7 row)."
        ),
        design=Design("composite control", "composite"),
        baseline=Design("rigid computed torque", "rigid_ct"),
        axes=(
            Axis("delay.action", extreme=200, resolution=2, integer=True, unit="periods"),
            Axis("param.payload.mass", extreme=6.0, resolution=0.1, unit="x"),
            Axis("param.joint2.stiffness", extreme=0.1, resolution=0.02, unit="x"),
            Axis("rate.scale", extreme=100, resolution=1, integer=True, unit="x"),
            Axis("dropout.p", extreme=0.95, resolution=0.05, seeds=3),
        ),
        grid=("delay.action", "param.payload.mass"),
        settings=(("metrics_from", FROM), ("duration", DURATION)),
    )
)
