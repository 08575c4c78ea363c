"""Challenges: one vocabulary of what real systems do to a design, applied around any scenario.

A challenge is a setting with a dotted name (``delay.action=1``, ``param.link2.mass=1.2``),
given with ``--set``, ``--vary``, ``Scenario.make(..., challenges=...)`` or
``obs_mujoco.env.make``. Its value may carry a schedule: ``1.2`` (constant), ``1.2@step(5)``
(from t = 5 on) or ``1.2@ramp(2,8)`` (linearly from the neutral value at t = 2 to 1.2 at t = 8),
the non-stationary perturbations of realworldrl_suite. :data:`KINDS` is the vocabulary, in
the order the challenges act on a sample: the measurement's path first, then the command's.

The scenario's own elements (its noise, faults, limits, nominal model) stay as they are; a
challenge adds to them or scales them. The controller's nominal model is never perturbed.
"""

from __future__ import annotations

import contextlib
import fnmatch
import math
import re
from collections.abc import Iterator, Sequence
from contextvars import ContextVar
from dataclasses import dataclass, field, replace
from typing import Any, TypeVar

import numpy as np

from .errors import ScenarioError


@dataclass(frozen=True)
class Kind:
    """One entry of the vocabulary: ``pattern`` (``<signal>``, ``<input>``, ``<name>`` stand
    for a name of the scenario), its unit (``signal``: the named signal's unit), the value that
    changes nothing (``neutral``: a schedule starts there), its bounds and whether it must be a
    whole number or may be scheduled."""

    pattern: str
    doc: str
    unit: str
    neutral: float
    minimum: float = 0.0
    exclusive: bool = False
    maximum: float | None = None
    integer: bool = False
    scheduled: bool = True

    @property
    def family(self) -> str:
        return self.pattern.partition(".")[0]

    @property
    def named(self) -> bool:
        """Whether the pattern's second part is a name of the scenario."""
        return self.pattern.partition(".")[2].startswith("<")

    def bounds(self) -> str:
        low = f"{'>' if self.exclusive else '>='} {self.minimum:g}"
        return low if self.maximum is None else f"{low}, <= {self.maximum:g}"


SIGNAL_UNIT = "signal"
KINDS: tuple[Kind, ...] = (
    Kind(
        "noise.scale",
        "multiplies the standard deviation of the scenario's own sensor noise",
        "x",
        1.0,
    ),
    Kind(
        "noise.<signal>",
        "white Gaussian noise of this standard deviation added to the measurement",
        SIGNAL_UNIT,
        0.0,
    ),
    Kind(
        "stuck.<signal>",
        "the sensor freezes from this time on (the value it read then)",
        "time",
        0.0,
        scheduled=False,
    ),
    Kind(
        "quantize.<signal>",
        "the measurement rounded to a multiple of this step",
        SIGNAL_UNIT,
        0.0,
        exclusive=True,
        scheduled=False,
    ),
    Kind(
        "dropout.p",
        "each sample of each measurement is lost with this probability; the controller keeps "
        "the last value it received",
        "probability",
        0.0,
        maximum=1.0,
    ),
    Kind(
        "delay.observation",
        "the controller reads the measurements this many control periods late (the first "
        "measurement until then)",
        "control periods",
        0.0,
        integer=True,
    ),
    Kind(
        "delay.action",
        "the plant receives each command this many control periods late (the first command "
        "until then)",
        "control periods",
        0.0,
        integer=True,
    ),
    Kind(
        "delay.compute",
        "MuJoCo plants: the command reaches the actuators this many physics substeps after "
        "the measurement (the previous command is held until then)",
        "substeps",
        0.0,
        integer=True,
        scheduled=False,
    ),
    Kind(
        "limit.scale",
        "multiplies the scenario's actuator bounds",
        "x",
        1.0,
        exclusive=True,
    ),
    Kind(
        "limit.<input>",
        "bounds the input to [-value, value] (replacing the scenario's bound on it)",
        SIGNAL_UNIT,
        math.inf,
        exclusive=True,
    ),
    Kind(
        "rate.scale",
        "multiplies the control period (the physics or integration step unchanged); the "
        "controller is built for the new period",
        "x",
        1.0,
        exclusive=True,
        scheduled=False,
    ),
    Kind(
        "param.<name>",
        "multiplies a physical parameter of the plant (a glob such as *.mass names several; "
        "a schedule on MuJoCo plants only); the controller's nominal model keeps the nominal "
        "value",
        "x",
        1.0,
        exclusive=True,
    ),
)
FAMILIES = tuple(dict.fromkeys(k.family for k in KINDS))

_SCHEDULE = re.compile(r"^(step|ramp)\(([^()]*)\)$")


@dataclass(frozen=True)
class Schedule:
    """When a challenge acts: ``constant`` (always), ``step`` (from ``t0`` on) or ``ramp``
    (linearly from the neutral value at ``t0`` to the full value at ``t1``)."""

    kind: str = "constant"
    t0: float = 0.0
    t1: float = 0.0

    def fraction(self, t: float) -> float:
        """How much of the challenge acts at ``t``: 0 (none) to 1 (all)."""
        if self.kind == "constant":
            return 1.0
        if self.kind == "step":
            return 1.0 if t >= self.t0 else 0.0
        return min(max((t - self.t0) / (self.t1 - self.t0), 0.0), 1.0)

    def text(self) -> str:
        if self.kind == "constant":
            return ""
        args = f"{self.t0:g}" if self.kind == "step" else f"{self.t0:g},{self.t1:g}"
        return f"@{self.kind}({args})"


@dataclass(frozen=True)
class Challenge:
    """One challenge: its ``key`` (``delay.action``, ``param.link2.mass``), the vocabulary
    entry, the name it targets (a signal, an input, a parameter glob, or empty), its full value
    and its schedule."""

    key: str
    kind: Kind
    target: str
    value: float
    schedule: Schedule = field(default_factory=Schedule)

    def level(self, t: float) -> float:
        """The challenge's value at ``t``: neutral + (value - neutral) * fraction(t)."""
        f = self.schedule.fraction(t)
        if f == 1.0:
            return self.value
        if f == 0.0:
            return self.kind.neutral
        return self.kind.neutral + (self.value - self.kind.neutral) * f

    @property
    def text(self) -> str:
        """The value as given back to a setting (canonical)."""
        return f"{self.value:g}{self.schedule.text()}"

    @property
    def constant(self) -> bool:
        return self.schedule.kind == "constant"


def is_challenge(key: str) -> bool:
    """Whether a setting name belongs to the challenge vocabulary (by its first part)."""
    return "." in key and key.partition(".")[0] in FAMILIES


def kind_of(key: str) -> tuple[Kind, str]:
    """The vocabulary entry of ``key`` and the name it targets; an unknown key raises naming
    the vocabulary."""
    family, _, rest = key.partition(".")
    for kind in KINDS:
        if kind.family != family:
            continue
        fixed = kind.pattern.partition(".")[2]
        if not kind.named and rest == fixed:
            return kind, ""
        if kind.named and rest:  # the fixed names of a family come first in KINDS
            return kind, rest
    raise ScenarioError(f"unknown challenge '{key}'", [k.pattern for k in KINDS], given=key)


def _number(key: str, text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise ScenarioError(f"challenge '{key}' expects a number, got {text!r}") from None


def _schedule(key: str, text: str) -> Schedule:
    m = _SCHEDULE.match(text.replace(" ", ""))
    if m is None:
        raise ScenarioError(f"challenge '{key}': schedule '{text}' is not step(t) or ramp(t0,t1)")
    args = [_number(key, a) for a in m.group(2).split(",")]
    if m.group(1) == "step" and len(args) == 1:
        return Schedule("step", args[0])
    if m.group(1) == "ramp" and len(args) == 2 and args[1] > args[0]:
        return Schedule("ramp", args[0], args[1])
    raise ScenarioError(f"challenge '{key}': '{text}' needs step(t) or ramp(t0,t1) with t1 > t0")


def parse(key: str, value: Any) -> Challenge:
    """A challenge from its key and value (a number, or text ``v``, ``v@step(t)``,
    ``v@ramp(t0,t1)``), checked against its vocabulary entry."""
    kind, target = kind_of(key)
    text = str(value).strip()
    number, at, when = text.partition("@")
    v = _number(key, number)
    schedule = _schedule(key, when) if at else Schedule()
    if not math.isfinite(v):
        raise ScenarioError(f"challenge '{key}' must be finite, got {text!r}")
    if kind.integer and not v.is_integer():
        raise ScenarioError(f"challenge '{key}' counts whole {kind.unit}, got {text!r}")
    low = v <= kind.minimum if kind.exclusive else v < kind.minimum
    if low or (kind.maximum is not None and v > kind.maximum):
        raise ScenarioError(f"challenge '{key}' must be {kind.bounds()}, got {text!r}")
    if at and not kind.scheduled:
        raise ScenarioError(f"challenge '{key}' takes no schedule, got {text!r}")
    if schedule.kind == "ramp" and math.isinf(kind.neutral):
        raise ScenarioError(
            f"challenge '{key}' cannot ramp from no bound: give a step, got {text!r}"
        )
    return Challenge(key, kind, target, v, schedule)


def canonical(key: str, value: Any) -> float | str:
    """What a scenario stores for a challenge setting: its number, or its text with a
    schedule."""
    c = parse(key, value)
    return c.value if c.constant else c.text


@dataclass(frozen=True)
class PhysicalParameter:
    """A physical parameter an ODE plant exposes to ``param.<name>``: its name
    (``<element>.<attribute>``, like a MuJoCo plant's), the field of the chapter's model
    dataclass it scales, its unit and a one-line doc."""

    name: str
    field: str
    unit: str
    doc: str


@dataclass
class BuildChallenges:
    """What a scenario's builder is asked to apply while it builds (:func:`control_period`,
    :func:`plant_parameters`), and what it did."""

    challenges: tuple[Challenge, ...]
    parameters: tuple[PhysicalParameter, ...] = ()
    period_scaled: bool = False
    applied: dict[str, dict[str, Any]] = field(default_factory=dict)

    def get(self, kind: str) -> Challenge | None:
        return next((c for c in self.challenges if c.kind.pattern == kind), None)

    def params(self) -> list[Challenge]:
        return [c for c in self.challenges if c.kind.pattern == "param.<name>"]


_BUILD: ContextVar[BuildChallenges | None] = ContextVar("challenges", default=None)


@contextlib.contextmanager
def building(challenges: BuildChallenges) -> Iterator[BuildChallenges]:
    """The challenges a builder applies while it runs (see :func:`control_period`)."""
    token = _BUILD.set(challenges)
    try:
        yield challenges
    finally:
        _BUILD.reset(token)


def control_period(Ts: float) -> float:
    """The scenario's control period ``Ts`` under ``rate.scale`` (a builder calls it once, and
    gives the result to the rig, the controller's context and the monitors)."""
    active = _BUILD.get()
    if active is None:
        return Ts
    active.period_scaled = True
    rate = active.get("rate.scale")
    return Ts if rate is None else Ts * rate.value


Model = TypeVar("Model")


def _field(obj: Any, path: str) -> Any:
    for part in path.split("."):
        obj = getattr(obj, part)
    return obj


def _scaled(value: Any, k: float) -> Any:
    """A number, or a (nested) tuple of numbers, times k."""
    return tuple(_scaled(v, k) for v in value) if isinstance(value, tuple) else value * k


def _plain(value: Any) -> Any:
    return list(map(_plain, value)) if isinstance(value, tuple) else np.asarray(value).tolist()


def _replaced(obj: Any, path: str, value: Any) -> Any:
    """``obj`` (a frozen dataclass) with the field at the dotted ``path`` set to ``value``."""
    head, _, rest = path.partition(".")
    inner = value if not rest else _replaced(getattr(obj, head), rest, value)
    return replace(obj, **{head: inner})


def plant_parameters(model: Model) -> Model:
    """``model`` (a chapter's frozen dataclass of physical parameters) as the plant gets it:
    each declared parameter of it a ``param.<name>`` challenge matches multiplied by its value
    (the product where several match). A builder gives this to the plant only, never to the
    controller's nominal model."""
    active = _BUILD.get()
    if active is None or not active.params():
        return model
    out = model
    for c in active.params():
        if not c.constant:
            raise ScenarioError(
                f"challenge '{c.key}': this plant takes its parameters once; a schedule "
                f"needs a MuJoCo plant"
            )
        for p in active.parameters:
            on_model = hasattr(model, p.field.partition(".")[0])
            if on_model and fnmatch.fnmatchcase(p.name, c.target):
                out = _replaced(out, p.field, _scaled(_field(out, p.field), c.value))
                active.applied[p.name] = {
                    "nominal": _plain(_field(model, p.field)),
                    "plant": _plain(_field(out, p.field)),
                    "unit": p.unit,
                }
    return out


def split(
    overrides: Sequence[tuple[str, Any]],
) -> tuple[tuple[tuple[str, Any], ...], tuple[Challenge, ...]]:
    """A scenario's overrides as (settings, challenges)."""
    settings = tuple((k, v) for k, v in overrides if not is_challenge(k))
    challenges = tuple(parse(k, v) for k, v in overrides if is_challenge(k))
    return settings, challenges


def vocabulary_table() -> str:
    """The vocabulary as a markdown table (the README's, checked by the tests)."""
    rows = [
        "| challenge | unit | bounds | schedule | what it does |",
        "|---|---|---|---|---|",
    ]
    for k in KINDS:
        unit = "the signal's" if k.unit == SIGNAL_UNIT else k.unit
        when = "step, ramp" if k.scheduled else "none"
        rows.append(f"| `{k.pattern}` | {unit} | {k.bounds()} | {when} | {k.doc} |")
    return "\n".join(rows)
