"""Pieces every robot scenario shares: the controller context built from a nominal model and
the measured joint signals, and the baseline controllers that run on it."""
from __future__ import annotations

from typing import Any, Protocol

import numpy as np

from controllers.computed_torque import ComputedTorque, ComputedTorqueGains
from controllers.pd import PDGains, PDGravity
from .errors import ModelError
from .plants.base import Plant
from .scenario import ControllerDef


class RigidModel(Protocol):
    """What a robot controller needs of its nominal model (Pinocchio or a book formula)."""

    nv: int

    def M(self, q: np.ndarray) -> np.ndarray: ...
    def bias(self, q: np.ndarray, v: np.ndarray) -> np.ndarray: ...
    def gravity(self, q: np.ndarray) -> np.ndarray: ...


def robot_context(plant: Plant, nominal: RigidModel, q_sensors: list[str],
                  v_sensors: list[str]) -> dict[str, Any]:
    """Context for controller factories: the nominal model and where q, q̇ sit in ``y``,
    in the nominal model's joint order. The plant itself is not handed on."""
    names = plant.spec.y.names
    for s in q_sensors + v_sensors:
        if s not in names:
            raise ModelError(f"sensor '{s}' not among the plant outputs {', '.join(names)}")
    if not len(q_sensors) == len(v_sensors) == nominal.nv:
        raise ModelError(f"{len(q_sensors)} position and {len(v_sensors)} velocity sensors "
                         f"for a nominal model with {nominal.nv} dofs")
    return {
        "nominal": nominal,
        "q_index": np.array([names.index(s) for s in q_sensors]),
        "v_index": np.array([names.index(s) for s in v_sensors]),
    }


def _computed_torque(ctx: dict[str, Any], gains: ComputedTorqueGains) -> ComputedTorque:
    nom = ctx["nominal"]
    return ComputedTorque(nom.M, nom.bias, ctx["q_index"], ctx["v_index"], gains)


def _pd_gravity(ctx: dict[str, Any], gains: PDGains) -> PDGravity:
    return PDGravity(ctx["nominal"].gravity, ctx["q_index"], ctx["v_index"], gains)


BASELINES = (
    ControllerDef("computed_torque", "baseline: inverse dynamics on the nominal model + PD",
                  ComputedTorqueGains, _computed_torque),
    ControllerDef("pd_gravity", "baseline: joint PD with nominal gravity compensation",
                  PDGains, _pd_gravity),
)
