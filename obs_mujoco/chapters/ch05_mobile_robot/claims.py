"""Claims ledger of chapter 5 (see README.md beside this file): the book benchmark B1 as printed,
its f = 0 variant, and the design on the MuJoCo robot."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ...claim_kinds import Signal, Window, bound
from ...claims import TOLERANCE, Claim, Draw, Outcome, declare, describe
from ...figures import plot_overlay, save_figure
from ...metrics import chattering_index, rms
from ...run import Run
from ...scenario import Scenario

B1, B0 = Scenario("ch05.b1", "tsmc"), Scenario("ch05.b0", "tsmc")
B1F = Scenario("ch05.b1", "tsmc", (("mode", "filter"), ("obs", "sat")))
#: Fig 5.2 (A): x1e at 0 (within this) from 1.2 s to the end of the 3.8 s the book shows
CONVERGED, CONVERGED_ON = 1e-3, Window(1.2, 3.8)
#: Fig 5.4 (B): u2 on u2d (within this) on [1.5, 3.8] s
U2_JOINED, U2_JOINED_ON = 0.1, Window(1.5, 3.8)
#: the filtered DOB estimate on the true d (within this) on [0.5, 2.5] s
RECOVERED, RECOVERED_ON = 0.15, Window(0.5, 2.5)


def at(run: Run, name: str, t: float) -> float:
    return float(run[f"signals/{name}"][int(np.argmin(np.abs(run.t - t)))])


def zero_dynamics_gain(t: np.ndarray) -> np.ndarray:
    """c(t) = u1d + 2 (1 - x1d^2) of x3e' = -c x3e + d on sigma1 = 0 (README#g22), x1d(0) = 0."""
    x1d = t - 1 + np.exp(-t)
    return (1 - np.exp(-t)) + 2 * (1 - x1d**2)


def _figure(runs: dict[str, Run], path: Path) -> Path:
    paths = [
        "signals/x1e",
        "signals/x2e",
        "signals/x3e",
        "signals/s",
        "signals/sigma1",
        "signals/sigma2",
        "signals/sigma3",
        "y/u1",
        "y/u2",
    ]
    return plot_overlay(
        runs,
        paths,
        path,
        "ch05: layout of Figs 5.2-5.4",
        {"y/u1": "signals/u1d", "y/u2": "signals/u2d"},
    )


def _window_figure(
    names: tuple[str, ...],
    window: tuple[float, float],
    bound: float,
    title: str,
    against: dict[str, str] | None = None,
) -> Draw:
    """The signals the claim measures on a log scale (or against their desired values), with
    the checked window and the bound."""

    def draw(runs: dict[str, Run], path: Path) -> Path:
        run = runs["B1"]
        fig = Figure(figsize=(9, 3.8))
        a = fig.subplots()
        for n in names:
            x = run[f"signals/{n}" if n not in ("u1", "u2") else f"y/{n}"]
            if against:
                (line,) = a.plot(run.t, x, lw=0.9, label=n)
                a.plot(
                    run.t,
                    run[against[n]],
                    "--",
                    color=line.get_color(),
                    lw=0.8,
                    label=f"{against[n].split('/')[1]} (desired)",
                )
            else:
                a.semilogy(run.t, np.abs(x) + 1e-12, lw=0.8, label=f"|{n}|")
        a.axvspan(
            *window, color="0.92", zorder=0, label=f"checked on [{window[0]:g}, {window[1]:g}] s"
        )
        if not against:
            a.axhline(bound, color="r", lw=0.8, label=f"criterion {bound:g}")
        a.set_xlabel("t [s]")
        a.legend(fontsize=7)
        fig.suptitle(title, fontsize=9)
        return save_figure(fig, path)

    return draw


def _zero_dynamics_figure(runs: dict[str, Run], path: Path) -> Path:
    fig = Figure(figsize=(8, 5.5))
    a, b = fig.subplots(2, 1, sharex=True)
    t = np.linspace(0, 4, 401)
    a.plot(t, zero_dynamics_gain(t), label="c(t) = u1d + 2(1 - x1d^2), f as printed")
    a.plot(t, 1 - np.exp(-t), label="c(t) = u1d, f = 0")
    a.axhline(0, color="k", lw=0.6)
    a.set_ylabel("zero-dynamics gain")
    a.legend(fontsize=7)
    for key, run in runs.items():
        b.semilogy(run.t, np.abs(run["signals/x3e"]) + 1e-12, label=f"|x3e| {key}")
    b.set_ylabel("|x3e|")
    b.set_xlabel("t [s]")
    b.legend(fontsize=7)
    fig.suptitle("ch05: on sigma1 = 0, x3e' = -c(t) x3e + d; c < 0 after 2.07 s (README#g22)")
    return save_figure(fig, path)


def _ranges_figure(runs: dict[str, Run], path: Path) -> Path:
    """Each surface over the run with the y-axis range of Fig 5.3 as a band (symlog scale)."""
    run = runs["B1"]
    fig = Figure(figsize=(9, 7))
    for a, (k, (lo, hi)) in zip(fig.subplots(4, 1, sharex=True), FIG_5_3.items()):
        a.plot(run.t, run[f"signals/{k}"], lw=0.8, label=k)
        a.axhspan(lo, hi, color="g", alpha=0.15, label=f"Fig 5.3 axis [{lo:g}, {hi:g}]")
        a.set_yscale("symlog", linthresh=1.0)
        a.set_ylabel(k)
        a.legend(fontsize=7, loc="upper left")
    a.set_xlabel("t [s]")
    fig.suptitle(
        "ch05 Fig 5.3, B1: the surfaces against the book's axis ranges (symlog)", fontsize=9
    )
    return save_figure(fig, path)


def _chattering_figure(title: str) -> Draw:
    """u1, u2 and the applied accelerations v1, v2 over the run, each with its chattering
    index."""

    def draw(runs: dict[str, Run], path: Path) -> Path:
        run = runs["B1"]
        k = int(round(CHATTER_WINDOW_S / float(run.t[1] - run.t[0])))
        fig = Figure(figsize=(9, 5))
        axes = fig.subplots(2, 1, sharex=True)
        for a, names, unit in (
            (axes[0], ("y/u1", "y/u2"), "u [1/s]"),
            (axes[1], ("u/v1", "u/v2"), "v [1/s^3]"),
        ):
            for p in names:
                a.plot(
                    run.t,
                    run[p],
                    lw=0.7,
                    label=f"{p.split('/')[1]}: chattering index {chattering_index(run[p], k):.1e}",
                )
            a.set_ylabel(unit)
            a.legend(fontsize=7)
        axes[1].set_yscale("symlog", linthresh=1.0)
        axes[-1].set_xlabel("t [s]")
        fig.suptitle(title + f" (criterion: index of u1, u2 < {CHATTER_FREE:g})", fontsize=9)
        return save_figure(fig, path)

    return draw


def _sign_estimate_figure(runs: dict[str, Run], path: Path) -> Path:
    """The raw sign-function estimate d_hat against d over the checked window."""
    run = runs["B1"]
    fig = Figure(figsize=(9, 3.8))
    a = fig.subplots()
    a.plot(run.t, run["signals/d_hat"], lw=0.5, label="d_hat of (5.11), sign function")
    a.plot(run.t, run["signals/truth.d"], "k--", lw=1.0, label="d (truth)")
    a.axvspan(0.5, 2.5, color="0.92", zorder=0, label="checked on [0.5, 2.5] s")
    a.set_xlabel("t [s]")
    a.set_ylabel("d [1/s]")
    a.set_ylim(*np.percentile(run["signals/d_hat"], [1, 99]) * 1.2)
    a.legend(fontsize=7)
    fig.suptitle(
        "ch05 (5.11), B1: the book's disturbance estimate switches around d "
        "(limits: 1-99 % of d_hat)",
        fontsize=9,
    )
    return save_figure(fig, path)


def check_x2e_x3e(runs: dict[str, Run]) -> Outcome:
    run = runs["B1"]
    return Outcome(
        f"x3e(3 s) = {at(run, 'x3e', 3.0):.1f}; |state| > 1e6 at t = {run.diverged_at} s",
        run.diverged_at is None and abs(at(run, "x3e", 3.9)) < 0.1,
    )


#: the y-axis ranges of Fig 5.3 (A)-(D)
FIG_5_3 = {
    "s": (-2.0, 1.0),
    "sigma1": (-1.0, 2.0),
    "sigma2": (-5.0, 10.0),
    "sigma3": (-100.0, 200.0),
}
SURFACE_BAND = 1e-2


def reached_and_left(run: Run, name: str, band: float = SURFACE_BAND) -> tuple[float, float]:
    """When |name| first enters ``band`` and when it last leaves it (NaN: never enters; the end
    of the run: never leaves)."""
    x = np.abs(run[f"signals/{name}"])
    inside = np.nonzero(x <= band)[0]
    if not len(inside):
        return float("nan"), float("nan")
    outside = np.nonzero(x[inside[0] :] > band)[0]
    return float(run.t[inside[0]]), float(run.t[inside[0] + outside[0]]) if len(outside) else float(
        run.t[-1]
    )


def check_surfaces(runs: dict[str, Run]) -> Outcome:
    run = runs["B1"]
    times = {k: reached_and_left(run, k) for k in FIG_5_3}
    stays = all(left >= run.t[-1] for _, left in times.values()) and run.diverged_at is None
    return Outcome(
        "within 1e-2 from -> until: "
        + ", ".join(f"{k} {a:.2f} -> {b:.2f} s" for k, (a, b) in times.items())
        + f"; run ends at {run.t[-1]:.2f} s",
        stays,
    )


def check_surface_ranges(runs: dict[str, Run]) -> Outcome:
    run = runs["B1"]
    spans = {
        k: (float(run[f"signals/{k}"].min()), float(run[f"signals/{k}"].max())) for k in FIG_5_3
    }
    ok = all(FIG_5_3[k][0] <= lo and hi <= FIG_5_3[k][1] for k, (lo, hi) in spans.items())
    return Outcome(", ".join(f"{k} in [{lo:.3g}, {hi:.3g}]" for k, (lo, hi) in spans.items()), ok)


def check_chattering(runs: dict[str, Run]) -> Outcome:
    run = runs["B1"]
    k = CHATTER_WINDOW_S / float(run.t[1] - run.t[0])
    idx = {
        n: chattering_index(run[p], int(round(k)))
        for n, p in (("u1", "y/u1"), ("u2", "y/u2"), ("v1", "u/v1"), ("v2", "u/v2"))
    }
    return Outcome(
        f"chattering index on [0, {run.t[-1]:.2f}] s: "
        + ", ".join(f"{n} {v:.1e}" for n, v in idx.items()),
        max(idx["u1"], idx["u2"]) < CHATTER_FREE,
    )


def check_alleviated(runs: dict[str, Run]) -> Outcome:
    return Outcome(
        "not run: no conventional SMC of the chained form is in the testbed to compare with", False
    )


def check_sign_estimate(runs: dict[str, Run]) -> Outcome:
    run = runs["B1"]
    inside = (run.t >= 0.5) & (run.t <= 2.5)
    d, d_hat = run["signals/truth.d"][inside], run["signals/d_hat"][inside]
    rel = rms(d_hat - d) / rms(d)
    return Outcome(
        f"RMS |d_hat - d| / RMS d on [0.5, 2.5] s = {rel:.2f} (the raw switching estimate)",
        rel <= TOLERANCE,
    )


#: the window of the moving average that separates chattering from the signal, and the share of
#: total variation below which a signal is called chattering-free
CHATTER_WINDOW_S, CHATTER_FREE = 0.01, 0.01


def check_u1(runs: dict[str, Run]) -> Outcome:
    run = runs["B1"]
    late = run.t >= 1.2
    gap = float(np.max(np.abs(run["y/u1"][late] - run["signals/u1d"][late])))
    return Outcome(
        f"u1 from {run['y/u1'][0]:.0f}, min {run['y/u1'].min():.2f}; |u1 - u1d| "
        f"after 1.2 s < {gap:.1e}",
        gap < 1e-3,
    )


def check_f0(runs: dict[str, Run]) -> Outcome:
    run = runs["B0"]
    x3e = at(run, "x3e", 4.0)
    return Outcome(
        f"f = 0: no blow-up, x2e + x3e = {at(run, 'x2e', 4.0) + x3e:.1e}, "
        f"x3e(4 s) = {x3e:.3f} (bounded, not 0)",
        run.diverged_at is None and 0 < x3e < 1,
    )


describe(
    "ch05",
    "B1: the benchmark as printed (5.29)-(5.32), oracle mode (true d, d', d'', s', "
    "the assumption of Theorem 2's proof), sgn observer, book form, RK4 at 1e-4 s with "
    "the controller sampled at the same step. The published convergence of x2e and x3e "
    "cannot be reproduced by any correct simulation: see the zero-dynamics figure (row "
    "5.2-BC) and README#g22.",
)
for claim in (
    bound(
        id="5.2-A",
        text="x1e converges quickly to 0",
        book_value="quick convergence of the tracking errors to the origin",
        where="Section 4, on Fig 5.2 (A)",
        run=("B1", B1),
        signal=Signal("x1e", "1", lambda run: run["signals/x1e"]),
        limit=CONVERGED,
        window=CONVERGED_ON,
        measured="max |x1e| on {window} s = {value:.1e}",
        title="ch05 Fig 5.2(A), B1",
    ),
    Claim(
        "5.2-BC",
        "x2e and x3e converge to 0",
        "quick convergence of the tracking errors to the origin (Fig 5.2 B, C)",
        (("B1", B1), ("B0", B0)),
        check_x2e_x3e,
        _zero_dynamics_figure,
        where="Section 4, on Fig 5.2 (B, C)",
        criterion="no blow-up over the 4 s shown and |x3e(3.9 s)| < 0.1",
        note="sigma1 = x2e + x3e leaves one uncontrolled direction: on sigma1 = 0, "
        "x3e' = -c(t) x3e + d with c(t) = u1d + 2(1 - x1d^2), which turns negative at "
        "2.07 s, so x3e grows like e^12 and the state blows up before 4 s. Even with f = 0 "
        "(c = u1d > 0) x3e settles near d/u1d, not 0: if all three errors were 0 the third "
        "error equation would give d = 0.",
    ),
    Claim(
        "5.3",
        "the sliding surfaces s, sigma1, sigma2, sigma3 reach 0 in finite time and stay",
        "finite-time convergence of the proposed TSMC sliding surfaces to the origin",
        (("B1", B1),),
        check_surfaces,
        _window_figure(
            ("s", "sigma1", "sigma2", "sigma3"),
            (0.0, 3.88),
            SURFACE_BAND,
            "ch05 Fig 5.3, B1: the sliding surfaces over the whole run",
        ),
        where="Section 4, on Fig 5.3",
        criterion="each surface enters |.| <= 1e-2 and stays there to the end of the 4 s shown",
        note="They reach 0 by 1.8 s and stay until the zero dynamics drive the state away "
        "(after about 2.5 s, row 5.2-BC).",
    ),
    Claim(
        "5.3-ranges",
        "the surfaces stay inside the axes of Fig 5.3",
        "axes: s -2 to 1, sigma1 -1 to 2, sigma2 -5 to 10, sigma3 -100 to 200",
        (("B1", B1),),
        check_surface_ranges,
        _ranges_figure,
        where="Fig 5.3 (A)-(D)",
        criterion="min and max of each surface over the run inside its axis",
        note="s(0) = 1.5 with the printed initial conditions already exceeds the s axis "
        "(README#g21).",
    ),
    Claim(
        "5.4-A",
        "u1 starts at 2 and joins u1d",
        "u1 starts at 2 and joins u1d = 1 - e^-t (Fig 5.4 A)",
        (("B1", B1),),
        check_u1,
        _window_figure(
            ("u1",), (1.2, 3.88), 1e-3, "ch05 Fig 5.4(A), B1: u1 and u1d", {"u1": "signals/u1d"}
        ),
        where="Fig 5.4 (A)",
        criterion="|u1 - u1d| < 1e-3 from 1.2 s to the end of the run",
    ),
    bound(
        id="5.4-B",
        text="u2 joins u2d",
        book_value="u2 starts at -1 and joins u2d (Fig 5.4 B)",
        where="Fig 5.4 (B)",
        run=("B1", B1),
        signal=Signal.gap("u2 - u2d", "1", "y/u2", "signals/u2d"),
        limit=U2_JOINED,
        window=U2_JOINED_ON,
        measured="max |u2 - u2d| on {window} s = {value:.2g}",
        title="ch05 Fig 5.4(B), B1: u2 and u2d",
        note="It does until about 2 s, then follows the diverging x2e.",
    ),
    Claim(
        "5.4-chattering",
        "the control signals are chattering-free",
        "guaranteeing robust stability and chattering-free dynamics",
        (("B1", B1),),
        check_chattering,
        _chattering_figure("ch05 Fig 5.4, B1: the control signals"),
        where="Section 4, after Fig 5.4",
        criterion="chattering index (high-frequency share of the total variation, 10 ms "
        "moving average) of u1 and u2 below 1 % over the run",
        note="True of u1 and u2, which are integrated twice from the switching terms; the "
        "applied accelerations v1, v2 carry more (README#g18).",
    ),
    Claim(
        "5-alleviated",
        "the approach substantially alleviates chattering",
        "the proposed approach substantially alleviated the chattering problem",
        (("B1", B1),),
        check_alleviated,
        _chattering_figure("ch05 conclusion, B1: no conventional SMC to compare with"),
        where="Section 5 (conclusion)",
        criterion="chattering index of u1, u2 at least 10x below a conventional SMC's on the "
        "same benchmark",
        note="The book names no baseline; none is run here, so the comparison is not made.",
    ),
    Claim(
        "5-DOB",
        "the finite-time DOB (5.11) with the sign function estimates d",
        "designing a finite-time DOB to estimate the external disturbances",
        (("B1", B1),),
        check_sign_estimate,
        _sign_estimate_figure,
        where="Section 1 (contributions), (5.11)",
        criterion="RMS |d_hat - d| on [0.5, 2.5] s within 10 % of RMS d",
        note="d_hat of (5.11) is a switching signal: only its equivalent (averaged) value is d; "
        "the filtered estimate is the DOB row.",
    ),
    Claim(
        "B0",
        "f = 0 variant (not in the book): bounded, x2e = -x3e, x3e of order d/u1d",
        None,
        (("B0", B0),),
        check_f0,
        _figure,
        reconstructed=True,
        where="not in the book",
        criterion="no blow-up, 0 < x3e(4 s) < 1",
    ),
    bound(
        id="DOB",
        text="the finite-time DOB, filtered, recovers d (filter mode, sat observer)",
        book_value=None,
        where="not in the book (this project's filter mode)",
        run=("B1F", B1F),
        signal=Signal.gap("d_F - d", "1/s", "signals/d_F", "signals/truth.d"),
        limit=RECOVERED,
        window=RECOVERED_ON,
        measured="filter mode: max |d_F - d| on {window} s = {value:.3f}",
        title="ch05 filter mode, B1: the filtered DOB estimate against the true d",
        reconstructed=True,
    ),
):
    declare("ch05", claim)


M1, IDEAL = Scenario("ch05.m1", "tsmc"), Scenario("ch05.ideal", "tsmc")


def _robot_figure(runs: dict[str, Run], path: Path) -> Path:
    """The robot's errors from 2 s with the bounds of the check, and the wheel torques."""
    run = runs["M1"]
    fig = Figure(figsize=(9, 5.5))
    a, b = fig.subplots(2, 1, sharex=True)
    for k, limit in (("x1e", 1e-3), ("x2e", 0.15), ("x3e", 0.15)):
        (line,) = a.semilogy(run.t, np.abs(run[f"signals/{k}"]) + 1e-12, lw=0.8, label=f"|{k}|")
        a.axhline(limit, color=line.get_color(), ls="--", lw=0.7, label=f"bound {limit:g}")
    a.axvspan(2.0, run.t[-1], color="0.93", zorder=0, label="checked from 2 s")
    a.set_ylabel("|error| [rad, m]")
    a.legend(fontsize=7, ncol=4)
    for n in ("tau_R", "tau_L"):
        b.plot(run.t, run[f"u/{n}"], lw=0.8, label=n)
    b.set_ylabel("wheel torque [N*m]")
    b.set_xlabel("t [s]")
    b.legend(fontsize=7)
    fig.suptitle("ch05 M1 (not in the book): the MuJoCo robot on a drifting deck", fontsize=9)
    return save_figure(fig, path)


def _robot_vs_ideal_figure(runs: dict[str, Run], path: Path) -> Path:
    """|MuJoCo - ideal chained plant| of each error, with the 0.05 criterion."""
    fig = Figure(figsize=(9, 3.8))
    a = fig.subplots()
    m, i = runs["M1"], runs["ideal"]
    for k in ("x1e", "x2e", "x3e"):
        a.semilogy(
            m.t,
            np.abs(m[f"signals/{k}"] - i[f"signals/{k}"]) + 1e-12,
            lw=0.8,
            label=f"|{k} MuJoCo - ideal|",
        )
    a.axhline(0.05, color="r", lw=0.8, label="criterion 0.05")
    a.set_xlabel("t [s]")
    a.set_ylabel("difference [rad, m]")
    a.legend(fontsize=7)
    fig.suptitle(
        "ch05 (not in the book): the same controller on MuJoCo and on the ideal plant", fontsize=9
    )
    return save_figure(fig, path)


def check_robot(runs: dict[str, Run]) -> Outcome:
    run = runs["M1"]
    late = run.t >= 2.0
    e = {k: float(np.max(np.abs(run[f"signals/{k}"][late]))) for k in ("x1e", "x2e", "x3e")}
    return Outcome(
        f"on [2, 10] s: |x1e| {e['x1e']:.1e} rad, |x2e| {e['x2e']:.3f} m, |x3e| "
        f"{e['x3e']:.3f} m; peak |tau| {float(np.max(np.abs(run.stack('u', ['tau_R', 'tau_L'])))):.2f} N m",
        e["x1e"] < 1e-3 and max(e["x2e"], e["x3e"]) < 0.15,
    )


def check_robot_vs_ideal(runs: dict[str, Run]) -> Outcome:
    gaps = {
        k: float(np.max(np.abs(runs["M1"][f"signals/{k}"] - runs["ideal"][f"signals/{k}"])))
        for k in ("x1e", "x2e", "x3e")
    }
    return Outcome(
        "max |MuJoCo - ideal plant|: " + ", ".join(f"{k} {v:.3f}" for k, v in gaps.items()),
        max(gaps.values()) < 0.05,
    )


for claim in (
    Claim(
        "M1",
        "(not in the book) the design on a MuJoCo robot whose ground drifts sideways: "
        "x1e -> 0, x2e and x3e bounded",
        None,
        (("M1", M1),),
        check_robot,
        _robot_figure,
        reconstructed=True,
        where="not in the book",
        criterion="on [2, 10] s |x1e| < 1e-3 rad and |x2e|, |x3e| < 0.15 m",
        note="d is a physical lateral drift of the deck; f = 0 (the book's f has no physical "
        "meaning for a robot, README#g25).",
    ),
    Claim(
        "M1-ideal",
        "(not in the book) MuJoCo against the ideal chained plant, same controller",
        None,
        (("M1", M1), ("ideal", IDEAL)),
        check_robot_vs_ideal,
        _robot_vs_ideal_figure,
        reconstructed=True,
        where="not in the book",
        criterion="max |MuJoCo - ideal| of every error < 0.05",
    ),
):
    declare("ch05", claim)
