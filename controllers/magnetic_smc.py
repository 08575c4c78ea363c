"""Chapter 8: magnetic sliding-mode attitude control, baseline ([6]) and disturbance-observer
based (this chapter), one class with a ``dob`` flag.

Per sample t_k (chapters/ch08_spacecraft_attitude/README.md), with measured q, q4, ω and body field B:
    C_B = I - B Bᵀ/|B|², D_B = B Bᵀ/|B|²                                       (8.21), (8.27)
    T̂ = z + ke Jn ω_f                                                          (O-2)
    s = ω + kq q + n kq kintq ∫q + ∫Jn⁻¹ D_B u                                  (8.25)
    u_eq = -Jn kq ½(q4 ω + q × ω) + ω × Jn ω - n Jn kq kintq q [- T̂ with the DOB]  (8.23), (8.46)
    kss = 1.1 × rhs of (8.53b) (baseline, (8.54)) or 1.1 L1 |e|∞ / (L1 - √3 L2) (DOB, (8.56))
    u_reach = -kss sgn(s) - ks s,  u = u_eq + u_reach,  M_c = B × u / |B|²      (8.24), (8.20)
then forward Euler of ∫q, ∫Jn⁻¹ D_B u and the observer state
    z' = -ke z - ke² Jn ω_f + ke (ω_f × Jn ω_f) - ke C_B u_f                     (O-1)
and the exact first-order filters of ω and u with τ(t) = τ0 max(0, 1 - t/t_τ)   (8.34), (R-7).
The DOB takes over at the first sample with t_k ≥ t_switch (hard switch); before, it runs unused.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from math import exp, sqrt
from typing import Any

import numpy as np
from numba import njit

from obs_mujoco.rotations import cross

from .base import Controller

# layout of the kernel's gain vector
_G = (
    "kq",
    "kintq",
    "ks",
    "ke",
    "n",
    "Ts",
    "tau0",
    "t_tau",
    "t_switch",
    "dob",
    "kss_dob",
    "c_S",
    "c_w",
    "k_w2",
    "Jmax",
    "S",
)


@dataclass(frozen=True)
class MagneticSMCGains:
    """Table 8.1 (kq as printed; 2.5e-3 matches the table's s(t0), chapter 8 README#g1)."""

    kq: float = field(default=3.5e-3, metadata={"doc": "Kq (1/s)", "minimum": 0.0})
    kintq: float = field(default=0.75, metadata={"doc": "Kintq", "minimum": 0.0})
    ks: float = field(default=0.1, metadata={"doc": "Ks (N m s)", "minimum": 0.0})
    ke: float = field(
        default=2.7, metadata={"doc": "observer gain ke (1/s)", "minimum": 0.0, "exclusive": True}
    )
    tau0_T: float = field(
        default=1e-3, metadata={"doc": "filter τ(t0) in orbital periods", "minimum": 0.0}
    )
    tau_constant: bool = field(default=False, metadata={"doc": "keep τ = τ(t0) (variant V3)"})
    t_switch_T: float = field(
        default=0.5, metadata={"doc": "DOB switch-on time (periods)", "minimum": 0.0}
    )
    e_inf: float = field(
        default=1e-9, metadata={"doc": "|e|∞ of (8.56) (N m)", "minimum": 0.0, "exclusive": True}
    )


@njit(cache=True)
def observer_estimate(z: np.ndarray, wf: np.ndarray, Jn: np.ndarray, ke: float) -> np.ndarray:
    """T̂*_d = z + ke Jn ω_f (O-2)."""
    return z + ke * (Jn @ wf)


@njit(cache=True)
def observer_update(
    z: np.ndarray,
    wf: np.ndarray,
    uf: np.ndarray,
    CB: np.ndarray,
    Jn: np.ndarray,
    ke: float,
    Ts: float,
) -> np.ndarray:
    """Forward Euler of z' = -ke z - ke² Jn ω_f + ke (ω_f × Jn ω_f) - ke C_B u_f (O-1)."""
    Jw = Jn @ wf
    return z + Ts * (-ke * z - ke * ke * Jw + ke * cross(wf, Jw) - ke * (CB @ uf))


@njit(cache=True)
def smc_step(
    t: float, y: np.ndarray, st: np.ndarray, g: np.ndarray, Jn: np.ndarray, out: np.ndarray
) -> None:
    """One sample: writes out = [M(3), s(3), u_eq(3), u_reach(3), kss, T_hat(3), dob_on]
    and advances st = [∫q (3), ∫Jn⁻¹D_B u (3), ω_f (3), u_f (3), z (3)]."""
    kq, kintq, ks, ke, n, Ts = g[0], g[1], g[2], g[3], g[4], g[5]
    q, q4, w, B = y[0:3], y[3], y[4:7], y[7:10]
    Iq, ID, wf, uf, z = st[0:3], st[3:6], st[6:9], st[9:12], st[12:15]
    b2 = B[0] ** 2 + B[1] ** 2 + B[2] ** 2
    DB = np.outer(B, B) / b2
    CB = np.eye(3) - DB
    That = observer_estimate(z, wf, Jn, ke)
    s = w + kq * q + n * kq * kintq * Iq + ID
    dob = g[9] > 0 and t >= g[8]
    ueq = -kq * (Jn @ (0.5 * (q4 * w + cross(q, w)))) + cross(w, Jn @ w) - n * kq * kintq * (Jn @ q)
    if dob:
        ueq = ueq - That
        kss = g[10]
    else:
        wn = sqrt(w[0] ** 2 + w[1] ** 2 + w[2] ** 2)
        qn = sqrt(q[0] ** 2 + q[1] ** 2 + q[2] ** 2)
        Jmax = g[14]
        kss = 1.1 * (
            g[11] * g[15]
            + g[12] * (g[13] * wn * wn + Jmax * 0.5 * kq * wn + n * Jmax * kq * kintq * qn)
        )
    ureach = -kss * np.sign(s) - ks * s
    u = ueq + ureach
    out[0:3] = cross(B, u) / b2
    out[3:6] = s
    out[6:9] = ueq
    out[9:12] = ureach
    out[12] = kss
    out[13:16] = That
    out[16] = 1.0 if dob else 0.0
    # controller states: forward Euler, then the filters with τ(t_k)
    st[12:15] = observer_update(z, wf, uf, CB, Jn, ke, Ts)
    st[0:3] = Iq + Ts * q
    st[3:6] = ID + Ts * np.linalg.solve(Jn, DB @ u)
    tau = g[6] * max(0.0, 1.0 - t / g[7]) if g[7] > 0 else g[6]
    a = 1.0 if tau <= 0 else 1.0 - exp(-Ts / tau)
    st[6:9] = wf + a * (w - wf)
    st[9:12] = uf + a * (u - uf)


class MagneticSMC(Controller):
    """Baseline (``dob=False``) or DOB-based (``dob=True``, switch at ``t_switch_T`` periods).
    Reads the attitude quaternion (vector part, scalar part), the body rates and the body
    magnetic field; commands the three magnetorquer dipoles."""

    reads = ("q1", "q2", "q3", "q4", "w1", "w2", "w3", "B1", "B2", "B3")
    commands = ("M1", "M2", "M3")

    signal_units = {
        "s": "1/s",
        "u_eq": "N m",
        "u_reach": "N m",
        "kss": "N m",
        "T_hat": "N m",
        "dob_on": "1",
    }

    def __init__(
        self,
        inertia: Any,
        env: Any,
        bound_S: float,
        Ts: float,
        gains: MagneticSMCGains,
        dob: bool,
        tau_horizon_T: float = 3.0,
    ) -> None:
        L1, L2 = inertia.L1, inertia.L2
        self.Jn = inertia.Jn
        T = env.period
        self.events = (("DOB on", gains.t_switch_T * T),) if dob else ()
        den = L1 - sqrt(3) * L2
        values = {
            "kq": gains.kq,
            "kintq": gains.kintq,
            "ks": gains.ks,
            "ke": gains.ke,
            "n": env.n,
            "Ts": Ts,
            "tau0": gains.tau0_T * T,
            "t_tau": 0.0 if gains.tau_constant else tau_horizon_T * T,
            "t_switch": gains.t_switch_T * T,
            "dob": 1.0 if dob else 0.0,
            "kss_dob": 1.1 * L1 * gains.e_inf / den,  # (8.56)
            "c_S": sqrt(3) * (L1 + L2) / den,
            "c_w": L2 / den,  # (8.53b)
            "k_w2": L1 + (2 + inertia.dJ1_bar) * inertia.Jmax,
            "Jmax": inertia.Jmax,
            "S": bound_S,
        }
        self.g = np.array([values[k] for k in _G])
        self.kss_dob = values["kss_dob"]
        self.state = np.zeros(15)
        self.out = np.zeros(17)

    def reset(self, t0: float, y0: np.ndarray, r0: np.ndarray) -> None:
        """∫q = ∫Jn⁻¹D_B u = 0, ω_f = ω0, u_f = 0, z = -ke Jn ω0 (so T̂(0) = 0)."""
        self.state[:] = 0.0
        w0 = y0[4:7]  # w1, w2, w3 of ``reads``
        self.state[6:9] = w0
        self.state[12:15] = -self.g[3] * (self.Jn @ w0)

    def __call__(self, t: float, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        smc_step(t, y, self.state, self.g, self.Jn, self.out)
        return self.out[0:3].copy()

    def signals(self) -> dict[str, float | np.ndarray]:
        o = self.out
        return {
            "s": o[3:6],
            "u_eq": o[6:9],
            "u_reach": o[9:12],
            "kss": o[12],
            "T_hat": o[13:16],
            "dob_on": o[16],
        }

    def write_signals(self, row: np.ndarray) -> None:
        row[:] = self.out[3:17]
