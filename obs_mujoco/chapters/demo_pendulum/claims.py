"""Claims of the proof chapter: MuJoCo and the ODE plant give the same closed loop, and computed
torque on the Pinocchio model tracks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ...claim_kinds import Signal, Window, bound
from ...claims import Claim, Outcome, declare
from ...figures import save_figure
from ...run import Run
from ...scenario import Scenario


def _max_state_gap(runs: dict[str, Run]) -> Outcome:
    a, b = runs["mujoco"], runs["ode"]
    gap = max(
        float(np.max(np.abs(a.arrays["state"][n] - b.arrays["state"][n])))
        for n in a.arrays["state"]
    )
    return Outcome(f"max |x_mujoco - x_ode| = {gap:.2e}", gap < 1e-9)


def _gap_figure(runs: dict[str, Run], path: Path) -> Path:
    """The agreement itself: |x_mujoco - x_ode| per state on a log scale (the two curves of
    the states lie on each other)."""
    a, b = runs["mujoco"], runs["ode"]
    fig = Figure(figsize=(9, 3.8))
    ax = fig.subplots()
    for n in a.arrays["state"]:
        unit = a.units.get("state", {}).get(n, "")
        ax.semilogy(
            a.t,
            np.abs(a[f"state/{n}"] - b[f"state/{n}"]) + 1e-18,
            lw=0.8,
            label=f"|{n} MuJoCo - ODE| [{unit}]",
        )
    ax.axhline(1e-9, color="r", lw=0.8, label="criterion 1e-9")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("difference (exact 0 drawn at 1e-18)")
    ax.legend(fontsize=7)
    fig.suptitle("double pendulum: MuJoCo against the ODE plant, same controller", fontsize=9)
    return save_figure(fig, path)


_PAIR = (
    ("mujoco", Scenario("demo.pendulum.mujoco", "computed_torque")),
    ("ode", Scenario("demo.pendulum.ode", "computed_torque")),
)
declare(
    "demo",
    Claim(
        "D1",
        "MuJoCo (RK4, 1 ms) and the ODE plant (RK4, 1 ms) give the same closed loop",
        None,
        _PAIR,
        _max_state_gap,
        _gap_figure,
        where="not in the book (the testbed's own check)",
        criterion="max |x_mujoco - x_ode| over every state < 1e-9",
    ),
)
#: the computed-torque loop's tracking band (rad) and the window it is checked on
TRACKED, TRACKED_FROM = 5e-3, Window(3.0)
declare(
    "demo",
    bound(
        id="D2",
        text="computed torque on the exact Pinocchio model, sampled at 100 Hz, tracks within "
        "5e-3 rad after 3 s",
        book_value=None,
        where="not in the book (the testbed's own check)",
        run=_PAIR[0],
        signal=Signal("e", "rad", lambda run: run["signals/e"]),
        limit=TRACKED,
        window=TRACKED_FROM,
        measured="max |e| on {window} s = {value:.2e} rad",
        title="double pendulum in MuJoCo: computed torque on the Pinocchio model, 100 Hz",
    ),
)
