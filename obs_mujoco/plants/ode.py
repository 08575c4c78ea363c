"""ODE plant: ``x' = f(t, x, u, w(t))``, ``y = h(t, x, u)``, fixed-step classical RK4 or a stiff
adaptive solver of scipy between samples."""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np
from scipy.integrate import solve_ivp

from ..errors import ModelError, SimulationDiverged
from . import rk4
from .base import Disturbance, Plant, PlantSpec, check_period
from .rk4 import rk4_stepper
from .validation import MIN_TIMESTEP

Rhs = Callable[[float, np.ndarray, np.ndarray, np.ndarray], np.ndarray]
Output = Callable[[float, np.ndarray, np.ndarray], np.ndarray]
Truth = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], dict[str, np.ndarray]]
STIFF = ("LSODA", "BDF", "Radau")
#: the most right-hand sides a stiff solver may evaluate over one control period (chapter 4's
#: model takes at most 41 in its book scenarios, about 1100 for a feed of 1e100)
MAX_STIFF_EVALUATIONS = 20_000


class _TooMuchWork(Exception):
    """A stiff solve exceeded :data:`MAX_STIFF_EVALUATIONS` (caught in the same module)."""


class CompiledRhs:
    """A numba right-hand side ``f(t, x, u, p)`` with its parameter array ``p``, integrated by
    the compiled RK4: ``steps``, the model's own cached stepper (see :mod:`.rk4`), or one built
    for ``f`` in this process (renormalising the slice ``normalize`` of the state after every
    step, if given)."""

    def __init__(
        self,
        f: rk4.Rhs,
        params: np.ndarray,
        normalize: slice | None = None,
        steps: rk4.Steps | None = None,
    ) -> None:
        self.f, self.params = f, np.ascontiguousarray(params, dtype=float)
        self.steps = (
            steps
            if steps is not None
            else rk4_stepper(f, *((normalize.start, normalize.stop) if normalize else (-1, -1)))
        )

    def __call__(self, t: float, x: np.ndarray, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        return self.f(t, x, u, self.params)


class OdePlant(Plant):
    """Book ODE model integrated by classical RK4 in ``substeps`` steps per control period.

    The input is held exactly at its sampled value over the period (zero-order hold); the
    disturbance ``w`` is evaluated at each RK4 stage time. A :class:`CompiledRhs` (numba, plant
    disturbances internal to it) is integrated by the compiled RK4 of the same scheme. ``project`` (optional) maps the state
    after each step back onto its manifold (e.g. quaternion renormalisation); ``truth``
    (optional) gives ground-truth diagnostics of a finished run, ``f(t, X, U, W)`` on the arrays
    of sample times, states, held inputs and disturbances.

    ``method="rk4"`` (default) steps RK4 ``Ts / step`` times per period; a stiff method (LSODA,
    BDF, Radau) integrates each period with scipy's ``solve_ivp`` (tolerances ``rtol``,
    ``atol``; ``step`` is then the largest internal step), the input held.
    """

    def __init__(
        self,
        spec: PlantSpec,
        rhs: Rhs,
        output: Output,
        x0: np.ndarray,
        step: float,
        project: Callable[[np.ndarray], np.ndarray] | None = None,
        truth: Truth | None = None,
        method: str = "rk4",
        rtol: float = 1e-8,
        atol: float = 1e-10,
    ) -> None:
        x0 = np.asarray(x0, dtype=float)
        if x0.shape != (len(spec.state),):
            raise ModelError(
                f"x0 has shape {x0.shape}, state {spec.state.names} needs ({len(spec.state)},)"
            )
        if not step >= MIN_TIMESTEP:
            raise ModelError(f"integration step must be >= {MIN_TIMESTEP:g} s, got {step}")
        if method != "rk4" and method not in STIFF:
            raise ModelError(f"ODE method '{method}' is not one of rk4, {', '.join(STIFF)}")
        if isinstance(rhs, CompiledRhs) and len(spec.w):
            raise ModelError(
                f"a compiled right-hand side takes no disturbance, but the plant "
                f"declares w channels {', '.join(spec.w.names)}: give the "
                f"disturbance to the rhs's parameters or use a Python rhs"
            )
        self.method, self.rtol, self.atol = method, rtol, atol
        self.spec = spec
        self.rhs = rhs
        self.output = output
        self.x0 = x0
        self.step = float(step)
        self.project = project
        self.truth_fn = truth
        self._x = x0.copy()
        self._t = 0.0
        self._u = np.zeros(len(spec.u))
        self._period = (float("nan"), 0)  # (Ts, substeps) of the last advance

    def reset(self) -> np.ndarray:
        self._x = self.x0.copy()
        self._t = 0.0
        self._u = np.zeros(len(self.spec.u))
        return self.measure()

    def advance(self, u: np.ndarray, w: Disturbance, Ts: float) -> None:
        u = self.check_input(u)
        if self.method != "rk4":
            self._advance_stiff(u, w, Ts)
            return
        if Ts != self._period[0]:
            self._period = (Ts, check_period(Ts, self.step, "integration step"))
        n = self._period[1]
        h = Ts / n
        if isinstance(self.rhs, CompiledRhs):  # the same scheme, compiled (no exogenous w)
            c = self.rhs
            self._x = c.steps(self._t, self._x, u, c.params, h, n)
            self._t += Ts
            self._u = u
            return
        f, x, t0 = self.rhs, self._x, self._t
        for i in range(n):
            t = t0 + i * h
            k1 = f(t, x, u, w(t))
            wm = w(t + 0.5 * h)
            k2 = f(t + 0.5 * h, x + (0.5 * h) * k1, u, wm)
            k3 = f(t + 0.5 * h, x + (0.5 * h) * k2, u, wm)
            k4 = f(t + h, x + h * k3, u, w(t + h))
            x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            if self.project is not None:
                x = self.project(x)
        self._x = x
        self._t = t0 + Ts
        self._u = u

    def _advance_stiff(self, u: np.ndarray, w: Disturbance, Ts: float) -> None:
        """One period with the stiff solver, u held; a failed solve, or one that needs more
        than :data:`MAX_STIFF_EVALUATIONS` right-hand sides (the state blowing up between two
        samples), is a divergence."""
        f, t0 = self.rhs, self._t
        count = itertools.count(1)

        def rhs(t: float, x: np.ndarray) -> np.ndarray:
            if next(count) > MAX_STIFF_EVALUATIONS:
                raise _TooMuchWork
            return f(t, x, u, w(t))

        try:
            sol = solve_ivp(
                rhs,
                (t0, t0 + Ts),
                self._x,
                method=self.method,
                rtol=self.rtol,
                atol=self.atol,
                max_step=self.step if np.isfinite(self.step) else np.inf,
            )
        except _TooMuchWork:
            raise SimulationDiverged(
                t0,
                self._x,
                list(self.spec.state.names),
                f"{self.method} needed more than {MAX_STIFF_EVALUATIONS} "
                f"right-hand sides in one period of {Ts:g}",
            ) from None
        if not sol.success:
            raise SimulationDiverged(
                t0, self._x, list(self.spec.state.names), f"{self.method} failed: {sol.message}"
            )
        self._x = sol.y[:, -1].copy()
        self._t = t0 + Ts
        self._u = u

    def truth(
        self, t: np.ndarray, X: np.ndarray, U: np.ndarray, W: np.ndarray
    ) -> dict[str, np.ndarray]:
        return {} if self.truth_fn is None else self.truth_fn(t, X, U, W)

    def measure(self) -> np.ndarray:
        return np.asarray(self.output(self._t, self._x, self._u), dtype=float)

    @property
    def state(self) -> np.ndarray:
        return self._x.copy()

    @property
    def time(self) -> float:
        return self._t
