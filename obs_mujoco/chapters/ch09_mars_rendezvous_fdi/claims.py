"""Claims ledger of chapter 9 (see README.md beside this file). The source stops inside
Section 4.2 and gives no number: the spacecraft, its thrusters, the detector and the campaign are
this project's reconstruction, so the rows are ``reconstructed``, except the book's printed
Theorem 2 condition and its design on the Padé-augmented model, which do not reproduce."""

from __future__ import annotations

from collections.abc import Callable
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib
import numpy as np
from matplotlib.figure import Figure

from controllers.thruster_fdi import UIOBank

from ...claims import Claim, Draw, Outcome, declare, describe, evaluation_workers, output_dir
from ...errors import SynthesisInfeasible
from ...figures import save_figure
from ...run import Run
from ...scenario import Scenario
from ...synthesis.uio import hinf_uio
from .design import ALPHA, ALPHA_MAX, bank, pade_augmented, set_directions
from .fdi import DETECTION_WINDOW, EFFECT_MIN
from .model import SETS, Chaser, linear_model

if TYPE_CHECKING:
    from .monte_carlo import MonteCarlo  # pandas and Dask load only when the study runs

P = Chaser()
NOMINAL = Scenario("ch09.nominal")
FAULTS = {
    (k, kind): Scenario.make("ch09.fault", settings={"thruster": k, "fault": kind})
    for k, kind in ((5, "stuck_open"), (1, "stuck_open"), (7, "stuck_open"), (3, "stuck_closed"))
}
WINDOW = (30.0, 35.0)
NO_NUMBERS = "Section 5 (lost): no number survives"
#: the chapter's one statement of its results (Section 1); Section 5 itself is lost
RESULT_CLAIM = (
    "“Intensive simulations from a high-fidelity simulator of the rendezvous phase "
    "of the MSR mission demonstrate that the proposed FDI scheme is able to cope "
    "with the considered thruster faults under highly realistic conditions.” "
    "(Section 1; Section 5 is lost)"
)


# ------------------------------------------------------------------ geometry and synthesis
def geometry() -> dict[str, float]:
    M = P.thrust_matrix()
    MT, MF = M[:3], M[3:]

    def angle(a: np.ndarray, b: np.ndarray) -> float:
        return float(np.degrees(np.arccos(a @ b / np.linalg.norm(a) / np.linalg.norm(b))))

    out = {
        "MT1+MT4": float(np.abs(MT[:, 0] + MT[:, 3]).max()),
        "MT2+MT3": float(np.abs(MT[:, 1] + MT[:, 2]).max()),
        "S1 forces": float(np.abs(MF[:, :4] - MF[:, :1]).max()),
    }
    for name in ("S2", "S3", "S4", "S5"):
        k, k2 = (i - 1 for i in SETS[name])
        out[f"{name} force sum"] = float(np.abs(MF[:, k] + MF[:, k2]).max())
        out[f"{name} moment angle"] = angle(MT[:, k], MT[:, k2])
    return out


def check_geometry(runs: dict[str, Run]) -> Outcome:
    g = geometry()
    exact = max(v for k, v in g.items() if "angle" not in k)
    return Outcome(
        f"M_T1 + M_T4, M_T2 + M_T3, S1 force differences and pair force sums "
        f"{'exactly 0' if exact == 0 else f'<= {exact:.0e}'}; pair moment angles S2 {g['S2 moment angle']:.2f}°, S3 "
        f"{g['S3 moment angle']:.2f}°, S4 {g['S4 moment angle']:.2f}°, S5 "
        f"{g['S5 moment angle']:.2f}°",
        exact < 1e-12 and all(g[f"{s} moment angle"] < 15 for s in ("S2", "S3", "S4", "S5")),
    )


def check_bank(runs: dict[str, Run]) -> Outcome:
    members = bank()
    beta = {m.name: m.design.beta for m in members}
    dec = max(m.design.certificate.extra["decoupling"] for m in members)
    eig = np.concatenate([m.design.certificate.eigenvalues.real for m in members])
    status = {m.design.certificate.status for m in members}
    return Outcome(
        f"all 7 {'/'.join(sorted(status))}; beta "
        + ", ".join(f"{k} {v:.3f}" for k, v in beta.items())
        + f"; max |P E_d| {dec:.0e}; Re eig(N) in "
        f"[{eig.min():.3f}, {eig.max():.4f}] 1/s",
        status == {"optimal"}
        and dec < 1e-10
        and eig.min() >= -ALPHA_MAX
        and eig.max() <= -ALPHA
        and max(beta.values()) < 10
        and max(beta, key=lambda k: beta[k]) == "S1",
    )


#: the thruster pairs Property 1 declares not isolable (Section 3.4), and a pair of different
#: sets shown beside them
NOT_ISOLABLE = ((1, 4), (2, 3), (5, 12), (6, 11), (7, 10), (8, 9))
ACROSS_SETS = (1, 5)
#: the frequencies (rad/s) the fault signatures are compared at, and the rank-1 threshold on
#: σ2/σ1 of a pair's two signatures
FREQUENCIES = np.logspace(-3, 2, 30)
RANK_ONE = 1e-6


@lru_cache(maxsize=1)
def signature_ratios() -> dict[tuple[int, int], np.ndarray]:
    """σ2/σ1 of [G_i(jω) G_j(jω)], G_k = C̄ (jωI - Ā)⁻¹ K̄_k on the Padé-augmented model (9.38),
    per pair and frequency: 0 when the two faults' images in (9.44) coincide (not isolable)."""
    A, K, C = pade_augmented(P)
    n = A.shape[0]
    out = {}
    for i, j in (*NOT_ISOLABLE, ACROSS_SETS):
        r = []
        for w in FREQUENCIES:
            G = C @ np.linalg.solve(1j * w * np.eye(n) - A, K[:, [i - 1, j - 1]])
            sv = np.linalg.svd(G, compute_uv=False)
            r.append(sv[1] / sv[0])
        out[(i, j)] = np.array(r)
    return out


def check_property1(runs: dict[str, Run]) -> Outcome:
    """Property 1 (9.44): the six pairs' fault images coincide; and its premise |K_i| = |K_j|."""
    r = signature_ratios()
    _, B, _ = linear_model(P)
    BM = B @ P.thrust_matrix()
    premise = max(
        float(
            np.abs(np.abs(BM[:, i - 1]) - np.abs(BM[:, j - 1])).max() / np.abs(BM[:, i - 1]).max()
        )
        for i, j in NOT_ISOLABLE
    )
    rank_one = [ij for ij in NOT_ISOLABLE if r[ij].max() < RANK_ONE]
    text = ", ".join(f"{ij} {r[ij].min():.2g}-{r[ij].max():.2g}" for ij in NOT_ISOLABLE)
    return Outcome(
        f"σ2/σ1 of the two fault signatures over {FREQUENCIES[0]:g}-"
        f"{FREQUENCIES[-1]:g} rad/s: {text} (across sets {ACROSS_SETS} "
        f"{r[ACROSS_SETS].min():.2g}-{r[ACROSS_SETS].max():.2g}); rank 1 for "
        f"{len(rank_one)} of {len(NOT_ISOLABLE)} pairs; | |K_i| - |K_j| | up to "
        f"{premise:.2g} of max |K_i|",
        len(rank_one) == len(NOT_ISOLABLE),
    )


def _property1_figure(runs: dict[str, Run], path: Path) -> Path:
    r = signature_ratios()
    fig = Figure(figsize=(8, 4))
    a = fig.subplots()
    for ij, v in r.items():
        a.loglog(
            FREQUENCIES,
            np.maximum(v, 1e-17),
            "--" if ij == ACROSS_SETS else "-o",
            ms=3,
            lw=0.9,
            label=f"thrusters {ij}" + (" (different sets)" if ij == ACROSS_SETS else ""),
        )
    a.axhline(
        RANK_ONE, color="r", ls=":", lw=0.8, label=f"rank 1 (not isolable) below {RANK_ONE:g}"
    )
    a.set_xlabel("ω [rad/s]")
    a.set_ylabel("σ2/σ1 of [G_i(jω) G_j(jω)] [1]")
    a.set_ylim(1e-17, 2)
    a.legend(fontsize=7, ncol=2, loc="center right")
    fig.suptitle(
        "ch09 Property 1 (9.44) on the Padé-augmented model: which pairs are not isolable",
        fontsize=9,
    )
    return save_figure(fig, path)


@lru_cache(maxsize=1)
def theorem2_decay() -> tuple[str, float]:
    """This project's reading of Theorem 2 (decay rate) on S2: status and slowest mode."""
    A, _, C = linear_model(P)
    E_d, _ = set_directions(P, "S2")
    u = hinf_uio(A, C, E_d, None, ALPHA, ALPHA_MAX, "ch09 Theorem 2 (decay-rate reading) S2")
    return u.certificate.status, float(u.certificate.eigenvalues.real.max())


def check_theorem2(runs: dict[str, Run]) -> Outcome:
    status, slowest = theorem2_decay()
    return Outcome(
        f"(9.61) 'Y - alpha I > 0' with Y of 31 x 3 is undefined: not implementable "
        f"as printed; read as a decay rate, Theorem 2 on S2 is {status} (slowest "
        f"mode {slowest:.4f} 1/s)",
        False,
    )


@lru_cache(maxsize=1)
def pade_attempt(alpha_max: float | None = ALPHA_MAX) -> str:
    """Theorem 2 (alpha = 0) on the 43-state Padé-augmented model (9.38), with this project's
    speed limit ``alpha_max`` or, with None, without one (the book's Theorem 2 states none)."""
    Abar, Kbar, Cbar = pade_augmented(P)
    G = Kbar[:, [k - 1 for k in SETS["S2"]]]
    _, _, Vt = np.linalg.svd(Cbar @ G)
    try:
        hinf_uio(Abar, Cbar, G @ Vt[:1].T, None, 0.0, alpha_max, "ch09 Padé-augmented UIO S2")
    except SynthesisInfeasible as exc:
        return exc.status
    return "feasible"


def check_pade(runs: dict[str, Run]) -> Outcome:
    """The book's verdict is the design without a speed limit; the one with this project's
    limit is reported beside it."""
    book, limited = pade_attempt(None), pade_attempt(ALPHA_MAX)
    return Outcome(
        f"43-state model (9.38), S2, Theorem 2 with alpha = 0: without a speed limit "
        f"(the book's) {book}; with this project's alpha_max = {ALPHA_MAX:g} "
        f"{limited}",
        book == "feasible",
    )


# ------------------------------------------------------------------ nominal simulations
def window_rms(run: Run) -> dict[str, float]:
    w = (run.t >= WINDOW[0]) & (run.t <= WINDOW[1])
    return {n: float(np.sqrt(np.mean(run[f"signals/uio.norm_{n}"][w] ** 2))) for n in SETS}


def check_nominal(runs: dict[str, Run]) -> Outcome:
    run = runs["nominal"]
    late = run.t > 10
    worst = max(float(run[f"signals/uio.norm_{n}"][late].max()) for n in SETS)
    return Outcome(
        f"fault-free, nominal truth: max ||e_y,j|| = {worst:.1e} rad/s after 10 s", worst < 1e-5
    )


PAIRS = ("S2", "S3", "S4", "S5")


def pattern(runs: dict[str, Run]) -> dict[str, float]:
    """The ratios of the nominal isolation checks (README#checks, check 7)."""
    j5, j1 = window_rms(runs["5 stuck_open"]), window_rms(runs["1 stuck_open"])
    j7, j3 = window_rms(runs["7 stuck_open"]), window_rms(runs["3 stuck_closed"])
    return {
        "5 open: S2 / min other": j5["S2"] / min(v for k, v in j5.items() if k != "S2"),
        "1 open: max(S1, S14) / min pair": max(j1["S1"], j1["S14"]) / min(j1[k] for k in PAIRS),
        "1 open: S14 / S23": j1["S14"] / j1["S23"],
        "7 open: S4 / min other": j7["S4"] / min(v for k, v in j7.items() if k != "S4"),
        "3 closed: S23 / S14": j3["S23"] / j3["S14"],
        "3 closed: S23 / min pair": j3["S23"] / min(j3[k] for k in PAIRS),
    }


#: the bounds of check 7; the first is met only to 0.1 by this reconstruction (README#g19)
PATTERN_BOUNDS = {
    "5 open: S2 / min other": 1e-2,
    "1 open: max(S1, S14) / min pair": 1e-2,
    "1 open: S14 / S23": 0.05,
    "7 open: S4 / min other": 0.05,
    "3 closed: S23 / S14": 0.05,
    "3 closed: S23 / min pair": 0.01,
}


def check_pattern(runs: dict[str, Run]) -> Outcome:
    r = pattern(runs)
    return Outcome(
        "; ".join(f"{k} = {v:.2g} (bound {PATTERN_BOUNDS[k]:g})" for k, v in r.items()),
        all(r[k] < PATTERN_BOUNDS[k] for k in r),
    )


# ------------------------------------------------------------------ Monte Carlo
@lru_cache(maxsize=2)
def _monte_carlo(folder: Path, workers: int) -> MonteCarlo:
    from .monte_carlo import run_monte_carlo  # pandas and Dask only when the study runs

    return run_monte_carlo(folder, workers=workers)


def monte_carlo() -> MonteCarlo:
    """The study, in the report folder of ``reproduce`` (a per-user folder otherwise), on the
    processes the evaluation was given (``reproduce --workers``)."""
    base = output_dir() or Path.home() / ".cache" / "obs_mujoco" / "campaigns"
    return _monte_carlo(Path(base) / "monte-carlo", evaluation_workers())


def check_false_alarms(runs: dict[str, Run]) -> Outcome:
    from .monte_carlo import MARGIN

    mc = monte_carlo()
    fa = int((mc.faults["scenario.false_alarm"] == 1.0).sum())
    cal = mc.calibration["scenario.glr_max"]
    return Outcome(
        f"threshold h = {mc.threshold:.0f} ({MARGIN} x the largest of "
        f"{len(cal)} fault-free statistics, {cal.min():.0f}-{cal.max():.0f}); "
        f"false alarms in {len(mc.faults)} fault runs: {fa}",
        fa == 0,
    )


#: the share of effective faults to detect within DETECTION_WINDOW, the largest median delay (s) and the
#: share of the detected to isolate correctly, for faults that may have no effect
DETECTED_SHARE, MEDIAN_DELAY, ISOLATED_SHARE = 0.6, 5.0, 0.5
PARTIAL_CRITERION = (
    f"of the effective faults >= {DETECTED_SHARE:.0%} detected within {DETECTION_WINDOW:g} s, "
    f"median delay < {MEDIAN_DELAY:g} s, >= {ISOLATED_SHARE:.0%} of the "
    f"detected isolated correctly"
)

COUNTS = (
    "runs",
    "effective",
    "detected",
    "detected_10s",
    "isolated_correctly",
    "false_alarms",
    "without_effect",
)


def _row(kind: str) -> dict:
    from .monte_carlo import fdi_table

    row = fdi_table(monte_carlo().faults).loc[kind].to_dict()
    return {k: int(v) if k in COUNTS else v for k, v in row.items()}


def check_stuck_open(runs: dict[str, Run]) -> Outcome:
    r = _row("stuck_open")
    return Outcome(
        f"{r['detected']}/{r['effective']} detected (median delay "
        f"{r['delay_median_s']:.2f} s), {r['isolated_correctly']} isolated to the "
        f"right fine set (median {r['isolation_median_s']:.2f} s, max "
        f"{r['isolation_max_s']:.2f} s from the fault)",
        r["detected"] == r["runs"] == r["isolated_correctly"]
        and r["delay_median_s"] < 0.5
        and r["isolation_median_s"] < 1
        and r["isolation_max_s"] < 3,
    )


def _partial_faults(kind: str) -> Outcome:
    """A fault that may have no effect (an idle thruster stuck closed, a thrust loss): of the
    effective ones at least :data:`DETECTED_SHARE` detected within 10 s with a median delay
    below :data:`MEDIAN_DELAY`, and at least :data:`ISOLATED_SHARE` of the detected isolated
    correctly."""
    r = _row(kind)
    eff = max(r["effective"], 1)
    return Outcome(
        f"{r['without_effect']} of {r['runs']} faults without effect (thruster idle); "
        f"of {r['effective']} effective: {r['detected_10s']} detected within {DETECTION_WINDOW:g} s "
        f"(median delay {r['delay_median_s']:.1f} s), {r['isolated_correctly']} of "
        f"{r['detected']} detected isolated correctly",
        r["effective"] > 0
        and r["detected_10s"] >= DETECTED_SHARE * eff
        and r["delay_median_s"] < MEDIAN_DELAY
        and r["isolated_correctly"] >= ISOLATED_SHARE * max(r["detected"], 1),
    )


def check_stuck_closed(runs: dict[str, Run]) -> Outcome:
    return _partial_faults("stuck_closed")


def check_loss(runs: dict[str, Run]) -> Outcome:
    return _partial_faults("loss")


def check_allocation(runs: dict[str, Run]) -> Outcome:
    """The book's allocation, the Moore-Penrose inverse of M_T, on the nominal run's torque
    demand: admissible only if every duty lies in [0, 1] (thrusters only push)."""
    duties = runs["nominal"]["signals/tau_c"] @ np.linalg.pinv(P.thrust_matrix()[:3]).T
    outside = np.any((duties < 0) | (duties > 1), axis=1)
    return Outcome(
        f"pinv(M_T) tau_c outside [0, 1] in {outside.mean():.1%} of the nominal run's "
        f"samples (duties {duties.min():.2g} to {duties.max():.2g}); the controller "
        f"allocates by bounded least squares on [0, 1] instead (README#g17)",
        not outside.any(),
    )


#: the book's detector: an H-infinity/H-minus filter F(s) with a GLR test (Section 4)
BOOK_DETECTOR = "Hinf/H- filter F(s) + GLR"


def check_detector(runs: dict[str, Run]) -> Outcome:
    """Which detector the scenario runs beside the UIO bank: the book's is an H-inf/H- filter
    with a GLR test; this project's is the GLR on whitened Kalman innovations."""
    setup = Scenario.make("ch09.fault").build()
    detectors = [type(m).__name__ for m in setup.monitors if not isinstance(m, UIOBank)]
    built = ", ".join(detectors) or "none"
    return Outcome(
        f"detector built: {built} (GLR on the whitened innovations of a steady-state "
        f"Kalman filter of the nominal model); the book's {BOOK_DETECTOR} is not "
        f"built (README#g15)",
        any("Hinf" in d for d in detectors),
    )


# ------------------------------------------------------------------ figures
def _geometry_figure(runs: dict[str, Run], path: Path) -> Path:
    M = P.thrust_matrix()
    fig = Figure(figsize=(10, 4.5))
    for i, (rows, title) in enumerate(
        (
            (slice(3, 6), "force directions M_F"),
            (slice(0, 3), "moment directions M_T (about the CoM)"),
        )
    ):
        a = fig.add_subplot(1, 2, i + 1, projection="3d")
        V = M[rows] / np.linalg.norm(M[rows], axis=0)
        for k in range(12):
            a.quiver(
                0, 0, 0, *V[:, k], length=1.0, normalize=False, color=f"C{k % 10}", label=f"{k + 1}"
            )
            a.text(*(1.08 * V[:, k]), str(k + 1), fontsize=7)
        a.set_xlim(-1, 1)
        a.set_ylim(-1, 1)
        a.set_zlim(-1, 1)
        a.set_xlabel("x")
        a.set_ylabel("y")
        a.set_zlabel("z")
        a.set_title(title, fontsize=8)
    fig.suptitle(
        "ch09 Fig 9.4 (rebuilt geometry): normalised thruster forces and moments", fontsize=9
    )
    return save_figure(fig, path)


def _bank_figure(runs: dict[str, Run], path: Path) -> Path:
    members = bank()
    fig = Figure(figsize=(9, 3.6))
    a, b = fig.subplots(1, 2)
    a.bar([m.name for m in members], [m.design.beta for m in members])
    a.set_ylabel("beta (H-inf bound w -> ε)")
    for i, m in enumerate(members):
        ev = m.design.certificate.eigenvalues.real
        b.plot(np.full(len(ev), i), -ev, "_", ms=10)
    b.set_yscale("log")
    b.axhline(ALPHA, color="r", lw=0.8, label=f"decay rate {ALPHA:g}")
    b.axhline(ALPHA_MAX, color="k", lw=0.8, label=f"speed limit {ALPHA_MAX:g}")
    b.set_xticks(range(len(members)), [m.name for m in members])
    b.set_ylabel("-Re eig(N) [1/s]")
    b.legend(fontsize=7)
    fig.suptitle("ch09 Theorem 1 bank: attenuation levels and observer modes", fontsize=9)
    return save_figure(fig, path)


def _allocation_figure(runs: dict[str, Run], path: Path) -> Path:
    """The Moore-Penrose duties of the nominal run against the admissible band [0, 1]."""
    run = runs["nominal"]
    duties = run["signals/tau_c"] @ np.linalg.pinv(P.thrust_matrix()[:3]).T
    fig = Figure(figsize=(9, 3.4))
    a = fig.subplots()
    cmap = matplotlib.colormaps["tab20"]
    for k in range(duties.shape[1]):
        a.plot(run.t, duties[:, k], lw=0.8, color=cmap(k), label=f"u{k + 1}")
    a.axhspan(0.0, 1.0, color="0.9", zorder=0, label="admissible [0, 1]")
    a.axhline(0.0, color="k", lw=0.6)
    a.set_ylim(min(-1e-4, 1.2 * duties.min()), max(1e-4, 1.2 * duties.max()))
    a.set_xlabel("t [s]")
    a.set_ylabel("Moore-Penrose duty [duty]")
    a.legend(fontsize=6, ncol=7, loc="upper right")
    fig.suptitle(
        "ch09 (9.13): pinv(M_T) of the nominal run's torque demand (negative: inadmissible)"
    )
    return save_figure(fig, path)


def _status_figure(text: Callable[[], str], title: str) -> Draw:
    def draw(runs: dict[str, Run], path: Path) -> Path:
        fig = Figure(figsize=(8, 2.2))
        a = fig.subplots()
        a.axis("off")
        a.text(0.02, 0.5, text(), fontsize=9, va="center", wrap=True)
        fig.suptitle(title, fontsize=9)
        return save_figure(fig, path)

    return draw


def _residual_figure(keys: tuple[str, ...], title: str) -> Draw:
    def draw(runs: dict[str, Run], path: Path) -> Path:
        fig = Figure(figsize=(10, 3.2 * len(keys)))
        axes = np.atleast_1d(fig.subplots(len(keys), 1, sharex=True))
        for a, key in zip(axes, keys):
            run = runs[key]
            for n in SETS:
                a.semilogy(run.t, run[f"signals/uio.norm_{n}"] + 1e-14, lw=0.8, label=n)
            a.axvspan(*WINDOW, color="0.9", label="J window")
            a.set_ylabel("||e_y,j|| [rad/s]")
            a.set_title(key, fontsize=8)
            a.legend(fontsize=7, ncol=8)
        axes[-1].set_xlabel("t [s]")
        fig.suptitle(title, fontsize=9)
        return save_figure(fig, path)

    return draw


def _calibration_figure(runs: dict[str, Run], path: Path) -> Path:
    mc = monte_carlo()
    fig = Figure(figsize=(8, 3.4))
    a = fig.subplots()
    cal = mc.calibration.sort_values("setting.seed")
    a.semilogy(cal["setting.seed"], cal["scenario.glr_max"], "o", label="fault-free runs: max g")
    a.axhline(mc.threshold, color="r", label=f"threshold h = {mc.threshold:.0f}")
    a.set_xlabel("calibration run (seed)")
    a.set_ylabel("GLR statistic")
    a.legend(fontsize=7)
    fig.suptitle("ch09 detector calibration on fault-free Monte Carlo runs", fontsize=9)
    return save_figure(fig, path)


def _mc_figure(kind: str, metric: str, label: str) -> Draw:
    def draw(runs: dict[str, Run], path: Path) -> Path:
        d = monte_carlo().faults
        d = d[d["setting.fault"] == kind]
        fig = Figure(figsize=(9, 3.6))
        a = fig.subplots()
        eff = d["scenario.effect"] >= EFFECT_MIN
        ok = d["scenario.correct"] == 1.0
        for mask, style, name in (
            (eff & ok, "o", "isolated correctly"),
            (eff & ~ok & (d["scenario.detected"] == 1.0), "x", "detected, wrong set"),
            (eff & (d["scenario.detected"] != 1.0), "v", "not detected"),
            (~eff, ".", "without effect"),
        ):
            y = (
                d.loc[mask, metric].fillna(0.0)
                if metric != "scenario.effect"
                else d.loc[mask, metric]
            )
            a.plot(d.loc[mask, "setting.thruster"], y, style, label=name)
        a.set_xlabel("faulty thruster")
        a.set_xticks(range(1, 13))
        a.set_ylabel(label)
        a.legend(fontsize=7)
        fig.suptitle(
            f"ch09 Monte Carlo, {kind.replace('_', ' ')}: {label} per thruster", fontsize=9
        )
        return save_figure(fig, path)

    return draw


describe(
    "ch09",
    "The source stops inside Section 4.2 (Theorem 4): no spacecraft data, thruster "
    "layout, detector settings or campaign result survive. The model parameters, the "
    "12-thruster geometry (built to have the directional properties of (9.16)-(9.18)), the "
    "UIO gain recovery, the substitute detector (Kalman innovations + GLR instead of the "
    "lost H-inf/H- filter) and the Monte Carlo study are this project's; the study runs "
    "as two campaigns (calibration, faults) whose folders and reports are under "
    "monte-carlo/ beside this report.",
)
for claim in (
    Claim(
        "9.4",
        "(9.16)-(9.18), Fig 9.4: thruster moment and force directions",
        "“MT1 = −MT4 , "
        "MT2 = −MT3 , MT5 ≈ MT12 , MT6 ≈ MT11 , MT7 ≈ MT10 , MT8 ≈ MT9 MF1 = MF2 = MF3 = MF4 "
        ", MF5 = −MF12 , MF6 = −MF11 , MF7 = −MF10 , MF8 = −MF9”",
        (),
        check_geometry,
        _geometry_figure,
        reconstructed=True,
        note="The geometry is this project's, built for these properties (README#g3).",
        where="(9.16)-(9.18), Fig 9.4",
        criterion="the printed equalities hold to 1e-12 and each pair's moments within 15°",
    ),
    Claim(
        "prop1",
        "Property 1 (9.44): the faults of the two thrusters of S14, S23 and of each "
        "S2-S5 pair cannot be isolated from the attitude model",
        "“it is thus impossible to distinguish a faulty thruster from another one, in a given "
        "set Sk , k = 2, . . . , 5, S14 and S23 , using a model-based solution based on the "
        "attitude model” ... “This gives the formal proof of the fault isolation problem.”",
        (),
        check_property1,
        _property1_figure,
        reconstructed=True,
        where="Section 3.4, Property 1, (9.44)",
        criterion=f"on the Padé-augmented model (9.38), every listed pair's two fault "
        f"signatures C̄(jωI - Ā)⁻¹K̄ have rank 1 (σ2/σ1 < {RANK_ONE:g}) at every "
        f"frequency",
        note="The premise |K_i| = |K_j| fails on this model, whose forces reach the sloshing "
        "masses; S14 and S23 are still exactly rank 1 (opposite moments), the S2-S5 pairs "
        "only nearly (their moments differ by a few degrees, README#g3).",
    ),
    Claim(
        "thm1",
        "Theorem 1: a UIO per set, decoupling its dominant direction, with an "
        "H-infinity bound on the rest",
        "the book prints no numerical result for the bank (Theorem 1 states its LMIs only)",
        (),
        check_bank,
        _bank_figure,
        reconstructed=True,
        note="Theorem 1 as printed with this project's normalisation X >= I, decay rate "
        "1e-3 and speed limit 20 1/s; gain recovery reconstructed (README#g4).",
        where="Theorem 1",
        criterion="all 7 LMIs optimal, decoupling below 1e-10, error eigenvalues in [-20, "
        "-1e-3] 1/s, beta < 10",
    ),
    Claim(
        "thm2",
        "Theorem 2 (9.60)-(9.61) as printed",
        "“Y − αI > 0 (9.61)”",
        (),
        check_theorem2,
        _status_figure(
            lambda: check_theorem2({}).measured,
            "ch09 Theorem 2: (9.61) is dimensionally impossible",
        ),
        note="README#g6; the decay-rate reading is an alternative, the bank uses Theorem 1.",
        where="Theorem 2, (9.60)-(9.61)",
        criterion="(9.61) is a well-defined matrix inequality that can be solved",
    ),
    Claim(
        "pade",
        "the UIOs designed on the Padé-augmented model (9.37)-(9.38)",
        "“it can be verified that the model of the chaser can be written according to ... (9.37)”",
        (),
        check_pade,
        _status_figure(lambda: check_pade({}).measured, "ch09 Padé-augmented design model"),
        note="Infeasible with and without this project's speed limit (a clean infeasibility "
        "certificate both times), so the limit is not what fails it; the bank filters "
        "the commands by the Padé model outside the observers instead (README#pade).",
        where="(9.37)-(9.38)",
        criterion="the S2 UIO LMIs feasible on the 43-state Padé-augmented model without a "
        "speed limit, as the book's Theorem 2 states them (the verdict under this "
        "project's speed limit is reported beside it)",
    ),
    Claim(
        "allocation",
        "the torque allocation is the Moore-Penrose inverse of M_T",
        "“M stands for the torque allocation unit that is modeled in this work, as the "
        "Moore-Penrose inverse of MT”",
        (("nominal", NOMINAL),),
        check_allocation,
        _allocation_figure,
        where="Section 4, Fig 9.5, (9.13)",
        criterion="the Moore-Penrose duties of the nominal run's torque demand all within [0, 1]",
    ),
    Claim(
        "detector",
        "the fault detector is the book's H-inf/H- filter with a GLR test",
        "“(i) A robust fault detector composed of a H∞ /H− dynamical filter F (s) associated "
        "with a generalized likelihood ratio (GLR) test for decision making”",
        (),
        check_detector,
        _status_figure(
            lambda: check_detector({}).measured, "ch09: the detector beside the UIO bank"
        ),
        note="The filter's design section is lost; a GLR on Kalman innovations takes its place "
        "(README#g15). Every detection row rests on that substitute.",
        where="Section 4, Fig 9.5",
        criterion="the detector run beside the bank is an H-inf/H- filter with a GLR test",
    ),
    Claim(
        "nominal",
        "fault-free, the UIO output errors stay at numerical level",
        None,
        (("nominal", NOMINAL),),
        check_nominal,
        _residual_figure(("nominal",), "ch09 fault-free residuals, nominal truth"),
        reconstructed=True,
        where="Section 4 (the design's purpose)",
        criterion="max ||e_y,j|| after 10 s < 1e-5 rad/s for every UIO",
    ),
    Claim(
        "isolation",
        "a fault leaves the UIO of its own set far below the others",
        None,
        tuple((f"{k} {kind}", sc) for (k, kind), sc in FAULTS.items()),
        check_pattern,
        _residual_figure(
            tuple(f"{k} {kind}" for k, kind in FAULTS),
            "ch09 residual patterns after a fault at 30 s (nominal truth)",
        ),
        reconstructed=True,
        note="Bounds of this project's acceptance check 7; each UIO decouples its set's "
        "dominant direction and attenuates the rest of a signature grid that moves B and "
        "M with the CoM (README#g19).",
        where="Section 4 (the bank's isolation logic)",
        criterion="every residual ratio below its bound (listed in the measured value)",
    ),
    Claim(
        "mc-false",
        NO_NUMBERS + "; false alarms of the detector",
        RESULT_CLAIM,
        (),
        check_false_alarms,
        _calibration_figure,
        reconstructed=True,
        note="The threshold is calibrated on 12 separate fault-free runs (1.5 x their "
        "maximum); the false alarms counted are those of the 72 fault runs before "
        "their fault.",
        where="Section 5 (lost)",
        criterion="no alarm before the fault in any of the 72 fault runs",
    ),
    Claim(
        "mc-open",
        NO_NUMBERS + "; stuck-open faults",
        RESULT_CLAIM,
        (),
        check_stuck_open,
        _mc_figure("stuck_open", "scenario.isolation_time", "isolation time [s]"),
        reconstructed=True,
        where="Section 5 (lost)",
        criterion="all detected, median delay < 0.5 s, all isolated to the right fine set, "
        "median isolation time < 1 s, max < 3 s",
    ),
    Claim(
        "mc-closed",
        NO_NUMBERS + "; stuck-closed faults",
        RESULT_CLAIM,
        (),
        check_stuck_closed,
        _mc_figure("stuck_closed", "scenario.delay", "detection delay [s]"),
        reconstructed=True,
        where="Section 5 (lost)",
        criterion=PARTIAL_CRITERION,
    ),
    Claim(
        "mc-loss",
        NO_NUMBERS + "; 50 % loss of thrust (added by this project)",
        None,
        (),
        check_loss,
        _mc_figure("loss", "scenario.effect", "fault effect (mean |Δu|)"),
        reconstructed=True,
        note="The book considers stuck-open and stuck-closed faults only "
        "(Section 3); a 50 % loss (0.1-0.3 N) is this project's harder case, judged by the "
        "stuck-closed row's criterion.",
        where="not in the book (added by this project)",
        criterion=PARTIAL_CRITERION,
    ),
):
    declare("ch09", claim)
