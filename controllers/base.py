"""Controller and monitor interfaces (conventions: Parts / Controllers and observers).

A controller sees only the measurement ``y`` and the reference ``r`` (``r[k]`` is the k-th
derivative of the reference), never the plant's state. Its own states (observers, adaptive gains)
are integrated inside ``__call__`` at the control period; each controller documents its scheme.
"""
from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np


class Controller(ABC):
    """``u = controller(t, y, r)`` at every sample; ``signals()`` reports what the book plots."""

    #: names of the inputs the controller produces, in the plant's order
    output_names: tuple[str, ...] = ()
    #: SI units of the entries of :meth:`signals`
    signal_units: dict[str, str] = {}

    @abstractmethod
    def reset(self, t0: float, y0: np.ndarray, r0: np.ndarray) -> None:
        """Initialise internal states from the first measurement and reference."""

    @abstractmethod
    def __call__(self, t: float, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        """The input to hold over the next control period."""

    def signals(self) -> dict[str, float | np.ndarray]:
        """Internal signals at the last sample (sliding surfaces, estimates, gains)."""
        return {}


class Monitor(ABC):
    """An observer or fault detector beside the controller: reads ``(t, y, u)``, outputs signals
    only (residuals, estimates, alarms), never inputs."""

    name: str = "monitor"
    signal_units: dict[str, str] = {}

    @abstractmethod
    def reset(self, t0: float, y0: np.ndarray) -> None:
        """Initialise from the first measurement."""

    @abstractmethod
    def __call__(self, t: float, y: np.ndarray, u: np.ndarray) -> None:
        """Update with the sample at ``t`` and the input held after it."""

    @abstractmethod
    def signals(self) -> dict[str, float | np.ndarray]:
        """Signals at the last sample."""


class JointErrorTracking(Controller):
    """Shared part of the joint-space baselines: where q and q̇ sit in ``y``, and the tracking
    errors e = q - qd, ė = q̇ - q̇d of the last sample (logged as signals)."""

    signal_units = {"e": "rad", "e_dot": "rad/s"}

    def __init__(self, q_index: np.ndarray, v_index: np.ndarray) -> None:
        self.q_index, self.v_index = np.asarray(q_index), np.asarray(v_index)
        n = len(self.q_index)
        self._e, self._ed = np.zeros(n), np.zeros(n)

    def reset(self, t0: float, y0: np.ndarray, r0: np.ndarray) -> None:
        self._e = np.zeros(len(self.q_index))
        self._ed = np.zeros(len(self.q_index))

    def errors(self, y: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q, q̇) from the measurement; stores e and ė."""
        q, v = y[self.q_index], y[self.v_index]
        self._e = q - r[0]
        self._ed = v - r[1]
        return q, v

    def signals(self) -> dict[str, np.ndarray]:
        return {"e": self._e, "e_dot": self._ed}
