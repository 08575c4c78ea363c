"""Chapter 10 (RECONSTRUCTED: the source has only the chapter's headings): linear bicycle model
of the lateral dynamics scheduled by the longitudinal speed, its polytopic LPV form and the
augmented model in which the filtered outputs turn the gyro fault into an actuator fault.

Equation labels (R10.x) are this project's (README.md beside this file), not the book's.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from math import pi, sin

import numpy as np


@dataclass(frozen=True)
class VehicleParams:
    """Mid-size passenger car (all values reconstructed, README#g1)."""

    m: float = 1500.0
    Iz: float = 2500.0
    lf: float = 1.2
    lr: float = 1.4
    Cf: float = 110_000.0
    Cr: float = 120_000.0
    v_min: float = 15.0
    v_max: float = 25.0
    a1: float = 10.0  # output filter bandwidths (rad/s)
    a2: float = 10.0

    def scaled_stiffness(self, scale: float) -> VehicleParams:
        return replace(self, Cf=self.Cf * scale, Cr=self.Cr * scale)


def A1(p: VehicleParams) -> np.ndarray:
    """Coefficient of rho_1 = 1/v_x in A (R10.6)."""
    k = p.Cr * p.lr - p.Cf * p.lf
    return np.array(
        [[-(p.Cf + p.Cr) / p.m, k / p.m], [k / p.Iz, -(p.Cf * p.lf**2 + p.Cr * p.lr**2) / p.Iz]]
    )


A2 = np.array([[0.0, -1.0], [0.0, 0.0]])  # coefficient of rho_2 = v_x in A (R10.6)


def A(p: VehicleParams, vx: float) -> np.ndarray:
    """A(v_x) = A1 / v_x + A2 v_x (R10.4)."""
    return A1(p) / vx + A2 * vx


def B(p: VehicleParams) -> np.ndarray:
    return np.array([p.Cf / p.m, p.Cf * p.lf / p.Iz])


def C(p: VehicleParams, vx: float) -> np.ndarray:
    """Outputs [a_y, r] (R10.5): a_y = dv_y/dt + v_x r."""
    return np.vstack([A1(p)[0] / vx, [0.0, 1.0]])


def D(p: VehicleParams) -> np.ndarray:
    return np.array([p.Cf / p.m, 0.0])


def Df(p: VehicleParams) -> np.ndarray:
    """Fault feedthrough of y = C x + D delta + Df f (f = [f_a, f_s])."""
    return np.array([[p.Cf / p.m, 0.0], [0.0, 1.0]])


def vertices(p: VehicleParams) -> list[tuple[float, float]]:
    """(rho_1, rho_2) = (1/v_x, v_x) at the four corners of the box, in a fixed order."""
    lo, hi = p.v_min, p.v_max
    return [(1 / hi, lo), (1 / hi, hi), (1 / lo, lo), (1 / lo, hi)]


def weights(p: VehicleParams, vx: float) -> np.ndarray:
    """Bilinear convex weights mu_i(rho) (R10.7); v_x outside the box is clipped to it."""
    lo, hi = p.v_min, p.v_max
    vx = min(max(vx, lo), hi)
    e1 = (1 / vx - 1 / hi) / (1 / lo - 1 / hi)
    e2 = (vx - lo) / (hi - lo)
    return np.array([(1 - e1) * (1 - e2), (1 - e1) * e2, e1 * (1 - e2), e1 * e2])


# --------------------------------------------------------------------------- augmented model
def Abar(p: VehicleParams, rho1: float, rho2: float) -> np.ndarray:
    """(R10.9): X = [v_y, r, z_1, z_2], dz/dt = A_z (y - z)."""
    Az = np.diag([p.a1, p.a2])
    A_ = rho1 * A1(p) + rho2 * A2
    C_ = np.vstack([rho1 * A1(p)[0], [0.0, 1.0]])
    return np.block([[A_, np.zeros((2, 2))], [Az @ C_, -Az]])


def Bbar(p: VehicleParams) -> np.ndarray:
    return np.concatenate([B(p), np.diag([p.a1, p.a2]) @ D(p)])[:, None]


def Ebar(p: VehicleParams) -> np.ndarray:
    Az = np.diag([p.a1, p.a2])
    return np.block(
        [
            [np.column_stack([B(p), np.zeros(2)])],
            [np.column_stack([Az @ D(p), Az @ np.array([0.0, 1.0])])],
        ]
    )


CBAR = np.hstack([np.zeros((2, 2)), np.eye(2)])


def zero_dynamics(p: VehicleParams, rho1: float, rho2: float) -> np.ndarray:
    """Invariant zeros from (f_a, f_s) to (a_y, r): the eigenvalues no observer gain moves."""
    L = p.lf + p.lr
    return np.linalg.eigvals(
        np.array([[0.0, -rho2], [rho1 * p.Cr * L / p.Iz, -rho1 * p.Cr * p.lr * L / p.Iz]])
    )


# -------------------------------------------------------------------------------- scenario
@dataclass(frozen=True)
class SpeedProfile:
    """v_x(t) = mean + amplitude sin(2 pi t / period) m/s (the scenario: 20 + 4 sin(2 pi t / 40))."""

    mean: float = 20.0
    amplitude: float = 4.0
    period: float = 40.0

    def __call__(self, t: float) -> float:
        return self.mean + self.amplitude * sin(2 * pi * t / self.period)


def steering(t: float) -> float:
    """delta(t) = 0.02 sin(2 pi 0.2 t) rad (the scenario's steering)."""
    return 0.02 * sin(2 * pi * 0.2 * t)


class Bicycle:
    """Plant (R10.4)-(R10.5): x = [v_y, r], u = applied steering, y = [a_y, r, v_x]."""

    def __init__(self, p: VehicleParams, speed: SpeedProfile = SpeedProfile()) -> None:
        self.p, self.speed = p, speed
        self._A1, self._B, self._D = A1(p), B(p), D(p)

    def rhs(self, t: float, x: np.ndarray, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        vx = self.speed(t)
        return (self._A1 / vx + A2 * vx) @ x + self._B * u[0]

    def output(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        vx = self.speed(t)
        ay = self._A1[0] @ x / vx + self._D[0] * u[0]
        return np.array([ay, x[1], vx])


class VehicleModel:
    """The nominal matrices an observer uses, for parameters ``p``."""

    def __init__(self, p: VehicleParams) -> None:
        self.p = p
        self._A1 = A1(p)
        self.B, self.D, self.Df, self.Bbar = B(p), D(p), Df(p), Bbar(p)

    def A(self, vx: float) -> np.ndarray:
        return self._A1 / vx + A2 * vx

    def C(self, vx: float) -> np.ndarray:
        return np.vstack([self._A1[0] / vx, [0.0, 1.0]])

    def weights(self, vx: float) -> np.ndarray:
        return weights(self.p, vx)

    def vertex_matrices(self) -> list[np.ndarray]:
        return [Abar(self.p, *v) for v in vertices(self.p)]
