"""Physical validation of MJCF models at load, naming the file and the element at fault.

MuJoCo compiles some invalid values silently (a negative mass becomes 0) and Pinocchio builds a
model from a NaN inertia; both are refused here before any simulation:

* every numeric attribute finite;
* ``mass`` not negative (``<inertial>``: positive); ``density`` not negative;
* ``diaginertia`` positive and satisfying the triangle inequality; ``fullinertia`` positive
  definite with principal moments satisfying it;
* ``<option timestep>`` positive and at least 1e-7 s;
* the compiled model: body masses and inertias finite and not negative, timestep positive.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np

from ..errors import ModelError

MIN_TIMESTEP = 1e-7
_NUMERIC = (
    "pos",
    "quat",
    "euler",
    "axis",
    "size",
    "mass",
    "diaginertia",
    "fullinertia",
    "timestep",
    "gravity",
    "density",
    "damping",
    "armature",
    "frictionloss",
    "range",
    "gear",
    "stiffness",
    "fromto",
    "ctrlrange",
    "kv",
    "kp",
)


def _numbers(text: str) -> list[float] | None:
    try:
        return [float(v) for v in text.split()]
    except ValueError:
        return None


def _label(el: ET.Element) -> str:
    name = el.get("name")
    return f"<{el.tag}{f' name={name!r}' if name else ''}>"


def _triangle(moments: list[float]) -> bool:
    a, b, c = sorted(moments)
    return a + b >= c * (1 - 1e-9)


def check_element(el: ET.Element, where: str) -> None:
    """The rules of this module for one XML element."""
    for attr in _NUMERIC:
        if attr not in el.attrib:
            continue
        vals = _numbers(el.get(attr, ""))
        if vals is None:
            continue
        if not all(math.isfinite(v) for v in vals):
            raise ModelError(f"{where}: {_label(el)} {attr}='{el.get(attr)}' is not finite")
    mass = _numbers(el.get("mass", ""))
    if mass and (mass[0] < 0 or (el.tag == "inertial" and mass[0] <= 0)):
        raise ModelError(
            f"{where}: {_label(el)} mass={mass[0]:g} must be "
            f"{'> 0' if el.tag == 'inertial' else '>= 0'}"
        )
    density = _numbers(el.get("density", ""))
    if density and density[0] < 0:
        raise ModelError(f"{where}: {_label(el)} density={density[0]:g} must be >= 0")
    diag = _numbers(el.get("diaginertia", ""))
    if diag and (len(diag) != 3 or min(diag) <= 0 or not _triangle(diag)):
        raise ModelError(
            f"{where}: {_label(el)} diaginertia='{el.get('diaginertia')}' must be "
            f"three positive moments satisfying the triangle inequality"
        )
    full = _numbers(el.get("fullinertia", ""))
    if full:
        ixx, iyy, izz, ixy, ixz, iyz = (full + [0.0] * 6)[:6]
        moments = np.linalg.eigvalsh(np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]))
        if len(full) != 6 or moments.min() <= 0 or not _triangle(list(moments)):
            raise ModelError(
                f"{where}: {_label(el)} fullinertia='{el.get('fullinertia')}' is not "
                f"a physical inertia (principal moments {np.round(moments, 6)})"
            )
    if el.tag == "option" and "timestep" in el.attrib:
        dt = _numbers(el.get("timestep", ""))
        if dt and not dt[0] >= MIN_TIMESTEP:
            raise ModelError(
                f"{where}: <option> timestep={el.get('timestep')} must be >= {MIN_TIMESTEP:g} s"
            )


def check_text(text: str, where: str, folder: Path | None = None) -> None:
    """Every element of an MJCF text (and of the files it includes, relative to ``folder``);
    ``where`` names it in errors ("MJCF file <path>")."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise ModelError(f"malformed {where}: {exc}") from None
    for el in root.iter():
        check_element(el, where)
        if el.tag == "include" and folder is not None and el.get("file"):
            inc = folder / el.get("file", "")
            if inc.is_file():
                check_text(inc.read_text(), f"MJCF file {inc}", inc.parent)


def check_compiled(m: mujoco.MjModel, where: str) -> None:
    """The compiled model's body masses, inertias and timestep."""
    if not (math.isfinite(m.opt.timestep) and m.opt.timestep >= MIN_TIMESTEP):
        raise ModelError(f"{where}: timestep {m.opt.timestep:g} must be >= {MIN_TIMESTEP:g} s")
    for b in range(1, m.nbody):
        mass, inertia = float(m.body_mass[b]), np.asarray(m.body_inertia[b])
        if (
            not (math.isfinite(mass) and np.all(np.isfinite(inertia)))
            or mass < 0
            or np.any(inertia < 0)
        ):
            raise ModelError(
                f"{where}: body '{m.body(b).name}' has mass {mass:g} and inertia "
                f"{inertia}: not physical"
            )
