"""Chapter 6: composite control tau = tau_s + tau_f of the two-link flexible arm (6.15).

Slow subsystem: NDO-based sliding-mode control (6.26)-(6.29), with the nonlinear disturbance
observer of Yang-Li-Yu for the kinematic (unmatched) disturbance theta' = omega + d:
    p' = -n p - n (n theta + omega_theta),  dhat = p + n theta                         (6.26)
    e1 = theta - theta_d,  e2 = omega_theta - theta_d',  s = e2 + k e1 + dhat           (6.27)-(6.28)
    tau_s = Hbar_r + D_r omega_theta + Bbar_r (theta_d'' - k e2 - k dhat - rho tanh(s))  (6.29)
Fast subsystem: backstepping about the quasi-steady deflection (6.16), corrected (chapters/ch06_flexible_arm/README.md#g18):
    delta_bar = K_f^-1 (-Mbar_fr a_s - Hbar_f),  z1 = delta - delta_bar
    w = Hbar22 K_f z1 - (R1 R2 [+1, law "exact"] / eps) z1 - ((R1 + R2) / sqrt(eps)) omega_delta
    tau_f = (Hbar21^T W Hbar21)^-1 Hbar21^T W w, W = Hbar22^-1 (least squares in the kinetic
    energy metric, README#g19; the plain inverse when square), or pinv(Hbar21) w.
Everything nominal is evaluated at the rigid configuration (delta = 0, omega_delta = 0) from the
Pinocchio model; eps = 1 / lambda_min(Hbar22 K_f) at theta = 0 (README#g11) unless given.
The NDO is discretised exactly for its input held over the control period.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from math import exp, sqrt
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from .base import Controller

if TYPE_CHECKING:
    from obs_mujoco.nominal import NominalModel


@dataclass(frozen=True)
class CompositeGains:
    """Book gains (Sec. 5): k = n = rho = 10, R1b = R2b = 10."""

    k: float = field(default=10.0, metadata={"doc": "sliding gain k", "minimum": 0.0})
    rho: float = field(default=10.0, metadata={"doc": "switching gain rho (tanh)", "minimum": 0.0})
    n_obs: float = field(
        default=10.0, metadata={"doc": "NDO gain n", "minimum": 0.0, "exclusive": True}
    )
    R1: float = field(default=10.0, metadata={"doc": "backstepping gain R1b", "minimum": 0.0})
    R2: float = field(default=10.0, metadata={"doc": "backstepping gain R2b", "minimum": 0.0})
    eps: float = field(
        default=0.0, metadata={"doc": "time-scale eps (0: auto by eps_rule)", "minimum": 0.0}
    )
    eps_rule: str = field(
        default="modal",
        metadata={
            "doc": "auto eps: modal = 1/lambda_min(Hbar22 K_f), joint = 1/min k_ij (literal)",
            "choices": ("modal", "joint"),
        },
    )
    fast: bool = field(default=True, metadata={"doc": "fast (backstepping) part on"})
    fast_law: str = field(
        default="book",
        metadata={"doc": "book (6.61) or exact (+e1f)", "choices": ("book", "exact")},
    )
    fast_inverse: str = field(
        default="energy_lsq",
        metadata={"doc": "inverse of the non-square Hbar21", "choices": ("energy_lsq", "pinv")},
    )
    quasi_steady: bool = field(
        default=True, metadata={"doc": "use delta_bar (off: ablation, README#g13)"}
    )


@njit(cache=True)
def composite_step(
    q: np.ndarray,
    v: np.ndarray,
    M: np.ndarray,
    h: np.ndarray,
    ref: np.ndarray,
    p: np.ndarray,
    joints: np.ndarray,
    arm: np.ndarray,
    g: np.ndarray,
    out: np.ndarray,
) -> None:
    """joints = [rigid (2), flexible (nf)] indices of q; arm = [K_f (nf), D_r (2)];
    g = [k, rho, n, R1, R2, eps, fast, exact, energy, quasi_steady, decay];
    out = [tau (2), tau_s (2), tau_f (2), dhat (2), e1 (2), s (2), delta_bar (nf), z1 (nf)];
    then the NDO state p advanced over the period (6.26), in place."""
    k, rho, n = g[0], g[1], g[2]
    nf = len(joints) - 2
    r, f = joints[:2], joints[2:]
    K_f, D_r = arm[:nf], arm[nf:]
    theta = np.array([q[r[0]], q[r[1]]])
    omega_t = np.array([v[r[0]], v[r[1]]])
    delta = np.empty(nf)
    omega_d = np.empty(nf)
    for i in range(nf):
        delta[i] = q[f[i]]
        omega_d[i] = v[f[i]]
    H = np.linalg.inv(M)
    Mrr = np.empty((2, 2))
    Mfr = np.empty((nf, 2))
    H21 = np.empty((nf, 2))
    H22 = np.empty((nf, nf))
    for i in range(2):
        for j in range(2):
            Mrr[i, j] = M[r[i], r[j]]
    for i in range(nf):
        for j in range(2):
            Mfr[i, j] = M[f[i], r[j]]
            H21[i, j] = H[f[i], r[j]]
        for j in range(nf):
            H22[i, j] = H[f[i], f[j]]
    dhat = p + n * theta
    e1 = theta - ref[0]
    e2 = omega_t - ref[1]
    s = e2 + k * e1 + dhat
    a_s = ref[2] - k * e2 - k * dhat - rho * np.tanh(s)
    Hr = np.array([h[r[0]], h[r[1]]])
    Hf = np.empty(nf)
    for i in range(nf):
        Hf[i] = h[f[i]]
    tau_s = Hr + D_r * omega_t + Mrr @ a_s
    delta_bar = (-(Mfr @ a_s) - Hf) / K_f if g[9] > 0 else np.zeros(nf)
    z1 = delta - delta_bar
    tau_f = np.zeros(2)
    if g[6] > 0:
        eps = g[5]
        gain = (g[3] * g[4] + (1.0 if g[7] > 0 else 0.0)) / eps
        w = H22 @ (K_f * z1) - gain * z1 - ((g[3] + g[4]) / sqrt(eps)) * omega_d
        if g[8] > 0:
            W = np.linalg.inv(H22)
            A = H21.T @ W @ H21
            tau_f = np.linalg.solve(A, H21.T @ (W @ w))
        else:
            tau_f = np.linalg.pinv(H21) @ w
    out[0:2] = tau_s + tau_f
    out[2:4] = tau_s
    out[4:6] = tau_f
    out[6:8] = dhat
    out[8:10] = e1
    out[10:12] = s
    out[12 : 12 + nf] = delta_bar
    out[12 + nf : 12 + 2 * nf] = z1
    decay = g[10]
    p[:] = decay * p + (1 - decay) * (-(n * theta + omega_t))  # (6.26), exact for the hold


class CompositeFlexibleControl(Controller):
    """NDO-SMC (slow) + backstepping (fast) on the lumped flexible arm."""

    signal_units = {
        "tau_s": "N*m",
        "tau_f": "N*m",
        "d_hat": "rad/s",
        "e": "rad",
        "s": "rad/s",
        "delta_bar": "rad",
        "z1": "rad",
        "eps": "1",
    }

    def __init__(
        self,
        nominal: NominalModel,
        rigid: np.ndarray,
        flexible: np.ndarray,
        K_f: np.ndarray,
        D_r: np.ndarray,
        q_names: tuple[str, ...],
        v_names: tuple[str, ...],
        u_names: tuple[str, ...],
        Ts: float,
        gains: CompositeGains,
    ) -> None:
        """``q_names``, ``v_names``: every joint's position and rate signal in the nominal
        model's order; ``rigid``, ``flexible``: positions of the hub and spring joints in it."""
        self.nominal = nominal
        self.r, self.f = np.asarray(rigid), np.asarray(flexible)
        self.K_f, self.D_r = np.asarray(K_f, float), np.asarray(D_r, float)
        self.reads, self.commands = tuple(q_names) + tuple(v_names), tuple(u_names)
        self.n = len(q_names)
        self.gains = gains
        self.eps = gains.eps if gains.eps > 0 else self.auto_eps(gains.eps_rule)
        self.g = np.array(
            [
                gains.k,
                gains.rho,
                gains.n_obs,
                gains.R1,
                gains.R2,
                self.eps,
                float(gains.fast),
                float(gains.fast_law == "exact"),
                float(gains.fast_inverse == "energy_lsq"),
                float(gains.quasi_steady),
                exp(-gains.n_obs * Ts),
            ]
        )
        self._joints = np.concatenate((self.r, self.f)).astype(np.int64)
        self._arm = np.concatenate((self.K_f, self.D_r))
        self._rigid = np.zeros(self.n)
        self._rigid[self.r] = 1.0
        self.p = np.zeros(2)
        self.out = np.zeros(12 + 2 * len(self.f))

    def auto_eps(self, rule: str) -> float:
        """eps = 1/K_m: the smallest modal stiffness lambda_min(Hbar22 K_f) at theta = 0
        or the smallest joint stiffness (the literal reading, README#g11)."""
        if rule == "joint":
            return 1.0 / float(np.min(self.K_f))
        H = np.linalg.inv(self.nominal.M(np.zeros(self.nominal.nv)))
        lam = np.linalg.eigvals(H[np.ix_(self.f, self.f)] @ np.diag(self.K_f)).real
        return 1.0 / float(np.min(lam))

    def reset(self, t0: float, y0: np.ndarray, r0: np.ndarray) -> None:
        """p(0) = -n theta(0), so that dhat(0) = 0."""
        self.p = -self.gains.n_obs * y0[: self.n][self.r]

    def __call__(self, t: float, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        q, v = y[: self.n], y[self.n :]
        # the rigid configuration: flexible coordinates set to +0.0 (the + 0.0 turns -0.0 to 0.0)
        qbar, vbar = q * self._rigid + 0.0, v * self._rigid + 0.0
        M = self.nominal.M(qbar)
        h = self.nominal.bias(qbar, vbar)
        composite_step(q, v, M, h, r, self.p, self._joints, self._arm, self.g, self.out)
        return self.out[0:2].copy()

    def signals(self) -> dict[str, float | np.ndarray]:
        o, nf = self.out, len(self.f)
        return {
            "tau_s": o[2:4],
            "tau_f": o[4:6],
            "d_hat": o[6:8],
            "e": o[8:10],
            "s": o[10:12],
            "delta_bar": o[12 : 12 + nf],
            "z1": o[12 + nf : 12 + 2 * nf],
            "eps": self.eps,
        }

    def write_signals(self, row: np.ndarray) -> None:
        row[:-1] = self.out[2:]
        row[-1] = self.eps
