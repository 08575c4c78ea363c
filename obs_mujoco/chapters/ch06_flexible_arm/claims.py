"""Claims ledger of chapter 6 (see README.md beside this file)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ...claims import Claim, Outcome, declare, describe
from ...figures import save_figure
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


def _tracking_figure(book: dict[str, float], title: str):  # noqa: ANN202
    """|e| of both joints on a log scale with the 0.01 rad band and the book's times."""
    def draw(runs: dict[str, Run], path: Path) -> Path:
        run = runs["S1"]
        e = np.abs(run.stack("y", ["theta1", "theta2"]) - run.stack("r", ["theta1d", "theta2d"]))
        times = tracking_times(run)
        fig = Figure(figsize=(9, 3.8))
        a = fig.subplots()
        for i in range(2):
            line, = a.semilogy(run.t, e[:, i] + 1e-9, lw=0.8, label=f"|e{i + 1}| link {i + 1}")
            a.axvline(times[i], color=line.get_color(), ls=":", lw=0.9,
                      label=f"measured: link {i + 1} within 0.01 rad from {times[i]:.2f} s")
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
    b.semilogy(run.t, np.abs(run["signals/d_hat"] - run["signals/truth.d"]) + 1e-9, lw=0.8,
               label="|d_hat - d|")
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
        line, = a.semilogy(run.t, np.abs(run[f"signals/psi{i}"]) + 1e-9, lw=0.7,
                           label=f"|psi{i}| link {i}")
        a.axhline(book, color=line.get_color(), ls="--", lw=0.8,
                  label=f"book: link {i} about {book:g} rad")
    a.set_xlabel("t [s]")
    a.set_ylabel("|tip deflection| [rad]")
    a.legend(fontsize=7)
    fig.suptitle("ch06 Figs 6.5-6.7: tip deflections (lumped link 2 is the softer, README#g1)",
                 fontsize=9)
    return save_figure(fig, path)


def _torque_figure(runs: dict[str, Run], path: Path) -> Path:
    run = runs["S1"]
    fig = Figure(figsize=(9, 3.8))
    a = fig.subplots()
    for i in (1, 2):
        a.semilogy(run.t, np.abs(run[f"u/tau{i}"]) + 1e-9, lw=0.7, label=f"|tau{i}|")
    fast = np.abs(run["signals/tau_f"]).max(axis=1) if run["signals/tau_f"].ndim > 1 else \
        np.abs(run["signals/tau_f"])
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


def _peak_torque_figure(runs: dict[str, Run], path: Path) -> Path:
    m = figures_of_merit(runs["S1"])
    fig = Figure(figsize=(6, 3.6))
    a = fig.subplots()
    vals = [m["peak_|tau1|_Nm"], m["peak_|tau2|_Nm"]]
    bars = a.bar(["link 1", "link 2"], vals, label="measured peak |tau|")
    a.bar_label(bars, [f"{v:.1f}" for v in vals], fontsize=8)
    a.axhspan(10, 100, color="0.92", zorder=0, label="book: tens of N m")
    a.set_yscale("log")
    a.set_ylabel("peak |tau| [N m]")
    a.legend(fontsize=7)
    fig.suptitle("ch06 Table 6.4: maximum torques", fontsize=9)
    return save_figure(fig, path)


def _payload_figure(runs: dict[str, Run], path: Path) -> Path:
    a_, b_ = figures_of_merit(runs["S1"]), figures_of_merit(runs["S2"])
    keys = ("peak_|psi1|_rad", "peak_|psi2|_rad", "peak_|tau1|_Nm", "peak_|tau2|_Nm")
    fig = Figure(figsize=(7, 3.6))
    a = fig.subplots()
    ratio = [b_[k] / a_[k] for k in keys]
    bars = a.bar([k.split("_")[1] for k in keys], ratio, label="0.3 kg / 0.145 kg")
    a.bar_label(bars, [f"x{r:.2f}" for r in ratio], fontsize=8)
    a.axhline(1.0, color="k", lw=0.8, label="no change")
    a.set_ylabel("ratio of peaks")
    a.legend(fontsize=7)
    fig.suptitle("ch06 Figs 6.11-6.16: the heavier payload", fontsize=9)
    return save_figure(fig, path)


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
    Claim("6.4-text", "text: tracking within 0.1 s", "0.1 s", _S1, check_tracking_text,
          _tracking_figure({"text": 0.1}, "ch06 text: tracking within 0.1 s (book ODE, lumped arm)"),
          note="Table 6.4 itself gives a few tenths of a second (README#g23)."),
    Claim("6.4-T6.4", "Fig 6.4 / Table 6.4: tracking in a few tenths of a second, link 1 faster",
          "a few tenths of a second", _S1, check_tracking_table,
          _tracking_figure({}, "ch06 Fig 6.4 / Table 6.4: tracking times of the two links")),
    Claim("NDO", "the NDO estimates the unmatched disturbance (6.64)", None, _S1, check_ndo,
          _ndo_figure, note="d = 0.1 sin t violates Assumption 1 (d' -> 0): a lag of 0.00995 stays."),
    Claim("6.7", "Figs 6.5-6.7: link 1 deflects about 10x more than link 2", "1e-2 vs 1e-3",
          _S1, check_deflection_ratio, _deflection_figure, note=LUMPED),
    Claim("6.10", "Figs 6.9-6.10: torques large at first, then decaying to small values",
          "large then decaying", _S1, check_torque_decay, _torque_figure),
    Claim("6.8", "Fig 6.8: link-2 slow torque of tens of N m", "axis [-20, 40] N m", _S1,
          check_slow_torque_link2, _slow_torque_figure,
          note="The lumped link 2 and its payload need less than 1 N m of slow torque."),
    Claim("T6.4-torque", "Table 6.4: maximum torques of tens of N m, link 1 larger", "tens of N m",
          _S1, check_table_torques, _peak_torque_figure),
    Claim("6.11-6.16", "heavier payload (0.3 kg): larger deflections and larger inputs",
          "small increase", _BOTH, check_payload, _payload_figure),
):
    declare("ch06", claim)
