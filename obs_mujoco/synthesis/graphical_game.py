"""Online policy iteration for a linear dynamic graphical game (book Algorithm 1, eqs 3.28-3.29),
with quadratic critics fitted by least squares.

Every iteration l: collect data with the local policies u_i = K_i eps_i; for every unit fit the
critic V_i(z) = z' P_i z of the policy evaluation (3.28) with an average-cost offset lambda_i
(the noisy Bellman equation has no finite undiscounted solution otherwise):

    W_i, lambda_i = argmin sum_k ( W_i' (phi(z_k) - phi(z_{k+1})) + lambda_i - U_i(k) )^2

then improve each policy (3.29) exactly, since z_{k+1} is affine in u_i(k) with slope b_i:

    u_i*(k) = -2 b_i' P_i (z_{k+1} - b_i u_i(k)) / (R_ii + 2 b_i' P_i b_i)

and fit K_i^{l+1} to u_i* by least squares. ``critic="global"`` uses z = all units' errors (the
coupled Bellman equation has an exact solution of this form); ``critic="local"`` the book's
literal z = eps_i with b_i = -(d_i + g_i) B_i (it has none). Only the input directions and the
measured data enter, never the drift matrix.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np


@dataclass(frozen=True)
class Episodes:
    """Data of one iteration: estimated errors eps (S, N, 2) at the samples, their successors
    eps_next, the applied inputs u (S, N) and the stage costs U (S, N)."""

    eps: np.ndarray
    eps_next: np.ndarray
    u: np.ndarray
    U: np.ndarray


class Game(Protocol):
    """What the policy iteration reads of the game: the number of units, the input weight, each
    unit's input direction and the admissibility measure."""

    @property
    def N(self) -> int: ...
    @property
    def R(self) -> float: ...

    def input_direction(self, i: int) -> np.ndarray: ...
    def spectral_radius(self, K: np.ndarray) -> float: ...


@dataclass
class PolicyIteration:
    """The history of a learning run: gains K^l (l = 0..L), rho(M(K^l)), max_i |K^l - K^{l-1}|,
    the largest relative residual of the critic fits of each iteration, and the value functions
    V_i^l(z) = z' P_i^l z of the policies K^l (l = 0..L-1; (N, dim z, dim z) per iteration)."""

    K: list[np.ndarray] = field(default_factory=list)
    rho: list[float] = field(default_factory=list)
    dK: list[float] = field(default_factory=list)
    residual: list[float] = field(default_factory=list)
    P: list[np.ndarray] = field(default_factory=list)

    def record(self) -> dict[str, list]:
        return {
            "K": [k.tolist() for k in self.K],
            "rho": self.rho,
            "dK": self.dK,
            "residual": self.residual,
            "P": [p.tolist() for p in self.P],
        }


def quadratic_basis(z: np.ndarray) -> np.ndarray:
    """phi(z) = [z_a z_b for a <= b] (rows: samples)."""
    a, b = np.triu_indices(z.shape[1])
    return z[:, a] * z[:, b]


def weights_to_matrix(W: np.ndarray, dim: int) -> np.ndarray:
    """P with z' P z = W' phi(z): P_aa = W_aa, P_ab = P_ba = W_ab / 2."""
    a, b = np.triu_indices(dim)
    P = np.zeros((dim, dim))
    P[a, b] = np.where(a == b, W, W / 2)
    P[b, a] = P[a, b]
    return P


def fit_critic(z: np.ndarray, z_next: np.ndarray, cost: np.ndarray) -> tuple[np.ndarray, float]:
    """P_i of the policy evaluation (3.28) with the average-cost offset, and the relative residual
    |A w - U| / |U| of the least-squares fit."""
    A = np.column_stack([quadratic_basis(z) - quadratic_basis(z_next), np.ones(len(z))])
    sol, *_ = np.linalg.lstsq(A, cost, rcond=None)
    residual = float(np.linalg.norm(A @ sol - cost) / np.linalg.norm(cost))
    return weights_to_matrix(sol[:-1], z.shape[1]), residual


def improved_gain(
    P: np.ndarray, b: np.ndarray, z_next: np.ndarray, u: np.ndarray, eps_i: np.ndarray, R: float
) -> np.ndarray:
    """K_i^{l+1}: least-squares fit of K eps_i to the exact minimiser u_i* of U_i + V_i(z_{k+1})."""
    Pb = P @ b
    u_star = -2 * ((z_next - np.outer(u, b)) @ Pb) / (R + 2 * b @ Pb)
    K, *_ = np.linalg.lstsq(eps_i, u_star, rcond=None)
    return K


def policy_iteration(
    game: Game,
    collect: Callable[[np.ndarray], Episodes],
    K0: np.ndarray,
    iterations: int,
    critic: str = "global",
) -> PolicyIteration:
    """Algorithm 1 from the admissible K0; every unit updates at once."""
    if critic not in ("global", "local"):
        raise ValueError(f"critic must be global or local, got {critic!r}")
    hist = PolicyIteration(K=[np.array(K0, float)], rho=[game.spectral_radius(K0)])
    for _ in range(iterations):
        K, data = hist.K[-1], collect(hist.K[-1])
        S = len(data.u)
        K_new, worst, values = np.zeros_like(K), 0.0, []
        for i in range(game.N):
            if critic == "global":
                z, z_next, b = (
                    data.eps.reshape(S, -1),
                    data.eps_next.reshape(S, -1),
                    game.input_direction(i),
                )
            else:
                z, z_next = data.eps[:, i], data.eps_next[:, i]
                b = game.input_direction(i)[2 * i : 2 * i + 2]
            P, res = fit_critic(z, z_next, data.U[:, i])
            values.append(P)
            K_new[i] = improved_gain(P, b, z_next, data.u[:, i], data.eps[:, i], game.R)
            worst = max(worst, res)
        hist.K.append(K_new)
        hist.P.append(np.stack(values))
        hist.rho.append(game.spectral_radius(K_new))
        hist.dK.append(float(np.max(np.abs(K_new - K))))
        hist.residual.append(worst)
    return hist
