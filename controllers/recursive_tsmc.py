"""Chapter 5: finite-time disturbance observer (5.10)-(5.12) and recursive terminal sliding mode
control (5.5), (5.17)-(5.22) of the chained-form system, with the resolutions of chapters/ch05_mobile_robot/README.md:
fractional powers inside the differentiated surfaces replaced by the smooth odd
phi_a(x) = x (x^2 + eps^2)^((a-1)/2) (5.Er); the disturbance information (d, d', d'', s') either
the true values (``oracle``, the assumption of Theorem 2's proof) or a third-order filter of the
observer output behind a start-up gate (``filter``); the ``book`` form (5.22) (which assumes
u1 = u1d) or the ``exact`` form (5.Ex).

Sampled at Ts with the inputs held: the reference model xd (driven by the known u1d, u2d) is
integrated by RK4, the observer state z, the integrator v2 (v2' = w) and the filter by forward
Euler.

What the controller gets besides its measurement ``x = [x1, x2, x3, u1, u2]``: the chapter's
reference model (5.2) and its known drift f with the derivatives (5.Ef1)-(5.Ef2); in mode
``oracle`` also the named input ``oracle(t) = (d, d', d'')``, the true disturbance and its
derivatives that the proof of Theorem 2 assumes known. The disturbance information the law used
is recorded as the signal ``d_used``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from math import copysign
from typing import Protocol

import numpy as np

from .base import Controller

#: f, f', f'' of the known drift at (x1, x2, u1, u2, v1, v2)
Drift = Callable[[float, float, float, float, float, float], tuple[float, float, float]]
#: (d, d', d'') at t: the true disturbance, known in mode ``oracle`` only
Oracle = Callable[[float], tuple[float, float, float]]


class ReferenceModel(Protocol):
    """The reference model (5.2): state ``xd``, known inputs u1d, u2d (rows: value and first two
    derivatives), advanced over one control period by :meth:`advance`."""

    xd: np.ndarray

    def reset(self) -> None: ...
    def inputs(self, t: float) -> tuple[np.ndarray, np.ndarray]: ...
    def advance(self, t: float, h: float) -> None: ...


def sig(x: float, a: float) -> float:
    return copysign(abs(x) ** a, x) if x != 0 else 0.0


def phi(x: float, a: float, e: float) -> tuple[float, float, float]:
    """phi_a(x), phi_a'(x), phi_a''(x) of (5.Er)."""
    r = x * x + e * e
    m = (a - 1) / 2
    return (
        x * r**m,
        r ** ((a - 3) / 2) * (a * x * x + e * e),
        2 * x * r ** ((a - 5) / 2) * ((m - 1) * (a * x * x + e * e) + a * r),
    )


def sgn(x: float) -> float:
    return float(x > 0) - float(x < 0)


@dataclass(frozen=True)
class TSMCGains:
    """Book Section 4 (p3/q3 is not in the book: 3/5)."""

    k: float = field(default=10.0, metadata={"doc": "observer gain k", "minimum": 0.0})
    beta: float = field(
        default=2.0, metadata={"doc": "observer switching gain beta", "minimum": 0.0}
    )
    eps_obs: float = field(default=3.0, metadata={"doc": "observer gain epsilon", "minimum": 0.0})
    rho1: float = field(default=3.0, metadata={"doc": "rho1", "minimum": 0.0})
    rho2: float = field(default=2.0, metadata={"doc": "rho2", "minimum": 0.0})
    delta: float = field(default=5.0, metadata={"doc": "delta", "minimum": 0.0})
    mu: float = field(default=1.5, metadata={"doc": "mu", "minimum": 0.0})
    eps_reg: float = field(
        default=1e-2,
        metadata={"doc": "regularisation of sig (5.Er)", "minimum": 0.0, "exclusive": True},
    )
    mode: str = field(
        default="oracle",
        metadata={
            "doc": "oracle (true d, d', d'', s') or filter (estimate)",
            "choices": ("oracle", "filter"),
        },
    )
    obs: str = field(
        default="sign",
        metadata={"doc": "observer switching: sign or sat", "choices": ("sign", "sat")},
    )
    form: str = field(
        default="book",
        metadata={"doc": "book (5.22) or exact (5.Ex)", "choices": ("book", "exact")},
    )
    omega_f: float = field(
        default=40.0,
        metadata={"doc": "estimate filter poles (rad/s)", "minimum": 0.0, "exclusive": True},
    )
    gate: bool = field(default=True, metadata={"doc": "hold the filter until s changes sign"})
    z0_offset: float = field(default=1.5, metadata={"doc": "z(0) - x3(0)"})


P0, P1, P2, P3 = 3 / 5, 5 / 9, 5 / 7, 3 / 5


class RecursiveTSMC(Controller):
    """Commands (v1, v2); reads x = [x1, x2, x3, u1, u2]. Units follow the plant:
    dimensionless in the book benchmark, rad and m on the robot."""

    reads = ("x1", "x2", "x3", "u1", "u2")
    commands = ("v1", "v2")

    def __init__(
        self,
        gains: TSMCGains,
        Ts: float,
        reference: ReferenceModel,
        drift: Drift,
        oracle: Oracle | None,
    ) -> None:
        if gains.mode == "oracle" and oracle is None:
            raise ValueError("mode 'oracle' needs the true disturbance (the oracle input)")
        self.g, self.Ts = gains, float(Ts)
        self.reference, self.drift, self.oracle = reference, drift, oracle
        self._out: dict[str, float] = {}

    def reset(self, t0: float, y0: np.ndarray, r0: np.ndarray) -> None:
        self.reference.reset()
        self.v2 = 0.0
        self.z = float(y0[2]) + self.g.z0_offset
        self.dF = np.zeros(3)
        self.gate_open = not self.g.gate
        self._s_sign0: float | None = None

    def __call__(self, t: float, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        g, e = self.g, self.g.eps_reg
        x1, x2, x3, u1, u2 = (float(v) for v in y[:5])
        u1d, u2d = self.reference.inputs(t)
        xd = self.reference.xd
        # first channel (5.5)
        e1, e2 = x1 - xd[0], u1 - u1d[0]
        ph1 = phi(e1, 3 / 5, e)
        S = e2 + 5 * ph1[0]
        v1 = u1d[1] - 5 * sig(S, 3 / 5) - 5 * ph1[1] * e2
        v2 = self.v2
        f, f1, f2 = self.drift(x1, x2, u1, u2, v1, v2)
        fd, fd1, fd2 = self.drift(xd[0], xd[1], u1d[0], u2d[0], u1d[1], u2d[1])
        # observer (5.10)-(5.12)
        s = self.z - x3
        sw = sgn(s) if g.obs == "sign" else max(-1.0, min(1.0, s / 0.01))
        zdot = x2 * u1 - g.beta * sw - g.k * s - abs(f) * sw - g.eps_obs * sig(s, P0)
        d_hat = -g.k * s - g.beta * sw - g.eps_obs * sig(s, P0) - abs(f) * sw - f
        # disturbance information (README#g10)
        if g.mode == "oracle" and self.oracle is not None:  # given in that mode (constructor)
            d = self.oracle(t)
            D0, D1, D2 = d
            S_dot = zdot - (x2 * u1 + f + d[0])
        else:
            if self._s_sign0 is None:
                self._s_sign0 = sgn(s)
            if not self.gate_open and sgn(s) != self._s_sign0:
                self.gate_open = True
                self.dF = np.array([d_hat, 0.0, 0.0])
            if self.gate_open:
                D0, D1, D2 = self.dF
                S_dot = d_hat - self.dF[0]
            else:
                D0 = D1 = D2 = S_dot = 0.0
        # recursive surfaces (5.17)-(5.21), README#g9
        x2e, x3e = x2 - xd[1], x3 - xd[2]
        x2e1, x2e2 = u2 - u2d[0], v2 - u2d[1]
        if g.form == "book":
            x3e1 = D0 + f - fd + x2e * u1d[0]
            x3e2 = D1 + f1 - fd1 + x2e1 * u1d[0] + x2e * u1d[1]
        else:
            x3e1 = x2 * u1 - xd[1] * u1d[0] + f - fd + D0
            x3e2 = u2 * u1 + x2 * v1 + f1 + D1 - u2d[0] * u1d[0] - xd[1] * u1d[1] - fd1
        s1, s1d, s1dd = x2e + x3e, x2e1 + x3e1, x2e2 + x3e2
        q1 = phi(s1, P1, e)
        s2 = s1d + g.rho1 * q1[0]
        s2d = s1dd + g.rho1 * q1[1] * s1d
        q2 = phi(s2, P2, e)
        T1 = g.rho1 * (q1[2] * s1d**2 + q1[1] * s1dd)
        T2 = g.rho2 * q2[1] * s2d
        s3 = s + s2d + g.rho2 * q2[0]
        reach = -g.delta * s3 - g.mu * sig(s3, P3)
        if g.form == "book":
            w = (
                -2 * x2e1 * u1d[1]
                + u2d[2]
                - x2e2 * u1d[0]
                - x2e * u1d[2]
                + fd2
                - D2
                - T1
                - T2
                - f2
                - S_dot
                + reach
            )
        else:
            v1dot = 15 * sig(S, 1 / 5) - 5 * (ph1[2] * e2**2 + ph1[1] * (v1 - u1d[1])) + u1d[2]
            K = (
                -u2d[2]
                + v2 * u1
                + 2 * u2 * v1
                + x2 * v1dot
                + f2
                + D2
                - u2d[1] * u1d[0]
                - 2 * u2d[0] * u1d[1]
                - xd[1] * u1d[2]
                - fd2
            )
            w = -K - T1 - T2 - S_dot + reach
        self._out = {
            "x1e": e1,
            "x2e": x2e,
            "x3e": x3e,
            "s": s,
            "sigma1": s1,
            "sigma2": s2,
            "sigma3": s3,
            "S": S,
            "u1d": u1d[0],
            "u2d": u2d[0],
            "v1": v1,
            "v2": v2,
            "w": w,
            "d_hat": d_hat,
            "d_F": self.dF[0],
            "d_used": D0,
            "x3_dot_hat": x2 * u1 + f + D0,
        }
        # advance the controller states over [t, t + Ts]
        h = self.Ts
        self.reference.advance(t, h)
        self.z += h * zdot
        self.v2 += h * w
        if g.mode == "filter" and self.gate_open:
            wf = g.omega_f
            F = self.dF
            jerk = wf**3 * (d_hat - F[0]) - 3 * wf**2 * F[1] - 3 * wf * F[2]
            self.dF = F + h * np.array([F[1], F[2], jerk])
        return np.array([v1, v2])

    def signals(self) -> dict[str, float]:
        return self._out
