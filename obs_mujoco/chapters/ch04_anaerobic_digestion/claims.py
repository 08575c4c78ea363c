"""Claims ledger of chapter 4 (see README.md beside this file). The model is rebuilt
(README#g1-g3): rows about the figures are measured on it; the CO2 fractions are what its fitted
gas and feed parameters were chosen to give (``calibrated``)."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from ...claims import TOLERANCE, Claim, Outcome, declare, describe
from ...errors import SynthesisInfeasible
from ...figures import axis_label, save_figure
from ...run import Run
from ...scenario import Scenario
from ...synthesis import dmvt
from .model import (
    AM2,
    BOX_OBS,
    BOX_SF,
    C_OUT,
    K0_BOOK,
    K0_BOOK_SIM,
    L0_BOOK,
    L1_BOOK,
    RHO_MAX,
    RHO_MIN,
)
from .scenarios import BETA, MU_DESIGN, dmvt_model, theorem1, theorem2

S1, S1U = Scenario("ch04.s1"), Scenario("ch04.s1u")
S2, S3 = Scenario("ch04.s2"), Scenario("ch04.s3")
P = AM2()
#: the book figures' axis ranges (Figs 4.1-4.6, 4.8, 4.9) of S1
AXES_S1 = {
    "state/x1": (1.6, 3.0),
    "state/x2": (0.35, 0.75),
    "state/x3": (4.0, 18.0),
    "state/x4": (0.8, 1.8),
    "state/x5": (60.0, 280.0),
    "state/x6": (60.0, 280.0),
    "u/u1": (0.495, 0.525),
    "u/u2": (0.034, 0.044),
}
#: the H-infinity level each design prints, by the theorem whose LMI it is the level of (the
#: parallel design's controller, (4.48)-(4.51), repeats Theorem 1's LMIs)
BOOK_MU = {
    "Theorem 1 (4.28), S1": 0.5,
    "Theorem 2's controller (4.48), S2": 0.43,
    "Theorem 3 (4.56), S3": 0.48,
}
#: the larger levels Theorem 1 is tried at, to show where it becomes feasible
MU_LADDER = (1e3, 1e5, MU_DESIGN)
#: the simultaneous design's Young multiplier, "feasible for ... = 10" (Section 5.2.2)
EPS_BOOK = 10.0


def check_quality(runs: dict[str, Run]) -> Outcome:
    q, q0 = runs["S1"]["signals/truth.quality"][-1], runs["S1u"]["signals/truth.quality"][-1]
    return Outcome(
        f"CO2 fraction at 50 d: {100 * q:.2f} % controlled, {100 * q0:.2f} % uncontrolled",
        abs(q - 0.205) <= 0.002 and abs(q0 - 0.30) <= 0.003,
    )


def axis_excess(run: Run) -> dict[str, float]:
    """How far each signal leaves its book axis, as a fraction of the axis span (0: inside),
    from the first sample inside the axis on (the book's own x4(0), x6(0), u1(0), u2(0) lie
    outside their axes)."""
    out = {}
    for path, (lo, hi) in AXES_S1.items():
        x = run[path]
        inside = np.nonzero((x >= lo) & (x <= hi))[0]
        x = x[inside[0] :] if len(inside) else x
        out[path] = max(lo - x.min(), x.max() - hi, 0.0) / (hi - lo)
    return out


def check_axes(runs: dict[str, Run]) -> Outcome:
    ex = axis_excess(runs["S1"])
    worst = max(ex, key=lambda k: ex[k])
    return Outcome(
        f"largest excursion beyond a book axis: {worst} by {100 * ex[worst]:.1f} % of "
        f"the span; peaks x1 {runs['S1']['state/x1'].max():.2f} g/L, x3 "
        f"{runs['S1']['state/x3'].max():.1f} mmol/L",
        max(ex.values()) <= 0.05,
    )


def check_observer(runs: dict[str, Run]) -> Outcome:
    run = runs["S2"]
    X = run.stack("state", [f"x{i}" for i in range(1, 7)])
    rel = np.max(np.abs(X - run["signals/obs.x_hat"]) / np.abs(X), axis=1)
    below = run.t[np.nonzero(rel >= 0.01)[0][-1] + 1]
    track = np.max(
        np.abs(X - run.stack("r", [f"x{i}d" for i in range(1, 7)]))
        / run.stack("r", [f"x{i}d" for i in range(1, 7)]),
        axis=1,
    )
    return Outcome(
        f"relative estimation error < 1 % from {below:.1f} d; relative tracking error "
        f"{track[run.t >= 25].max():.4f} after 25 d",
        below <= 15 and track[run.t >= 25].max() <= 0.01,
    )


def check_effort(runs: dict[str, Run]) -> Outcome:
    a, b = runs["S2"], runs["S3"]
    pk = {k: (r["u/u1"][0], r["state/x1"].max(), r["state/x3"].max()) for k, r in runs.items()}
    return Outcome(
        f"u1(0), max x1, max x3: parallel {pk['S2'][0]:.3f}, {pk['S2'][1]:.2f}, "
        f"{pk['S2'][2]:.1f}; simultaneous {pk['S3'][0]:.3f}, {pk['S3'][1]:.2f}, "
        f"{pk['S3'][2]:.1f}",
        all(y > x for x, y in zip(pk["S2"], pk["S3"])) and b["u/u1"][0] > a["u/u1"][0],
    )


def check_domain(runs: dict[str, Run]) -> Outcome:
    rho = {k: r["u/u1"] + r["u/u2"] for k, r in runs.items()}
    lo, hi = min(r.min() for r in rho.values()), max(r.max() for r in rho.values())
    return Outcome(
        f"D = u1 + u2 within [{lo:.3f}, {hi:.3f}] 1/day in S1, S2, S3 (design range "
        f"[{RHO_MIN}, {RHO_MAX}])",
        lo >= RHO_MIN and hi <= RHO_MAX,
    )


def _level(theorem: str, mu: float) -> str:
    """ "verified" if the theorem's LMI holds at level mu on the rebuilt model, else the solver's
    status."""
    lo, hi = P.phi_bounds(BOX_SF)
    try:
        if theorem.startswith("Theorem 3"):
            dmvt.simultaneous(
                dmvt_model(P), lo, hi, P.phi_bounds(BOX_OBS)[1], (RHO_MIN, RHO_MAX), mu, EPS_BOOK
            )
        else:
            dmvt.state_feedback(dmvt_model(P), lo, hi, (RHO_MIN, RHO_MAX), mu)
    except SynthesisInfeasible as exc:
        return exc.status
    return "verified"


@lru_cache(maxsize=1)
def mu_attempts() -> dict[tuple[str, float], str]:
    """Each printed level on its own theorem, and Theorem 1 at larger levels: the outcome."""
    tried = [*BOOK_MU.items(), *(("Theorem 1 (4.28)", mu) for mu in MU_LADDER)]
    return {(theorem, mu): _level(theorem, mu) for theorem, mu in tried}


def check_mu(runs: dict[str, Run]) -> Outcome:
    tried = mu_attempts()
    text = "; ".join(
        f"{theorem} at mu = {mu:g}: {status}" for (theorem, mu), status in tried.items()
    )
    return Outcome(text, all(tried[k] == "verified" for k in BOOK_MU.items()))


def check_observer_lmi(runs: dict[str, Run]) -> Outcome:
    _, cert = theorem2(P)
    phi_hi = P.phi_bounds(BOX_OBS)[1]
    book = max(
        np.linalg.eigvals(P.A1 * rho - (L0_BOOK + rho * L1_BOOK) @ C_OUT).real.max()
        for rho in (RHO_MIN, RHO_MAX)
    )
    return Outcome(
        f"observer LMI at beta = {BETA}: {cert.solver} {cert.status}, verified; "
        f"slowest vertex error mode {cert.eigenvalues.real.max():.3f} 1/day over the "
        f"box (phi in [0, {phi_hi.max():.2f}]); the printed L0, L1 give "
        f"{book:.3f} at phi = 0",
        cert.eigenvalues.real.max() < 0 and book < 0,
    )


@lru_cache(maxsize=1)
def theorem2_at_printed() -> tuple[tuple[np.ndarray, np.ndarray], dmvt.Certificate] | str:
    """Theorem 2's observer LMI (4.43) at beta = 0.06 with the printed L0, L1 fixed (only Q and
    the multipliers sought), or the solver's status."""
    try:
        return dmvt.observer(
            dmvt_model(P),
            P.phi_bounds(BOX_OBS)[1],
            (RHO_MIN, RHO_MAX),
            BETA,
            name="Theorem 2 at the printed L0, L1",
            gains=(L0_BOOK, L1_BOOK),
        )
    except SynthesisInfeasible as exc:
        return exc.status


def check_theorem2_gains(runs: dict[str, Run]) -> Outcome:
    """The printed parallel L0, L1 (Section 5.2.1) against Theorem 2's LMI and its synthesis."""
    (L0, L1), _ = theorem2(P)
    own = (
        f"this project's synthesis (min |X|) gives max |L0| = {np.abs(L0).max():.3g}, max "
        f"|L1| = {np.abs(L1).max():.2g} (printed {np.abs(L0_BOOK).max():.4g}, "
        f"{np.abs(L1_BOOK).max():.4g})"
    )
    result = theorem2_at_printed()
    if isinstance(result, str):
        return Outcome(f"(4.43) at beta = {BETA} with the printed L0, L1: {result}; {own}", False)
    _, cert = result
    return Outcome(
        f"(4.43) at beta = {BETA} with the printed L0, L1: {cert.solver} "
        f"{cert.status}, verified; slowest vertex error mode "
        f"{cert.eigenvalues.real.max():.3f} 1/day; {own}",
        bool(cert.eigenvalues.real.max() < 0),
    )


def _theorem2_gains_figure(runs: dict[str, Run], path: Path) -> Path:
    (L0, L1), own = theorem2(P)
    fig = Figure(figsize=(8, 3.6))
    a, b = fig.subplots(1, 2)
    result = theorem2_at_printed()
    if not isinstance(result, str):
        eig = result[1].eigenvalues.ravel()
        a.plot(eig.real, eig.imag, ".", ms=4, label="printed L0, L1 (certified by (4.43))")
    a.plot(
        own.eigenvalues.real.ravel(),
        own.eigenvalues.imag.ravel(),
        "x",
        ms=4,
        label="this project's L0, L1",
    )
    a.axvline(-BETA / 2, color="r", lw=0.6, label="-beta/2")
    eigen_axes(a)
    a.set_title("error system, every (rho, phi) vertex", fontsize=8)
    a.legend(fontsize=6)
    names = ("L0", "L1")
    b.bar(np.arange(2) - 0.2, [np.abs(M).max() for M in (L0_BOOK, L1_BOOK)], 0.4, label="printed")
    b.bar(
        np.arange(2) + 0.2,
        [np.abs(M).max() + 1e-12 for M in (L0, L1)],
        0.4,
        label="this project (min |X|)",
    )
    b.set_yscale("log")
    b.set_xticks(range(2), names)
    b.set_ylabel("largest |entry| [1/day, state per output units]", fontsize=7)
    b.set_ylim(1e-10, 1e6)
    b.legend(fontsize=7)
    fig.suptitle(
        "ch04 Section 5.2.1: the printed parallel observer gains and Theorem 2 at beta = 0.06"
    )
    return save_figure(fig, path)


@lru_cache(maxsize=1)
def theorem3() -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray], dmvt.Certificate] | str:
    """Theorem 3 at eps = 10 (the book's value) and mu = 1e6, or the solver's status."""
    lo, hi = P.phi_bounds(BOX_SF)
    try:
        return dmvt.simultaneous(
            dmvt_model(P), lo, hi, P.phi_bounds(BOX_OBS)[1], (RHO_MIN, RHO_MAX), MU_DESIGN, EPS_BOOK
        )
    except SynthesisInfeasible as exc:
        return exc.status


def check_simultaneous(runs: dict[str, Run]) -> Outcome:
    result = theorem3()
    if isinstance(result, str):
        return Outcome(f"Theorem 3 (eps = 10): {result}", False)
    (K, L0, L1), cert = result
    text, close = against_printed(K, K0_BOOK_SIM)
    return Outcome(
        f"Theorem 3 (eps = 10): {cert.status}, verified, {text}; L0 = 0 to "
        f"{np.abs(L0).max():.0e}, max |L1| = {np.abs(L1).max():.0f}",
        close,
    )


def against_printed(K: np.ndarray, printed: np.ndarray) -> tuple[str, bool]:
    """A synthesised gain against the printed one: K(1,4) and the largest difference, close
    when that is within :data:`~obs_mujoco.claims.TOLERANCE` of the printed gain's largest
    entry."""
    gap = float(np.max(np.abs(K - printed)))
    return (
        f"K(1,4) = {K[0, 3]:.4f} (printed {printed[0, 3]}), max |K - K0_printed| = {gap:.3f}",
        gap <= TOLERANCE * float(np.abs(printed).max()),
    )


def check_theorem1_gains(runs: dict[str, Run]) -> Outcome:
    """Theorem 1's synthesis against the printed K0 of Sections 5.1 and 5.2.1 (solved at this
    project's mu, the book's being infeasible here, README#g11)."""
    K, cert = theorem1(P)
    text, close = against_printed(K, K0_BOOK)
    return Outcome(f"Theorem 1 (mu = {MU_DESIGN:g}): {cert.status}, verified, {text}", close)


def check_eps10(runs: dict[str, Run]) -> Outcome:
    """Theorem 3's LMIs (4.57) at the book's eps = 10: solved and verified at the returned
    point (:func:`theorem3` raises otherwise), every vertex eigenvalue stable."""
    result = theorem3()
    if isinstance(result, str):
        return Outcome(f"Theorem 3 at eps = 10: {result}", False)
    _, cert = result
    slowest = float(np.max(np.real(cert.eigenvalues)))
    return Outcome(
        f"Theorem 3 at eps = 10: {cert.solver} {cert.status}, verified at the "
        f"returned point; slowest vertex eigenvalue {slowest:.3g} 1/day",
        slowest < 0,
    )


# ------------------------------------------------------------------------------ figures
def eigen_axes(ax: Axes) -> None:
    """A complex plane of eigenvalues in 1/day, the real axis symmetric-log (slow and fast
    modes together)."""
    ax.set_xscale("symlog", linthresh=0.1)
    ax.set_xlabel("Re [1/day]")
    ax.set_ylabel("Im [1/day]")


def _eps10_figure(runs: dict[str, Run], path: Path) -> Path:
    fig = Figure(figsize=(6, 3.5))
    a = fig.subplots()
    result = theorem3()
    if not isinstance(result, str):
        eig = np.asarray(result[1].eigenvalues).ravel()
        a.plot(eig.real, eig.imag, ".", ms=3, label="Theorem 3 (eps = 10), all vertices")
    a.axvline(0, color="k", lw=0.6, label="stability boundary")
    eigen_axes(a)
    a.legend(fontsize=7)
    fig.suptitle("ch04: the simultaneous design's LMIs (4.57) at the book's eps = 10")
    return save_figure(fig, path)


def _states_figure(runs: dict[str, Run], path: Path) -> Path:
    run, base = runs["S1"], runs.get("S1u")
    fig = Figure(figsize=(9, 9))
    axes = fig.subplots(4, 2, sharex=True).ravel()
    for a, (p, (lo, hi)) in zip(axes, AXES_S1.items()):
        a.plot(run.t, run[p], lw=0.9, label="controlled (book K0)")
        if base is not None:
            a.plot(base.t, base[p], lw=0.8, label="uncontrolled")
        if p.startswith("state/"):
            a.axhline(run[f"r/{p[6:]}d"][0], color="k", ls="--", lw=0.7, label="reference")
        a.axhspan(lo, hi, color="0.9", zorder=0, label="book axis range")
        a.set_ylabel(axis_label(run, p), fontsize=8)
        a.legend(fontsize=6)
    for a in axes[-2:]:
        a.set_xlabel("t [day]")
    fig.suptitle("ch04 S1 (rebuilt model): Figs 4.1-4.6, 4.8, 4.9 with the book's axis ranges")
    return save_figure(fig, path)


def _quality_figure(runs: dict[str, Run], path: Path) -> Path:
    fig = Figure(figsize=(8, 3.5))
    a = fig.subplots()
    for key, label in (("S1", "controlled"), ("S1u", "uncontrolled")):
        a.plot(runs[key].t, 100 * runs[key]["signals/truth.quality"], label=label)
    for v, label in ((20.5, "book: 20.5 %"), (30.0, "book: 30 %")):
        a.axhline(v, color="k", ls=":", lw=0.8)
        a.annotate(label, (45, v), fontsize=7, va="bottom")
    a.set_ylim(15, 35)
    a.set_ylabel("CO2 in the biogas [%]")
    a.set_xlabel("t [day]")
    a.legend(fontsize=7)
    fig.suptitle("ch04 Fig 4.7: CO2 fraction (the t = 0 spike of 87 % is clipped)")
    return save_figure(fig, path)


def _observer_figure(runs: dict[str, Run], path: Path) -> Path:
    run = runs["S2"]
    X = run.stack("state", [f"x{i}" for i in range(1, 7)])
    rel = np.abs(X - run["signals/obs.x_hat"]) / np.abs(X)
    fig = Figure(figsize=(8, 4))
    a = fig.subplots()
    for i in range(6):
        a.semilogy(run.t, rel[:, i] + 1e-12, lw=0.8, label=f"x{i + 1}")
    a.axhline(0.01, color="r", lw=0.8, label="1 %")
    a.axvline(15, color="k", ls=":", lw=0.8, label="15 d")
    a.set_ylabel("|x - x̂| / |x|")
    a.set_xlabel("t [day]")
    a.legend(fontsize=7, ncol=4)
    fig.suptitle("ch04 S2 (parallel design, printed gains): relative estimation error")
    return save_figure(fig, path)


def _effort_figure(runs: dict[str, Run], path: Path) -> Path:
    fig = Figure(figsize=(8, 6))
    axes = fig.subplots(2, 2, sharex=True).ravel()
    for a, p in zip(axes, ("u/u1", "u/u2", "state/x1", "state/x3")):
        for key, label in (("S2", "parallel"), ("S3", "simultaneous")):
            a.plot(runs[key].t, runs[key][p], lw=0.9, label=label)
        a.set_ylabel(axis_label(runs["S2"], p), fontsize=8)
        a.set_xlim(0, 15)
        a.legend(fontsize=7)
    for a in axes[-2:]:
        a.set_xlabel("t [day]")
    fig.suptitle("ch04 Figs 4.27-4.30: parallel against simultaneous design (first 15 days)")
    return save_figure(fig, path)


def _domain_figure(runs: dict[str, Run], path: Path) -> Path:
    fig = Figure(figsize=(8, 3.5))
    a = fig.subplots()
    for key, run in runs.items():
        a.plot(run.t, run["u/u1"] + run["u/u2"], lw=0.9, label=key)
    a.axhspan(RHO_MIN, RHO_MAX, color="0.92", zorder=0, label="design range [0.1, 0.8]")
    a.set_ylim(0, 0.9)
    a.set_ylabel("D = u1 + u2 [1/day]")
    a.set_xlabel("t [day]")
    a.legend(fontsize=7)
    fig.suptitle("ch04: the total dilution rate stays in the LPV design range")
    return save_figure(fig, path)


def _mu_figure(runs: dict[str, Run], path: Path) -> Path:
    tried = mu_attempts()
    fig = Figure(figsize=(8, 3.6))
    a = fig.subplots()
    rows = list(tried)
    for y, key in enumerate(rows):
        verified = tried[key] == "verified"
        a.semilogx(key[1], y, "o" if verified else "x", ms=8, color="C2" if verified else "r")
        a.annotate(
            tried[key]
            if len(tried[key]) < 30
            else "rejected: the LMI is violated at the returned point",
            (key[1], y),
            textcoords="offset points",
            xytext=(8, -3),
            fontsize=6,
        )
    a.set_yticks(
        range(len(rows)),
        [f"{t}{' (book)' if (t, m) in BOOK_MU.items() else ''}" for t, m in rows],
        fontsize=7,
    )
    a.set_xlim(0.1, 1e8)
    a.set_xlabel("H-infinity level mu [1] (o verified, x no verified solution)")
    fig.suptitle("ch04: the book's mu on its own theorem, and Theorem 1 at larger levels")
    return save_figure(fig, path)


def _lmi_figure(runs: dict[str, Run], path: Path) -> Path:
    _, cert = theorem2(P)
    _, c1 = theorem1(P)
    fig = Figure(figsize=(8, 3.5))
    a, b = fig.subplots(1, 2)
    a.plot(c1.eigenvalues.real.ravel(), c1.eigenvalues.imag.ravel(), ".", ms=3)
    a.set_title("Theorem 1 closed loop, all vertices", fontsize=8)
    b.plot(
        cert.eigenvalues.real.ravel(),
        cert.eigenvalues.imag.ravel(),
        ".",
        ms=3,
        label="synthesised L",
    )
    b.axvline(-BETA / 2, color="r", lw=0.6, label="-beta/2")
    b.set_title("Theorem 2 error system, all vertices", fontsize=8)
    for ax in (a, b):
        eigen_axes(ax)
    b.legend(fontsize=7)
    fig.suptitle("ch04: vertex eigenvalues of the verified syntheses")
    return save_figure(fig, path)


def _gains_figure(
    printed: np.ndarray, synthesised: np.ndarray | None, what: str, path: Path
) -> Path:
    """Both rows of a printed gain against the synthesised one, per state."""
    fig = Figure(figsize=(8, 4.6))
    axes = fig.subplots(2, 1, sharex=True)
    idx = np.arange(6)
    for row, a in enumerate(axes):
        a.bar(idx - 0.2, printed[row], 0.4, label=f"printed, row {row + 1}")
        if synthesised is not None:
            a.bar(idx + 0.2, synthesised[row], 0.4, label=f"synthesised here, row {row + 1}")
        a.set_ylabel("gain [(1/day) per state unit]", fontsize=8)
        a.legend(fontsize=7)
    axes[-1].set_xticks(idx, [f"x{i + 1}" for i in idx])
    fig.suptitle(f"ch04: {what}, printed against synthesised")
    return save_figure(fig, path)


def _simultaneous_figure(runs: dict[str, Run], path: Path) -> Path:
    result = theorem3()
    return _gains_figure(
        K0_BOOK_SIM,
        None if isinstance(result, str) else result[0][0],
        "the simultaneous design's K0 (Theorem 3)",
        path,
    )


def _theorem1_figure(runs: dict[str, Run], path: Path) -> Path:
    return _gains_figure(K0_BOOK, theorem1(P)[0], "the state-feedback K0 (Theorem 1)", path)


describe(
    "ch04",
    "The model section of the chapter is lost (the text starts in Theorem 1): the "
    "AM2 two-step model and its parameters are this project's reconstruction, two of them "
    "fitted to the book's CO2 fractions (README#g1-g3). Book gains as printed; the printed "
    "simultaneous-design observer gains are unusable, so S3 uses the parallel observer "
    "(README#g13). Time in days, LSODA between samples of 0.025 day.",
)
for claim in (
    Claim(
        "4.7",
        "the biogas quality is enhanced from 30 % to 20.5 % of CO2",
        "“the biogas quality is enhanced from 30% to 20.5% of the countenance of CO2 gas”",
        (("S1", S1), ("S1u", S1U)),
        check_quality,
        _quality_figure,
        calibrated=True,
        where="Section 5.1, on Fig 4.7",
        criterion="CO2 fraction at 50 d within 0.2 points of 20.5 % (controlled) and 0.3 "
        "points of 30 % (uncontrolled), the figures' reading",
        note="KH and Zin1 of the rebuilt model were chosen so that the reference gives 20.5 % "
        "and the uncontrolled digester 30 % (README#g3).",
    ),
    Claim(
        "4.1-4.9",
        "S1 trajectories and inputs within the figures' axis ranges",
        "no number in the text; the figures' axes read x1 1.6-3.0, x3 4-18, u1 0.495-0.525, "
        "u2 0.034-0.044, ...",
        (("S1", S1), ("S1u", S1U)),
        check_axes,
        _states_figure,
        where="Figs 4.1-4.9",
        criterion="every trajectory inside its axis up to 5 % of the span (one-sided: it "
        "finds a trajectory that leaves the book's plotted range, not one whose "
        "shape differs inside it)",
        note="x4(0) = 0.7, x6(0) = 55, u1(0) = 0.527 and u2(0) = 0.034 are the book's own "
        "initial values, just outside their axes.",
    ),
    Claim(
        "4.10-4.17",
        "the observer-based tracking (parallel design) converges",
        "“the observer is converging to the simulated ... state of the system and the "
        "closed-loop system tracks the desired reference trajectory”",
        (("S2", S2),),
        check_observer,
        _observer_figure,
        where="Section 5.2.1, Figs 4.10-4.17",
        criterion="relative estimation error below 1 % from at most 15 d and relative "
        "tracking error at most 1 % after 25 d",
    ),
    Claim(
        "4.27-4.30",
        "the simultaneous design's controller (its printed K0, with the parallel "
        "observer) needs more control effort at first and gives higher peaks",
        "“more control efforts are required by the simultaneous design ... and "
        "higher picks are obtained for the state reconstruction”",
        (("S2", S2), ("S3", S3)),
        check_effort,
        _effort_figure,
        where="Section 5.2.2, Figs 4.27-4.30",
        reconstructed=True,
        note="A hybrid: the printed simultaneous K0 with the parallel design's observer, since "
        "no reading of the printed simultaneous L0, L1 gives a stable estimation error "
        "(README#g13). The book credits the extra effort to both the observer and the "
        "controller gains; this row tests the controller's share only.",
        criterion="u1(0), max x1 and max x3 all larger with the simultaneous design",
    ),
    Claim(
        "domain",
        "the dilution rates stay in their acceptable domain",
        "“the dilution rate of the system changes smoothly and remains in its acceptable "
        "domain of variation”",
        (("S1", S1), ("S2", S2), ("S3", S3)),
        check_domain,
        _domain_figure,
        where="Section 5.1",
        criterion="D = u1 + u2 within the design range [rho_min, rho_max] in S1, S2, S3",
    ),
    Claim(
        "mu",
        "the H-infinity levels attained",
        "“μ = 0.5” (S1), “μ = 0.43” (S2), “μ = 0.48” (S3)",
        (),
        check_mu,
        _mu_figure,
        where="Sections 5.1, 5.2.1, 5.2.2 (Theorems 1-3)",
        criterion="each printed level verified (solver optimal, certificate checked) on its "
        "own theorem: Theorem 1 at 0.5, the parallel design's controller (4.48), "
        "Theorem 1's LMIs, at 0.43, Theorem 3 at 0.48 with eps = 10",
        note="The slow bacteria modes (about alpha rho_min = 0.05 1/day) make the open-loop "
        "H-infinity norm from the scheduling mismatch to the error of order 1e7; the book's "
        "levels would need every closed-loop mode faster than about 1.4 1/day with inputs "
        "that do not act on X1, X2 (README#g11).",
    ),
    Claim(
        "Thm2",
        "the observer LMI is feasible for beta = 0.06 and the error converges",
        "“found to be feasible for β = 0.06”",
        (),
        check_observer_lmi,
        _lmi_figure,
        where="Section 5.2.1 (Theorem 2)",
        criterion="the LMI solved and verified at beta = 0.06, with every error eigenvalue in "
        "the left half-plane",
    ),
    Claim(
        "thm2-gains",
        "the printed parallel observer gains L0, L1 are Theorem 2's",
        "“K1 = 0, μ = 0.43, and the following observer parameters” L0 with “77.0743”, L1 with "
        "“120.7145”",
        (),
        check_theorem2_gains,
        _theorem2_gains_figure,
        where="Section 5.2.1 (Theorem 2)",
        criterion="(4.43) at beta = 0.06 holds with the printed L0, L1 fixed (Q and the "
        "multipliers sought), verified, every vertex error eigenvalue in the left "
        "half-plane",
        note="The LMI does not fix the gains: this project's minimum-norm synthesis "
        "certifies gains about 100 times smaller, and the book states no objective.",
    ),
    Claim(
        "thm1-gains",
        "Theorem 1's synthesis gives the printed state-feedback K0",
        "K0 printed with “0.0722 −0.0209” (its x4 column; K0(1,4) = 0.0722)",
        (),
        check_theorem1_gains,
        _theorem1_figure,
        where="Sections 5.1, 5.2.1 (Theorem 1)",
        criterion=f"Theorem 1 verified with a K0 within {TOLERANCE:.0%} (of its largest "
        f"entry) of the printed one",
        note="Solved at this project's mu, the book's mu = 0.5 being infeasible with this "
        "model (row mu, README#g11); the printed K0 is what ch04.s1 and ch04.s2 run.",
    ),
    Claim(
        "eps10",
        "the simultaneous design's LMIs are feasible at the book's eps",
        "“found the LMI conditions (4.57) feasible for ... = 10” (the symbol, ε, is lost in "
        "the text)",
        (),
        check_eps10,
        _eps10_figure,
        where="Section 5.2.2 (Theorem 3)",
        criterion="Theorem 3 solved at eps = 10 and verified at the returned point, every "
        "vertex eigenvalue in the left half-plane",
    ),
    Claim(
        "sim-gains",
        "the simultaneous design's printed gains",
        "K0 printed with “0.1989 −0.0571” in "
        "its first two rows (K0(1,4) = 0.1989); L0, L1 with entries such as “77,611”, "
        "“81,081”, “−82,473”",
        (),
        check_simultaneous,
        _simultaneous_figure,
        where="Section 5.2.2",
        criterion=f"Theorem 3 verified with a K0 within {TOLERANCE:.0%} (of its largest "
        f"entry) of the printed one",
        note="No reading of the printed simultaneous L0, L1 gives a stable estimation error "
        "with this model (README#g13). Theorem 3 here is feasible and verified, with "
        "L(rho) = rho L1 (L0 = 0, L1 of the size of the printed parallel L1) and a K close "
        "to Theorem 1's, not the printed simultaneous one.",
    ),
):
    declare("ch04", claim)
