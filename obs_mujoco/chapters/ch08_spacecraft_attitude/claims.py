"""Claims ledger of chapter 8 (see README.md beside this file)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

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
    run = runs["dob"]
    t = run.t / PERIOD
    fig = Figure(figsize=(8, 6))
    axes = fig.subplots(3, 1, sharex=True)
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


def _response_figure(runs: dict[str, Run], path: Path) -> Path:
    """Figs 8.15-8.16: the attitude error of both runs, and their difference on a log scale."""
    base, dob = runs["base"], runs["dob"]
    fig = Figure(figsize=(9, 5))
    a, b = fig.subplots(2, 1, sharex=True)
    for key, run in runs.items():
        a.semilogy(run.t / PERIOD, attitude_error_deg(run) + 1e-9, lw=0.7, label=key)
    a.set_ylabel("error angle [deg]")
    a.legend(fontsize=7)
    gap = np.max(np.abs(base.stack("state", ["q1", "q2", "q3", "q4"])
                        - dob.stack("state", ["q1", "q2", "q3", "q4"])), axis=1)
    b.semilogy(base.t / PERIOD, gap + 1e-12, lw=0.7, label="max |q_base - q_dob|")
    b.axhline(5e-3, color="r", lw=0.8, label="criterion 5e-3")
    b.axvline(0.5, color="k", ls=":", lw=0.8, label="DOB switched on (0.5 T)")
    b.set_xlabel("t [orbits]")
    b.set_ylabel("quaternion gap")
    b.legend(fontsize=7)
    fig.suptitle("ch08 Figs 8.15-8.16: same attitude response with and without the DOB",
                 fontsize=9)
    return save_figure(fig, path)


def _effort_figure(runs: dict[str, Run], path: Path) -> Path:
    """Fig 8.18: |M_c| and |u_reach| of both runs on a log scale."""
    fig = Figure(figsize=(9, 5))
    a, b = fig.subplots(2, 1, sharex=True)
    for key, run in runs.items():
        a.semilogy(run.t / PERIOD, np.linalg.norm(run.stack("u", ["M1", "M2", "M3"]), axis=1)
                   + 1e-12, lw=0.6, label=key)
        b.semilogy(run.t / PERIOD, np.linalg.norm(run["signals/u_reach"], axis=1) + 1e-15,
                   lw=0.6, label=key)
    a.set_ylabel("|M_c| [A m^2]")
    b.set_ylabel("|u_reach| [N m]")
    for ax in (a, b):
        ax.axvspan(1.0, 3.0, color="0.93", zorder=0, label="compared on [1 T, 3 T]")
        ax.legend(fontsize=7)
    b.set_xlabel("t [orbits]")
    fig.suptitle("ch08 Fig 8.18: control effort and reaching control", fontsize=9)
    return save_figure(fig, path)


def _chattering_figure(runs: dict[str, Run], path: Path) -> Path:
    """Fig 8.16: sample-to-sample rate changes |Δω| of both runs over one orbit."""
    fig = Figure(figsize=(9, 3.8))
    a = fig.subplots()
    for key, run in runs.items():
        w = run.stack("state", ["w1", "w2", "w3"])
        dw = np.linalg.norm(np.diff(w, axis=0), axis=1)
        a.semilogy(run.t[1:] / PERIOD, dw + 1e-15, lw=0.5, label=f"|Δω| {key}")
    a.axvspan(1.0, 3.0, color="0.93", zorder=0, label="compared on [1 T, 3 T]")
    a.set_xlabel("t [orbits]")
    a.set_ylabel("|Δω| per sample [rad/s]")
    a.legend(fontsize=7)
    fig.suptitle("ch08 Fig 8.16: chattering with and without the DOB", fontsize=9)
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
          "same response", PAIR, check_same_response, _response_figure),
    Claim("8.18", "Fig 8.18: control effort and reaching control incomparably lower with the DOB",
          "about two orders lower", PAIR, check_effort, _effort_figure),
    Claim("8.16", "Fig 8.16: chattering visibly alleviated with the DOB", "alleviated", PAIR,
          check_chattering, _chattering_figure),
    Claim("8.12", "Figs 8.12-8.14 and (8.56): the estimate follows T*_d with |e|∞ = 1e-9 N m",
          "1e-9 N m", PAIR, check_estimation, _estimation_figure,
          note="With the reconstructed disturbances (residual dipole turning at about 2n) the "
               "filter lag alone gives about 1e-7 N m; the book's disturbances were probably "
               "smaller or slower (README#g9). The estimate still tracks within a few %."),
):
    declare("ch08", claim)
