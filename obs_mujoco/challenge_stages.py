"""The elements challenges add to a rig's sensors and actuators (see :mod:`.challenges`).

Each acts in place on one sample, ``apply(t, x)``, after :meth:`bind` resolved its channels and
:meth:`reset` cleared what a previous run left; the random ones draw from the run's stream of
their key (``reseed``). Each records what it did per sample for the run's ground truth.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from .challenges import Challenge
from .errors import ScenarioError
from .plants.base import SignalGroup
from .wiring import resolve


class Stage(Protocol):
    """A challenge acting on the measurement or command vector."""

    def bind(self, group: SignalGroup) -> None: ...
    def reset(self) -> None: ...
    def apply(self, t: float, x: np.ndarray) -> None: ...


def _generator(rng: np.random.Generator | None, who: str) -> np.random.Generator:
    if rng is None:
        raise ScenarioError(f"{who} has no generator: the run's seed was not spawned to it")
    return rng


@dataclass
class Delay:
    """``x_k <- x_(k - n(t))``, n(t) whole control periods (the challenge's level at t,
    rounded); before n samples have passed, the first sample."""

    challenge: Challenge
    _past: deque[np.ndarray] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.reset()

    def bind(self, group: SignalGroup) -> None:
        """The whole vector is delayed."""

    def reset(self) -> None:
        self._past = deque(maxlen=int(self.challenge.value) + 1)

    def apply(self, t: float, x: np.ndarray) -> None:
        self._past.append(x.copy())
        n = int(round(self.challenge.level(t)))
        x[:] = self._past[-1 - n] if n < len(self._past) else self._past[0]


@dataclass
class Dropout:
    """Each entry of each sample after the first is lost with probability p(t) (one uniform
    draw per entry per sample); a lost entry keeps the last value received."""

    challenge: Challenge
    rng: np.random.Generator | None = field(default=None, repr=False)
    lost: list[np.ndarray] = field(default_factory=list, init=False, repr=False)
    _last: np.ndarray | None = field(default=None, init=False, repr=False)

    def reseed(self, seed: np.random.SeedSequence) -> None:
        self.rng = np.random.default_rng(seed)

    def bind(self, group: SignalGroup) -> None:
        """Every measurement may be lost."""

    def reset(self) -> None:
        self._last, self.lost = None, []

    def apply(self, t: float, x: np.ndarray) -> None:
        if self._last is None:
            lost = np.zeros(x.size, dtype=bool)
        else:
            lost = _generator(self.rng, "dropout").random(x.size) < self.challenge.level(t)
            x[lost] = self._last[lost]
        self._last = x.copy()
        self.lost.append(lost)


@dataclass
class AddedNoise:
    """White Gaussian noise of standard deviation level(t) on one named measurement."""

    challenge: Challenge
    rng: np.random.Generator | None = field(default=None, repr=False)
    _i: int = field(default=-1, init=False, repr=False)

    def reseed(self, seed: np.random.SeedSequence) -> None:
        self.rng = np.random.default_rng(seed)

    def bind(self, group: SignalGroup) -> None:
        self._i = int(resolve((self.challenge.target,), group, self.challenge.key, "signal")[0])

    def reset(self) -> None:
        """Memoryless."""

    def apply(self, t: float, x: np.ndarray) -> None:
        draw = _generator(self.rng, self.challenge.key).standard_normal()
        x[self._i] += draw * self.challenge.level(t)


@dataclass
class Quantize:
    """The named measurement rounded to a multiple of the step: ``step * round(x / step)``."""

    challenge: Challenge
    _i: int = field(default=-1, init=False, repr=False)

    def bind(self, group: SignalGroup) -> None:
        self._i = int(resolve((self.challenge.target,), group, self.challenge.key, "signal")[0])

    def reset(self) -> None:
        """Memoryless."""

    def apply(self, t: float, x: np.ndarray) -> None:
        step = self.challenge.value
        x[self._i] = step * np.round(x[self._i] / step)


@dataclass
class Limit:
    """``lower(t) <= u <= upper(t)``: the scenario's bounds (``lower``, ``upper``; infinite
    where it has none) times limit.scale's level, then each limit.<input> as [-v, v]."""

    lower: np.ndarray
    upper: np.ndarray
    scale: Challenge | None = None
    inputs: tuple[Challenge, ...] = ()
    _at: list[int] = field(default_factory=list, init=False, repr=False)

    def bind(self, group: SignalGroup) -> None:
        names = tuple(c.target for c in self.inputs)
        self._at = [int(i) for i in resolve(names, group, "limit", "input")]

    def reset(self) -> None:
        """Memoryless."""

    def bounds(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        k = 1.0 if self.scale is None else self.scale.level(t)
        lower, upper = self.lower * k, self.upper * k
        for c, i in zip(self.inputs, self._at, strict=True):
            v = c.level(t)
            lower[i], upper[i] = -v, v
        return lower, upper

    def apply(self, t: float, x: np.ndarray) -> None:
        lower, upper = self.bounds(t)
        np.clip(x, lower, upper, out=x)
