"""Chapter 3 (results section lost; the DG network is this project's reconstruction, see
README.md#g1): distributed generation units on a directed graph synchronising to a leader.

    x_i(k+1) = A x_i(k) + B_i u_i(k) + B_d w_i(k),   y_i(k) = x_i(k) + v_i(k)       (3.1)-(3.2)
    x_0(k+1) = A x_0(k)                                                           (3.3)
    eps_i = sum_j e_ij (x_j - x_i) + g_i (x_0 - x_i)                              (3.4)

Each unit's state is its terminal-voltage phasor (alpha, beta) in per unit, sampled at
Ts = 0.1 / (2 pi 50) s, so that A rotates it by 0.1 rad per sample (50 Hz); the leader is the
reference voltage wave. Functions take unit states with a leading batch axis (episodes) or not.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import cos, pi, sin

import numpy as np

THETA = 0.1  # rad per sample
F0 = 50.0  # Hz
TS = THETA / (2 * pi * F0)  # s (3.1831e-4)
X0_DEMO = ((0.2, -0.5), (-0.6, 0.3), (0.5, 0.5), (-0.3, -0.8), (0.8, -0.2))


def rotation(theta: float) -> np.ndarray:
    """The drift of (3.1): the phasor turned by ``theta`` rad per sample."""
    return np.array([[cos(theta), sin(theta)], [-sin(theta), cos(theta)]])


@dataclass(frozen=True)
class DGNetwork:
    """Five heterogeneous units, edges (i, j) meaning unit i receives from unit j, unit 1 pinned
    to the leader; cost weights Q_ii = I, R_ii = 1, R_ij = 0.1 (3.6). All values reconstructed."""

    B: tuple[tuple[float, float], ...] = (
        (0.20, 0.10),
        (0.25, 0.05),
        (0.15, 0.20),
        (0.30, 0.15),
        (0.10, 0.25),
    )
    edges: tuple[tuple[int, int], ...] = ((1, 2), (2, 1), (3, 2), (4, 3), (5, 4), (5, 1))
    pinning: tuple[float, ...] = (1.0, 0.0, 0.0, 0.0, 0.0)
    sigma_w: float = 0.01  # pu, load-current noise on the beta channel
    sigma_v: float = 0.01  # pu, measurement noise on both channels
    Q: float = 1.0
    R: float = 1.0
    R_cross: float = 0.1

    @property
    def N(self) -> int:
        return len(self.B)

    @property
    def A(self) -> np.ndarray:
        return rotation(THETA)

    @property
    def Bmat(self) -> np.ndarray:
        return np.array(self.B)

    @property
    def Bd(self) -> np.ndarray:
        return np.array([0.0, 1.0])

    @property
    def E(self) -> np.ndarray:
        """Adjacency e_ij (row i listens to column j)."""
        E = np.zeros((self.N, self.N))
        for i, j in self.edges:
            E[i - 1, j - 1] = 1.0
        return E

    @property
    def g(self) -> np.ndarray:
        return np.array(self.pinning)

    @property
    def d(self) -> np.ndarray:
        return self.E.sum(axis=1)

    def neighbours(self, i: int) -> list[int]:
        """0-based in-neighbours of 0-based unit i."""
        return [int(j) for j in np.nonzero(self.E[i])[0]]

    def step(self, X: np.ndarray, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        """(3.1) for all units: X (..., N, 2), u and w (..., N)."""
        return X @ self.A.T + u[..., None] * self.Bmat + w[..., None] * self.Bd

    def errors(self, X: np.ndarray, x0: np.ndarray) -> np.ndarray:
        """(3.4) for all units, X (..., N, 2), x0 (..., 2): eps (..., N, 2)."""
        g = self.g[:, None]
        return self.E @ X - self.d[:, None] * X + g * (x0[..., None, :] - X)

    def closed_loop(self, K: np.ndarray) -> np.ndarray:
        """M(K) of the stacked noise-free errors under u_i = K_i eps_i (K: N x 2):
        M_ii = A - (d_i + g_i) B_i K_i, M_ij = e_ij B_j K_j."""
        N, B, E, dg = self.N, self.Bmat, self.E, self.d + self.g
        M = np.zeros((2 * N, 2 * N))
        for i in range(N):
            M[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] = self.A - dg[i] * np.outer(B[i], K[i])
            for j in range(N):
                if E[i, j]:
                    M[2 * i : 2 * i + 2, 2 * j : 2 * j + 2] = E[i, j] * np.outer(B[j], K[j])
        return M

    def spectral_radius(self, K: np.ndarray) -> float:
        """rho(M(K)); the policies are admissible when it is below 1."""
        return float(np.max(np.abs(np.linalg.eigvals(self.closed_loop(K)))))

    def input_direction(self, i: int) -> np.ndarray:
        """b_i = d eps(k+1) / d u_i(k), stacked (2N,): -(d_i + g_i) B_i in block i, e_ji B_i in
        the block of every unit j that listens to i."""
        out = np.zeros(2 * self.N)
        out[2 * i : 2 * i + 2] = -(self.d[i] + self.g[i]) * self.Bmat[i]
        for j in range(self.N):
            out[2 * j : 2 * j + 2] += self.E[j, i] * self.Bmat[i]
        return out

    def stage_cost(self, eps: np.ndarray, u: np.ndarray) -> np.ndarray:
        """U_i = 1/2 (eps_i' Q eps_i + R u_i^2 + sum_{j in N_i} R_ij u_j^2) (3.6) for every unit:
        eps (..., N, 2), u (..., N) -> (..., N)."""
        cross = (u**2) @ self.E.T
        return 0.5 * (self.Q * np.sum(eps**2, axis=-1) + self.R * u**2 + self.R_cross * cross)

    def initial_gains(self, kappa0: float = 2.0) -> np.ndarray:
        """Admissible initial policies K_i = kappa0 B_i' / (d_i + g_i)."""
        return kappa0 * self.Bmat / (self.d + self.g)[:, None]


def leader(t: float) -> np.ndarray:
    """x_0(t) = A^k x_0(0) with k = t / Ts and x_0(0) = [1, 0]: [cos wt, -sin wt], w = 2 pi 50."""
    w = 2 * pi * F0
    return np.array([[cos(w * t), -sin(w * t)]])
