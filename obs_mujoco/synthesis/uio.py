"""Unknown input observer for polytopic LPV systems (Chen-Patton form, (R10.10)-(R10.17) of chapters/ch10_vehicle_lateral_uio/README.md).

    zeta' = F(rho) zeta + T B u + K(rho) y,   x_hat = zeta + H y
    H = E (C E)^+,  T = I - H C,  F_i = T A_i - K1_i C,  K_i = K1_i + F_i H

so that T E = 0 and the error obeys e' = F(rho) e whatever the unknown input.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ModelError
from .lmi import Certificate, polytopic_observer_gains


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


def design_lpv_uio(A_vertices: list[np.ndarray], E: np.ndarray, C: np.ndarray,
                   alpha: float) -> UIODesign:
    """Gains at every vertex with one common Lyapunov matrix (decay rate ``alpha``)."""
    H, T = decoupling(E, C)
    K1, cert = polytopic_observer_gains([T @ A for A in A_vertices], C, alpha,
                                        name=f"LPV UIO, decay rate {alpha}")
    F = [T @ A - k @ C for A, k in zip(A_vertices, K1)]
    K = [k + f @ H for k, f in zip(K1, F)]
    return UIODesign(H, T, K1, F, K, cert)
