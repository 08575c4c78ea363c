"""Chapter 9's fault diagnosis monitors, on the observer interface: the bank of unknown input
observers (9.51) and the substitute detector (Kalman innovations + GLR). Both read the IMU rates
and the commanded ON times, filtered by the first-order Padé model of the delay (9.34)-(9.36)
exactly discretised at the sample time.

    UIO j:  z+ = Φ_j z + Γ_j [u_d; y],  x̂ = z - L2_j y,  e_y,j = y - C x̂  (z(0) from x̂(0) = [y(0); 0])
    GLR:    ν_w = W (y - C x),  x+ = A_d x + B_u u_d + K ν;  s_k = Σ ν_w,
            g_k = max_{1 <= m <= M_w} ||s_k - s_{k-m}||² / (2 m)
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .base import Observer


@njit(cache=True)
def glr_statistic(sums: np.ndarray, k: int, lags: int, twice_m: np.ndarray) -> float:
    """g_k = max_{1 <= m <= lags} ||s_k - s_{k-m}||² / (2 m) over the ring ``sums`` (row
    j % size holds s_j), evaluated as numpy would (squares summed in order, then divided):
    the same bits as the array expression; 0 with no lag, NaN if a term is NaN."""
    size = sums.shape[0]
    now = sums[k % size]
    g = 0.0
    for m in range(1, lags + 1):
        past = sums[(k - m) % size]
        total = 0.0
        for i in range(now.shape[0]):
            d = now[i] - past[i]
            total += d * d
        v = total / twice_m[m - 1]
        if v != v:
            return v
        if m == 1 or v > g:
            g = v
    return g


class PadeFilter:
    """x_d+ = a x_d + b u, u_d = c x_d + d u per channel, started at the steady state of the
    first command it is given after :meth:`reset`."""

    def __init__(self, a: float, b: float, c: float, d: float) -> None:
        self.a, self.b, self.c, self.d = a, b, c, d
        self.x: np.ndarray | None = None

    def reset(self) -> None:
        self.x = None

    def __call__(self, u: np.ndarray) -> np.ndarray:
        """u_d of this sample, then the state advances."""
        if self.x is None:
            self.x = self.b / (1 - self.a) * np.asarray(u, float)
        ud = self.c * self.x + self.d * u
        self.x = self.a * self.x + self.b * u
        return ud


class UIOBank(Observer):
    """``members``: (name, Φ, Γ, L2) per UIO. Signals ``e_<name>`` (3) and ``norm_<name>``.
    The members are stepped together, as stacked matrices (one product per step for the bank)."""

    name = "uio"

    def __init__(
        self,
        members: list[tuple[str, np.ndarray, np.ndarray, np.ndarray]],
        pade: PadeFilter,
        rate_names: tuple[str, ...],
        u_names: tuple[str, ...],
    ) -> None:
        self.pade = pade
        self.reads, self.reads_u = tuple(rate_names), tuple(u_names)
        self.signal_units = {f"{k}_{m[0]}": "rad/s" for m in members for k in ("e", "norm")}
        self.n = members[0][1].shape[0]
        self._Phi = np.stack([m[1] for m in members])  # (members, n, n)
        self._Gamma = np.stack([m[2] for m in members])  # (members, n, inputs)
        self._L2 = np.stack([m[3] for m in members])  # (members, n, 3)
        self._keys = [f"{k}_{m[0]}" for m in members for k in ("e", "norm")]

    def reset(self, t0: float, y0: np.ndarray) -> None:
        x0 = np.zeros(self.n)
        x0[:3] = y0
        self.z = x0 + self._L2 @ y0  # x̂(0) = [y(0); 0]
        self.pade.reset()
        self._e, self._norms = np.zeros((len(self._Phi), 3)), np.zeros(len(self._Phi))

    def estimates(self) -> dict[str, np.ndarray]:
        return {}

    def update(self, t: float, y: np.ndarray, u: np.ndarray) -> None:
        ud = self.pade(u)
        inputs = np.concatenate([ud, y])
        e = y - (self.z[:, :3] - self._L2[:, :3] @ y)  # e_y,j = y - C x̂_j
        norms = np.sqrt(np.einsum("ij,ij->i", e, e))
        self.z = np.einsum("mij,mj->mi", self._Phi, self.z) + self._Gamma @ inputs  # (9.51)
        self._e, self._norms = e, norms

    def signals(self) -> dict[str, np.ndarray | float]:
        pairs = zip(self._e, self._norms.tolist())
        return dict(zip(self._keys, (v for pair in pairs for v in pair)))

    def write_signals(self, row: np.ndarray) -> None:
        """The row holds, member after member, e (3) then its norm."""
        block = row.reshape(-1, 4)
        block[:, :3] = self._e
        block[:, 3] = self._norms


class InnovationGLR(Observer):
    """Signals ``glr`` (the statistic g_k) and ``innovation`` (whitened, 3)."""

    name = "detector"
    signal_units = {"glr": "1", "innovation": "1"}

    def __init__(
        self,
        Ad: np.ndarray,
        Bu: np.ndarray,
        C: np.ndarray,
        K: np.ndarray,
        W: np.ndarray,
        pade: PadeFilter,
        window: int,
        rate_names: tuple[str, ...],
        u_names: tuple[str, ...],
    ) -> None:
        self.Ad, self.Bu, self.C, self.K, self.W = Ad, Bu, C, K, W
        self.pade, self.window = pade, window
        self.reads, self.reads_u = tuple(rate_names), tuple(u_names)

    def reset(self, t0: float, y0: np.ndarray) -> None:
        self.x = np.zeros(self.Ad.shape[0])
        self.x[:3] = y0
        self.sums = np.zeros((self.window + 1, 3))  # s_{k-M_w} .. s_k, a ring
        self.k, self._g, self._nu_w = 0, 0.0, np.zeros(3)
        self.pade.reset()
        self._twice_m = 2.0 * np.arange(1, self.window + 1)

    def estimates(self) -> dict[str, np.ndarray]:
        return {}

    def update(self, t: float, y: np.ndarray, u: np.ndarray) -> None:
        ud = self.pade(u)
        nu = y - self.C @ self.x
        nu_w = self.W @ nu
        self.x = self.Ad @ self.x + self.Bu @ ud + self.K @ nu
        k, size = self.k, self.window + 1
        s_k = self.sums[(k - 1) % size] + nu_w if k else nu_w
        self.sums[k % size] = s_k
        g = glr_statistic(self.sums, k, min(k, self.window), self._twice_m)  # lags 1..m exist
        self.k += 1
        self._g, self._nu_w = g, nu_w

    def signals(self) -> dict[str, np.ndarray | float]:
        return {"glr": self._g, "innovation": self._nu_w}

    def write_signals(self, row: np.ndarray) -> None:
        row[0] = self._g
        row[1:] = self._nu_w
