"""Claims ledger of chapter 7 (see README.md beside this file)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ...claim_kinds import Also, Signal, Window, bound, printed
from ...claims import Claim, Draw, Outcome, declare, describe
from ...figures import save_figure
from ...run import Run
from ...scenario import Scenario
from .scenarios import HORIZON, Q_SENSORS, REFERENCE


def errors(run: Run) -> np.ndarray:
    """Joint tracking errors e = q - qd, shape (N, 3)."""
    return run.stack("y", Q_SENSORS) - run.stack("r", list(REFERENCE.names))


def torque_ranges(run: Run) -> list[tuple[float, float]]:
    return [(float(run[f"u/u{i}"].min()), float(run[f"u/u{i}"].max())) for i in (1, 2, 3)]


FIG73_TICKS = ((-500.0, 1000.0), (-200.0, 400.0), (-50.0, 100.0))


def book(preset: str, **settings: Any) -> Scenario:
    return Scenario("ch07.book", "agsmc", tuple(sorted({"preset": preset, **settings}.items())))


P1, P2, P3 = book("P1"), book("P2"), book("P3")


BOOK_GAIN = 1.878  # Section 4, after Fig 7.5: "The final value of the adaptation gain"
#: Fig 7.2: the tracking errors |q - qd| converged from 4 s on (rad)
TRACKED, TRACKED_FROM = 5e-3, Window(4.0)
#: Fig 7.2's axes |q| <= 0.5 rad, with the reading's margin
Q_AXIS = 0.52
#: Theorem 1: |s| at zero (within this) from 2 s on
SLID, SLID_FROM = 2e-3, Window(2.0)
ERRORS = Signal("e", "rad", lambda run: errors(run))
SLIDING = Signal("s", "rad/s", lambda run: run["signals/s"])
GAIN_HAT = Signal("Γ̂", "rad/s^2", lambda run: run["signals/Gamma_hat"])


def largest_joint(run: Run) -> float:
    """max |q| over the run (rad)."""
    return float(np.max(np.abs(run.stack("y", Q_SENSORS))))


JOINTS_SHOWN = tuple((f"y/q{i}", f"r/q{i}d") for i in (1, 2, 3))


def _torque_figure(runs: dict[str, Run], path: Path) -> Path:
    """Fig 7.3: the torques of P1 against the figure's tick ranges."""
    run = runs["P1"]
    fig = Figure(figsize=(9, 6.5))
    axes = fig.subplots(3, 1, sharex=True)
    for i, (a, (lo, hi)) in enumerate(zip(axes, FIG73_TICKS), start=1):
        u = run[f"u/u{i}"]
        a.plot(run.t, u, lw=0.6, label=f"u{i} (P1)")
        a.axhspan(lo, hi, color="0.9", zorder=0, label=f"Fig 7.3 ticks [{lo:g}, {hi:g}]")
        a.set_ylabel(f"u{i} [N*m]")
        a.annotate(
            f"range [{u.min():.0f}, {u.max():.0f}]",
            (0.01, 0.85),
            xycoords="axes fraction",
            fontsize=7,
        )
        a.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(
        "ch07 Fig 7.3: torques of the printed law P1 against the book's axis ranges", fontsize=9
    )
    return save_figure(fig, path)


def _manifold_figure(key: str, total: bool) -> Draw:
    """Fig 7.4: s (P1, a scalar) or the sum of the per-joint s_i (P3) against the book's axis
    (ticks down to -4)."""

    def draw(runs: dict[str, Run], path: Path) -> Path:
        run = runs[key]
        s = run["signals/s"]
        fig = Figure(figsize=(9, 3.8))
        a = fig.subplots()
        if total:
            for i in range(s.shape[1]):
                a.plot(run.t, s[:, i], lw=0.6, alpha=0.5, label=f"s{i + 1}")
            s = s.sum(axis=1)
            a.plot(run.t, s, "k", lw=1.0, label="sum of s_i (what the claim measures)")
        else:
            a.plot(run.t, s, lw=0.9, label="s (P1)")
        a.axhspan(-4.0, 0.5, color="0.93", zorder=0, label="Fig 7.4 axis (ticks down to -4)")
        a.axhline(-2.0, color="r", lw=0.8, label="criterion: min below -2")
        a.annotate(
            f"min {s.min():.2f} at {run.t[np.argmin(s)]:.2f} s",
            (run.t[np.argmin(s)], s.min()),
            fontsize=7,
        )
        a.set_xlim(0, 3)
        a.set_xlabel("t [s] (first 3 s)")
        a.set_ylabel("s")
        a.legend(fontsize=7)
        fig.suptitle(f"ch07 Fig 7.4, {key}: the sliding manifold from t = 0", fontsize=9)
        return save_figure(fig, path)

    return draw


def check_torque_axes(runs: dict[str, Run]) -> Outcome:
    rng = torque_ranges(runs["P1"])
    inside = all(lo >= a and hi <= b for (lo, hi), (a, b) in zip(rng, FIG73_TICKS))
    text = "; ".join(f"u{i} in [{lo:.0f}, {hi:.0f}]" for i, (lo, hi) in enumerate(rng, 1))
    return Outcome(f"P1: {text} N*m", inside)


def check_s_range(runs: dict[str, Run]) -> Outcome:
    s = runs["P1"]["signals/s"]
    return Outcome(f"P1 min s = {s.min():.3f} (global design: s(0) = {s[0]:.0f})", s.min() < -2)


def check_s_range_reaching(runs: dict[str, Run]) -> Outcome:
    total = runs["P3"]["signals/s"].sum(axis=1)
    return Outcome(
        f"P3 min of sum s_i = {total.min():.3f} at t = {runs['P3'].t[np.argmin(total)]:.3f} s",
        total.min() < -2,
    )


DRIFT = (
    "With G a row vector s is a scalar: only s = G z is fed back and the two other "
    "directions of z integrate the lumped perturbation D with no restoring term, so the "
    "joints wander although s stays at 0 (README#g4). P2 and P3 are the per-joint "
    "reconstructions."
)
GAIN = (
    "The final gain of the book is most likely the reaching-phase integral of |s|: the "
    "global P1/P2 start on the manifold and adapt little; the reaching P3 lands near the "
    "book's value (README#g12)."
)
TORQUE = (
    "With kr = 100 (assumed; the book gives no gear ratio) the inverse-dynamics torques "
    "alone exceed Fig 7.3's u2 and u3 axes, and pure sgn adds a switching band of "
    "+/- Γ̂ times the row sums of B0 (README#g9, #g12)."
)
describe(
    "ch07",
    "Book ODE plant, consistent model, kr = 100 (assumed: the book gives no gear "
    "ratio), h = 1e-3 s. P1 is the law as printed; P2 and P3 are this project's per-joint "
    "reconstructions (status `reconstructed`).",
)


def check_reaching(runs: dict[str, Run]) -> Outcome:
    s = runs["P1"]["signals/s"]
    return Outcome(
        f"P1: |s(0)| = {abs(s[0]):.0e}, max |s| over the run = {np.max(np.abs(s)):.3f}",
        abs(s[0]) < 1e-9 and np.max(np.abs(s)) <= 0.1,
    )


def check_bound_estimate(runs: dict[str, Run]) -> Outcome:
    run = runs["P1"]
    late = run.t >= 2.0
    gamma, D = run["signals/Gamma_hat"][late].min(), np.abs(run["signals/truth.D"][late]).max()
    return Outcome(f"P1 after 2 s: min Γ̂ = {gamma:.3f}, max |D_i| = {D:.3f}", gamma >= D)


def _bound_figure(runs: dict[str, Run], path: Path) -> Path:
    """Γ̂ of P1 and P3 against the largest component of the true lumped perturbation."""
    fig = Figure(figsize=(9, 3.8))
    a = fig.subplots()
    for key in ("P1", "P3"):
        a.plot(runs[key].t, runs[key]["signals/Gamma_hat"], lw=0.9, label=f"Γ̂ ({key})")
    run = runs["P1"]
    a.plot(
        run.t,
        np.abs(run["signals/truth.D"]).max(axis=1),
        "k",
        lw=0.6,
        label="max_i |D_i| (truth, P1)",
    )
    a.axvline(2.0, color="0.4", ls=":", lw=0.8, label="checked from 2 s")
    a.set_yscale("log")
    a.set_xlabel("t [s]")
    a.set_ylabel("gain / perturbation [N*m]")
    a.legend(fontsize=7)
    fig.suptitle("ch07: the observer gain against the perturbation it must bound", fontsize=9)
    return save_figure(fig, path)


def _reaching_figure(runs: dict[str, Run], path: Path) -> Path:
    """|s| of P1 from t = 0, with the 0.1 bound (the global design starts on the manifold)."""
    run = runs["P1"]
    fig = Figure(figsize=(9, 3.6))
    a = fig.subplots()
    a.semilogy(run.t, np.abs(run["signals/s"]) + 1e-12, lw=0.8, label="|s| (P1), exact 0 at 1e-12")
    a.axhline(0.1, color="r", lw=0.8, label="criterion 0.1 (reading of Fig 7.4)")
    a.set_xlabel("t [s]")
    a.set_ylabel("|s| [rad/s]")
    a.legend(fontsize=7)
    fig.suptitle("ch07: no reaching phase with the global sliding surface", fontsize=9)
    return save_figure(fig, path)


def tracking(
    key: str, scenario: Scenario, text: str, value: str, also: tuple[Also, ...], **row: Any
) -> Claim:
    """Fig 7.2's row for one preset: the joint errors inside TRACKED from TRACKED_FROM on
    (``value``: how the measured text prints the largest error)."""
    return bound(
        id=f"7.2-{key}",
        text=text,
        book_value="errors converge; axes |q_i| <= 0.5 rad",
        where="Fig 7.2",
        run=(key, scenario),
        signal=ERRORS,
        limit=TRACKED,
        window=TRACKED_FROM,
        measured=f"{key} max |e| on {{window}} s = {value} rad",
        also=also,
        shown=JOINTS_SHOWN,
        title=f"ch07 Fig 7.2, {key} (book ODE, kr = 100)",
        **row,
    )


def final_gain(key: str, scenario: Scenario, text: str, **row: Any) -> Claim:
    """Fig 7.5's row for one preset: Γ̂ at the end of the run against the book's final value."""
    return printed(
        id=f"7.5-{key}",
        text=text,
        book_value=f"Γ̂ = {BOOK_GAIN}",
        where="Section 4, after Fig 7.5",
        run=(key, scenario),
        signal=GAIN_HAT,
        book=BOOK_GAIN,
        at=HORIZON,
        measured=f"{key} Γ̂({{at:g}}) = {{value:.3f}} ({{percent:+.1f}} % of the book's {{book}})",
        title=f"ch07 Fig 7.5, {key}: the disturbance-observer gain",
        **row,
    )


ALL_AT_ONCE = (
    "No variant meets Figs 7.2-7.5 at once: P3, which lands on the book's gain, needs "
    "torques up to about 1.9 / 1.1 / 0.4 kN m, far outside Fig 7.3's axes."
)
for claim in (
    tracking(
        "P1",
        P1,
        "the joints track the references and the tracking errors converge (printed scalar law P1)",
        "{value:.3f}",
        (Also("max |q| = {value:.3f} rad", largest_joint),),
        note=DRIFT,
    ),
    tracking(
        "P2",
        P2,
        "Fig 7.2 with the per-joint reconstruction P2: errors converge",
        "{value:.1e}",
        (
            Also(
                "max |q| = {value:.3f} rad",
                largest_joint,
                lambda q: q <= Q_AXIS,
                f"max |q| <= {Q_AXIS} rad (axis + reading)",
            ),
        ),
        reconstructed=True,
    ),
    Claim(
        "7.3",
        "torques within the figure's tick ranges (P1)",
        "u1 in [-500, 1000], u2 in [-200, 400], u3 in [-50, 100] N*m",
        (("P1", P1),),
        check_torque_axes,
        _torque_figure,
        note=TORQUE,
        where="Fig 7.3 (axis ticks)",
        criterion="each torque's range over the run inside its axis",
    ),
    bound(
        id="Thm1",
        text="s reaches 0 in finite time and stays (P1)",
        book_value="s -> 0 in finite time",
        where="Theorem 1",
        run=("P1", P1),
        signal=SLIDING,
        limit=SLID,
        window=SLID_FROM,
        measured="P1 max |s| on {window} s = {value:.1e}",
        title="ch07 Theorem 1: the sliding variable reaches 0 and stays (P1)",
    ),
    Claim(
        "7-reaching",
        "the global sliding surface eliminates the reaching phase (P1)",
        "the proposed approach eliminated the reaching phase",
        (("P1", P1),),
        check_reaching,
        _reaching_figure,
        where="Section 5 (conclusion)",
        criterion="|s(0)| < 1e-9 and max |s| over the run <= 0.1",
    ),
    Claim(
        "7-DOB",
        "the disturbance observer estimates (bounds) the disturbances without "
        "knowing their bounds (P1)",
        "the disturbance observer was designed to estimate "
        "system disturbances without requiring any knowledge about their upper bounds",
        (("P1", P1), ("P3", P3)),
        check_bound_estimate,
        _bound_figure,
        where="Section 5 (conclusion); Fig 7.5",
        criterion="after 2 s the observer gain Γ̂ stays at or above max_i |D_i| of the true "
        "lumped perturbation",
        note="With P3 the gain ends near 1.9, above the perturbation (0.29); P1 adapts little.",
    ),
    Claim(
        "7.4-P1",
        "s starts near its lower bound (ticks down to -4) and converges",
        "axis down to -4; curve from about -4",
        (("P1", P1),),
        check_s_range,
        _manifold_figure("P1", False),
        where="Fig 7.4",
        criterion="min s < -2 (half the axis: the curve visibly starts low)",
        note="The global design gives s(0) = 0 exactly; a curve from about -3.69 = G r(0) "
        "means the book's run had no global term (README#g12).",
    ),
    Claim(
        "7.4-P3",
        "Fig 7.4 with the reaching reconstruction P3 (s(0) = G∘r(0))",
        "axis down to -4; curve from about -4",
        (("P3", P3),),
        check_s_range_reaching,
        _manifold_figure("P3", True),
        reconstructed=True,
        where="Fig 7.4",
        criterion="min of sum s_i < -2",
    ),
    final_gain("P1", P1, "the final value of the adaptive gain (P1)", note=GAIN),
    final_gain(
        "P3", P3, "Fig 7.5 with P3: final adaptive gain", reconstructed=True, note=ALL_AT_ONCE
    ),
):
    declare("ch07", claim)
