"""Claims ledger of chapter 6 (see README.md beside this file)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ...claims import Claim, Outcome, declare, describe
from ...figures import plot_overlay
from ...run import Run
from ...scenario import Scenario
from .scenarios import figures_of_merit

S1, S2 = Scenario("ch06.s1", "composite"), Scenario("ch06.s2", "composite")


def tracking_times(run: Run) -> list[float]:
    e = np.abs(run.stack("y", ["theta1", "theta2"]) - run.stack("r", ["theta1d", "theta2d"]))
    out = []
    for i in range(2):
        bad = np.nonzero(e[:, i] > 0.01)[0]
        out.append(float(run.t[bad[-1] + 1]) if len(bad) else 0.0)
    return out


def _figure(runs: dict[str, Run], path: Path) -> Path:
    paths = ["y/theta1", "y/theta2", "signals/psi1", "signals/psi2", "signals/tau_s",
             "signals/tau_f", "u/tau1", "u/tau2"]
    return plot_overlay(runs, paths, path, "ch06 lumped arm (book ODE): layout of Figs 6.4-6.10",
                        {"y/theta1": "r/theta1d", "y/theta2": "r/theta2d"})


def check_tracking_text(runs: dict[str, Run]) -> Outcome:
    t = tracking_times(runs["S1"])
    return Outcome(f"|e| <= 0.01 rad from {t[0]:.2f} s (link 1), {t[1]:.2f} s (link 2)",
                   max(t) <= 0.1)


def check_tracking_table(runs: dict[str, Run]) -> Outcome:
    t = tracking_times(runs["S1"])
    return Outcome(f"link 1 {t[0]:.2f} s, link 2 {t[1]:.2f} s", t[0] < t[1] < 1.0)


def check_ndo(runs: dict[str, Run]) -> Outcome:
    run = runs["S1"]
    err = float(np.max(np.abs(run["signals/d_hat"] - run["signals/truth.d"])[run.t >= 2]))
    return Outcome(f"max |d_hat - d| on [2, 12] s = {err:.5f} (analytic lag 0.00995)",
                   0.0095 <= err <= 0.0105)


def check_deflection_ratio(runs: dict[str, Run]) -> Outcome:
    m = figures_of_merit(runs["S1"])
    ratio = m["peak_|psi1|_rad"] / m["peak_|psi2|_rad"]
    return Outcome(f"peak |psi1| = {m['peak_|psi1|_rad']:.4f}, |psi2| = "
                   f"{m['peak_|psi2|_rad']:.4f} rad (ratio {ratio:.2f})", ratio > 3)


def check_torque_decay(runs: dict[str, Run]) -> Outcome:
    run = runs["S1"]
    tau = np.abs(run.stack("u", ["tau1", "tau2"]))
    late = float(np.max(np.abs(run["signals/tau_f"][run.t > 0.1])))
    return Outcome(f"max |tau| at t = {run.t[np.argmax(tau[:, 0])]:.3f} s ({tau[0, 0]:.1f}, "
                   f"{tau[0, 1]:.1f} N m); |tau_f| after 0.1 s < {late:.3f} N m",
                   bool(np.all(np.argmax(tau, axis=0) == 0)) and late < 0.2)


def check_slow_torque_link2(runs: dict[str, Run]) -> Outcome:
    peak = float(np.max(np.abs(runs["S1"]["signals/tau_s"][:, 1])))
    return Outcome(f"max |tau_s2| = {peak:.2f} N m", peak >= 10)


def check_table_torques(runs: dict[str, Run]) -> Outcome:
    m = figures_of_merit(runs["S1"])
    a, b = m["peak_|tau1|_Nm"], m["peak_|tau2|_Nm"]
    return Outcome(f"max |tau1| = {a:.1f}, |tau2| = {b:.1f} N m", 10 <= b < a < 100)


def check_payload(runs: dict[str, Run]) -> Outcome:
    a, b = figures_of_merit(runs["S1"]), figures_of_merit(runs["S2"])
    keys = ("peak_|psi1|_rad", "peak_|psi2|_rad", "peak_|tau1|_Nm", "peak_|tau2|_Nm")
    grow = {k: b[k] / a[k] for k in keys}
    return Outcome("0.3 kg / 0.145 kg: " + ", ".join(f"{k.split('_')[1]} x{v:.2f}"
                                                      for k, v in grow.items()),
                   all(v > 1 for v in grow.values()))


LUMPED = ("The plant is this project's lumped-link reconstruction (the book gives no mode "
          "shapes, README#g1): in it the soft link 2 (Ks2 = 2.5 N m/rad plus the payload) deflects about 4x "
          "more than link 1, the reverse of the book's figures.")
describe("ch06", "Book ODE plant = lumped-link reconstruction of the assumed-modes model "
         "(README#g1), N = 2, RK4 at 2e-4 s with the controller sampled at the same step; reference "
         "(6.63) read as B (README#g21). Fig 6.17 contradicts Fig 6.16 and the text (README#g23) and is not "
         "checked.")
_S1, _BOTH = (("S1", S1),), (("S1", S1), ("S2", S2))
for claim in (
    Claim("6.4-text", "text: tracking within 0.1 s", "0.1 s", _S1, check_tracking_text, _figure,
          note="Table 6.4 itself gives a few tenths of a second (README#g23)."),
    Claim("6.4-T6.4", "Fig 6.4 / Table 6.4: tracking in a few tenths of a second, link 1 faster",
          "a few tenths of a second", _S1, check_tracking_table, _figure),
    Claim("NDO", "the NDO estimates the unmatched disturbance (6.64)", None, _S1, check_ndo,
          _figure, note="d = 0.1 sin t violates Assumption 1 (d' -> 0): a lag of 0.00995 stays."),
    Claim("6.7", "Figs 6.5-6.7: link 1 deflects about 10x more than link 2", "1e-2 vs 1e-3",
          _S1, check_deflection_ratio, _figure, note=LUMPED),
    Claim("6.10", "Figs 6.9-6.10: torques large at first, then decaying to small values",
          "large then decaying", _S1, check_torque_decay, _figure),
    Claim("6.8", "Fig 6.8: link-2 slow torque of tens of N m", "axis [-20, 40] N m", _S1,
          check_slow_torque_link2, _figure,
          note="The lumped link 2 and its payload need less than 1 N m of slow torque."),
    Claim("T6.4-torque", "Table 6.4: maximum torques of tens of N m, link 1 larger", "tens of N m",
          _S1, check_table_torques, _figure),
    Claim("6.11-6.16", "heavier payload (0.3 kg): larger deflections and larger inputs",
          "small increase", _BOTH, check_payload, _figure),
):
    declare("ch06", claim)
