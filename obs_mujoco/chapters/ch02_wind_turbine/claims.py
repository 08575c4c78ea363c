"""Claims ledger of chapter 2 (see README.md beside this file). The turbine model and the TS grid
are this project's (README#g1, #g7); the grid was chosen to reproduce Table 2.1, so those rows are
``calibrated``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ...claims import Check, Claim, Draw, Outcome, declare, describe
from ...figures import save_figure
from ...run import Run
from ...scenario import Scenario
from . import design
from .model import RPM, ts_model

STEP_UP, STEP_DOWN = 20.0, 80.0
#: a design change of the settling time larger than this fraction is "significant" (Fig 2.11)
SIGNIFICANT = 0.2
#: a pitch has settled once it stays within this fraction of the pitch step it makes
PITCH_BAND = 0.02
#: "well above the desired damping ratio" D = 0.7 (Section 4.4.1): at least 0.1 above it
WELL_ABOVE_D = 0.8
BAND = 0.05 / RPM  # 0.05 rpm in rad/s
#: a number agrees with the book's printed one within this fraction
TOLERANCE = 0.10


def sc(controller: str, design_: str = "nominal", **settings: Any) -> Scenario:
    return Scenario.make(
        "ch02.s1",
        controller,
        {"design": design_, **settings} if controller != "gs_pi" else settings,
    )


S1 = {"tsv": sc("ts_v_obs"), "tsi": sc("ts_i"), "pi": sc("gs_pi")}
DESIGN_RUNS = {f"{c}_{d}": sc(c, d) for c in ("ts_v_obs", "ts_i") for d in design.DESIGNS}
LITERAL = sc("ts_v_obs", wind_model="literal")


def settling_after(run: Run, t0: float, t1: float) -> float:
    """Time after t0 from which |dw| stays below 0.05 rpm until t1 (s)."""
    inside = (run.t >= t0) & (run.t < t1)
    bad = np.nonzero(np.abs(run["state/w"][inside] - run["state/w"][0]) > BAND)[0]
    return 0.0 if len(bad) == 0 else float(run.t[inside][bad[-1]] - t0)


def overspeed(run: Run) -> float:
    """Peak rotor speed above rated after the up-step (rpm)."""
    inside = (run.t >= STEP_UP) & (run.t < STEP_DOWN)
    return float((run["state/w"][inside] - run["state/w"][0]).max() * RPM)


def estimate_time(run: Run, band: float = 0.1) -> float:
    """Time after the up-step from which |v̂ - v| < band until the down-step (s)."""
    inside = (run.t >= STEP_UP) & (run.t < STEP_DOWN)
    err = np.abs(run["signals/obs.v_hat"] - run["w/v"])[inside]
    bad = np.nonzero(err >= band)[0]
    return 0.0 if len(bad) == 0 else float(run.t[inside][bad[-1]] - STEP_UP)


def integral_dip(run: Run) -> float:
    """Fig 2.10: within 3 s after the up-step, the fall of the TS-I integral part after its first
    local maximum (deg; 0 if it only rises)."""
    inside = (run.t >= STEP_UP) & (run.t <= STEP_UP + 3)
    x = np.degrees(run["signals/beta_int"][inside])
    peaks = np.nonzero((x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:]))[0]
    return 0.0 if len(peaks) == 0 else float(x[peaks[0] + 1] - x[peaks[0] + 1 :].min())


def check_gamma(loop: str) -> Check:
    def check(runs: dict[str, Run]) -> Outcome:
        got = {d: design.control(loop, d)["gamma"] for d in design.DESIGNS}
        rel = {d: got[d] / design.BOOK_GAMMA[loop][d] - 1 for d in design.DESIGNS}
        return Outcome(
            "; ".join(f"{d}: {got[d]:.4f} ({100 * rel[d]:+.1f} %)" for d in design.DESIGNS),
            max(map(abs, rel.values())) <= TOLERANCE,
        )

    return check


def check_eps(runs: dict[str, Run]) -> Outcome:
    res = {d: design.book_eps(d) for d in design.DESIGNS}
    eps = {d: design.eps_max(d) for d in design.DESIGNS}
    return Outcome(
        "eps = 42: "
        + ", ".join(f"{d} {'feasible' if r['feasible'] else r['status']}" for d, r in res.items())
        + "; largest feasible eps: "
        + ", ".join(f"{d} {e:.3f}" for d, e in eps.items()),
        all(r["feasible"] for r in res.values()),
    )


#: the norms (2.44)'s margin could be taken in: ord of numpy.linalg.norm -> its name
NORMS = {1: "1", 2: "2", np.inf: "∞"}


def norm_ratios() -> dict[tuple[str, str], float]:
    """||x_max||_p / ||e_max||_q for p, q in NORMS: the margin ε of (2.44), ||x|| <= ε ||e||."""
    return {
        (NORMS[p], NORMS[q]): float(
            np.linalg.norm(design.X_MAX, p) / np.linalg.norm(design.E_MAX, q)
        )
        for p in NORMS
        for q in NORMS
    }


def check_eps_derivation(runs: dict[str, Run]) -> Outcome:
    """ε of (2.44) from x_max and e_max (Section 4.3): the printed (2.44) takes 2-norms."""
    r = norm_ratios()
    own = r[("2", "2")]
    near = {k: v for k, v in r.items() if abs(v / design.BOOK_EPS - 1) <= TOLERANCE}
    closest = min(r, key=lambda k: abs(r[k] / design.BOOK_EPS - 1))
    return Outcome(
        f"||x_max||₂/||e_max||₂ = {own:.1f} ({own / design.BOOK_EPS - 1:+.0%} against 42); "
        f"over the 1-, 2- and ∞-norms {len(near)} of {len(r)} ratios within "
        f"{TOLERANCE:.0%} of 42, the closest ||x_max||_{closest[0]}/||e_max||_"
        f"{closest[1]} = {r[closest]:.1f}",
        abs(own / design.BOOK_EPS - 1) <= TOLERANCE,
    )


def iss_input(run: Run) -> np.ndarray:
    """Remark 3's bounded input of TS-v&obs, δ = Σ h_j(v̂) β_0,j - Σ h_i(v) β_0,i (rad): the
    feedforward's mismatch from the wind estimate."""
    ts = ts_model()
    return np.array(
        [
            ts.weights(vh) @ ts.beta0 - ts.weights(v) @ ts.beta0
            for vh, v in zip(run["signals/obs.v_hat"], run["w/v"])
        ]
    )


#: the end of a wind level over which stationary values are taken (s before the next step)
LEVEL_END = 5.0
#: "decreases": the ISS input ends below this fraction of its peak after the step (Remark 3)
DECAYED = 0.01


def level_ends(run: Run) -> dict[str, np.ndarray]:
    """The samples of the last LEVEL_END s before each wind step and before the end."""
    return {
        f"{t - LEVEL_END:g}-{t:g} s": (run.t >= t - LEVEL_END) & (run.t < t)
        for t in (STEP_UP, STEP_DOWN, run.t[-1] + run.t[1] - run.t[0])
    }


def check_offset(runs: dict[str, Run]) -> Outcome:
    """Remark 3: TS-v&obs's ISS input decays as v̂ converges; TS-I's integral state keeps an
    offset, its integral part holding the stationary pitch."""
    d = np.degrees(np.abs(iss_input(runs["tsv"])))
    after = (runs["tsv"].t >= STEP_UP) & (runs["tsv"].t < STEP_DOWN)
    peak, end = (
        d[after].max(),
        d[level_ends(runs["tsv"])[f"{STEP_DOWN - LEVEL_END:g}-{STEP_DOWN:g} s"]].max(),
    )
    tsi = runs["tsi"]
    held = {
        k: (
            float(tsi["signals/x_I"][m].mean()),
            float(np.abs(tsi["signals/beta_int"][m] / tsi["state/beta"][m] - 1).max()),
        )
        for k, m in level_ends(tsi).items()
    }
    return Outcome(
        f"TS-v&obs |δ|: peak {peak:.2f} deg after the up-step, at most {end:.1e} deg "
        f"before the down-step; TS-I x_I at the end of each level "
        + ", ".join(f"{x:.3f} rad·s" for x, _ in held.values())
        + f", its integral part within {max(e for _, e in held.values()):.1e} of the "
        f"pitch",
        end <= DECAYED * peak and all(x != 0 and e <= DECAYED for x, e in held.values()),
    )


def _offset_figure(runs: dict[str, Run], path: Path) -> Path:
    fig = Figure(figsize=(8, 5))
    top, bottom = fig.subplots(2, 1, sharex=True)
    tsv, tsi = runs["tsv"], runs["tsi"]
    top.semilogy(
        tsv.t,
        np.degrees(np.abs(iss_input(tsv))) + 1e-12,
        lw=0.9,
        label="TS-v&obs |δ| = |Σ h_j(v̂) β_0,j - Σ h_i(v) β_0,i|",
    )
    after = (tsv.t >= STEP_UP) & (tsv.t < STEP_DOWN)
    top.axhline(
        DECAYED * np.degrees(np.abs(iss_input(tsv)))[after].max(),
        color="r",
        ls="--",
        lw=0.8,
        label=f"criterion: {DECAYED:.0%} of the peak after the up-step",
    )
    top.set_ylabel("ISS input [deg]")
    top.set_ylim(1e-12, 10)
    bottom.plot(tsi.t, np.degrees(tsi["signals/beta_int"]), lw=0.9, label="TS-I integral part")
    bottom.plot(tsi.t, np.degrees(tsi["state/beta"]), "k--", lw=0.7, label="pitch")
    bottom.set_ylabel("pitch [deg]")
    bottom.set_xlabel("time [s]")
    for a in (top, bottom):
        for k, m in level_ends(tsi).items():
            a.axvspan(
                tsi.t[m][0],
                tsi.t[m][-1],
                color="0.85",
                lw=0,
                label="stationary windows" if k.startswith(f"{STEP_UP - LEVEL_END:g}-") else None,
            )
        a.legend(fontsize=7, loc="upper right")
    fig.suptitle(
        "ch02 Remark 3 (S1): the TS-v&obs ISS input decays, the TS-I integrator holds the pitch",
        fontsize=9,
    )
    return save_figure(fig, path)


def _eps_derivation_figure(runs: dict[str, Run], path: Path) -> Path:
    r = norm_ratios()
    fig = Figure(figsize=(7, 3.4))
    a = fig.subplots()
    x = np.arange(len(r))
    a.bar(
        x,
        list(r.values()),
        0.6,
        color=["C1" if k == ("2", "2") else "C0" for k in r],
        label="||x_max||_p / ||e_max||_q (orange: the 2-norms of (2.44))",
    )
    a.axhline(design.BOOK_EPS, color="r", lw=0.8, label="book: ε ≈ 42")
    a.axhspan(
        design.BOOK_EPS * (1 - TOLERANCE),
        design.BOOK_EPS * (1 + TOLERANCE),
        color="r",
        alpha=0.1,
        lw=0,
        label=f"± {TOLERANCE:.0%}",
    )
    a.set_xticks(x, [f"p={p}, q={q}" for p, q in r], fontsize=7)
    a.set_ylabel("ε [1]")
    a.set_ylim(0, 100)
    a.legend(fontsize=7, loc="upper left", ncol=2)
    fig.suptitle(
        "ch02 Section 4.3: ε from x_max = [1.5 rad/s, 35 m/s], e_max = [0.5 rad/s, 0.5 m/s]",
        fontsize=9,
    )
    return save_figure(fig, path)


def moved(poles: np.ndarray, first: np.ndarray) -> float:
    """How far the gain optimisation moved a loop's poles: the largest displacement of the sorted
    poles, relative to the largest pole magnitude."""
    a, b = np.sort_complex(np.asarray(poles)), np.sort_complex(np.asarray(first))
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def damping(poles: np.ndarray) -> float:
    """The smallest damping ratio -Re(p)/|p| of a loop's poles."""
    p = np.asarray(poles)
    return float(np.min(-p.real / np.abs(p)))


def check_poles(runs: dict[str, Run]) -> Outcome:
    """Fig 2.8's text: the optimisation moves the TS-obs poles most, toward the minimum decay
    rate alpha, and changes TS-v and TS-I little."""
    parts, ok = [], True
    for d in design.DESIGNS:
        v, i = (
            moved(c["poles"], c["first_poles"])
            for c in (design.control(loop, d) for loop in ("ts_v", "ts_i"))
        )
        o = design.observer(d)
        obs = moved(o["poles"], o["first_poles"])
        before, after = (float(np.max(np.asarray(x).real)) for x in (o["first_poles"], o["poles"]))
        alpha = -design.ALPHA_OBS[d]
        ok &= obs > max(v, i) and abs(after - alpha) < abs(before - alpha)
        parts.append(
            f"{d}: moved TS-obs {obs:.3f}, TS-v {v:.3f}, TS-I {i:.3f}; slowest TS-obs "
            f"pole {before:.3f} -> {after:.3f} (-alpha = {alpha:g}) 1/s"
        )
    return Outcome("; ".join(parts), ok)


def check_damping(runs: dict[str, Run]) -> Outcome:
    """Section 4.4.1: the damping ratios are well above D = 0.7, and gamma decreases from the
    slow to the fast design."""
    zeta = {
        (loop, d): damping(design.control(loop, d)["poles"])
        for loop in ("ts_v", "ts_i")
        for d in design.DESIGNS
    }
    gamma = {
        loop: [design.control(loop, d)["gamma"] for d in design.DESIGNS]
        for loop in ("ts_v", "ts_i")
    }
    decreasing = all(g[0] > g[1] > g[2] for g in gamma.values())
    text = "; ".join(
        f"{loop}: smallest damping ratio "
        + ", ".join(f"{zeta[(loop, d)]:.3f}" for d in design.DESIGNS)
        + " (slow / nominal / fast), gamma "
        + " > ".join(f"{g:.4f}" for g in gamma[loop])
        for loop in ("ts_v", "ts_i")
    )
    return Outcome(text, decreasing and min(zeta.values()) >= WELL_ABOVE_D)


def check_estimate(runs: dict[str, Run]) -> Outcome:
    t = estimate_time(runs["tsv"])
    return Outcome(f"|v̂ - v| < 0.1 m/s from {t:.1f} s after the up-step", t <= 11.0)


def pitch_settling(run: Run) -> float:
    """Time after the up-step from which the pitch stays within :data:`PITCH_BAND` of the pitch
    step it makes (its value just before the down-step against the one before the up-step)."""
    beta = run["state/beta"]
    inside = (run.t >= STEP_UP) & (run.t < STEP_DOWN)
    final, start = beta[inside][-1], beta[run.t < STEP_UP][-1]
    bad = np.nonzero(np.abs(beta[inside] - final) > PITCH_BAND * abs(final - start))[0]
    return 0.0 if len(bad) == 0 else float(run.t[inside][bad[-1]] - STEP_UP)


def check_response(runs: dict[str, Run]) -> Outcome:
    """The observer-based pitch decays faster toward its stationary value than TS-I's, and so
    the rotor overspeeds less."""
    st = {k: pitch_settling(runs[k]) for k in ("tsv", "tsi", "pi")}
    pk = {k: overspeed(runs[k]) for k in ("tsv", "tsi", "pi")}
    less = 100 * (1 - pk["tsv"] / pk["tsi"])
    return Outcome(
        f"pitch within {PITCH_BAND:.0%} of its step after the up-step: TS-v&obs "
        f"{st['tsv']:.1f} s, TS-I {st['tsi']:.1f} s, GS-PI {st['pi']:.1f} s; overspeed "
        f"peak {pk['tsv']:.3f} / {pk['tsi']:.3f} / {pk['pi']:.3f} rpm (TS-v&obs "
        f"{less:.1f} % below TS-I)",
        st["tsv"] < st["tsi"] and pk["tsv"] < pk["tsi"],
    )


def check_components(runs: dict[str, Run]) -> Outcome:
    dip = integral_dip(runs["tsi"])
    fb, p = (
        float(np.abs(runs["tsv"]["signals/beta_FB"]).max()),
        float(np.abs(runs["tsi"]["signals/beta_P"]).max()),
    )
    return Outcome(
        f"TS-I integral part dips by {dip:.2f} deg after the up-step; peak feedback "
        f"part {np.degrees(fb):.2f} deg (TS-v&obs) against {np.degrees(p):.2f} deg "
        f"(TS-I)",
        dip >= 0.1 and fb < p,
    )


def check_designs(runs: dict[str, Run]) -> Outcome:
    """Section 4.4.5: for TS-v&obs both the slow and the fast design change the settling
    significantly (by more than :data:`SIGNIFICANT` of the nominal's, in their own direction);
    for TS-I the fast design settles faster than the nominal and the slow one within
    :data:`SIGNIFICANT` of it ("no significant difference")."""
    st = {k: settling_after(r, STEP_UP, STEP_DOWN) for k, r in runs.items()}
    v = [st[f"ts_v_obs_{d}"] for d in design.DESIGNS]
    i = [st[f"ts_i_{d}"] for d in design.DESIGNS]
    slow_i = i[0] / i[1] - 1
    return Outcome(
        "settling after the up-step (slow / nominal / fast): TS-v&obs "
        + " / ".join(f"{x:.1f}" for x in v)
        + " s; TS-I "
        + " / ".join(f"{x:.1f}" for x in i)
        + f" s (TS-I slow {slow_i:+.0%} of nominal)",
        v[0] > (1 + SIGNIFICANT) * v[1]
        and v[2] < (1 - SIGNIFICANT) * v[1]
        and i[2] < i[1]
        and abs(slow_i) <= SIGNIFICANT,
    )


def check_literal(runs: dict[str, Run]) -> Outcome:
    run = runs["literal"]
    late = (run.t >= 60) & (run.t < STEP_DOWN)
    err = float(np.mean(np.abs(run["signals/obs.v_hat"] - run["w/v"])[late]))
    return Outcome(
        f"with (2.55) as printed the wind estimate is {err:.1f} m/s off at steady state", err < 0.1
    )


# ------------------------------------------------------------------------------ figures
def _gamma_figure(loop: str, title: str) -> Draw:
    def draw(runs: dict[str, Run], path: Path) -> Path:
        fig = Figure(figsize=(6, 3.5))
        a = fig.subplots()
        x = np.arange(3)
        book = [design.BOOK_GAMMA[loop][d] for d in design.DESIGNS]
        got = [design.control(loop, d)["gamma"] for d in design.DESIGNS]
        a.bar(x - 0.2, book, 0.4, label="book, Table 2.1")
        a.bar(x + 0.2, got, 0.4, label="this project")
        for k, (b, g) in enumerate(zip(book, got)):
            a.annotate(
                f"{100 * (g / b - 1):+.1f} %", (k + 0.2, g), ha="center", va="bottom", fontsize=7
            )
        a.set_xticks(x, [f"{d} (r = {design.RADIUS[d]})" for d in design.DESIGNS])
        a.set_ylabel("attained gamma")
        a.legend(fontsize=7)
        fig.suptitle(f"ch02 Table 2.1: attained attenuation of {title}, book against measured")
        return save_figure(fig, path)

    return draw


def _eps_figure(runs: dict[str, Run], path: Path) -> Path:
    fig = Figure(figsize=(8, 3.2))
    a = fig.subplots()
    x = np.arange(3)
    a.bar(x, [design.eps_max(d) for d in design.DESIGNS], 0.5, label="largest feasible eps")
    a.axhline(design.BOOK_EPS, color="r", lw=0.8, label="book: eps = 42 (infeasible here)")
    a.set_yscale("log")
    a.set_xticks(x, design.DESIGNS)
    a.set_ylabel("ISS margin eps of (2.43)")
    a.legend(fontsize=7)
    fig.suptitle("ch02: the observer's ISS margin, book against the feasible range")
    return save_figure(fig, path)


def _poles_figure(runs: dict[str, Run], path: Path) -> Path:
    fig = Figure(figsize=(9, 5.5))
    axes = fig.subplots(2, 3, sharex=True, sharey=True)
    d = "nominal"
    data = {
        "TS-obs": design.observer(d),
        "TS-v": design.control("ts_v", d),
        "TS-I": design.control("ts_i", d),
    }
    for col, (name, res) in enumerate(data.items()):
        alpha = design.ALPHA_OBS[d] if name == "TS-obs" else 0.0
        for row, key in enumerate(("first_poles", "poles")):
            a = axes[row, col]
            lam = np.asarray(res[key])
            a.plot(lam.real, lam.imag, "x", ms=4, label="poles")
            th = np.linspace(np.pi / 2, 3 * np.pi / 2, 100)
            a.plot(np.cos(th), np.sin(th), "k:", lw=0.6, label="|lambda| = r")
            a.plot([0, -1], [0, np.tan(np.arccos(0.7))], "k--", lw=0.6, label="damping 0.7")
            a.plot([0, -1], [0, -np.tan(np.arccos(0.7))], "k--", lw=0.6)
            a.axvline(-alpha, color="r", lw=0.6, label=f"-alpha = {-alpha}")
            a.set_title(f"{name}, {'original' if row == 0 else 'optimised'} gains", fontsize=8)
            a.set_xlim(-1, 0)
            a.set_ylim(-1, 1)
            if row == 1:
                a.set_xlabel("Re [1/s]")
            if col == 0:
                a.set_ylabel("Im [1/s]")
    axes[0, 0].legend(fontsize=6)
    fig.suptitle("ch02 Fig 2.8 (nominal): closed-loop and observer poles in their regions")
    return save_figure(fig, path)


def _damping_figure(runs: dict[str, Run], path: Path) -> Path:
    """Each loop's smallest damping ratio against D = 0.7 and the 'well above' line, and its
    attained gamma, per design."""
    fig = Figure(figsize=(9, 3.6))
    left, right = fig.subplots(1, 2)
    x = np.arange(len(design.DESIGNS))
    for k, (loop, name) in enumerate((("ts_v", "TS-v"), ("ts_i", "TS-I"))):
        res = [design.control(loop, d) for d in design.DESIGNS]
        left.bar(x + 0.35 * k, [damping(r["poles"]) for r in res], 0.35, label=name)
        (line,) = right.plot(x, [r["gamma"] for r in res], "o-", label=f"{name} (this project)")
        right.plot(
            x,
            [design.BOOK_GAMMA[loop][d] for d in design.DESIGNS],
            "s--",
            mfc="none",
            color=line.get_color(),
            label=f"{name} (book, Table 2.1)",
        )
    left.axhline(design.DAMPING, color="k", ls="--", lw=0.8, label="D = 0.7 (the region)")
    left.axhline(WELL_ABOVE_D, color="r", ls=":", lw=0.9, label=f"well above: {WELL_ABOVE_D}")
    left.set_xticks(x + 0.175, design.DESIGNS)
    left.set_ylabel("smallest damping ratio [1]")
    left.set_ylim(0.5, 1.05)
    left.legend(fontsize=7, loc="lower right")
    right.set_xticks(x, design.DESIGNS)
    right.set_ylabel("attained gamma [1]")
    right.legend(fontsize=7)
    fig.suptitle("ch02 Section 4.4.1: damping ratios and gamma of the three designs")
    return save_figure(fig, path)


def _response_figure(keys: tuple[str, ...], title: str, panels: tuple[str, ...]) -> Draw:
    def draw(runs: dict[str, Run], path: Path) -> Path:
        fig = Figure(figsize=(8, 2.2 * len(panels) + 0.6))
        axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
        labels = {
            "tsv": "TS-v&obs",
            "tsi": "TS-I",
            "pi": "GS-PI",
            "literal": "TS-v&obs, (2.55) as printed",
        }
        for a, p in zip(axes, panels):
            for k in keys:
                run = runs[k]
                if p == "wind":
                    if k == keys[0]:
                        a.plot(run.t, run["w/v"], "k--", lw=0.8, label="true wind")
                        a.axvline(
                            STEP_UP + 10,
                            color="r",
                            lw=0.6,
                            label="book: converged about 10 s after the step",
                        )
                    if "obs.v_hat" in run.arrays["signals"]:
                        a.plot(
                            run.t,
                            run["signals/obs.v_hat"],
                            lw=0.9,
                            label=f"estimate, {labels.get(k, k)}",
                        )
                    a.set_ylabel("wind [m/s]")
                elif p == "rpm":
                    a.plot(run.t, run["signals/rotor_rpm"], lw=0.9, label=labels.get(k, k))
                    a.set_ylabel("rotor speed [rpm]")
                elif p == "pitch":
                    a.plot(run.t, run["signals/pitch_deg"], lw=0.9, label=labels.get(k, k))
                    a.set_ylabel("pitch [deg]")
                elif p == "parts" and k == "tsv":
                    a.plot(
                        run.t, np.degrees(run["signals/beta_FB"]), lw=0.9, label="TS-v&obs beta_FB"
                    )
                    a.plot(
                        run.t, np.degrees(run["signals/beta_FF"]), lw=0.9, label="TS-v&obs beta_FF"
                    )
                elif p == "parts" and k == "tsi":
                    a.plot(
                        run.t, np.degrees(run["signals/beta_P"]), lw=0.9, label="TS-I proportional"
                    )
                    a.plot(
                        run.t, np.degrees(run["signals/beta_int"]), lw=0.9, label="TS-I integral"
                    )
                    a.set_ylabel("pitch parts [deg]")
            a.legend(fontsize=6)
            a.set_xlim(10, 60)
        axes[-1].set_xlabel("t [s]")
        fig.suptitle(title)
        return save_figure(fig, path)

    return draw


def _designs_figure(runs: dict[str, Run], path: Path) -> Path:
    fig = Figure(figsize=(8, 5))
    axes = fig.subplots(2, 1, sharex=True)
    for a, c, title in zip(axes, ("ts_i", "ts_v_obs"), ("TS-I", "TS-v&obs")):
        for d in design.DESIGNS:
            run = runs[f"{c}_{d}"]
            a.plot(run.t, run["signals/rotor_rpm"], lw=0.9, label=f"{title} {d}")
        a.set_ylabel("rotor speed [rpm]")
        a.set_xlim(18, 45)
        a.legend(fontsize=7)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle("ch02 Fig 2.11: rotor speed for the slow, nominal and fast designs")
    return save_figure(fig, path)


describe(
    "ch02",
    "The turbine model section is lost (README#g1): the plant is the rigid one-mass "
    "drive train of the NREL 5-MW turbine with the ROSCO Cp table, its TS model the "
    "linearisations on the wind grid 14:1:25 m/s, chosen to reproduce Table 2.1 (README#g7). "
    "The wind steps of the book's FAST runs are unknown; S1 steps 15 -> 18 -> 15 m/s. The "
    "observer uses the corrected wind model (README#g2).",
)
for claim in (
    Claim(
        "T2.1-TSv",
        "the attained gamma of TS-v",
        "“0.0505” / “0.0403” / “0.0335” (slow / nominal / fast)",
        (),
        check_gamma("ts_v"),
        _gamma_figure("ts_v", "TS-v"),
        calibrated=True,
        where="Table 2.1",
        criterion=f"each design's gamma within {TOLERANCE:.0%}",
        note="The operating-point grid was chosen to reproduce Table 2.1 (README#g7).",
    ),
    Claim(
        "T2.1-TSI",
        "the attained gamma of TS-I",
        "“0.1405” / “0.0907” / “0.0651” (slow / nominal / fast)",
        (),
        check_gamma("ts_i"),
        _gamma_figure("ts_i", "TS-I"),
        calibrated=True,
        where="Table 2.1",
        criterion=f"each design's gamma within {TOLERANCE:.0%}",
        note="Same grid as TS-v (README#g7).",
    ),
    Claim(
        "eps",
        "the observer LMI (2.43) is solved with the ISS margin eps of about 42",
        "“an ≈ 42 results, which is used in the observer synthesis”",
        (),
        check_eps,
        _eps_figure,
        where="Section 4.3, after (2.44)",
        criterion="(2.43) with the region (2.37) feasible at eps = 42 for all three designs",
        note="Feasibility of (2.43) with the region (2.37) needs eps times the spread of the "
        "A_i to stay below the available decay; the aerodynamic damping varies by 0.43 1/s "
        "over the grid (README#g5).",
    ),
    Claim(
        "eps-derivation",
        "ε ≈ 42 follows from x_max and e_max by (2.44)",
        "“Let us define the maximum state xmax = [ ω v]T = [1.5 rad/s 35 m/s]T” ... “we define "
        "the maximum resulting error (only with regard to the offset stemming from the states) "
        "as emax = [0.5 rad/s 0.5 m/s]T . From these conditions, an ≈ 42 results”",
        (),
        check_eps_derivation,
        _eps_derivation_figure,
        where="Section 4.3, after (2.44)",
        criterion=f"||x_max||₂/||e_max||₂ (the margin of (2.44), ||x||₂ <= ε ||e||₂) within "
        f"{TOLERANCE:.0%} of 42",
        note="The symbol ε and the norms of (2.44) are lost in the source; its subscripts 2 "
        "read as 2-norms. Other norms are listed: none gives 42 either (README#g5).",
    ),
    Claim(
        "remark3",
        "TS-v&obs's ISS input decays as the wind estimate converges; TS-I keeps a state offset",
        "“While for the observer-based TS-v approach, the bounded input "
        "decreases as the windspeed observer converges toward the real wind speed, the TS-I "
        "always shows an offset in the states, which will not vanish.”",
        (("tsv", S1["tsv"]), ("tsi", S1["tsi"])),
        check_offset,
        _offset_figure,
        where="Remark 3, Section 4.2",
        criterion=f"S1: TS-v&obs |δ| over the last {LEVEL_END:g} s before the down-step below "
        f"{DECAYED:.0%} of its peak after the up-step; TS-I x_I nonzero at the end of "
        f"every wind level, its integral part within {DECAYED:.0%} of the pitch "
        f"there",
    ),
    Claim(
        "2.8",
        "the gain optimisation moves the observer's poles most, toward the minimum "
        "decay rate, and those of TS-v and TS-I little",
        "“The subsequent optimization aim in this desi ... minimum decay rate α. For the "
        "control syntheses of TS-v and TS-I, the change from the optimization is rather "
        "small”",
        (),
        check_poles,
        _poles_figure,
        where="Section 4.4.2, on Fig 2.8",
        criterion="for every design the TS-obs poles move more than the TS-v and TS-I poles "
        "(largest displacement over the largest pole), and the slowest TS-obs pole "
        "ends closer to -alpha (the poles staying in their regions is not tested: "
        "the syntheses reject any gain whose poles leave it)",
    ),
    Claim(
        "2.8-damping",
        "the closed-loop damping ratios are well above D = 0.7 and gamma "
        "decreases from the slow to the fast design",
        "“the resulting damping ratios are well above the%desired damping ratio” ... “The "
        "attainable disturbance attenuation gain γ as given in Table 2.1 decreases as the "
        "dynamic is getting faster”",
        (),
        check_damping,
        _damping_figure,
        where="Section 4.4.1, on Fig 2.8 and Table 2.1",
        criterion=f"every TS-v and TS-I pole's damping ratio at least {WELL_ABOVE_D} (0.1 "
        f"above D = 0.7) and gamma slow > nominal > fast for both loops",
        note="TS-v's poles are real (damping 1); TS-I keeps a pole pair on the region's "
        "damping boundary (0.71) in every design. The gammas come from the grid "
        "calibrated to Table 2.1 (rows T2.1-*).",
    ),
    Claim(
        "2.9-obs",
        "the wind estimate converges to the true wind within about 10 s after a step",
        "“converges to the real wind speed after the step within ≈ 10 s”",
        (("tsv", S1["tsv"]),),
        check_estimate,
        where="Section 4.4, on Fig 2.9",
        criterion="|v_hat - v| < 0.1 m/s from at most 11 s after the up-step (10 s + 10 %)",
        figure=_response_figure(
            ("tsv",), "ch02 Fig 2.9 (S1): the TS wind observer after the steps", ("wind",)
        ),
    ),
    Claim(
        "2.9-pitch",
        "TS-v&obs reaches the stationary pitch faster than TS-I, with less overspeed",
        "“the pitch signal of the observer-based control approach decays faster "
        "toward its stationary value compared to the pitch signal from the nominal TS-I. This "
        "results in reduced over speeding of the rotor”",
        tuple(S1.items()),
        check_response,
        where="Section 4.4.3, on Fig 2.9",
        criterion=f"after the up-step the TS-v&obs pitch settles (within {PITCH_BAND:.0%} of "
        f"its step) sooner than TS-I's and its peak overspeed is lower (the margin "
        f"is measured)",
        figure=_response_figure(
            ("tsv", "tsi", "pi"), "ch02 Fig 2.9 (S1): rotor speed and pitch", ("rpm", "pitch")
        ),
    ),
    Claim(
        "2.10",
        "the TS-I integral part first decreases after a step up; the TS-v&obs "
        "feedback stays below TS-I's",
        "“the TS-I controller performs oppositely to the "
        "desired behavior until ... the integrator state governs”",
        tuple(S1.items()),
        check_components,
        where="Section 4.4, on Fig 2.10",
        criterion="TS-I integral part dips by at least 0.1 deg after the up-step and the "
        "peak TS-v&obs feedback is below TS-I's",
        figure=_response_figure(("tsv", "tsi"), "ch02 Fig 2.10 (S1): pitch components", ("parts",)),
    ),
    Claim(
        "2.11",
        "the designs change TS-v&obs clearly, TS-I hardly (slow close to nominal)",
        "“the small variation of the targeted dynamic in the design process is more directly "
        "adjustable for the TS-v&obs combination, as both the slow and fast variant "
        "significantly affect the resulting dynamic compared to the nominal case. The "
        "variation for the TS-I results in a faster decay compared to the nominal case ... "
        "However, imposing a slower dynamic within this small variation of desired LMI region "
        "results in ... a response of the closed-loop system with no significant difference "
        "from the nominal design”",
        tuple(DESIGN_RUNS.items()),
        check_designs,
        _designs_figure,
        where="Section 4.4.5, on Fig 2.11",
        criterion=f"TS-v&obs: slow settles more than {SIGNIFICANT:.0%} later and fast more "
        f"than {SIGNIFICANT:.0%} sooner than nominal; TS-I: fast sooner than "
        f"nominal, slow within {SIGNIFICANT:.0%} of it",
        note="TS-I's slow design settles slightly before its nominal one: inside the band "
        "the book calls no significant difference, though opposite to the direction a "
        "slower design would suggest.",
    ),
    Claim(
        "2.55",
        "with the wind model (2.55)-(2.56) as printed the observer estimates the wind",
        "“converges to the real wind speed after the step within ≈ 10 s”",
        (("literal", LITERAL),),
        check_literal,
        where="(2.55)-(2.56); Section 4.4",
        criterion="steady wind-estimate error below 0.1 m/s between the steps",
        figure=_response_figure(
            ("literal",), "ch02: the observer with the wind model (2.55) as printed", ("wind",)
        ),
        note="The printed offsets make the wind model act on the absolute wind and omit the "
        "pitch offset: the estimate settles far from the true wind (README#g2, #g3).",
    ),
):
    declare("ch02", claim)
