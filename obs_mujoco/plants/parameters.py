"""The physical parameters a MuJoCo plant exposes to ``param.<name>`` challenges, by MJCF name.

``<body>.mass`` and ``<body>.inertia`` (the principal inertia, all three), ``<joint>.damping``,
``<joint>.armature`` and ``<joint>.frictionloss`` (every dof of the joint), ``<geom>.friction``
(sliding, torsional and rolling) and ``<actuator>.gear``. Only named elements are listed; free
joints are not (their six dofs carry no joint parameter worth scaling).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from ..errors import ModelError

#: attribute -> (MuJoCo object, model array, doc)
ATTRIBUTES: dict[str, tuple[mujoco.mjtObj, str, str]] = {
    "mass": (mujoco.mjtObj.mjOBJ_BODY, "body_mass", "mass of the body"),
    "inertia": (mujoco.mjtObj.mjOBJ_BODY, "body_inertia", "principal inertia of the body"),
    "damping": (mujoco.mjtObj.mjOBJ_JOINT, "dof_damping", "viscous damping of the joint"),
    "armature": (mujoco.mjtObj.mjOBJ_JOINT, "dof_armature", "armature (rotor) inertia"),
    "frictionloss": (mujoco.mjtObj.mjOBJ_JOINT, "dof_frictionloss", "dry friction of the joint"),
    "friction": (mujoco.mjtObj.mjOBJ_GEOM, "geom_friction", "contact friction coefficients"),
    "gear": (mujoco.mjtObj.mjOBJ_ACTUATOR, "actuator_gear", "transmission gear of the actuator"),
}
#: the attributes whose change needs MuJoCo's derived constants recomputed (mj_setConst)
_CONSTANTS = ("mass", "inertia", "armature")
_ROTARY = {"damping": "N*m*s/rad", "armature": "kg*m^2", "frictionloss": "N*m"}
_LINEAR = {"damping": "N*s/m", "armature": "kg", "frictionloss": "N"}


@dataclass(frozen=True)
class ModelParameter:
    """One parameter: its name, where it sits (the model array and the entries it scales),
    its unit and doc."""

    name: str
    array: str
    index: tuple[int, ...] | tuple[int, slice]
    unit: str
    doc: str

    @property
    def attribute(self) -> str:
        return self.name.rpartition(".")[2]


def _names(m: mujoco.MjModel, obj: mujoco.mjtObj, n: int) -> list[tuple[int, str]]:
    out = []
    for i in range(n):
        name = mujoco.mj_id2name(m, obj, i)
        if name:
            out.append((i, name))
    return out


def model_parameters(m: mujoco.MjModel) -> dict[str, ModelParameter]:
    """Every parameter of the model, by ``<element>.<attribute>``."""
    out: dict[str, ModelParameter] = {}

    def add(name: str, attr: str, index: tuple, unit: str) -> None:
        out[f"{name}.{attr}"] = ModelParameter(
            f"{name}.{attr}", ATTRIBUTES[attr][1], index, unit, ATTRIBUTES[attr][2]
        )

    for b, name in _names(m, mujoco.mjtObj.mjOBJ_BODY, m.nbody):
        if b > 0:
            add(name, "mass", (b,), "kg")
            add(name, "inertia", (b, slice(None)), "kg*m^2")
    free = int(mujoco.mjtJoint.mjJNT_FREE)
    for j, name in _names(m, mujoco.mjtObj.mjOBJ_JOINT, m.njnt):
        jt = int(m.jnt_type[j])
        if jt == free:
            continue
        adr = int(m.jnt_dofadr[j])
        dofs = tuple(range(adr, adr + (3 if jt == int(mujoco.mjtJoint.mjJNT_BALL) else 1)))
        units = _LINEAR if jt == int(mujoco.mjtJoint.mjJNT_SLIDE) else _ROTARY
        for attr, unit in units.items():
            add(name, attr, (dofs,), unit)
    for g, name in _names(m, mujoco.mjtObj.mjOBJ_GEOM, m.ngeom):
        add(name, "friction", (g, slice(None)), "1")
    for a, name in _names(m, mujoco.mjtObj.mjOBJ_ACTUATOR, m.nu):
        add(name, "gear", (a, 0), "1")
    return out


class Scaled:
    """Parameters of a model multiplied by levels: :meth:`set` writes nominal * level into the
    model (and recomputes MuJoCo's derived constants when a mass, an inertia or an armature
    changed, on a scratch ``MjData`` so the run's own data is untouched)."""

    def __init__(self, m: mujoco.MjModel, params: list[ModelParameter]) -> None:
        self.m, self.params = m, params
        self.nominal = [np.array(getattr(m, p.array)[p.index], dtype=float) for p in params]
        self._scratch = mujoco.MjData(m) if any(p.attribute in _CONSTANTS for p in params) else None
        self._levels: list[float] = [1.0] * len(params)

    def set(self, levels: list[float]) -> None:
        if levels == self._levels:
            return
        for p, nominal, k in zip(self.params, self.nominal, levels, strict=True):
            if not (np.isfinite(k) and k > 0):
                raise ModelError(f"parameter '{p.name}' scale must be > 0, got {k}")
            getattr(self.m, p.array)[p.index] = nominal * k
        if self._scratch is not None:
            mujoco.mj_setConst(self.m, self._scratch)
        self._levels = list(levels)
