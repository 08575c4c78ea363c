"""Pieces every robot scenario shares: the typed controller context (a nominal model and the
names of the joint signals) and the baseline controllers that run on it."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from controllers.computed_torque import ComputedTorque, ComputedTorqueGains
from controllers.pd import PDGains, PDGravity

from .errors import ModelError
from .scenario import ControllerDef


class RigidModel(Protocol):
    """What a robot controller needs of its nominal model (Pinocchio or a book formula)."""

    @property
    def nv(self) -> int: ...

    def M(self, q: np.ndarray) -> np.ndarray: ...
    def bias(self, q: np.ndarray, v: np.ndarray) -> np.ndarray: ...
    def gravity(self, q: np.ndarray) -> np.ndarray: ...
    def inverse_dynamics(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray: ...
    def forward_dynamics(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray: ...


class FormulaDynamics:
    """The two dynamics maps of a book-formula model from its own ``M`` and ``bias``."""

    M: Callable[[np.ndarray], np.ndarray]
    bias: Callable[[np.ndarray, np.ndarray], np.ndarray]

    def inverse_dynamics(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """τ = M(q) a + C(q, v) v + g(q)."""
        return self.M(q) @ a + self.bias(q, v)

    def forward_dynamics(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """q̈ = M(q)^-1 (τ - C(q, v) v - g(q))."""
        return np.linalg.solve(self.M(q), tau - self.bias(q, v))


@dataclass(frozen=True)
class RobotContext:
    """Handed to robot controller factories: the nominal model, the control period, and the
    names of the measured joint positions and rates and of the joint inputs, in the nominal
    model's joint order. The plant itself is not handed on."""

    nominal: RigidModel
    Ts: float
    q_names: tuple[str, ...]
    v_names: tuple[str, ...]
    u_names: tuple[str, ...]

    def __post_init__(self) -> None:
        n = self.nominal.nv
        if not len(self.q_names) == len(self.v_names) == n:
            raise ModelError(
                f"{len(self.q_names)} position and {len(self.v_names)} rate "
                f"signals for a nominal model with {n} dofs"
            )


def _computed_torque(ctx: RobotContext, gains: ComputedTorqueGains) -> ComputedTorque:
    nom = ctx.nominal
    return ComputedTorque(nom.inverse_dynamics, ctx.q_names, ctx.v_names, ctx.u_names, gains)


def _pd_gravity(ctx: RobotContext, gains: PDGains) -> PDGravity:
    return PDGravity(ctx.nominal.gravity, ctx.q_names, ctx.v_names, ctx.u_names, gains)


BASELINES = (
    ControllerDef(
        "computed_torque",
        "baseline: inverse dynamics on the nominal model + PD",
        ComputedTorqueGains,
        _computed_torque,
    ),
    ControllerDef(
        "pd_gravity", "baseline: joint PD with nominal gravity compensation", PDGains, _pd_gravity
    ),
)
