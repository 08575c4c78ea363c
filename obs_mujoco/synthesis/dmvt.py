"""LMI syntheses for LPV systems with nonlinearities bounded through the differential mean value
theorem (DMVT), x' = A(ρ) x + Σ_i G_i γ_i(H_i x) + B u, A(ρ) = A0 + ρ A1 (book chapter 4,
Theorems 1-3). Every slope φ_ij = ∂γ_i/∂ϑ_j lies in [φ̲_ij, φ̄_ij]; each (i, j) pair gets one scalar
multiplier (the linear Young arrangement; the printed N-blocks are bilinear, see
chapters/ch04_anaerobic_digestion/README.md#g7). The LMIs are affine in ρ and imposed at its
vertices.

All problems are solved for the scaled model x_s = T⁻¹ x, T = diag(``scale``) (unscaled they make
CLARABEL fail and SCS return points that violate the LMIs), and every solution is verified: the
vertex matrices evaluated at the returned numbers must have eigenvalues ≤ ``TOL`` times their
largest entry (the solvers' accuracy is relative: on the test models the Lyapunov matrices reach
entries of 1e4, and CLARABEL's optimum lies 1e-6 outside a bound), and the
closed-loop matrices at every (ρ, φ) vertex are checked independently. The checked matrices
include the Lyapunov matrices' lower bounds (a zero point satisfies the vertex blocks of the
observer LMI trivially). Each certificate carries the Lyapunov matrices and the multipliers (in
the scaled coordinates), so that the theorem's LMI can be checked again at the returned gains;
their ``margin`` is the relative one.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product
from typing import TYPE_CHECKING

import numpy as np

from ..errors import SynthesisInfeasible
from ..lazy import lazy_import
from .lmi import Certificate, solve, verify

if TYPE_CHECKING:
    import cvxpy as cp
else:
    cp = lazy_import("cvxpy")  # loaded at the first synthesis

TOL = 1e-7


@dataclass(frozen=True)
class DMVTModel:
    """A0, A1, B, G (columns G_i), the rows h_ij with their owner i, C, and the state scale T."""

    A0: np.ndarray
    A1: np.ndarray
    B: np.ndarray
    G: np.ndarray
    h: np.ndarray
    owner: tuple[int, ...]
    C: np.ndarray
    scale: np.ndarray

    def scaled(self) -> DMVTModel:
        T, Ti = np.diag(self.scale), np.diag(1 / self.scale)
        return DMVTModel(
            Ti @ self.A0 @ T,
            Ti @ self.A1 @ T,
            Ti @ self.B,
            Ti @ self.G,
            self.h @ T,
            self.owner,
            self.C @ T,
            np.ones_like(self.scale),
        )

    def A(self, rho: float, phi: np.ndarray) -> np.ndarray:
        """A(ρ) + Σ_ij φ_ij G_i h_ij."""
        out = self.A0 + rho * self.A1
        for k, i in enumerate(self.owner):
            out = out + phi[k] * np.outer(self.G[:, i], self.h[k])
        return out


def _corners(lo: np.ndarray, hi: np.ndarray) -> list[np.ndarray]:
    return [np.array(c) for c in product(*zip(lo, hi))]


def _diag(v: list) -> cp.Expression:
    return cp.diag(cp.hstack(v))


def state_feedback(
    model: DMVTModel,
    phi_lo: np.ndarray,
    phi_hi: np.ndarray,
    rhos: tuple[float, ...],
    mu: float,
    p_min: float = 1e-4,
    solvers: tuple[str, ...] | None = None,
    name: str = "Theorem 1 state feedback",
) -> tuple[np.ndarray, Certificate]:
    """Theorem 1 (4.28)-(4.31): u = -K x̃ with dV/dt + |x̃|² - μ |ω|² ≤ 0, V = x̃' P⁻¹ x̃, at a
    fixed level μ, minimising |Y0|_F (the book's "minimise μ" has no well-posed optimum).

        Ā = A(ρ) + Σ φ̲_ij G_i h_ij,  𝒜 = Ā P + P Āᵀ - B Y - Yᵀ Bᵀ,
        [[𝒜, I, P, N], [I, -μI, 0, 0], [P, 0, -I, 0], [Nᵀ, 0, 0, -diag(2 z_ij/δ_ij)]] ⪯ 0,
        N_ij = P h_ijᵀ + G_i z_ij,  δ = φ̄ - φ̲;  K = Y P⁻¹."""
    s, delta = model.scaled(), phi_hi - phi_lo
    n, m = s.B.shape
    P, Y = cp.Variable((n, n), symmetric=True), cp.Variable((m, n))
    z = cp.Variable(len(delta), nonneg=True)
    I, Z = np.eye(n), np.zeros((n, n))
    blocks = {}
    for rho in rhos:
        Ab = s.A(rho, phi_lo)
        Acal = Ab @ P + P @ Ab.T - s.B @ Y - Y.T @ s.B.T
        N = cp.hstack(
            [
                cp.reshape(P @ s.h[k] + s.G[:, i] * z[k], (n, 1), order="F")
                for k, i in enumerate(s.owner)
            ]
        )
        zero = np.zeros((n, len(delta)))
        blocks[rho] = cp.bmat(
            [
                [Acal, I, P, N],
                [I, -mu * I, Z, zero],
                [P, Z, -I, zero],
                [N.T, zero.T, zero.T, -_diag([2 * z[k] / delta[k] for k in range(len(delta))])],
            ]
        )
    cons = [(M + M.T) / 2 << 0 for M in blocks.values()] + [P >> p_min * I]
    solver, status = solve(cp.Problem(cp.Minimize(cp.norm(Y, "fro")), cons), name, solvers)
    worst = verify(
        name,
        solver,
        status,
        [M.value for M in blocks.values()] + [p_min * I - P.value],
        TOL,
        relative=True,
    )
    K = Y.value @ np.linalg.inv(P.value) @ np.diag(1 / model.scale)
    eig = np.array(
        [
            np.linalg.eigvals(model.A(rho, phi) - model.B @ K)
            for rho in rhos
            for phi in _corners(phi_lo, phi_hi)
        ]
    )
    if eig.real.max() >= 0:
        raise SynthesisInfeasible(
            name,
            f"{status} and verified, but a vertex closed loop is "
            f"unstable (max Re {eig.real.max():.3g})",
            solver,
        )
    nu = float(np.linalg.eigvalsh(np.linalg.inv(P.value)).max())
    return K, Certificate(
        solver, status, -worst, eig, {"mu": mu, "nu": nu, "P": P.value, "z": z.value}
    )


def observer(
    model: DMVTModel,
    phi_hi: np.ndarray,
    rhos: tuple[float, ...],
    beta: float,
    solvers: tuple[str, ...] | None = None,
    name: str = "Theorem 2 observer",
    gains: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[tuple[np.ndarray, np.ndarray], Certificate]:
    """The observer LMI (4.43)-(4.47) with K_i ≡ 0 and φ ∈ [0, φ̄]: e' = (A(ρ) - L(ρ) C +
    Σ φ_ij G_i h_ij) e decays at rate β/2 in V = e' Q e.

        𝒜o = A(ρ)ᵀ Q + Q A(ρ) - Cᵀ X(ρ) - X(ρ)ᵀ C + β Q,  M_ij = Q G_i + h_ijᵀ s_ij,
        [[𝒜o, M], [Mᵀ, -diag(2 s_ij/φ̄_ij)]] ⪯ 0,  Q ⪰ I,  minimise |X0|_F + |X1|_F;
        L_j = Q⁻¹ X_jᵀ, X(ρ) = X0 + ρ X1. With ``gains`` (L0, L1) given, X_j = L_jᵀ Q and only
        Q, s are sought: whether the LMI certifies those gains."""
    s = model.scaled()
    n, p = s.A0.shape[0], s.C.shape[0]
    Q = cp.Variable((n, n), symmetric=True)
    if gains is None:
        X0, X1 = cp.Variable((p, n)), cp.Variable((p, n))
    else:
        Ti = np.diag(1 / model.scale)
        X0, X1 = ((Ti @ L).T @ Q for L in gains)
    sv = cp.Variable(len(phi_hi), nonneg=True)
    blocks = []
    for rho in rhos:
        A, X = s.A0 + rho * s.A1, X0 + rho * X1
        Ao = A.T @ Q + Q @ A - s.C.T @ X - X.T @ s.C + beta * Q
        M = cp.hstack(
            [
                cp.reshape(Q @ s.G[:, i] + s.h[k] * sv[k], (n, 1), order="F")
                for k, i in enumerate(s.owner)
            ]
        )
        blocks.append(
            cp.bmat([[Ao, M], [M.T, -_diag([2 * sv[k] / phi_hi[k] for k in range(len(phi_hi))])]])
        )
    cons = [(B + B.T) / 2 << 0 for B in blocks] + [Q >> np.eye(n)]
    objective = cp.norm(X0, "fro") + cp.norm(X1, "fro") if gains is None else 0
    solver, status = solve(cp.Problem(cp.Minimize(objective), cons), name, solvers)
    worst = verify(
        name, solver, status, [B.value for B in blocks] + [np.eye(n) - Q.value], TOL, relative=True
    )
    T = np.diag(model.scale)
    Qi = np.linalg.inv(Q.value)
    L0, L1 = T @ Qi @ X0.value.T, T @ Qi @ X1.value.T
    eig = np.array(
        [
            np.linalg.eigvals(model.A(rho, phi) - (L0 + rho * L1) @ model.C)
            for rho in rhos
            for phi in _corners(np.zeros_like(phi_hi), phi_hi)
        ]
    )
    if eig.real.max() >= 0:
        raise SynthesisInfeasible(
            name,
            f"{status} and verified, but a vertex error system is "
            f"unstable (max Re {eig.real.max():.3g})",
            solver,
        )
    return (L0, L1), Certificate(
        solver, status, -worst, eig, {"beta": beta, "Q": Q.value, "s": sv.value}
    )


def simultaneous(
    model: DMVTModel,
    phi_lo: np.ndarray,
    phi_hi: np.ndarray,
    phi_obs_hi: np.ndarray,
    rhos: tuple[float, ...],
    mu: float,
    eps: float,
    solvers: tuple[str, ...] | None = None,
    name: str = "Theorem 3 simultaneous",
) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray], Certificate]:
    """Theorem 3 (4.54)-(4.57): controller and observer gains from one LMI on ζ = [x̃; e] with
    V = x̃' P⁻¹ x̃ + e' Q e, ε the Young multiplier of the B K e cross term, at every (ρ, ρ̄)
    vertex pair (ρ for A and L, ρ̄ for K; Y1 = 0)."""
    s, delta = model.scaled(), phi_hi - phi_lo
    n, m = s.B.shape
    p = s.C.shape[0]
    P, Q = cp.Variable((n, n), symmetric=True), cp.Variable((n, n), symmetric=True)
    Y0, X0, X1 = cp.Variable((m, n)), cp.Variable((p, n)), cp.Variable((p, n))
    sc, so = cp.Variable(len(delta), nonneg=True), cp.Variable(len(phi_obs_hi), nonneg=True)
    I, Z = np.eye(n), np.zeros((n, n))
    q = len(delta)
    blocks = []
    for rho, _rho_bar in product(rhos, rhos):
        Ab, A = s.A(rho, phi_lo), s.A0 + rho * s.A1
        X = X0 + rho * X1
        Bc = Ab @ P + P @ Ab.T - s.B @ Y0 - Y0.T @ s.B.T
        Ao = A.T @ Q + Q @ A - s.C.T @ X - X.T @ s.C + I
        BY = s.B @ Y0
        theta = cp.bmat(
            [
                [Bc, Z, I, P, BY],
                [Z, Ao, Z, Z, eps * I],
                [I, Z, -mu * I, Z, Z],
                [P, Z, Z, -I, Z],
                [BY.T, eps * I, Z, Z, -2 * eps * P],
            ]
        )
        zc = np.zeros((n, q))
        Nc = cp.vstack(
            [
                cp.hstack(
                    [
                        cp.reshape(P @ s.h[k] + s.G[:, i] * sc[k], (n, 1), order="F")
                        for k, i in enumerate(s.owner)
                    ]
                ),
                zc,
                zc,
                zc,
                zc,
            ]
        )
        No = cp.vstack(
            [
                zc,
                cp.hstack(
                    [
                        cp.reshape(Q @ s.G[:, i] + s.h[k] * so[k], (n, 1), order="F")
                        for k, i in enumerate(s.owner)
                    ]
                ),
                zc,
                zc,
                zc,
            ]
        )
        D = _diag(
            [-2 * sc[k] / delta[k] for k in range(q)]
            + [-2 * so[k] / phi_obs_hi[k] for k in range(q)]
        )
        blocks.append(cp.bmat([[theta, cp.hstack([Nc, No])], [cp.hstack([Nc, No]).T, D]]))
    cons = [(B + B.T) / 2 << 0 for B in blocks] + [P >> 1e-4 * I, Q >> 1e-4 * I]
    problem = cp.Problem(cp.Minimize(cp.norm(Y0, "fro") + cp.norm(X0, "fro")), cons)
    solver, status = solve(problem, name, solvers)
    worst = verify(
        name,
        solver,
        status,
        [B.value for B in blocks] + [1e-4 * I - P.value, 1e-4 * I - Q.value],
        TOL,
        relative=True,
    )
    T, Ti = np.diag(model.scale), np.diag(1 / model.scale)
    K = Y0.value @ np.linalg.inv(P.value) @ Ti
    Qi = np.linalg.inv(Q.value)
    L0, L1 = T @ Qi @ X0.value.T, T @ Qi @ X1.value.T
    vertex = []
    for rho, phi, phi_o in product(
        rhos, _corners(phi_lo, phi_hi), _corners(np.zeros_like(phi_obs_hi), phi_obs_hi)
    ):
        BK = model.B @ K
        vertex.append(
            np.linalg.eigvals(
                np.block(
                    [
                        [model.A(rho, phi) - BK, BK],
                        [np.zeros((n, n)), model.A(rho, phi_o) - (L0 + rho * L1) @ model.C],
                    ]
                )
            )
        )
    eig = np.array(vertex)
    if eig.real.max() >= 0:
        raise SynthesisInfeasible(
            name,
            f"{status} and verified, but a vertex of the augmented "
            f"system is unstable (max Re {eig.real.max():.3g})",
            solver,
        )
    return (K, L0, L1), Certificate(
        solver,
        status,
        -worst,
        eig,
        {"mu": mu, "eps": eps, "P": P.value, "Q": Q.value, "s_c": sc.value, "s_o": so.value},
    )
