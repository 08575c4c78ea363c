"""Nominal rigid-body model from Pinocchio, built from the plant's own MJCF file.

The controller's model comes from here, never from the MuJoCo plant's internals. Pinocchio's
MJCF parser ignores ``<option gravity>``, so the gravity of the MJCF is copied in by hand. It
also reads only the first body tree of ``<worldbody>``: a model with another tree before the
robot is refused by the consistency check (the moving masses differ).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

from ..errors import ModelError
from ..plants.mujoco_plant import load_model, mjcf_path, model_files


@dataclass(frozen=True)
class Mismatch:
    """Explicit difference between the nominal model and the plant.

    ``mass_scale`` scales the mass and inertia of every body; ``body_scale`` does so per body;
    ``payload`` adds a point mass ``(body, mass, (x, y, z) in the body frame)``.
    """

    mass_scale: float = 1.0
    body_scale: dict[str, float] = field(default_factory=dict)
    payload: tuple[str, float, tuple[float, float, float]] | None = None

    def __post_init__(self) -> None:
        for name, s in [("mass_scale", self.mass_scale), *self.body_scale.items()]:
            if not (np.isfinite(s) and s > 0):
                raise ModelError(f"mismatch scale for {name} must be > 0, got {s}")
        if self.payload is not None and not (self.payload[1] >= 0):
            raise ModelError(f"payload mass must be >= 0, got {self.payload[1]}")

    @property
    def is_identity(self) -> bool:
        return self.mass_scale == 1.0 and not self.body_scale and not self.payload


class NominalModel:
    """``M(q)``, ``bias(q, v)`` = C(q, v) v + g(q) and ``gravity(q)`` from Pinocchio, and the
    two dynamics maps computed by Pinocchio's recursive algorithms: ``inverse_dynamics`` (RNEA)
    and ``forward_dynamics`` (ABA).

    Joint coordinates are in Pinocchio's order, which for the chains of this testbed is the
    MJCF order; :meth:`dof_names` lists them.
    """

    def __init__(self, model: pin.Model, source: str) -> None:
        self.model_files: dict[str, str] = {}
        self.model = model
        self.data = model.createData()
        self.source = source
        # Pinocchio 3 filled only the upper triangle of crba's result, Pinocchio 4 fills both
        q = pin.integrate(model, pin.neutral(model), np.linspace(0.3, 1.1, model.nv))
        M = pin.crba(model, self.data, q)
        self._full = bool(np.array_equal(M, M.T))

    @classmethod
    def from_mjcf(cls, source: str | Path, mismatch: Mismatch | None = None) -> NominalModel:
        path = mjcf_path(source)
        mj = load_model(path)  # validates the file and gives the gravity the parser ignores
        try:
            model = pin.buildModelFromMJCF(str(path))
        except Exception as exc:  # the C++ parser raises plain RuntimeError
            raise ModelError(f"Pinocchio could not parse MJCF file {path}: {exc}") from None
        model.gravity.linear = np.array(mj.opt.gravity, dtype=float)
        from .cross_check import consistency  # the check needs the class; imported here

        consistency(mj, cls(model, str(path)))
        if mismatch is not None and not mismatch.is_identity:
            _apply_mismatch(model, mj, mismatch, path)
        nominal = cls(model, str(path))
        nominal.model_files = model_files(path)
        return nominal

    @property
    def nv(self) -> int:
        return int(self.model.nv)

    def dof_names(self) -> list[str]:
        return [self.model.names[j] for j in range(1, self.model.njoints)]

    def M(self, q: np.ndarray) -> np.ndarray:
        """Joint-space inertia (crba, armature included), symmetric."""
        M = pin.crba(self.model, self.data, np.asarray(q, float))
        return M.copy() if self._full else np.triu(M) + np.triu(M, 1).T

    def bias(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Coriolis, centrifugal and gravity torques ``C(q, v) v + g(q)`` (no friction)."""
        return pin.nonLinearEffects(
            self.model, self.data, np.asarray(q, float), np.asarray(v, float)
        ).copy()

    def gravity(self, q: np.ndarray) -> np.ndarray:
        return pin.computeGeneralizedGravity(self.model, self.data, np.asarray(q, float)).copy()

    def inverse_dynamics(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """τ = M(q) a + C(q, v) v + g(q), by the recursive Newton-Euler algorithm."""
        return pin.rnea(self.model, self.data, q, v, a).copy()

    def forward_dynamics(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """q̈ = M(q)^-1 (τ - C(q, v) v - g(q)), by the articulated-body algorithm."""
        return pin.aba(self.model, self.data, q, v, tau).copy()


def _body_inertia(mj: mujoco.MjModel, b: int, scale: float) -> pin.Inertia:
    """The MuJoCo body's own inertia (body frame) times ``scale``."""
    R = pin.Quaternion(*mj.body_iquat[b]).toRotationMatrix()  # (w, x, y, z)
    I = R @ np.diag(mj.body_inertia[b]) @ R.T
    return pin.Inertia(scale * mj.body_mass[b], np.array(mj.body_ipos[b]), scale * I)


def _body_frame(model: pin.Model, name: str, path: Path) -> pin.Frame:
    if not model.existFrame(name):
        raise ModelError(f"{path}: no body named '{name}' in the Pinocchio model")
    return model.frames[model.getFrameId(name)]


def _apply_mismatch(model: pin.Model, mj: mujoco.MjModel, mm: Mismatch, path: Path) -> None:
    """Rebuild each joint's inertia as the sum of its bodies' inertias (Pinocchio merges fixed
    bodies into the joint that carries them), each body scaled, plus the payload point mass."""
    scales = {mj.body(b).name: mm.mass_scale for b in range(1, mj.nbody)}
    for name, s in mm.body_scale.items():
        if name not in scales:
            raise ModelError(
                f"{path}: mismatch names body '{name}', which does not exist; "
                f"valid: {', '.join(scales)}"
            )
        scales[name] = s * mm.mass_scale
    exact = [pin.Inertia.Zero() for _ in range(model.njoints)]
    scaled = [pin.Inertia.Zero() for _ in range(model.njoints)]
    for name, s in scales.items():
        frame = _body_frame(model, name, path)
        b = mj.body(name).id
        exact[frame.parentJoint] += frame.placement.act(_body_inertia(mj, b, 1.0))
        scaled[frame.parentJoint] += frame.placement.act(_body_inertia(mj, b, s))
    if mm.payload is not None:
        body, mass, pos = mm.payload
        frame = _body_frame(model, body, path)
        point = pin.Inertia(float(mass), np.asarray(pos, float), np.zeros((3, 3)))
        scaled[frame.parentJoint] += frame.placement.act(point)
    for j in range(1, model.njoints):
        gap = np.max(np.abs(exact[j].matrix() - model.inertias[j].matrix()))
        if gap > 1e-9:
            raise ModelError(
                f"{path}: the bodies of joint '{model.names[j]}' do not sum to "
                f"Pinocchio's inertia (gap {gap:.3g}); cannot apply the mismatch"
            )
        model.inertias[j] = scaled[j]
