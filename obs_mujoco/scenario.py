"""Scenarios as data: a registered name plus settings rebuilds the same run anywhere.

A :class:`ScenarioDef` (registered by a chapter's ``scenarios.py``) names its settings with
defaults and a builder returning a :class:`~obs_mujoco.rig.Setup`. A :class:`Scenario` is only
``(name, controller, settings)`` with plain values, validated on every path (constructor,
:meth:`Scenario.make`, :meth:`Scenario.with_settings`, unpickling), so it pickles and ships to
another process or machine.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from controllers.base import Controller

from . import challenges as challenge
from .challenge_rig import apply_challenges
from .errors import ScenarioError
from .rig import Setup

Value = float | int | bool | str


@dataclass(frozen=True)
class Setting:
    """A named setting with its default (whose type fixes the type), a one-line doc, optional
    choices, an optional lower bound (``minimum``, with ``exclusive`` for a strict one) and an
    optional upper bound ``maximum`` (inclusive)."""

    name: str
    default: Value
    doc: str = ""
    choices: tuple[Value, ...] = ()
    minimum: float | None = None
    exclusive: bool = False
    maximum: float | None = None

    def parse(self, value: Any) -> Value:
        """Convert ``value`` (possibly a CLI string) to the setting's type and validate it."""
        kind = type(self.default)
        try:
            if kind is bool and isinstance(value, str):
                if value.lower() not in ("true", "false", "1", "0", "yes", "no", "on", "off"):
                    raise ValueError(value)
                out: Value = value.lower() in ("true", "1", "yes", "on")
            elif kind is int and isinstance(value, float) and value.is_integer():
                out = int(value)
            else:
                out = kind(value)
        except (TypeError, ValueError):
            raise ScenarioError(
                f"setting '{self.name}' expects {kind.__name__}, got {value!r}"
            ) from None
        if isinstance(out, float) and not math.isfinite(out):
            raise ScenarioError(f"setting '{self.name}' must be finite, got {value!r}")
        if self.choices and out not in self.choices:
            raise ScenarioError(
                f"setting '{self.name}' has no value {value!r}", [str(c) for c in self.choices]
            )
        if self.minimum is not None and isinstance(out, (int, float)):
            bad = out <= self.minimum if self.exclusive else out < self.minimum
            if bad:
                op = ">" if self.exclusive else ">="
                raise ScenarioError(f"setting '{self.name}' must be {op} {self.minimum}, got {out}")
        if self.maximum is not None and isinstance(out, (int, float)) and out > self.maximum:
            raise ScenarioError(f"setting '{self.name}' must be <= {self.maximum:g}, got {out}")
        return out


def settings_of(kind: type) -> tuple[Setting, ...]:
    """The settings a frozen dataclass declares, a controller's gains or a scenario's settings:
    each field with a scalar default, its ``doc``, ``choices``, ``minimum`` (``exclusive``) and
    ``maximum`` from the field's metadata (the book's values are the defaults)."""
    out = []
    for f in dataclasses.fields(kind):
        default = f.default
        if not isinstance(default, (bool, int, float, str)):
            continue
        meta = f.metadata
        out.append(
            Setting(
                f.name,
                default,
                meta.get("doc", ""),
                tuple(meta.get("choices", ())),
                meta.get("minimum"),
                meta.get("exclusive", False),
                meta.get("maximum"),
            )
        )
    return tuple(out)


@dataclass(frozen=True)
class ControllerDef:
    """A controller a scenario can use: its gains dataclass and a factory."""

    name: str
    doc: str
    gains: type
    #: ``factory(context, gains)``: the context is the chapter's typed dataclass
    factory: Callable[[Any, Any], Controller]

    @property
    def settings(self) -> tuple[Setting, ...]:
        return settings_of(self.gains)


#: the unit of a metric that is 0 or 1 (shown as no / yes)
FLAG = "flag"
#: the prefix of the unit of a metric that is an index into names (shown as the name)
ONE_OF = "one of "

COMMON = (
    Setting("seed", 0, "seed of every random generator of the run", minimum=0),
    Setting(
        "duration",
        0.0,
        "horizon in the scenario's time unit, s unless it says otherwise (0: the scenario's own)",
        minimum=0.0,
    ),
    Setting(
        "metrics_from",
        -1.0,
        "start of the window of the tracking metrics, after the "
        "transient, in the run's time unit (-1: the second half of the run)",
        minimum=-1.0,
    ),
)


@dataclass(frozen=True)
class NoSettings:
    """The settings of a scenario that has none of its own (the common ones only)."""


@dataclass(frozen=True, kw_only=True)
class ScenarioDef:
    """A registered scenario: its settings (``params``, a frozen dataclass whose fields carry the
    same metadata as the gains: ``doc``, bounds, choices), a builder taking an instance of it,
    and its controllers. Keyword arguments only."""

    name: str
    doc: str
    chapter: str
    params: type
    build: Callable[[Any], Setup]
    controllers: tuple[ControllerDef, ...]
    default_controller: str
    #: what ``obs-mujoco compare`` runs by default: ``name`` or ``name:key=value``
    comparison: tuple[str, ...] = ()
    #: defaults of this scenario for any setting, scenario's or controller's (a variant)
    defaults: tuple[tuple[str, Value], ...] = ()
    #: the chapter's own figures of merit of a run (shown by ``compare``, saved in run.json)
    metrics: Callable[[Any], dict[str, float]] | None = None
    #: a line ``run`` prints under its summary (e.g. where the book's printed law is)
    note: str = ""
    #: the unit of each of ``metrics``: a physical unit, ``FLAG`` (0 or 1, shown as no / yes)
    #: or ``one of a|b|c`` (an index into those names, shown as the name)
    metric_units: tuple[tuple[str, str], ...] = ()
    #: the physical parameters its ODE plant exposes to ``param.<name>`` challenges (a MuJoCo
    #: plant exposes its model's by MJCF name)
    parameters: tuple[challenge.PhysicalParameter, ...] = ()

    @property
    def settings(self) -> tuple[Setting, ...]:
        """The scenario's own settings, from :attr:`params`."""
        return settings_of(self.params)

    def typed(self, values: dict[str, Value]) -> Any:
        """The builder's argument: :attr:`params` with the given values of its fields."""
        return self.params(**{f.name: values[f.name] for f in dataclasses.fields(self.params)})

    def controller(self, name: str | None) -> ControllerDef:
        name = name or self.default_controller
        for c in self.controllers:
            if c.name == name:
                return c
        raise ScenarioError(
            f"scenario '{self.name}' has no controller '{name}'",
            [c.name for c in self.controllers],
            given=name,
            where=f"obs-mujoco show {self.name}",
        )

    def all_settings(self, controller: str | None) -> dict[str, Setting]:
        out = {s.name: s for s in COMMON + self.settings}
        for s in self.controller(controller).settings:
            if s.name in out:
                raise ScenarioError(
                    f"controller setting '{s.name}' clashes with a scenario "
                    f"setting of '{self.name}'"
                )
            out[s.name] = s
        for name, value in self.defaults:  # a default for another controller's gain is skipped
            if name in out:
                out[name] = dataclasses.replace(out[name], default=out[name].parse(value))
        return out


_REGISTRY: dict[str, ScenarioDef] = {}
_LOADED = False


def register(defn: ScenarioDef) -> ScenarioDef:
    if defn.name in _REGISTRY:
        raise ScenarioError(f"scenario '{defn.name}' registered twice")
    defn.controller(defn.default_controller)
    _REGISTRY[defn.name] = defn
    return defn


def _load_all() -> None:
    global _LOADED
    if not _LOADED:
        _LOADED = True
        from .chapters import load_all

        load_all()


def registry() -> dict[str, ScenarioDef]:
    _load_all()
    return dict(sorted(_REGISTRY.items()))


def get(name: str) -> ScenarioDef:
    if name in _REGISTRY:  # also while the chapters are being loaded
        return _REGISTRY[name]
    reg = registry()
    if name not in reg:
        raise ScenarioError(
            f"unknown scenario '{name}'", list(reg), given=name, where="obs-mujoco list"
        )
    return reg[name]


@dataclass(frozen=True)
class Scenario:
    """A scenario name, a controller name and setting overrides: plain data, picklable.

    Every construction validates: an unknown scenario, controller or setting name, or an
    invalid value, raises :class:`ScenarioError` listing the valid ones. Overrides are stored
    parsed and sorted; ``controller=None`` means the scenario's default controller."""

    name: str
    controller: str | None = None
    overrides: tuple[tuple[str, Any], ...] = ()

    def __post_init__(self) -> None:
        defn = get(self.name)
        controller = defn.controller(self.controller).name
        valid = defn.all_settings(controller)
        parsed = {}
        for item in self.overrides:
            if not (isinstance(item, tuple) and len(item) == 2):
                raise ScenarioError(
                    f"scenario '{self.name}': overrides must be (name, value) pairs, got {item!r}"
                )
            key, value = item
            if challenge.is_challenge(key):
                parsed[key] = challenge.canonical(key, value)
                continue
            if key not in valid:
                raise ScenarioError(
                    f"unknown setting '{key}' for scenario '{self.name}' with "
                    f"controller '{controller}'",
                    sorted(valid),
                    given=key,
                    where=f"obs-mujoco show {self.name}",
                )
            parsed[key] = valid[key].parse(value)
        object.__setattr__(self, "controller", controller)
        object.__setattr__(self, "overrides", tuple(sorted(parsed.items())))

    def __reduce__(self) -> tuple[type, tuple[Any, ...]]:
        """Unpickling goes through the constructor, so it validates too."""
        return (Scenario, (self.name, self.controller, self.overrides))

    @classmethod
    def make(
        cls,
        name: str,
        controller: str | None = None,
        settings: dict[str, Any] | Sequence[tuple[str, Any]] = (),
        challenges: dict[str, Any] | Sequence[tuple[str, Any]] = (),
    ) -> Scenario:
        """From a mapping (or pairs) of settings, e.g. parsed from the command line, and of
        challenges (``{"delay.action": 1}``: see :mod:`obs_mujoco.challenges`; they may also
        be given among the settings)."""
        merged = dict(settings) | dict(challenges)
        return cls(name, controller, tuple(merged.items()))

    @property
    def definition(self) -> ScenarioDef:
        return get(self.name)

    def settings(self) -> dict[str, Value]:
        """Every setting with its value (defaults filled in)."""
        valid = self.definition.all_settings(self.controller)
        out = {k: s.default for k, s in valid.items()}
        out.update(dict(self.overrides))
        return out

    def with_settings(self, **changes: Any) -> Scenario:
        merged = dict(self.overrides)
        merged.update(changes)
        return Scenario.make(self.name, self.controller, merged)

    @property
    def challenges(self) -> tuple[challenge.Challenge, ...]:
        """The challenges given (see :mod:`obs_mujoco.challenges`)."""
        return challenge.split(self.overrides)[1]

    def build(self) -> Setup:
        """Build rig, context, monitors, view and controller from the settings, with the
        challenges applied (the controller's nominal model untouched)."""
        defn = self.definition
        values = self.settings()
        build = challenge.BuildChallenges(self.challenges, defn.parameters)
        with challenge.building(build):
            setup = defn.build(defn.typed(values))
        if float(values["duration"]) > 0:
            setup.rig.horizon = float(values["duration"])
        setup.fixed_rate = not build.period_scaled
        if build.challenges:
            setup.challenges = apply_challenges(setup, build, self.name, defn.parameters)
        cdef = defn.controller(self.controller)
        gains = cdef.gains(**{s.name: values[s.name] for s in cdef.settings})
        setup.controller = cdef.factory(setup.context, gains)
        return setup
