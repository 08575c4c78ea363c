"""Chapter 1: polynomial observer-based control (see README.md beside this file). ODE plants
integrated by RK4; the controllers and observers run at the control period Ts = the RK4 step.

* ``ch01.s2d`` - the two-state example (R1.1)-(R1.3), ``a`` = 1.5 (unstable) or -1 (stable);
  controllers ``open_loop``, ``two_step`` (this project's design, certified), ``theorem1_slack``
  (Theorem 1 (1.43) with the Gram slack: zero gains where feasible, else no gains at all);
* ``ch01.ps`` - the three-machine system (R1.8)-(R1.11) from rotor-angle kicks (0.4, -0.3) rad;
  controllers ``open_loop``, ``sf_lin`` / ``sf_poly`` (state feedback on the true local state),
  ``obs_lin`` / ``obs_poly`` (decentralised observers on each machine's angle);
* ``ch01.ps-large`` - the same from X(0) = s (1, 0, 0, -0.75, 0, 0), 15 s, step 2 ms.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from controllers.base import ObserverBased
from controllers.open_loop import OpenLoopGains, OpenLoopProfile
from controllers.polynomial import (
    DecentralizedObserver,
    PolynomialFeedback,
    PolynomialGains,
    PolynomialObserver,
)

from ...challenges import PhysicalParameter, control_period, plant_parameters
from ...plants import OdePlant, PlantSpec, SignalGroup
from ...plants.ode import CompiledRhs
from ...rig import Derived, Rig, Setup, View
from ...run import Run
from ...scenario import ControllerDef, NoSettings, ScenarioDef, register
from ...signals import Constant
from ...synthesis import polynomial as poly
from .design import globalise, power_local, two_state
from .model import (
    PARTS,
    STATE_NAMES,
    STATE_UNITS,
    ThreeMachine,
    power_rhs,
    power_steps,
    two_state_rhs,
    two_state_steps,
    two_state_system,
)


def origin(names: tuple[str, ...]) -> tuple[Constant, list[tuple[str, str]]]:
    """Regulation to the origin: a zero reference per regulated state and the tracking pairs
    the metrics and figures use."""
    ref = tuple(f"{n}_ref" for n in names)
    return Constant(ref, (0.0,) * len(names)), [
        (f"state/{n}", f"r/{r}") for n, r in zip(names, ref)
    ]


X0_PS = np.array([0.4, 0.0, 0.0, -0.3, 0.0, 0.0])
LARGE_DIRECTION = np.array([1.0, 0.0, 0.0, -0.75, 0.0, 0.0])
POWER = ThreeMachine()
#: the RK4 step of the two-state example, its control period too
STEP = 1e-3
#: what param.<name> scales in the three-machine plant
POWER_PARAMETERS = tuple(
    PhysicalParameter(f"machine{i}.{name}", f"m{i}.{attr}", unit, doc)
    for i in (1, 2)
    for name, attr, unit, doc in (
        ("inertia", "H", "s", "inertia constant H of the generator"),
        ("damping", "D", "pu", "damping coefficient D of the generator"),
        ("reactance", "xd", "pu", "direct-axis reactance x_d"),
    )
)


@dataclass(frozen=True)
class TwoStateContext:
    """The example's polynomial model at the scenario's ``a`` and the control period."""

    a: float
    Ts: float

    @property
    def system(self) -> poly.PolySystem:
        return two_state_system(self.a)


@dataclass(frozen=True)
class PowerContext:
    """The three-machine model and the control period."""

    model: ThreeMachine
    Ts: float


#: the units of :func:`_estimation_error`'s signals (each component in its state's unit; the
#: figures draw them per unit over the estimates)
EPS_UNITS = {"eps": "mixed (state units)"}


def _estimation_error(names: tuple[str, ...]) -> Derived:
    """ε = x - x̂ (and ||ε||), from a finished run with an observer."""

    def derived(run: Run) -> dict[str, np.ndarray]:
        if "obs.x_hat" not in run.arrays["signals"]:
            return {}
        eps = run.stack("state", list(names)) - run["signals/obs.x_hat"]
        return {"eps": eps, "eps_norm": np.linalg.norm(eps, axis=1)}

    return derived


# ------------------------------------------------------------------ two-state example
#: |a| beyond which the certificate LMIs are too ill-conditioned for the solvers to answer
A_RANGE = 1e3


@dataclass(frozen=True)
class TwoStateSettings:
    """The two-state example's settings (ch01.s2d). Each field's doc is its line in ``show``."""

    a: float = field(
        default=1.5,
        metadata={
            "doc": "the parameter a of (R1.1): 1.5 unstable, -1 stable",
            "minimum": -A_RANGE,
            "maximum": A_RANGE,
        },
    )
    x1_0: float = field(default=1.5, metadata={"doc": "initial x1"})
    x2_0: float = field(default=-1.0, metadata={"doc": "initial x2"})


def build_two_state(s: TwoStateSettings) -> Setup:
    a, Ts = s.a, control_period(STEP)
    spec = PlantSpec(
        u=SignalGroup.of(("u",), "1"),
        w=SignalGroup.of((), ""),
        y=SignalGroup.of(("x1",), "1"),
        state=SignalGroup.of(("x1", "x2"), "1"),
    )
    plant = OdePlant(
        spec,
        CompiledRhs(two_state_rhs, np.array([a]), steps=two_state_steps),
        lambda t, x, u: x[:1].copy(),
        np.array([s.x1_0, s.x2_0]),
        step=STEP,
    )
    reference, tracking = origin(("x1", "x2"))
    rig = Rig(plant=plant, Ts=Ts, horizon=10.0, reference=reference, state_bound=1e6)
    view = View(
        tracking=tracking,
        derived=_with_lyapunov(a, _estimation_error(("x1", "x2"))),
        panels=("signals/eps_norm",),
        estimates=(("signals/obs.x_hat", ("x1", "x2")),),
        derived_units=EPS_UNITS,
    )
    return Setup(rig, TwoStateContext(a, Ts), view)


def _with_lyapunov(a: float, derived: Derived) -> Derived:
    """Adds V(Z) = Z^T P Z of the two-step design's certificate to a run that used it."""

    def out(run: Run) -> dict[str, np.ndarray]:
        sig = derived(run)
        if run.meta.get("controller") == "two_step" and "eps" in sig:
            cert = two_state_certificate(a)
            Z = np.hstack([run.stack("state", ["x1", "x2"]), sig["eps"]])
            sig["V"] = np.einsum("ij,jk,ik->i", Z, cert.values["P"], Z)
        return sig

    return out


@lru_cache(maxsize=4)
def two_state_certificate(a: float) -> poly.MarginResult:
    """The analysis certificate (split 1/2, Gram slack) of the two-step closed loop."""
    sys = two_state_system(a)
    gains, _ = two_state(a)
    return poly.check_certificate(
        poly.analysis(poly.augmented(sys, gains)), f"ch01 two-step certificate at a = {a}"
    )


def _observer_based_2d(ctx: TwoStateContext, gains: poly.PolyGains, record: dict) -> ObserverBased:
    sys = ctx.system
    obs = PolynomialObserver(sys.A, sys.B, sys.C, gains.L, ("x1",), ("u",), ctx.Ts)
    law = PolynomialFeedback(gains.K, (), ("u",))
    ctrl = ObserverBased(obs, law.from_estimates, (), ("u",))
    ctrl.synthesis = record
    return ctrl


def _two_step(ctx: TwoStateContext, g: PolynomialGains) -> ObserverBased:
    gains, record = two_state(ctx.a)
    cert = two_state_certificate(ctx.a)
    return _observer_based_2d(
        ctx, gains, record | {"certificate_margin": cert.margin, "certificate_solver": cert.solver}
    )


def _theorem1_slack(ctx: TwoStateContext, g: PolynomialGains) -> ObserverBased:
    """Theorem 1 (1.43) with the Gram slack: its gains, or SynthesisInfeasible."""
    r = poly.check_certificate(
        poly.theorem1(ctx.system, slack=True), f"Theorem 1 (1.43) with Gram slack at a = {ctx.a}"
    )
    gains = poly.PolyGains(
        tuple(r.values[f"K{k}"] for k in (1, 2, 3)), tuple(r.values[f"L{k}"] for k in (1, 2, 3))
    )
    return _observer_based_2d(
        ctx,
        gains,
        {
            "design": "Theorem 1 + Gram slack",
            "margin": r.margin,
            "solver": r.solver,
            "status": r.status,
        },
    )


S2D_CONTROLLERS = (
    ControllerDef(
        "open_loop",
        "u = 0",
        OpenLoopGains,
        lambda ctx, g: OpenLoopProfile(lambda t: np.zeros(1), ("u",)),
    ),
    ControllerDef(
        "two_step",
        "this project's two-step design (alpha = 2, beta = 4) with the polynomial observer (1.5)",
        PolynomialGains,
        _two_step,
    ),
    ControllerDef(
        "theorem1_slack",
        "Theorem 1 (1.43) plus the Gram slack: zero gains when feasible",
        PolynomialGains,
        _theorem1_slack,
    ),
)
register(
    ScenarioDef(
        name="ch01.s2d",
        doc="ch01 two-state polynomial example (rebuilt), observer-based polynomial control",
        chapter="ch01",
        params=TwoStateSettings,
        build=build_two_state,
        controllers=S2D_CONTROLLERS,
        default_controller="two_step",
        comparison=("open_loop", "two_step"),
    )
)


# ------------------------------------------------------------------ three-machine system
def _power_setup(x0: np.ndarray, horizon: float, step: float) -> Setup:
    spec = PlantSpec(
        u=SignalGroup.of(("u1", "u2"), "pu"),
        w=SignalGroup.of((), ""),
        y=SignalGroup(STATE_NAMES, STATE_UNITS),
        state=SignalGroup(STATE_NAMES, STATE_UNITS),
    )
    plant = OdePlant(
        spec,
        CompiledRhs(power_rhs, plant_parameters(POWER).parameters(), steps=power_steps),
        lambda t, x, u: x.copy(),
        x0,
        step=step,
    )
    reference, tracking = origin(("d_delta1", "d_delta2"))
    Ts = control_period(step)
    rig = Rig(plant=plant, Ts=Ts, horizon=horizon, reference=reference, state_bound=1e3)
    view = View(
        tracking=tracking,
        derived=_estimation_error(STATE_NAMES),
        panels=("state/d_omega1", "state/d_omega2", "signals/eps_norm"),
        estimates=(("signals/obs.x_hat", STATE_NAMES),),
        derived_units=EPS_UNITS,
    )
    return Setup(rig, PowerContext(POWER, Ts), view)


def build_power(s: NoSettings) -> Setup:
    return _power_setup(X0_PS, 10.0, 1e-3)


@dataclass(frozen=True)
class KickSettings:
    """The large-kick scenario's setting."""

    s: float = field(default=0.8, metadata={"doc": "kick size s (rad)"})


def build_power_large(s: KickSettings) -> Setup:
    return _power_setup(s.s * LARGE_DIRECTION, 15.0, 2e-3)


def _state_feedback(
    polynomial: bool,
) -> Callable[[PowerContext, PolynomialGains], PolynomialFeedback]:
    def make(ctx: PowerContext, g: PolynomialGains) -> PolynomialFeedback:
        local, record = power_local(ctx.model)
        gains = globalise(local, polynomial=polynomial)
        return PolynomialFeedback(gains.K, STATE_NAMES, ("u1", "u2"), synthesis=record)

    return make


def _decentralized(polynomial: bool) -> Callable[[PowerContext, PolynomialGains], ObserverBased]:
    """Machine i's observer: its isolated model (cubic, or linear for ``obs_lin``), its angle,
    its field voltage; u_i = -Σ_k K_k^(i) x̂_i^[k]."""

    def make(ctx: PowerContext, g: PolynomialGains) -> ObserverBased:
        local, record = power_local(ctx.model)
        sys = ctx.model.polynomial
        parts = []
        for i, (idx, gi) in enumerate(zip(PARTS, local)):
            A = ctx.model.isolated_model(i)
            keep = 3 if polynomial else 1
            parts.append(
                PolynomialObserver(
                    A[:keep],
                    sys.B[np.ix_(idx, np.array([i]))],
                    np.array([[1.0, 0.0, 0.0]]),
                    gi.L[:keep],
                    (STATE_NAMES[idx[0]],),
                    (f"u{i + 1}",),
                    ctx.Ts,
                    name=f"machine{i + 1}",
                )
            )
        law = PolynomialFeedback(globalise(local, polynomial=polynomial).K, (), ("u1", "u2"))
        ctrl = ObserverBased(DecentralizedObserver(parts), law.from_estimates, (), ("u1", "u2"))
        ctrl.synthesis = record
        return ctrl

    return make


PS_CONTROLLERS = (
    ControllerDef(
        "open_loop",
        "u = 0 (constant field voltages)",
        OpenLoopGains,
        lambda ctx, g: OpenLoopProfile(lambda t: np.zeros(2), ("u1", "u2")),
    ),
    ControllerDef(
        "sf_lin",
        "u_i = -K1^(i) x_i on the true local state",
        PolynomialGains,
        _state_feedback(False),
    ),
    ControllerDef(
        "sf_poly",
        "u_i = -Σ_k K_k^(i) x_i^[k] on the true local state (reference)",
        PolynomialGains,
        _state_feedback(True),
    ),
    ControllerDef(
        "obs_lin",
        "decentralised linear observers (A1^(ii), L1) and u = -K1 x̂",
        PolynomialGains,
        _decentralized(False),
    ),
    ControllerDef(
        "obs_poly",
        "decentralised polynomial observers (R1.12) and polynomial feedback (R1.13)",
        PolynomialGains,
        _decentralized(True),
    ),
)
COMPARISON = ("open_loop", "sf_poly", "obs_lin", "obs_poly")
register(
    ScenarioDef(
        name="ch01.ps",
        parameters=POWER_PARAMETERS,
        doc="ch01 three-machine power system (rebuilt), decentralised "
        "polynomial observer-based excitation control",
        chapter="ch01",
        params=NoSettings,
        build=build_power,
        controllers=PS_CONTROLLERS,
        default_controller="obs_poly",
        comparison=COMPARISON,
    )
)
register(
    ScenarioDef(
        name="ch01.ps-large",
        parameters=POWER_PARAMETERS,
        doc="ch01 three-machine power system from a large kick s (1, 0, 0, -0.75, 0, 0)",
        chapter="ch01",
        params=KickSettings,
        build=build_power_large,
        controllers=PS_CONTROLLERS,
        default_controller="obs_lin",
        comparison=COMPARISON + ("sf_lin",),
    )
)
