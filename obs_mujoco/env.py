"""dm_env environments for every registered scenario, MuJoCo and ODE plants alike.

``make("ch07.mujoco", preset="P2")`` builds the scenario and returns a :class:`ScenarioEnv`
(a ``dm_env.Environment``). One step is one control period of the scenario, with the loop's own
arithmetic (:class:`obs_mujoco.loop.Stepper`): the action is the plant's input vector (in the
plant's input order, see :meth:`ScenarioEnv.action_spec`), then saturation and actuator faults,
the plant's disturbances and the sensors' noise act exactly as in ``simulate``, with the same
seeding. The observation is an ordered dict of the named measurements (``q1``, ``q1_dot``, ...)
and ``reference`` (value and derivatives). The episode ends at the scenario's horizon (a
truncation, discount 1) or when the run diverges (a termination, discount 0).

Reward (``reward=True``): minus the sum of squared tracking errors of the scenario's tracked
pairs of measured or true states at the sample, ``-Σ (measured - reference)^2``; otherwise 0.0.
A scenario that tracks nothing (an estimation or detection study) refuses ``reward=True``. The
reward is always a float64.

The scenario's own controller is built and seeded with every episode (:attr:`controller`);
:meth:`controller_action` computes its command from the current observation, so the book's
controller can be driven through the environment (and its signals are recorded). An episode is
a :class:`Run` (:meth:`run`) and can be saved with its recording like any run (:meth:`save`).
"""

from __future__ import annotations

from collections import OrderedDict
from pathlib import Path
from typing import Any

import dm_env
import numpy as np
from dm_env import specs

from controllers.base import Controller

from .errors import ScenarioError, SimulationDiverged
from .loop import Stepper, _assemble, drawn_truth, new_record, preflight, seed_random_elements
from .outputs import save_run
from .run import Run
from .runner import complete
from .scenario import Scenario
from .wiring import wire_controller, wire_observer


class ScenarioEnv(dm_env.Environment):
    """A scenario as a dm_env environment (see the module doc)."""

    def __init__(self, scenario: Scenario, reward: bool = False) -> None:
        self.scenario, self.with_reward = scenario, reward
        self.setup = scenario.build()
        self.rig, self.controller = self.setup.rig, self.setup.built()
        self.spec = self.rig.plant.spec
        self._wire, self._order = wire_controller(self.controller, self.spec)
        self._mwires = [(m, wire_observer(m, self.spec)) for m in self.setup.monitors]
        self._r0 = np.asarray(self.rig.reference(0.0), dtype=float)
        self._n = preflight(self.rig, self._r0)
        self._t = np.arange(self._n) * self.rig.Ts
        self._tracking = [
            self._locator(m) + self._locator(r)
            for m, r in self.setup.view.tracking
            if reward and m.split("/")[0] in ("state", "y")
        ]
        if reward and not self._tracking:
            raise ScenarioError(
                f"scenario '{scenario.name}' tracks no measured or true state, "
                f"so it has no tracking reward: make it with reward=False and "
                f"judge the episode by its run's metrics (env.run().metrics)"
            )
        self._stepper: Stepper | None = None
        self._failure: SimulationDiverged | None = None
        self._done = True

    # ------------------------------------------------------------------ specs
    def observation_spec(self) -> OrderedDict:
        out = OrderedDict(
            (n, specs.Array((), np.float64, name=f"{n} [{u}]"))
            for n, u in zip(self.spec.y.names, self.spec.y.units)
        )
        ref = ", ".join(self.rig.reference.names)
        out["reference"] = specs.Array(
            self._r0.shape, np.float64, name=f"reference ({ref}; derivatives along axis 0)"
        )
        return out

    def action_spec(self) -> specs.Array:
        name = ", ".join(f"{n} [{u}]" for n, u in zip(self.spec.u.names, self.spec.u.units))
        sat = self.rig.actuators.saturation
        shape = (len(self.spec.u),)
        if sat is None:
            return specs.Array(shape, np.float64, name=name)
        lo = np.broadcast_to(np.asarray(sat.lower, float), shape)
        hi = np.broadcast_to(np.asarray(sat.upper, float), shape)
        return specs.BoundedArray(shape, np.float64, lo, hi, name=name)

    # ------------------------------------------------------------------ episodes
    def reset(self) -> dm_env.TimeStep:
        seed = int(self.scenario.settings()["seed"])
        self._root = seed_random_elements(self.rig, seed, self.controller, self.setup.monitors)
        self._rec = new_record(self.rig, self._t, self._r0)
        self._stepper = Stepper(self.rig, self._mwires, self._t, self._rec)
        self._y = self._stepper.start()
        self._r = self._rec.R[0]
        self.controller.reset(0.0, self._wire.pick_y(self._y), self._r)
        self._k, self._completed, self._failure, self._done = 0, 0, None, False
        self._reporter: Controller | None = None
        return dm_env.restart(self._observation())

    def controller_action(self) -> np.ndarray:
        """The scenario controller's command at the current sample, in the plant's input
        order (its signals are recorded with the step that applies it)."""
        if self._stepper is None or self._done:
            raise ScenarioError("controller_action() needs a running episode: call reset()")
        y = self._y if self._wire.y is None else self._y[self._wire.y]
        u = np.asarray(self.controller(float(self._t[self._k]), y, self._r), dtype=float)
        self._reporter = self.controller
        return u if self._order is None else u[self._order]

    def step(self, action: Any) -> dm_env.TimeStep:
        if self._done or self._stepper is None:
            return self.reset()
        u = self._action(action)
        k = self._k
        reporter, self._reporter = self._reporter, None
        failure = self._stepper.apply(k, float(self._t[k]), self._y, u, reporter)
        self._completed = k + 1
        reward = self._reward(k)
        if failure is not None:
            self._failure, self._done = failure, True
            return dm_env.termination(reward, self._observation())
        if k == self._n - 1:
            self._done = True
            return dm_env.truncation(reward, self._observation())
        self._k = k + 1
        self._y = self._stepper.measure(float(self._t[k + 1]))
        self._r = self._rec.R[k + 1]
        return dm_env.transition(reward, self._observation())

    # ------------------------------------------------------------------ the episode as a run
    def run(self) -> Run:
        """The episode so far as a :class:`Run` (arrays up to the last step, metadata and
        metrics like any run; ``diverged_at`` set when it diverged)."""
        if self._stepper is None:
            raise ScenarioError("no episode yet: call reset()")
        done = self._completed
        run = _assemble(
            self.rig, self.controller, self.setup.monitors, self._t[:done], self._rec, done
        )
        run.meta.update(
            seed=self._root.entropy,
            Ts=self.rig.Ts,
            horizon=self.rig.horizon,
            diverged_at=None,
            source="dm_env episode",
        )
        drawn = drawn_truth(self.rig, self.controller, self.setup.monitors)
        if drawn:
            run.meta["drawn"] = drawn
        if self._failure is not None:
            f: SimulationDiverged = self._failure
            run.meta.update(
                diverged_at=f.time,
                divergence=str(f),
                diverged_state=dict(zip(self.spec.state.names, f.state.tolist())),
            )
        return complete(run, self.scenario, self.setup)

    def save(self, out_dir: str | Path, record: bool = True) -> Run:
        """Write the episode as a run folder (run.npz, run.json, run.png, run.rrd)."""
        run = self.run()
        save_run(run, self.setup, out_dir, record)
        return run

    # ------------------------------------------------------------------ helpers
    def _action(self, action: Any) -> np.ndarray:
        """The action as finite real floats in the inputs' order, or a ScenarioError saying
        what is wrong (a text, a complex number, NaN or inf, the wrong shape)."""
        names = ", ".join(self.spec.u.names)
        raw = np.asarray(action)
        if raw.dtype.kind not in "biuf":
            what = "complex" if raw.dtype.kind == "c" else f"not numbers ({raw.dtype})"
            raise ScenarioError(f"action is {what}; the inputs {names} take real numbers")
        u = raw.astype(float)
        if u.shape != (len(self.spec.u),):
            raise ScenarioError(
                f"action has shape {u.shape}, the inputs {names} need ({len(self.spec.u)},)"
            )
        if not np.isfinite(u).all():
            bad = [n for n, v in zip(self.spec.u.names, u) if not np.isfinite(v)]
            raise ScenarioError(f"action is not finite for {', '.join(bad)}: {u.tolist()}")
        return u

    def _observation(self) -> OrderedDict:
        out: OrderedDict[str, Any] = OrderedDict(
            (n, np.float64(v)) for n, v in zip(self.spec.y.names, self._y)
        )
        out["reference"] = np.array(self._r, dtype=float)
        return out

    def _locator(self, path: str) -> tuple[str, int, int]:
        """(group, derivative order, index) of a tracked array ``state/<n>``, ``y/<n>`` or
        ``r/<n>`` (``r/<n>_d<k>`` for a derivative)."""
        group, _, name = path.partition("/")
        if group == "r":
            base, _, order = name.rpartition("_d")
            if base and order.isdigit():
                return group, int(order), list(self.rig.reference.names).index(base)
            return group, 0, list(self.rig.reference.names).index(name)
        names = self.spec.state.names if group == "state" else self.spec.y.names
        return group, 0, list(names).index(name)

    def _value(self, k: int, where: tuple[str, int, int]) -> float:
        group, order, i = where
        if group == "r":
            R = self._rec.R[k]
            return float(R[i] if R.ndim == 1 else R[order, i])
        return float((self._rec.X if group == "state" else self._rec.Y)[k, i])

    def _reward(self, k: int) -> np.float64:
        if not self.with_reward:
            return np.float64(0.0)
        return -np.float64(
            sum((self._value(k, p[:3]) - self._value(k, p[3:])) ** 2 for p in self._tracking)
        )


def make(
    name: str,
    controller: str | None = None,
    *,
    reward: bool = False,
    challenges: dict[str, Any] | None = None,
    **settings: Any,
) -> ScenarioEnv:
    """The environment of scenario ``name`` with its settings (any scenario or controller
    setting by name, validated) and its challenges (``{"delay.action": 1}``, see
    :mod:`obs_mujoco.challenges`); ``controller`` chooses the scenario controller that
    :meth:`ScenarioEnv.controller_action` runs (default: the scenario's)."""
    return ScenarioEnv(Scenario.make(name, controller, settings, challenges or {}), reward=reward)
