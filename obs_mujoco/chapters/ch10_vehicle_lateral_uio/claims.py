"""Claims ledger of chapter 10, a reconstruction (see README.md beside this file)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ...claims import Claim, Outcome, declare, describe
from ...figures import plot_overlay, save_figure
from ...metrics import rms
from ...run import Run
from ...scenario import Scenario
from ...synthesis import design_lpv_uio
from .model import CBAR, Ebar, vertices, zero_dynamics
from .scenarios import (
    DETECTION_DELAY,
    RECONSTRUCTED_NOTE,
    T_FA,
    T_FA_END,
    T_FS,
    VehicleSettings,
    detection,
    nominal,
)


def state_errors(run: Run, monitor: str = "uio") -> np.ndarray:
    return np.column_stack(
        [
            run["state/v_y"] - run[f"signals/{monitor}.vy_hat"],
            run["state/r"] - run[f"signals/{monitor}.r_hat"],
        ]
    )


def window_mean(run: Run, path: str, t0: float, t1: float) -> float:
    inside = (run.t >= t0) & (run.t < t1)
    return float(np.mean(run[path][inside]))


def settle_time(run: Run, path: str, t_step: float, target: float, size: float) -> float:
    """Time after ``t_step`` until ``path`` stays within 10 % of ``size`` of ``target`` (up to
    the next 5 s)."""
    inside = (run.t >= t_step) & (run.t < t_step + 5.0)
    t, x = run.t[inside], run[path][inside]
    out = np.nonzero(np.abs(x - target) > 0.1 * abs(size))[0]
    return 0.0 if len(out) == 0 else float(t[out[-1]] - t_step + (t[1] - t[0]))


NOMINAL = Scenario("ch10.book", "open_loop")
ROBUST = Scenario("ch10.book", "open_loop", (("stiffness_scale", 0.9),))


def _figure(runs: dict[str, Run], path: Path) -> Path:
    paths = ["signals/truth.v_x", "state/v_y", "state/r", "signals/uio.fa_lp", "signals/uio.fs_lp"]
    refs = {
        "state/v_y": "signals/uio.vy_hat",
        "state/r": "signals/uio.r_hat",
        "signals/uio.fa_lp": "signals/truth.f_a",
        "signals/uio.fs_lp": "signals/truth.f_s",
    }
    return plot_overlay(
        runs,
        paths,
        path,
        f"ch10 ({RECONSTRUCTED_NOTE}); dashed: estimate (states) or true fault",
        refs,
    )


def _states_figure(runs: dict[str, Run], path: Path) -> Path:
    """The true lateral velocity and yaw rate against the UIO's estimates, and the errors."""
    run = runs["nominal"]
    e = np.abs(state_errors(run))
    fig = Figure(figsize=(9, 6))
    a, b, c = fig.subplots(3, 1, sharex=True)
    for ax, state, est, unit in (
        (a, "state/v_y", "signals/uio.vy_hat", "m/s"),
        (b, "state/r", "signals/uio.r_hat", "rad/s"),
    ):
        ax.plot(run.t, run[state], lw=0.9, label=state.split("/")[1])
        ax.plot(run.t, run[est], "--", lw=0.8, label=f"{est.split('.')[-1]} (UIO)")
        ax.set_ylabel(f"{state.split('/')[1]} [{unit}]")
        ax.legend(fontsize=7)
    c.semilogy(run.t, e[:, 0] + 1e-12, lw=0.7, label="|v_y error| [m/s]")
    c.semilogy(run.t, e[:, 1] + 1e-12, lw=0.7, label="|r error| [rad/s]")
    c.axvline(2.0, color="k", ls=":", lw=0.8, label="RMS taken after 2 s")
    c.set_xlabel("t [s]")
    c.set_ylabel("estimation error")
    c.legend(fontsize=7)
    fig.suptitle(f"ch10 ({RECONSTRUCTED_NOTE}): state estimates of the LPV UIO", fontsize=9)
    return save_figure(fig, path)


def _faults_figure(runs: dict[str, Run], path: Path) -> Path:
    """The two faults against their (filtered) estimates."""
    run = runs["nominal"]
    fig = Figure(figsize=(9, 5))
    axes = fig.subplots(2, 1, sharex=True)
    for a, est, true, name, unit in (
        (axes[0], "signals/uio.fa_lp", "signals/truth.f_a", "steering", "rad"),
        (axes[1], "signals/uio.fs_lp", "signals/truth.f_s", "gyro", "rad/s"),
    ):
        a.plot(run.t, run[true], "k--", lw=0.9, label=f"{name} fault (truth)")
        a.plot(run.t, run[est], lw=0.8, label=f"{name} fault estimate (filtered)")
        a.set_ylabel(f"{name} fault [{unit}]")
        a.legend(fontsize=7)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(f"ch10 ({RECONSTRUCTED_NOTE}): the faults against their estimates", fontsize=9)
    return save_figure(fig, path)


def _lpv_design() -> tuple[Any, Any]:
    model = nominal(VehicleSettings(v_min=15.0, v_max=25.0))
    return model, design_lpv_uio(model.vertex_matrices(), Ebar(model.p), CBAR, 0.5)


def _lmi_figure(runs: dict[str, Run], path: Path) -> Path:
    """The decay rates -Re(eig F_i) at the vertices against the design's 0.5."""
    model, d = _lpv_design()
    fig = Figure(figsize=(7, 4.5))
    a = fig.subplots()
    for F, v in zip(d.F, vertices(model.p)):
        ev = np.linalg.eigvals(F)
        a.semilogx(
            -ev.real,
            ev.imag,
            "o",
            ms=5,
            mfc="none",
            label="eig F at vertex (" + ", ".join(f"{x:.3g}" for x in v) + ")",
        )
    a.axvline(0.5, color="r", lw=0.8, label="criterion -Re >= 0.5 (decay rate)")
    a.set_xlabel("decay rate -Re(eig) [1/s]")
    a.set_ylabel("Im(eig) [1/s]")
    a.legend(fontsize=7)
    fig.suptitle(f"ch10 ({RECONSTRUCTED_NOTE}): LPV UIO, eigenvalues at the vertices", fontsize=9)
    return save_figure(fig, path)


def _alarms_figure(runs: dict[str, Run], path: Path) -> Path:
    """The UIO's filtered fault estimates against their thresholds, the alarms and the fault
    onsets."""
    run = runs["nominal"]
    s = run.meta["settings"]
    fig = Figure(figsize=(9, 5.5))
    axes = fig.subplots(2, 1, sharex=True)
    for a, key, h, onset, unit, name in (
        (axes[0], "a", s["h_a"], T_FA, "rad", "steering"),
        (axes[1], "s", s["h_s"], T_FS, "rad/s", "gyro"),
    ):
        a.plot(
            run.t,
            np.abs(run[f"signals/uio.f{key}_lp"]),
            lw=0.8,
            label=f"|{name} fault estimate| (filtered)",
        )
        a.axhline(h, color="r", lw=0.8, label=f"threshold {h:g} {unit}")
        top = a.get_ylim()[1]
        a.fill_between(
            run.t,
            0,
            run[f"signals/uio.alarm_{key}"] * top,
            color="orange",
            alpha=0.2,
            step="post",
            label="alarm raised",
        )
        a.axvline(onset, color="k", ls=":", lw=0.9, label=f"fault onset {onset:g} s")
        a.set_ylabel(f"[{unit}]")
        a.legend(fontsize=7, loc="upper left")
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(
        f"ch10 ({RECONSTRUCTED_NOTE}): threshold detection on the filtered fault estimates",
        fontsize=9,
    )
    return save_figure(fig, path)


def check_lmi(runs: dict[str, Run]) -> Outcome:
    model, d = _lpv_design()
    worst = float(np.max(d.certificate.eigenvalues.real))
    zeros_ok = all(
        np.min(np.abs(np.linalg.eigvals(F)[:, None] - zero_dynamics(model.p, *v)), axis=0).max()
        < 1e-6
        for F, v in zip(d.F, vertices(model.p))
    )
    return Outcome(
        f"{d.certificate.solver} {d.certificate.status}, tau = "
        f"{d.certificate.extra['tau']:.3f}, max Re eig(F_i) = {worst:.3f}",
        worst <= -0.5 and zeros_ok,
    )


def check_states(runs: dict[str, Run]) -> Outcome:
    run = runs["nominal"]
    e = state_errors(run)[run.t > 2.0]
    r_vy, r_r = rms(e[:, 0]), rms(e[:, 1])
    return Outcome(
        f"RMS error after 2 s: v_y {r_vy:.1e} m/s, r {r_r:.1e} rad/s",
        max(r_vy, r_r) < 1e-3 and np.max(np.abs(e)) < 5e-3,
    )


def check_faults(runs: dict[str, Run]) -> Outcome:
    run = runs["nominal"]
    steps = [
        settle_time(run, "signals/uio.fa_lp", T_FA, 0.01, 0.01),
        settle_time(run, "signals/uio.fs_lp", T_FS, 0.02, 0.02),
        settle_time(run, "signals/uio.fa_lp", T_FA_END, 0.0, 0.01),
    ]
    means = [
        window_mean(run, "signals/uio.fa_lp", 11, 20),
        window_mean(run, "signals/uio.fa_lp", 21, 30),
        window_mean(run, "signals/uio.fs_lp", 21, 30),
        window_mean(run, "signals/uio.fs_lp", 31, 40),
    ]
    rel = max(
        abs(means[0] / 0.01 - 1),
        abs(means[1] / 0.01 - 1),
        abs(means[2] / 0.02 - 1),
        abs(means[3] / 0.02 - 1),
    )
    return Outcome(
        f"10 % band reached {', '.join(f'{s:.3f}' for s in steps)} s after the steps; "
        f"window means within {100 * rel:.2f} %",
        max(steps) < 0.5 and rel < 0.02,
    )


def check_detection(runs: dict[str, Run]) -> Outcome:
    d = detection(runs["nominal"])
    ok = (
        d["false_a"] == 0
        and d["false_s"] == 0
        and d["delay_a"] is not None
        and d["delay_s"] is not None
        and max(d["delay_a"], d["delay_s"]) < DETECTION_DELAY
    )

    def shown(x: float | None) -> str:
        return "never" if x is None else f"{x:.3f}"

    return Outcome(
        f"delays {shown(d['delay_a'])} s / {shown(d['delay_s'])} s; false alarms "
        f"{d['false_a']} / {d['false_s']}",
        ok,
    )


def check_robustness(runs: dict[str, Run]) -> Outcome:
    nom = rms(state_errors(runs["nominal"])[runs["nominal"].t > 2])
    rob = rms(state_errors(runs["robust"])[runs["robust"].t > 2])
    d = detection(runs["robust"])
    return Outcome(
        f"state RMS error x{rob / nom:.0f} with -10 % stiffness; false alarms "
        f"{d['false_a']} / {d['false_s']}",
        rob > 10 * nom,
    )


def check_baseline(runs: dict[str, Run]) -> Outcome:
    """The Luenberger yaw-rate residual shifts under the steering fault alone: no isolation."""
    run = runs["nominal"]
    before = abs(window_mean(run, "signals/luenberger.res_r", 2, 10))
    steering_only = abs(window_mean(run, "signals/luenberger.res_r", 11, 20))
    d = detection(run, "luenberger")
    return Outcome(
        f"Luenberger yaw residual mean {before:.1e} rad/s before any fault, "
        f"{steering_only:.1e} under the steering fault alone; gyro alarm raised "
        f"{d['false_s']} time(s) before the gyro fault",
        steering_only > max(5 * before, 5e-3),
    )


def _baseline_figure(runs: dict[str, Run], path: Path) -> Path:
    """The Luenberger yaw-rate residual against the fault windows, with the means the check
    compares."""
    run = runs["nominal"]
    fig = Figure(figsize=(9, 3.8))
    a = fig.subplots()
    a.plot(run.t, run["signals/luenberger.res_r"], lw=0.7, label="Luenberger yaw residual")
    for (t0, t1), label in (
        ((2, 10), "mean before any fault"),
        ((11, 20), "mean under the steering fault alone"),
    ):
        m = window_mean(run, "signals/luenberger.res_r", t0, t1)
        a.hlines(m, t0, t1, color="r" if t0 == 11 else "g", lw=2, label=f"{label}: {m:.1e}")
    for t, name in ((T_FA, "steering fault on"), (T_FS, "gyro fault on")):
        a.axvline(t, color="k", ls=":", lw=0.9)
        a.annotate(
            name,
            (t, 1.0),
            xycoords=("data", "axes fraction"),
            rotation=90,
            va="top",
            ha="right",
            fontsize=7,
        )
    a.set_xlabel("t [s]")
    a.set_ylabel("residual [rad/s]")
    a.legend(fontsize=7, loc="upper left")
    fig.suptitle(
        f"ch10 ({RECONSTRUCTED_NOTE}): without decoupling the steering fault shows in "
        "the yaw residual",
        fontsize=9,
    )
    return save_figure(fig, path)


GYRO_NOISE_STD = 0.001  # rad/s, the reconstructed gyro noise


def check_noise_filter(runs: dict[str, Run]) -> Outcome:
    run = runs["nominal"]
    quiet = (run.t >= 2.0) & (run.t < T_FA)
    raw, lp = np.std(run["signals/uio.fs_hat"][quiet]), np.std(run["signals/uio.fs_lp"][quiet])
    return Outcome(
        f"std of the gyro fault estimate on [2, 10] s: {raw:.2e} rad/s raw, "
        f"{lp:.2e} after this project's 0.1 s low-pass (gyro noise "
        f"{GYRO_NOISE_STD:g})",
        raw < GYRO_NOISE_STD,
    )


def _noise_figure(runs: dict[str, Run], path: Path) -> Path:
    """The raw and low-passed gyro fault estimates in the fault-free window, with the noise
    level."""
    run = runs["nominal"]
    quiet = (run.t >= 2.0) & (run.t < T_FA)
    fig = Figure(figsize=(9, 3.6))
    a = fig.subplots()
    a.plot(run.t[quiet], run["signals/uio.fs_hat"][quiet], lw=0.5, label="f_s estimate (raw)")
    a.plot(
        run.t[quiet],
        run["signals/uio.fs_lp"][quiet],
        lw=0.9,
        label="f_s estimate (0.1 s low-pass, this project)",
    )
    for sign in (1, -1):
        a.axhline(
            sign * GYRO_NOISE_STD,
            color="r",
            ls="--",
            lw=0.8,
            label="gyro noise std" if sign > 0 else None,
        )
    a.set_xlabel("t [s] (fault-free window)")
    a.set_ylabel("f_s estimate [rad/s]")
    a.legend(fontsize=7)
    fig.suptitle(
        f"ch10 ({RECONSTRUCTED_NOTE}): the augmented model's first-order filter and the gyro noise",
        fontsize=9,
    )
    return save_figure(fig, path)


describe(
    "ch10",
    "**This chapter is a reconstruction.** The source has only its section headings: "
    "the model, parameters, observer, LMIs and scenario were rebuilt from the standard "
    "literature (README.md). Every claim below is about that reconstruction, never a "
    "comparison with the book, hence the status `reconstructed`.",
)
for claim in (
    Claim(
        "R10-LMI",
        "UIO LMIs feasible on [15, 25] m/s with decay rate 0.5, one common "
        "Lyapunov matrix; the fixed zero dynamics stay",
        None,
        (),
        check_lmi,
        _lmi_figure,
        reconstructed=True,
        where="not in the source (headings only)",
        criterion="solver optimal, every vertex max Re eig(F_i) <= -0.5, zero dynamics within 1e-6",
    ),
    Claim(
        "R10-states",
        "state estimates converge and overlap the true states",
        None,
        (("nominal", NOMINAL),),
        check_states,
        _states_figure,
        reconstructed=True,
        where="not in the source (headings only)",
        criterion="RMS error after 2 s < 1e-3 and max < 5e-3 for v_y and r",
    ),
    Claim(
        "R10-faults",
        "steering and gyro faults are estimated (steps followed within 0.5 s)",
        None,
        (("nominal", NOMINAL),),
        check_faults,
        _faults_figure,
        reconstructed=True,
        where="not in the source (headings only)",
        criterion="10 % band reached < 0.5 s after each step; window means within 2 %",
    ),
    Claim(
        "R10-detect",
        f"threshold detection without false alarms, delay < {DETECTION_DELAY:g} s",
        None,
        (("nominal", NOMINAL),),
        check_detection,
        _alarms_figure,
        reconstructed=True,
        where="not in the source (headings only)",
        criterion=f"no false alarm and both delays < {DETECTION_DELAY:g} s",
    ),
    Claim(
        "R10-robust",
        "with -10 % cornering stiffness the design is no longer exact",
        None,
        (("nominal", NOMINAL), ("robust", ROBUST)),
        check_robustness,
        _figure,
        reconstructed=True,
        where="not in the source (headings only)",
        criterion="state RMS error after 2 s more than 10x the nominal's",
    ),
    Claim(
        "R10-baseline",
        "without decoupling (Luenberger at 20 m/s) the steering fault shows "
        "in the yaw-rate residual",
        None,
        (("nominal", NOMINAL),),
        check_baseline,
        _baseline_figure,
        reconstructed=True,
        where="not in the source (headings only)",
        criterion="yaw residual mean under the steering fault alone above 5x its fault-free "
        "mean and above 5e-3 rad/s",
    ),
    Claim(
        "R10-noise",
        "the first-order filter of the augmented model attenuates the sensor "
        "noise in the fault estimate",
        "a first-order filter is needed to attenuate this noise",
        (("nominal", NOMINAL),),
        check_noise_filter,
        _noise_figure,
        reconstructed=True,
        where="Preface (summary of chapter 10)",
        criterion="std of the raw gyro fault estimate on the fault-free [2, 10] s below the "
        "gyro noise std 0.001 rad/s",
        note="The augmented model's filter turns the sensor fault into an actuator fault but "
        "passes the gyro noise into the estimate at full size; only the extra low-pass "
        "of this project attenuates it (4x).",
    ),
):
    declare("ch10", claim)
