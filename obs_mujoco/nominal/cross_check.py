"""Cross-check of a Pinocchio nominal model against MuJoCo at random states."""
from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from ..errors import ModelError
from .pinocchio_model import NominalModel


@dataclass(frozen=True)
class CrossCheck:
    """Largest absolute differences over the sampled states."""

    max_M: float       # |crba - mj_fullM|
    max_bias: float    # |nonLinearEffects - qfrc_bias|
    max_gravity: float  # |computeGeneralizedGravity - qfrc_bias(v = 0)|
    samples: int


def dof_permutation(mj: mujoco.MjModel, nominal: NominalModel) -> np.ndarray:
    """Index ``p`` such that MuJoCo dof ``p[i]`` is Pinocchio dof ``i`` (1-DOF joints only)."""
    perm = []
    for name in nominal.dof_names():
        j = mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_JOINT, name)
        if j < 0:
            raise ModelError(f"{nominal.source}: Pinocchio joint '{name}' not in the MuJoCo model")
        if int(mj.jnt_type[j]) not in (int(mujoco.mjtJoint.mjJNT_HINGE),
                                       int(mujoco.mjtJoint.mjJNT_SLIDE)):
            raise ModelError(f"{nominal.source}: cross_check supports hinge and slide joints, "
                             f"joint '{name}' is not one")
        perm.append(int(mj.jnt_dofadr[j]))
    if len(perm) != mj.nv:
        raise ModelError(f"{nominal.source}: Pinocchio has {len(perm)} dofs, MuJoCo {mj.nv}")
    return np.array(perm)


def cross_check(mj: mujoco.MjModel, nominal: NominalModel, samples: int = 200, seed: int = 0,
                q_range: float = np.pi, v_range: float = 2.0) -> CrossCheck:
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
        worst = np.maximum(worst, [
            np.max(np.abs(nominal.M(q) - Mmj[np.ix_(p, p)])),
            np.max(np.abs(nominal.bias(q, v) - bias)),
            np.max(np.abs(nominal.gravity(q) - grav)),
        ])
    return CrossCheck(*map(float, worst), samples=samples)
