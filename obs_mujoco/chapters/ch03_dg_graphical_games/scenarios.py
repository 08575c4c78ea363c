"""Chapter 3 (results section lost; this project's reconstruction, see README.md beside this
file): DG units on a directed graph, one Kalman filter per unit, local policies learned online by
the policy iteration of a dynamic graphical game. A discrete-time plant; no MJCF.

* ``ch03.t1`` - one unit's Kalman filter (u = 0, 200 samples), as a monitor;
* ``ch03.t2`` / ``t3`` / ``t4`` - an episode (40 samples) under the gains of the learning run of
  that name: the reference (global critic, true states, no noise), with filters and noise, and the
  book-literal local critic; the learning history is in run.json (``synthesis``);
* ``ch03.t5`` - 600 samples (191 ms) with the filters-and-noise gains, noise on;
* ``ch03.t6`` - the same noise-free; controller ``initial`` is the admissible starting policy K0.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from controllers.graphical_game import DistributedPolicy
from controllers.kalman import KalmanFilter
from controllers.open_loop import OpenLoopGains, OpenLoopProfile

from ...challenges import PhysicalParameter, plant_parameters
from ...plants import DiscretePlant, PlantSpec, SignalGroup
from ...rig import Rig, Setup, View
from ...run import Run
from ...scenario import ControllerDef, ScenarioDef, register
from ...signals import GaussianNoise, SampledNoise, Sensors, Trajectory
from .learning import VARIANTS, learn
from .model import TS, X0_DEMO, DGNetwork, leader

NET = DGNetwork()
#: what param.<name> scales in the network plant (the filters and policies keep NET's values)
PARAMETERS = (
    PhysicalParameter("units.input_gain", "B", "pu", "every unit's input matrix B_i"),
    PhysicalParameter("load.noise", "sigma_w", "pu", "std of the load-current noise w"),
)
UNITS = tuple(range(1, NET.N + 1))
V_NAMES = tuple(f"v{i}_{c}" for i in UNITS for c in ("a", "b"))  # alpha, beta per unit
U_NAMES = tuple(f"u{i}" for i in UNITS)
W_NAMES = tuple(f"w{i}" for i in UNITS)
LEADER = Trajectory(("v0_a", "v0_b"), leader)
T1_X0 = (0.2, -0.5)


@dataclass(frozen=True)
class NetworkContext:
    """What the controller factories get: the network (graph, input matrices, noise levels), the
    learning run whose gains ``pi`` uses, whether the units run Kalman filters, and the spread of
    the filters' initial error."""

    net: DGNetwork
    learning: str
    filters: bool
    init_std: float


def unit_filter(i: int, init_std: float, x0: np.ndarray) -> KalmanFilter:
    """Unit i's filter (1-based), started at x_i(0) + N(0, init_std^2 I), Psi(0) = init_std^2 I."""
    n = NET
    return KalmanFilter(
        f"kf{i}",
        n.A,
        n.Bmat[i - 1][:, None],
        n.Bd,
        np.eye(2),
        np.array([[n.sigma_w**2]]),
        n.sigma_v**2 * np.eye(2),
        x0,
        init_std**2 * np.eye(2),
        (f"v{i}_a", f"v{i}_b"),
        (f"u{i}",),
        init_std,
    )


def spec(units: tuple[int, ...]) -> PlantSpec:
    names = tuple(f"v{i}_{c}" for i in units for c in ("a", "b"))
    return PlantSpec(
        u=SignalGroup.of(tuple(f"u{i}" for i in units), "pu"),
        w=SignalGroup.of(tuple(f"w{i}" for i in units), "pu"),
        y=SignalGroup.of(names, "pu"),
        state=SignalGroup.of(names, "pu"),
    )


def sensors(noise: bool, channels: int) -> Sensors:
    return Sensors(GaussianNoise(np.full(channels, NET.sigma_v))) if noise else Sensors()


def process_noise(noise: bool, names: tuple[str, ...], net: DGNetwork) -> SampledNoise | None:
    return SampledNoise(names, (net.sigma_w,) * len(names), TS) if noise else None


def build_filter(s: FilterSettings) -> Setup:
    """T1: unit 1 alone with u = 0, its filter beside the loop."""
    n = NET
    actual = plant_parameters(n)
    plant = DiscretePlant(
        spec((1,)),
        lambda k, x, u, w: actual.A @ x + actual.Bmat[0] * u[0] + actual.Bd * w[0],
        lambda k, x: x.copy(),
        np.array(T1_X0),
        TS,
    )
    rig = Rig(
        plant=plant,
        Ts=TS,
        horizon=200 * TS,
        reference=LEADER,
        disturbance=process_noise(True, ("w1",), actual),
        sensors=sensors(True, 2),
    )
    kf = unit_filter(1, s.init_std, np.array(T1_X0))
    return Setup(
        rig,
        NetworkContext(n, "reference", True, s.init_std),
        View(estimates=(("signals/kf1.x_hat", ("v1_a", "v1_b")),)),
        monitors=[kf],
    )


def sync_errors(run: Run) -> dict[str, np.ndarray]:
    """|x_i - x_0| per unit (pu): the synchronisation error to the leader."""
    x0 = run.stack("r", ["v0_a", "v0_b"])
    return {
        f"sync_{i}": np.linalg.norm(run.stack("state", [f"v{i}_a", f"v{i}_b"]) - x0, axis=1)
        for i in UNITS
    }


def sync_metrics(run: Run, band: float = 0.05) -> dict[str, float]:
    """The time (ms) from which the largest unit-to-leader error stays below ``band`` pu (NaN if
    it never does), and that error's RMS over the second half of the run."""
    worst = np.max([run[f"signals/sync_{i}"] for i in UNITS], axis=0)
    above = np.nonzero(worst >= band)[0]
    t_sync = (
        float("nan")
        if len(above) and above[-1] == len(worst) - 1
        else float(1e3 * run.t[above[-1] + 1])
        if len(above)
        else 0.0
    )
    half = run.t >= run.t[-1] / 2
    return {
        "sync_time_ms": t_sync,
        "late_rms_max_error_pu": float(np.sqrt(np.mean(worst[half] ** 2))),
    }


def build_network(s: NetworkSettings) -> Setup:
    n, noise = NET, s.noise
    actual = plant_parameters(n)
    plant = DiscretePlant(
        spec(UNITS),
        lambda k, x, u, w: actual.step(x.reshape(n.N, 2), u, w).ravel(),
        lambda k, x: x.copy(),
        np.array(X0_DEMO).ravel(),
        TS,
    )
    rig = Rig(
        plant=plant,
        Ts=TS,
        horizon=s.samples * TS,
        reference=LEADER,
        disturbance=process_noise(noise, W_NAMES, actual),
        sensors=sensors(noise, 2 * n.N),
    )
    view = View(
        tracking=[(f"y/v{i}_a", "r/v0_a") for i in UNITS],
        derived=sync_errors,
        derived_units={f"sync_{i}": "pu" for i in UNITS},
        panels=tuple(f"signals/sync_{i}" for i in UNITS),
    )
    return Setup(rig, NetworkContext(n, s.learning, s.filters, s.init_std), view)


def _policy(ctx: NetworkContext, K: np.ndarray, synthesis: dict | None) -> DistributedPolicy:
    filters = (
        [unit_filter(i, ctx.init_std, np.array(X0_DEMO[i - 1])) for i in UNITS]
        if ctx.filters
        else None
    )
    return DistributedPolicy(ctx.net, K, filters, V_NAMES, U_NAMES, synthesis)


def _learned(ctx: NetworkContext, gains: OpenLoopGains) -> DistributedPolicy:
    hist = learn(ctx.net, VARIANTS[ctx.learning])
    return _policy(ctx, hist.K[-1], {"learning": ctx.learning, **hist.record()})


def _initial(ctx: NetworkContext, gains: OpenLoopGains) -> DistributedPolicy:
    return _policy(ctx, ctx.net.initial_gains(), None)


def _zero(ctx: NetworkContext, gains: OpenLoopGains) -> OpenLoopProfile:
    return OpenLoopProfile(lambda t: np.zeros(1), ("u1",))


#: pu: the largest spread of the filters' initial error (ten times the voltages themselves)
INIT_STD_MAX = 10.0


@dataclass(frozen=True)
class FilterSettings:
    """The single-filter scenario's setting (ch03.t1). Each field's doc is its line in ``show``."""

    init_std: float = field(
        default=0.3,
        metadata={
            "doc": "spread of the filters' initial error (pu)",
            "minimum": 0.0,
            "maximum": INIT_STD_MAX,
        },
    )


@dataclass(frozen=True)
class NetworkSettings(FilterSettings):
    """The network scenarios' settings (ch03.t2-t6). Each field's doc is its line in ``show``."""

    samples: int = field(
        default=600, metadata={"doc": "horizon in samples of Ts = 0.318 ms", "minimum": 1}
    )
    noise: bool = field(default=True, metadata={"doc": "process (load) and measurement noise"})
    filters: bool = field(
        default=True,
        metadata={"doc": "units run Kalman filters (off: they exchange measured states)"},
    )
    learning: str = field(
        default="filters",
        metadata={"doc": "the learning run whose gains 'pi' applies", "choices": tuple(VARIANTS)},
    )


CONTROLLERS = (
    ControllerDef(
        "pi", "chapter 3: local policies from online policy iteration", OpenLoopGains, _learned
    ),
    ControllerDef(
        "initial",
        "baseline: the admissible initial policies K0 = 2 B_i'/(d_i + g_i)",
        OpenLoopGains,
        _initial,
    ),
)
register(
    ScenarioDef(
        name="ch03.t1",
        doc="ch03 T1: one unit's Kalman filter (u = 0)",
        chapter="ch03",
        parameters=PARAMETERS,
        params=FilterSettings,
        build=build_filter,
        controllers=(ControllerDef("zero", "u = 0", OpenLoopGains, _zero),),
        default_controller="zero",
    )
)
for _name, _doc, _defaults in (
    (
        "ch03.t2",
        "T2: an episode under the reference learning's gains (noise off)",
        (("learning", "reference"), ("noise", False), ("filters", False), ("samples", 40)),
    ),
    (
        "ch03.t3",
        "T3: an episode under the gains learned with filters and noise",
        (("learning", "filters"), ("samples", 40)),
    ),
    (
        "ch03.t4",
        "T4: an episode under the book-literal local critic's gains",
        (("learning", "local"), ("noise", False), ("filters", False), ("samples", 40)),
    ),
    ("ch03.t5", "T5: 600 samples, learned gains, filters and noise", ()),
    ("ch03.t6", "T6: T5 without noise", (("noise", False),)),
):
    register(
        ScenarioDef(
            name=_name,
            doc=f"ch03 {_doc}",
            chapter="ch03",
            parameters=PARAMETERS,
            params=NetworkSettings,
            build=build_network,
            controllers=CONTROLLERS,
            default_controller="pi",
            comparison=("pi", "initial"),
            defaults=_defaults,
            metrics=sync_metrics,
        )
    )
