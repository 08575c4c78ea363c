"""Claims of the proof chapter: MuJoCo and the ODE plant give the same closed loop, and computed
torque on the Pinocchio model tracks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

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


def _tracks(runs: dict[str, Run]) -> Outcome:
    run = runs["mujoco"]
    late = run.t >= 3.0
    err = float(np.max(np.abs(run["signals/e"][late])))
    return Outcome(f"max |e| on [3, 5] s = {err:.2e} rad", err < 5e-3)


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


def _tracking_figure(runs: dict[str, Run], path: Path) -> Path:
    """|e| per joint on a log scale with the 5e-3 rad bound over the checked window."""
    run = runs["mujoco"]
    fig = Figure(figsize=(9, 3.8))
    a = fig.subplots()
    e = np.asarray(run["signals/e"]).reshape(len(run.t), -1)
    for j in range(e.shape[1]):
        a.semilogy(run.t, np.abs(e[:, j]) + 1e-15, lw=0.8, label=f"|e{j + 1}| [rad]")
    a.hlines(5e-3, 3.0, run.t[-1], color="r", lw=1.0, label="criterion 5e-3 rad from 3 s")
    a.set_xlabel("t [s]")
    a.set_ylabel("tracking error [rad]")
    a.legend(fontsize=7)
    fig.suptitle(
        "double pendulum in MuJoCo: computed torque on the Pinocchio model, 100 Hz", fontsize=9
    )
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
declare(
    "demo",
    Claim(
        "D2",
        "computed torque on the exact Pinocchio model, sampled at "
        "100 Hz, tracks within 5e-3 rad after 3 s",
        None,
        _PAIR[:1],
        _tracks,
        _tracking_figure,
        where="not in the book (the testbed's own check)",
        criterion="max |e| on [3, 5] s < 5e-3 rad",
    ),
)
