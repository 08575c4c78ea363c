"""Claims ledger of chapter 2 (see README.md beside this file). The turbine model and the TS grid
are this project's (README#g1, #g7); the grid was chosen to reproduce Table 2.1, so those rows are
``calibrated``."""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ...claims import Claim, Outcome, declare, describe
from ...figures import save_figure
from ...run import Run
from ...scenario import Scenario
from ...synthesis.ts_lmi import Region
from . import design
from .model import RPM

STEP_UP, STEP_DOWN = 20.0, 80.0
BAND = 0.05 / RPM          # 0.05 rpm in rad/s


def sc(controller: str, design_: str = "nominal", **settings) -> Scenario:  # noqa: ANN003
    return Scenario.make("ch02.s1", controller, {"design": design_, **settings}
                         if controller != "gs_pi" else settings)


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
    return 0.0 if len(peaks) == 0 else float(x[peaks[0] + 1] - x[peaks[0] + 1:].min())


def check_gamma(loop: str):  # noqa: ANN202
    def check(runs: dict[str, Run]) -> Outcome:
        got = {d: design.control(loop, d)["gamma"] for d in design.DESIGNS}
        rel = {d: got[d] / design.BOOK_GAMMA[loop][d] - 1 for d in design.DESIGNS}
        return Outcome("; ".join(f"{d}: {got[d]:.4f} ({100 * rel[d]:+.1f} %)"
                                 for d in design.DESIGNS), max(map(abs, rel.values())) <= 0.10)
    return check


def check_eps(runs: dict[str, Run]) -> Outcome:
    res = {d: design.book_eps(d) for d in design.DESIGNS}
    eps = {d: design.eps_max(d) for d in design.DESIGNS}
    return Outcome("eps = 42: " + ", ".join(f"{d} {'feasible' if r['feasible'] else r['status']}"
                                            for d, r in res.items()) +
                   "; largest feasible eps: " + ", ".join(f"{d} {e:.3f}" for d, e in eps.items()),
                   all(r["feasible"] for r in res.values()))


def check_poles(runs: dict[str, Run]) -> Outcome:
    ok, moved = True, {}
    for d in design.DESIGNS:
        r = Region(0.0, design.RADIUS[d], design.DAMPING)
        for loop in ("ts_v", "ts_i"):
            c = design.control(loop, d)
            ok &= r.contains(c["poles"]) and r.contains(c["first_poles"])
        o = design.observer(d)
        ro = Region(design.ALPHA_OBS[d], design.RADIUS[d], design.DAMPING)
        ok &= ro.contains(o["poles"]) and ro.contains(o["first_poles"])
        moved[d] = float(np.max(np.abs(np.sort_complex(o["poles"]) -
                                       np.sort_complex(o["first_poles"]))))
    return Outcome("every pole of TS-v, TS-I (pairs (2.59)) and TS-obs (j = i) in its region "
                   "before and after the optimisation; TS-obs poles moved by up to " +
                   ", ".join(f"{v:.3f}" for v in moved.values()) + " 1/s", ok)


def check_estimate(runs: dict[str, Run]) -> Outcome:
    t = estimate_time(runs["tsv"])
    return Outcome(f"|v̂ - v| < 0.1 m/s from {t:.1f} s after the up-step", t <= 11.0)


def check_response(runs: dict[str, Run]) -> Outcome:
    st = {k: settling_after(runs[k], STEP_UP, STEP_DOWN) for k in ("tsv", "tsi", "pi")}
    pk = {k: overspeed(runs[k]) for k in ("tsv", "tsi", "pi")}
    return Outcome(f"settling to 0.05 rpm after the up-step: TS-v&obs {st['tsv']:.1f} s, TS-I "
                   f"{st['tsi']:.1f} s, GS-PI {st['pi']:.1f} s; overspeed peak {pk['tsv']:.3f} / "
                   f"{pk['tsi']:.3f} / {pk['pi']:.3f} rpm", st["tsv"] < st["tsi"] and
                   pk["tsv"] <= pk["tsi"])


def check_components(runs: dict[str, Run]) -> Outcome:
    dip = integral_dip(runs["tsi"])
    fb, p = (float(np.abs(runs["tsv"]["signals/beta_FB"]).max()),
             float(np.abs(runs["tsi"]["signals/beta_P"]).max()))
    return Outcome(f"TS-I integral part dips by {dip:.2f} deg after the up-step; peak feedback "
                   f"part {np.degrees(fb):.2f} deg (TS-v&obs) against {np.degrees(p):.2f} deg "
                   f"(TS-I)", dip >= 0.1 and fb < p)


def check_designs(runs: dict[str, Run]) -> Outcome:
    st = {k: settling_after(r, STEP_UP, STEP_DOWN) for k, r in runs.items()}
    v = [st[f"ts_v_obs_{d}"] for d in design.DESIGNS]
    i = [st[f"ts_i_{d}"] for d in design.DESIGNS]
    spread_i = max(i) / min(i) - 1
    return Outcome("settling after the up-step (slow / nominal / fast): TS-v&obs " +
                   " / ".join(f"{x:.1f}" for x in v) + " s; TS-I " +
                   " / ".join(f"{x:.1f}" for x in i) + " s",
                   v[0] > v[1] > v[2] and v[0] / v[2] > 2 and spread_i <= 0.2)


def check_literal(runs: dict[str, Run]) -> Outcome:
    run = runs["literal"]
    late = (run.t >= 60) & (run.t < STEP_DOWN)
    err = float(np.mean(np.abs(run["signals/obs.v_hat"] - run["w/v"])[late]))
    return Outcome(f"with (2.55) as printed the wind estimate is {err:.1f} m/s off at steady "
                   f"state", err < 0.1)


# ------------------------------------------------------------------------------ figures
def _gamma_figure(loop: str, title: str):  # noqa: ANN202
    def draw(runs: dict[str, Run], path: Path) -> Path:
        fig = Figure(figsize=(6, 3.5))
        a = fig.subplots()
        x = np.arange(3)
        book = [design.BOOK_GAMMA[loop][d] for d in design.DESIGNS]
        got = [design.control(loop, d)["gamma"] for d in design.DESIGNS]
        a.bar(x - 0.2, book, 0.4, label="book, Table 2.1")
        a.bar(x + 0.2, got, 0.4, label="this project")
        for k, (b, g) in enumerate(zip(book, got)):
            a.annotate(f"{100 * (g / b - 1):+.1f} %", (k + 0.2, g), ha="center", va="bottom",
                       fontsize=7)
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
    data = {"TS-obs": design.observer(d), "TS-v": design.control("ts_v", d),
            "TS-I": design.control("ts_i", d)}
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


def _response_figure(keys: tuple[str, ...], title: str, panels: tuple[str, ...]):  # noqa: ANN202
    def draw(runs: dict[str, Run], path: Path) -> Path:
        fig = Figure(figsize=(8, 2.2 * len(panels) + 0.6))
        axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
        labels = {"tsv": "TS-v&obs", "tsi": "TS-I", "pi": "GS-PI", "literal": "TS-v&obs, (2.55) "
                  "as printed"}
        for a, p in zip(axes, panels):
            for k in keys:
                run = runs[k]
                if p == "wind":
                    if k == keys[0]:
                        a.plot(run.t, run["w/v"], "k--", lw=0.8, label="true wind")
                        a.axvline(STEP_UP + 10, color="r", lw=0.6,
                                  label="book: converged about 10 s after the step")
                    if "obs.v_hat" in run.arrays["signals"]:
                        a.plot(run.t, run["signals/obs.v_hat"], lw=0.9,
                               label=f"estimate, {labels.get(k, k)}")
                    a.set_ylabel("wind [m/s]")
                elif p == "rpm":
                    a.plot(run.t, run["signals/rotor_rpm"], lw=0.9, label=labels.get(k, k))
                    a.set_ylabel("rotor speed [rpm]")
                elif p == "pitch":
                    a.plot(run.t, run["signals/pitch_deg"], lw=0.9, label=labels.get(k, k))
                    a.set_ylabel("pitch [deg]")
                elif p == "parts" and k == "tsv":
                    a.plot(run.t, np.degrees(run["signals/beta_FB"]), lw=0.9, label="TS-v&obs beta_FB")
                    a.plot(run.t, np.degrees(run["signals/beta_FF"]), lw=0.9, label="TS-v&obs beta_FF")
                elif p == "parts" and k == "tsi":
                    a.plot(run.t, np.degrees(run["signals/beta_P"]), lw=0.9, label="TS-I proportional")
                    a.plot(run.t, np.degrees(run["signals/beta_int"]), lw=0.9, label="TS-I integral")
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


describe("ch02", "The turbine model section is lost (README#g1): the plant is the rigid one-mass "
         "drive train of the NREL 5-MW turbine with the ROSCO Cp table, its TS model the "
         "linearisations on the wind grid 14:1:25 m/s, chosen to reproduce Table 2.1 (README#g7). "
         "The wind steps of the book's FAST runs are unknown; S1 steps 15 -> 18 -> 15 m/s. The "
         "observer uses the corrected wind model (README#g2).")
for claim in (
    Claim("T2.1-TSv", "the attained gamma of TS-v", "“0.0505” / “0.0403” / “0.0335” "
          "(slow / nominal / fast)", (), check_gamma("ts_v"), _gamma_figure("ts_v", "TS-v"),
          calibrated=True, where="Table 2.1", criterion="each design's gamma within 10 %",
          note="The operating-point grid was chosen to reproduce Table 2.1 (README#g7)."),
    Claim("T2.1-TSI", "the attained gamma of TS-I", "“0.1405” / “0.0907” / “0.0651” "
          "(slow / nominal / fast)", (), check_gamma("ts_i"), _gamma_figure("ts_i", "TS-I"),
          calibrated=True, where="Table 2.1", criterion="each design's gamma within 10 %",
          note="Same grid as TS-v (README#g7)."),
    Claim("eps", "the observer LMI (2.43) is solved with the ISS margin eps of about 42",
          "an ≈ 42 results, which is used in the observer synthesis", (), check_eps,
          _eps_figure, where="Section 4.3, after (2.44)",
          criterion="(2.43) with the region (2.37) feasible at eps = 42 for all three designs",
          note="Feasibility of (2.43) with the region (2.37) needs eps times the spread of the "
               "A_i to stay below the available decay; the aerodynamic damping varies by 0.43 1/s "
               "over the grid (README#g5)."),
    Claim("2.8", "all poles in their regions, before and after the gain optimisation",
          "“As can be seen, the resulting closedloop eigenvalues are confined to the LMI region "
          "S(α, r, θ )”",
          (), check_poles, _poles_figure, where="Fig 2.8",
          criterion="every closed-loop pole of TS-v, TS-I and TS-obs inside its region "
                    "S(alpha, r, theta)"),
    Claim("2.9-obs", "the wind estimate converges to the true wind within about 10 s after a "
          "step", "converges to the real wind speed after the step within ≈ 10 s",
          (("tsv", S1["tsv"]),), check_estimate, where="Section 4.4, on Fig 2.9",
          criterion="|v_hat - v| < 0.1 m/s from at most 11 s after the up-step (10 s + 10 %)",
          figure=_response_figure(("tsv",), "ch02 Fig 2.9 (S1): the TS wind observer after the steps",
                           ("wind",))),
    Claim("2.9-pitch", "TS-v&obs reaches the stationary pitch faster than TS-I, with less "
          "overspeed", "the pitch signal of the observer-based control approach decays faster "
          "toward its stationary value", tuple(S1.items()), check_response,
          where="Section 4.4, on Fig 2.9",
          criterion="settling to 0.05 rpm after the up-step sooner than TS-I, with a peak "
                    "overspeed no larger",
          figure=_response_figure(("tsv", "tsi", "pi"), "ch02 Fig 2.9 (S1): rotor speed and pitch",
                           ("rpm", "pitch"))),
    Claim("2.10", "the TS-I integral part first decreases after a step up; the TS-v&obs "
          "feedback stays below TS-I's", "the TS-I controller performs oppositely to the "
          "desired behavior until ... the integrator state governs", tuple(S1.items()),
          check_components, where="Section 4.4, on Fig 2.10",
          criterion="TS-I integral part dips by at least 0.1 deg after the up-step and the "
                    "peak TS-v&obs feedback is below TS-I's",
          figure=_response_figure(("tsv", "tsi"), "ch02 Fig 2.10 (S1): pitch components",
                                  ("parts",))),
    Claim("2.11", "the designs change TS-v&obs clearly, TS-I hardly (slow close to nominal)",
          "“the small variation of the targeted dynamic in the design process is more directly "
          "adjustable for the TS-v&obs combination, as both the slow and fast variant "
          "significantly affect the resulting dynamic compared to the nominal case ... imposing "
          "a slower dynamic within this small variation of desired LMI region results in ... a "
          "response of the closed-loop system with no significant difference from the nominal "
          "design”", tuple(DESIGN_RUNS.items()), check_designs, _designs_figure,
          where="Section 4.4.5, on Fig 2.11",
          criterion="TS-v&obs settling slow > nominal > fast with slow/fast above 2; TS-I "
                    "settling spread at most 20 %"),
    Claim("2.55", "with the wind model (2.55)-(2.56) as printed the observer estimates the "
          "wind", "converges to the real wind speed after the step within ≈ 10 s",
          (("literal", LITERAL),), check_literal, where="(2.55)-(2.56); Section 4.4",
          criterion="steady wind-estimate error below 0.1 m/s between the steps",
          figure=_response_figure(("literal",), "ch02: the observer with the wind model (2.55) as "
                           "printed", ("wind",)),
          note="The printed offsets make the wind model act on the absolute wind and omit the "
               "pitch offset: the estimate settles far from the true wind (README#g2, #g3)."),
):
    declare("ch02", claim)
