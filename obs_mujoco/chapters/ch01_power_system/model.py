"""Chapter 1's plants (README.md beside this file): the two-state example and the three-machine
power system, both rebuilt because the book's pages are lost (README#g1).

Two-state example (R1.1)-(R1.3), exactly cubic:
    x1' = a x1 + x2 + x1 x2 - x1 (x1² + x2²),   x2' = -x1 - x2 + x1² - x2 (x1² + x2²) + u,   y = x1

Three-machine system, machine 3 an infinite bus, flux-decay model (R1.8)-(R1.11) in deviations
X = [Δδ1, Δω1, ΔE'1, Δδ2, Δω2, ΔE'2] from the operating point:
    Δδi' = Δωi,   Δωi' = -(Di / 2Hi) Δωi + (ω0 / 2Hi) (Pmi - Pei),
    E'qi' = (Efi - Eqi) / T'd0i,   Eqi = E'qi + (xdi - x'di) Idi,   Efi = Efi0 + kci ui,
    Pei = E'qi Iqi,   Iqi = Σj E'qj Bij sin(δi - δj),   Idi = -Σj E'qj Bij cos(δi - δj)
with B the Kron-reduced network susceptance. The plant integrates this trigonometric field; the
cubic Taylor model (the book's "polynomial model") serves only observers, controllers and LMIs.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
from numba import njit
from scipy.optimize import fsolve

from ...plants.rk4 import rk4_steps
from ...synthesis.kronecker import polynomial_field, symmetric_coefficients
from ...synthesis.polynomial import PolySystem, decentralized, isolated
from ...synthesis.taylor import Truncated, kronecker_coefficients

STATE_NAMES = ("d_delta1", "d_omega1", "d_Eq1", "d_delta2", "d_omega2", "d_Eq2")
STATE_UNITS = ("rad", "rad/s", "pu") * 2
#: the two machines' state indices in X
PARTS = (np.arange(3), np.arange(3, 6))


def two_state_system(a: float) -> PolySystem:
    """(R1.1)-(R1.3) in Kronecker form (basis (x1², x1x2, x2²), (x1³, x1²x2, x1x2², x2³))."""
    A1 = np.array([[a, 1.0], [-1.0, -1.0]])
    A2 = symmetric_coefficients(np.array([[0.0, 1, 0], [1, 0, 0]]), 2, 2)
    A3 = symmetric_coefficients(np.array([[-1.0, 0, -1, 0], [0, -1, 0, -1]]), 2, 3)
    return PolySystem((A1, A2, A3), np.array([[0.0], [1.0]]), np.array([[1.0, 0.0]]))


@njit(cache=True)
def two_state_rhs(t: float, x: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
    """The plant's x' = f(x) + B u, p = [a] (the polynomial is exact)."""
    x1, x2 = x[0], x[1]
    r2 = x1 * x1 + x2 * x2
    return np.array([p[0] * x1 + x2 + x1 * x2 - x1 * r2, -x1 - x2 + x1 * x1 - x2 * r2 + u[0]])


@njit(cache=True)
def two_state_steps(
    t0: float, x: np.ndarray, u: np.ndarray, p: np.ndarray, h: float, n: int
) -> np.ndarray:
    """``n`` RK4 steps of :func:`two_state_rhs` (cached machine code)."""
    return rk4_steps(two_state_rhs, t0, x, u, p, h, n, -1, -1)


@njit(cache=True)
def power_rhs(t: float, X: np.ndarray, u: np.ndarray, p: np.ndarray) -> np.ndarray:
    """X' of the trigonometric model (R1.8)-(R1.11) in deviations; p from
    :meth:`ThreeMachine.parameters`."""
    B = p[0:6].reshape(2, 3)
    delta = np.array([p[6] + X[0], p[7] + X[3], 0.0])
    Eq = np.array([p[8] + X[2], p[9] + X[5], p[25]])
    out = np.empty(6)
    for i in range(2):
        Iq, Id = 0.0, 0.0
        for j in range(3):
            Iq += Eq[j] * B[i, j] * np.sin(delta[i] - delta[j])
            Id -= Eq[j] * B[i, j] * np.cos(delta[i] - delta[j])
        H, D, Td0, kc, xdd = p[14 + i], p[16 + i], p[18 + i], p[20 + i], p[22 + i]
        out[3 * i] = X[3 * i + 1]
        out[3 * i + 1] = -(D / (2 * H)) * X[3 * i + 1] + (p[24] / (2 * H)) * (
            p[10 + i] - Eq[i] * Iq
        )
        out[3 * i + 2] = (p[12 + i] + kc * u[i] - (Eq[i] + xdd * Id)) / Td0
    return out


@njit(cache=True)
def power_steps(
    t0: float, X: np.ndarray, u: np.ndarray, p: np.ndarray, h: float, n: int
) -> np.ndarray:
    """``n`` RK4 steps of :func:`power_rhs` (cached machine code)."""
    return rk4_steps(power_rhs, t0, X, u, p, h, n, -1, -1)


@dataclass(frozen=True)
class Machine:
    """One generator's data (substitute benchmark, README#g1), per unit / seconds."""

    xd: float
    xd1: float  # x'_d
    xT: float
    H: float
    D: float
    Td0: float  # T'_d0
    kc: float
    Pm: float  # operating point (this project's choice)
    Eq0: float  # operating point (this project's choice)


@dataclass(frozen=True)
class ThreeMachine:
    """Two controlled machines against an infinite bus (README#model)."""

    m1: Machine = Machine(1.863, 0.257, 0.129, 4.0, 5.0, 6.9, 1.0, 0.90, 1.10)
    m2: Machine = Machine(2.36, 0.319, 0.11, 5.1, 3.0, 7.96, 1.0, 0.80, 1.10)
    x12: float = 0.55
    x13: float = 0.53
    x23: float = 0.60
    omega0: float = 2 * np.pi * 50
    Vs: float = 1.0
    machines: tuple[Machine, Machine] = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "machines", (self.m1, self.m2))

    @cached_property
    def susceptance(self) -> np.ndarray:
        """B (3 × 3, order int1, int2, bus3): the lossless 5-node network (int1, int2, bus1,
        bus2, bus3) Kron-reduced onto the internal nodes and the infinite bus."""
        branches = (
            (0, 2, self.m1.xd1 + self.m1.xT),
            (1, 3, self.m2.xd1 + self.m2.xT),
            (2, 3, self.x12),
            (2, 4, self.x13),
            (3, 4, self.x23),
        )
        Bf = np.zeros((5, 5))
        for a, b, x in branches:
            Bf[a, a] -= 1 / x
            Bf[b, b] -= 1 / x
            Bf[a, b] += 1 / x
            Bf[b, a] += 1 / x
        keep, drop = [0, 1, 4], [2, 3]
        Br = Bf[np.ix_(keep, keep)] - Bf[np.ix_(keep, drop)] @ np.linalg.solve(
            Bf[np.ix_(drop, drop)], Bf[np.ix_(drop, keep)]
        )
        return (Br + Br.T) / 2  # symmetric exactly, not only to rounding

    def currents(self, delta: np.ndarray, Eq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(Iq, Id) of machines 1, 2 (R1.11); delta, Eq of shape (2,) or (N, 2)."""
        B = self.susceptance
        d = np.concatenate([delta, np.zeros(delta.shape[:-1] + (1,))], axis=-1)
        E = np.concatenate([Eq, np.full(Eq.shape[:-1] + (1,), self.Vs)], axis=-1)
        diff = d[..., :2, None] - d[..., None, :]
        Iq = np.sum(E[..., None, :] * B[:2] * np.sin(diff), axis=-1)
        Id = -np.sum(E[..., None, :] * B[:2] * np.cos(diff), axis=-1)
        return Iq, Id

    @cached_property
    def operating_point(self) -> dict[str, np.ndarray]:
        """δ0 with Pe(δ0) = Pm at E'q = E'q0 (fsolve from 1 rad), Id0 and Ef0 = E'q0 +
        (xd - x'd) Id0."""
        Eq0 = np.array([m.Eq0 for m in self.machines])
        Pm = np.array([m.Pm for m in self.machines])
        delta0 = fsolve(lambda d: Eq0 * self.currents(d, Eq0)[0] - Pm, np.ones(2), xtol=1e-14)
        _, Id0 = self.currents(delta0, Eq0)
        xdd = np.array([m.xd - m.xd1 for m in self.machines])
        return {"delta0": delta0, "Eq0": Eq0, "Pm": Pm, "Id0": Id0, "Ef0": Eq0 + xdd * Id0}

    def parameters(self) -> np.ndarray:
        """The parameter array of :func:`power_rhs`: B rows 1-2, δ0, E'q0, Pm, Ef0, H, D,
        T'd0, kc, xd - x'd (machines 1, 2), ω0, Vs."""
        op = self.operating_point
        per = [np.array([getattr(m, a) for m in self.machines]) for a in ("H", "D", "Td0", "kc")]
        xdd = np.array([m.xd - m.xd1 for m in self.machines])
        return np.concatenate(
            [
                self.susceptance[:2].ravel(),
                op["delta0"],
                op["Eq0"],
                op["Pm"],
                op["Ef0"],
                *per,
                xdd,
                [self.omega0, self.Vs],
            ]
        )

    @cached_property
    def input_matrix(self) -> np.ndarray:
        """B of the polynomial model: ∂(ΔE'i')/∂ui = kci / T'd0i."""
        B = np.zeros((6, 2))
        B[2, 0] = self.m1.kc / self.m1.Td0
        B[5, 1] = self.m2.kc / self.m2.Td0
        return B

    @cached_property
    def taylor_rows(self) -> list[Truncated]:
        """The six rows of the field at u = 0 expanded to total degree 3 in the deviations
        (the book's polynomial model, README#polynomial-model)."""
        op, Bn = self.operating_point, self.susceptance
        var = [Truncated.variable(6, 3, i) for i in range(6)]
        delta: tuple[Any, ...] = (var[0], var[3], None)  # the infinite bus has no angle
        Eq = (op["Eq0"][0] + var[2], op["Eq0"][1] + var[5], self.Vs)
        d0 = (op["delta0"][0], op["delta0"][1], 0.0)
        rows: list[Any] = [None] * 6  # each row a Truncated, filled below
        for i, (m, (di, wi, ei)) in enumerate(zip(self.machines, ((0, 1, 2), (3, 4, 5)))):
            Iq = Truncated.constant(6, 3, 0.0)
            Id = Truncated.constant(6, 3, 0.0)
            for j in range(3):
                xi = delta[i] - delta[j] if delta[j] is not None else delta[i]
                c = d0[i] - d0[j]
                if i == j:
                    Id = Id - Eq[j] * Bn[i, j]
                    continue
                Iq = Iq + Eq[j] * Bn[i, j] * xi.sin_at(c)
                Id = Id - Eq[j] * Bn[i, j] * xi.cos_at(c)
            rows[di] = var[wi]
            rows[wi] = -(m.D / (2 * m.H)) * var[wi] + (self.omega0 / (2 * m.H)) * (
                m.Pm - Eq[i] * Iq
            )
            rows[ei] = (op["Ef0"][i] - (Eq[i] + (m.xd - m.xd1) * Id)) * (1 / m.Td0)
        return rows

    @cached_property
    def polynomial(self) -> PolySystem:
        """(1.4) of the power system: A1, A2, A3 (symmetric), B, C = blkdiag([1,0,0], [1,0,0])."""
        A = tuple(kronecker_coefficients(self.taylor_rows, k) for k in (1, 2, 3))
        C = np.zeros((2, 6))
        C[0, 0] = C[1, 3] = 1.0
        return PolySystem(A, self.input_matrix, C)

    @cached_property
    def decentralized_model(self) -> tuple[np.ndarray, ...]:
        """A_k^D (R1.7): each machine's own terms only (what its local observer knows)."""
        return tuple(
            decentralized(Ak, list(PARTS), k) for k, Ak in enumerate(self.polynomial.A, start=1)
        )

    def isolated_model(self, i: int) -> tuple[np.ndarray, ...]:
        """A_k^{(ii)} (R1.5) of machine i (0 or 1)."""
        return tuple(isolated(Ak, PARTS[i], k) for k, Ak in enumerate(self.polynomial.A, 1))


def taylor_relative_error(p: ThreeMachine, X: np.ndarray) -> np.ndarray:
    """||f_poly(X) - f(X)|| / ||f(X)|| at u = 0 for each row of X (deviations)."""
    params, u = p.parameters(), np.zeros(2)
    f = np.array([power_rhs(0.0, x, u, params) for x in X])
    fp = polynomial_field(list(p.polynomial.A), X)
    return np.linalg.norm(fp - f, axis=1) / np.linalg.norm(f, axis=1)


def random_deviations(n: int, seed: int = 0) -> np.ndarray:
    """Deviations of size (0.05 rad, 0.25 rad/s, 0.01 pu) per machine, normal."""
    scale = np.array([0.05, 0.25, 0.01] * 2)
    return np.random.default_rng(seed).normal(size=(n, 6)) * scale
