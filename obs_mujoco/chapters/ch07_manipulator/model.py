"""Chapter 7: the planar 3R arm with geared motors in a vertical plane (book Section 4).

Formula models of B(q), C(q, q̇), g(q):
* ``consistent`` - the physically consistent model (README#g6-g8): (7.17)-(7.22) with c1 -> c2 and
  l3^3 -> l3^2, C from the Christoffel symbols, (7.32)-(7.34) with I1, I2 read as l1, l2;
  ``rotor_cross=False`` drops the kr*Im rotor/link couplings (what MuJoCo's armature gives);
* ``printed`` - (7.17)-(7.34) coded literally, typos included, with l1, l2 in (7.32);
* ``printed_literal_I`` - as ``printed`` but (7.32) with the glyphs I1 = Il1, I2 = Il2.

Perturbations: τ1(t), ΔB(q), Δn(q, q̇) and friction fd q̇ + fs sgn(q̇) (Section 4). The MJCF
generator writes ``ch07_planar3r.xml`` for any gear ratio.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import cos, pi, sin
from pathlib import Path

import mujoco
import numpy as np

from ...errors import ModelError
from ...plants import Perturbation
from ...plants.composition import mjcf, planar_model, to_text
from ...plants.mujoco_plant import generated_mjcf
from ...robot import FormulaDynamics

MODELS = ("consistent", "printed", "printed_literal_I")


@dataclass(frozen=True)
class Arm3Params:
    """Section 4's parameters (kr is *assumed*: 100 by default, 1 the alternative, README#g9)."""

    a1: float = 1.0
    a2: float = 1.0
    a3: float = 0.8  # drawing only (never defined in the book)
    l1: float = 0.6
    l2: float = 0.5
    l3: float = 0.4
    ml1: float = 12.0
    ml2: float = 10.0
    ml3: float = 8.0
    Il1: float = 1.0
    Il2: float = 1.0
    Il3: float = 1.0
    mm1: float = 1.3
    mm2: float = 1.1
    mm3: float = 0.9
    Im1: float = 0.01
    Im2: float = 0.01
    Im3: float = 0.01
    kr: float = 100.0
    fd: float = 5.0
    fs: float = 6.0
    g: float = 9.81

    def __post_init__(self) -> None:
        for name in ("kr", "ml1", "ml2", "ml3", "Il1", "Il2", "Il3", "a1", "a2"):
            if not getattr(self, name) > 0:
                raise ModelError(
                    f"chapter 7 parameter {name} must be > 0, got {getattr(self, name)}"
                )


class Arm3Formula(FormulaDynamics):
    """B(q), C(q, q̇), g(q) of one formula model; ``bias(q, v) = C(q, v) v + g(q)`` is n(q, q̇)."""

    nv = 3

    def __init__(self, p: Arm3Params, model: str = "consistent", rotor_cross: bool = True) -> None:
        if model not in MODELS:
            raise ModelError(f"chapter 7 model '{model}' unknown; valid: {', '.join(MODELS)}")
        if model != "consistent" and not rotor_cross:
            raise ModelError("rotor_cross=False exists for the consistent model only")
        self.p, self.model, self.rotor_cross = p, model, rotor_cross
        kr, I = p.kr, (p.Im1, p.Im2, p.Im3)
        self.A = p.a1 * (p.ml2 * p.l2 + (p.mm3 + p.ml3) * p.a2)
        self.D = p.ml3 * p.a1 * p.l3
        self.E = p.ml3 * p.a2 * p.l3
        x = 1.0 if rotor_cross else 0.0
        # constant parts of the consistent B (README#g6-g8)
        self._b11 = (
            p.Il1
            + p.ml1 * p.l1**2
            + kr**2 * I[0]
            + p.Il2
            + p.mm2 * p.a1**2
            + I[1]
            + p.ml2 * (p.a1**2 + p.l2**2)
            + p.Il3
            + I[2]
            + p.mm3 * (p.a1**2 + p.a2**2)
            + p.ml3 * (p.a1**2 + p.a2**2 + p.l3**2)
        )
        common22 = (
            p.Il2 + p.Il3 + I[2] + p.mm3 * p.a2**2 + p.ml2 * p.l2**2 + p.ml3 * (p.a2**2 + p.l3**2)
        )
        self._b12 = common22 + x * kr * I[1]
        self._b22 = common22 + kr**2 * I[1]
        self._b13 = p.Il3 + x * kr * I[2] + p.ml3 * p.l3**2
        self._b33 = p.Il3 + kr**2 * I[2] + p.ml3 * p.l3**2
        gI1 = p.Il1 if model == "printed_literal_I" else p.l1
        gI2 = p.Il2 if model == "printed_literal_I" else p.l2
        self._g1 = (p.ml1 * gI1 + (p.ml2 + p.mm2 + p.ml3 + p.mm3) * p.a1) * p.g
        self._g12 = (p.ml2 * gI2 + (p.ml3 + p.mm3) * p.a2) * p.g
        self._g2 = (p.ml2 * p.l2 + (p.ml3 + p.mm3) * p.a2) * p.g
        self._g3 = p.ml3 * p.l3 * p.g

    # ------------------------------------------------------------------------------- inertia
    def M(self, q: np.ndarray) -> np.ndarray:
        """B(q): corrected (README#g6) for ``consistent``, (7.17)-(7.22) literally for the printed models."""
        q1, q2, q3 = float(q[0]), float(q[1]), float(q[2])
        c2, c3, c23 = cos(q2), cos(q3), cos(q2 + q3)
        A, D, E = self.A, self.D, self.E
        if self.model == "consistent":
            b11 = self._b11 + 2 * A * c2 + 2 * D * c23 + 2 * E * c3
            b12 = self._b12 + A * c2 + D * c23 + 2 * E * c3
        else:
            p = self.p
            c1 = cos(q1)
            b11 = (
                p.Il1
                + p.ml1 * p.l1**2
                + p.kr**2 * p.Im1
                + p.Il2
                + p.mm2 * p.a1**2
                + p.Im2
                + p.ml2 * (p.a1**2 + p.l2**2 + 2 * p.a1 * p.l2 * c2)
                + p.Il3
                + p.Im3
                + p.mm3 * (p.a1**2 + p.a2**2 + 2 * p.a1 * p.a2 * c1)  # (7.17) c1
                + p.ml3
                * (
                    p.a1**2
                    + p.a2**2
                    + p.l3**3
                    + 2 * p.a1 * p.a2 * c2  # l3^3
                    + 2 * p.a1 * p.l3 * c23
                    + 2 * p.a2 * p.l3 * c3
                )
            )
            b12 = (
                p.Il2
                + p.Il3
                + p.kr * p.Im2
                + p.Im3
                + p.mm3 * (p.a2**2 + p.a1 * p.a2 * c2)
                + p.ml2 * (p.l2**2 + p.a1 * p.l2 * c2)
                + p.ml3
                * (p.a2**2 + p.l3**2 + p.a1 * p.a2 * c2 + p.a1 * p.l3 * c23 + 2 * p.a2 * p.l3 * c3)
            )  # (7.20)
        b22 = self._b22 + 2 * E * c3
        b13 = self._b13 + D * c23 + E * c3
        b23 = self._b13 + E * c3
        return np.array([[b11, b12, b13], [b12, b22, b23], [b13, b23, self._b33]])

    # ------------------------------------------------------------------------------ coriolis
    def C(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """H(q, q̇) = [h_ij]: Christoffel form (consistent) or (7.23)-(7.31) as printed."""
        q1, q2, q3 = float(q[0]), float(q[1]), float(q[2])
        d1, d2, d3 = float(v[0]), float(v[1]), float(v[2])
        s2, s3, s23 = sin(q2), sin(q3), sin(q2 + q3)
        if self.model == "consistent":
            P = self.A * s2 + self.D * s23
            Q = self.D * s23 + self.E * s3
            R = self.E * s3
            return np.array(
                [
                    [-P * d2 - Q * d3, -P * (d1 + d2) - Q * d3, -Q * (d1 + d2 + d3)],
                    [P * d1 - R * d3, -R * d3, -R * (d1 + d2 + d3)],
                    [Q * d1 + R * d2, R * (d1 + d2), 0.0],
                ]
            )
        p = self.p
        a1, a2, l2, l3, ml2, ml3, mm3 = p.a1, p.a2, p.l2, p.l3, p.ml2, p.ml3, p.mm3
        s1 = sin(q1)
        E3 = ml3 * a2 * l3 * s3
        h11 = (
            -mm3 * a1 * a2 * s1 * d1  # (7.23)
            - (ml2 + a1 * l2 * s2 + ml3 * a1 * a2 * s2 + ml3 * a1 * l3 * s23) * d2
            - (ml3 * a1 * l3 * s23 + E3) * d3
        )
        h22 = -E3 * d3  # (7.24)
        h33 = -(ml3 * a1 * a2 * s2) * d2 - E3 * d3  # (7.25)
        h12 = (
            -(ml2 * a1 * l2 * s2 + ml3 * a1 * a2 * s2 + ml3 * a1 * l3 * s23) * d1  # (7.26)
            - (ml3 * a1 * a2 * s2 + ml3 * a1 * l3 * s23 + mm3 * a1 * a2 * s2 + ml2 * a1 * l2 * s2)
            * d2
            - (ml3 * a1 * l3 * s23 + ml3 * a1 * l3 * s23) * d3
        )
        h13 = (
            -(ml3 * a1 * l3 * s23 + E3) * d1
            - (ml3 * a1 * s23 + E3) * d2  # (7.27)
            - (ml3 * a2 * l3 * s2 + ml3 * a1 * l3 * s23) * d3
        )
        h21 = (ml2 * a1 * l2 * s2 + ml3 * a1 * a2 * s2 + ml3 * a1 * l3 * s23) * d1 - (
            ml3 * a2 * l3
        ) * d3  # (7.28)
        h23 = -E3 * (d1 + d2 + d3)  # (7.29)
        h31 = -(ml3 * a1 * l3 * s23 + E3) * d1 + E3 * d2  # (7.30)
        h32 = -E3 * d1 + E3 * d2 - E3 * d3  # (7.31)
        return np.array([[h11, h12, h13], [h21, h22, h23], [h31, h32, h33]])

    # ------------------------------------------------------------------------------- gravity
    def gravity(self, q: np.ndarray) -> np.ndarray:
        """(7.32)-(7.34)."""
        q1, q12, q123 = float(q[0]), float(q[0] + q[1]), float(q[0] + q[1] + q[2])
        c1, c12, c123 = cos(q1), cos(q12), cos(q123)
        return np.array(
            [
                self._g1 * c1 + self._g12 * c12 + self._g3 * c123,
                self._g2 * c12 + self._g3 * c123,
                self._g3 * c123,
            ]
        )

    def bias(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """n(q, q̇) = C(q, q̇) q̇ + g(q) (7.3)."""
        return self.C(q, v) @ np.asarray(v, float) + self.gravity(q)


# --------------------------------------------------------------------------- perturbations
def tau1(t: float) -> float:
    """τ1(t) = 10 (1 + sin 2t + sin 1.5t + cos(πt/2) + sin(πt/2)) N*m (Section 4)."""
    return 10.0 * (1.0 + sin(2 * t) + sin(1.5 * t) + cos(pi * t / 2) + sin(pi * t / 2))


def delta_B(q: np.ndarray) -> np.ndarray:
    """ΔB(q) of Section 4 (not symmetric, as printed)."""
    q1, q2 = float(q[0]), float(q[1])
    s1, c1, s2 = sin(q1), cos(q1), sin(q2)
    return np.array(
        [
            [0.3 * c1, 0.1 * s2, -0.3 * s2],
            [0.4 * s2, 0.3 * s1, 0.45 * c1],
            [0.1 * s2, 0.2 * c1, 0.4 * s2],
        ]
    )


def delta_n(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Δn(q, q̇) of Section 4."""
    q1, q2 = float(q[0]), float(q[1])
    d1, d2 = float(v[0]), float(v[1])
    return np.array(
        [0.3 * d1 * d2 * cos(q2), 0.3 * sin(q1 - q2) + cos(q1 + q2), d1 * d2 * sin(q1 + q2)]
    )


@dataclass(frozen=True)
class Perturbations:
    """Switches of the book scenario's perturbations (all on in the book)."""

    friction: bool = True
    tau1: bool = True
    dB: bool = True
    dn: bool = True


class Arm3BookDynamics:
    """Right-hand side of the book plant (7.5) with x = [q, q̇] and w the torque applied by the
    external disturbance (w = -τ1(t)[1, 1, 1], evaluated at the RK4 stage times):

        (B0(q) + ΔB(q)) q̈ = u + w - n0(q, q̇) - Δn(q, q̇) - fd q̇ - fs sgn(q̇)
    """

    def __init__(self, nominal: Arm3Formula, pert: Perturbations) -> None:
        self.nominal, self.pert = nominal, pert

    def qdd(self, x: np.ndarray, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        q, v = x[:3], x[3:]
        p, nom = self.pert, self.nominal
        B = nom.M(q) + (delta_B(q) if p.dB else 0.0)
        rhs = u + w - nom.bias(q, v)
        if p.dn:
            rhs = rhs - delta_n(q, v)
        if p.friction:
            rhs = rhs - nom.p.fd * v - nom.p.fs * np.sign(v)
        return np.linalg.solve(B, rhs)

    def rhs(self, t: float, x: np.ndarray, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        return np.concatenate([x[3:], self.qdd(x, u, w)])

    def lumped_D(self, x: np.ndarray, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """True lumped perturbation D(t) = q̈ - (f0 + B0^{-1} u) of (7.5), for diagnosis."""
        q, v = x[:3], x[3:]
        nom = self.nominal
        return self.qdd(x, u, w) - np.linalg.solve(nom.M(q), u - nom.bias(q, v))


class MujocoModelError(Perturbation):
    """Δn(q, q̇) (and, with ``use_dB``, ΔB(q) q̈ with q̈ of the previous physics step) as a
    generalized force of the MuJoCo arm: ``qfrc_applied += -Δn - ΔB q̈`` before every step, so
    that the plant is (B + ΔB) q̈ + n + Δn = u + w (7.5). Ground truth ``dn_applied`` = -Δn(q, q̇)
    at the samples (the ΔB q̈ part is not recorded: it uses the physics' own q̈)."""

    names, units = ("dn_applied",), ("N*m",)

    def __init__(self, dn: bool, use_dB: bool) -> None:
        self.dn, self.use_dB = dn, use_dB

    def apply(self, model: mujoco.MjModel, data: mujoco.MjData, t: float) -> None:
        out = -delta_n(data.qpos, data.qvel) if self.dn else np.zeros(3)
        if self.use_dB:
            out -= delta_B(data.qpos) @ data.qacc
        data.qfrc_applied += out

    def truth(self, t: np.ndarray, qpos: np.ndarray, qvel: np.ndarray) -> dict[str, np.ndarray]:
        if not self.dn:
            return {"dn_applied": np.zeros((len(t), 3))}
        return {"dn_applied": -np.array([delta_n(q, v) for q, v in zip(qpos, qvel)])}


# ----------------------------------------------------------------------------------- MJCF
def mjcf_model(p: Arm3Params) -> mjcf.RootElement:
    """The arm as composed parts: three links (capsule, inertia about the joint axis), a rotor
    body at the end of links 1 and 2, the joints (armature kr^2 Im, damping fd, frictionloss
    fs), gravity -y, torque motors and exact joint sensors."""
    root = planar_model("ch07_planar3r", 0.001, [0, -p.g, 0], "implicitfast")
    root.worldbody.add(
        "geom", name="base", type="box", size=[0.1, 0.1, 0.05], rgba=[0.4, 0.4, 0.4, 1]
    )
    links = (
        (p.a1, p.l1, p.ml1, p.Il1, p.Im1),
        (p.a2, p.l2, p.ml2, p.Il2, p.Im2),
        (p.a3, p.l3, p.ml3, p.Il3, p.Im3),
    )
    rotors = ((p.mm2, p.Im2), (p.mm3, p.Im3))
    parent, at = root.worldbody, None
    for i, (length, l, m, I, Im) in enumerate(links, start=1):
        body = parent.add("body", name=f"link{i}", pos=None if at is None else [at, 0, 0])
        body.add("joint", name=f"q{i}", armature=p.kr**2 * Im, damping=p.fd, frictionloss=p.fs)
        body.add("inertial", pos=[l, 0, 0], mass=m, diaginertia=[I / 2, I / 2, I])
        body.add(
            "geom",
            name=f"link{i}",
            type="capsule",
            fromto=[0, 0, 0, length, 0, 0],
            size=[0.04],
            rgba=[0.2, 0.45, 0.8, 1],
        )
        if i <= 2:
            mr, Ir = rotors[i - 1]
            rotor = body.add("body", name=f"rotor{i + 1}", pos=[length, 0, 0])
            rotor.add("inertial", pos=[0, 0, 0], mass=mr, diaginertia=[Ir / 2, Ir / 2, Ir])
            rotor.add(
                "geom",
                name=f"rotor{i + 1}",
                type="cylinder",
                size=[0.07, 0.05],
                rgba=[0.8, 0.3, 0.2, 1],
            )
        else:
            body.add("site", name="tip", pos=[length, 0, 0])
        parent, at = body, length
    for i in (1, 2, 3):
        root.actuator.add("motor", name=f"u{i}", joint=f"q{i}", gear=[1])
    for i in (1, 2, 3):
        root.sensor.add("jointpos", name=f"q{i}", joint=f"q{i}")
    for i in (1, 2, 3):
        root.sensor.add("jointvel", name=f"q{i}_dot", joint=f"q{i}")
    return root


def mjcf_text(p: Arm3Params) -> str:
    """The MJCF text of :func:`mjcf_model` (``ch07_planar3r.xml`` for kr = 100)."""
    return to_text(
        mjcf_model(p),
        f"Chapter 7: planar 3R arm with geared motors in a vertical "
        f"plane (x horizontal, y up, joint axes +z), kr = {p.kr:g}. Generated by "
        f"obs_mujoco.chapters.ch07_manipulator.model.mjcf_model.",
    )


COMMITTED = {100.0: "ch07_planar3r.xml", 1.0: "ch07_planar3r_kr1.xml"}


def mjcf_file(kr: float) -> Path:
    """The MJCF file for gear ratio ``kr``: the committed assets for kr = 100 and 1, otherwise a
    generated file in a cache folder (MuJoCo and Pinocchio then read the same file)."""
    return generated_mjcf(
        "ch07_planar3r", mjcf_text(Arm3Params(kr=float(kr))), COMMITTED.get(float(kr))
    )
