"""Chapter 4's robustness atlas: the LPV observer-based feedback against the constant input
u = u_d it corrects (README#atlas)."""

from ...atlas import Axis, ChapterAtlas, Design, declare
from ...survival import Bound, Survival
from .model import NAMES, UNITS, XD

#: every state within 1 % of its set point x_d over the second half
RELATIVE_BOUND = 0.01

declare(
    ChapterAtlas(
        chapter="ch04",
        scenario="ch04.s2",
        survival=Survival(
            "the digester stays at its set point: every state within 1 % of x_d over the "
            "second half (the CO2 fraction with it)",
            tuple(
                Bound((f"state/{n}.max",), "<=", RELATIVE_BOUND * abs(float(xd)), unit)
                for n, unit, xd in zip(NAMES, UNITS, XD)
            ),
        ),
        why=(
            "The book's Figs 4.10-4.17 bring every state to x_d; 1 % of each set point keeps "
            "the biogas quality they show."
        ),
        design=Design("LPV observer-based", "observer_based"),
        baseline=Design("constant input u_d", "constant_ud"),
        axes=(
            Axis("delay.action", extreme=80, resolution=1, integer=True, unit="periods"),
            Axis("param.methanogenesis.mu_max", extreme=0.3, resolution=0.02, unit="x"),
            Axis("param.acidogenesis.mu_max", extreme=0.3, resolution=0.02, unit="x"),
            Axis("rate.scale", extreme=40, resolution=1, integer=True, unit="x"),
            Axis("dropout.p", extreme=0.95, resolution=0.05, seeds=3),
            Axis("noise.x5", extreme=20.0, resolution=0.5, seeds=3, unit="mmol/L"),
        ),
        grid=("delay.action", "param.methanogenesis.mu_max"),
    )
)
