"""Discrete-time plant: ``x(k+1) = F(k, x(k), u(k), w(k))``, ``y(k) = h(k, x(k))``, one step per
control period (the input is held for the step by construction)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..errors import ModelError
from .base import Disturbance, Plant, PlantSpec

StepMap = Callable[[int, np.ndarray, np.ndarray, np.ndarray], np.ndarray]
OutputMap = Callable[[int, np.ndarray], np.ndarray]


class DiscretePlant(Plant):
    """A book model given as a map stepped once per sample of period ``Ts``; ``w(t_k)`` is the
    exogenous input of step k (e.g. seeded process noise, :class:`~obs_mujoco.signals.SampledNoise`).
    ``truth`` (optional) gives ground-truth diagnostics of a finished run, as for ODE plants."""

    def __init__(
        self,
        spec: PlantSpec,
        step: StepMap,
        output: OutputMap,
        x0: np.ndarray,
        Ts: float,
        truth: Callable | None = None,
    ) -> None:
        x0 = np.asarray(x0, dtype=float)
        if x0.shape != (len(spec.state),):
            raise ModelError(
                f"x0 has shape {x0.shape}, state {spec.state.names} needs ({len(spec.state)},)"
            )
        if not (np.isfinite(Ts) and Ts > 0):
            raise ModelError(f"sample period Ts must be > 0, got {Ts}")
        self.spec, self.step, self.output, self.x0, self.Ts = spec, step, output, x0, float(Ts)
        self.truth_fn = truth
        self.reset()

    def reset(self) -> np.ndarray:
        self._x, self._k = self.x0.copy(), 0
        return self.measure()

    def advance(self, u: np.ndarray, w: Disturbance, Ts: float) -> None:
        if abs(Ts - self.Ts) > 1e-12 * self.Ts:
            raise ModelError(
                f"a discrete plant of sample period {self.Ts:g} s is stepped with Ts = {Ts:g} s"
            )
        u = self.check_input(u)
        self._x = np.asarray(self.step(self._k, self._x, u, w(self._k * self.Ts)), dtype=float)
        self._k += 1

    def measure(self) -> np.ndarray:
        return np.asarray(self.output(self._k, self._x), dtype=float)

    def truth(
        self, t: np.ndarray, X: np.ndarray, U: np.ndarray, W: np.ndarray
    ) -> dict[str, np.ndarray]:
        return {} if self.truth_fn is None else self.truth_fn(t, X, U, W)

    @property
    def state(self) -> np.ndarray:
        return self._x.copy()

    @property
    def time(self) -> float:
        return self._k * self.Ts
