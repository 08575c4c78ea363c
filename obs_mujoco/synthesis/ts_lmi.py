"""LMI syntheses for Takagi-Sugeno systems x' = Σ h_i(z) (A_i x + B_i u + D_i d) (book chapter 2,
Sections 3.1-3.4), on cvxpy with CLARABEL first and SCS as fallback.

The LMI region S(α, r, θ) is the half-plane Re λ < -α, the disk |λ| < r and the cone
|Im λ| < -Re λ tan θ (damping above cos θ). ``F ≺ 0`` is imposed as ``F ⪯ -1e-7 I``.

* :func:`pdc_design`: PDC state feedback u = -Σ h_j K_j x in X-form (X = P⁻¹, M_j = K_j X): on the
  ``region_pairs`` the attenuation (2.30) with the disk and cone of (2.27) (the mixed (2.31)), on the
  ``stable_pairs`` the stability (2.26) with α = 0; minimises Γ = γ².
* :func:`observer_design`: TS observer gains in P-form (N_j = P L_j): with an unmeasurable premise
  the ISS margin (2.43) on every (i, j) pair and the region (2.37) for j = i; with a measurable one
  the region (2.36)-(2.37) for every rule, optionally with the error attenuation (2.38).
* both follow the gain optimisation of Section 3.4 (reconstructed, README#g15 of chapter 2): a
  second solve at the attained Γ (within 1 %) minimising Σ |M_j|² (or Σ |N_j|²), normalised by
  its value at the first solution; the gains are verified a posteriori (every pole in its region)
  and the first solution kept when the second fails verification.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from math import cos, sin
from typing import TYPE_CHECKING

import numpy as np

from ..errors import SynthesisInfeasible
from ..lazy import lazy_import
from .lmi import solve

if TYPE_CHECKING:
    import cvxpy as cp
else:
    cp = lazy_import("cvxpy")  # loaded at the first synthesis

EPS = 1e-7


@dataclass(frozen=True)
class Region:
    """S(α, r, θ), θ = arccos(D)."""

    alpha: float
    r: float
    D: float

    @property
    def theta(self) -> float:
        return float(np.arccos(self.D))

    def contains(self, lam: np.ndarray, tol: float = 1e-6) -> bool:
        lam = np.asarray(lam)
        return bool(
            np.all(lam.real <= -self.alpha + tol)
            and np.all(np.abs(lam) <= self.r + tol)
            and np.all(np.abs(lam.imag) <= -lam.real * np.tan(self.theta) + tol)
        )


@dataclass
class TSDesign:
    """Gains per rule, the attained γ (control), the poles checked, solver and status of each
    step, and whether the optimised (second-step) gains were kept."""

    gains: list[np.ndarray]
    gamma: float | None
    poles: np.ndarray
    solver: str
    status: str
    optimised: bool
    first: list[np.ndarray] = field(default_factory=list)
    first_poles: np.ndarray = field(default_factory=lambda: np.zeros(0))


def neg_def(F: cp.Expression) -> cp.Constraint:
    return (F + F.T) / 2 << -EPS * np.eye(F.shape[0])


def region_lmis(G: cp.Expression, W: cp.Expression, region: Region, decay: bool) -> list:
    """Disk and cone of (2.14)/(2.27) (and the decay (2.26) if asked) for G = A W - B M (or its
    P-form transpose), W = X or P."""
    th, out = region.theta, []
    if decay:
        out.append(neg_def(G + G.T + 2 * region.alpha * W))
    out.append(neg_def(cp.bmat([[-region.r * W, G], [G.T, -region.r * W]])))
    out.append(
        neg_def(
            cp.bmat(
                [
                    [sin(th) * (G + G.T), cos(th) * (G - G.T)],
                    [cos(th) * (G.T - G), sin(th) * (G + G.T)],
                ]
            )
        )
    )
    return out


def neighbour_pairs(N: int, width: int | None) -> list[tuple[int, int]]:
    """(2.58) with width None (all pairs), (2.59) with 2, (2.60) with 6, "j = i" with 0."""
    return [(i, j) for i in range(N) for j in range(N) if width is None or abs(i - j) <= width]


def _normalised_second_step(cons: list, gains: list, first: list[np.ndarray]) -> cp.Problem:
    scale = max(sum(float(np.sum(g**2)) for g in first), 1e-12)
    return cp.Problem(cp.Minimize(sum(cp.sum_squares(g) for g in gains) / scale), cons)


def pdc_design(
    A: list[np.ndarray],
    B: list[np.ndarray],
    D: list[np.ndarray],
    region: Region,
    region_pairs: list[tuple[int, int]],
    stable_pairs: list[tuple[int, int]],
    name: str = "PDC design",
) -> TSDesign:
    """Mixed (2.31) on ``region_pairs`` and (2.26) with α = 0 on ``stable_pairs``; min Γ, then
    the gain optimisation; u = -K_j x."""
    n, m, md = A[0].shape[0], B[0].shape[1], D[0].shape[1]
    X = cp.Variable((n, n), symmetric=True)
    M = [cp.Variable((m, n)) for _ in A]
    Gam = cp.Variable(nonneg=True)
    cons = [X >> 1e-6 * np.eye(n)]
    for i, j in region_pairs:
        G = A[i] @ X - B[i] @ M[j]
        cons.append(
            neg_def(
                cp.bmat(
                    [
                        [G + G.T, D[i], X],
                        [D[i].T, -Gam * np.eye(md), np.zeros((md, n))],
                        [X, np.zeros((n, md)), -np.eye(n)],
                    ]
                )
            )
        )
        cons += region_lmis(G, X, region, decay=region.alpha > 0)  # (2.27) with α, else (2.31)
    for i, j in stable_pairs:
        cons.append(neg_def(A[i] @ X - B[i] @ M[j] + (A[i] @ X - B[i] @ M[j]).T))
    solver, status = solve(cp.Problem(cp.Minimize(Gam), cons), name)
    gamma = float(np.sqrt(Gam.value))
    first = [Mj.value @ np.linalg.inv(X.value) for Mj in M]
    first_poles = _control_poles(A, B, first, region_pairs)
    if not region.contains(first_poles) or not _stable(A, B, first, stable_pairs):
        raise SynthesisInfeasible(name, f"{status} but the gains fail verification", solver)
    cons2 = cons + [Gam <= (1.01 * gamma) ** 2]
    try:
        solve(_normalised_second_step(cons2, M, [Mj.value for Mj in M]), f"{name}, step 2")
        K = [Mj.value @ np.linalg.inv(X.value) for Mj in M]
        poles = _control_poles(A, B, K, region_pairs)
        ok = region.contains(poles) and _stable(A, B, K, stable_pairs)
    except SynthesisInfeasible:
        ok = False
    if not ok:
        K, poles = first, first_poles
    return TSDesign(K, gamma, poles, solver, status, ok, first, first_poles)


def _control_poles(
    A: list[np.ndarray], B: list[np.ndarray], K: list[np.ndarray], pairs: list[tuple[int, int]]
) -> np.ndarray:
    return np.concatenate([np.linalg.eigvals(A[i] - B[i] @ K[j]) for i, j in pairs])


def _stable(
    A: list[np.ndarray], B: list[np.ndarray], K: list[np.ndarray], pairs: list[tuple[int, int]]
) -> bool:
    return bool(_control_poles(A, B, K, pairs).real.max() < 0) if pairs else True


def observer_design(
    A: list[np.ndarray],
    C: np.ndarray,
    region: Region,
    eps: float | None,
    Q: np.ndarray | None = None,
    name: str = "TS observer",
    solvers: tuple[str, ...] | None = None,
    D: list[np.ndarray] | None = None,
) -> TSDesign:
    """x̂' = Σ h_j(ẑ) (A_j x̂ + ... + L_j (y - C x̂)). Unmeasurable premise (``eps`` given): the
    ISS margin (2.43) on every (i, j) pair and the region (2.37) for j = i, Q normalised to
    Q / (eps² λmax(Q)) (the LMIs are homogeneous in (P, N, Q), so the gains do not depend on its
    scale). Measurable premise (``eps=None``): the region (2.36)-(2.37) for every rule and, with
    disturbance matrices ``D``, the attenuation (2.38) [[He(P A_i - N_i C) + I, P D_i], [*, -Γ I]]
    ≺ 0 with Γ = γ² minimised."""
    n, p, N = A[0].shape[0], C.shape[0], len(A)
    P = cp.Variable((n, n), symmetric=True)
    Nj = [cp.Variable((n, p)) for _ in A]
    cons, Gam = [P >> 1e-9 * np.eye(n)], cp.Variable(nonneg=True)
    if eps is not None:
        if Q is None:
            raise ValueError("the ISS margin (2.43) needs its design matrix Q")
        Qn = Q / (eps**2 * np.linalg.eigvalsh(Q).max()) if eps > 0 else Q
        for i in range(N):
            for j in range(N):
                G = P @ A[j] - Nj[j] @ C
                cons.append(
                    neg_def(
                        cp.bmat(
                            [[G + G.T + eps**2 * Qn, P @ (A[i] - A[j])], [(A[i] - A[j]).T @ P, -Qn]]
                        )
                    )
                )
    for i in range(N):
        G = P @ A[i] - Nj[i] @ C
        cons += region_lmis(G, P, region, decay=True)
        if D is not None:
            md = D[i].shape[1]
            cons.append(
                neg_def(
                    cp.bmat([[G + G.T + np.eye(n), P @ D[i]], [(P @ D[i]).T, -Gam * np.eye(md)]])
                )
            )
    objective = cp.Minimize(Gam if D is not None else 0)
    solver, status = solve(cp.Problem(objective, cons), name, solvers)
    if D is not None:
        cons.append(Gam <= 1.01 * Gam.value)
    first = [np.linalg.solve(P.value, N_.value) for N_ in Nj]
    first_poles = np.concatenate([np.linalg.eigvals(A[i] - first[i] @ C) for i in range(N)])
    if not region.contains(first_poles):
        raise SynthesisInfeasible(name, f"{status} but the gains fail verification", solver)
    try:
        solve(
            _normalised_second_step(cons, Nj, [N_.value for N_ in Nj]), f"{name}, step 2", solvers
        )
        L = [np.linalg.solve(P.value, N_.value) for N_ in Nj]
        poles = np.concatenate([np.linalg.eigvals(A[i] - L[i] @ C) for i in range(N)])
        ok = region.contains(poles)
    except SynthesisInfeasible:
        ok = False
    if not ok:
        L, poles = first, first_poles
    gamma = float(np.sqrt(Gam.value)) if D is not None else None
    return TSDesign(L, gamma, poles, solver, status, ok, first, first_poles)
