"""Chapter 7's robustness atlas: the adaptive global SMC (P2 on the MuJoCo arm) against
computed torque on the same Pinocchio model (README#atlas)."""

from ...atlas import Axis, ChapterAtlas, Design, declare
from ...survival import Bound, Survival
from .claims import TRACKED, TRACKED_FROM

declare(
    ChapterAtlas(
        chapter="ch07",
        scenario="ch07.mujoco",
        survival=Survival(
            "the arm still tracks: no divergence and max |e| of every joint on [4, 12] s below "
            "5e-3 rad",
            (Bound(("y/q1.max", "y/q2.max", "y/q3.max"), "<=", TRACKED, "rad"),),
        ),
        why="The bound and window are the book's claim for Figs 7.2 and 7.5.",
        design=Design("adaptive global SMC", "agsmc"),
        baseline=Design("computed torque", "computed_torque"),
        axes=(
            Axis("delay.action", extreme=40, resolution=1, integer=True, unit="periods"),
            Axis("param.*.mass", extreme=3.0, resolution=0.05, unit="x"),
            Axis("rate.scale", extreme=40, resolution=1, integer=True, unit="x"),
            Axis("dropout.p", extreme=0.9, resolution=0.05, seeds=3),
            Axis("noise.q2", extreme=5e-3, resolution=1e-4, seeds=3, unit="rad"),
            Axis("limit.u2", nominal=1000.0, extreme=5.0, resolution=5.0, unit="N*m"),
            Axis("mismatch", extreme=0.3, resolution=0.05, unit="x"),
        ),
        grid=("delay.action", "param.*.mass"),
        settings=(("metrics_from", TRACKED_FROM.t0),),
    )
)
