"""Claims ledger of chapter 8 (see README.md beside this file)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ...claims import Claim, Outcome, declare, describe
from ...figures import plot_overlay, save_figure
from ...run import Run
from ...scenario import Scenario
from .measures import PERIOD, attitude_error_deg, comparison

S1, S2 = Scenario("ch08.s1", "baseline"), Scenario("ch08.s2", "dob")
PAIR = (("base", S1), ("dob", S2))


def _figure(runs: dict[str, Run], path: Path) -> Path:
    paths = ["state/q4", "state/w1", "state/w2", "state/w3", "signals/kss", "u/M1",
             "signals/u_reach"]
    return plot_overlay(runs, paths, path, "ch08: baseline against DOB (switch at 0.5 T)")


def _estimation_figure(runs: dict[str, Run], path: Path) -> Path:
    """Figs 8.12-8.14: the true T*_d (dashed) and the DOB estimate, one panel per component,
    the axes set by T*_d (the estimate's start-up transient is off the scale)."""
    import matplotlib.pyplot as plt
    run = runs["dob"]
    t = run.t / PERIOD
    fig, axes = plt.subplots(3, 1, figsize=(8, 6), sharex=True)
    for i, a in enumerate(axes):
        true, est = run["signals/T_star_d"][:, i], run["signals/T_hat"][:, i]
        a.plot(t, est, lw=0.7, label="T̂*_d (DOB run)")
        a.plot(t, true, "k--", lw=0.8, label="T*_d")
        lim = 1.5 * np.max(np.abs(true))
        a.set_ylim(-lim, lim)
        a.set_ylabel(f"component {i + 1} [N m]", fontsize=8)
        a.axvline(0.5, color="r", lw=0.6)
        a.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("t [orbits]; red: DOB switched on")
    fig.suptitle("ch08 (Figs 8.12-8.14): true lumped disturbance and its estimate")
    return save_figure(fig, path)


def check_same_response(runs: dict[str, Run]) -> Outcome:
    c = comparison(runs["base"], runs["dob"], 1.0, 3.0)
    err = attitude_error_deg(runs["dob"])
    return Outcome(f"max |q_base - q_dob| = {c['q_gap']:.1e}; DOB error at 1 T "
                   f"{err[np.searchsorted(runs['dob'].t, PERIOD)]:.1f} deg", c["q_gap"] < 5e-3)


def check_effort(runs: dict[str, Run]) -> Outcome:
    c = comparison(runs["base"], runs["dob"], 1.0, 3.0)
    return Outcome(f"mean |M_c| ratio {c['effort_ratio']:.0f}x, RMS |u_reach| ratio "
                   f"{c['reach_ratio']:.1e}x over [1T, 3T]", c["effort_ratio"] >= 30 and
                   c["reach_ratio"] >= 1e3)


def check_chattering(runs: dict[str, Run]) -> Outcome:
    c = comparison(runs["base"], runs["dob"], 1.0, 3.0)
    return Outcome(f"RMS |Δω| ratio {c['chatter_ratio']:.0f}x over [1T, 3T]",
                   c["chatter_ratio"] >= 100)


def check_peak_dipole(runs: dict[str, Run]) -> Outcome:
    M = np.abs(runs["base"].stack("u", ["M1", "M2", "M3"]))
    k = int(np.argmax(np.max(M, axis=1)))
    return Outcome(f"peak |M_c,i| = {M.max():.1f} A m^2 at t = {runs['base'].t[k]:.1f} s",
                   40 <= M.max() <= 60)


def check_estimation(runs: dict[str, Run]) -> Outcome:
    c = comparison(runs["base"], runs["dob"], 1.0, 3.0)
    return Outcome(f"max |T*_d - T̂*_d| over [1T, 3T] = {c['estimation_error']:.1e} N m "
                   f"(max |T*_d| {c['T_star_max']:.1e})", c["estimation_error"] < 1e-9)


describe("ch08", "Book figures are missing from the source (captions only); the orbit, field, "
         "Sun, disturbance torques and the true inertia are reconstructed [R] (README#g2-g5). "
         "Runs: S1 (baseline) and S2 (DOB from 0.5 T) over 3 T, Ts = 0.1 s, RK4.")
for claim in (
    Claim("8.6", "Fig 8.6 / text: the baseline needs nearly 50 A m^2", "nearly 50 A m^2",
          (("base", S1),), check_peak_dipole, _figure, calibrated=True,
          note="The reconstructed residual dipole was sized so that this peak comes out near "
               "the book's value (README#g4): a calibration, not an independent reproduction."),
    Claim("8.15", "Figs 8.15-8.16: the DOB run has the same attitude response as the baseline",
          "same response", PAIR, check_same_response, _figure),
    Claim("8.18", "Fig 8.18: control effort and reaching control incomparably lower with the DOB",
          "about two orders lower", PAIR, check_effort, _figure),
    Claim("8.16", "Fig 8.16: chattering visibly alleviated with the DOB", "alleviated", PAIR,
          check_chattering, _figure),
    Claim("8.12", "Figs 8.12-8.14 and (8.56): the estimate follows T*_d with |e|∞ = 1e-9 N m",
          "1e-9 N m", PAIR, check_estimation, _estimation_figure,
          note="With the reconstructed disturbances (residual dipole turning at about 2n) the "
               "filter lag alone gives about 1e-7 N m; the book's disturbances were probably "
               "smaller or slower (README#g9). The estimate still tracks within a few %."),
):
    declare("ch08", claim)
