"""Chapter 1's gains: the two-step design of this project (README#two-step), since Theorem 1's
LMI (1.43) returns zero gains or none (README#g9-g11).

Step 1, linear gains by decay-rate LMIs (R1.15)-(R1.16); step 2, polynomial gains:
* two-state example: K2 cancels the matched x1² of row 2 (K2 x^[2] = x1²), K3 = L2 = L3 = 0
  (its cubic terms are dissipative);
* power system (R1.17)-(R1.18): K_k^(i) = (T'd0i / kci) [row ΔE'i of A_k^(ii)] cancels machine
  i's own matched nonlinearity; L_k^(i) = the column of A_k^(ii) of Δδi^k, so the observer uses
  the measured angle in those terms.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ...synthesis.kronecker import matrix_power
from ...synthesis.lmi import Certificate
from ...synthesis.polynomial import PolyGains, decay_feedback, decay_observer
from .model import PARTS, ThreeMachine, two_state_system

ALPHA_2D, BETA_2D = 2.0, 4.0  # decay rates of the two-state design
ALPHA_PS, BETA_PS = 0.5, 2.0  # decay rates of the power-system design
Q_MAX_PS, P_MAX_PS = 1e3, 1e4  # normalisations of (R1.15), (R1.16) for the power system


@dataclass(frozen=True)
class LocalGains:
    """Machine i's K_k^(i) (1 × 3^k) and L_k^(i) (3 × 1), k = 1..3."""

    K: tuple[np.ndarray, ...]
    L: tuple[np.ndarray, ...]


@lru_cache(maxsize=4)
def two_state(a: float) -> tuple[PolyGains, dict]:
    """The two-state example's gains (α = 2, β = 4) at the parameter ``a``."""
    sys = two_state_system(a)
    K1, ck = decay_feedback(sys.A[0], sys.B, ALPHA_2D)
    L1, cl = decay_observer(sys.A[0], sys.C, BETA_2D)
    K2 = np.zeros((1, 4))
    K2[0, 0] = 1.0
    gains = PolyGains((K1, K2, np.zeros((1, 8))), (L1, np.zeros((2, 1)), np.zeros((2, 1))))
    return gains, _record("two-step", ck, cl)


def _record(name: str, ck: Certificate, cl: Certificate) -> dict:
    return {
        "design": name,
        "solver": ck.solver,
        "status": f"{ck.status} / {cl.status}",
        "max_re_eig_state_feedback": float(ck.eigenvalues.real.max()),
        "max_re_eig_observer": float(cl.eigenvalues.real.max()),
    }


@lru_cache(maxsize=2)
def power_local(p: ThreeMachine) -> tuple[tuple[LocalGains, LocalGains], dict]:
    """Both machines' gains (α = 0.5, β = 2): K1, L1 block-diagonal by (R1.15)-(R1.16),
    K2, K3, L2, L3 by (R1.17)-(R1.18)."""
    sys = p.polynomial
    blocks = ((3, 1), (3, 1))
    K1, ck = decay_feedback(sys.A[0], sys.B, ALPHA_PS, parts=blocks, q_max=Q_MAX_PS)
    L1, cl = decay_observer(
        p.decentralized_model[0], sys.C, BETA_PS, parts=blocks, p_max=P_MAX_PS, per_block=True
    )
    out = []
    for i, (idx, m) in enumerate(zip(PARTS, p.machines)):
        Aii = p.isolated_model(i)
        K = (K1[i : i + 1, idx],) + tuple((m.Td0 / m.kc) * Aii[k][2:3] for k in (1, 2))
        L = (L1[idx, i : i + 1],) + tuple(Aii[k][:, :1].copy() for k in (1, 2))
        out.append(LocalGains(K, L))
    return (out[0], out[1]), _record("two-step decentralised", ck, cl)


def globalise(
    local: tuple[LocalGains, ...], n: int = 6, p: int = 2, polynomial: bool = True
) -> PolyGains:
    """K_k^D (row i = K_k^(i) E_i^{⊗k}) and L_k^D = Σ_i E_i^T L_k^(i) F_i^{⊗k}; the linear
    design alone (``polynomial=False``) keeps k = 1."""
    K, L = [], []
    for k in (1, 2, 3):
        Kk, Lk = np.zeros((len(local), n**k)), np.zeros((n, p**k))
        if k == 1 or polynomial:
            for i, (g, idx) in enumerate(zip(local, PARTS)):
                E, F = np.eye(n)[idx], np.eye(p)[i : i + 1]
                Kk[i] = g.K[k - 1] @ matrix_power(E, k)
                Lk += E.T @ g.L[k - 1] @ matrix_power(F, k)
        K.append(Kk)
        L.append(Lk)
    return PolyGains(tuple(K), tuple(L))
