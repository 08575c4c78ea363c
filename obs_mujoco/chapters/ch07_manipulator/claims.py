"""Claims ledger of chapter 7 (see README.md beside this file)."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ...claims import Claim, Outcome, declare, describe
from ...figures import plot_overlay
from ...run import Run
from ...scenario import Scenario
from .scenarios import HORIZON, Q_SENSORS, REFERENCE

def errors(run: Run) -> np.ndarray:
    """Joint tracking errors e = q - qd, shape (N, 3)."""
    return run.stack("y", Q_SENSORS) - run.stack("r", list(REFERENCE.names))


def max_abs_after(run: Run, x: np.ndarray, t0: float) -> float:
    return float(np.max(np.abs(x[run.t >= t0])))


def gamma_at(run: Run, t: float) -> float:
    return float(run["signals/Gamma_hat"][int(np.argmin(np.abs(run.t - t)))])


def torque_ranges(run: Run) -> list[tuple[float, float]]:
    return [(float(run[f"u/u{i}"].min()), float(run[f"u/u{i}"].max())) for i in (1, 2, 3)]


FIG73_TICKS = ((-500.0, 1000.0), (-200.0, 400.0), (-50.0, 100.0))


def book(preset: str, **settings: Any) -> Scenario:
    return Scenario("ch07.book", "agsmc", tuple(sorted({"preset": preset, **settings}.items())))


P1, P2, P3 = book("P1"), book("P2"), book("P3")


def _layout(runs: dict[str, Run], path: Path) -> Path:
    """Figs 7.2-7.5 in one column: joint angles against the references, torques, s, Γ̂."""
    paths = ["y/q1", "y/q2", "y/q3", "u/u1", "u/u2", "u/u3", "signals/s", "signals/Gamma_hat"]
    return plot_overlay(runs, paths, path, "ch07 book ODE, kr = 100, h = 1e-3 "
                        "(layout of Figs 7.2-7.5)", {f"y/q{i}": f"r/q{i}d" for i in (1, 2, 3)})


def check_tracking_printed(runs: dict[str, Run]) -> Outcome:
    run = runs["P1"]
    e = errors(run)
    late = max_abs_after(run, e, 4.0)
    return Outcome(f"P1 max |e| on [4, 12] s = {late:.3f} rad; max |q| = "
                   f"{np.max(np.abs(run.stack('y', Q_SENSORS))):.3f} rad", late < 5e-3)


def check_tracking_perjoint(runs: dict[str, Run]) -> Outcome:
    run = runs["P2"]
    late = max_abs_after(run, errors(run), 4.0)
    qmax = float(np.max(np.abs(run.stack("y", Q_SENSORS))))
    return Outcome(f"P2 max |e| on [4, 12] s = {late:.1e} rad; max |q| = {qmax:.3f} rad",
                   late < 5e-3 and qmax <= 0.52)


def check_torque_axes(runs: dict[str, Run]) -> Outcome:
    rng = torque_ranges(runs["P1"])
    inside = all(lo >= a and hi <= b for (lo, hi), (a, b) in zip(rng, FIG73_TICKS))
    text = "; ".join(f"u{i} in [{lo:.0f}, {hi:.0f}]" for i, (lo, hi) in enumerate(rng, 1))
    return Outcome(f"P1: {text} N*m", inside)


def check_sliding(runs: dict[str, Run]) -> Outcome:
    run = runs["P1"]
    band = max_abs_after(run, run["signals/s"], 2.0)
    return Outcome(f"P1 max |s| on [2, 12] s = {band:.1e}", band < 2e-3)


def check_s_range(runs: dict[str, Run]) -> Outcome:
    s = runs["P1"]["signals/s"]
    return Outcome(f"P1 min s = {s.min():.3f} (global design: s(0) = {s[0]:.0f})", s.min() < -2)


def check_s_range_reaching(runs: dict[str, Run]) -> Outcome:
    total = runs["P3"]["signals/s"].sum(axis=1)
    return Outcome(f"P3 min of sum s_i = {total.min():.3f} at t = "
                   f"{runs['P3'].t[np.argmin(total)]:.3f} s", total.min() < -2)


def check_gain_printed(runs: dict[str, Run]) -> Outcome:
    g = gamma_at(runs["P1"], HORIZON)
    return Outcome(f"P1 Γ̂(12) = {g:.3f}", 1.5 <= g < 2.0)


def check_gain_reaching(runs: dict[str, Run]) -> Outcome:
    g = gamma_at(runs["P3"], HORIZON)
    return Outcome(f"P3 Γ̂(12) = {g:.3f}", 1.5 <= g <= 2.2)


DRIFT = ("With G a row vector s is a scalar: only s = G z is fed back and the two other "
         "directions of z integrate the lumped perturbation D with no restoring term, so the "
         "joints wander although s stays at 0 (README#g4). P2 and P3 are the per-joint "
         "reconstructions.")
GAIN = ("The final gain of the book is most likely the reaching-phase integral of |s|: the "
        "global P1/P2 start on the manifold and adapt little; the reaching P3 lands near the "
        "book's value (README#g12).")
TORQUE = ("With kr = 100 (assumed; the book gives no gear ratio) the inverse-dynamics torques "
          "alone exceed Fig 7.3's u2 and u3 axes, and pure sgn adds a switching band of "
          "+/- Γ̂ times the row sums of B0 (README#g9, #g12).")
describe("ch07", "Book ODE plant, consistent model, kr = 100 (assumed: the book gives no gear "
         "ratio), h = 1e-3 s. P1 is the law as printed; P2 and P3 are this project's per-joint "
         "reconstructions (status `reconstructed`).")
for claim in (
    Claim("7.2-P1", "Fig 7.2: the joints track the references and the tracking errors converge "
          "(printed scalar law P1)", "errors converge; |q_i| <= 0.5 rad", (("P1", P1),),
          check_tracking_printed, _layout, note=DRIFT),
    Claim("7.2-P2", "Fig 7.2 with the per-joint reconstruction P2: errors converge",
          "errors converge; |q_i| <= 0.5 rad", (("P2", P2),), check_tracking_perjoint, _layout,
          reconstructed=True),
    Claim("7.3", "Fig 7.3: torques within the figure's tick ranges (P1)",
          "u1 in [-500, 1000], u2 in [-200, 400], u3 in [-50, 100] N*m", (("P1", P1),),
          check_torque_axes, _layout, note=TORQUE),
    Claim("Thm1", "Theorem 1: s reaches 0 in finite time and stays (P1)", "s -> 0",
          (("P1", P1),), check_sliding, _layout),
    Claim("7.4-P1", "Fig 7.4: s starts near its lower bound (ticks down to -4) and converges",
          "min s near -4", (("P1", P1),), check_s_range, _layout,
          note="The global design gives s(0) = 0 exactly; a curve from about -3.69 = G r(0) "
               "means the book's run had no global term (README#g12)."),
    Claim("7.4-P3", "Fig 7.4 with the reaching reconstruction P3 (s(0) = G∘r(0))",
          "min s near -4", (("P3", P3),), check_s_range_reaching, _layout, reconstructed=True),
    Claim("7.5-P1", "Fig 7.5 / text: the adaptive gain ends just under 2 (P1)", "just under 2",
          (("P1", P1),), check_gain_printed, _layout, note=GAIN),
    Claim("7.5-P3", "Fig 7.5 with P3: final adaptive gain", "just under 2", (("P3", P3),),
          check_gain_reaching, _layout, reconstructed=True),
):
    declare("ch07", claim)
