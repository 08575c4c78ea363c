"""Rerun recording of a Run: a 3-D scene for MuJoCo plants and time series of every array.

Entity paths: ``world/<body>`` (pose per sample, world frame) with static geometry children
``world/<body>/<geom>`` (geoms fixed to the world under ``world/static/``);
``world/reference/<body>`` for the reference pose (ghost) when the
scenario gives one; ``plots/<group>/<name>`` (``/<i>`` per component of a vector signal). One
timeline, ``sim_time``. Everything is sent in columns, one call per entity, and written to a
temporary file that is renamed when complete.
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import rerun as rr

from .errors import ObsMujocoError
from .plants.mujoco_plant import MujocoPlant, load_model
from .run import Run

TIMELINE = "sim_time"


def _xyzw(wxyz: np.ndarray) -> np.ndarray:
    return np.asarray(wxyz)[..., [1, 2, 3, 0]]


def body_poses(model: mujoco.MjModel, qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World positions (T, nbody, 3) and quaternions (T, nbody, 4, w first) from qpos (T, nq)."""
    d = mujoco.MjData(model)
    T = qpos.shape[0]
    pos = np.zeros((T, model.nbody, 3))
    quat = np.zeros((T, model.nbody, 4))
    q, xpos, xquat = d.qpos, d.xpos, d.xquat   # views, made once
    kinematics = mujoco.mj_kinematics
    for k in range(T):
        q[:] = qpos[k]
        kinematics(model, d)
        pos[k] = xpos
        quat[k] = xquat
    return pos, quat


def _log_geometry(rec: rr.RecordingStream, model: mujoco.MjModel, root: str,
                  alpha: float | None = None) -> None:
    """Static shapes of every geom, under the entity of its body."""
    for g in range(model.ngeom):
        b = model.geom_bodyid[g]
        if b == 0 and alpha is not None:
            continue  # the ghost moves bodies only
        body = "static" if b == 0 else (model.body(b).name or f"body{b}")
        path = f"{root}/{body}/{model.geom(g).name or f'geom{g}'}"
        size = model.geom_size[g]
        rgba = np.array(model.geom_rgba[g])
        if alpha is not None:
            rgba[3] = alpha
        color = [(rgba * 255).astype(np.uint8)]
        gtype = model.geom_type[g]
        rec.log(path, rr.Transform3D(translation=model.geom_pos[g],
                                     quaternion=_xyzw(model.geom_quat[g])), static=True)
        if gtype == mujoco.mjtGeom.mjGEOM_CAPSULE:
            shape = rr.Capsules3D(lengths=[2 * size[1]], radii=[size[0]],
                                  translations=[[0, 0, -size[1]]], colors=color)
        elif gtype == mujoco.mjtGeom.mjGEOM_CYLINDER:
            shape = rr.Cylinders3D(lengths=[2 * size[1]], radii=[size[0]], colors=color)
        elif gtype == mujoco.mjtGeom.mjGEOM_SPHERE:
            shape = rr.Ellipsoids3D(half_sizes=[[size[0]] * 3], colors=color)
        elif gtype == mujoco.mjtGeom.mjGEOM_ELLIPSOID:
            shape = rr.Ellipsoids3D(half_sizes=[size], colors=color)
        elif gtype == mujoco.mjtGeom.mjGEOM_PLANE:
            half = [size[0] or 5.0, size[1] or 5.0, 1e-3]
            shape = rr.Boxes3D(half_sizes=[half], colors=color)
        elif gtype == mujoco.mjtGeom.mjGEOM_BOX:
            shape = rr.Boxes3D(half_sizes=[size], colors=color)
        else:  # meshes and others: their bounding box
            aabb = model.geom_aabb[g]
            shape = rr.Boxes3D(centers=[aabb[:3]], half_sizes=[aabb[3:]], colors=color)
        rec.log(path, shape, static=True)


def _send_scene(rec: rr.RecordingStream, model: mujoco.MjModel, qpos: np.ndarray,
                time: rr.TimeColumn, root: str) -> None:
    pos, quat = body_poses(model, qpos)
    for b in range(1, model.nbody):
        name = model.body(b).name or f"body{b}"
        rr.send_columns(f"{root}/{name}", indexes=[time],
                        columns=rr.Transform3D.columns(translation=pos[:, b],
                                                       quaternion=_xyzw(quat[:, b])),
                        recording=rec)


def _qpos_of(run: Run, plant: MujocoPlant, ghost: dict[str, str] | None) -> np.ndarray:
    m = plant.model
    names = plant.spec.state.names[:m.nq]
    q = run.stack("state", names)
    if ghost:
        q = q.copy()
        for coord, path in ghost.items():
            q[:, names.index(coord)] = run[path]
    return q


def write_rrd(run: Run, path: str | Path, plant: object | None = None,
              ghost: dict[str, str] | None = None, name: str = "obs_mujoco",
              paths: dict[str, tuple[str, str]] | None = None,
              scene: tuple[str, object] | None = None) -> Path:
    """Write ``run`` to ``path`` (.rrd). With a :class:`MujocoPlant` the 3-D scene is included;
    ``ghost`` maps qpos coordinates to run arrays for a translucent reference pose; ``paths``
    (name -> x and y arrays) are drawn as line strips on ``world/paths/<name>``; ``scene``
    (MJCF file, run -> qpos) gives an ODE plant a 3-D view, replayed kinematically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.partial")
    app = "obs_mujoco_" + re.sub(r"[^A-Za-z0-9_-]", "_", name)
    rec = rr.RecordingStream(app, recording_id=app)
    rec.save(str(tmp))
    # integer nanoseconds: rerun converts a float array element by element (hundreds of ms)
    time = rr.TimeColumn(TIMELINE, duration=np.round(run.t * 1e9).astype(np.int64)
                         .astype("timedelta64[ns]"))
    if isinstance(plant, MujocoPlant):
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        _log_geometry(rec, plant.model, "world")
        _send_scene(rec, plant.model, _qpos_of(run, plant, None), time, "world")
        if ghost:
            _log_geometry(rec, plant.model, "world/reference", alpha=0.25)
            _send_scene(rec, plant.model, _qpos_of(run, plant, ghost), time, "world/reference")
        for pname, (px, py) in (paths or {}).items():
            strip = np.column_stack([run[px], run[py], np.full(len(run.t), 1e-3)])
            rec.log(f"world/paths/{pname}", rr.LineStrips3D([strip], radii=[0.004]), static=True)
    if scene is not None and not isinstance(plant, MujocoPlant):
        model = load_model(scene[0])
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        _log_geometry(rec, model, "world")
        _send_scene(rec, model, np.asarray(scene[1](run)), time, "world")
    for group, arrays in run.arrays.items():
        for sname, a in arrays.items():
            a = np.asarray(a, dtype=float).reshape(len(run.t), -1)
            entity = f"plots/{group}/{sname}"
            if a.shape[1] == 1:
                rr.send_columns(entity, indexes=[time],
                                columns=rr.Scalars.columns(scalars=a[:, 0]), recording=rec)
            else:
                for i in range(a.shape[1]):
                    rr.send_columns(f"{entity}/{i}", indexes=[time],
                                    columns=rr.Scalars.columns(scalars=a[:, i]), recording=rec)
    rec.flush()
    rec.disconnect()
    os.replace(tmp, path)
    return path


def rerun_cli() -> str:
    """The ``rerun`` executable of this environment."""
    exe = Path(sys.executable).with_name("rerun")
    found = str(exe) if exe.exists() else shutil.which("rerun")
    if not found:
        raise ObsMujocoError("the rerun command-line tool is not installed (rerun-sdk)")
    return found


_CHUNK = re.compile(r"with (\d+) rows .* - (/\S+) - ")


def rrd_contents(path: str | Path) -> dict[str, int]:
    """Entity path -> number of rows, read back with ``rerun rrd print`` (verifies the file)."""
    env = dict(os.environ, RERUN_ANALYTICS="0")
    out = subprocess.run([rerun_cli(), "rrd", "print", str(path)], capture_output=True,
                         text=True, env=env, check=False)
    if out.returncode != 0:
        raise ObsMujocoError(f"rerun rrd print failed on {path}: {out.stderr.strip()}")
    rows: dict[str, int] = {}
    for m in _CHUNK.finditer(out.stdout):
        rows[m.group(2).lstrip("/")] = rows.get(m.group(2).lstrip("/"), 0) + int(m.group(1))
    return rows
