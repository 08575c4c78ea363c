"""Wiring by name: the measurements a controller or observer reads and the inputs it commands,
resolved once against the plant's signal spec."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from controllers.base import Controller, Observer

from .errors import ScenarioError
from .plants.base import PlantSpec, SignalGroup


def _selection(idx: np.ndarray, n: int) -> slice | np.ndarray | None:
    """None for the identity, a slice for a contiguous ascending run, else the index array."""
    if len(idx) == n and np.array_equal(idx, np.arange(n)):
        return None
    if len(idx) and np.array_equal(idx, np.arange(idx[0], idx[0] + len(idx))):
        return slice(int(idx[0]), int(idx[0]) + len(idx))
    return idx


def resolve(names: tuple[str, ...], group: SignalGroup, who: str, what: str) -> np.ndarray:
    """Positions of ``names`` in ``group``; a missing name raises :class:`ScenarioError`
    naming it and listing the available ones."""
    out = []
    for n in names:
        if n not in group.names:
            raise ScenarioError(f"{who}: no plant {what} named '{n}'", list(group.names))
        out.append(group.names.index(n))
    return np.array(out, dtype=int)


@dataclass(frozen=True)
class Wire:
    """Where one object's vectors sit in the plant's: ``y`` and ``u`` are selections of the
    plant's measurement and input vectors (None: the whole vector in the plant's order)."""

    y: slice | np.ndarray | None
    u: slice | np.ndarray | None

    def pick_y(self, y: np.ndarray) -> np.ndarray:
        return y if self.y is None else y[self.y]

    def pick_u(self, u: np.ndarray) -> np.ndarray:
        return u if self.u is None else u[self.u]


def wire_controller(ctrl: Controller, spec: PlantSpec) -> tuple[Wire, np.ndarray | None]:
    """The controller's measurement selection and, when its ``commands`` are the plant's inputs
    in another order, the permutation that puts its output in the plant's order."""
    who = f"controller {type(ctrl).__name__}"
    y = resolve(tuple(ctrl.reads), spec.y, who, "measurement")
    u = resolve(tuple(ctrl.commands), spec.u, who, "input")
    if sorted(u.tolist()) != list(range(len(spec.u))):
        missing = [n for n in spec.u.names if n not in ctrl.commands]
        raise ScenarioError(
            f"{who} commands {', '.join(ctrl.commands) or 'no input'}; the plant "
            f"needs every input, missing {', '.join(missing) or 'none'} (or "
            f"one named twice)",
            list(spec.u.names),
        )
    order = None if np.array_equal(u, np.arange(len(u))) else np.argsort(u)
    return Wire(_selection(y, len(spec.y)), None), order


def wire_observer(obs: Observer, spec: PlantSpec) -> Wire:
    """An observer's measurement and input selections."""
    who = f"observer '{obs.name}'"
    y = resolve(tuple(obs.reads), spec.y, who, "measurement")
    u = resolve(tuple(obs.reads_u), spec.u, who, "input")
    return Wire(_selection(y, len(spec.y)), _selection(u, len(spec.u)))
