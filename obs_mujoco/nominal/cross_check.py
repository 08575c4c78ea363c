"""Cross-check of a Pinocchio nominal model against MuJoCo at random states."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
import pinocchio as pin

from ..errors import ModelError
from .pinocchio_model import NominalModel


@dataclass(frozen=True)
class CrossCheck:
    """Largest absolute differences over the sampled states."""

    max_M: float  # |crba - mj_fullM|
    max_bias: float  # |nonLinearEffects - qfrc_bias|
    max_gravity: float  # |computeGeneralizedGravity - qfrc_bias(v = 0)|
    samples: int


def dof_permutation(mj: mujoco.MjModel, nominal: NominalModel) -> np.ndarray:
    """Index ``p`` such that MuJoCo dof ``p[i]`` is Pinocchio dof ``i`` (1-DOF joints only)."""
    perm = []
    for name in nominal.dof_names():
        j = mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_JOINT, name)
        if j < 0:
            raise ModelError(f"{nominal.source}: Pinocchio joint '{name}' not in the MuJoCo model")
        if int(mj.jnt_type[j]) not in (
            int(mujoco.mjtJoint.mjJNT_HINGE),
            int(mujoco.mjtJoint.mjJNT_SLIDE),
        ):
            raise ModelError(
                f"{nominal.source}: cross_check supports hinge and slide joints, "
                f"joint '{name}' is not one"
            )
        perm.append(int(mj.jnt_dofadr[j]))
    if len(perm) != mj.nv:
        raise ModelError(f"{nominal.source}: Pinocchio has {len(perm)} dofs, MuJoCo {mj.nv}")
    return np.array(perm)


def cross_check(
    mj: mujoco.MjModel,
    nominal: NominalModel,
    samples: int = 200,
    seed: int = 0,
    q_range: float = np.pi,
    v_range: float = 2.0,
) -> CrossCheck:
    """Compare M, bias and gravity at ``samples`` uniform states (|q| <= q_range, |v| <= v_range)."""
    p = dof_permutation(mj, nominal)
    rng = np.random.default_rng(seed)
    d = mujoco.MjData(mj)
    Mmj = np.zeros((mj.nv, mj.nv))
    worst = np.zeros(3)
    for _ in range(samples):
        q = rng.uniform(-q_range, q_range, mj.nv)
        v = rng.uniform(-v_range, v_range, mj.nv)
        d.qpos[p] = q
        d.qvel[p] = v
        mujoco.mj_forward(mj, d)
        mujoco.mj_fullM(mj, d, Mmj)
        bias = d.qfrc_bias[p].copy()
        d.qvel[:] = 0.0
        mujoco.mj_forward(mj, d)
        grav = d.qfrc_bias[p].copy()
        worst = np.maximum(
            worst,
            [
                np.max(np.abs(nominal.M(q) - Mmj[np.ix_(p, p)])),
                np.max(np.abs(nominal.bias(q, v) - bias)),
                np.max(np.abs(nominal.gravity(q) - grav)),
            ],
        )
    mass, bias, gravity = map(float, worst)
    return CrossCheck(mass, bias, gravity, samples=samples)


def _joint_maps(
    mj: mujoco.MjModel, nominal: NominalModel, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A random configuration as MuJoCo qpos and Pinocchio q, and the matrix T with
    v_pinocchio = T qvel_mujoco, for hinge, slide, ball and free joints (MuJoCo quaternions are
    w-first, Pinocchio's w-last; a free joint's linear velocity is in world axes in MuJoCo and in
    body axes in Pinocchio)."""
    pm = nominal.model
    qpos, q = mj.qpos0.copy(), np.zeros(pm.nq)
    T = np.zeros((pm.nv, mj.nv))
    for j in range(1, pm.njoints):
        name, jm = pm.names[j], pm.joints[j]
        k = mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_JOINT, name)
        if k < 0:
            raise ModelError(f"{nominal.source}: Pinocchio joint '{name}' not in the MuJoCo model")
        a, d, iq, iv = int(mj.jnt_qposadr[k]), int(mj.jnt_dofadr[k]), jm.idx_q, jm.idx_v
        kind = int(mj.jnt_type[k])
        if kind in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)):
            qpos[a] = q[iq] = rng.uniform(-1.0, 1.0)
            T[iv, d] = 1.0
            continue
        quat = rng.standard_normal(4)
        quat /= np.linalg.norm(quat)
        free = kind == int(mujoco.mjtJoint.mjJNT_FREE)
        off = 3 if free else 0
        if free:
            qpos[a : a + 3] = q[iq : iq + 3] = rng.uniform(-1.0, 1.0, 3)
            R = pin.Quaternion(*quat).toRotationMatrix()  # (w, x, y, z)
            T[iv : iv + 3, d : d + 3] = R.T
        qpos[a + off : a + off + 4] = quat
        q[iq + off : iq + off + 4] = np.r_[quat[1:], quat[0]]
        T[iv + off : iv + off + 3, d + off : d + off + 3] = np.eye(3)
    return qpos, q, T


def consistency(
    mj: mujoco.MjModel, nominal: NominalModel, states: int = 3, tol: float = 1e-8
) -> float:
    """Pinocchio's model against MuJoCo's: the moving mass, and M(q) at a few random
    configurations for every joint type (M_mujoco = Tᵀ M_pinocchio T); raises
    :class:`ModelError` naming the file when they differ."""
    pm = nominal.model
    moving = np.asarray(mj.body_weldid) != 0  # bodies not welded to the world
    mass_mj = float(np.sum(np.asarray(mj.body_mass)[moving]))
    mass_pin = float(sum(pm.inertias[j].mass for j in range(1, pm.njoints)))
    if abs(mass_mj - mass_pin) > tol * max(1.0, mass_mj):
        raise ModelError(
            f"{nominal.source}: Pinocchio's moving mass {mass_pin:.6g} kg differs "
            f"from MuJoCo's {mass_mj:.6g} kg"
        )
    if pm.nv != mj.nv:
        raise ModelError(f"{nominal.source}: Pinocchio has {pm.nv} dofs, MuJoCo {mj.nv}")
    rng, d = np.random.default_rng(0), mujoco.MjData(mj)
    M, worst = np.zeros((mj.nv, mj.nv)), 0.0
    for _ in range(states):
        qpos, q, T = _joint_maps(mj, nominal, rng)
        d.qpos[:] = qpos
        mujoco.mj_forward(mj, d)
        mujoco.mj_fullM(mj, d, M)
        worst = max(worst, float(np.max(np.abs(T.T @ nominal.M(q) @ T - M))))
    if worst > tol * max(1.0, float(np.abs(M).max())):
        raise ModelError(
            f"{nominal.source}: Pinocchio's mass matrix differs from MuJoCo's by "
            f"{worst:.3g} (joint frames or a model the parsers read "
            f"differently)"
        )
    return worst
