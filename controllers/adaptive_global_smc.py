"""Chapter 7: adaptive global sliding mode control (eqs 7.6-7.11), with its adaptive switching
gain Γ̂ (the chapter's "disturbance observer", 7.9).

Errors e = q - qd, ė = q̇ - q̇d, r = ė + λe, z = r - r(0) e^{-βt}.

* scalar presets (P1 ``printed`` as printed, P4 ``scalar_reaching``): s = G z (7.6),
  switching vector k s G^T + Γ̂ sgn(s G^T) (7.10);
* per-joint presets (P2 ``perjoint``, P3 ``perjoint_reaching``; this project's reconstructions, README#g4):
  s = G∘z, switching vector k G∘s + Γ̂ sgn(G∘s);
* P3 and P4 use r(0) := 0 (no global term; a reaching phase).

Control (7.11), with f0 = -B0^{-1} n0:  u = n0(q, q̇) - B0(q) (-q̈d + λė + β r(0) e^{-βt} + w).

Adaptation (7.9) read with the norm the extraction lost (chapters/ch07_manipulator/README.md#g2): dΓ̂/dt = κ ‖x‖, x = s G^T or
G∘s; ``law`` = norm2 (default) / norm1 / abs (κ|s|, or κ‖s‖₂ for the per-joint presets).
Integrated by forward Euler at the control period: Γ̂_{k+1} = Γ̂_k + Ts κ ‖x_k‖; u_k uses Γ̂_k.
``sgn_eps`` > 0 replaces sgn(x) by the boundary layer x / (|x| + ε) (not in the book).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from .base import Controller

PRESETS = {  # name: (per-joint sliding variable, global term)
    "P1": (False, True),
    "P2": (True, True),
    "P3": (True, False),
    "P4": (False, False),
}
PRESET_NAMES = {
    "P1": "printed",
    "P2": "perjoint",
    "P3": "perjoint_reaching",
    "P4": "scalar_reaching",
}


@dataclass(frozen=True)
class AdaptiveGlobalSMCGains:
    """Book gains (Section 4); G is a row vector (the book's [1.5, 0.9, 1.2])."""

    preset: str = field(
        default="P1",
        metadata={
            "doc": "P1 printed | P2 perjoint | P3 perjoint_reaching | P4 scalar_reaching",
            "choices": tuple(PRESETS),
        },
    )
    lam: float = field(
        default=3.0, metadata={"doc": "λ of r = ė + λe", "minimum": 0.0, "exclusive": True}
    )
    beta: float = field(default=1.5, metadata={"doc": "β of the global term", "minimum": 0.0})
    k: float = field(default=2.5, metadata={"doc": "proportional sliding gain", "minimum": 0.0})
    kappa: float = field(default=3.0, metadata={"doc": "adaptation rate κ (7.9)", "minimum": 0.0})
    law: str = field(
        default="norm2", metadata={"doc": "norm in (7.9)", "choices": ("norm2", "norm1", "abs")}
    )
    sgn_eps: float = field(
        default=0.0, metadata={"doc": "boundary layer ε (0: pure sgn)", "minimum": 0.0}
    )
    Gamma0: float = field(default=0.0, metadata={"doc": "Γ̂(0)", "minimum": 0.0})
    G: tuple[float, ...] = field(
        default=(1.5, 0.9, 1.2),
        metadata={"doc": "the sliding surface's joint weights G (7.8) (not a setting: a vector)"},
    )


@njit(cache=True)
def sliding_law(
    e: np.ndarray,
    ed: np.ndarray,
    qdd_d: np.ndarray,
    r0: np.ndarray,
    G: np.ndarray,
    t: float,
    lam: float,
    beta: float,
    k: float,
    Gamma: float,
    eps: float,
    per_joint: bool,
    law: int,
    G_norm: float,
) -> tuple[np.ndarray, np.ndarray, float]:
    """v of u = n0 - B0 v (7.11), the sliding variable and the adaptation rate of (7.9);
    law: 0 norm2, 1 norm1, 2 abs."""
    decay = np.exp(-beta * t)
    z = ed + lam * e - r0 * decay
    if per_joint:
        s = G * z
        x = G * s
        rate = np.sqrt(x @ x) if law == 0 else (np.abs(x).sum() if law == 1 else np.sqrt(s @ s))
    else:
        s = np.full(1, (G * z).sum())
        x = s[0] * G
        rate = abs(s[0]) * G_norm
    sw = np.sign(x) if eps == 0 else x / (np.abs(x) + eps)
    vcmd = -qdd_d + lam * ed + beta * r0 * decay + (k * x + Gamma * sw)
    return vcmd, s, rate


class AdaptiveGlobalSMC(Controller):
    """The chapter's controller; B0 and n0 come from the nominal model (formula or Pinocchio)."""

    signal_units = {"s": "rad/s", "Gamma_hat": "rad/s^2", "e": "rad", "e_dot": "rad/s"}

    def __init__(
        self,
        B0: Callable[[np.ndarray], np.ndarray],
        n0: Callable[[np.ndarray, np.ndarray], np.ndarray],
        q_names: tuple[str, ...],
        v_names: tuple[str, ...],
        u_names: tuple[str, ...],
        Ts: float,
        gains: AdaptiveGlobalSMCGains,
    ) -> None:
        self.B0, self.n0 = B0, n0
        self.reads, self.commands = tuple(q_names) + tuple(v_names), tuple(u_names)
        self.Ts = float(Ts)
        self.gains = gains
        self.G = np.asarray(gains.G, dtype=float)
        self.per_joint, self.global_term = PRESETS[gains.preset]
        self._G_norm = {
            "norm2": float(np.linalg.norm(self.G)),  # ‖s G^T‖ = |s| ‖G‖
            "norm1": float(np.abs(self.G).sum()),
            "abs": 1.0,
        }[gains.law]
        n = self.n = len(q_names)
        self.r0 = np.zeros(n)
        self.Gamma_hat = gains.Gamma0
        self._s: float | np.ndarray = np.zeros(n) if self.per_joint else 0.0
        self._Gamma_used = gains.Gamma0
        self._e, self._ed = np.zeros(n), np.zeros(n)
        self._s_end = n if self.per_joint else 1  # the row: s, Γ̂, e, ė

    def reset(self, t0: float, y0: np.ndarray, r0: np.ndarray) -> None:
        """Store r(0) from the first measurement (P3/P4: r(0) = 0) and set Γ̂ = Γ̂(0)."""
        e = y0[: self.n] - r0[0]
        ed = y0[self.n :] - r0[1]
        self.r0 = ed + self.gains.lam * e if self.global_term else np.zeros(len(e))
        self.Gamma_hat = self.gains.Gamma0

    def __call__(self, t: float, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        g = self.gains
        q, v = y[: self.n], y[self.n :]
        e, ed = q - r[0], v - r[1]
        vcmd, s, rate = sliding_law(
            e,
            ed,
            r[2],
            self.r0,
            self.G,
            t,
            g.lam,
            g.beta,
            g.k,
            self.Gamma_hat,
            g.sgn_eps,
            self.per_joint,
            ("norm2", "norm1", "abs").index(g.law),
            self._G_norm,
        )
        u = self.n0(q, v) - self.B0(q) @ vcmd  # (7.11)
        self._s = s if self.per_joint else float(s[0])
        self._e, self._ed = e, ed
        self._Gamma_used = self.Gamma_hat
        self.Gamma_hat = self.Gamma_hat + self.Ts * g.kappa * rate  # (7.9), forward Euler
        return u

    def signals(self) -> dict[str, float | np.ndarray]:
        return {"s": self._s, "Gamma_hat": self._Gamma_used, "e": self._e, "e_dot": self._ed}

    def write_signals(self, row: np.ndarray) -> None:
        a = self._s_end
        row[:a] = self._s
        row[a] = self._Gamma_used
        row[a + 1 : a + 1 + self.n] = self._e
        row[a + 1 + self.n :] = self._ed
