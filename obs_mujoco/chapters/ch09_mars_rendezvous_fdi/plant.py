"""The chaser as an ODE plant: the nonlinear model of model.py integrated by RK4 at 0.01 s, the
applied ON times delayed by the drive electronics (a whole number of 0.01 s steps), and at
``level = 1`` a Monte Carlo truth drawn from the run's seed (README#uncertainty)."""

from __future__ import annotations

from collections import deque
from dataclasses import fields

import numpy as np

from ...plants import OdePlant, PlantSpec, SignalGroup
from ...plants.base import Disturbance
from ...plants.ode import CompiledRhs
from .model import DT, DUTY, RATE_NAMES, THETA_NAMES, U_NAMES, Chaser, chaser_rhs, chaser_steps

STATE_NAMES = (
    ("w_x", "w_y", "w_z")
    + tuple(f"q{i}" for i in range(1, 9))
    + tuple(f"q{i}_dot" for i in range(1, 9))
    + tuple(f"xs{i}_{a}" for i in (1, 2) for a in "xyz")
    + tuple(f"xs{i}_dot_{a}" for i in (1, 2) for a in "xyz")
    + THETA_NAMES
)
STATE_UNITS = (
    ("rad/s",) * 3
    + ("kg^0.5*m",) * 8
    + ("kg^0.5*m/s",) * 8
    + ("m",) * 6
    + ("m/s",) * 6
    + ("rad",) * 3
)
SPEC = PlantSpec(
    u=SignalGroup.of(U_NAMES, DUTY),
    w=SignalGroup.of((), ""),
    y=SignalGroup(THETA_NAMES + RATE_NAMES, ("rad",) * 3 + ("rad/s",) * 3),
    state=SignalGroup(STATE_NAMES, STATE_UNITS),
)


class ChaserPlant(OdePlant):
    """y = [Θ (navigation, exact), w (the IMU; its noise is the rig's sensors)]. With
    ``level = 1`` :meth:`reseed` draws the truth's parameters (around ``base``, the nominal
    chaser unless a challenge scaled it) and initial state."""

    def __init__(self, level: int, base: Chaser | None = None) -> None:
        self.base = Chaser() if base is None else base
        self.level, self.params = level, self.base
        super().__init__(
            SPEC,
            CompiledRhs(chaser_rhs, self.params.parameters(), steps=chaser_steps),
            lambda t, x, u: np.concatenate([x[31:34], x[0:3]]),
            np.zeros(34),
            step=DT,
        )
        self._line: deque[np.ndarray] = deque()

    def reseed(self, seed: np.random.SeedSequence) -> None:
        if self.level == 0:
            return
        rng = np.random.default_rng(seed)
        self.params = self.base.perturbed(rng)
        self.rhs = CompiledRhs(chaser_rhs, self.params.parameters(), steps=chaser_steps)
        x0 = np.zeros(34)
        x0[0:3] = rng.uniform(-1e-4, 1e-4, 3)
        x0[31:34] = np.radians(rng.uniform(-0.5, 0.5, 3))
        self.x0 = x0

    def drawn(self) -> dict:
        """The Monte Carlo truth this run drew (level 1): every parameter and the initial
        attitude and rates; nothing at level 0."""
        if self.level == 0:
            return {}
        return {
            f.name: np.asarray(getattr(self.params, f.name)).tolist() for f in fields(self.params)
        } | {"x0": self.x0.tolist()}

    @property
    def delay_steps(self) -> int:
        return int(round(self.params.delay / DT))

    def reset(self) -> np.ndarray:
        self._line = deque(np.zeros(12) for _ in range(self.delay_steps))
        return super().reset()

    def advance(self, u: np.ndarray, w: Disturbance, Ts: float) -> None:
        """The command of ``delay_steps`` steps ago acts over this step (Ts = DT)."""
        self._line.append(np.asarray(u, float))
        super().advance(self._line.popleft(), w, Ts)
