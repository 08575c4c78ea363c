"""What a scenario builds: a :class:`Rig` (all that acts on the plant), the controller's typed
context and monitors (its wiring), and a :class:`View` (how a run is shown)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from controllers.base import Controller, Observer

from .errors import ScenarioError
from .plants.base import Disturbance, Plant
from .signals import Actuators, Sensors, Zero


class Reference(Protocol):
    """A reference: ``names`` and ``r(t)`` of shape (order + 1, n) (row k: k-th derivative)."""

    @property
    def names(self) -> tuple[str, ...]: ...

    def __call__(self, t: float) -> np.ndarray: ...


@dataclass
class Rig:
    """Everything that acts on the plant during a run.

    ``truth`` holds ground truth the scenario knows as functions of time (a fault schedule, a
    disturbance the plant takes through a channel), recorded as ``signals/truth.<name>`` and
    never shown to the controller."""

    plant: Plant
    Ts: float
    horizon: float
    reference: Reference
    disturbance: Disturbance | None = None
    sensors: Sensors = field(default_factory=Sensors)
    actuators: Actuators = field(default_factory=Actuators)
    state_bound: float = math.inf
    truth: dict[str, Callable[[float], Any]] = field(default_factory=dict)
    #: the units of ``truth`` (those it names)
    truth_units: dict[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.Ts) and self.Ts > 0):
            raise ScenarioError(f"control period Ts must be > 0, got {self.Ts}")
        if not (math.isfinite(self.horizon) and self.horizon > 0):
            raise ScenarioError(f"horizon must be > 0, got {self.horizon}")
        if self.disturbance is None:
            self.disturbance = Zero(self.plant.spec.w.names)
        self.sensors.bind(self.plant.spec.y)
        self.actuators.bind(self.plant.spec.u)

    @property
    def w(self) -> Disturbance:
        """The disturbance acting on the plant's w channels (zero when none was given)."""
        return self.disturbance if self.disturbance is not None else Zero(self.plant.spec.w.names)

    def random_elements(self) -> dict[str, Any]:
        """Every element of the rig that draws random numbers (sensor noise, a random
        disturbance, a plant with random parameters or initial conditions, and what they hold:
        a fault, a MuJoCo perturbation), by its role: each draws from the run's stream of that
        name (:func:`~obs_mujoco.loop.stream`), so adding or removing one never changes another's
        draws."""
        roles = {
            "sensors.noise": self.sensors.noise,
            "sensors": self.sensors,
            "actuators": self.actuators,
            "disturbance": self.disturbance,
            "plant": self.plant,
        }
        out: dict[str, Any] = {}
        for role, x in roles.items():
            out |= random_parts(role, x)
        return out


def random_parts(role: str, element: object) -> dict[str, Any]:
    """``element`` (if it has ``reseed``) and, recursively, the parts its ``random_parts()``
    lists, each by ``<role>.<part>``."""
    out = {role: element} if hasattr(element, "reseed") else {}
    parts = getattr(element, "random_parts", None)
    for name, part in (parts() if parts is not None else {}).items():
        out |= random_parts(f"{role}.{name}", part)
    return out


#: signals computed from a finished run (a View's ``derived``)
Derived = Callable[[Any], dict[str, np.ndarray]]


@dataclass
class View:
    """How a run is shown (figures, recording, metrics); nothing here acts on the run.

    ``tracking``: (measured, reference) array pairs the metrics and figures treat as tracking;
    ``derived``: signals computed from a finished run (added to ``signals/``), with their
    ``derived_units``;
    ``scene``: a 3-D view for a plant that is not MuJoCo, (MJCF file, run -> qpos (T, nq));
    ``paths``: name -> (x array, y array), planar paths drawn in the 3-D scene;
    ``ghost``: qpos coordinate -> run array, a translucent reference pose;
    ``panels``: extra arrays the ``compare`` figure shows besides tracking and inputs;
    ``time_unit``: the unit of the run's time axis (s unless the book's model is in other units,
    e.g. days)."""

    tracking: list[tuple[str, str]] = field(default_factory=list)
    derived: Derived | None = None
    derived_units: dict[str, str] = field(default_factory=dict)
    scene: tuple[str, Callable[[Any], np.ndarray]] | None = None
    paths: dict[str, tuple[str, str]] = field(default_factory=dict)
    ghost: dict[str, str] = field(default_factory=dict)
    panels: tuple[str, ...] = ()
    time_unit: str = "s"
    #: the chapter's natural unit for figures, (name, its length in ``time_unit``), e.g.
    #: ("orbit", 5926.0): figures draw time in it, the run keeps ``time_unit``
    time_display: tuple[str, float] | None = None
    #: scenario events (label, time in the run's time unit): switch-overs, faults, pushes, drawn
    #: as labelled vertical lines
    events: tuple[tuple[str, float], ...] = ()
    #: observer estimates to draw over their truth: (vector signal, the state names of its
    #: components in order), each component over its state, the errors below on a log scale
    estimates: tuple[tuple[str, tuple[str, ...]], ...] = ()
    #: panels drawn as one overlay: (title, array paths)
    overlays: tuple[tuple[str, tuple[str, ...]], ...] = ()
    #: categorical signals drawn as labelled steps: (array path, the labels of 0, 1, ...; a
    #: negative or NaN value is "none")
    categories: tuple[tuple[str, tuple[str, ...]], ...] = ()
    #: horizontal lines: (array path, value, label), e.g. a detection threshold
    thresholds: tuple[tuple[str, float, str], ...] = ()
    #: array paths drawn on a log scale (errors, residuals and norms are by their name)
    log: tuple[str, ...] = ()
    #: array paths drawn thick and dark in their panel (the faulty thruster's command)
    emphasis: tuple[str, ...] = ()


@dataclass
class Setup:
    """A built scenario: the rig, the context handed to controller factories (a chapter's typed
    dataclass), the monitors beside the loop, the view and, once built, the controller."""

    rig: Rig
    context: Any
    view: View = field(default_factory=View)
    monitors: list[Observer] = field(default_factory=list)
    controller: Controller | None = None
    #: the challenges applied and the parameters they perturbed (run.json's ``challenges``)
    challenges: dict[str, Any] = field(default_factory=dict)
    #: whether the builder fixes the control period (``rate.scale`` does not apply)
    fixed_rate: bool = False

    def built(self) -> Controller:
        """The controller, once the scenario has built it (:meth:`Scenario.build`)."""
        if self.controller is None:
            raise ScenarioError("the scenario's controller is not built yet (Scenario.build)")
        return self.controller
