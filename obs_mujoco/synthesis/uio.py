"""Unknown input observer for polytopic LPV systems (Chen-Patton form, (R10.10)-(R10.17) of chapters/ch10_vehicle_lateral_uio/README.md).

    zeta' = F(rho) zeta + T B u + K(rho) y,   x_hat = zeta + H y
    H = E (C E)^+,  T = I - H C,  F_i = T A_i - K1_i C,  K_i = K1_i + F_i H

so that T E = 0 and the error obeys e' = F(rho) e whatever the unknown input.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ModelError, SynthesisInfeasible
from ..lazy import lazy_import
from .lmi import Certificate, polytopic_observer_gains, solve, sym

if TYPE_CHECKING:
    import cvxpy as cp
else:
    cp = lazy_import("cvxpy")  # loaded at the first synthesis


@dataclass(frozen=True)
class UIODesign:
    H: np.ndarray
    T: np.ndarray
    K1: list[np.ndarray]
    F: list[np.ndarray]
    K: list[np.ndarray]
    certificate: Certificate


def decoupling(E: np.ndarray, C: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """H = E (C E)^{-1} (or its least-squares form) and T = I - H C; requires
    rank(C E) = rank(E) (the unknown input is seen in the output)."""
    CE = C @ E
    rE, rCE = np.linalg.matrix_rank(E), np.linalg.matrix_rank(CE)
    if rE != rCE:
        raise ModelError(f"no unknown input observer: rank(C E) = {rCE} != rank(E) = {rE}")
    H = E @ np.linalg.pinv(CE)
    return H, np.eye(E.shape[0]) - H @ C


def design_lpv_uio(
    A_vertices: list[np.ndarray], E: np.ndarray, C: np.ndarray, alpha: float
) -> UIODesign:
    """Gains at every vertex with one common Lyapunov matrix (decay rate ``alpha``)."""
    H, T = decoupling(E, C)
    K1, cert = polytopic_observer_gains(
        [T @ A for A in A_vertices], C, alpha, name=f"LPV UIO, decay rate {alpha}"
    )
    F = [T @ A - k @ C for A, k in zip(A_vertices, K1)]
    K = [k + f @ H for k, f in zip(K1, F)]
    return UIODesign(H, T, K1, F, K, cert)


@dataclass(frozen=True)
class HinfUIO:
    """A full-order UIO (9.51) z' = N z + H u + L1 y, x̂ = z - L2 y, with P = I + L2 C:
    P E_d = 0 (d decoupled) and, for Theorem 1, ||T_{w -> ε}||_∞ < beta (ε = P x - z)."""

    N: np.ndarray
    L1: np.ndarray
    L2: np.ndarray
    P: np.ndarray
    beta: float
    certificate: Certificate


def hinf_uio(
    A: np.ndarray,
    C: np.ndarray,
    E_d: np.ndarray,
    E_w: np.ndarray | None,
    alpha: float,
    alpha_max: float | None,
    name: str = "H-infinity UIO",
) -> HinfUIO:
    """Chapter 9's Theorem 1 (with ``E_w``) or Theorem 2 (``E_w=None``) in the parametrised form
    U = -E_d (C E_d)^+, V = I - (C E_d)(C E_d)^+, Φ = X (I + U C) A + Y V C A - K C:

        Theorem 1: [[Φ + Φ^T + I, X (I + UC) E_w + Y V C E_w], [., -g I]] < 0, min g, beta = √g
        Theorem 2: min ||K||_F + ||Y||_F
        both: X >= I, Φ + Φ^T + 2 alpha X <= -1e-7 I, Φ + Φ^T + 2 alpha_max X >= 1e-7 I

    then Y_g = X^-1 Y, K_g = X^-1 K, L2 = U + Y_g V, P = I + L2 C, N = P A - K_g C,
    L1 = K_g - N L2 (README#g4 of chapter 9). The returned gains are verified: P E_d = 0 to
    1e-10 and every eigenvalue of N in [-alpha_max, -alpha] (to 1e-6 relative). The certificate
    carries X, Y and K, so that the LMIs can be checked at the returned numbers."""
    n, p = A.shape[0], C.shape[0]
    decoupling(E_d, C)  # existence: rank(C E_d) = rank(E_d)
    CE = C @ E_d
    U = -E_d @ np.linalg.pinv(CE)
    V = np.eye(p) - CE @ np.linalg.pinv(CE)
    Pa = np.eye(n) + U @ C
    X = cp.Variable((n, n), symmetric=True)
    Y, K = cp.Variable((n, p)), cp.Variable((n, p))
    Phi = X @ (Pa @ A) + Y @ (V @ C @ A) - K @ C
    S = sym(Phi + Phi.T)
    cons = [X >> np.eye(n), S + 2 * alpha * X << -1e-7 * np.eye(n)]
    if alpha_max is not None:  # None: no speed limit (the book's Theorem 2 has none)
        cons.append(S + 2 * alpha_max * X >> 1e-7 * np.eye(n))
    g = None
    if E_w is not None:
        g = cp.Variable()
        XE = X @ (Pa @ E_w) + Y @ (V @ C @ E_w)
        nw = E_w.shape[1]
        cons.append(
            sym(cp.bmat([[S + np.eye(n), XE], [XE.T, -g * np.eye(nw)]])) << -1e-9 * np.eye(n + nw)
        )
        objective = cp.Minimize(g)
    else:
        objective = cp.Minimize(cp.norm(K, "fro") + cp.norm(Y, "fro"))
    solver, status = solve(cp.Problem(objective, cons), name)
    Xv = X.value
    Yg, Kg = np.linalg.solve(Xv, Y.value), np.linalg.solve(Xv, K.value)
    L2 = U + Yg @ V
    P = np.eye(n) + L2 @ C
    N = P @ A - Kg @ C
    L1 = Kg - N @ L2
    eig = np.linalg.eigvals(N)
    decoupled = float(np.abs(P @ E_d).max())
    tol = 1e-6 * (alpha_max if alpha_max is not None else max(1.0, float(np.abs(eig).max())))
    too_fast = alpha_max is not None and eig.real.min() < -alpha_max - tol
    if decoupled > 1e-10 or eig.real.max() > -alpha + tol or too_fast:
        raise SynthesisInfeasible(
            name,
            f"{status} but the gains fail verification (|P E_d| "
            f"{decoupled:.1e}, Re eig(N) in [{eig.real.min():.4g}, "
            f"{eig.real.max():.4g}])",
            solver,
        )
    beta = float(np.sqrt(g.value)) if g is not None else float("nan")
    return HinfUIO(
        N,
        L1,
        L2,
        P,
        beta,
        Certificate(
            solver,
            status,
            -float(eig.real.max()),
            eig,
            {"decoupling": decoupled, "X": Xv, "Y": Y.value, "K": K.value},
        ),
    )
