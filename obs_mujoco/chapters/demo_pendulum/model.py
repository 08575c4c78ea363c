"""Proof chapter of the core: a double pendulum in the vertical plane, written out by hand with
the same parameters as ``assets/mjcf/demo_double_pendulum.xml``."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...robot import FormulaDynamics

MJCF = "demo_double_pendulum.xml"
JOINTS = ("q1", "q2")
Q0 = np.array([-np.pi / 2, 0.0])  # hanging straight down


@dataclass(frozen=True)
class DoublePendulum(FormulaDynamics):
    """Two links in the vertical plane (gravity -y): link i has mass m_i, centre of mass at l_i
    from its joint, inertia I_i about it; a1 is the length of link 1. Same numbers as the MJCF."""

    m1: float = 1.0
    m2: float = 0.8
    a1: float = 0.5
    l1: float = 0.25
    l2: float = 0.2
    I1: float = 0.02
    I2: float = 0.01
    g: float = 9.81
    damping: float = 0.0

    def M(self, q: np.ndarray) -> np.ndarray:
        """Lagrangian inertia matrix."""
        c2 = np.cos(q[1])
        b22 = self.I2 + self.m2 * self.l2**2
        b12 = b22 + self.m2 * self.a1 * self.l2 * c2
        b11 = (
            self.I1
            + self.m1 * self.l1**2
            + b22
            + self.m2 * self.a1**2
            + 2 * self.m2 * self.a1 * self.l2 * c2
        )
        return np.array([[b11, b12], [b12, b22]])

    def bias(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Coriolis/centrifugal plus gravity torques C(q, q̇) q̇ + g(q)."""
        h = self.m2 * self.a1 * self.l2 * np.sin(q[1])
        c1, c12 = np.cos(q[0]), np.cos(q[0] + q[1])
        cor = np.array([-h * (2 * v[0] * v[1] + v[1] ** 2), h * v[0] ** 2])
        grav = np.array(
            [
                (self.m1 * self.l1 + self.m2 * self.a1) * self.g * c1
                + self.m2 * self.l2 * self.g * c12,
                self.m2 * self.l2 * self.g * c12,
            ]
        )
        return cor + grav

    def rhs(self, t: float, x: np.ndarray, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """x = [q, q̇]: M(q) q̈ = u + w - C q̇ - g - damping q̇."""
        q, v = x[:2], x[2:]
        qdd = np.linalg.solve(self.M(q), u + w - self.bias(q, v) - self.damping * v)
        return np.concatenate([v, qdd])
