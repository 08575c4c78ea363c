"""Time signals shared by all chapters: references with analytic derivatives, disturbances,
seeded noise, faults and actuator saturation.

A reference evaluated at ``t`` returns an array of shape ``(order + 1, n)``: row ``k`` is the
k-th time derivative. A disturbance evaluated at ``t`` returns an array of shape ``(n,)``; plants
evaluate it at their own substep times (RK4 stages, physics substeps).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

import numpy as np

from .errors import ScenarioError
from .plants.base import SignalGroup
from .wiring import resolve

if TYPE_CHECKING:
    from .challenge_stages import Stage


def sig(x: np.ndarray | float, a: float) -> np.ndarray | float:
    """Signed power ``sig(x, a) = sign(x) * |x|**a`` (the one helper for fractional powers)."""
    return np.sign(x) * np.abs(x) ** a


def _vector(name: str, value: Sequence[float] | float, n: int) -> np.ndarray:
    arr = np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy()
    if not np.all(np.isfinite(arr)):
        raise ScenarioError(f"{name} must be finite, got {value!r}")
    return arr


# ---------------------------------------------------------------------------------- references
@dataclass(frozen=True)
class Sinusoid:
    """``r_i(t) = offset_i + amplitude_i * sin(omega_i t + phase_i)``, derivatives in closed form:
    ``d^k r_i/dt^k = amplitude_i omega_i^k sin(omega_i t + phase_i + k pi/2)``."""

    names: tuple[str, ...]
    amplitude: tuple[float, ...]
    omega: tuple[float, ...]
    phase: tuple[float, ...] = ()
    offset: tuple[float, ...] = ()
    order: int = 2
    # derived in __post_init__: omega, amplitude omega^k, phase, k pi/2 and the offset rows
    _w: np.ndarray = field(init=False, repr=False, compare=False)
    _gain: np.ndarray = field(init=False, repr=False, compare=False)
    _p: np.ndarray = field(init=False, repr=False, compare=False)
    _quarter: np.ndarray = field(init=False, repr=False, compare=False)
    _offset: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        n = len(self.names)
        for attr in ("amplitude", "omega"):
            if len(getattr(self, attr)) != n:
                raise ScenarioError(f"Sinusoid.{attr} needs {n} values, got {getattr(self, attr)}")
        a = _vector("amplitude", self.amplitude, n)
        w = _vector("omega", self.omega, n)
        k = np.arange(self.order + 1)[:, None]
        object.__setattr__(self, "_w", w)
        object.__setattr__(self, "_gain", a * w**k)  # amplitude_i omega_i^k
        object.__setattr__(self, "_p", _vector("phase", self.phase or 0.0, n))
        object.__setattr__(self, "_quarter", k * (np.pi / 2))
        offset = np.zeros((self.order + 1, n))
        offset[0] = _vector("offset", self.offset or 0.0, n)
        object.__setattr__(self, "_offset", offset)

    def __call__(self, t: float) -> np.ndarray:
        return self._gain * np.sin(self._w * t + self._p + self._quarter) + self._offset

    def sample(self, t: np.ndarray) -> np.ndarray:
        """The reference at every time of ``t`` at once, shape (len(t), order + 1, n)."""
        arg = self._w * np.asarray(t, float)[:, None, None] + self._p + self._quarter
        return self._gain * np.sin(arg) + self._offset


@dataclass(frozen=True)
class Constant:
    """A constant set-point; all its derivatives are zero."""

    names: tuple[str, ...]
    value: tuple[float, ...]
    order: int = 2
    _out: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        out = np.zeros((self.order + 1, len(self.names)))
        out[0] = self.value
        object.__setattr__(self, "_out", out)

    def __call__(self, t: float) -> np.ndarray:
        return self._out.copy()

    def sample(self, t: np.ndarray) -> np.ndarray:
        """The set-point at every time of ``t``, shape (len(t), order + 1, n)."""
        return np.broadcast_to(self._out, (len(t),) + self._out.shape).copy()


@dataclass(frozen=True)
class Trajectory:
    """A reference given in closed form by the chapter: ``fn(t)`` returns the rows value, first
    and second derivative (the chapter module names the book equation)."""

    names: tuple[str, ...]
    fn: Callable[[float], np.ndarray]

    def __call__(self, t: float) -> np.ndarray:
        return self.fn(t)


def sample_reference(reference: Callable[[float], np.ndarray], t: np.ndarray) -> np.ndarray:
    """``reference`` at every time of ``t``, shape (len(t), ...): in one vectorised call when it
    has ``sample``, else one call per time (before the loop, not in it)."""
    if hasattr(reference, "sample"):
        return reference.sample(t)
    return np.stack([np.asarray(reference(tk), dtype=float) for tk in t.tolist()])


# ------------------------------------------------------------------------------- disturbances
@dataclass(frozen=True)
class Zero:
    """No disturbance on any of the named channels (one read-only zero vector, shared)."""

    names: tuple[str, ...]
    _zero: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        zero = np.zeros(len(self.names))
        zero.flags.writeable = False
        object.__setattr__(self, "_zero", zero)

    def __call__(self, t: float) -> np.ndarray:
        return self._zero

    def sample(self, t: np.ndarray) -> np.ndarray:
        return np.zeros((len(t), len(self.names)))


def sample_disturbance(disturbance: Callable[[float], np.ndarray], t: np.ndarray) -> np.ndarray:
    """``disturbance`` at every time of ``t``, shape (len(t), n): vectorised when it has
    ``sample``, else one call per time in time order (a random one draws in sample order)."""
    if hasattr(disturbance, "sample"):
        return disturbance.sample(t)
    return np.array(
        [np.asarray(disturbance(tk), dtype=float) for tk in t.tolist()], dtype=float
    ).reshape(len(t), -1)


@dataclass(frozen=True)
class TimeFunction:
    """A disturbance given by a function of time (the chapter module names the book equation)."""

    names: tuple[str, ...]
    fn: Callable[[float], np.ndarray]

    def __call__(self, t: float) -> np.ndarray:
        return np.asarray(self.fn(t), dtype=float).reshape(len(self.names))


@dataclass(frozen=True)
class SineWave:
    """``w_i(t) = amplitude_i sin(omega_i t)`` on the named channels."""

    names: tuple[str, ...]
    amplitude: tuple[float, ...]
    omega: tuple[float, ...]
    _a: np.ndarray = field(init=False, repr=False, compare=False)
    _w: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        n = len(self.names)
        object.__setattr__(self, "_a", _vector("amplitude", self.amplitude, n))
        object.__setattr__(self, "_w", _vector("omega", self.omega, n))

    def __call__(self, t: float) -> np.ndarray:
        return self._a * np.sin(self._w * t)


@dataclass(frozen=True)
class Pulse:
    """A rectangular pulse of ``value`` on the named channels for ``t0 <= t < t0 + width``."""

    names: tuple[str, ...]
    value: tuple[float, ...]
    t0: float
    width: float

    def __call__(self, t: float) -> np.ndarray:
        on = self.t0 <= t < self.t0 + self.width
        return np.asarray(self.value, float) if on else np.zeros(len(self.names))


# ---------------------------------------------------------------------------------------- noise
@dataclass
class GaussianNoise:
    """White Gaussian noise with per-channel standard deviation; with ``channels`` (measurement
    names) only those entries of the signal are noisy (one draw each per sample). Its generator
    comes from the run's seed (:meth:`reseed`, called by the loop with the stream of its role);
    its channels are resolved once against the plant's measurements (:meth:`Sensors.bind`)."""

    std: np.ndarray
    channels: tuple[str, ...] | None = None
    rng: np.random.Generator | None = field(default=None, repr=False)

    def reseed(self, seed: np.random.SeedSequence) -> None:
        self.rng = np.random.default_rng(seed)

    def add(self, y: np.ndarray, index: np.ndarray | None, gain: float = 1.0) -> None:
        """y[index] += gain * noise (the whole of y when ``index`` is None)."""
        if self.rng is None:
            raise ScenarioError(
                "GaussianNoise has no generator: the run's seed was not spawned to it (reseed)"
            )
        noise = self.rng.standard_normal(self.std.shape) * self.std
        if gain != 1.0:
            noise *= gain
        if index is None:
            y += noise
        else:
            y[index] += noise


@dataclass
class SampledNoise:
    """Discrete white Gaussian noise on the named channels, one draw per sample k = t / Ts and
    held over the sample (a process noise w(k) of a discrete-time plant): every evaluation at the
    same sample gives the same value. Draws are made in sample order from the generator the run's
    seed gives it (:meth:`reseed`)."""

    names: tuple[str, ...]
    std: tuple[float, ...]
    Ts: float
    rng: np.random.Generator | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        self._std = _vector("std", self.std, len(self.names))
        self._draws: list[np.ndarray] = []

    def reseed(self, seed: np.random.SeedSequence) -> None:
        self.rng, self._draws = np.random.default_rng(seed), []

    def __call__(self, t: float) -> np.ndarray:
        if self.rng is None:
            raise ScenarioError(
                "SampledNoise has no generator: the run's seed was not spawned to it (reseed)"
            )
        k = int(round(t / self.Ts))
        while len(self._draws) <= k:
            self._draws.append(self.rng.standard_normal(len(self.names)) * self._std)
        return self._draws[k]


# --------------------------------------------------------------------------------------- faults
class Fault(Protocol):
    """A sensor or actuator fault on the signal named ``channel``: ``apply(t, x, i)`` changes
    entry ``i`` (the channel's position, resolved once by :meth:`Sensors.bind` or
    :meth:`Actuators.bind`) in place; ``reset()`` forgets what a previous run left."""

    @property
    def channel(self) -> str: ...

    def apply(self, t: float, x: np.ndarray, i: int) -> None: ...
    def reset(self) -> None: ...


class _Memoryless:
    """A fault that keeps nothing between samples."""

    def reset(self) -> None:
        """Nothing to forget."""


@dataclass(frozen=True)
class AdditiveBias(_Memoryless):
    """For ``t0 <= t < t1``, the channel reads (sensor) or delivers (actuator) ``x + value``."""

    channel: str
    t0: float
    value: float
    t1: float = float("inf")

    def apply(self, t: float, x: np.ndarray, i: int) -> None:
        if self.t0 <= t < self.t1:
            x[i] += self.value

    def value_at(self, t: float) -> float:
        return self.value if self.t0 <= t < self.t1 else 0.0


@dataclass(frozen=True)
class LossOfEffectiveness(_Memoryless):
    """From ``t0`` on, the actuator delivers ``factor * u`` (0 <= factor <= 1)."""

    channel: str
    t0: float
    factor: float

    def __post_init__(self) -> None:
        if not 0.0 <= self.factor <= 1.0:
            raise ScenarioError(f"LossOfEffectiveness.factor must be in [0, 1], got {self.factor}")

    def apply(self, t: float, x: np.ndarray, i: int) -> None:
        if t >= self.t0:
            x[i] *= self.factor


@dataclass
class Stuck:
    """From ``t0`` on, the actuator or sensor stays at ``value`` (default: the value it had at
    t0)."""

    channel: str
    t0: float
    value: float | None = None
    _held: float | None = field(default=None, init=False, repr=False)

    def apply(self, t: float, x: np.ndarray, i: int) -> None:
        if t < self.t0:
            return
        if self._held is None:
            self._held = float(x[i]) if self.value is None else float(self.value)
        x[i] = self._held

    def reset(self) -> None:
        self._held = None


@dataclass(frozen=True)
class SensorDrift(_Memoryless):
    """From ``t0`` on, the sensor reads ``y + rate * (t - t0)``."""

    channel: str
    t0: float
    rate: float

    def apply(self, t: float, x: np.ndarray, i: int) -> None:
        if t >= self.t0:
            x[i] += self.rate * (t - self.t0)


def bound_positions(faults: Sequence[Fault], positions: list[int]) -> list[int]:
    """The faults' channel positions, once :meth:`Sensors.bind` or :meth:`Actuators.bind` has
    resolved them (the rig does, when it is made)."""
    if len(positions) != len(faults):
        raise ScenarioError(
            "faults are not bound to the plant's signals: give them to a Rig "
            "(or call Sensors.bind / Actuators.bind)"
        )
    return positions


def fault_parts(faults: Sequence[Fault]) -> dict[str, object]:
    """The faults by a stable key, ``fault.<channel>.<class>`` (a random fault's stream name)."""
    out: dict[str, object] = {}
    for f in faults:
        key = f"fault.{f.channel}.{type(f).__name__}"
        if key in out:
            raise ScenarioError(f"two {type(f).__name__} faults on channel '{f.channel}'")
        out[key] = f
    return out


def channel_positions(
    faults: Sequence[Fault], group: SignalGroup, who: str, what: str
) -> list[int]:
    """Each fault's channel position in ``group`` (one line naming a missing one and listing
    the valid names)."""
    return [int(i) for i in resolve(tuple(f.channel for f in faults), group, who, what)]


@dataclass(frozen=True)
class Saturation:
    """Elementwise actuator limits ``lower <= u <= upper``."""

    lower: np.ndarray
    upper: np.ndarray

    def __post_init__(self) -> None:
        if np.any(np.asarray(self.lower) > np.asarray(self.upper)):
            raise ScenarioError(f"Saturation lower {self.lower} exceeds upper {self.upper}")

    def apply(self, u: np.ndarray) -> None:
        np.clip(u, self.lower, self.upper, out=u)


@dataclass
class Actuators:
    """What reaches the plant: ``u' = faults(sat(stages(u)))`` (a challenge's delay and
    limits, the scenario's limits, then actuator faults); the faults' channels are input
    names, resolved by :meth:`bind`."""

    saturation: Saturation | None = None
    faults: list[Fault] = field(default_factory=list)
    #: what challenges add, in order (:mod:`~obs_mujoco.challenge_stages`), by their key
    stages: dict[str, Stage] = field(default_factory=dict)
    _at: list[int] = field(default_factory=list, init=False, repr=False)

    @property
    def active(self) -> bool:
        return self.saturation is not None or bool(self.faults) or bool(self.stages)

    def bind(self, inputs: SignalGroup) -> None:
        """Resolve the faults' and stages' channels against the plant's inputs."""
        self._at = channel_positions(self.faults, inputs, "actuator fault", "input")
        for stage in self.stages.values():
            stage.bind(inputs)

    def random_parts(self) -> dict[str, object]:
        return fault_parts(self.faults) | {f"challenge.{k}": s for k, s in self.stages.items()}

    def reset(self) -> None:
        for f in self.faults:
            f.reset()
        for stage in self.stages.values():
            stage.reset()

    def __call__(self, t: float, u: np.ndarray) -> np.ndarray:
        out = np.array(u, dtype=float)
        for stage in self.stages.values():
            stage.apply(t, out)
        if self.saturation is not None:
            self.saturation.apply(out)
        for f, i in zip(self.faults, bound_positions(self.faults, self._at), strict=True):
            f.apply(t, out, i)
        return out


@dataclass
class Sensors:
    """What the controller reads: ``y_m = stages(faults(y + gain(t) noise))``; the noise's and
    the faults' channels are measurement names, resolved by :meth:`bind`. A challenge scales
    the noise (``noise_gain``) and adds stages (added noise, quantisation, dropout, delay)."""

    noise: GaussianNoise | None = None
    faults: list[Fault] = field(default_factory=list)
    #: what challenges add, in order (:mod:`~obs_mujoco.challenge_stages`), by their key
    stages: dict[str, Stage] = field(default_factory=dict)
    noise_gain: Callable[[float], float] | None = None
    _noise_at: np.ndarray | None = field(default=None, init=False, repr=False)
    _at: list[int] = field(default_factory=list, init=False, repr=False)

    @property
    def active(self) -> bool:
        return self.noise is not None or bool(self.faults) or bool(self.stages)

    def reset(self) -> None:
        """Forget what a previous run left (a stuck value, a delay line)."""
        for f in self.faults:
            f.reset()
        for stage in self.stages.values():
            stage.reset()

    def bind(self, measurements: SignalGroup) -> None:
        """Resolve the noise's and the faults' channels against the plant's measurements."""
        if self.noise is not None and self.noise.channels is not None:
            self._noise_at = resolve(
                self.noise.channels, measurements, "sensor noise", "measurement"
            )
        self._at = channel_positions(self.faults, measurements, "sensor fault", "measurement")
        for stage in self.stages.values():
            stage.bind(measurements)

    def random_parts(self) -> dict[str, object]:
        return fault_parts(self.faults) | {f"challenge.{k}": s for k, s in self.stages.items()}

    def __call__(self, t: float, y: np.ndarray) -> np.ndarray:
        out = np.array(y, dtype=float)
        if self.noise is not None:
            gain = 1.0 if self.noise_gain is None else self.noise_gain(t)
            self.noise.add(out, self._noise_at, gain)
        for f, i in zip(self.faults, bound_positions(self.faults, self._at), strict=True):
            f.apply(t, out, i)
        for stage in self.stages.values():
            stage.apply(t, out)
        return out
