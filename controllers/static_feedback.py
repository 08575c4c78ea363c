"""Static output feedback ``u = -k y`` (the demo loop whose stability margins are known in
closed form, the check of the atlas's boundary search)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .base import Controller


@dataclass(frozen=True)
class StaticGains:
    """The gain of ``u = -k y``."""

    k: float = field(default=5.0, metadata={"doc": "feedback gain k of u = -k y", "minimum": 0.0})


class StaticFeedback(Controller):
    """``u_k = -k y_k`` on the named measurement and input."""

    def __init__(
        self, gains: StaticGains, reads: tuple[str, ...], commands: tuple[str, ...]
    ) -> None:
        self.k, self.reads, self.commands = gains.k, tuple(reads), tuple(commands)

    def reset(self, t0: float, y0: np.ndarray, r0: np.ndarray) -> None:
        pass

    def __call__(self, t: float, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        return -self.k * y
