"""Rerun recording of a Run: a 3-D scene for MuJoCo plants and time series of every array.

Entity paths: ``world/<body>`` (pose per sample, world frame) with static geometry children
``world/<body>/<geom>`` (geoms fixed to the world under ``world/static/``);
``world/reference/<body>`` for the reference pose (ghost) when the
scenario gives one; ``plots/<group>/<name>`` (``/<name><i>`` per component of a vector signal,
``s1``, ``s2``, ...), each series named with its unit and coloured. One timeline, ``sim_time``.
Every file carries its default blueprint (the layout it opens with), a recording id of its own
under the scenario's application id. Everything is sent in columns, one call per entity, and
written to a temporary file that is renamed when complete.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import subprocess
import sys
import uuid
from collections.abc import Callable
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from .errors import ObsMujocoError
from .plants.mujoco_plant import MujocoPlant, load_model
from .run import MAX_POINTS, Run, kept_samples

TIMELINE = "sim_time"


def _xyzw(wxyz: np.ndarray) -> np.ndarray:
    return np.asarray(wxyz)[..., [1, 2, 3, 0]]


def body_poses(model: mujoco.MjModel, qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World positions (T, nbody, 3) and quaternions (T, nbody, 4, w first) from qpos (T, nq)."""
    d = mujoco.MjData(model)
    T = qpos.shape[0]
    pos = np.zeros((T, model.nbody, 3))
    quat = np.zeros((T, model.nbody, 4))
    q, xpos, xquat = d.qpos, d.xpos, d.xquat  # views, made once
    kinematics = mujoco.mj_kinematics
    for k in range(T):
        q[:] = qpos[k]
        kinematics(model, d)
        pos[k] = xpos
        quat[k] = xquat
    return pos, quat


def _log_geometry(
    rec: rr.RecordingStream, model: mujoco.MjModel, root: str, alpha: float | None = None
) -> None:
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
        rec.log(
            path,
            rr.Transform3D(
                translation=model.geom_pos[g],
                quaternion=rr.Quaternion(xyzw=_xyzw(model.geom_quat[g])),
            ),
            static=True,
        )
        shape: Any
        if gtype == mujoco.mjtGeom.mjGEOM_CAPSULE:
            shape = rr.Capsules3D(
                lengths=[2 * size[1]],
                radii=[size[0]],
                translations=[[0, 0, -size[1]]],
                colors=color,
            )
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


def _send_scene(
    rec: rr.RecordingStream, model: mujoco.MjModel, qpos: np.ndarray, time: rr.TimeColumn, root: str
) -> None:
    pos, quat = body_poses(model, qpos)
    for b in range(1, model.nbody):
        name = model.body(b).name or f"body{b}"
        rr.send_columns(
            f"{root}/{name}",
            indexes=[time],
            columns=rr.Transform3D.columns(translation=pos[:, b], quaternion=_xyzw(quat[:, b])),
            recording=rec,
        )


def _qpos_of(run: Run, plant: MujocoPlant, ghost: dict[str, str] | None) -> np.ndarray:
    m = plant.model
    names = plant.spec.state.names[: m.nq]
    q = run.stack("state", names)
    if ghost:
        q = q.copy()
        for coord, path in ghost.items():
            q[:, names.index(coord)] = run[path]
    return q


def component_names(name: str, n: int) -> list[str]:
    """A vector signal's components: ``s`` -> ``s1``, ``s2``, ``s3``."""
    return [name] if n == 1 else [f"{name}{i + 1}" for i in range(n)]


_PALETTE = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
]


#: which entity carries a series that several arrays hold identically, in the same unit (a
#: measured output equal to the state, a reference derivative equal to another): a tracked or
#: panel array first, then the first group listed
_OWNER = ("y", "r", "u", "w", "signals", "state")


def series_entities(run: Run) -> dict[str, tuple[str, str, np.ndarray]]:
    """Entity -> (label with unit, array path, column) of every recorded time series:
    ``plots/<group>/<name>`` or, for a vector, ``plots/<group>/<name>/<name><i>``. A column
    equal sample for sample, in the same unit, to one already listed of its own group, or a
    state equal to any, is recorded once, its label naming both (``y/q1 = state/q1 [rad]``);
    tracked and panel arrays always keep their own entity."""
    out: dict[str, tuple[str, str, np.ndarray]] = {}
    owner: dict[tuple[str, bytes], tuple[str, str]] = {}  # (unit, digest) -> (entity, group)
    shown = {p for pair in run.meta.get("tracking", []) for p in pair}
    shown |= set(run.meta.get("panels", []))
    order = sorted(
        ((g, n) for g, arrs in run.arrays.items() for n in arrs),
        key=lambda gn: (
            f"{gn[0]}/{gn[1]}" not in shown,
            _OWNER.index(gn[0]) if gn[0] in _OWNER else len(_OWNER),
        ),
    )
    for group, sname in order:
        cols = np.asarray(run.arrays[group][sname], dtype=float).reshape(len(run.t), -1)
        unit = run.units.get(group, {}).get(sname, "")
        names = component_names(sname, cols.shape[1])
        for i, comp in enumerate(names):
            entity = f"plots/{group}/{sname}" + ("" if len(names) == 1 else f"/{comp}")
            column = np.ascontiguousarray(cols[:, i])
            key = (unit, hashlib.blake2b(column.data, digest_size=16).digest())  # not a copy
            held = owner.get(key)
            if (
                held
                and f"{group}/{sname}" not in shown
                and group in ("state", held[1])
                and np.array_equal(out[held[0]][2], column)
            ):
                label, path, column = out[held[0]]
                name, _, rest = label.partition(" [")
                out[held[0]] = (
                    f"{name} = {group}/{comp}" + (f" [{rest}" if rest else ""),
                    path,
                    column,
                )
                continue
            owner.setdefault(key, (entity, group))
            out[entity] = (
                f"{group}/{comp}" + (f" [{unit}]" if unit else ""),
                f"{group}/{sname}",
                cols[:, i],
            )
    return out


def blueprint(run: Run, scene: bool) -> rrb.Blueprint:
    """The default layout: the 3-D view (robots and replayed scenes), one plot per tracked pair
    with the measured signal over its reference, the inputs, the scenario's panels and the
    controller's signals."""
    plots = []
    for measured, ref in run.meta.get("tracking", []):
        plots.append(
            rrb.TimeSeriesView(
                name=f"{measured} and {ref}", contents=[f"plots/{measured}/**", f"plots/{ref}/**"]
            )
        )
    plots.append(rrb.TimeSeriesView(name="inputs", origin="plots/u"))
    for panel in run.meta.get("panels", []):
        plots.append(rrb.TimeSeriesView(name=panel, contents=[f"plots/{panel}/**"]))
    plots.append(rrb.TimeSeriesView(name="controller and monitor signals", origin="plots/signals"))
    grid = rrb.Grid(*plots)
    layout = (
        rrb.Horizontal(rrb.Spatial3DView(name="scene", origin="world"), grid, column_shares=[2, 3])
        if scene
        else grid
    )
    return rrb.Blueprint(layout, collapse_panels=True)


def write_rrd(
    run: Run,
    path: str | Path,
    plant: object | None = None,
    ghost: dict[str, str] | None = None,
    name: str = "obs_mujoco",
    paths: dict[str, tuple[str, str]] | None = None,
    scene: tuple[str, Callable[[Run], np.ndarray]] | None = None,
    max_points: int = MAX_POINTS,
) -> Path:
    """Write ``run`` to ``path`` (.rrd) with its default blueprint. With a
    :class:`MujocoPlant` the 3-D scene is included; ``ghost`` maps qpos coordinates to run
    arrays for a translucent reference pose; ``paths`` (name -> x and y arrays) are drawn as line
    strips on ``world/paths/<name>``; ``scene`` (MJCF file, run -> qpos) gives an ODE plant a
    3-D view, replayed kinematically. Every series keeps at most ``max_points`` samples (every
    k-th and the last, :func:`~obs_mujoco.run.kept_samples`), and a series equal to another is
    recorded once (:func:`series_entities`). The application id is the scenario's, the
    recording id unique to this file, so that several runs of one scenario open side by side as
    separate recordings."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.partial")
    app = "obs_mujoco_" + re.sub(r"[^A-Za-z0-9_-]", "_", name)
    rec = rr.RecordingStream(app, recording_id=str(uuid.uuid4()))
    has_scene = isinstance(plant, MujocoPlant) or scene is not None
    rec.save(str(tmp), default_blueprint=blueprint(run, has_scene))
    k = kept_samples(len(run.t), max_points)
    t = run.t[k]
    # integer nanoseconds: rerun converts a float array element by element (hundreds of ms)
    time = rr.TimeColumn(
        TIMELINE, duration=np.round(t * 1e9).astype(np.int64).astype("timedelta64[ns]")
    )
    if isinstance(plant, MujocoPlant):
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        _log_geometry(rec, plant.model, "world")
        _send_scene(rec, plant.model, _qpos_of(run, plant, None)[k], time, "world")
        if ghost:
            _log_geometry(rec, plant.model, "world/reference", alpha=0.25)
            _send_scene(rec, plant.model, _qpos_of(run, plant, ghost)[k], time, "world/reference")
        for pname, (px, py) in (paths or {}).items():
            strip = np.column_stack([run[px], run[py], np.full(len(run.t), 1e-3)])
            rec.log(f"world/paths/{pname}", rr.LineStrips3D([strip], radii=[0.004]), static=True)
    if scene is not None and not isinstance(plant, MujocoPlant):
        model = load_model(scene[0])
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        _log_geometry(rec, model, "world")
        _send_scene(rec, model, np.asarray(scene[1](run))[k], time, "world")
    for i, (entity, (label, _, column)) in enumerate(series_entities(run).items()):
        rec.log(
            entity, rr.SeriesLines(names=[label], colors=[_PALETTE[i % len(_PALETTE)]]), static=True
        )
        rr.send_columns(
            entity, indexes=[time], columns=rr.Scalars.columns(scalars=column[k]), recording=rec
        )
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


_ANSI = re.compile(r"\x1b\[[0-9;]*m")
_CHUNK = re.compile(r"with (\d+) rows .* - (/\S+) - data columns: \[([^\]]*)\]")
_STORE = re.compile(r"StoreId\(\s*(Recording|Blueprint),\s*\"([^\"]+)\",\s*\"([^\"]+)\"")
#: the temporal data a run records (the static names, colours and shapes are not counted)
_TEMPORAL = ("Scalars:scalars", "Transform3D:translation")


def _print(path: str | Path) -> str:
    env = dict(os.environ, RERUN_ANALYTICS="0")
    out = subprocess.run(
        [rerun_cli(), "rrd", "print", str(path)],
        capture_output=True,
        text=True,
        env=env,
        check=False,
    )
    # rerun 0.41 exits with 0 on a file it cannot open and says so on stderr
    errors = [line for line in out.stderr.splitlines() if "ERROR" in line]
    if out.returncode != 0 or errors:
        said = (errors or out.stderr.strip().splitlines() or ["no message"])[-1]
        raise ObsMujocoError(f"rerun rrd print failed on {path}: {_ANSI.sub('', said).strip()}")
    return out.stdout


def rrd_contents(path: str | Path) -> dict[str, int]:
    """Entity path -> number of rows of its time series or poses, read back with
    ``rerun rrd print`` (verifies the file)."""
    rows: dict[str, int] = {}
    for m in _CHUNK.finditer(_print(path)):
        if any(c in m.group(3) for c in _TEMPORAL):
            entity = m.group(2).lstrip("/")
            rows[entity] = rows.get(entity, 0) + int(m.group(1))
    return rows


def rrd_stores(path: str | Path) -> dict[str, set[tuple[str, str]]]:
    """The stores of a file: ``{"Recording": {(application id, recording id)}, "Blueprint":
    {...}}``, ``"series"``: the entities whose series carry a name, and ``"static"``: the
    entities with static data (geometry, names)."""
    text = _print(path)
    out: dict[str, set] = {"Recording": set(), "Blueprint": set(), "series": set()}
    out["static"] = {
        m.group(2).lstrip("/")
        for m in _CHUNK.finditer(text)
        if not any(c in m.group(3) for c in _TEMPORAL)
    }
    for kind, app, rid in _STORE.findall(text):
        out[kind].add((app, rid))
    out["series"] = {
        m.group(2).lstrip("/") for m in _CHUNK.finditer(text) if "SeriesLines:names" in m.group(3)
    }
    return out
