"""Rotation helpers shared by plants and controllers (quaternions are scalar first, w x y z)."""

from __future__ import annotations

from math import atan2, pi

import numpy as np
from numba import njit


@njit(cache=True)
def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b of two 3-vectors (compiled, for the numba kernels)."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def yaw(quat_wxyz: np.ndarray) -> float:
    """Heading about the world z axis of a unit quaternion (w, x, y, z)."""
    w, x, y, z = quat_wxyz
    return atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def unwrap(previous: float, angle: float) -> float:
    """The representative of ``angle`` closest to ``previous``."""
    return angle + 2 * pi * round((previous - angle) / (2 * pi))
