"""The data of chapter 3's policy iteration: episodes of the DG network under the current
policies (README.md#g5 for the sizes). The episodes are vectorised over a leading axis and use
the same random draws in every iteration (common random numbers: the iteration is then a
deterministic map of the gains)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from controllers.kalman import KalmanFilter

from ...synthesis.graphical_game import Episodes, PolicyIteration, policy_iteration
from .model import TS, DGNetwork, leader, rotation


@dataclass(frozen=True)
class Learning:
    """One learning run: critic (global / local), Kalman filters and noise on or off, the number
    of episodes and steps per iteration, iterations, the seed of its draws, and the drift the
    filters' model assumes (rad per sample; None: the network's own)."""

    critic: str = "global"
    filters: bool = False
    noise: bool = False
    episodes: int = 80
    steps: int = 40
    iterations: int = 15
    seed: int = 0
    filter_drift: float | None = None


#: the three learning runs of the chapter's scenarios
VARIANTS = {
    "reference": Learning(),
    "filters": Learning(filters=True, noise=True),
    "local": Learning(critic="local"),
}


def collector(net: DGNetwork, L: Learning) -> Callable[[np.ndarray], Episodes]:
    """``collect(K) -> Episodes``: unit states x_i(0) ~ N(0, I), leader [1, 0], filters started
    at x_i(0) + N(0, 0.05^2 I) with Psi(0) = 0.05^2 I, process and measurement noise if on."""
    rng = np.random.default_rng(np.random.SeedSequence(L.seed))
    E, N, n = L.episodes, net.N, L.steps + 1
    X0 = rng.standard_normal((E, N, 2))
    offsets = 0.05 * rng.standard_normal((E, N, 2))
    w = net.sigma_w * rng.standard_normal((E, n, N)) * L.noise
    v = net.sigma_v * rng.standard_normal((E, n, N, 2)) * L.noise
    Lw, Lv = np.array([[net.sigma_w**2]]), net.sigma_v**2 * np.eye(2)
    A = net.A if L.filter_drift is None else rotation(L.filter_drift)

    def collect(K: np.ndarray) -> Episodes:
        X = X0.copy()
        filters = (
            [
                KalmanFilter(
                    f"kf{i + 1}",
                    A,
                    net.Bmat[i][:, None],
                    net.Bd,
                    np.eye(2),
                    Lw,
                    Lv,
                    X0[:, i] + offsets[:, i],
                    0.05**2 * np.eye(2),
                    (),
                    (),
                )
                for i in range(N)
            ]
            if L.filters
            else []
        )
        for f in filters:
            f.reset(0.0, np.zeros(2))
        eps, u = np.zeros((E, n, N, 2)), np.zeros((E, n, N))
        for k in range(n):
            Y = X + v[:, k]
            X_hat = (
                np.stack([f.correct(Y[:, i]) for i, f in enumerate(filters)], axis=1)
                if filters
                else Y
            )
            eps[:, k] = net.errors(X_hat, leader(k * TS)[0])
            u[:, k] = np.sum(K * eps[:, k], axis=-1)
            for i, f in enumerate(filters):
                f.predict(u[:, k, i : i + 1])
            X = net.step(X, u[:, k], w[:, k])
        S = E * L.steps
        e0, e1, u0 = (
            eps[:, :-1].reshape(S, N, 2),
            eps[:, 1:].reshape(S, N, 2),
            u[:, :-1].reshape(S, N),
        )
        return Episodes(e0, e1, u0, net.stage_cost(e0, u0))

    return collect


@lru_cache(maxsize=8)
def learn(net: DGNetwork, L: Learning) -> PolicyIteration:
    """Algorithm 1 from K0 = 2 B_i' / (d_i + g_i) (cached per process: several scenarios and
    claims read the same learning)."""
    return policy_iteration(net, collector(net, L), net.initial_gains(), L.iterations, L.critic)
