"""Chapter 4: LMI state-feedback and observer-based tracking of an anaerobic digester (see
README.md beside this file). An ODE plant integrated by LSODA (rtol 1e-8, atol 1e-10) between
samples of 0.025 day; time in days; 50 days.

* ``ch04.s1`` - state feedback with the book's K0 (Section 5.1); ``ch04.s1u`` - uncontrolled
  (alkaline feed off, u = [u1d, 0]);
* ``ch04.s2`` - observer-based, parallel design: the book's K0, L0, L1 (Section 5.2.1);
* ``ch04.s3`` - the book's simultaneous-design K0 with the parallel observer (README#g13);
* ``ch04.s1s`` / ``ch04.s2s`` - the same loops with this project's Theorem 1 / 2 syntheses.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from controllers.base import ObserverBased
from controllers.lpv_observer import LPVModel, LPVObserver
from controllers.open_loop import OpenLoopGains, OpenLoopProfile
from controllers.tracking_feedback import TrackingFeedback, TrackingGains

from ...challenges import PhysicalParameter, control_period, plant_parameters
from ...plants import OdePlant, PlantSpec, SignalGroup
from ...rig import Rig, Setup, View
from ...run import Run
from ...scenario import ControllerDef, ScenarioDef, register
from ...signals import Constant
from ...synthesis import dmvt
from .model import (
    AM2,
    BOX_OBS,
    BOX_SF,
    C_OUT,
    H_OWNER,
    H_ROWS,
    K0_BOOK,
    K0_BOOK_SIM,
    L0_BOOK,
    L1_BOOK,
    NAMES,
    RHO_MAX,
    RHO_MIN,
    UD,
    UNITS,
    X0,
    XD,
    XHAT0,
)

TS = 0.025  # day: the book's figures are sampled at this step
#: what param.<name> scales in the plant (the AM2 model's kinetic and yield coefficients)
PARAMETERS = (
    PhysicalParameter("acidogenesis.mu_max", "mu1max", "1/day", "μ1max, acidogens' growth rate"),
    PhysicalParameter("methanogenesis.mu_max", "mu2max", "1/day", "μ2max, methanogens' rate"),
    PhysicalParameter("acidogenesis.K_S", "KS1", "g/L", "KS1, half-saturation of S1"),
    PhysicalParameter("methanogenesis.K_S", "KS2", "mmol/L", "KS2, half-saturation of S2"),
    PhysicalParameter("methanogenesis.K_I", "KI2", "mmol/L", "KI2, inhibition constant of S2"),
    PhysicalParameter("transfer.kLa", "kLa", "1/day", "kLa, liquid-gas transfer rate"),
    *(
        PhysicalParameter(f"yield.k{i}", f"k{i}", unit, f"yield coefficient k{i}")
        for i, unit in enumerate(("g/g", "mmol/g", "mmol/g", "mmol/g", "mmol/g", "mmol/g"), start=1)
    ),
)
HORIZON = 50.0  # day
U_NAMES = ("u1", "u2")
MEASURED = ("x1", "x3", "x6")
MU_DESIGN = 1e6  # the fixed H-infinity level of the synthesis (README#g11)
BETA = 0.06  # the book's observer decay rate


@dataclass(frozen=True)
class DigesterContext:
    """What the controller factories get: the model, the gains to use (``book``,
    ``book_simultaneous`` or ``theorem1`` for K; ``book`` or ``theorem2`` for L) and the
    control period."""

    model: AM2
    gains: str
    observer_gains: str
    Ts: float


def dmvt_model(p: AM2) -> dmvt.DMVTModel:
    return dmvt.DMVTModel(np.zeros((6, 6)), p.A1, p.B, p.G, H_ROWS, H_OWNER, C_OUT, XD)


@lru_cache(maxsize=4)
def theorem1(p: AM2) -> tuple[np.ndarray, dmvt.Certificate]:
    """Theorem 1 on the tracking box at mu = 1e6, min |Y0| (README#g11)."""
    lo, hi = p.phi_bounds(BOX_SF)
    return dmvt.state_feedback(dmvt_model(p), lo, hi, (RHO_MIN, RHO_MAX), MU_DESIGN)


@lru_cache(maxsize=4)
def theorem2(p: AM2) -> tuple[tuple[np.ndarray, np.ndarray], dmvt.Certificate]:
    """Theorem 2's observer LMI on the observer box, beta = 0.06, K_i = 0."""
    return dmvt.observer(dmvt_model(p), p.phi_bounds(BOX_OBS)[1], (RHO_MIN, RHO_MAX), BETA)


def gain_K(ctx: DigesterContext) -> tuple[np.ndarray, dict]:
    if ctx.gains == "theorem1":
        K, cert = theorem1(ctx.model)
        return K, {
            "K": "Theorem 1",
            "solver": cert.solver,
            "status": cert.status,
            "margin": cert.margin,
            "max_re_eig": float(cert.eigenvalues.real.max()),
        }
    return (K0_BOOK if ctx.gains == "book" else K0_BOOK_SIM), {"K": f"printed ({ctx.gains})"}


def gain_L(ctx: DigesterContext) -> tuple[np.ndarray, np.ndarray, dict]:
    if ctx.observer_gains == "theorem2":
        (L0, L1), cert = theorem2(ctx.model)
        return (
            L0,
            L1,
            {
                "L": "Theorem 2",
                "solver": cert.solver,
                "status": cert.status,
                "max_re_eig": float(cert.eigenvalues.real.max()),
            },
        )
    return L0_BOOK, L1_BOOK, {"L": "printed (parallel design)"}


@dataclass(frozen=True)
class DigesterSettings:
    """The digester scenarios' settings (ch04.s1-s3). Each field's doc is its line in ``show``."""

    gains: str = field(
        default="book",
        metadata={
            "doc": "state-feedback gain K",
            "choices": ("book", "book_simultaneous", "theorem1"),
        },
    )
    observer_gains: str = field(
        default="book", metadata={"doc": "observer gains L0, L1", "choices": ("book", "theorem2")}
    )


def build(s: DigesterSettings) -> Setup:
    p = AM2()
    spec = PlantSpec(
        u=SignalGroup.of(U_NAMES, "1/day"),
        w=SignalGroup.of((), ""),
        y=SignalGroup(NAMES + ("qc",), UNITS + ("mmol/(L*day)",)),
        state=SignalGroup(NAMES, UNITS),
        truth=SignalGroup(("quality", "qm"), ("1", "mmol/(L*day)")),
    )

    q = plant_parameters(p)

    def truth(t: np.ndarray, X: np.ndarray, U: np.ndarray, W: np.ndarray) -> dict[str, np.ndarray]:
        gas = np.array([q.gas(x) for x in X])
        return {"quality": gas[:, 2], "qm": gas[:, 1]}

    plant = OdePlant(
        spec, q.rhs, lambda t, x, u: np.append(x, q.gas(x)[0]), X0, TS, truth=truth, method="LSODA"
    )
    Ts = control_period(TS)
    rig = Rig(
        plant=plant,
        Ts=Ts,
        horizon=HORIZON,
        reference=Constant(tuple(f"{n}d" for n in NAMES), tuple(XD), order=0),
        state_bound=1e4,
    )

    def derived(run: Run) -> dict[str, np.ndarray]:
        if "obs.x_hat" not in run.arrays["signals"]:
            return {}
        return {"quality_hat": np.array([p.gas(x)[2] for x in run["signals/obs.x_hat"]])}

    view = View(
        tracking=[(f"state/{n}", f"r/{n}d") for n in NAMES],
        derived=derived,
        time_unit="day",
        panels=("signals/truth.quality",),
        estimates=(("signals/obs.x_hat", NAMES),),
    )
    return Setup(rig, DigesterContext(p, s.gains, s.observer_gains, Ts), view)


def _state_feedback(ctx: DigesterContext, gains: TrackingGains) -> TrackingFeedback:
    K, record = gain_K(ctx)
    return TrackingFeedback(K, XD, UD, NAMES, U_NAMES, synthesis=record)


def _observer_based(ctx: DigesterContext, gains: TrackingGains) -> ObserverBased:
    K, k_record = gain_K(ctx)
    L0, L1, l_record = gain_L(ctx)
    p = ctx.model
    model = LPVModel(np.zeros((6, 6)), p.A1, p.B, p.E, p.G, H_ROWS, p.gamma, C_OUT)
    obs = LPVObserver(model, L0, L1, XHAT0, ctx.Ts, MEASURED, "qc", U_NAMES)
    law = TrackingFeedback(K, XD, UD, (), U_NAMES)
    ctrl = ObserverBased(obs, law.from_estimates, (), U_NAMES)
    ctrl.synthesis = {**k_record, **l_record}
    return ctrl


def _uncontrolled(ctx: DigesterContext, gains: OpenLoopGains) -> OpenLoopProfile:
    """The alkaline feed off: u = [u1d, 0] (README#g2)."""
    return OpenLoopProfile(lambda t: np.array([UD[0], 0.0]), U_NAMES)


def _constant(ctx: DigesterContext, gains: OpenLoopGains) -> OpenLoopProfile:
    return OpenLoopProfile(lambda t: UD.copy(), U_NAMES)


CONTROLLERS = (
    ControllerDef(
        "state_feedback",
        "chapter 4: u = ud - K (x - xd), full state (Section 5.1)",
        TrackingGains,
        _state_feedback,
    ),
    ControllerDef(
        "observer_based",
        "chapter 4: u = ud - K (x̂ - xd) with the LPV observer (4.40) on x1, x3, x6 and qc",
        TrackingGains,
        _observer_based,
    ),
    ControllerDef(
        "uncontrolled",
        "baseline: the alkaline feed off, u = [u1d, 0]",
        OpenLoopGains,
        _uncontrolled,
    ),
    ControllerDef("constant_ud", "baseline: u = ud, open loop", OpenLoopGains, _constant),
)
for _name, _doc, _ctrl, _defaults in (
    ("ch04.s1", "S1: state feedback, the book's K0 (Figs 4.1-4.9)", "state_feedback", ()),
    ("ch04.s1u", "S1 baseline: uncontrolled, alkaline feed off (30 % CO2)", "uncontrolled", ()),
    (
        "ch04.s2",
        "S2: observer-based, parallel design, the book's gains (Figs 4.10-4.17)",
        "observer_based",
        (),
    ),
    (
        "ch04.s3",
        "S3: the book's simultaneous-design K0 with the parallel observer (Figs 4.18-4.30)",
        "observer_based",
        (("gains", "book_simultaneous"),),
    ),
    (
        "ch04.s1s",
        "S1 with this project's Theorem 1 gain",
        "state_feedback",
        (("gains", "theorem1"),),
    ),
    (
        "ch04.s2s",
        "S2 with this project's Theorem 1 and 2 gains",
        "observer_based",
        (("gains", "theorem1"), ("observer_gains", "theorem2")),
    ),
):
    register(
        ScenarioDef(
            name=_name,
            doc=f"ch04 {_doc}",
            chapter="ch04",
            params=DigesterSettings,
            build=build,
            controllers=CONTROLLERS,
            default_controller=_ctrl,
            comparison=("state_feedback", "observer_based", "uncontrolled"),
            defaults=_defaults,
            parameters=PARAMETERS,
        )
    )
