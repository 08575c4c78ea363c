"""Chapter 6: two-link flexible manipulator (Quanser 2-DOF serial flexible link, Table 6.3) as a
**lumped-link model** (a reconstruction: the book gives no mode-shape data, README#g1). Each link is
N rigid segments joined by passive spring-damper hinges; hub joints theta_i carry the reflected
motor inertia Jeq_i (armature) and damping Beq_i; a welded payload sits at the tip of link 2.
Horizontal plane, no gravity. Coordinates in chain order (MuJoCo qpos = Pinocchio q):
N = 2: [theta1, alpha11, alpha12, theta2, alpha21, alpha22]; N = 1: [theta1, alpha11, theta2, alpha21].
"""

from __future__ import annotations

from dataclasses import dataclass
from math import exp, pi
from pathlib import Path

import numpy as np

from ...errors import ModelError
from ...nominal import NominalModel
from ...plants.composition import mjcf, planar_model, to_text
from ...plants.mujoco_plant import generated_mjcf


@dataclass(frozen=True)
class ArmParams:
    """Table 6.3 plus this project's assumptions (hub bodies, payload inertia, structural damping:
    README#g2, #g10)."""

    m1: float = 0.15268
    m2: float = 0.0535
    L1: float = 0.201
    L2: float = 0.201
    Jarm1: float = 0.002035
    Jarm2: float = 0.0007204
    Jeq1: float = 0.17043
    Jeq2: float = 0.0064387
    Beq1: float = 4.0
    Beq2: float = 1.5
    Ks1: float = 22.0
    Ks2: float = 2.5
    payload: float = 0.145
    N: int = 2
    hub_mass: float = 1e-3
    hub_inertia: float = 1e-7
    payload_inertia: float = 1e-6
    beta: float = 1e-3  # structural damping c = beta k (assumption, README#g10)

    def __post_init__(self) -> None:
        if self.N < 1:
            raise ModelError(f"segments per link N must be >= 1, got {self.N}")
        if not self.payload >= 0:
            raise ModelError(f"payload mass must be >= 0, got {self.payload}")

    @property
    def n(self) -> int:
        return 2 + 2 * self.N

    @property
    def rigid(self) -> np.ndarray:
        """Indices of theta1, theta2 in q."""
        return np.array([0, 1 + self.N])

    @property
    def flexible(self) -> np.ndarray:
        return np.array([i for i in range(self.n) if i not in (0, 1 + self.N)])

    def joint_names(self) -> list[str]:
        return (
            ["theta1"]
            + [f"alpha1{j}" for j in range(1, self.N + 1)]
            + ["theta2"]
            + [f"alpha2{j}" for j in range(1, self.N + 1)]
        )

    def springs(self, Ks: float) -> np.ndarray:
        """k_ij = Ks (1 - x_j)^2 / ((1 - x_j)^3 - (1 - x_{j+1})^3), x_j = (j-1)/N: keeps the
        static tip compliance L^2/Ks of Quanser's one-spring model."""
        x = np.arange(self.N + 1) / self.N
        return Ks * (1 - x[:-1]) ** 2 / ((1 - x[:-1]) ** 3 - (1 - x[1:]) ** 3)

    def segment_inertia(self, m: float, L: float, Jarm: float) -> float:
        """Planar inertia of one segment about its COM so that the straight link has Jarm."""
        a, N = L / self.N, self.N
        centres = (np.arange(1, N + 1) - 0.5) * a
        return (Jarm - (m / N) * float(np.sum(centres**2))) / N

    @property
    def K_f(self) -> np.ndarray:
        """Spring stiffnesses of the flexible coordinates (alpha11.., alpha21..)."""
        return np.concatenate([self.springs(self.Ks1), self.springs(self.Ks2)])

    @property
    def D_r(self) -> np.ndarray:
        return np.array([self.Beq1, self.Beq2])

    @property
    def D_f(self) -> np.ndarray:
        return self.beta * self.K_f


def _hub(
    parent: mjcf.Element,
    name: str,
    pos: float,
    joint: str,
    armature: float,
    damping: float,
    p: ArmParams,
) -> mjcf.Element:
    """A motor hub: a hinge (armature J_eq, viscous damping B_eq) and a small cylinder."""
    hub = parent.add("body", name=name, pos=[pos, 0, 0])
    hub.add("joint", name=joint, armature=armature, damping=damping)
    hub.add("inertial", pos=[0, 0, 0], mass=p.hub_mass, diaginertia=[p.hub_inertia] * 3)
    hub.add("geom", name=name, type="cylinder", size=[0.02, 0.01], rgba=[0.3, 0.3, 0.3, 1])
    return hub


def _segments(
    parent: mjcf.Element, link: int, m: float, L: float, Jarm: float, k: np.ndarray, p: ArmParams
) -> mjcf.Element:
    """A flexible link as N rigid segments chained by spring hinges alpha<link><j> (stiffness
    k_j, damping beta k_j); returns the last segment."""
    a = L / p.N
    inertia = p.segment_inertia(m, L, Jarm)
    body = parent
    for j in range(1, p.N + 1):
        body = body.add("body", name=f"link{link}_seg{j}", pos=[0.0 if j == 1 else a, 0, 0])
        body.add(
            "joint",
            name=f"alpha{link}{j}",
            stiffness=k[j - 1],
            damping=p.beta * k[j - 1],
            springref=0,
        )
        body.add(
            "inertial",
            pos=[a / 2, 0, 0],
            mass=m / p.N,
            diaginertia=[0.01 * inertia, inertia, inertia],
        )
        body.add(
            "geom",
            name=f"link{link}_seg{j}",
            type="capsule",
            fromto=[0, 0, 0, a, 0, 0],
            size=[0.006],
            mass=0,
            rgba=[0.75, 0.75, 0.8, 1],
        )
    return body


def mjcf_model(p: ArmParams) -> mjcf.RootElement:
    """The lumped arm composed of parts: hub 1 -> link-1 segments -> hub 2 (at the tip of
    link 1) -> link-2 segments -> the payload, added by name to the last segment of link 2."""
    root = planar_model(f"tlfm_lumped_N{p.N}", 1e-4, [0, 0, 0], "RK4")
    a1, a2 = p.L1 / p.N, p.L2 / p.N
    hub1 = _hub(root.worldbody, "hub1", 0.0, "theta1", p.Jeq1, p.Beq1, p)
    end1 = _segments(hub1, 1, p.m1, p.L1, p.Jarm1, p.springs(p.Ks1), p)
    end1.add("site", name="tip1", pos=[a1, 0, 0])
    hub2 = _hub(end1, "hub2", a1, "theta2", p.Jeq2, p.Beq2, p)
    _segments(hub2, 2, p.m2, p.L2, p.Jarm2, p.springs(p.Ks2), p)
    payload = root.find("body", f"link2_seg{p.N}").add("body", name="payload", pos=[a2, 0, 0])
    payload.add(
        "inertial", pos=[0, 0, 0], mass=max(p.payload, 1e-9), diaginertia=[p.payload_inertia] * 3
    )
    payload.add(
        "geom", name="payload", type="sphere", size=[0.015], mass=0, rgba=[0.8, 0.3, 0.2, 1]
    )
    payload.add("site", name="tip2")
    root.actuator.add("motor", name="tau1", joint="theta1", gear=[1])
    root.actuator.add("motor", name="tau2", joint="theta2", gear=[1])
    joints = p.joint_names()
    for j in joints:
        root.sensor.add("jointpos", name=j, joint=j)
    for j in joints:
        root.sensor.add("jointvel", name=f"{j}_dot", joint=j)
    root.sensor.add("framepos", name="tip1_pos", objtype="site", objname="tip1")
    root.sensor.add("framepos", name="tip2_pos", objtype="site", objname="tip2")
    return root


def mjcf_text(p: ArmParams) -> str:
    """The MJCF text of :func:`mjcf_model`."""
    return to_text(
        mjcf_model(p),
        f"Chapter 6: two-link flexible arm, lumped links (N = {p.N} "
        f"segments per link, payload {p.payload:g} kg). Generated by "
        f"obs_mujoco.chapters.ch06_flexible_arm.model.mjcf_model.",
    )


COMMITTED = {
    (2, 0.145): "tlfm_lumped_N2_payload0145.xml",
    (2, 0.3): "tlfm_lumped_N2_payload03.xml",
    (1, 0.145): "tlfm_lumped_N1_payload0145.xml",
    (1, 0.3): "tlfm_lumped_N1_payload03.xml",
}


def mjcf_file(p: ArmParams) -> Path:
    """The committed asset for the four committed instances, else a cached generated file."""
    default = ArmParams(N=p.N, payload=p.payload)
    key = (p.N, p.payload) if p == default else None
    return generated_mjcf(
        f"tlfm_lumped_N{p.N}", mjcf_text(p), COMMITTED.get(key) if key is not None else None
    )


# ------------------------------------------------------------------------------- closed form
def closed_form_N1(p: ArmParams, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """M(q), h(q, ω) of the N = 1 model, with the MJCF's small assumed bodies
    included: hub 2 (1 g, 1e-7 kg m^2) at the end of link 1, hub 1 (1e-7) and the payload's own
    inertia (1e-6), so that it matches Pinocchio to rounding."""
    A = p.Jarm1 + (p.m2 + p.payload + p.hub_mass) * p.L1**2 + p.hub_inertia
    Bc = (p.m2 * p.L2 / 2 + p.payload * p.L2) * p.L1
    C = p.Jarm2 + p.payload * p.L2**2 + p.payload_inertia
    beta = q[2] + q[3]
    u, w = v[0] + v[1], v[2] + v[3]
    Sm = np.array([[1.0, 1, 0, 0], [0, 0, 1, 1]])
    cb, sb = np.cos(beta), np.sin(beta)
    M = Sm.T @ np.array([[A + C + 2 * Bc * cb, C + Bc * cb], [C + Bc * cb, C]]) @ Sm
    M += np.diag([p.Jeq1 + p.hub_inertia, 0, p.Jeq2, 0])
    h = Sm.T @ np.array([-Bc * sb * (2 * u * w + w**2), Bc * sb * u**2])
    return M, h


def tip_deflection(p: ArmParams, alphas: np.ndarray, L: float) -> tuple[np.ndarray, np.ndarray]:
    """psi = atan2(y, x) of the link tip in its hub frame (rad) and the lateral offset y (m),
    from the link's hinge angles (last axis; any leading axes, e.g. time)."""
    a = L / p.N
    ang = np.cumsum(alphas, axis=-1)
    x, y = np.sum(a * np.cos(ang), axis=-1), np.sum(a * np.sin(ang), axis=-1)
    return np.arctan2(y, x), y


def reference(t: float) -> np.ndarray:
    """(6.63), reading B (README#g21): theta_d1 = pi/4 - 7/6 e^{-1.5t} + 7/19 e^{-2t},
    theta_d2 = pi/6 - 7/5 e^{-1.5t} + 7/11 e^{-2t}; rows value, first, second derivative."""
    e15, e2 = exp(-1.5 * t), exp(-2 * t)
    a1, a2, b1, b2 = 7 / 6, 7 / 5, 7 / 19, 7 / 11
    return np.array(
        [
            [pi / 4 - a1 * e15 + b1 * e2, pi / 6 - a2 * e15 + b2 * e2],
            [1.5 * a1 * e15 - 2 * b1 * e2, 1.5 * a2 * e15 - 2 * b2 * e2],
            [-2.25 * a1 * e15 + 4 * b1 * e2, -2.25 * a2 * e15 + 4 * b2 * e2],
        ]
    )


class LumpedArmDynamics:
    """(L1)-(L2): q' = omega + S d (kinematic d) and M(q) omega' + h + D omega + K q = S (tau
    [+ d, torque variant]), the accelerations by Pinocchio's ABA on the same MJCF."""

    def __init__(self, p: ArmParams, nominal: NominalModel, kinematic: bool) -> None:
        self.p, self.nom, self.kinematic = p, nominal, kinematic
        n = p.n
        self.D = np.zeros(n)
        self.K = np.zeros(n)
        self.D[p.rigid], self.D[p.flexible] = p.D_r, p.D_f
        self.K[p.flexible] = p.K_f
        self.i1, self.i2 = (int(i) for i in p.rigid)  # S of (L1)-(L2): theta1, theta2
        self.n = n

    def rhs(self, t: float, x: np.ndarray, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        n, i1, i2 = self.n, self.i1, self.i2
        q, v = x[:n], x[n:]
        force = -self.D * v - self.K * q
        f = u if self.kinematic else u + w
        force[i1] += f[0]
        force[i2] += f[1]
        out = np.empty(2 * n)
        out[n:] = self.nom.forward_dynamics(q, v, force)
        out[:n] = v
        if self.kinematic:
            out[i1] += w[0]
            out[i2] += w[1]
        return out
