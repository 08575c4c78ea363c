"""Claims ledger of chapter 6 (see README.md beside this file)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ...claims import TOLERANCE, Claim, Draw, Outcome, declare, describe, within
from ...figures import save_figure
from ...run import Run
from ...scenario import Scenario
from .scenarios import figures_of_merit

S1, S2 = Scenario("ch06.s1", "composite"), Scenario("ch06.s2", "composite")


def modal_coordinates(run: Run) -> list[str]:
    """The hinge angles alpha_ij of the lumped links (their rates excluded)."""
    return [n for n in run.arrays["state"] if n.startswith("alpha") and not n.endswith("_dot")]


def tracking_times(run: Run) -> list[float]:
    e = np.abs(run.stack("y", ["theta1", "theta2"]) - run.stack("r", ["theta1d", "theta2d"]))
    out = []
    for i in range(2):
        bad = np.nonzero(e[:, i] > 0.01)[0]
        out.append(float(run.t[bad[-1] + 1]) if len(bad) else 0.0)
    return out


def _tracking_figure(book: dict[str, float], title: str) -> Draw:
    """|e| of both joints on a log scale with the 0.01 rad band and the book's times."""

    def draw(runs: dict[str, Run], path: Path) -> Path:
        run = runs["S1"]
        e = np.abs(run.stack("y", ["theta1", "theta2"]) - run.stack("r", ["theta1d", "theta2d"]))
        times = tracking_times(run)
        fig = Figure(figsize=(9, 3.8))
        a = fig.subplots()
        for i in range(2):
            (line,) = a.semilogy(run.t, e[:, i] + 1e-9, lw=0.8, label=f"|e{i + 1}| link {i + 1}")
            a.axvline(
                times[i],
                color=line.get_color(),
                ls=":",
                lw=0.9,
                label=f"measured: link {i + 1} within 0.01 rad from {times[i]:.2f} s",
            )
        a.axhline(0.01, color="r", lw=0.8, label="0.01 rad")
        for label, t in book.items():
            a.axvline(t, color="k", ls="--", lw=0.8, label=f"book: {label} {t:g} s")
        a.set_xlim(0, 2)
        a.set_xlabel("t [s] (first 2 s)")
        a.set_ylabel("|theta - theta_d| [rad]")
        a.legend(fontsize=7)
        fig.suptitle(title, fontsize=9)
        return save_figure(fig, path)

    return draw


def _ndo_figure(runs: dict[str, Run], path: Path) -> Path:
    run = runs["S1"]
    fig = Figure(figsize=(9, 5))
    a, b = fig.subplots(2, 1, sharex=True)
    a.plot(run.t, run["signals/truth.d"], lw=0.9, label="d = 0.1 sin t (truth)")
    a.plot(run.t, run["signals/d_hat"], "--", lw=0.9, label="NDO estimate d_hat")
    a.set_ylabel("d [rad/s]")
    a.legend(fontsize=7)
    b.semilogy(
        run.t,
        np.abs(run["signals/d_hat"] - run["signals/truth.d"]) + 1e-9,
        lw=0.8,
        label="|d_hat - d|",
    )
    b.axhspan(0.0095, 0.0105, color="0.9", label="analytic lag 0.00995 ± 5 %")
    b.set_xlabel("t [s]")
    b.set_ylabel("|d_hat - d| [rad/s]")
    b.legend(fontsize=7)
    fig.suptitle("ch06 (6.64): the NDO tracks the unmatched disturbance with a lag", fontsize=9)
    return save_figure(fig, path)


def _deflection_figure(runs: dict[str, Run], path: Path) -> Path:
    run = runs["S1"]
    fig = Figure(figsize=(9, 3.8))
    a = fig.subplots()
    for i, book in ((1, 1e-2), (2, 1e-3)):
        (line,) = a.semilogy(
            run.t, np.abs(run[f"signals/psi{i}"]) + 1e-9, lw=0.7, label=f"|psi{i}| link {i}"
        )
        a.axhline(
            book,
            color=line.get_color(),
            ls="--",
            lw=0.8,
            label=f"book: link {i} about {book:g} rad",
        )
    a.set_xlabel("t [s]")
    a.set_ylabel("|tip deflection| [rad]")
    a.legend(fontsize=7)
    fig.suptitle(
        "ch06 Figs 6.5-6.7: tip deflections (lumped link 2 is the softer, README#g1)", fontsize=9
    )
    return save_figure(fig, path)


def _torque_figure(runs: dict[str, Run], path: Path) -> Path:
    run = runs["S1"]
    fig = Figure(figsize=(9, 3.8))
    a = fig.subplots()
    for i in (1, 2):
        a.semilogy(run.t, np.abs(run[f"u/tau{i}"]) + 1e-9, lw=0.7, label=f"|tau{i}|")
    fast = (
        np.abs(run["signals/tau_f"]).max(axis=1)
        if run["signals/tau_f"].ndim > 1
        else np.abs(run["signals/tau_f"])
    )
    a.semilogy(run.t, fast + 1e-9, lw=0.7, label="max |tau_f| (fast part)")
    a.axvline(0.1, color="k", ls=":", lw=0.8, label="0.1 s")
    a.axhline(0.2, color="r", lw=0.8, label="|tau_f| criterion 0.2 N m after 0.1 s")
    a.set_xlabel("t [s]")
    a.set_ylabel("|torque| [N m]")
    a.legend(fontsize=7)
    fig.suptitle("ch06 Figs 6.9-6.10: torques large at t = 0, then decaying", fontsize=9)
    return save_figure(fig, path)


def _slow_torque_figure(runs: dict[str, Run], path: Path) -> Path:
    run = runs["S1"]
    fig = Figure(figsize=(9, 3.6))
    a = fig.subplots()
    a.plot(run.t, run["signals/tau_s"][:, 1], lw=0.8, label="tau_s2 (slow torque, link 2)")
    a.axhspan(-20, 40, color="0.92", zorder=0, label="Fig 6.8 axis [-20, 40] N m")
    a.axhline(10, color="r", lw=0.8, label="criterion: peak >= 10 N m")
    a.set_xlabel("t [s]")
    a.set_ylabel("tau_s2 [N m]")
    a.legend(fontsize=7)
    fig.suptitle("ch06 Fig 6.8: the slow torque of link 2", fontsize=9)
    return save_figure(fig, path)


def _bar_figure(
    keys: tuple[str, str], book: tuple[float, float], ylabel: str, title: str, log: bool = False
) -> Draw:
    """Measured peaks of the two links beside the table's values, with the 10 % bands."""

    def draw(runs: dict[str, Run], path: Path) -> Path:
        m = figures_of_merit(runs["S1"])
        vals = [m[k] for k in keys]
        fig = Figure(figsize=(6.5, 3.8))
        a = fig.subplots()
        x = np.arange(2)
        bars = a.bar(x - 0.2, vals, 0.4, label="measured")
        a.bar_label(bars, [f"{v:.3g}" for v in vals], fontsize=8)
        ref = a.bar(x + 0.2, book, 0.4, color="0.6", label="Table 6.4 (this chapter)")
        a.bar_label(ref, [f"{v:g}" for v in book], fontsize=8)
        for xi, b in zip(x, book):
            a.fill_between(
                [xi, xi + 0.4],
                0.9 * b,
                1.1 * b,
                color="r",
                alpha=0.3,
                label="criterion: within 10 %" if xi == 0 else None,
            )
        a.set_xticks(x, ["link 1", "link 2"])
        if log:
            a.set_yscale("log")
        a.set_ylabel(ylabel)
        a.legend(fontsize=7)
        fig.suptitle(title, fontsize=9)
        return save_figure(fig, path)

    return draw


def _reference_50_figure(runs: dict[str, Run], path: Path) -> Path:
    """Table 6.4's two controllers beside this project's run of the chapter's controller (the
    controller of [50] is not run)."""
    t = tracking_times(runs["S1"])
    m = figures_of_merit(runs["S1"])
    fig = Figure(figsize=(9, 3.6))
    a, b = fig.subplots(1, 2)
    x = np.arange(2)
    for ax, ours, chapter, ref50, label in (
        (a, t, TABLE_TIMES, (6.0, 6.0), "tracking time [s]"),
        (
            b,
            (m["peak_|tau1|_Nm"], m["peak_|tau2|_Nm"]),
            TABLE_TORQUES,
            (200.0, 40.0),
            "max torque [N m]",
        ),
    ):
        ax.bar(x - 0.27, ref50, 0.27, color="0.75", label="[50], Table 6.4")
        ax.bar(x, chapter, 0.27, color="0.45", label="this chapter, Table 6.4")
        bars = ax.bar(x + 0.27, ours, 0.27, label="this chapter, measured")
        ax.bar_label(bars, [f"{v:.2g}" for v in ours], fontsize=7)
        ax.set_xticks(x, ["link 1", "link 2"])
        ax.set_yscale("log")
        ax.set_ylabel(label)
    a.legend(fontsize=7)
    fig.suptitle(
        "ch06 Table 6.4: the controller of [50] is not run here (no measured bar)", fontsize=9
    )
    return save_figure(fig, path)


def _modes_figure(runs: dict[str, Run], path: Path) -> Path:
    """|alpha| of every hinge over the first 2 s (the span of Figs 6.5-6.6), relative to its
    peak, with the 10 % line."""
    run = runs["S1"]
    fig = Figure(figsize=(9, 3.8))
    a = fig.subplots()
    early = run.t <= 2.0
    for n in modal_coordinates(run):
        x = np.abs(run[f"state/{n}"])
        a.semilogy(run.t[early], x[early] / x.max() + 1e-9, lw=0.8, label=f"|{n}| / peak")
    a.axhline(0.1, color="r", lw=0.8, label="10 % of the peak")
    a.set_xlabel("t [s] (the 2 s of Figs 6.5-6.6)")
    a.set_ylabel("relative modal coordinate")
    a.legend(fontsize=7, ncol=2)
    fig.suptitle("ch06 Figs 6.5-6.6: the flexible modes (lumped hinges, README#g1)", fontsize=9)
    return save_figure(fig, path)


def _ratio_figure(names: tuple[str, str], band: tuple[float, float | None], title: str) -> Draw:
    """The 0.3 kg over 0.145 kg ratio of two peaks with the band the criterion accepts (no
    upper end: None)."""

    def draw(runs: dict[str, Run], path: Path) -> Path:
        g = _payload_ratios(runs)
        fig = Figure(figsize=(6.5, 3.6))
        a = fig.subplots()
        ratio = [g[n] for n in names]
        bars = a.bar(list(names), ratio, label="0.3 kg / 0.145 kg")
        a.bar_label(bars, [f"x{r:.2f}" for r in ratio], fontsize=8)
        top = max(max(ratio), band[1] or 0.0) * 1.15
        a.axhspan(
            band[0],
            band[1] or top,
            color="g",
            alpha=0.2,
            label=f"criterion ({band[0]:g}, {band[1] or 'inf'}]",
        )
        a.axhline(1.0, color="k", lw=0.8, label="no change")
        a.set_ylim(0, top)
        a.set_ylabel("ratio of peaks")
        a.legend(fontsize=7)
        fig.suptitle(title, fontsize=9)
        return save_figure(fig, path)

    return draw


def check_tracking_text(runs: dict[str, Run]) -> Outcome:
    t = tracking_times(runs["S1"])
    return Outcome(
        f"|e| <= 0.01 rad from {t[0]:.2f} s (link 1), {t[1]:.2f} s (link 2)",
        max(t) <= 0.1 * (1 + TOLERANCE),
    )


def check_tracking_table(runs: dict[str, Run]) -> Outcome:
    t = tracking_times(runs["S1"])
    return Outcome(
        f"link 1 {t[0]:.2f} s, link 2 {t[1]:.2f} s",
        within(t[0], TABLE_TIMES[0]) and within(t[1], TABLE_TIMES[1]),
    )


def check_ndo(runs: dict[str, Run]) -> Outcome:
    run = runs["S1"]
    err = float(np.max(np.abs(run["signals/d_hat"] - run["signals/truth.d"])[run.t >= 2]))
    return Outcome(
        f"max |d_hat - d| on [2, 12] s = {err:.5f} rad/s (analytic lag 0.00995)",
        within(err, 0.00995, 0.05),
    )


def check_modes(runs: dict[str, Run]) -> Outcome:
    """The time from which every hinge (modal) coordinate stays below 10 % of its peak."""
    run = runs["S1"]
    names = modal_coordinates(run)
    times = {}
    for n in names:
        x = np.abs(run[f"state/{n}"])
        above = np.nonzero(x > 0.1 * x.max())[0]
        times[n] = float(run.t[min(above[-1] + 1, len(run.t) - 1)])
    worst = max(times.values())
    return Outcome(
        f"every modal coordinate below 10 % of its peak from {worst:.2f} s "
        f"(slowest {max(times, key=lambda k: times[k])})",
        worst <= 2.0,
    )


def check_deflection_ranges(runs: dict[str, Run]) -> Outcome:
    m = figures_of_merit(runs["S1"])
    p1, p2 = m["peak_|psi1|_rad"], m["peak_|psi2|_rad"]
    return Outcome(
        f"peak |psi1| = {p1:.4f} rad, |psi2| = {p2:.4f} rad (ratio {p1 / p2:.2f})",
        p1 <= 1e-2 and p2 <= 1e-3,
    )


def check_torque_decay(runs: dict[str, Run]) -> Outcome:
    run = runs["S1"]
    tau = np.abs(run.stack("u", ["tau1", "tau2"]))
    late = float(np.max(np.abs(run["signals/tau_f"][run.t > 0.1])))
    return Outcome(
        f"max |tau| at t = {run.t[np.argmax(tau[:, 0])]:.3f} s ({tau[0, 0]:.1f}, "
        f"{tau[0, 1]:.1f} N m); |tau_f| after 0.1 s < {late:.3f} N m",
        bool(np.all(np.argmax(tau, axis=0) == 0)) and late < 0.2,
    )


def check_slow_torque_link2(runs: dict[str, Run]) -> Outcome:
    peak = float(np.max(np.abs(runs["S1"]["signals/tau_s"][:, 1])))
    return Outcome(f"max |tau_s2| = {peak:.2f} N m", peak >= 10)


def check_table_torques(runs: dict[str, Run]) -> Outcome:
    m = figures_of_merit(runs["S1"])
    a, b = m["peak_|tau1|_Nm"], m["peak_|tau2|_Nm"]
    return Outcome(
        f"max |tau1| = {a:.1f}, |tau2| = {b:.1f} N m",
        within(a, TABLE_TORQUES[0]) and within(b, TABLE_TORQUES[1]),
    )


def check_table_deflections(runs: dict[str, Run]) -> Outcome:
    m = figures_of_merit(runs["S1"])
    a, b = m["peak_|w1|_mm"], m["peak_|w2|_mm"]
    return Outcome(
        f"max |tip offset| link 1 {a:.3f} mm, link 2 {b:.3f} mm",
        within(a, TABLE_DEFLECTIONS[0]) and within(b, TABLE_DEFLECTIONS[1]),
    )


def check_against_reference_50(runs: dict[str, Run]) -> Outcome:
    t = tracking_times(runs["S1"])
    m = figures_of_merit(runs["S1"])
    return Outcome(
        f"not run: the adaptive SMC of [50] is not in the testbed (this chapter's "
        f"controller: {t[0]:.2f} / {t[1]:.2f} s, {m['peak_|tau1|_Nm']:.0f} / "
        f"{m['peak_|tau2|_Nm']:.0f} N m)",
        False,
    )


def _payload_ratios(runs: dict[str, Run]) -> dict[str, float]:
    a, b = figures_of_merit(runs["S1"]), figures_of_merit(runs["S2"])
    keys = ("peak_|psi1|_rad", "peak_|psi2|_rad", "peak_|tau1|_Nm", "peak_|tau2|_Nm")
    return {k.split("_")[1]: b[k] / a[k] for k in keys}


def check_payload_deflection(runs: dict[str, Run]) -> Outcome:
    g = _payload_ratios(runs)
    return Outcome(
        f"0.3 kg / 0.145 kg: peak |psi1| x{g['|psi1|']:.2f}, |psi2| x{g['|psi2|']:.2f}",
        all(1 < g[k] <= 1 + SMALL for k in ("|psi1|", "|psi2|")),
    )


def check_payload_inputs(runs: dict[str, Run]) -> Outcome:
    g = _payload_ratios(runs)
    return Outcome(
        f"0.3 kg / 0.145 kg: peak |tau1| x{g['|tau1|']:.2f}, |tau2| x{g['|tau2|']:.2f}",
        g["|tau1|"] > 1 and g["|tau2|"] > 1,
    )


#: Table 6.4, this chapter's controller with the 0.145 kg payload (as printed)
TABLE_TIMES, TABLE_DEFLECTIONS, TABLE_TORQUES = (0.3, 0.4), (0.08, 0.009), (40.0, 20.0)
#: "a small increase": at most this relative rise (the book gives no number)
SMALL = 0.2


LUMPED = (
    "The plant is this project's lumped-link reconstruction (the book gives no mode "
    "shapes, README#g1): in it the soft link 2 (Ks2 = 2.5 N m/rad plus the payload) deflects about 4x "
    "more than link 1, the reverse of the book's figures."
)
describe(
    "ch06",
    "Book ODE plant = lumped-link reconstruction of the assumed-modes model "
    "(README#g1), N = 2, RK4 at 2e-4 s with the controller sampled at the same step; reference "
    "(6.63) read as B (README#g21). Fig 6.17 contradicts Fig 6.16 and the text (README#g23) and is not "
    "checked.",
)
_S1, _BOTH = (("S1", S1),), (("S1", S1), ("S2", S2))
for claim in (
    Claim(
        "6.4-text",
        "tracking within 0.1 s",
        "achieved within 0.1 s",
        _S1,
        check_tracking_text,
        _tracking_figure({"text": 0.1}, "ch06 text: tracking within 0.1 s (book ODE, lumped arm)"),
        note="Table 6.4 itself gives 0.3 s / 0.4 s (README#g23).",
        where="Section 5.1, on Fig 6.4",
        criterion="both links within 0.01 rad of the reference from t <= 0.11 s (0.1 s + 10 %)",
    ),
    Claim(
        "6.4-T6.4",
        "tracking times of this chapter's controller, link 1 faster",
        "Link 1: 0.3 s, Link 2: 0.4 s",
        _S1,
        check_tracking_table,
        _tracking_figure(
            {"Table 6.4 link 1": 0.3, "Table 6.4 link 2": 0.4},
            "ch06 Table 6.4: tracking times of the two links",
        ),
        where="Table 6.4, this chapter's controller, 0.145 kg",
        criterion="each link's time to stay within 0.01 rad within 10 % of the table's",
    ),
    Claim(
        "T6.4-deflection",
        "maximum tip deflections of this chapter's controller",
        "Link 1: 0.08, Link 2: 0.009 (mm)",
        _S1,
        check_table_deflections,
        _bar_figure(
            ("peak_|w1|_mm", "peak_|w2|_mm"),
            TABLE_DEFLECTIONS,
            "peak |tip offset| [mm]",
            "ch06 Table 6.4: maximum tip deflections",
            log=True,
        ),
        note=LUMPED,
        where="Table 6.4, this chapter's controller, 0.145 kg",
        criterion="peak lateral tip offset of each link within 10 % of the table's",
    ),
    Claim(
        "T6.4-torque",
        "maximum torques of this chapter's controller, link 1 larger",
        "Link 1: 40, Link 2: 20 (N m)",
        _S1,
        check_table_torques,
        _bar_figure(
            ("peak_|tau1|_Nm", "peak_|tau2|_Nm"),
            TABLE_TORQUES,
            "peak |tau| [N m]",
            "ch06 Table 6.4: maximum torques",
        ),
        note="The peak is the composite torque at t = 0, set by the initial tracking error "
        "of (6.63) and the switching gain; the book gives no initial condition for it.",
        where="Table 6.4, this chapter's controller, 0.145 kg",
        criterion="peak |tau_i| of each link within 10 % of the table's",
    ),
    Claim(
        "T6.4-[50]",
        "this chapter's controller beats the one of [50]: smaller tracking time "
        "and lesser control effort",
        "[50]: Link 1: 6 s, Link 2: 6 s; 0.02 / 0.002 mm; 200 / 40 N m",
        _S1,
        check_against_reference_50,
        _reference_50_figure,
        where="Table 6.4 and the text after it",
        criterion="the controller of [50] run on the same plant, with both tracking times "
        "and both peak torques above this chapter's",
    ),
    Claim(
        "NDO",
        "the NDO estimates the unmatched disturbance (6.64)",
        "the disturbance observer is used to estimate the unmatched disturbances (no figure "
        "of the estimate)",
        _S1,
        check_ndo,
        _ndo_figure,
        reconstructed=True,
        note="d = 0.1 sin t violates Assumption 1 (d' -> 0): a lag of 0.00995 stays. The book "
        "shows no estimate, so the row checks this project's observer against its "
        "analytic lag.",
        where="Section 4.1 (6.64), Assumption 1; Section 6",
        criterion="max |d_hat - d| after 2 s within 5 % of the analytic first-order lag "
        "0.00995 rad/s",
    ),
    Claim(
        "6.5-6.6",
        "the flexible modes are suppressed quickly and are of low value",
        "suppressed quickly",
        _S1,
        check_modes,
        _modes_figure,
        note=LUMPED,
        where="Section 5.1, on Figs 6.5 and 6.6",
        criterion="every modal (hinge) coordinate below 10 % of its peak within the 2 s the "
        "figures show",
    ),
    Claim(
        "6.7",
        "tip deflections of both links suppressed within the two ranges",
        "within 10^-2 and 10^-3 ranges",
        _S1,
        check_deflection_ranges,
        _deflection_figure,
        note=LUMPED,
        where="Section 5.1, on Fig 6.7",
        criterion="peak |psi1| <= 1e-2 rad and peak |psi2| <= 1e-3 rad",
    ),
    Claim(
        "6.10",
        "torques large at first, then decaying to small values",
        "composite inputs (Figs 6.9-6.10): large at t = 0, then small",
        _S1,
        check_torque_decay,
        _torque_figure,
        where="Figs 6.9 and 6.10",
        criterion="both peaks at t = 0 and |tau_f| < 0.2 N m after 0.1 s (figure reading)",
    ),
    Claim(
        "6.8",
        "the link-2 slow torque spans tens of N m",
        "axis -20 to 40 N m",
        _S1,
        check_slow_torque_link2,
        _slow_torque_figure,
        note="The lumped link 2 and its payload need less than 1 N m of slow torque.",
        where="Fig 6.8 (B)",
        criterion="peak |tau_s2| >= 10 N m (the axis' reading precision)",
    ),
    Claim(
        "6.14",
        "with the heavier payload a small increase in the deflection of both links",
        "a small increase in the magnitude of deflection for both the links",
        _BOTH,
        check_payload_deflection,
        _ratio_figure(
            ("|psi1|", "|psi2|"),
            (1.0, 1 + SMALL),
            "ch06 Fig 6.14: deflections with the heavier payload",
        ),
        where="Section 5.2, on Fig 6.14",
        criterion=f"peak |psi_i| at 0.3 kg over 0.145 kg in (1, {1 + SMALL:g}] for both links "
        "(small: at most a 20 % rise; the book gives no number)",
    ),
    Claim(
        "6.17-inputs",
        "with the heavier payload the required control inputs are more",
        "the required control inputs are more",
        _BOTH,
        check_payload_inputs,
        _ratio_figure(
            ("|tau1|", "|tau2|"), (1.0, None), "ch06 Section 5.2: inputs with the heavier payload"
        ),
        where="Section 5.2, on Fig 6.17 (which contradicts Fig 6.16, README#g23)",
        criterion="peak |tau_i| at 0.3 kg over 0.145 kg above 1 for both links",
    ),
):
    declare("ch06", claim)
