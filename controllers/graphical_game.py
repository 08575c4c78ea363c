"""Chapter 3: local linear policies of a dynamic graphical game, u_i = K_i eps_hat_i, with one
Kalman filter per unit (book eqs 3.21, 3.26).

Every sample, each unit corrects its filter with its own measurement, forms its estimated
neighbourhood error eps_hat_i = sum_j e_ij (x_hat_j - x_hat_i) + g_i (x_0 - x_hat_i) from the
estimates its in-neighbours send and (pinned units) the leader state x_0, applies
u_i = K_i eps_hat_i and predicts its filter with it. Without filters the units exchange their
measured states (the noise-free reference case). The leader is the loop's reference r.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from .base import Controller
from .kalman import KalmanFilter


class Graph(Protocol):
    """The graph a unit's errors (3.4) are formed on."""

    @property
    def N(self) -> int: ...

    def errors(self, X: np.ndarray, x0: np.ndarray) -> np.ndarray: ...


class DistributedPolicy(Controller):
    """Reads every unit's two measured voltage components (``y_names``, unit by unit); commands
    ``u_names``. ``synthesis``: the record of the learning that produced ``K`` (run.json)."""

    def __init__(
        self,
        graph: Graph,
        K: np.ndarray,
        filters: list[KalmanFilter] | None,
        y_names: tuple[str, ...],
        u_names: tuple[str, ...],
        synthesis: dict | None = None,
    ) -> None:
        self.graph, self.K, self.filters = graph, np.asarray(K, float), filters
        self.reads, self.commands = tuple(y_names), tuple(u_names)
        self.synthesis = synthesis
        self.signal_units = {"x_hat": "pu", "eps_hat": "pu", "trace_Psi": "pu^2"}

    def reseed(self, seed: np.random.SeedSequence) -> None:
        for f, child in zip(self.filters or [], seed.spawn(len(self.filters or []))):
            f.reseed(child)

    def drawn(self) -> dict[str, dict]:
        """What each unit's filter drew (its initial offset), by filter name."""
        return {f.name: f.drawn() for f in self.filters or []}

    def reset(self, t0: float, y0: np.ndarray, r0: np.ndarray) -> None:
        Y = y0.reshape(self.graph.N, 2)
        for i, f in enumerate(self.filters or []):
            f.reset(t0, Y[i])
        self._out: dict[str, np.ndarray] = {}

    def __call__(self, t: float, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        Y = y.reshape(self.graph.N, 2)
        X_hat = (
            Y
            if self.filters is None
            else np.array([f.correct(Y[i]) for i, f in enumerate(self.filters)])
        )
        eps = self.graph.errors(X_hat, r[0])
        u = np.sum(self.K * eps, axis=1)
        trace = np.zeros(self.graph.N)
        for i, f in enumerate(self.filters or []):
            trace[i] = np.trace(f.Psi)
            f.predict(u[i : i + 1])
        self._out = {"x_hat": X_hat.reshape(-1), "eps_hat": eps.reshape(-1), "trace_Psi": trace}
        return u

    def signals(self) -> dict[str, np.ndarray]:
        return self._out
