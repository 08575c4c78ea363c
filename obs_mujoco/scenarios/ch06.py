"""Chapter 6: two-link flexible arm (lumped links, a reconstruction of the book's assumed-modes
model), composite NDO-SMC + backstepping control (spec ``ch06-flexible-arm.md``).

* ``ch06.s1`` / ``ch06.s2`` - the "book" ODE plant (lumped model, M and h from Pinocchio on the
  same MJCF), payload 0.145 / 0.3 kg, RK4 at the control step 2e-4 s (the book's controller is
  continuous; here it is sampled at the integration step, spec check 17 bounds the difference);
* ``ch06.s3`` - the same MJCF stepped by MuJoCo (RK4, 1e-4 s), the controller's model from
  Pinocchio; ``ch06.s4`` its N = 1 (one spring per link) variant;
* ``ch06.v1`` - vibration check: hold at 0 from an initial deflection, no disturbance;
* ``ch06.a-*`` - the spec's ablations (eps readings, fast part off, delta_bar = 0, where d enters).
The disturbance (6.64) d = 0.1 sin t enters kinematically, theta' = omega + d.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from controllers.computed_torque import ComputedTorqueGains
from controllers.ndo_smc_backstepping import CompositeFlexibleControl, CompositeGains
from controllers.pd import PDGains, PDGravity
from controllers.rigid_computed_torque import RigidComputedTorque
from ..claims import Claim, Outcome, declare, describe
from ..figures import plot_overlay
from ..models.ch06_flexible_arm import ArmParams, mjcf_file, reference, tip_deflection
from ..nominal import NominalModel
from ..plants import ForceChannel, MujocoPlant, OdePlant, PlantSpec, SignalGroup
from ..run import Run
from ..scenario import ControllerDef, Scenario, ScenarioDef, Setting, Setup, register
from ..signals import Constant, TimeFunction, Zero

THETA0 = (0.1, 0.1)
DELTA0_V1 = (0.01, 0.0, 0.05, 0.0)
W_NAMES = ("d1", "d2")

SETTINGS = (
    Setting("payload", 0.145, "payload mass at the tip of link 2 (kg)", minimum=0.0),
    Setting("N", 2, "rigid segments per link (2: the book's 4 flexible coordinates)", minimum=1),
    Setting("control_dt", 1e-4, "control period (s)", minimum=0.0, exclusive=True),
    Setting("physics_dt", 1e-4, "MuJoCo timestep / ODE RK4 step (s)", minimum=0.0,
            exclusive=True),
    Setting("disturbance", "kinematic", "where d = 0.1 sin t enters: kinematic (theta' = omega "
            "+ d), torque (matched variant) or none", choices=("kinematic", "torque", "none")),
    Setting("hold", False, "V1: hold theta_d = 0 from theta(0) = 0 with an initial deflection"),
    Setting("state_bound", 100.0, "divergence bound on |state|", minimum=0.0, exclusive=True),
)


def params(s: dict[str, Any]) -> ArmParams:
    return ArmParams(N=int(s["N"]), payload=float(s["payload"]))


def _initial(p: ArmParams, hold: bool) -> np.ndarray:
    q0 = np.zeros(p.n)
    if hold:
        q0[p.flexible] = DELTA0_V1 if p.N == 2 else (DELTA0_V1[0], DELTA0_V1[2])
    else:
        q0[p.rigid] = THETA0
    return q0


def _disturbance(s: dict[str, Any]):  # type: ignore[no-untyped-def]
    if s["disturbance"] == "none" or s["hold"]:
        return Zero(W_NAMES)
    return TimeFunction(W_NAMES, lambda t: np.full(2, 0.1 * np.sin(t)))     # (6.64)


def _setup(plant, p: ArmParams, nominal: NominalModel, s: dict[str, Any]) -> Setup:
    names = p.joint_names()
    y = plant.spec.y.names
    ctx = {"nominal": nominal, "params": p,
           "q_index": np.array([y.index(j) for j in names]),
           "v_index": np.array([y.index(f"{j}_dot") for j in names])}
    ref = Constant(("theta1d", "theta2d"), (0.0, 0.0)) if s["hold"] else reference   # (6.63)
    def derived(run: Run) -> dict[str, np.ndarray]:
        psi = tip_deflections(run, p)
        return {"psi1": psi[:, 0], "psi2": psi[:, 1]}

    return Setup(plant=plant, reference=ref, reference_names=("theta1d", "theta2d"),
                 derived=derived,
                 Ts=float(s["control_dt"]), horizon=3.0 if s["hold"] else 12.0, context=ctx,
                 disturbance=_disturbance(s), state_bound=float(s["state_bound"]),
                 tracking=[("y/theta1", "r/theta1d"), ("y/theta2", "r/theta2d")],
                 annotations={} if s["hold"] or s["disturbance"] == "none" else
                 {"d": lambda t: np.full(2, 0.1 * np.sin(t))})


def build_mujoco(s: dict[str, Any]) -> Setup:
    p = params(s)
    path = mjcf_file(p)
    kind = "qpos" if s["disturbance"] == "kinematic" else "qfrc"
    plant = MujocoPlant(path, physics_dt=float(s["physics_dt"]), qpos0=_initial(p, s["hold"]),
                        disturbances=[ForceChannel(n, f"{kind}:theta{i}", "rad/s" if kind ==
                                                   "qpos" else "N*m")
                                      for i, n in enumerate(W_NAMES, 1)])
    return _setup(plant, p, NominalModel.from_mjcf(path), s)


class LumpedArmDynamics:
    """(L1)-(L2): q' = omega + S d (kinematic d) and M(q) omega' + h + D omega + K q = S (tau
    [+ d, torque variant]), with M, h from Pinocchio on the same MJCF."""

    def __init__(self, p: ArmParams, nominal: NominalModel, kinematic: bool) -> None:
        self.p, self.nom, self.kinematic = p, nominal, kinematic
        n = p.n
        self.D = np.zeros(n)
        self.K = np.zeros(n)
        self.D[p.rigid], self.D[p.flexible] = p.D_r, p.D_f
        self.K[p.flexible] = p.K_f
        self.S = np.zeros((n, 2))
        self.S[p.rigid, [0, 1]] = 1.0

    def rhs(self, t: float, x: np.ndarray, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        n = self.p.n
        q, v = x[:n], x[n:]
        force = self.S @ (u if self.kinematic else u + w)
        acc = np.linalg.solve(self.nom.M(q), force - self.nom.bias(q, v) - self.D * v - self.K * q)
        qdot = v + self.S @ w if self.kinematic else v
        return np.concatenate([qdot, acc])


def build_ode(s: dict[str, Any]) -> Setup:
    p = params(s)
    nominal = NominalModel.from_mjcf(mjcf_file(p))
    dyn = LumpedArmDynamics(p, nominal, s["disturbance"] == "kinematic")
    names = tuple(p.joint_names())
    spec = PlantSpec(u=SignalGroup.of(("tau1", "tau2"), "N*m"),
                     w=SignalGroup.of(W_NAMES, "rad/s" if s["disturbance"] == "kinematic"
                                      else "N*m"),
                     y=SignalGroup(names + tuple(f"{j}_dot" for j in names),
                                   ("rad",) * p.n + ("rad/s",) * p.n),
                     state=SignalGroup(names + tuple(f"{j}_vel" for j in names),
                                       ("rad",) * p.n + ("rad/s",) * p.n))
    x0 = np.concatenate([_initial(p, s["hold"]), np.zeros(p.n)])
    plant = OdePlant(spec, dyn.rhs, lambda t, x, u: x.copy(), x0, float(s["physics_dt"]))
    return _setup(plant, p, nominal, s)


def _composite(ctx: dict[str, Any], gains: CompositeGains) -> CompositeFlexibleControl:
    p = ctx["params"]
    return CompositeFlexibleControl(ctx["nominal"], p.rigid, p.flexible, p.K_f, p.D_r,
                                    ctx["q_index"], ctx["v_index"], ctx["Ts"], gains)


def _rigid_ct(ctx: dict[str, Any], gains: ComputedTorqueGains) -> RigidComputedTorque:
    p = ctx["params"]
    return RigidComputedTorque(ctx["nominal"], p.rigid, p.flexible, p.D_r, ctx["q_index"],
                               ctx["v_index"], gains)


def _joint_pd(ctx: dict[str, Any], gains: PDGains) -> PDGravity:
    p = ctx["params"]   # no gravity in the horizontal plane
    return PDGravity(lambda q: np.zeros(2), ctx["q_index"][p.rigid], ctx["v_index"][p.rigid], gains)


CONTROLLERS = (
    ControllerDef("composite", "chapter 6: NDO-SMC (slow) + backstepping (fast)", CompositeGains,
                  _composite),
    ControllerDef("rigid_ct", "baseline: rigid computed torque, flexibility ignored",
                  ComputedTorqueGains, _rigid_ct),
    ControllerDef("joint_pd", "baseline: joint PD on the hub angles", PDGains, _joint_pd),
)
COMPARISON = ("composite", "composite:fast=false", "rigid_ct", "joint_pd")


def tip_deflections(run: Run, p: ArmParams) -> np.ndarray:
    """psi_1, psi_2 (rad) at every sample (spec 2.5)."""
    names = p.joint_names()
    out = np.zeros((len(run.t), 2))
    for i, L in enumerate((p.L1, p.L2)):
        alphas = run.stack("state", [n for n in names if n.startswith(f"alpha{i + 1}")])
        out[:, i] = tip_deflection(p, alphas, L)[0]
    return out


def figures_of_merit(run: Run) -> dict[str, float]:
    psi = np.abs(np.column_stack([run["signals/psi1"], run["signals/psi2"]]))
    u = run.stack("u", ["tau1", "tau2"])
    e = np.abs(run.stack("y", ["theta1", "theta2"]) - run.stack("r", ["theta1d", "theta2d"]))
    late = run.t >= min(2.0, run.t[-1] / 2)
    return {"peak_|psi1|_rad": float(psi[:, 0].max()), "peak_|psi2|_rad": float(psi[:, 1].max()),
            "late_|e|_rad": float(e[late].max()), "peak_|tau1|_Nm": float(np.abs(u[:, 0]).max()),
            "peak_|tau2|_Nm": float(np.abs(u[:, 1]).max())}


VARIANTS = {
    "ch06.s1": ("S1: book ODE, payload 0.145 kg", build_ode, (("control_dt", 2e-4),
                                                             ("physics_dt", 2e-4))),
    "ch06.s2": ("S2: book ODE, payload 0.3 kg", build_ode, (("control_dt", 2e-4),
                                                           ("physics_dt", 2e-4),
                                                           ("payload", 0.3))),
    "ch06.s3": ("S3: MuJoCo lumped arm, Pinocchio model", build_mujoco, ()),
    "ch06.s4": ("S4: MuJoCo, one spring per link (N = 1)", build_mujoco, (("N", 1),)),
    "ch06.v1": ("V1: vibration check, hold from an initial deflection", build_mujoco,
                (("hold", True),)),
    "ch06.a-eps-joint": ("ablation: eps = 1/min k_ij (literal reading)", build_mujoco,
                         (("eps_rule", "joint"), ("duration", 6.0))),
    "ch06.a-eps1": ("ablation: eps = 1", build_mujoco, (("eps", 1.0), ("duration", 6.0))),
    "ch06.a-fast-off": ("ablation: fast part off", build_mujoco, (("fast", False),
                                                                  ("duration", 6.0))),
    "ch06.a-no-quasi-steady": ("ablation: delta_bar = 0", build_mujoco,
                               (("quasi_steady", False), ("duration", 6.0))),
    "ch06.a-torque-d": ("ablation: d as a joint torque", build_mujoco,
                        (("disturbance", "torque"), ("duration", 6.0))),
    "ch06.a-no-d": ("ablation: no disturbance", build_mujoco, (("disturbance", "none"),
                                                               ("duration", 6.0))),
}
for _name, (_doc, _build, _defaults) in VARIANTS.items():
    register(ScenarioDef(_name, f"ch06 {_doc}", "ch06", SETTINGS, _build, CONTROLLERS,
                         "composite", COMPARISON, _defaults, figures_of_merit,
                         ("signals/psi1", "signals/psi2")))


# ------------------------------------------------------------------------------------ claims
S1, S2 = Scenario("ch06.s1", "composite"), Scenario("ch06.s2", "composite")


def tracking_times(run: Run) -> list[float]:
    e = np.abs(run.stack("y", ["theta1", "theta2"]) - run.stack("r", ["theta1d", "theta2d"]))
    out = []
    for i in range(2):
        bad = np.nonzero(e[:, i] > 0.01)[0]
        out.append(float(run.t[bad[-1] + 1]) if len(bad) else 0.0)
    return out


def _figure(runs: dict[str, Run], path: Path) -> Path:
    paths = ["y/theta1", "y/theta2", "signals/psi1", "signals/psi2", "signals/tau_s",
             "signals/tau_f", "u/tau1", "u/tau2"]
    return plot_overlay(runs, paths, path, "ch06 lumped arm (book ODE): layout of Figs 6.4-6.10",
                        {"y/theta1": "r/theta1d", "y/theta2": "r/theta2d"})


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


LUMPED = ("The plant is the spec's lumped-link reconstruction (the book gives no mode shapes, "
          "G1): in it the soft link 2 (Ks2 = 2.5 N m/rad plus the payload) deflects about 4x "
          "more than link 1, the reverse of the book's figures.")
describe("ch06", "Book ODE plant = lumped-link reconstruction of the assumed-modes model (spec "
         "2.2), N = 2, RK4 at 2e-4 s with the controller sampled at the same step; reference "
         "(6.63) read as B (G21). Fig 6.17 contradicts Fig 6.16 and the text (G23) and is not "
         "checked.")
_S1, _BOTH = (("S1", S1),), (("S1", S1), ("S2", S2))
for claim in (
    Claim("6.4-text", "text: tracking within 0.1 s", "0.1 s", _S1, check_tracking_text, _figure,
          note="Table 6.4 itself gives a few tenths of a second (G23)."),
    Claim("6.4-T6.4", "Fig 6.4 / Table 6.4: tracking in a few tenths of a second, link 1 faster",
          "a few tenths of a second", _S1, check_tracking_table, _figure),
    Claim("NDO", "the NDO estimates the unmatched disturbance (6.64)", None, _S1, check_ndo,
          _figure, note="d = 0.1 sin t violates Assumption 1 (d' -> 0): a lag of 0.00995 stays."),
    Claim("6.7", "Figs 6.5-6.7: link 1 deflects about 10x more than link 2", "1e-2 vs 1e-3",
          _S1, check_deflection_ratio, _figure, note=LUMPED),
    Claim("6.10", "Figs 6.9-6.10: torques large at first, then decaying to small values",
          "large then decaying", _S1, check_torque_decay, _figure),
    Claim("6.8", "Fig 6.8: link-2 slow torque of tens of N m", "axis [-20, 40] N m", _S1,
          check_slow_torque_link2, _figure,
          note="The lumped link 2 and its payload need less than 1 N m of slow torque."),
    Claim("T6.4-torque", "Table 6.4: maximum torques of tens of N m, link 1 larger", "tens of N m",
          _S1, check_table_torques, _figure),
    Claim("6.11-6.16", "heavier payload (0.3 kg): larger deflections and larger inputs",
          "small increase", _BOTH, check_payload, _figure),
):
    declare("ch06", claim)
