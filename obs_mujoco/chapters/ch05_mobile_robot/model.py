"""Chapter 5: three-state chained-form system with a drift and a disturbance (5.1), the book's
benchmark (5.29)-(5.32) and the printed unicycle map (5.31); the corrected map (5.31c) is
``obs_mujoco.unicycle`` (README#g19).

    x1' = u1,  x2' = u2,  x3' = x2 u1 + f(x) + d(t),   u1' = v1,  u2' = v2   (5.1), (5.3)
"""

from __future__ import annotations

from math import cos, exp, pi, sin, sqrt

import numpy as np

W1, W2 = 0.3 * pi, 0.2 * sqrt(2.0)


def disturbance(t: float) -> tuple[float, float, float]:
    """d, d', d'' of (5.30): d = cos(0.3 pi t) - 2 cos(0.2 sqrt(2) t + 3) (README#g17: the root sign)."""
    return (
        cos(W1 * t) - 2 * cos(W2 * t + 3),
        -W1 * sin(W1 * t) + 2 * W2 * sin(W2 * t + 3),
        -(W1**2) * cos(W1 * t) + 2 * W2**2 * cos(W2 * t + 3),
    )


def drift(
    x1: float, x2: float, u1: float, u2: float, v1: float, v2: float, on: bool = True
) -> tuple[float, float, float]:
    """f = 2(1 - x1^2) x2 - x1 (5.30) and its derivatives along the model (5.Ef1)-(5.Ef2)."""
    if not on:
        return 0.0, 0.0, 0.0
    f = 2 * (1 - x1 * x1) * x2 - x1
    f1 = -4 * x1 * x2 * u1 + 2 * (1 - x1 * x1) * u2 - u1
    f2 = -4 * u1 * u1 * x2 - 4 * x1 * x2 * v1 - 8 * x1 * u1 * u2 + 2 * (1 - x1 * x1) * v2 - v1
    return f, f1, f2


def reference_inputs(t: float) -> tuple[np.ndarray, np.ndarray]:
    """u1d = 1 - e^-t, u2d = 1 - e^-3t: rows value, first, second derivative."""
    e1, e3 = exp(-t), exp(-3 * t)
    return np.array([1 - e1, e1, -e1]), np.array([1 - e3, 3 * e3, -9 * e3])


def printed_chained(x: float, y: float, theta: float, w1: float, w2: float) -> np.ndarray:
    """(5.31) as printed: consistent only with a heading measured from the y axis (README#g19)."""
    c, s = cos(theta), sin(theta)
    return np.array([theta, y * c - x * s, y * s + x * c, w2, w1 - (x * c + y * s) * w2])


class ChainedReference:
    """The reference model (5.2): xd' = [u1d, u2d, x2d u1d + f(xd)] driven by the known
    u1d = a (1 - e^-t), u2d = b (1 - e^-3t) (a = b = 1 in the book); RK4 over each step."""

    def __init__(
        self, with_drift: bool, xd0: np.ndarray, scale: tuple[float, float] = (1, 1)
    ) -> None:
        self.with_drift, self.xd0, self.scale = with_drift, np.asarray(xd0, float), scale
        self.xd = self.xd0.copy()

    def reset(self) -> None:
        self.xd = self.xd0.copy()

    def inputs(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        a, b = reference_inputs(t)
        return a * self.scale[0], b * self.scale[1]

    def _rhs(self, t: float, xd: np.ndarray) -> np.ndarray:
        u1d, u2d = self.inputs(t)
        fd = drift(xd[0], xd[1], u1d[0], u2d[0], 0.0, 0.0, self.with_drift)[0]
        return np.array([u1d[0], u2d[0], xd[1] * u1d[0] + fd])

    def advance(self, t: float, h: float) -> None:
        xd = self.xd
        k1 = self._rhs(t, xd)
        k2 = self._rhs(t + h / 2, xd + h / 2 * k1)
        k3 = self._rhs(t + h / 2, xd + h / 2 * k2)
        k4 = self._rhs(t + h, xd + h * k3)
        self.xd = xd + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


class ChainedDynamics:
    """Right-hand side of (5.1) + (5.3): x = [x1, x2, x3, u1, u2], input (v1, v2), w = d(t)."""

    def __init__(self, with_drift: bool) -> None:
        self.with_drift = with_drift

    def rhs(self, t: float, x: np.ndarray, v: np.ndarray, w: np.ndarray) -> np.ndarray:
        x1, x2, _, u1, u2 = x
        f = drift(x1, x2, u1, u2, 0.0, 0.0, self.with_drift)[0]
        return np.array([u1, u2, x2 * u1 + f + w[0], v[0], v[1]])
