"""Error hierarchy: every message names the file, parameter, value or time at fault."""

from __future__ import annotations

import difflib
from functools import partial
from typing import Any

import numpy as np


class ObsMujocoError(Exception):
    """Base class of every error the testbed raises on purpose. It pickles with the arguments
    it was made with (an error raised in a worker process arrives whole: type, message and
    attributes), whatever its subclass's constructor takes."""

    _given: tuple[tuple[Any, ...], dict[str, Any]]

    def __new__(cls, *args: Any, **kwargs: Any) -> ObsMujocoError:
        self = super().__new__(cls, *args)
        self._given = (args, kwargs)
        return self

    def __reduce__(self) -> tuple:
        args, kwargs = self._given
        return partial(type(self), **kwargs), args, self.__dict__


class ModelError(ObsMujocoError):
    """A model file or model parameter is missing, malformed or invalid."""


class ScenarioError(ObsMujocoError):
    """An unknown scenario, controller or setting, or an invalid setting value. With ``given``
    (the name asked for) the close matches among ``valid`` are suggested instead of the whole
    list; with no close match the whole list is shown."""

    def __init__(
        self,
        message: str,
        valid: list[str] | None = None,
        given: str | None = None,
        where: str = "",
    ) -> None:
        close = _close(given, valid or []) if given else []
        if close:
            more = f" ({len(valid or [])} valid{': ' + where if where else ''})"
            message = f"{message}; did you mean {' or '.join(close)}?{more}"
        elif valid:
            message = f"{message}; valid: {', '.join(valid)}"
        super().__init__(message)
        self.valid = list(valid or [])


def _close(given: str, valid: list[str]) -> list[str]:
    """The (at most three) names of ``valid`` closest to ``given``, case aside."""
    lower = {v.lower(): v for v in valid}
    return [
        lower[m] for m in difflib.get_close_matches(given.lower(), list(lower), n=3, cutoff=0.6)
    ]


class OutputError(ObsMujocoError):
    """A run, report or campaign cannot be written (or read back): names the path."""


class SynthesisInfeasible(ObsMujocoError):
    """A synthesis (LMI, Riccati) has no solution; carries the solver status."""

    def __init__(self, problem: str, status: str, solver: str | None = None) -> None:
        where = f" ({solver})" if solver else ""
        super().__init__(f"synthesis '{problem}' infeasible: solver status {status}{where}")
        self.problem = problem
        self.status = status
        self.solver = solver


class SimulationDiverged(ObsMujocoError):
    """The state became non-finite or left the scenario bound; carries the partial Run."""

    def __init__(
        self, time: float, state: np.ndarray, names: list[str], reason: str, run: Any = None
    ) -> None:
        shown = ", ".join(f"{n}={v:.4g}" for n, v in zip(names, np.asarray(state, float)))
        super().__init__(f"simulation diverged at t={time:.6g} s ({reason}); state: {shown}")
        self.time = time
        self.state = np.asarray(state, float)
        self.reason = reason
        self.run = run
