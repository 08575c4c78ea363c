"""An open-loop input profile on the controller interface (no feedback)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .base import Controller


@dataclass(frozen=True)
class OpenLoopGains:
    """No gains: the profile is the scenario's."""


class OpenLoopProfile(Controller):
    """``u(t) = profile(t)``, whatever is measured."""

    def __init__(self, profile: Callable[[float], np.ndarray], commands: tuple[str, ...]) -> None:
        self.profile, self.commands = profile, tuple(commands)

    def reset(self, t0: float, y0: np.ndarray, r0: np.ndarray) -> None:
        pass

    def __call__(self, t: float, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        return np.asarray(self.profile(t), dtype=float)
