"""The plant interface shared by MuJoCo, ODE and discrete-time plants."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import ModelError

Disturbance = Callable[[float], np.ndarray]


@dataclass(frozen=True)
class SignalGroup:
    """Names and SI units of one vector signal (u, w, y or state)."""

    names: tuple[str, ...]
    units: tuple[str, ...]

    def __post_init__(self) -> None:
        if len(self.names) != len(self.units):
            raise ModelError(f"signal names {self.names} and units {self.units} differ in length")
        if len(set(self.names)) != len(self.names):
            raise ModelError(f"duplicate signal names in {self.names}")

    @classmethod
    def of(cls, names: tuple[str, ...] | list[str], unit: str | tuple[str, ...]) -> SignalGroup:
        names = tuple(names)
        units = (unit,) * len(names) if isinstance(unit, str) else tuple(unit)
        return cls(names, units)

    def __len__(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        try:
            return self.names.index(name)
        except ValueError:
            raise ModelError(f"no signal '{name}'; valid: {', '.join(self.names)}") from None


NO_SIGNALS = SignalGroup((), ())


@dataclass(frozen=True)
class PlantSpec:
    """Signal spec of a plant: inputs u, disturbances w, measurements y, ground-truth state, and
    the ground-truth diagnostics it reports after a run (``truth``: e.g. a state-dependent
    perturbation inside the plant, recorded as ``signals/truth.<name>``)."""

    u: SignalGroup
    w: SignalGroup
    y: SignalGroup
    state: SignalGroup
    truth: SignalGroup = NO_SIGNALS


class Plant(ABC):
    """A plant advanced by a sampled-data loop with a zero-order-held input.

    ``w`` is a function of time; the plant evaluates it at its own substep times.
    """

    spec: PlantSpec

    @abstractmethod
    def reset(self) -> np.ndarray:
        """Restore the initial condition and return the first measurement."""

    @abstractmethod
    def advance(self, u: np.ndarray, w: Disturbance, Ts: float) -> None:
        """Hold ``u`` for ``Ts`` seconds and integrate."""

    @abstractmethod
    def measure(self) -> np.ndarray:
        """The exact (noise-free) measurement ``y`` at the current time."""

    @property
    @abstractmethod
    def state(self) -> np.ndarray:
        """Named ground truth (``spec.state.names``), a copy."""

    @property
    @abstractmethod
    def time(self) -> float:
        """Plant time in seconds."""

    def write_state(self, out: np.ndarray) -> None:
        """Write :attr:`state` into ``out`` (a row of the run's record)."""
        out[:] = self.state

    def truth(
        self, t: np.ndarray, X: np.ndarray, U: np.ndarray, W: np.ndarray
    ) -> dict[str, np.ndarray]:
        """Ground-truth diagnostics of a finished run (e.g. a chapter's true lumped
        perturbation), from the sample times, states, applied inputs (held after each sample)
        and disturbances; recorded, never shown to the controller. Arrays: time first; the keys
        are ``spec.truth.names``."""
        return {}

    def check_input(self, u: np.ndarray) -> np.ndarray:
        u = np.asarray(u, dtype=float)
        if u.shape != (len(self.spec.u.names),):
            raise ModelError(
                f"input has shape {u.shape}, plant expects ({len(self.spec.u)},) "
                f"for {', '.join(self.spec.u.names)}"
            )
        return u


def check_period(Ts: float, step: float, what: str) -> int:
    """Number of integer substeps of length ``step`` in ``Ts`` (error if it is not an integer)."""
    if not (np.isfinite(Ts) and Ts > 0):
        raise ModelError(f"control period Ts must be > 0, got {Ts}")
    if not (np.isfinite(step) and step > 0):
        raise ModelError(f"{what} must be > 0, got {step}")
    n = round(Ts / step)
    if n < 1 or abs(n * step - Ts) > 1e-9 * Ts:
        raise ModelError(
            f"{what}={step} does not divide the control period Ts={Ts} "
            f"(Ts/{what} = {Ts / step:.6g} is not an integer)"
        )
    return n
