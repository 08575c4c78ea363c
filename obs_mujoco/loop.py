"""The one sampled-data loop (conventions: Data flow of one run).

Every control period ``Ts``, at ``t_k = k Ts``::

    y  = sensors(plant.measure())        (noise, sensor faults)
    r  = reference(t_k)                  (value and derivatives)
    u  = controller(t_k, y, r)           (observers live inside the controller)
    monitors(t_k, y, u)
    u' = actuators(t_k, u)               (saturation, actuator faults)
    plant.advance(u', w, Ts)             (u' held: zero-order hold; w evaluated by the plant)

Ground-truth diagnostics (``plant.truth``, the scenario's annotations) are computed from the
recorded arrays after the loop. Arrays are preallocated for the whole horizon; a divergence truncates them to the samples
completed and raises :class:`SimulationDiverged` carrying that partial run.
"""
from __future__ import annotations

import importlib.metadata
import math
from functools import lru_cache
from typing import Callable

import numpy as np

from .errors import ObsMujocoError, ScenarioError, SimulationDiverged
from .run import Run
from .scenario import Scenario, Setup

PACKAGES = ("obs-mujoco", "mujoco", "pin", "numpy", "scipy", "cvxpy", "rerun-sdk")


@lru_cache(maxsize=1)
def package_versions() -> dict[str, str]:
    out = {}
    for p in PACKAGES:
        try:
            out[p] = importlib.metadata.version(p)
        except importlib.metadata.PackageNotFoundError:
            out[p] = "not installed"
    return out


class _Columns:
    """Preallocated storage for one named group of per-sample values."""

    def __init__(self, n: int, sample: dict[str, float | np.ndarray]) -> None:
        self.data = {k: np.zeros((n,) + np.shape(v)) for k, v in sample.items()}

    def put(self, k: int, values: dict[str, float | np.ndarray]) -> None:
        for name, v in values.items():
            self.data[name][k] = v

    def upto(self, n: int) -> dict[str, np.ndarray]:
        return {name: a[:n].copy() for name, a in self.data.items()}


def simulate(scenario: Scenario | Setup, *, setup: Setup | None = None,
             raise_on_divergence: bool = True,
             progress: Callable[[float], None] | None = None) -> Run:
    """Run a scenario (or a bare :class:`Setup`) and return its :class:`Run`.

    ``setup``, if given, is the scenario already built (the caller keeps its plant, e.g. for
    the recording). With ``raise_on_divergence=False`` a diverged run is returned with
    ``meta['diverged_at']`` set instead of raising.
    """
    if setup is None:
        setup = scenario.build() if isinstance(scenario, Scenario) else scenario
    seed = int(scenario.settings()["seed"]) if isinstance(scenario, Scenario) else 0
    plant, ctrl = setup.plant, setup.controller
    if ctrl is None:
        raise ObsMujocoError("setup has no controller")
    spec = plant.spec
    Ts = setup.Ts
    N = int(round(setup.horizon / Ts)) + 1
    t = np.arange(N) * Ts

    w0 = np.asarray(setup.disturbance(0.0))
    if w0.shape != (len(spec.w),):
        raise ScenarioError(f"disturbance gives shape {w0.shape}, the plant's w channels "
                            f"({', '.join(spec.w.names) or 'none'}) need ({len(spec.w)},)")
    y_true = plant.reset(seed)
    setup.actuators.reset()
    y = setup.sensors(0.0, y_true)
    r = np.asarray(setup.reference(0.0), dtype=float)
    ctrl.reset(0.0, y, r)
    for m in setup.monitors:
        m.reset(0.0, y)

    X = np.zeros((N, len(spec.state)))
    Y = np.zeros((N, len(spec.y)))
    U = np.zeros((N, len(spec.u)))
    W = np.zeros((N, len(spec.w)))
    R = np.zeros((N,) + r.shape)
    sig: _Columns | None = None
    mon: list[_Columns] = []
    applied = np.zeros((N, len(spec.u))) if setup.actuators.active else None
    w_fn = setup.disturbance
    bound = setup.state_bound
    report_every = max(1, N // 100)
    done, failure = N, None

    sensors = setup.sensors if setup.sensors.active else None
    reference, actuators, annotations = setup.reference, setup.actuators, setup.annotations
    times = t.tolist()   # Python floats, cheaper per step than indexing the array
    x = plant.state      # read once per step: after advance, for the check and the next row
    for k in range(N):
        tk = times[k]
        if k:
            y = plant.measure() if sensors is None else sensors(tk, plant.measure())
            r = reference(tk)
        u = np.asarray(ctrl(tk, y, r), dtype=float)
        s = ctrl.signals()
        if sig is None:
            sig = _Columns(N, s)
        sig.put(k, s)
        for i, m in enumerate(setup.monitors):
            m(tk, y, u)
            ms = m.signals()
            if len(mon) <= i:
                mon.append(_Columns(N, ms))
            mon[i].put(k, ms)
        ua = actuators(tk, u) if applied is not None else u
        X[k] = x
        Y[k], U[k], R[k], W[k] = y, u, r, w_fn(tk)
        if applied is not None:
            applied[k] = ua
        if progress is not None and k % report_every == 0:
            progress(k / (N - 1) if N > 1 else 1.0)
        if not math.isfinite(u.sum()):
            done, failure = k + 1, SimulationDiverged(
                tk, X[k], list(spec.state.names), "controller output is not finite")
            break
        if k == N - 1:
            break
        try:
            plant.advance(ua, w_fn, Ts)
        except SimulationDiverged as exc:
            done, failure = k + 1, exc
            break
        x = plant.state
        if not np.abs(x).max() <= bound:  # also catches NaN
            reason = ("state is not finite" if not np.all(np.isfinite(x)) else
                      f"|state| exceeds the bound {bound:g}")
            done, failure = k + 1, SimulationDiverged(t[k + 1], x, list(spec.state.names), reason)
            break

    arrays = {
        "state": dict(zip(spec.state.names, X[:done].T.copy())),
        "y": dict(zip(spec.y.names, Y[:done].T.copy())),
        "u": dict(zip(spec.u.names, U[:done].T.copy())),
        "r": _reference_arrays(setup.reference_names, R[:done]),
        "w": dict(zip(spec.w.names, W[:done].T.copy())),
        "signals": sig.upto(done) if sig is not None else {},
    }
    units = {g: dict(zip(grp.names, grp.units)) for g, grp in
             (("state", spec.state), ("y", spec.y), ("u", spec.u), ("w", spec.w))}
    units["signals"] = dict(ctrl.signal_units)
    for m, cols in zip(setup.monitors, mon):
        for name, a in cols.upto(done).items():
            arrays["signals"][f"{m.name}.{name}"] = a
            if name in m.signal_units:
                units["signals"][f"{m.name}.{name}"] = m.signal_units[name]
    truth = plant.truth(t[:done], X[:done], (U if applied is None else applied)[:done], W[:done])
    for name, f in annotations.items():
        truth[name] = np.array([f(tk) for tk in t[:done]])
    for name, a in truth.items():
        arrays["signals"][f"truth.{name}"] = a
    if applied is not None:
        for name, a in zip(spec.u.names, applied[:done].T):
            arrays["signals"][f"u_applied.{name}"] = a.copy()
    meta = {
        "scenario": scenario.name if isinstance(scenario, Scenario) else None,
        "controller": scenario.controller if isinstance(scenario, Scenario) else
        type(ctrl).__name__,
        "settings": scenario.settings() if isinstance(scenario, Scenario) else {},
        "seed": seed,
        "Ts": Ts,
        "horizon": setup.horizon,
        "tracking": setup.tracking,
        "versions": dict(package_versions()),
        "diverged_at": None,
    }
    run = Run(t[:done].copy(), arrays, units, meta)
    if setup.derived is not None and done:
        arrays["signals"].update(setup.derived(run))
    if failure is not None:
        meta.update(diverged_at=failure.time, divergence=str(failure),
                    diverged_state=dict(zip(spec.state.names, failure.state.tolist())))
        failure.run = run
        if raise_on_divergence:
            raise failure
    elif progress is not None:
        progress(1.0)
    return run


def _reference_arrays(names: tuple[str, ...], R: np.ndarray) -> dict[str, np.ndarray]:
    """Reference value ``<name>`` and derivatives ``<name>_d<k>`` from R of shape (N, K+1, n)."""
    out = {}
    if R.ndim == 2:  # a reference without derivatives
        R = R[:, None, :]
    for j, name in enumerate(names):
        out[name] = R[:, 0, j].copy()
        for k in range(1, R.shape[1]):
            out[f"{name}_d{k}"] = R[:, k, j].copy()
    return out
