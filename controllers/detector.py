"""Threshold fault detector: alarm j when |residual_j| > h_j, evaluated after ``t_start``
(the observer transient is excluded)."""

from __future__ import annotations

import numpy as np


class ThresholdDetector:
    def __init__(self, thresholds: np.ndarray, t_start: float) -> None:
        self.h = np.asarray(thresholds, dtype=float)
        self.t_start = float(t_start)

    def __call__(self, t: float, residual: np.ndarray) -> np.ndarray:
        if t <= self.t_start:
            return np.zeros(len(self.h))
        return (np.abs(residual) > self.h).astype(float)
