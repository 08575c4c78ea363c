"""The one sampled-data loop.

Every control period ``Ts``, at ``t_k = k Ts``::

    y  = sensors(t_k, plant.measure())   noise, sensor faults
    r  = reference(t_k)                  value and derivatives
    u  = controller(t_k, y, r)           observers live inside observer-based controllers
    monitors.update(t_k, y, u)           estimators and detectors beside the loop
    u' = actuators(t_k, u)               saturation, actuator faults
    plant.advance(u', w, Ts)             u' held (zero-order hold); w evaluated by the plant

Each controller and monitor gets the measurements and inputs it declared by name (see
:mod:`obs_mujoco.wiring`). Ground truth (``plant.truth``, the rig's ``truth`` functions) is
computed from the recorded arrays after the loop. Arrays are preallocated for the whole horizon;
a divergence truncates them to the samples completed and raises :class:`SimulationDiverged`
carrying that partial run.
"""

from __future__ import annotations

import hashlib
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from controllers.base import Controller, Observer, ReportsSignals, Signals

from .errors import ModelError, ScenarioError, SimulationDiverged
from .rig import Rig
from .run import Run
from .signals import sample_disturbance, sample_reference
from .wiring import Wire, wire_controller, wire_observer

Progress = Callable[[float], None]
# the reductions of the per-step checks, called directly (the array methods add a Python layer)
_max = np.maximum.reduce
#: what a controller raises when its arithmetic meets infinities or NaNs: a divergence
NUMERIC_FAILURES = (np.linalg.LinAlgError, FloatingPointError, ZeroDivisionError, OverflowError)
#: the largest run the loop allocates (bytes of the per-sample arrays); override with the
#: environment variable OBS_MUJOCO_MAX_RUN_BYTES
MAX_RUN_BYTES = 4 * 2**30


def preflight(rig: Rig, r0: np.ndarray) -> int:
    """The number of samples of the run, refused with a clear estimate when their arrays would
    exceed :data:`MAX_RUN_BYTES`."""
    spec = rig.plant.spec
    n = int(round(rig.horizon / rig.Ts)) + 1
    columns = len(spec.state) + len(spec.y) + 2 * len(spec.u) + len(spec.w) + r0.size
    estimate = 3.0 * 8 * n * max(columns, 1)  # the groups, the controller's signals, copies
    limit = float(os.environ.get("OBS_MUJOCO_MAX_RUN_BYTES", MAX_RUN_BYTES))
    if estimate > limit:
        raise ScenarioError(
            f"horizon {rig.horizon:g} s at a control period of {rig.Ts:g} s is "
            f"{n:.3g} samples, about {estimate / 2**30:.3g} GiB of arrays; the "
            f"limit is {limit / 2**30:.3g} GiB: shorten --duration"
        )
    return n


class _SignalRows:
    """Preallocated storage for one object's signals: one row per sample, laid out (names,
    shapes) from its first report; the object writes each row itself
    (:meth:`~controllers.base.ReportsSignals.write_signals`)."""

    def __init__(self, n: int, sample: Signals) -> None:
        self.shapes = {k: np.shape(v) for k, v in sample.items()}
        sizes = [math.prod(shape) for shape in self.shapes.values()]
        self.ends = np.cumsum(sizes, dtype=int).tolist()
        self.data = np.zeros((n, sum(sizes)))

    def upto(self, n: int, copy: bool = True) -> dict[str, np.ndarray]:
        """Each signal over the first n samples, shaped (n,) + its shape."""
        out, a = {}, 0
        for (name, shape), b in zip(self.shapes.items(), self.ends):
            col = self.data[:n, a:b].reshape((n,) + shape)
            out[name], a = col.copy() if copy else col, b
        return out


@dataclass
class _Record:
    """The arrays of one run, preallocated for ``n`` samples."""

    X: np.ndarray
    Y: np.ndarray
    U: np.ndarray
    W: np.ndarray
    R: np.ndarray
    applied: np.ndarray | None
    signals: _SignalRows | None = None
    monitors: list[_SignalRows] = field(default_factory=list)


def stream(root: np.random.SeedSequence, key: str) -> np.random.SeedSequence:
    """The run's random stream named ``key``: a child of ``root`` keyed by a hash of the name,
    so that an element's draws never depend on which other random elements the run holds."""
    word = int.from_bytes(hashlib.sha256(key.encode()).digest()[:4], "little")
    return np.random.SeedSequence(root.entropy, spawn_key=(*root.spawn_key, word))


def random_roles(rig: Rig, controller: object, monitors: Sequence[object] = ()) -> dict[str, Any]:
    """Every element of a run that draws random numbers, by the name of its stream: the rig's
    roles, ``controller`` and ``monitor.<i>.<class>``."""
    roles = dict(rig.random_elements())
    if hasattr(controller, "reseed"):
        roles["controller"] = controller
    roles |= {
        f"monitor.{i}.{type(m).__name__}": m for i, m in enumerate(monitors) if hasattr(m, "reseed")
    }
    return roles


def seed_random_elements(
    rig: Rig,
    seed: int | np.random.SeedSequence,
    controller: object = None,
    monitors: Sequence[object] = (),
) -> np.random.SeedSequence:
    """One ``SeedSequence`` for the run; each random element reseeded from the stream of its
    role (:func:`stream`, :func:`random_roles`)."""
    root = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(int(seed))
    for role, element in random_roles(rig, controller, monitors).items():
        element.reseed(stream(root, role))
    return root


def drawn_truth(rig: Rig, controller: object, monitors: Sequence[object] = ()) -> dict[str, Any]:
    """What the random elements drew that is ground truth (a Monte Carlo plant's parameters, a
    filter's initial error), by role, from those that report it (``drawn()``)."""
    roles = random_roles(rig, controller, monitors)
    return {role: x.drawn() for role, x in roles.items() if hasattr(x, "drawn")}


def new_record(rig: Rig, t: np.ndarray, r0: np.ndarray) -> _Record:
    """The arrays of a run at the sample times ``t``; the reference and the disturbance (pure
    functions of time) are sampled here, before the loop, not in it (``r0``: the reference at
    t = 0, which the sampled rows must match in shape)."""
    spec = rig.plant.spec
    W = sample_disturbance(rig.w, t)
    if W.shape[1:] != (len(spec.w),):
        raise ScenarioError(
            f"disturbance gives shape {W.shape[1:]}, the plant's w channels "
            f"({', '.join(spec.w.names) or 'none'}) need ({len(spec.w)},)"
        )
    R = sample_reference(rig.reference, t)
    if R.shape[1:] != r0.shape:
        raise ScenarioError(
            f"reference gives shape {R.shape[1:]} when sampled, {r0.shape} at t = 0"
        )
    X, Y, U = (np.zeros((len(t), len(g))) for g in (spec.state, spec.y, spec.u))
    return _Record(
        X, Y, U, W=W, R=R, applied=np.zeros((len(t), len(spec.u))) if rig.actuators.active else None
    )


def simulate(
    rig: Rig,
    controller: Controller,
    *,
    seed: int | np.random.SeedSequence = 0,
    monitors: Sequence[Observer] = (),
    raise_on_divergence: bool = True,
    progress: Progress | None = None,
) -> Run:
    """Run the loop over the rig's horizon and return the :class:`Run`.

    With ``raise_on_divergence=False`` a diverged run is returned with ``meta['diverged_at']``
    set instead of raising."""
    spec = rig.plant.spec
    wire, order = wire_controller(controller, spec)
    mwires = [wire_observer(m, spec) for m in monitors]
    r0 = np.asarray(rig.reference(0.0), dtype=float)
    n = preflight(rig, r0)
    root = seed_random_elements(rig, seed, controller, monitors)
    t = np.arange(n) * rig.Ts
    rec = new_record(rig, t, r0)
    done, failure = _run_loop(
        rig, controller, wire, order, list(zip(monitors, mwires)), t, rec, progress
    )
    run = _assemble(rig, controller, monitors, t[:done], rec, done, copy=False)
    run.meta.update(seed=root.entropy, Ts=rig.Ts, horizon=rig.horizon, diverged_at=None)
    drawn = drawn_truth(rig, controller, monitors)
    if drawn:
        run.meta["drawn"] = drawn
    if failure is not None:
        run.meta.update(
            diverged_at=failure.time,
            divergence=str(failure),
            diverged_state=dict(zip(spec.state.names, failure.state.tolist())),
        )
        failure.run = run
        if raise_on_divergence:
            raise failure
    elif progress is not None:
        progress(1.0)
    return run


class Stepper:
    """The loop's arithmetic for one sample at a time, shared by :func:`simulate` and the dm_env
    environment: :meth:`start` resets the plant, actuators and monitors and gives y_0;
    :meth:`measure` gives (y_k, r_k); :meth:`apply` records sample k with the command u_k,
    updates the monitors and advances the plant (None, or the divergence it met).

    The plant writes its state straight into the record's next row. The per-step checks are
    one dot product each, exact or backed by the exact test: ``u·0`` is 0 exactly when every
    entry of u is finite; ``x·x <= (bound (1 - 1e-12))^2`` implies ``max |x_i| <= |x| < bound``
    and only when it fails (or, for a bound above 1e150, where x·x could overflow, always) is
    ``max |x_i| <= bound`` evaluated; with no bound, ``x·0 == 0`` (x finite) is enough."""

    def __init__(
        self, rig: Rig, monitors: list[tuple[Observer, Wire]], t: np.ndarray, rec: _Record
    ) -> None:
        self.rig, self.monitors, self.t, self.rec = rig, monitors, t, rec
        self.n = len(t)
        self.sensors = rig.sensors if rig.sensors.active else None
        self.names = list(rig.plant.spec.state.names)
        bound = rig.state_bound
        self._sure = (bound * (1.0 - 1e-12)) ** 2 if bound <= 1e150 else None
        self._unbounded = bound == math.inf
        self._zero_u = np.zeros(rec.U.shape[1])
        self._zero_x = np.zeros(rec.X.shape[1])

    def start(self) -> np.ndarray:
        """Reset plant, actuators and monitors; the first (sensed) measurement."""
        rig = self.rig
        rig.sensors.reset()
        y = rig.sensors(0.0, rig.plant.reset())
        rig.actuators.reset()
        for m, w in self.monitors:
            m.reset(0.0, w.pick_y(y))
        rig.plant.write_state(self.rec.X[0])
        return y

    def measure(self, tk: float) -> np.ndarray:
        plant = self.rig.plant
        return plant.measure() if self.sensors is None else self.sensors(tk, plant.measure())

    def apply(
        self, k: int, tk: float, y: np.ndarray, u: np.ndarray, reporter: ReportsSignals | None
    ) -> SimulationDiverged | None:
        """Record sample k with the signals of ``reporter`` (its state row was written when
        the plant reached it; the reference and disturbance rows were sampled before the
        loop)."""
        rec, rig = self.rec, self.rig
        _put_signals(rec, k, self.n, reporter, self.monitors, tk, y, u)
        rec.Y[k], rec.U[k] = y, u
        if rec.applied is not None:
            ua = rec.applied[k] = rig.actuators(tk, u)
        else:
            ua = u
        if u.dot(self._zero_u) != 0.0:
            return SimulationDiverged(tk, rec.X[k], self.names, "controller output is not finite")
        if k == self.n - 1:
            return None
        try:
            rig.plant.advance(ua, rig.w, rig.Ts)
        except SimulationDiverged as exc:
            return exc
        x = rec.X[k + 1]
        rig.plant.write_state(x)
        within = (
            x.dot(x) <= self._sure
            if self._sure is not None
            else self._unbounded and x.dot(self._zero_x) == 0.0
        )
        if not within and not _max(np.abs(x)) <= rig.state_bound:  # NaN too
            reason = (
                "state is not finite"
                if not np.all(np.isfinite(x))
                else f"|state| exceeds the bound {rig.state_bound:g}"
            )
            return SimulationDiverged(self.t[k + 1], x.copy(), self.names, reason)
        return None


def _run_loop(
    rig: Rig,
    ctrl: Controller,
    wire: Wire,
    order: np.ndarray | None,
    monitors: list[tuple[Observer, Wire]],
    t: np.ndarray,
    rec: _Record,
    progress: Progress | None,
) -> tuple[int, SimulationDiverged | None]:
    """The sampled-data loop; returns the number of samples completed and the failure."""
    step = Stepper(rig, monitors, t, rec)
    n, ysel, R = len(t), wire.y, rec.R
    y = step.start()
    ctrl.reset(0.0, wire.pick_y(y), R[0])
    report_every = max(1, n // 100)
    times = t.tolist()  # Python floats, cheaper per step than indexing the array
    for k in range(n):
        tk = times[k]
        if k:
            y = step.measure(tk)
        try:
            u = np.asarray(ctrl(tk, y if ysel is None else y[ysel], R[k]), dtype=float)
        except NUMERIC_FAILURES as exc:  # its own state blew up (an inverse of an inf matrix)
            state = rec.X[k].copy()
            return k, SimulationDiverged(tk, state, step.names, f"the controller failed: {exc}")
        if order is not None:
            u = u[order]
        failure = step.apply(k, tk, y, u, ctrl)
        if progress is not None and k % report_every == 0:
            progress(k / (n - 1) if n > 1 else 1.0)
        if failure is not None:
            return k + 1, failure
    return n, None


def _put_signals(
    rec: _Record,
    k: int,
    n: int,
    reporter: ReportsSignals | None,
    monitors: list[tuple[Observer, Wire]],
    tk: float,
    y: np.ndarray,
    u: np.ndarray,
) -> None:
    """The controller's signals of sample k (none when ``reporter`` is None: a dm_env action
    the controller did not compute), then each monitor's update and signals."""
    if reporter is not None:
        if rec.signals is None:
            rec.signals = _SignalRows(n, reporter.signals())
        reporter.write_signals(rec.signals.data[k])
    for i, (m, w) in enumerate(monitors):
        m.update(tk, w.pick_y(y), w.pick_u(u))
        if len(rec.monitors) <= i:
            rec.monitors.append(_SignalRows(n, m.signals()))
        m.write_signals(rec.monitors[i].data[k])


def _assemble(
    rig: Rig,
    ctrl: Controller,
    monitors: Sequence[Observer],
    t: np.ndarray,
    rec: _Record,
    done: int,
    copy: bool = True,
) -> Run:
    """Named arrays and units of the samples completed, ground truth computed from them. With
    ``copy=False`` the arrays are views of the record (the loop is over and drops it); an
    episode that goes on recording asks for copies."""
    spec = rig.plant.spec
    cols = (lambda A: A[:done].T.copy()) if copy else (lambda A: A[:done].T)
    arrays = {
        "state": dict(zip(spec.state.names, cols(rec.X))),
        "y": dict(zip(spec.y.names, cols(rec.Y))),
        "u": dict(zip(spec.u.names, cols(rec.U))),
        "r": _reference_arrays(tuple(rig.reference.names), rec.R[:done], copy),
        "w": dict(zip(spec.w.names, cols(rec.W))),
        "signals": rec.signals.upto(done, copy) if rec.signals is not None else {},
    }
    units = {
        g: dict(zip(grp.names, grp.units))
        for g, grp in (("state", spec.state), ("y", spec.y), ("u", spec.u), ("w", spec.w))
    }
    units["signals"] = dict(ctrl.signal_units)
    for m, mcols in zip(monitors, rec.monitors):
        for name, a in mcols.upto(done, copy).items():
            if f"{m.name}.{name}" in arrays["signals"]:
                raise ModelError(
                    f"monitor '{m.name}' records signal '{m.name}.{name}', which "
                    f"the controller records too: rename the monitor"
                )
            arrays["signals"][f"{m.name}.{name}"] = a
            if name in m.signal_units:
                units["signals"][f"{m.name}.{name}"] = m.signal_units[name]
    held = rec.U if rec.applied is None else rec.applied
    truth = rig.plant.truth(t, rec.X[:done], held[:done], rec.W[:done])
    if set(truth) != set(spec.truth.names):
        raise ModelError(
            f"plant ground truth gives {sorted(truth)}, its spec declares "
            f"{sorted(spec.truth.names)}"
        )
    units["signals"].update({f"truth.{k}": u for k, u in zip(spec.truth.names, spec.truth.units)})
    for name, f in rig.truth.items():
        truth[name] = np.array([f(tk) for tk in t])
    units["signals"].update({f"truth.{k}": u for k, u in rig.truth_units.items()})
    for name, a in truth.items():
        arrays["signals"][f"truth.{name}"] = a
    if rec.applied is not None:
        for name, a in zip(spec.u.names, cols(rec.applied)):
            arrays["signals"][f"u_applied.{name}"] = a
    return Run(t.copy(), arrays, units, {})


def _reference_arrays(
    names: tuple[str, ...], R: np.ndarray, copy: bool = True
) -> dict[str, np.ndarray]:
    """Reference value ``<name>`` and derivatives ``<name>_d<k>`` from R of shape (N, K+1, n)."""
    out = {}
    if R.ndim == 2:  # a reference without derivatives
        R = R[:, None, :]
    for j, name in enumerate(names):
        for k in range(R.shape[1]):
            col = R[:, k, j]
            out[name if k == 0 else f"{name}_d{k}"] = col.copy() if copy else col
    return out
