"""Claims ledger of chapter 8 (see README.md beside this file)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ...claims import Claim, Draw, Outcome, declare, describe
from ...figures import plot_overlay, save_figure
from ...run import Run
from ...scenario import Scenario, get
from .measures import PERIOD, attitude_error_deg, comparison, envelope
from .model import Inertia
from .scenarios import environment

S1, S2 = Scenario("ch08.s1", "baseline"), Scenario("ch08.s2", "dob")
PAIR = (("base", S1), ("dob", S2))


def _figure(runs: dict[str, Run], path: Path) -> Path:
    paths = [
        "state/q4",
        "state/w1",
        "state/w2",
        "state/w3",
        "signals/kss",
        "u/M1",
        "signals/u_reach",
    ]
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
    gap = np.max(
        np.abs(
            base.stack("state", ["q1", "q2", "q3", "q4"])
            - dob.stack("state", ["q1", "q2", "q3", "q4"])
        ),
        axis=1,
    )
    b.semilogy(base.t / PERIOD, gap + 1e-12, lw=0.7, label="max |q_base - q_dob|")
    b.axhline(5e-3, color="r", lw=0.8, label="criterion 5e-3")
    b.axvline(0.5, color="k", ls=":", lw=0.8, label="DOB switched on (0.5 T)")
    b.set_xlabel("t [orbits]")
    b.set_ylabel("quaternion gap")
    b.legend(fontsize=7)
    fig.suptitle("ch08 Figs 8.15-8.16: same attitude response with and without the DOB", fontsize=9)
    return save_figure(fig, path)


def _effort_figure(runs: dict[str, Run], path: Path) -> Path:
    """Fig 8.18: |M_c| and |u_reach| of both runs on a log scale."""
    fig = Figure(figsize=(9, 5))
    a, b = fig.subplots(2, 1, sharex=True)
    for key, run in runs.items():
        a.semilogy(
            run.t / PERIOD,
            np.linalg.norm(run.stack("u", ["M1", "M2", "M3"]), axis=1) + 1e-12,
            lw=0.6,
            label=key,
        )
        b.semilogy(
            run.t / PERIOD,
            np.linalg.norm(run["signals/u_reach"], axis=1) + 1e-15,
            lw=0.6,
            label=key,
        )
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
    return Outcome(
        f"max |q_base - q_dob| = {c['q_gap']:.1e}; DOB error at 1 T "
        f"{err[np.searchsorted(runs['dob'].t, PERIOD)]:.1f} deg",
        c["q_gap"] < 5e-3,
    )


def check_effort(runs: dict[str, Run]) -> Outcome:
    c = comparison(runs["base"], runs["dob"], 1.0, 3.0)
    return Outcome(
        f"mean |M_c| ratio {c['effort_ratio']:.0f}x, RMS |u_reach| ratio "
        f"{c['reach_ratio']:.1e}x over [1T, 3T]",
        c["effort_ratio"] >= 30 and c["reach_ratio"] >= 1e3,
    )


def check_chattering(runs: dict[str, Run]) -> Outcome:
    c = comparison(runs["base"], runs["dob"], 1.0, 3.0)
    return Outcome(
        f"RMS |Δω| ratio {c['chatter_ratio']:.0f}x over [1T, 3T]", c["chatter_ratio"] >= 100
    )


def check_peak_dipole(runs: dict[str, Run]) -> Outcome:
    M = np.abs(runs["base"].stack("u", ["M1", "M2", "M3"]))
    k = int(np.argmax(np.max(M, axis=1)))
    return Outcome(
        f"peak |M_c,i| = {M.max():.1f} A m^2 at t = {runs['base'].t[k]:.1f} s", 40 <= M.max() <= 60
    )


def check_estimation(runs: dict[str, Run]) -> Outcome:
    c = comparison(runs["base"], runs["dob"], 1.0, 3.0)
    return Outcome(
        f"max |T*_d - T̂*_d| over [1T, 3T] = {c['estimation_error']:.1e} N m "
        f"(max |T*_d| {c['T_star_max']:.1e})",
        c["estimation_error"] < 1e-9,
    )


describe(
    "ch08",
    "Book figures are missing from the source (captions only); the orbit, field, "
    "Sun, disturbance torques and the true inertia are reconstructed [R] (README#g2-g5). "
    "Runs: S1 (baseline) and S2 (DOB from 0.5 T) over 3 T, Ts = 0.1 s, RK4.",
)
#: the environmental torques of Figs 8.7-8.10 and the keys of their bounds
TORQUE_BOUNDS = (("T_gg", "gg"), ("T_aero", "aero"), ("T_solar", "solar"), ("T_mag", "mag"))


def torque_peaks(run: Run) -> dict[str, tuple[float, float]]:
    """Name -> (max over the run of |T_i| over components, its infinity-norm bound)."""
    inertia = Inertia()
    b = environment(get(run.meta["scenario"]).typed(run.meta["settings"])).bounds(
        inertia.Jmax, inertia.Jmin, inertia.L2
    )
    return {
        name: (float(np.abs(run[f"signals/truth.{name}"]).max()), b[key])
        for name, key in TORQUE_BOUNDS
    }


def uncertainty_ratio(run: Run) -> np.ndarray:
    """||T_unc||_2 over the envelope (8.55) at every sample."""
    inertia = Inertia()
    S = environment(get(run.meta["scenario"]).typed(run.meta["settings"])).bounds(
        inertia.Jmax, inertia.Jmin, inertia.L2
    )["S"]
    return np.linalg.norm(run["signals/truth.T_unc"], axis=1) / envelope(run, S)


def check_torque_bounds(runs: dict[str, Run]) -> Outcome:
    peaks = torque_peaks(runs["base"])
    unc = float(uncertainty_ratio(runs["base"]).max())
    return Outcome(
        "max |T| / bound: "
        + ", ".join(f"{n[2:]} {p:.2e} / {b:.2e}" for n, (p, b) in peaks.items())
        + f" N m; max ||T_unc|| / envelope (8.55) = {unc:.2f}",
        all(p <= b for p, b in peaks.values()) and unc <= 1.0,
    )


def _torque_bounds_figure(runs: dict[str, Run], path: Path) -> Path:
    """Each environmental torque's largest component against its infinity-norm bound."""
    run = runs["base"]
    peaks = torque_peaks(run)
    fig = Figure(figsize=(9, 7.5))
    axes = fig.subplots(5, 1, sharex=True)
    for a, (name, (_, bound)) in zip(axes, peaks.items()):
        a.semilogy(
            run.t / PERIOD,
            np.abs(run[f"signals/truth.{name}"]).max(axis=1) + 1e-15,
            lw=0.6,
            label=f"max_i |{name}_i|",
        )
        a.axhline(bound, color="r", lw=0.8, label=f"infinity-norm bound {bound:.2e}")
        a.set_ylabel("[N*m]")
        a.legend(fontsize=7, loc="lower right")
    axes[-1].plot(
        run.t / PERIOD, uncertainty_ratio(run), lw=0.5, label="||T_unc|| / envelope (8.55)"
    )
    axes[-1].axhline(1.0, color="r", lw=0.8, label="envelope")
    axes[-1].set_ylabel("ratio")
    axes[-1].legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("t [orbits, 1 orbit = 5939 s]")
    fig.suptitle("ch08 Figs 8.7-8.11: disturbances within their bounds (baseline)", fontsize=9)
    return save_figure(fig, path)


def check_steady_state_error(runs: dict[str, Run]) -> Outcome:
    run = runs["base"]
    late = run.t >= 2 * PERIOD
    low = float(run["signals/error_angle_deg"][late].min())
    return Outcome(f"baseline: min attitude error over [2T, 3T] = {low:.2f} deg", low > 0.1)


def check_kss_drop(runs: dict[str, Run]) -> Outcome:
    run = runs["dob"]
    k = int(np.searchsorted(run.t, 0.5 * PERIOD))
    before, after = float(run["signals/kss"][k - 1]), float(run["signals/kss"][k + 1 :].max())
    return Outcome(
        f"kss {before:.2e} just before the switch, at most {after:.2e} after", after < 0.1 * before
    )


def check_kept_sliding(runs: dict[str, Run]) -> Outcome:
    after = {key: runs[key].t >= 0.5 * PERIOD for key in ("base", "dob")}
    s = {key: float(np.abs(runs[key]["signals/s"][after[key]]).max()) for key in after}
    return Outcome(
        f"max |s_i| from the switch on: DOB {s['dob']:.1e}, baseline {s['base']:.1e} 1/s",
        s["dob"] <= s["base"],
    )


def _time_series_figure(
    key: str, path_: str, title: str, ylabel: str, log: bool = False, mark: float | None = None
) -> Draw:
    """One signal of one run over the orbits, the switch marked."""

    def draw(runs: dict[str, Run], path: Path) -> Path:
        run = runs[key]
        fig = Figure(figsize=(9, 3.6))
        a = fig.subplots()
        x = np.asarray(run[path_]).reshape(len(run.t), -1)
        for i in range(x.shape[1]):
            y = np.abs(x[:, i]) + 1e-15 if log else x[:, i]
            a.plot(
                run.t / PERIOD,
                y,
                lw=0.7,
                label=f"{path_.split('/')[1]}{i + 1 if x.shape[1] > 1 else ''} ({key})",
            )
        if log:
            a.set_yscale("log")
        if mark is not None:
            a.axhline(mark, color="r", lw=0.8, label=f"criterion {mark:g}")
        a.axvline(0.5, color="0.4", ls=":", lw=0.8, label="DOB switch (0.5 T)")
        a.set_xlabel("t [orbits, 1 orbit = 5939 s]")
        a.set_ylabel(ylabel)
        a.legend(fontsize=7)
        fig.suptitle(title, fontsize=9)
        return save_figure(fig, path)

    return draw


for claim in (
    Claim(
        "8.6",
        "the baseline needs nearly 50 A m^2",
        "nearly 50 A m2",
        (("base", S1),),
        check_peak_dipole,
        _figure,
        calibrated=True,
        where="Section 4, on Fig 8.6",
        criterion='peak |M_c,i| in [40, 60] A m^2 ("nearly": the figure\'s reading)',
        note="The reconstructed residual dipole was sized so that this peak comes out near "
        "the book's value (README#g4): a calibration, not an independent reproduction.",
    ),
    Claim(
        "8.4-steady",
        "steady-state errors exist (the field-aligned disturbance cannot be countered)",
        "steady-state errors exist in space responses",
        (("base", S1),),
        check_steady_state_error,
        _time_series_figure(
            "base",
            "signals/error_angle_deg",
            "ch08: the baseline's attitude error never vanishes",
            "error angle [deg]",
            log=True,
            mark=0.1,
        ),
        where="Section 4, before Fig 8.4",
        criterion="the baseline's attitude error stays above 0.1 deg over [2T, 3T]",
    ),
    Claim(
        "8.7-8.11",
        "the disturbances stay within their bounds",
        "the environmental disturbances are depicted as limited by their infinity norm "
        "values; T_unc is plotted against its infinity norm envelope",
        (("base", S1),),
        check_torque_bounds,
        _torque_bounds_figure,
        where="Section 4, Figs 8.7-8.11",
        criterion="max over the run of each environmental torque's largest component at or "
        "below its bound, and ||T_unc|| at or below the envelope (8.55)",
        note="The bounds are the fixed formulas of the reconstructed environment and (8.55) "
        "as reconstructed from the garbled print (README#g4).",
    ),
    Claim(
        "8.15",
        "the DOB run has the same attitude response as the baseline",
        "the disturbance observer-based control system outputs the same system responses",
        PAIR,
        check_same_response,
        _response_figure,
        where="Section 4, Figs 8.15-8.16",
        criterion="max |q_base - q_dob| < 5e-3 (the figure's reading precision)",
    ),
    Claim(
        "8.17",
        "kss drops at the switch to the observer-based controller",
        "the drop in kss occurring at the moment when it is switched",
        (("dob", S2),),
        check_kss_drop,
        _time_series_figure(
            "dob", "signals/kss", "ch08 Fig 8.17: the switching gain", "kss [N*m]", log=True
        ),
        where="Section 4, Fig 8.17",
        criterion="kss after the switch below 10 % of its value just before",
    ),
    Claim(
        "8.18",
        "control effort and reaching control highly decreased with the DOB",
        "a highly decreased control effort (Fig 8.18); reaching control signals became "
        "incomparably lower",
        PAIR,
        check_effort,
        _effort_figure,
        where="Section 4, Fig 8.18; Section 5",
        criterion="mean |M_c| at least 30x and RMS |u_reach| at least 1000x lower over "
        "[1T, 3T] (the book gives no number)",
    ),
    Claim(
        "8.19",
        "kept in sliding mode at the switch and after it (robustness preserved)",
        "the attitude motion is kept in sliding mode, both at the switching moment and thereafter",
        PAIR,
        check_kept_sliding,
        _time_series_figure(
            "dob",
            "signals/s",
            "ch08 Fig 8.19: the sliding surfaces of the DOB run",
            "|s_i| [1/s]",
            log=True,
        ),
        where="Section 4, Fig 8.19",
        criterion="max |s_i| from the switch on no larger than the baseline's",
    ),
    Claim(
        "8.16",
        "chattering visibly alleviated with the DOB",
        "the alleviation of chattering can be observed",
        PAIR,
        check_chattering,
        _chattering_figure,
        where="Section 4, Fig 8.16",
        criterion="RMS of the angular-velocity high-frequency part at least 100x lower over "
        "[1T, 3T]",
    ),
    Claim(
        "8.12",
        "the estimate follows T*_d with |e|∞ = 1e-9 N m",
        "1 × 10−9 Nm",
        PAIR,
        check_estimation,
        _estimation_figure,
        where="Section 4, (8.56), Figs 8.12-8.14",
        criterion="max |T*_d - T̂*_d| over [1T, 3T] < 1e-9 N m",
        note="With the reconstructed disturbances (residual dipole turning at about 2n) the "
        "filter lag alone gives about 1e-7 N m; the book's disturbances were probably "
        "smaller or slower (README#g9). The estimate still tracks within a few %. So the "
        "reaching condition (8.48b), whose kss rests on the 1e-9 design value, is "
        "violated after the switch in this reconstruction.",
    ),
):
    declare("ch08", claim)
