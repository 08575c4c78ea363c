"""Baseline for chapter 10: a Luenberger observer of the original bicycle model at one fixed
(nominal) speed, with output residuals and threshold detection. It does not decouple the faults:
both residuals react to both faults and its state estimate is biased by them.

    xhat' = A(v0) xhat + B delta + L (y - C(v0) xhat - D delta),   residual = y - C(v0) xhat - D delta

integrated by forward Euler at the sample period; L from the decay-rate LMI (dual).
"""

from __future__ import annotations

import numpy as np

from .base import Observer
from .detector import ThresholdDetector


class LuenbergerObserver(Observer):
    """Reads the lateral acceleration and the yaw rate, and the steering input."""

    name = "luenberger"
    reads = ("a_y", "r")
    reads_u = ("delta",)
    signal_units = {"vy_hat": "m/s", "r_hat": "rad/s", "res_ay": "m/s^2", "res_r": "rad/s"}

    def __init__(
        self,
        A: np.ndarray,
        B: np.ndarray,
        C: np.ndarray,
        D: np.ndarray,
        L: np.ndarray,
        dt: float,
        detector: ThresholdDetector,
    ) -> None:
        self.A, self.B, self.C, self.D, self.L = A, B, C, D, L
        self.dt = float(dt)
        self.detector = detector

    def reset(self, t0: float, y0: np.ndarray) -> None:
        self.x = np.zeros(2)
        self.u_prev = 0.0
        self._out: dict[str, float] = {}

    def estimates(self) -> dict[str, float]:
        return {"vy_hat": self.x[0], "r_hat": self.x[1]}

    def update(self, t: float, y: np.ndarray, u: np.ndarray) -> None:
        res = y - self.C @ self.x - self.D * self.u_prev
        alarm = self.detector(t, res)
        self._out = {
            "vy_hat": self.x[0],
            "r_hat": self.x[1],
            "res_ay": res[0],
            "res_r": res[1],
            "alarm_a": alarm[0],
            "alarm_s": alarm[1],
        }
        delta = float(u[0])
        # the input held over the coming step drives the prediction; the residual of this
        # sample was produced under the previous one
        self.x = self.x + self.dt * (self.A @ self.x + self.B * delta + self.L @ res)
        self.u_prev = delta

    def signals(self) -> dict[str, float]:
        return self._out
