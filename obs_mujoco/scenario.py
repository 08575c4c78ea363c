"""Scenarios as data: a registered name plus settings rebuilds the same run anywhere.

A :class:`ScenarioDef` (registered by a chapter module under ``obs_mujoco/scenarios/``) names its
settings with defaults and a builder. A :class:`Scenario` is only ``(name, controller, settings)``
with plain values, so it pickles and ships to another process or machine.
"""
from __future__ import annotations

import dataclasses
import importlib
import math
import pkgutil
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from controllers.base import Controller, Monitor
from .errors import ScenarioError
from .plants.base import Disturbance, Plant
from .signals import Actuators, Sensors, Zero

Value = float | int | bool | str


@dataclass(frozen=True)
class Setting:
    """A named setting with its default (whose type fixes the type), a one-line doc, optional
    choices and an optional lower bound (``minimum``, with ``exclusive`` for a strict one)."""

    name: str
    default: Value
    doc: str = ""
    choices: tuple[Value, ...] = ()
    minimum: float | None = None
    exclusive: bool = False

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
            raise ScenarioError(f"setting '{self.name}' expects {kind.__name__}, "
                                f"got {value!r}") from None
        if isinstance(out, float) and not math.isfinite(out):
            raise ScenarioError(f"setting '{self.name}' must be finite, got {value!r}")
        if self.choices and out not in self.choices:
            raise ScenarioError(f"setting '{self.name}' has no value {value!r}",
                                [str(c) for c in self.choices])
        if self.minimum is not None and isinstance(out, (int, float)):
            bad = out <= self.minimum if self.exclusive else out < self.minimum
            if bad:
                op = ">" if self.exclusive else ">="
                raise ScenarioError(f"setting '{self.name}' must be {op} {self.minimum}, "
                                    f"got {out}")
        return out


def gain_settings(gains_type: type) -> tuple[Setting, ...]:
    """Settings from a controller's gains dataclass (the book's values are its defaults)."""
    out = []
    for f in dataclasses.fields(gains_type):
        default = f.default
        if not isinstance(default, (bool, int, float, str)):
            continue
        meta = f.metadata
        out.append(Setting(f.name, default, meta.get("doc", ""), tuple(meta.get("choices", ())),
                           meta.get("minimum"), meta.get("exclusive", False)))
    return tuple(out)


@dataclass
class Setup:
    """Everything one run needs, built from a scenario's settings."""

    plant: Plant
    reference: Callable[[float], np.ndarray]
    reference_names: tuple[str, ...]
    Ts: float
    horizon: float
    #: handed to controller factories (the control period "Ts" is added by Scenario.build)
    context: dict[str, Any] = field(default_factory=dict)
    disturbance: Disturbance | None = None
    sensors: Sensors = field(default_factory=Sensors)
    actuators: Actuators = field(default_factory=Actuators)
    state_bound: float = math.inf
    monitors: list[Monitor] = field(default_factory=list)
    #: (measured path, reference path) pairs the metrics and figures treat as tracking
    tracking: list[tuple[str, str]] = field(default_factory=list)
    #: ground truth known to the scenario (e.g. the fault schedule), recorded as
    #: ``signals/truth.<name>`` for plots and metrics, never shown to the controller
    annotations: dict[str, Callable[[float], Any]] = field(default_factory=dict)
    #: signals derived from a finished run (e.g. tip deflections from the joint angles), added
    #: to ``signals/`` after the loop
    derived: Callable[[Any], dict[str, np.ndarray]] | None = None
    #: a 3-D view for a plant that is not MuJoCo: (MJCF file, run -> qpos trajectory (T, nq))
    scene: tuple[str, Callable[[Any], np.ndarray]] | None = None
    #: name -> (run array x, run array y): planar paths drawn in the 3-D scene of the recording
    paths: dict[str, tuple[str, str]] = field(default_factory=dict)
    #: qpos coordinate -> run array drawn as a translucent reference pose in the recording
    ghost: dict[str, str] = field(default_factory=dict)
    controller: Controller | None = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.Ts) and self.Ts > 0):
            raise ScenarioError(f"control period Ts must be > 0, got {self.Ts}")
        if not (math.isfinite(self.horizon) and self.horizon > 0):
            raise ScenarioError(f"horizon must be > 0, got {self.horizon}")
        if self.disturbance is None:
            self.disturbance = Zero(self.plant.spec.w.names)


@dataclass(frozen=True)
class ControllerDef:
    """A controller a scenario can use: its gains dataclass and a factory."""

    name: str
    doc: str
    gains: type
    factory: Callable[[dict[str, Any], Any], Controller]

    @property
    def settings(self) -> tuple[Setting, ...]:
        return gain_settings(self.gains)


COMMON = (
    Setting("seed", 0, "seed of every random generator of the run", minimum=0),
    Setting("duration", 0.0, "horizon in s (0: the scenario's own)", minimum=0.0),
)


@dataclass(frozen=True)
class ScenarioDef:
    """A registered scenario: settings with defaults, a builder and its controllers."""

    name: str
    doc: str
    chapter: str
    settings: tuple[Setting, ...]
    build: Callable[[dict[str, Value]], Setup]
    controllers: tuple[ControllerDef, ...]
    default_controller: str
    #: what ``obs-mujoco compare`` runs by default: ``name`` or ``name:key=value``
    comparison: tuple[str, ...] = ()
    #: defaults of this scenario for any setting, scenario's or controller's (a variant)
    defaults: tuple[tuple[str, Value], ...] = ()
    #: the chapter's own figures of merit of a run (shown by ``compare``, saved in run.json)
    metrics: Callable[[Any], dict[str, float]] | None = None
    #: extra arrays the ``compare`` overlay figure shows (besides tracking and inputs)
    compare_paths: tuple[str, ...] = ()

    def controller(self, name: str | None) -> ControllerDef:
        name = name or self.default_controller
        for c in self.controllers:
            if c.name == name:
                return c
        raise ScenarioError(f"scenario '{self.name}' has no controller '{name}'",
                            [c.name for c in self.controllers])

    def all_settings(self, controller: str | None) -> dict[str, Setting]:
        out = {s.name: s for s in COMMON + self.settings}
        for s in self.controller(controller).settings:
            if s.name in out:
                raise ScenarioError(f"controller setting '{s.name}' clashes with a scenario "
                                    f"setting of '{self.name}'")
            out[s.name] = s
        for name, value in self.defaults:   # a default for another controller's gain is skipped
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
        from . import scenarios
        for mod in pkgutil.iter_modules(scenarios.__path__):
            importlib.import_module(f"{scenarios.__name__}.{mod.name}")
        _LOADED = True


def registry() -> dict[str, ScenarioDef]:
    _load_all()
    return dict(sorted(_REGISTRY.items()))


def get(name: str) -> ScenarioDef:
    reg = registry()
    if name not in reg:
        raise ScenarioError(f"unknown scenario '{name}'", list(reg))
    return reg[name]


@dataclass(frozen=True)
class Scenario:
    """A scenario name, a controller name and setting overrides: plain data, picklable."""

    name: str
    controller: str | None = None
    overrides: tuple[tuple[str, Value], ...] = ()

    @classmethod
    def make(cls, name: str, controller: str | None = None,
             settings: dict[str, Any] | Sequence[tuple[str, Any]] = ()) -> "Scenario":
        """Validate and freeze the overrides (unknown names list the valid ones)."""
        defn = get(name)
        valid = defn.all_settings(controller)
        items = dict(settings)
        parsed = []
        for key, value in items.items():
            if key not in valid:
                raise ScenarioError(f"unknown setting '{key}' for scenario '{name}' with "
                                    f"controller '{controller or defn.default_controller}'",
                                    sorted(valid))
            parsed.append((key, valid[key].parse(value)))
        return cls(name, controller or defn.default_controller, tuple(sorted(parsed)))

    @property
    def definition(self) -> ScenarioDef:
        return get(self.name)

    def settings(self) -> dict[str, Value]:
        """Every setting with its value (defaults filled in)."""
        valid = self.definition.all_settings(self.controller)
        out = {k: s.default for k, s in valid.items()}
        out.update(dict(self.overrides))
        return out

    def with_settings(self, **changes: Any) -> "Scenario":
        merged = dict(self.overrides)
        merged.update(changes)
        return Scenario.make(self.name, self.controller, merged)

    def build(self) -> Setup:
        """Build plant, reference, disturbances and controller from the settings."""
        defn = self.definition
        values = self.settings()
        setup = defn.build(values)
        if values["duration"] > 0:
            setup.horizon = float(values["duration"])
        setup.context.setdefault("Ts", setup.Ts)
        cdef = defn.controller(self.controller)
        gains = cdef.gains(**{s.name: values[s.name] for s in cdef.settings})
        setup.controller = cdef.factory(setup.context, gains)
        return setup
