"""The unicycle pose and the three-state chained form (book eq. 5.31c, with the heading measured
from the x axis; see ``chapters/ch05_mobile_robot/README.md#g19``)."""

from __future__ import annotations

from math import cos, sin

import numpy as np


def to_chained(x: float, y: float, theta: float, w1: float, w2: float) -> np.ndarray:
    """(5.31c): x1 = theta, x2 = x cos + y sin, x3 = x sin - y cos, u1 = w2, u2 = w1 - x3 w2."""
    c, s = cos(theta), sin(theta)
    x3 = x * s - y * c
    return np.array([theta, x * c + y * s, x3, w2, w1 - x3 * w2])


def from_chained(x1: float, x2: float, x3: float) -> tuple[float, float, float]:
    """Inverse of (5.31c): pose (x, y, theta)."""
    c, s = cos(x1), sin(x1)
    return x2 * c + x3 * s, x2 * s - x3 * c, x1
