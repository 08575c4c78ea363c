"""Claims of the proof chapter: MuJoCo and the ODE plant give the same closed loop, and computed
torque on the Pinocchio model tracks."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ...claims import Claim, Outcome, declare
from ...figures import plot_overlay
from ...run import Run
from ...scenario import Scenario


def _max_state_gap(runs: dict[str, Run]) -> Outcome:
    a, b = runs["mujoco"], runs["ode"]
    gap = max(float(np.max(np.abs(a.arrays["state"][n] - b.arrays["state"][n])))
              for n in a.arrays["state"])
    return Outcome(f"max |x_mujoco - x_ode| = {gap:.2e}", gap < 1e-9)


def _tracks(runs: dict[str, Run]) -> Outcome:
    run = runs["mujoco"]
    late = run.t >= 3.0
    err = float(np.max(np.abs(run["signals/e"][late])))
    return Outcome(f"max |e| on [3, 5] s = {err:.2e} rad", err < 5e-3)


def _overlay(runs: dict[str, Run], path: Path) -> Path:
    return plot_overlay(runs, ["state/q1", "state/q2", "u/tau1", "u/tau2"], path,
                        "double pendulum: MuJoCo against the ODE plant")


_PAIR = (("mujoco", Scenario("demo.pendulum.mujoco", "computed_torque")),
         ("ode", Scenario("demo.pendulum.ode", "computed_torque")))
declare("demo", Claim("D1", "MuJoCo (RK4, 1 ms) and the ODE plant (RK4, 1 ms) give the same "
                            "closed loop", None, _PAIR, _max_state_gap, _overlay))
declare("demo", Claim("D2", "computed torque on the exact Pinocchio model, sampled at "
                            "100 Hz, tracks within 5e-3 rad after 3 s", None, _PAIR[:1], _tracks))
