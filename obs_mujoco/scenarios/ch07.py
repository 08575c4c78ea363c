"""Chapter 7: three-DOF arm, adaptive global SMC (spec ``ch07-manipulator.md``).

* ``ch07.book`` - the book's ODE plant (formula model + ΔB, Δn, friction, τ1) with the same
  formula model as the controller's nominal B0, n0; fixed step h = control period, RK4.
* ``ch07.mujoco`` - the MJCF arm (armature kr^2 Im, joint damping fd, frictionloss fs) stepped
  by MuJoCo; τ1 and Δn (and optionally ΔB q̈ from the previous step) through ``qfrc_applied``;
  the controller's B0, n0 from Pinocchio built from the same MJCF.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from controllers.adaptive_global_smc import AdaptiveGlobalSMC, AdaptiveGlobalSMCGains
from controllers.smc import SlidingModeControl, SMCGains
from ..claims import Claim, Outcome, declare, describe
from ..figures import plot_overlay
from ..models.ch07_arm import (MODELS, Arm3BookDynamics, Arm3Formula, Arm3Params, Perturbations,
                               delta_B, delta_n, mjcf_file, tau1)
from ..nominal import Mismatch, NominalModel
from ..plants import ForceChannel, MujocoPlant, OdePlant, PlantSpec, SignalGroup
from ..robot import BASELINES, robot_context
from ..run import Run
from ..scenario import ControllerDef, Scenario, ScenarioDef, Setting, Setup, register
from ..signals import Sinusoid, TimeFunction, Zero

Q0 = (-0.1, -0.3, 0.2)           # book
HORIZON = 12.0                   # Figs 7.2, 7.3, 7.5
W_NAMES = ("tau_d1", "tau_d2", "tau_d3")
Q_SENSORS, V_SENSORS = ["q1", "q2", "q3"], ["q1_dot", "q2_dot", "q3_dot"]
REFERENCE = Sinusoid(("q1d", "q2d", "q3d"), (0.4, 0.35, 0.3), (2.0, 2.0, 2.0),
                     phase=(np.pi / 2, 0.0, 0.0))  # qd = [0.4 cos 2t, 0.35 sin 2t, 0.3 sin 2t]

COMMON = (
    Setting("kr", 100.0, "gear ratio of every joint (assumed: the book gives none)",
            minimum=0.0, exclusive=True),
    Setting("friction", True, "viscous fd and Coulomb fs friction in the plant"),
    Setting("tau1", True, "external disturbance τ1(t) on all three joints"),
    Setting("dn", True, "Δn(q, q̇) in the plant"),
    Setting("state_bound", 1e3, "divergence bound on |state|", minimum=0.0, exclusive=True),
)
BOOK_SETTINGS = COMMON + (
    Setting("model", "consistent", "formula model of plant and nominal", choices=MODELS),
    Setting("rotor_cross", True, "keep the kr*Im rotor couplings (consistent model only)"),
    Setting("h", 1e-3, "control period = RK4 step (s)", minimum=0.0, exclusive=True),
    Setting("dB", True, "ΔB(q) q̈ in the plant"),
)
MUJOCO_SETTINGS = COMMON + (
    Setting("control_hz", 1000.0, "control rate (Hz)", minimum=0.0, exclusive=True),
    Setting("physics_dt", 1e-3, "MuJoCo timestep (s)", minimum=0.0, exclusive=True),
    Setting("mismatch", 1.0, "nominal masses and inertias / plant's (Pinocchio model)",
            minimum=0.0, exclusive=True),
    Setting("use_dB", False, "add -ΔB(q) q̈ with the previous step's q̈ (spec Mapping)"),
)


def _disturbance(s: dict[str, Any]):
    if not s["tau1"]:
        return Zero(W_NAMES)
    def applied(t: float) -> np.ndarray:
        v = -tau1(t)     # the torque the disturbance applies is -τ1 on every joint
        return np.array((v, v, v))
    return TimeFunction(W_NAMES, applied)


def _common(plant, nominal, s: dict[str, Any], Ts: float) -> Setup:
    return Setup(plant=plant, reference=REFERENCE, reference_names=REFERENCE.names, Ts=Ts,
                 horizon=HORIZON, context=robot_context(plant, nominal, Q_SENSORS, V_SENSORS),
                 disturbance=_disturbance(s), state_bound=float(s["state_bound"]),
                 tracking=[(f"y/q{i}", f"r/q{i}d") for i in (1, 2, 3)],
                 ghost={f"q{i}": f"r/q{i}d" for i in (1, 2, 3)})


def build_book(s: dict[str, Any]) -> Setup:
    nominal = Arm3Formula(Arm3Params(kr=float(s["kr"])), str(s["model"]), bool(s["rotor_cross"]))
    dyn = Arm3BookDynamics(nominal, Perturbations(bool(s["friction"]), bool(s["tau1"]),
                                                  bool(s["dB"]), bool(s["dn"])))
    names = ("q1", "q2", "q3")
    spec = PlantSpec(u=SignalGroup.of(("u1", "u2", "u3"), "N*m"),
                     w=SignalGroup.of(W_NAMES, "N*m"),
                     y=SignalGroup(tuple(Q_SENSORS + V_SENSORS), ("rad",) * 3 + ("rad/s",) * 3),
                     state=SignalGroup(names + tuple(f"{n}_vel" for n in names),
                                       ("rad",) * 3 + ("rad/s",) * 3))
    h = float(s["h"])
    plant = OdePlant(spec, dyn.rhs, lambda t, x, u: x.copy(), np.array(Q0 + (0.0,) * 3), h,
                     truth=lambda t, X, U, W: {"D": np.array([dyn.lumped_D(x, u, w)
                                                              for x, u, w in zip(X, U, W)])})
    return _common(plant, nominal, s, h)


def build_mujoco(s: dict[str, Any]) -> Setup:
    path = mjcf_file(float(s["kr"]))

    def perturbation(m: mujoco.MjModel, d: mujoco.MjData, t: float) -> np.ndarray:
        """-Δn(q, q̇), and -ΔB(q) q̈ with q̈ of the previous step (use_dB)."""
        out = -delta_n(d.qpos, d.qvel) if s["dn"] else np.zeros(3)
        if s["use_dB"]:
            out -= delta_B(d.qpos) @ d.qacc
        return out

    hook = perturbation if (s["dn"] or s["use_dB"]) else None
    plant = MujocoPlant(path, physics_dt=float(s["physics_dt"]), qpos0=Q0,
                        disturbances=[ForceChannel(n, f"qfrc:q{i}", "N*m")
                                      for i, n in enumerate(W_NAMES, 1)],
                        generalized_force=hook)
    if not s["friction"]:
        for j in ("q1", "q2", "q3"):
            plant.set_joint_damping(j, 0.0)
            plant.set_joint_frictionloss(j, 0.0)
    nominal = NominalModel.from_mjcf(path, Mismatch(mass_scale=float(s["mismatch"])))
    return _common(plant, nominal, s, 1.0 / float(s["control_hz"]))


def _agsmc(ctx: dict[str, Any], gains: AdaptiveGlobalSMCGains) -> AdaptiveGlobalSMC:
    nom = ctx["nominal"]
    return AdaptiveGlobalSMC(nom.M, nom.bias, ctx["q_index"], ctx["v_index"], ctx["Ts"], gains)


def _smc(ctx: dict[str, Any], gains: SMCGains) -> SlidingModeControl:
    nom = ctx["nominal"]
    return SlidingModeControl(nom.M, nom.bias, ctx["q_index"], ctx["v_index"], gains)


CONTROLLERS = (
    ControllerDef("agsmc", "chapter 7: adaptive global SMC (presets P1-P4)",
                  AdaptiveGlobalSMCGains, _agsmc),
    ControllerDef("smc", "baseline: plain reaching-phase SMC, fixed gain", SMCGains, _smc),
    BASELINES[0],  # computed torque
)
COMPARISON = ("agsmc:preset=P1", "agsmc:preset=P2", "agsmc:preset=P3", "smc", "computed_torque")
register(ScenarioDef("ch07.book", "ch07: 3-DOF arm, book ODE plant, adaptive global SMC", "ch07",
                     BOOK_SETTINGS, build_book, CONTROLLERS, "agsmc", COMPARISON))
register(ScenarioDef("ch07.mujoco", "ch07: 3-DOF arm in MuJoCo, Pinocchio nominal model", "ch07",
                     MUJOCO_SETTINGS, build_mujoco, CONTROLLERS, "agsmc", COMPARISON))


# ------------------------------------------------------------------------------ measurements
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
         "joints wander although s stays at 0 (spec G4). P2 and P3 are the per-joint "
         "reconstructions.")
GAIN = ("The final gain of the book is most likely the reaching-phase integral of |s|: the "
        "global P1/P2 start on the manifold and adapt little; the reaching P3 lands near the "
        "book's value (spec G12).")
TORQUE = ("With kr = 100 (assumed; the book gives no gear ratio) the inverse-dynamics torques "
          "alone exceed Fig 7.3's u2 and u3 axes, and pure sgn adds a switching band of "
          "+/- Γ̂ times the row sums of B0 (spec G9, G12).")
describe("ch07", "Book ODE plant, consistent model, kr = 100 (assumed: the book gives no gear "
         "ratio), h = 1e-3 s. P1 is the law as printed; P2 and P3 are the spec's per-joint "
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
               "means the book's run had no global term (spec Fig 7.4, G12)."),
    Claim("7.4-P3", "Fig 7.4 with the reaching reconstruction P3 (s(0) = G∘r(0))",
          "min s near -4", (("P3", P3),), check_s_range_reaching, _layout, reconstructed=True),
    Claim("7.5-P1", "Fig 7.5 / text: the adaptive gain ends just under 2 (P1)", "just under 2",
          (("P1", P1),), check_gain_printed, _layout, note=GAIN),
    Claim("7.5-P3", "Fig 7.5 with P3: final adaptive gain", "just under 2", (("P3", P3),),
          check_gain_reaching, _layout, reconstructed=True),
):
    declare("ch07", claim)
