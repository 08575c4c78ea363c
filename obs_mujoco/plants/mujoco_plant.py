"""MuJoCo plant: an MJCF model stepped by MuJoCo, addressed by names only."""

from __future__ import annotations

import hashlib
import os
import re
from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from ..errors import ModelError, SimulationDiverged
from ..signals import Zero
from .base import Disturbance, Plant, PlantSpec, SignalGroup, check_period
from .validation import MIN_TIMESTEP, check_compiled, check_text

#: the shipped MJCF models: package data (``obs_mujoco/assets``, in a checkout a link to the
#: top-level ``assets/``), so that a wheel, an sdist and an editable install find them alike
ASSETS = Path(__file__).resolve().parents[1] / "assets" / "mjcf"
# ``qfrc`` for a joint's generalized force, ``xfrc`` for a body wrench in world axes.
_XFRC = {"fx": 0, "fy": 1, "fz": 2, "tx": 3, "ty": 4, "tz": 5}
_WARNINGS = ("mjWARN_BADQACC", "mjWARN_BADQVEL", "mjWARN_BADQPOS", "mjWARN_BADCTRL")
_QPOS_QVEL = mujoco.mjtState.mjSTATE_QPOS | mujoco.mjtState.mjSTATE_QVEL
#: MuJoCo's last warning messages: its default handler writes MUJOCO_LOG.TXT into the working
#: folder; the plants route them here and into the divergence report instead
WARNING_LOG: list[str] = []


def _on_warning(message: str) -> None:
    WARNING_LOG.append(message)
    del WARNING_LOG[:-20]


class Perturbation(ABC):
    """A state-dependent perturbation modelled inside a MuJoCo plant (a model error such as
    chapter 7's Δn, a moving ground). :meth:`apply` runs before every physics substep and may
    add to ``qfrc_applied`` or drive the scene's own actuators; :meth:`truth` recomputes what it
    applied at the samples of a finished run, recorded as ``signals/truth.<name>``."""

    #: names and SI units of the ground truth it reports
    names: tuple[str, ...] = ()
    units: tuple[str, ...] = ()
    #: whether :meth:`apply` adds to ``qfrc_applied`` (the plant then clears it first)
    adds_force: bool = True

    def bind(self, model: mujoco.MjModel) -> None:  # noqa: B027 (optional: most use no names)
        """Resolve the names it uses (joints, actuators) in the plant's model, once."""

    @abstractmethod
    def apply(self, model: mujoco.MjModel, data: mujoco.MjData, t: float) -> None:
        """Act on ``data`` before the physics substep at time ``t``."""

    @abstractmethod
    def truth(self, t: np.ndarray, qpos: np.ndarray, qvel: np.ndarray) -> dict[str, np.ndarray]:
        """What it applied at the sample times (arrays time first), keyed by ``names``."""


def mjcf_path(name_or_path: str | Path) -> Path:
    """Resolve an MJCF file name under ``assets/mjcf/`` (or an explicit path)."""
    p = Path(name_or_path)
    if not p.is_absolute() and not p.exists():
        p = ASSETS / p
    if not p.is_file():
        raise ModelError(f"MJCF file not found: {p}")
    return p


def _as_slice(idx: np.ndarray) -> slice | np.ndarray:
    """A contiguous ascending index array as a slice (cheaper to index with), else itself."""
    if len(idx) and np.array_equal(idx, np.arange(idx[0], idx[0] + len(idx))):
        return slice(int(idx[0]), int(idx[0]) + len(idx))
    return idx


def cache_dir() -> Path:
    """The per-user cache of generated models (``$XDG_CACHE_HOME/obs_mujoco/mjcf``)."""
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "obs_mujoco" / "mjcf"


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def generated_mjcf(stem: str, text: str, committed: str | None = None) -> Path:
    """The file holding a generated MJCF ``text``: the committed asset ``committed`` (which the
    tests keep equal to the generator's output), or a file of the per-user cache named by the
    text's SHA-256, verified on every call (a file whose content no longer has that hash, e.g.
    edited by hand, is rewritten from the generator), so that MuJoCo and Pinocchio read the
    generator's model."""
    if committed is not None:
        return ASSETS / committed
    digest = sha256(text.encode())
    path = cache_dir() / f"{stem}_{digest[:16]}.xml"
    if not (path.is_file() and sha256(path.read_bytes()) == digest):
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.{os.getpid()}.partial")
        tmp.write_text(text)
        tmp.replace(path)
    return path


def load_model(source: str | Path, xml: str | None = None) -> mujoco.MjModel:
    """Load and validate an MJCF model from a file (or from ``xml`` text), naming the file and
    the element at fault (:mod:`obs_mujoco.plants.validation`)."""
    if xml is not None:
        check_text(xml, f"MJCF generated for {source}")
        try:
            m = mujoco.MjModel.from_xml_string(xml)
        except ValueError as exc:
            raise ModelError(f"malformed MJCF generated for {source}: {exc}") from None
        check_compiled(m, f"MJCF generated for {source}")
        return m
    path = mjcf_path(source)
    check_text(path.read_text(), f"MJCF file {path}", path.parent)
    try:
        m = mujoco.MjModel.from_xml_path(str(path))
    except ValueError as exc:
        raise ModelError(f"malformed MJCF file {path}: {exc}") from None
    check_compiled(m, f"MJCF file {path}")
    return m


def portable_path(path: Path) -> str:
    """A model file's name that holds on any machine and names no user: ``assets/...`` for a
    shipped model, ``cache/...`` for one generated into the per-user cache, relative to the
    working folder for a file below it, else as given."""
    path = Path(path).resolve()
    for root, label in ((ASSETS.parent, "assets"), (cache_dir().resolve(), "cache")):
        if path.is_relative_to(root.resolve()):
            return f"{label}/{path.relative_to(root.resolve()).as_posix()}"
    cwd = Path.cwd().resolve()
    return path.relative_to(cwd).as_posix() if path.is_relative_to(cwd) else str(path)


def model_files(source: str | Path) -> dict[str, str]:
    """The MJCF file of ``source`` (:func:`portable_path`) and the files it includes, each with
    its SHA-256."""
    path = mjcf_path(source)
    out = {portable_path(path): sha256(path.read_bytes())}
    for inc in re.findall(r'<include\s+file="([^"]+)"', path.read_text()):
        if (path.parent / inc).is_file():
            out.update(model_files(path.parent / inc))
    return out


@dataclass(frozen=True)
class ForceChannel:
    """One disturbance channel: ``qfrc:<joint>`` (generalized force), ``xfrc:<body>:<fx|fy|fz|
    tx|ty|tz>`` (body wrench, world axes) or ``qpos:<joint>`` (a velocity-level, kinematic
    disturbance of a hinge or slide: q' = v + w, applied as qpos += w(t + dt/2) dt after every
    physics step)."""

    name: str
    target: str
    unit: str


def _joint_coordinates(m: mujoco.MjModel) -> tuple[list[str], list[str], list[str], list[str]]:
    """Names and SI units of every qpos and qvel coordinate, from the joints."""
    qpos, qvel, upos, uvel = [], [], [], []
    for j in range(m.njnt):
        name = m.joint(j).name or f"joint{j}"
        jt = m.jnt_type[j]
        if jt == mujoco.mjtJoint.mjJNT_FREE:
            qpos += [f"{name}_{c}" for c in ("x", "y", "z", "qw", "qx", "qy", "qz")]
            qvel += [f"{name}_{c}" for c in ("vx", "vy", "vz", "wx", "wy", "wz")]
            upos += ["m"] * 3 + ["1"] * 4
            uvel += ["m/s"] * 3 + ["rad/s"] * 3
        elif jt == mujoco.mjtJoint.mjJNT_BALL:
            qpos += [f"{name}_{c}" for c in ("qw", "qx", "qy", "qz")]
            qvel += [f"{name}_{c}" for c in ("wx", "wy", "wz")]
            upos += ["1"] * 4
            uvel += ["rad/s"] * 3
        else:
            hinge = jt == mujoco.mjtJoint.mjJNT_HINGE
            qpos.append(name)
            qvel.append(f"{name}_dot")
            upos.append("rad" if hinge else "m")
            uvel.append("rad/s" if hinge else "m/s")
    return qpos, qvel, upos, uvel


_SENSOR_UNITS = {
    "mjSENS_FRAMEPOS": "m",
    "mjSENS_FRAMEQUAT": "1",
    "mjSENS_GYRO": "rad/s",
    "mjSENS_ACCELEROMETER": "m/s^2",
    "mjSENS_VELOCIMETER": "m/s",
    "mjSENS_FRAMELINVEL": "m/s",
    "mjSENS_FRAMEANGVEL": "rad/s",
    "mjSENS_ACTUATORFRC": "N*m",
    "mjSENS_FORCE": "N",
    "mjSENS_TORQUE": "N*m",
}


def _sensor_unit(m: mujoco.MjModel, sid: int) -> str:
    """SI unit of a sensor (joint sensors by the joint type)."""
    kind = mujoco.mjtSensor(int(m.sensor_type[sid])).name
    if kind in ("mjSENS_JOINTPOS", "mjSENS_JOINTVEL"):
        hinge = m.jnt_type[m.sensor_objid[sid]] == mujoco.mjtJoint.mjJNT_HINGE
        return ("rad" if hinge else "m") + ("/s" if kind == "mjSENS_JOINTVEL" else "")
    return _SENSOR_UNITS.get(kind, "SI")


class MujocoPlant(Plant):
    """An MJCF plant. ``u`` drives the named actuators, ``y`` reads the named sensors, ``w``
    enters ``qfrc_applied`` / ``xfrc_applied`` through named channels, and each of the
    ``perturbations`` (state-dependent plant-side models, declared by name) acts before every
    physics substep. ``Ts / physics_dt`` must be an integer."""

    def __init__(
        self,
        source: str | Path,
        *,
        xml: str | None = None,
        actuators: Sequence[str] | None = None,
        sensors: Sequence[str] | None = None,
        disturbances: Sequence[ForceChannel] = (),
        physics_dt: float | None = None,
        qpos0: Sequence[float] | np.ndarray | None = None,
        qvel0: Sequence[float] | None = None,
        perturbations: Sequence[Perturbation] = (),
    ) -> None:
        self.source = str(source)
        self.model = load_model(source, xml)
        self.model_files = {} if xml is not None else model_files(source)
        m = self.model
        if physics_dt is not None:
            if not (np.isfinite(physics_dt) and physics_dt >= MIN_TIMESTEP):
                raise ModelError(f"physics_dt must be >= {MIN_TIMESTEP:g} s, got {physics_dt}")
            m.opt.timestep = physics_dt
        # a bad state must stop the run where it happened, not be reset by MuJoCo
        m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
        mujoco.set_mju_user_warning(_on_warning)
        self.data = mujoco.MjData(m)
        # views into the data, made once (each attribute access builds a new array wrapper)
        self._qpos, self._qvel = self.data.qpos, self.data.qvel
        self._sensordata = self.data.sensordata
        act_names = (
            list(actuators) if actuators is not None else [m.actuator(i).name for i in range(m.nu)]
        )
        self._act_ids = np.array(
            [self._id(mujoco.mjtObj.mjOBJ_ACTUATOR, a, "actuator") for a in act_names], dtype=int
        )
        y_names, y_idx, y_units = self._sensor_layout(sensors)
        self._y_idx = np.array(y_idx, dtype=int)
        self._y_slice = _as_slice(self._y_idx)
        self._u_slice = _as_slice(self._act_ids)
        Wq, Wx, Wp = self._disturbance_maps(disturbances)
        self._w_qfrc = Wq if Wq.any() else None
        self._w_xfrc = Wx if Wx.any() else None
        self._w_qpos = Wp if Wp.any() else None
        qpos_names, qvel_names, qpos_units, qvel_units = _joint_coordinates(m)
        act_units = tuple(
            "N*m" if m.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT else "N"
            for a in self._act_ids
        )
        self.perturbations = tuple(perturbations)
        for p in self.perturbations:
            p.bind(m)
        self.spec = PlantSpec(
            u=SignalGroup(tuple(act_names), act_units),
            w=SignalGroup(tuple(c.name for c in disturbances), tuple(c.unit for c in disturbances)),
            y=SignalGroup(tuple(y_names), tuple(y_units)),
            state=SignalGroup(tuple(qpos_names + qvel_names), tuple(qpos_units + qvel_units)),
            truth=SignalGroup(
                tuple(n for p in self.perturbations for n in p.names),
                tuple(u for p in self.perturbations for u in p.units),
            ),
        )
        self.qpos0 = np.array(m.qpos0 if qpos0 is None else qpos0, dtype=float)
        self.qvel0 = np.zeros(m.nv) if qvel0 is None else np.array(qvel0, dtype=float)
        if self.qpos0.shape != (m.nq,) or self.qvel0.shape != (m.nv,):
            raise ModelError(f"{self.source}: qpos0 needs {m.nq} values and qvel0 {m.nv}")
        self._clear_qfrc = self._w_qfrc is None and any(p.adds_force for p in self.perturbations)
        self._forces = (
            self._w_qfrc is not None or self._w_xfrc is not None or bool(self.perturbations)
        )
        self._rk4 = m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
        #: physics substeps between the measurement and the new command (delay.compute)
        self.compute_delay = 0
        self._period = (float("nan"), 0)  # (Ts, substeps) of the last advance
        self._warn_ids = [int(getattr(mujoco.mjtWarning, w)) for w in _WARNINGS]
        self._warn_slice = slice(min(self._warn_ids), max(self._warn_ids) + 1)
        if self._warn_slice.stop - self._warn_slice.start != len(self._warn_ids):
            raise ModelError("MuJoCo's bad-state warnings are no longer contiguous")
        self.reset()

    def add_perturbation(self, p: Perturbation) -> None:
        """One more perturbation acting before every substep (a challenge's schedule); it
        reports no ground truth of its own."""
        p.bind(self.model)
        self.perturbations = (*self.perturbations, p)
        self._clear_qfrc = self._w_qfrc is None and any(q.adds_force for q in self.perturbations)
        self._forces = True

    def _sensor_layout(
        self, sensors: Sequence[str] | None
    ) -> tuple[list[str], list[int], list[str]]:
        """Names (``<sensor>_<i>`` per component of a vector sensor), sensordata addresses and
        SI units of the measured signals."""
        m = self.model
        names = (
            list(sensors) if sensors is not None else [m.sensor(i).name for i in range(m.nsensor)]
        )
        y_names: list[str] = []
        y_idx: list[int] = []
        y_units: list[str] = []
        for s in names:
            sid = self._id(mujoco.mjtObj.mjOBJ_SENSOR, s, "sensor")
            adr, dim = m.sensor_adr[sid], m.sensor_dim[sid]
            y_names += [s] if dim == 1 else [f"{s}_{i}" for i in range(dim)]
            y_idx += list(range(adr, adr + dim))
            y_units += [_sensor_unit(m, sid)] * dim
        return y_names, y_idx, y_units

    def random_parts(self) -> dict[str, Perturbation]:
        """The perturbations by ``perturbation.<class>[.<truth names>]`` (the stream a random
        one draws from)."""
        out: dict[str, Perturbation] = {}
        for p in self.perturbations:
            key = ".".join(("perturbation", type(p).__name__, *p.names))
            if key in out:
                raise ModelError(f"two perturbations named {key}: give them truth names")
            out[key] = p
        return out

    def _disturbance_maps(
        self, disturbances: Sequence[ForceChannel]
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The constant maps of w: qfrc_applied = Wq w, xfrc_applied = Wx w, and the kinematic
        qpos += Wp w dt."""
        m = self.model
        Wq = np.zeros((m.nv, len(disturbances)))
        Wx = np.zeros((m.nbody * 6, len(disturbances)))
        Wp = np.zeros((m.nq, len(disturbances)))
        for i, ch in enumerate(disturbances):
            kind, _, rest = ch.target.partition(":")
            if kind == "qfrc":
                jid = self._id(mujoco.mjtObj.mjOBJ_JOINT, rest, "joint")
                Wq[int(m.jnt_dofadr[jid]), i] = 1.0
            elif kind == "xfrc":
                body, _, comp = rest.rpartition(":")  # a body name may hold ":"
                if comp not in _XFRC:
                    raise ModelError(
                        f"disturbance '{ch.name}': component '{comp}' not in {', '.join(_XFRC)}"
                    )
                bid = self._id(mujoco.mjtObj.mjOBJ_BODY, body, "body")
                Wx[bid * 6 + _XFRC[comp], i] = 1.0
            elif kind == "qpos":
                jid = self._id(mujoco.mjtObj.mjOBJ_JOINT, rest, "joint")
                if int(m.jnt_type[jid]) not in (
                    int(mujoco.mjtJoint.mjJNT_HINGE),
                    int(mujoco.mjtJoint.mjJNT_SLIDE),
                ):
                    raise ModelError(f"disturbance '{ch.name}': qpos: needs a hinge or slide")
                Wp[int(m.jnt_qposadr[jid]), i] = 1.0
            else:
                raise ModelError(
                    f"disturbance '{ch.name}': target '{ch.target}' must start "
                    f"with qfrc:, xfrc: or qpos:"
                )
        return Wq, Wx, Wp

    # -------------------------------------------------------------------------------- names
    def _id(self, obj: mujoco.mjtObj, name: str, what: str) -> int:
        i = mujoco.mj_name2id(self.model, obj, name)
        if i < 0:
            raise ModelError(f"{self.source}: no {what} named '{name}'")
        return int(i)

    def body_id(self, name: str) -> int:
        return self._id(mujoco.mjtObj.mjOBJ_BODY, name, "body")

    def set_body_mass(self, name: str, mass: float) -> None:
        """Set a body's mass (payload changes), keeping its inertia per unit mass."""
        if not (np.isfinite(mass) and mass > 0):
            raise ModelError(f"{self.source}: mass of body '{name}' must be > 0, got {mass}")
        b = self.body_id(name)
        old = self.model.body_mass[b]
        if old > 0:
            self.model.body_inertia[b] *= mass / old
        self.model.body_mass[b] = mass
        mujoco.mj_setConst(self.model, self.data)

    def _joint_dofs(self, name: str) -> slice:
        j = self._id(mujoco.mjtObj.mjOBJ_JOINT, name, "joint")
        adr = int(self.model.jnt_dofadr[j])
        n = {int(mujoco.mjtJoint.mjJNT_FREE): 6, int(mujoco.mjtJoint.mjJNT_BALL): 3}.get(
            int(self.model.jnt_type[j]), 1
        )
        return slice(adr, adr + n)

    def _set_dof(self, field: str, what: str, name: str, value: float) -> None:
        if not (np.isfinite(value) and value >= 0):
            raise ModelError(f"{self.source}: {what} of joint '{name}' must be >= 0, got {value}")
        getattr(self.model, field)[self._joint_dofs(name)] = value

    def set_joint_damping(self, name: str, damping: float) -> None:
        """Viscous damping of a joint's dofs (N*m*s/rad or N*s/m)."""
        self._set_dof("dof_damping", "damping", name, damping)

    def set_joint_frictionloss(self, name: str, frictionloss: float) -> None:
        """Dry (Coulomb-like, constraint-based) friction of a joint's dofs."""
        self._set_dof("dof_frictionloss", "frictionloss", name, frictionloss)

    def body_mass(self, name: str) -> float:
        return float(self.model.body_mass[self.body_id(name)])

    # ------------------------------------------------------------------------------- plant
    def reset(self) -> np.ndarray:
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        d.qpos[:] = self.qpos0
        d.qvel[:] = self.qvel0
        mujoco.mj_forward(m, d)
        self._warn_view = d.warning.number[self._warn_slice]  # a view into d, read each step
        self._warn_counts = [int(d.warning.number[w]) for w in self._warn_ids]
        self._warn_bytes = self._warn_view.tobytes()
        return self.measure()

    def advance(self, u: np.ndarray, w: Disturbance, Ts: float) -> None:
        """Hold ``u`` over ``Ts`` in ``Ts / physics_dt`` MuJoCo steps.

        Sensors are read at the state reached, not one physics step behind it: with Euler and
        implicit integrators the steps are split (``mj_step2`` then ``mj_step1``), so that each
        step's position and velocity stage is computed once; RK4 steps whole and then refreshes
        the sensors with ``mj_step1``. Acceleration-stage sensors (accelerometer, force, torque)
        keep the values of the last physics step's acceleration stage."""
        u = self.check_input(u)
        m, d = self.model, self.data
        if Ts != self._period[0]:
            self._period = (Ts, check_period(Ts, m.opt.timestep, "physics_dt"))
        n = self._period[1]
        # with no perturbation and no disturbance, qfrc/xfrc_applied stay the zeros of reset
        forces = self._forces and (bool(self.perturbations) or not isinstance(w, Zero))
        late = self.compute_delay
        if late:  # the previous command (zero after reset) acts until the new one is computed
            if late >= n:
                raise ModelError(
                    f"delay.compute={late} substeps leaves no substep of the {n} of a control "
                    f"period for the new command"
                )
            self._substeps(late, w, forces)
        d.ctrl[self._u_slice] = u
        self._substeps(n - late, w, forces)
        if self._rk4:
            mujoco.mj_step1(m, d)
        if self._warn_view.tobytes() != self._warn_bytes:
            self._raise_warning()

    def _substeps(self, n: int, w: Disturbance, forces: bool) -> None:
        """``n`` physics steps with the current ``ctrl`` (RK4 whole, or ``mj_step2`` then
        ``mj_step1``: see :meth:`advance`)."""
        m, d = self.model, self.data
        kinematic, dt, qpos = self._w_qpos, m.opt.timestep, self._qpos
        if self._rk4:
            for _ in range(n):
                if forces:
                    self._apply_forces(w, d.time)
                mujoco.mj_step(m, d)
                if kinematic is not None:
                    qpos += kinematic @ w(d.time - 0.5 * dt) * dt
        else:  # d holds the position/velocity stage of the current state (mj_step1)
            for _ in range(n):
                if forces:
                    self._apply_forces(w, d.time)
                mujoco.mj_step2(m, d)
                if kinematic is not None:
                    qpos += kinematic @ w(d.time - 0.5 * dt) * dt
                mujoco.mj_step1(m, d)

    def _apply_forces(self, w: Disturbance, t: float) -> None:
        """``qfrc_applied`` = map of w(t) + the perturbations' forces; ``xfrc_applied`` = map
        of w(t)."""
        d = self.data
        if self._w_qfrc is not None or self._w_xfrc is not None:
            wt = w(t)
            if self._w_qfrc is not None:
                d.qfrc_applied[:] = self._w_qfrc @ wt
            if self._w_xfrc is not None:
                d.xfrc_applied[:] = (self._w_xfrc @ wt).reshape(-1, 6)
        if self._clear_qfrc:
            d.qfrc_applied[:] = 0.0
        for p in self.perturbations:
            p.apply(self.model, d, t)

    def truth(
        self, t: np.ndarray, X: np.ndarray, U: np.ndarray, W: np.ndarray
    ) -> dict[str, np.ndarray]:
        nq = self.model.nq
        out: dict[str, np.ndarray] = {}
        for p in self.perturbations:
            out.update(p.truth(t, X[:, :nq], X[:, nq:]))
        return out

    def _raise_warning(self) -> None:
        numbers = self.data.warning.number
        for k, w in enumerate(self._warn_ids):
            if numbers[w] != self._warn_counts[k]:
                said = f": {WARNING_LOG[-1].strip()}" if WARNING_LOG else ""
                raise SimulationDiverged(
                    self.data.time,
                    self.state,
                    list(self.spec.state.names),
                    f"MuJoCo warning {_WARNINGS[k]} in {self.source}{said}",
                )

    def measure(self) -> np.ndarray:
        return self._sensordata[self._y_slice].copy()

    @property
    def state(self) -> np.ndarray:
        return np.concatenate((self._qpos, self._qvel))

    def write_state(self, out: np.ndarray) -> None:
        """qpos then qvel into ``out``, in one call."""
        mujoco.mj_getState(self.model, self.data, out, _QPOS_QVEL)

    @property
    def time(self) -> float:
        return float(self.data.time)
