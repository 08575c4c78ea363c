"""Chapter 8: magnetic attitude control of a microsatellite, baseline SMC against the
disturbance-observer-based SMC (spec ``ch08-spacecraft-attitude.md``). An ODE plant only.

``ch08.s1`` baseline; ``ch08.s2`` the DOB takes over at 0.5 T; ``ch08.v1``-``v5`` the spec's
variants (kq = 2.5e-3; ideal: no disturbance and J = Jn; constant τ; Ts = 0.05 s; i = 97.5°).
"""
from __future__ import annotations

from dataclasses import replace
from math import sqrt
from pathlib import Path
from typing import Any

import numpy as np

from controllers.magnetic_smc import MagneticSMC, MagneticSMCGains
from ..claims import Claim, Outcome, declare, describe
from ..figures import plot_overlay, save_figure
from ..metrics import rms
from ..models.ch08_spacecraft import Inertia, diagnostics, measure, plant_params, rhs
from ..models.space_env import Environment, error_angle
from ..plants import OdePlant, PlantSpec, SignalGroup
from ..plants.ode import CompiledRhs
from ..run import Run
from ..scenario import ControllerDef, Scenario, ScenarioDef, Setting, Setup, register
from ..signals import Constant, Saturation, Actuators

Q0 = np.array([0.123, 0.707, 0.0, 0.696])
W0 = np.array([5.0, 7.0, 6.0]) * 1e-2 * np.pi / 180   # Table 8.1, deg/s -> rad/s
PERIOD = 5939.0
MJCF = "ch08_spacecraft.xml"   # the 3-D view (and the MuJoCo cross-check) of the spacecraft
DISTURBANCES = ("T_gg", "T_aero", "T_solar", "T_mag")

SETTINGS = (
    Setting("orbits", 3.0, "horizon in orbital periods T = 5939 s", minimum=0.0, exclusive=True),
    Setting("Ts", 0.1, "control period = RK4 step (s)", minimum=0.0, exclusive=True),
    Setting("inclination_deg", 87.0, "orbit inclination (deg) [R]"),
    Setting("disturbances", True, "the four environmental torques (off: ideal case V2)"),
    Setting("ideal_inertia", False, "plant inertia J = Jn (ideal case V2)"),
    Setting("m_max", 0.0, "per-axis dipole limit (A m^2); 0: none, as in the book", minimum=0.0),
)


def environment(s: dict[str, Any]) -> Environment:
    env = Environment(inclination_deg=float(s["inclination_deg"]))
    if not s["disturbances"]:
        env = replace(env, rho=0.0, A_sol=0.0, m_res=(0.0, 0.0, 0.0), gravity_gradient=False)
    return env


def replay_qpos(run: Run) -> np.ndarray:
    """Free-joint qpos (x, y, z, w, x, y, z) of the attitude: MuJoCo's quaternion is
    (q4, q1, q2, q3)."""
    q = run.stack("state", ["q4", "q1", "q2", "q3"])
    return np.column_stack([np.zeros((len(run.t), 3)), q])


def build(s: dict[str, Any]) -> Setup:
    inertia, env = Inertia(), environment(s)
    J = inertia.Jn if s["ideal_inertia"] else inertia.J_true()
    p = plant_params(J, env)
    Jn = inertia.Jn
    names = ("q1", "q2", "q3", "q4", "w1", "w2", "w3")
    units = ("1",) * 4 + ("rad/s",) * 3
    spec = PlantSpec(u=SignalGroup.of(("M1", "M2", "M3"), "A*m^2"), w=SignalGroup.of((), ""),
                     y=SignalGroup(names + ("B1", "B2", "B3"), units + ("T",) * 3),
                     state=SignalGroup(names, units))

    def truth(t: np.ndarray, X: np.ndarray, U: np.ndarray, W: np.ndarray) -> dict[str, np.ndarray]:
        rows = diagnostics(t, X, U, p, Jn)   # (N, 5, 3)
        return {name: rows[:, i] for i, name in enumerate(DISTURBANCES + ("T_unc",))}

    Ts = float(s["Ts"])
    plant = OdePlant(spec, CompiledRhs(rhs, p, normalize=slice(0, 4)),
                     lambda t, x, u: measure(t, x, p), np.concatenate([Q0 / np.linalg.norm(Q0),
                                                                      W0]), Ts, truth=truth)
    m_max = float(s["m_max"])
    actuators = Actuators(Saturation(np.full(3, -m_max), np.full(3, m_max))) if m_max > 0 else \
        Actuators()
    bounds = env.bounds(inertia.Jmax, inertia.Jmin, inertia.L2)

    def derived(run: Run) -> dict[str, np.ndarray]:
        """The attitude error angle and the true continuous lumped disturbance T*_d (8.31)."""
        return {"error_angle_deg": attitude_error_deg(run),
                "T_star_d": true_lumped_disturbance(run, bool(s["ideal_inertia"]))}

    return Setup(derived=derived, scene=(MJCF, replay_qpos), plant=plant, reference=Constant(("q1r", "q2r", "q3r"), (0.0, 0.0, 0.0)),
                 reference_names=("q1r", "q2r", "q3r"), Ts=Ts, horizon=float(s["orbits"]) * PERIOD,
                 context={"inertia": inertia, "env": env, "S": bounds["S"]},
                 actuators=actuators, state_bound=10.0,
                 tracking=[(f"y/q{i}", f"r/q{i}r") for i in (1, 2, 3)])


def _controller(dob: bool):  # type: ignore[no-untyped-def]
    def make(ctx: dict[str, Any], gains: MagneticSMCGains) -> MagneticSMC:
        return MagneticSMC(ctx["inertia"], ctx["env"], ctx["S"], ctx["Ts"], gains, dob)
    return make


CONTROLLERS = (
    ControllerDef("baseline", "magnetic SMC of [6] with the state-dependent gain (8.54)",
                  MagneticSMCGains, _controller(False)),
    ControllerDef("dob", "DOB-based magnetic SMC, taking over at t_switch_T (default 0.5 T)",
                  MagneticSMCGains, _controller(True)),
)
VARIANTS = {
    "ch08.s1": ("S1: baseline controller, 3 T", "baseline", ()),
    "ch08.s2": ("S2: DOB-based controller from 0.5 T", "dob", ()),
    "ch08.v1": ("V1: kq = 2.5e-3 (the table's s(t0))", "dob", (("kq", 2.5e-3),)),
    "ch08.v2": ("V2: ideal, no disturbance, J = Jn", "dob",
                (("disturbances", False), ("ideal_inertia", True))),
    "ch08.v3": ("V3: constant filter time constant", "dob", (("tau_constant", True),)),
    "ch08.v4": ("V4: Ts = 0.05 s", "dob", (("Ts", 0.05),)),
    "ch08.v5": ("V5: inclination 97.5 deg", "dob", (("inclination_deg", 97.5),)),
}
# ------------------------------------------------------------------------------ measurements
def window(run: Run, t0_T: float, t1_T: float) -> np.ndarray:
    return (run.t >= t0_T * PERIOD) & (run.t <= t1_T * PERIOD)


def attitude_error_deg(run: Run) -> np.ndarray:
    return np.degrees(error_angle(run["state/q4"]))


def mean_dipole(run: Run, mask: np.ndarray) -> float:
    return float(np.mean(np.linalg.norm(run.stack("u", ["M1", "M2", "M3"])[mask], axis=1)))


def rms_reach(run: Run, mask: np.ndarray) -> float:
    """RMS of |u_reach| over the window (metrics.rms)."""
    return rms(run["signals/u_reach"][mask])


def chattering(run: Run, mask: np.ndarray) -> float:
    """RMS of |ω(t_{k+1}) - ω(t_k)| over the window (metrics.rms)."""
    w = run.stack("state", ["w1", "w2", "w3"])
    return rms(np.diff(w, axis=0)[mask[1:]])


def true_lumped_disturbance(run: Run, ideal_inertia: bool = False) -> np.ndarray:
    """T*_d = T_d + T*_unc (8.29), (8.31) with the run's u_eq and the true inertia."""
    inertia = Inertia()
    J = inertia.Jn if ideal_inertia else inertia.J_true()
    dJ, Jinv = J - inertia.Jn, np.linalg.inv(J)
    w = run.stack("state", ["w1", "w2", "w3"])
    B = run.stack("y", ["B1", "B2", "B3"])
    Td = sum(run[f"signals/truth.{n}"] for n in DISTURBANCES)
    ueq = run["signals/u_eq"]
    CBu = ueq - B * (np.sum(B * ueq, axis=1) / np.sum(B * B, axis=1))[:, None]
    inner = -np.cross(w, w @ J.T) + Td + CBu
    return Td - np.cross(w, w @ dJ.T) - inner @ (dJ @ Jinv).T


def envelope(run: Run, S: float, gains: MagneticSMCGains = MagneticSMCGains()) -> np.ndarray:
    """Right-hand side of (8.55) at every sample."""
    inertia, n = Inertia(), 2 * np.pi / PERIOD
    L1, L2, Jmax = inertia.L1, inertia.L2, inertia.Jmax
    w = np.linalg.norm(run.stack("state", ["w1", "w2", "w3"]), axis=1)
    q = np.linalg.norm(run.stack("state", ["q1", "q2", "q3"]), axis=1)
    s = np.linalg.norm(run["signals/s"], axis=1)
    return (L2 / L1) * ((L1 + (2 + inertia.dJ1_bar) * Jmax) * w ** 2 + Jmax * gains.kq / 2 * w
                        + sqrt(3) * run["signals/kss"] + gains.ks * s
                        + n * Jmax * gains.kq * gains.kintq * q + sqrt(3) * S)


def comparison(base: Run, dob: Run, t0_T: float, t1_T: float) -> dict[str, float]:
    mb, md = window(base, t0_T, t1_T), window(dob, t0_T, t1_T)
    est = np.abs(dob["signals/T_star_d"] - dob["signals/T_hat"])[md]
    return {
        "effort_ratio": mean_dipole(base, mb) / mean_dipole(dob, md),
        "reach_ratio": rms_reach(base, mb) / rms_reach(dob, md),
        "chatter_ratio": chattering(base, mb) / chattering(dob, md),
        "q_gap": float(np.max(np.abs(base.stack("state", ["q1", "q2", "q3", "q4"]) -
                                     dob.stack("state", ["q1", "q2", "q3", "q4"])))),
        "s_dob": float(np.max(np.abs(dob["signals/s"][md]))),
        "estimation_error": float(np.max(est)),
        "T_star_max": float(np.max(np.abs(dob["signals/T_star_d"][md]))),
    }


def figures_of_merit(run: Run) -> dict[str, float]:
    """Effort, reaching control and chattering from 1 T on (from 0.5 T on shorter runs)."""
    start = 1.0 if run.t[-1] >= 1.5 * PERIOD else min(0.5, 0.5 * run.t[-1] / PERIOD)
    m = window(run, start, run.t[-1] / PERIOD)
    return {"window_start_T": start, "mean_|M_c|_Am2": mean_dipole(run, m),
            "rms_|u_reach|_Nm": rms_reach(run, m), "rms_|dω|_rad_s": chattering(run, m),
            "final_error_deg": float(attitude_error_deg(run)[-1])}


for _name, (_doc, _ctrl, _defaults) in VARIANTS.items():
    register(ScenarioDef(_name, f"ch08 {_doc}", "ch08", SETTINGS, build, CONTROLLERS, _ctrl,
                         ("baseline", "dob"), _defaults, figures_of_merit))


S1, S2 = Scenario("ch08.s1", "baseline"), Scenario("ch08.s2", "dob")
PAIR = (("base", S1), ("dob", S2))


def _figure(runs: dict[str, Run], path: Path) -> Path:
    paths = ["state/q4", "state/w1", "state/w2", "state/w3", "signals/kss", "u/M1",
             "signals/u_reach"]
    return plot_overlay(runs, paths, path, "ch08: baseline against DOB (switch at 0.5 T)")


def _estimation_figure(runs: dict[str, Run], path: Path) -> Path:
    """Figs 8.12-8.14: the true T*_d (dashed) and the DOB estimate, one panel per component,
    the axes set by T*_d (the estimate's start-up transient is off the scale)."""
    import matplotlib.pyplot as plt
    run = runs["dob"]
    t = run.t / PERIOD
    fig, axes = plt.subplots(3, 1, figsize=(8, 6), sharex=True)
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


def check_same_response(runs: dict[str, Run]) -> Outcome:
    c = comparison(runs["base"], runs["dob"], 1.0, 3.0)
    err = attitude_error_deg(runs["dob"])
    return Outcome(f"max |q_base - q_dob| = {c['q_gap']:.1e}; DOB error at 1 T "
                   f"{err[np.searchsorted(runs['dob'].t, PERIOD)]:.1f} deg", c["q_gap"] < 5e-3)


def check_effort(runs: dict[str, Run]) -> Outcome:
    c = comparison(runs["base"], runs["dob"], 1.0, 3.0)
    return Outcome(f"mean |M_c| ratio {c['effort_ratio']:.0f}x, RMS |u_reach| ratio "
                   f"{c['reach_ratio']:.1e}x over [1T, 3T]", c["effort_ratio"] >= 30 and
                   c["reach_ratio"] >= 1e3)


def check_chattering(runs: dict[str, Run]) -> Outcome:
    c = comparison(runs["base"], runs["dob"], 1.0, 3.0)
    return Outcome(f"RMS |Δω| ratio {c['chatter_ratio']:.0f}x over [1T, 3T]",
                   c["chatter_ratio"] >= 100)


def check_peak_dipole(runs: dict[str, Run]) -> Outcome:
    M = np.abs(runs["base"].stack("u", ["M1", "M2", "M3"]))
    k = int(np.argmax(np.max(M, axis=1)))
    return Outcome(f"peak |M_c,i| = {M.max():.1f} A m^2 at t = {runs['base'].t[k]:.1f} s",
                   40 <= M.max() <= 60)


def check_estimation(runs: dict[str, Run]) -> Outcome:
    c = comparison(runs["base"], runs["dob"], 1.0, 3.0)
    return Outcome(f"max |T*_d - T̂*_d| over [1T, 3T] = {c['estimation_error']:.1e} N m "
                   f"(max |T*_d| {c['T_star_max']:.1e})", c["estimation_error"] < 1e-9)


describe("ch08", "Book figures are missing from the source (captions only); the orbit, field, "
         "Sun, disturbance torques and the true inertia are reconstructed [R] (spec 2.7). "
         "Runs: S1 (baseline) and S2 (DOB from 0.5 T) over 3 T, Ts = 0.1 s, RK4.")
for claim in (
    Claim("8.6", "Fig 8.6 / text: the baseline needs nearly 50 A m^2", "nearly 50 A m^2",
          (("base", S1),), check_peak_dipole, _figure),
    Claim("8.15", "Figs 8.15-8.16: the DOB run has the same attitude response as the baseline",
          "same response", PAIR, check_same_response, _figure),
    Claim("8.18", "Fig 8.18: control effort and reaching control incomparably lower with the DOB",
          "about two orders lower", PAIR, check_effort, _figure),
    Claim("8.16", "Fig 8.16: chattering visibly alleviated with the DOB", "alleviated", PAIR,
          check_chattering, _figure),
    Claim("8.12", "Figs 8.12-8.14 and (8.56): the estimate follows T*_d with |e|∞ = 1e-9 N m",
          "1e-9 N m", PAIR, check_estimation, _estimation_figure,
          note="With the reconstructed disturbances (residual dipole turning at about 2n) the "
               "filter lag alone gives about 1e-7 N m; the book's disturbances were probably "
               "smaller or slower (spec Gaps #9). The estimate still tracks within a few %."),
):
    declare("ch08", claim)
