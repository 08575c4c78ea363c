"""Models made of parts, composed with ``dm_control.mjcf`` (the MJCF object model): a chapter's
generator builds its model from named parts (links, segments, rotors, payloads, a moving deck)
and writes it as MJCF text, which MuJoCo and Pinocchio then read from the same file.

dm_control's ``mjcf`` is used rather than MuJoCo's ``MjSpec`` because its output is plain MJCF
that Pinocchio's parser reads, and because attaching a part keeps the part's own file usable
alone (the chapter-5 robot stays a robot-only file for Pinocchio, the deck is added around it).
"""

from __future__ import annotations

import logging
import warnings
from collections.abc import Sequence

import mujoco
import numpy as np

_GUARD = logging.NullHandler()
logging.getLogger().addHandler(_GUARD)  # absl's first log call (dm_control's renderer probe) would
try:  # call logging.basicConfig(), and the root logger would
    with warnings.catch_warnings():  # then print every INFO record of Dask to stderr
        warnings.simplefilter("ignore")  # dm_control probes an OpenGL display it does not need
        from dm_control import mjcf
finally:
    logging.getLogger().removeHandler(_GUARD)

#: the compiled-model fields two models must share to be the same model
FIELDS = (
    "body_parentid",
    "body_mass",
    "body_inertia",
    "body_pos",
    "body_quat",
    "body_ipos",
    "body_iquat",
    "jnt_type",
    "jnt_axis",
    "jnt_pos",
    "jnt_stiffness",
    "qpos_spring",
    "dof_armature",
    "dof_damping",
    "dof_frictionloss",
    "geom_type",
    "geom_size",
    "geom_pos",
    "geom_contype",
    "geom_conaffinity",
    "geom_friction",
    "actuator_gear",
    "actuator_trntype",
    "actuator_dyntype",
    "actuator_gaintype",
    "actuator_gainprm",
    "actuator_biasprm",
    "actuator_ctrlrange",
    "sensor_type",
    "sensor_objtype",
    "sensor_objid",
)


def planar_model(
    name: str, timestep: float, gravity: Sequence[float], integrator: str
) -> mjcf.RootElement:
    """A model whose joints default to hinges about +z without limits and whose geoms do not
    collide (the planar arms of chapters 6 and 7)."""
    root = mjcf.RootElement(model=name)
    root.option.timestep = timestep
    root.option.gravity = list(gravity)
    root.option.integrator = integrator
    root.default.joint.type = "hinge"
    root.default.joint.axis = [0, 0, 1]
    root.default.joint.limited = False
    root.default.geom.contype = 0
    root.default.geom.conaffinity = 0
    return root


def to_text(root: mjcf.RootElement, comment: str) -> str:
    """The MJCF text of a composed model, with a leading comment naming its generator."""
    return f"<!-- {comment} -->\n{root.to_xml_string(precision=17)}"


def field_mismatches(a: mujoco.MjModel, b: mujoco.MjModel, rtol: float = 1e-9) -> list[str]:
    """The compiled-model fields (:data:`FIELDS`, and the option) in which two models differ
    beyond ``rtol``; names are not compared (a part attached by dm_control is namespaced)."""
    out = []
    for f in FIELDS + ("opt.timestep", "opt.gravity", "opt.integrator"):
        obj_a, obj_b = (a.opt, b.opt) if f.startswith("opt.") else (a, b)
        key = f.removeprefix("opt.")
        x, y = np.asarray(getattr(obj_a, key)), np.asarray(getattr(obj_b, key))
        if x.shape != y.shape or not np.allclose(x, y, rtol=rtol, atol=rtol):
            out.append(f)
    return out
