"""Chapter 5 in MuJoCo: the differential-drive robot of ``assets/mjcf/ch05_diffdrive.xml`` and its
reduced (rolling, no-slip) dynamics from Pinocchio (spec 9.3):

    v = S eta,  eta = (phi_R', phi_L'),  M_red = S^T M(q) S,  h_red = S^T nle(q, S eta)

with the constant S of the body-frame free-flyer velocity (v_x = r/2 (phi_R' + phi_L'),
omega_z = r/b (phi_R' - phi_L')).
"""
from __future__ import annotations

from math import atan2, pi

import numpy as np
import pinocchio as pin

from ..nominal import NominalModel

ROBOT, SCENE = "ch05_diffdrive.xml", "ch05_diffdrive_scene.xml"
WHEEL_RADIUS, TRACK = 0.05, 0.24


def selection(r: float = WHEEL_RADIUS, b: float = TRACK) -> np.ndarray:
    """S (8 x 2): free-flyer (v, omega in the body frame), then wheel_R, wheel_L."""
    S = np.zeros((8, 2))
    S[0] = [r / 2, r / 2]
    S[5] = [r / b, -r / b]
    S[6, 0] = S[7, 1] = 1.0
    return S


class ReducedDiffDrive:
    """M_red, h_red of the robot (Pinocchio from the robot MJCF)."""

    def __init__(self, nominal: NominalModel | None = None) -> None:
        self.nominal = nominal or NominalModel.from_mjcf(ROBOT)
        self.S = selection()
        self.q = pin.neutral(self.nominal.model)   # level chassis: M_red does not depend on pose
        self.M_red = self.S.T @ self.nominal.M(self.q) @ self.S

    def h_red(self, eta: np.ndarray) -> np.ndarray:
        return self.S.T @ self.nominal.bias(self.q, self.S @ eta)

    def torques(self, eta_dot: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """tau = M_red eta' + h_red(eta)."""
        return self.M_red @ eta_dot + self.h_red(eta)


def yaw(quat_wxyz: np.ndarray) -> float:
    w, x, y, z = quat_wxyz
    return atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def unwrap(previous: float, angle: float) -> float:
    """The representative of ``angle`` closest to ``previous``."""
    return angle + 2 * pi * round((previous - angle) / (2 * pi))


def wheel_rates(v: float, omega: float) -> np.ndarray:
    """eta from forward speed and yaw rate."""
    return np.array([(v + TRACK / 2 * omega) / WHEEL_RADIUS, (v - TRACK / 2 * omega) / WHEEL_RADIUS])
