"""Observer-based control of cubic polynomial systems (chapter 1, (1.4)-(1.43)): the augmented
plant-plus-error system, the Lyapunov operator of Section 2.2, Theorem 1's LMI (1.43) and the
designs this project adds because (1.43) cannot give useful gains
(obs_mujoco/chapters/ch01_power_system/README.md#g9-g11).

Plant (1.4): X' = Σ_k A_k X^[k] + B U, Y = C X, k = 1..3, symmetric coefficients. Observer (1.5)
on the model A^D (A^D = A centralised, the isolated subsystems' model when decentralised),
U = -Σ_k K_k X̂^[k] (1.7), ε = X - X̂, Z = [X; ε] (q = 2n).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cache
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import SynthesisInfeasible
from ..lazy import lazy_import
from .kronecker import (
    M_op,
    T_matrix,
    kron_power,
    matrix_power,
    monomials,
    polynomial_field,
    selectors,
)
from .lmi import Certificate, solve, sym

if TYPE_CHECKING:
    import cvxpy as cp
else:
    cp = lazy_import("cvxpy")  # loaded at the first synthesis

DEGREE = 3


@dataclass(frozen=True)
class PolySystem:
    """(1.4): A = (A1, A2, A3) symmetric, B (n × m), C (p × n)."""

    A: tuple[np.ndarray, ...]
    B: np.ndarray
    C: np.ndarray

    @property
    def n(self) -> int:
        return self.B.shape[0]


@dataclass(frozen=True)
class PolyGains:
    """K_k (m × n^k) of (1.7) and L_k (n × p^k) of (1.5), k = 1..3."""

    K: tuple[np.ndarray, ...]
    L: tuple[np.ndarray, ...]

    @classmethod
    def zero(cls, sys: PolySystem) -> PolyGains:
        n, m, p = sys.n, sys.B.shape[1], sys.C.shape[0]
        return cls(
            tuple(np.zeros((m, n**k)) for k in (1, 2, 3)),
            tuple(np.zeros((n, p**k)) for k in (1, 2, 3)),
        )


# ------------------------------------------------------------------ interconnected systems
def isolated(Ak: np.ndarray, idx: np.ndarray, k: int) -> np.ndarray:
    """A_k^{(ii)} = E_i A_k (E_i^T)^{⊗k} (R1.5): subsystem i's rows and own monomials."""
    E = np.eye(Ak.shape[0])[idx]
    return E @ Ak @ matrix_power(E.T, k)


def decentralized(Ak: np.ndarray, parts: list[np.ndarray], k: int) -> np.ndarray:
    """A_k^D = Σ_i Π_i A_k Π_i^{⊗k} (R1.7), Π_i = E_i^T E_i."""
    n = Ak.shape[0]
    out = np.zeros_like(Ak)
    for idx in parts:
        Pi = np.diag(np.isin(np.arange(n), idx).astype(float))
        out += Pi @ Ak @ matrix_power(Pi, k)
    return out


# ------------------------------------------------------------------ augmented system
def augmented(
    sys: PolySystem, gains: PolyGains, AD: tuple[np.ndarray, ...] | None = None
) -> tuple[np.ndarray, ...]:
    """𝔸_k of Z' = Σ_k 𝔸_k Z^[k] (R1.14, the book's (1.11)-(1.12) built directly):

        𝔸_k = [ A_k Ex^{⊗k} - B K_k Eh^{⊗k} ;
                (A^D_k - L_k C^[k]) (Ex^{⊗k} - Eh^{⊗k}) + (A_k - A^D_k) Ex^{⊗k} ]
    with the sign of (1.7) (README#g2)."""
    AD = sys.A if AD is None else AD
    Ex, _, Eh = selectors(sys.n)
    out = []
    for k in (1, 2, 3):
        Exk, Ehk = matrix_power(Ex, k), matrix_power(Eh, k)
        Ck = matrix_power(sys.C, k)
        top = sys.A[k - 1] @ Exk - sys.B @ gains.K[k - 1] @ Ehk
        bottom = (AD[k - 1] - gains.L[k - 1] @ Ck) @ (Exk - Ehk) + (sys.A[k - 1] - AD[k - 1]) @ Exk
        out.append(np.vstack([top, bottom]))
    return tuple(out)


def augmented_rate(AA: tuple[np.ndarray, ...], Z: np.ndarray) -> np.ndarray:
    """Z' = Σ_k 𝔸_k Z^[k]."""
    return np.sum([Ak @ kron_power(Z, k) for k, Ak in enumerate(AA, start=1)], axis=0)


# ------------------------------------------------------------------ Lyapunov operator
def lyapunov_operator(AA: tuple[np.ndarray, ...], split: tuple[float, float]) -> np.ndarray:
    """𝓜 of (1.22)-(1.27) on 𝒵 = [Z; Z^[2]]:

        𝓜 = [[𝔸1, c12 M_{1,2}(𝔸2)], [c21 M_{2,1}(𝔸2), M_{2,2}(𝔸3)]],
        𝒵^T (𝒫𝓜 + 𝓜^T 𝒫) 𝒵 = 2 Z^T P (𝔸1 Z + (c12 + c21) 𝔸2 Z^[2] + 𝔸3 Z^[3]);
    the book's split (1, 1) counts the quadratic term twice, (1/2, 1/2) is V' exactly
    (README#g4)."""
    A1, A2, A3 = AA
    q = A1.shape[0]
    c12, c21 = split
    return np.block([[A1, c12 * M_op(A2, 1, 2, q)], [c21 * M_op(A2, 2, 1, q), M_op(A3, 2, 2, q)]])


def reduction(q: int) -> np.ndarray:
    """𝒯 = blkdiag(I_q, T_2) of (1.28): 𝒵 = 𝒯 𝒵~."""
    T2 = T_matrix(q, 2)
    out = np.zeros((q + q * q, q + T2.shape[1]))
    out[:q, :q] = np.eye(q)
    out[q:, q:] = T2
    return out


def script_P(P: np.ndarray | cp.Expression, q: int) -> np.ndarray | cp.Expression:
    """𝒫 = blkdiag(P, P ⊗ I_q)."""
    if isinstance(P, cp.Expression):
        Z = np.zeros((q, q * q))
        return cp.bmat([[P, Z], [Z.T, cp.kron(P, np.eye(q))]])
    return np.block([[P, np.zeros((q, q * q))], [np.zeros((q * q, q)), np.kron(P, np.eye(q))]])


@cache
def gram_null_space(q: int) -> np.ndarray:
    """N with N vec(S) = 0 ⇔ w^T S w ≡ 0 for w = Z~^[2] (README#g10: the slack that frees the
    quartic Gram block): one row per quartic monomial, summing the S entries that produce it."""
    pairs = monomials(q, 2)
    a2 = len(pairs)
    quartic = {m: r for r, m in enumerate(monomials(q, 4))}
    N = np.zeros((len(quartic), a2 * a2))
    for a, pa in enumerate(pairs):
        for b, pb in enumerate(pairs):
            N[quartic[tuple(sorted(pa + pb))], a * a2 + b] += 1.0
    N.setflags(write=False)
    return N


def _blocks(
    sizes: tuple[tuple[int, int], ...], make: Callable[[int, int], cp.Expression]
) -> tuple[cp.Expression, list]:
    parts = [make(r, c) for r, c in sizes]
    rows = []
    for i, (r, _) in enumerate(sizes):
        rows.append([parts[i] if j == i else np.zeros((r, c)) for j, (_, c) in enumerate(sizes)])
    return (cp.bmat(rows) if len(parts) > 1 else parts[0]), parts


def _lyapunov_variable(
    n: int, blocks: tuple[int, ...] | None, p_max: float
) -> tuple[cp.Expression, list, list[cp.Constraint]]:
    """P = blkdiag(Pc, Po), each block-diagonal over ``blocks`` (default one block each),
    normalised I <= P_i <= p_max I (README#g13)."""
    sizes = tuple(blocks or (n,)) * 2
    P, parts = _blocks(
        tuple((s, s) for s in sizes), lambda r, c: cp.Variable((r, r), symmetric=True)
    )
    cons = []
    for B, s in zip(parts, sizes):
        cons += [B >> np.eye(s), B << p_max * np.eye(s)]
    return P, parts, cons


def _slack(q: int) -> tuple[cp.Variable, list[cp.Constraint]]:
    a2 = q * (q + 1) // 2
    S = cp.Variable((a2, a2), symmetric=True)
    return S, [gram_null_space(q) @ cp.vec(S, order="C") == 0]


@dataclass(frozen=True)
class MarginResult:
    """min t with LMI <= t I (t >= -1): t < 0 certifies; the solver's numbers."""

    margin: float
    solver: str
    status: str
    values: dict[str, np.ndarray] = field(default_factory=dict)


def _minimise_margin(
    lmi: cp.Expression, cons: list[cp.Constraint], name: str, variables: dict[str, cp.Expression]
) -> MarginResult:
    t = cp.Variable()
    size = lmi.shape[0]
    problem = cp.Problem(cp.Minimize(t), cons + [sym(lmi) << t * np.eye(size), t >= -1])
    solver, status = solve(problem, name)
    return MarginResult(
        float(t.value), solver, status, {k: np.asarray(v.value) for k, v in variables.items()}
    )


# ------------------------------------------------------------------ Theorem 1 (1.43)
def _gain_directions(sys: PolySystem, split: tuple[float, float], free: str) -> list[np.ndarray]:
    """∂𝓜/∂g 𝒯 for every entry g of K_k ("K") or L_k ("L"): 𝓜 evaluated with A = 0 and one
    unit gain entry (𝓜 is affine in the gains, (1.32)-(1.37))."""
    zero = PolyGains.zero(sys)
    null = PolySystem(tuple(np.zeros_like(a) for a in sys.A), sys.B, sys.C)
    T = reduction(2 * sys.n)
    out = []
    mats = zero.K if free == "K" else zero.L
    for k, G in enumerate(mats):
        for idx in np.ndindex(G.shape):
            unit = [g.copy() for g in mats]
            unit[k][idx] = 1.0
            g = PolyGains(tuple(unit), zero.L) if free == "K" else PolyGains(zero.K, tuple(unit))
            out.append(lyapunov_operator(augmented(null, g), split) @ T)
    return out


def theorem1(
    sys: PolySystem,
    *,
    split: tuple[float, float] = (1.0, 1.0),
    slack: bool = False,
    gains: str = "free",
    p_max: float = 1e3,
) -> MarginResult:
    """Theorem 1's LMI (1.43), jointly linear in (P, K_δ = μk K, L_δ = μl L, μk, μl):

        [ 𝒯^T(𝒫𝒜 + 𝒜^T𝒫)𝒯   (𝒫𝒯)^T  (𝒫𝒯)^T  (ℬ𝒦_δ𝒯)^T  (ℒ_δ𝒞𝒯)^T ]
        [ 𝒫𝒯                -μk I    0        0           0          ]
        [ 𝒫𝒯                 0      -μl I     0           0          ]  <= t I,
        [ ℬ𝒦_δ𝒯              0       0       -μk I        0          ]
        [ ℒ_δ𝒞𝒯              0       0        0          -μl I       ]

    I <= Pc, Po <= p_max I, t >= -1, minimise t (README#g13). ``gains="zero"`` fixes K = L = 0;
    ``slack`` adds the Gram null-space slack to the quartic block (README#g10, not in the
    book). Returns the margin t* (t* < 0: feasible) and the recovered K_k, L_k."""
    n = sys.n
    q = 2 * n
    T = reduction(q)
    A0 = lyapunov_operator(augmented(sys, PolyGains.zero(sys)), split)
    P, _, cons = _lyapunov_variable(n, None, p_max)
    SP = script_P(P, q)
    PT = SP @ T
    phi = T.T @ SP @ A0 @ T
    phi = phi + phi.T
    if slack:
        S, extra = _slack(q)
        cons += extra
        phi = phi + cp.bmat(
            [[np.zeros((q, q)), np.zeros((q, S.shape[0]))], [np.zeros((S.shape[0], q)), S]]
        )
    mu_k, mu_l = cp.Variable(pos=True), cp.Variable(pos=True)
    blocks: dict[str, tuple[Any, Any]] = {}
    for kind in ("K", "L"):
        dirs = _gain_directions(sys, split, kind)
        g = cp.Variable(len(dirs)) if gains == "free" else None
        blocks[kind] = (
            g,
            sum(g[v] * D for v, D in enumerate(dirs)) if g is not None else np.zeros(PT.shape),
        )
    BK, LC = blocks["K"][1], blocks["L"][1]
    nZ = T.shape[0]
    I, O = np.eye(nZ), np.zeros((nZ, nZ))
    lmi = cp.bmat(
        [
            [phi, PT.T, PT.T, BK.T, LC.T],
            [PT, -mu_k * I, O, O, O],
            [PT, O, -mu_l * I, O, O],
            [BK, O, O, -mu_k * I, O],
            [LC, O, O, O, -mu_l * I],
        ]
    )
    variables = {"P": P, "mu_k": mu_k, "mu_l": mu_l}
    for kind in ("K", "L"):
        if blocks[kind][0] is not None:
            variables[f"g{kind}"] = blocks[kind][0]
    result = _minimise_margin(lmi, cons, "Theorem 1 (1.43)", variables)
    return _with_gains(sys, result)


def _with_gains(sys: PolySystem, r: MarginResult) -> MarginResult:
    """K_k = K_δ,k / μk, L_k = L_δ,k / μl, unpacked into matrices."""
    zero = PolyGains.zero(sys)
    values = dict(r.values)
    for kind, mats, mu in (("K", zero.K, "mu_k"), ("L", zero.L, "mu_l")):
        g = values.get(f"g{kind}")
        flat = np.zeros(sum(m.size for m in mats)) if g is None else g / values[mu]
        at = 0
        for k, M in enumerate(mats, start=1):
            values[f"{kind}{k}"] = flat[at : at + M.size].reshape(M.shape)
            at += M.size
    return MarginResult(r.margin, r.solver, r.status, values)


# ------------------------------------------------------------------ analysis certificate
def analysis(
    AA: tuple[np.ndarray, ...],
    *,
    split: tuple[float, float] = (0.5, 0.5),
    slack: bool = True,
    blocks: tuple[int, ...] | None = None,
    p_max: float = 1e3,
) -> MarginResult:
    """The certificate of a closed loop with fixed gains (this project's, README#g10):
    min t s.t. 𝒯^T(𝒫𝓜 + 𝓜^T𝒫)𝒯 + blkdiag(0, S) <= t I, I <= Pc, Po <= p_max I, t >= -1,
    S in the Gram null space; t* < 0 certifies global asymptotic stability of the polynomial
    closed loop, with V = Z^T P Z."""
    q = AA[0].shape[0]
    T = reduction(q)
    Mop = lyapunov_operator(AA, split)
    P, _, cons = _lyapunov_variable(q // 2, blocks, p_max)
    Q = T.T @ script_P(P, q) @ Mop @ T
    Q = Q + Q.T
    if slack:
        S, extra = _slack(q)
        cons += extra
        Q = Q + cp.bmat(
            [[np.zeros((q, q)), np.zeros((q, S.shape[0]))], [np.zeros((S.shape[0], q)), S]]
        )
    return _minimise_margin(Q, cons, "analysis LMI", {"P": P})


def lyapunov_rate(AA: tuple[np.ndarray, ...], P: np.ndarray, Z: np.ndarray) -> np.ndarray:
    """V'(Z) = 2 Z^T P Z' for each row of Z (the sampled check of a certificate)."""
    return 2 * np.einsum("ij,ij->i", Z @ P, polynomial_field(list(AA), Z))


def gram_diagonal(AA: tuple[np.ndarray, ...], P: np.ndarray) -> np.ndarray:
    """The diagonal of the quartic Gram block Q22 = T_2^T (𝒢 + 𝒢^T) T_2, 𝒢 = (P ⊗ I_q)
    M_{2,2}(𝔸3), at the monomials z_j^2 (j = 0..q-1): an entry that is 0 for every P and every
    gain makes (1.30) and (1.43) infeasible (README#g11)."""
    q = AA[0].shape[0]
    G = np.kron(P, np.eye(q)) @ M_op(AA[2], 2, 2, q)
    T2 = T_matrix(q, 2)
    Q22 = T2.T @ (G + G.T) @ T2
    squares = [monomials(q, 2).index((j, j)) for j in range(q)]
    return np.diag(Q22)[squares]


# ------------------------------------------------------------------ two-step design
def decay_feedback(
    A: np.ndarray,
    B: np.ndarray,
    alpha: float,
    parts: tuple[tuple[int, int], ...] | None = None,
    q_max: float | None = None,
) -> tuple[np.ndarray, Certificate]:
    """Linear gain K1 of u = -K1 x with every mode of A - B K1 left of -alpha (R1.15):
    A Q + Q A^T - B Y - Y^T B^T + 2 alpha Q <= -1e-6 I, K1 = Y Q^{-1}, Q and Y block-diagonal
    over ``parts`` ((states, inputs) per subsystem). Without ``q_max``: Q >= I, min ||Y||_F;
    with it: I <= Q <= q_max I, [[κ, Y_i], [Y_i^T, Q_i]] >= 0, min κ."""
    n, m = B.shape
    parts = parts or ((n, m),)
    Q, Qs = _blocks(
        tuple((s, s) for s, _ in parts), lambda r, c: cp.Variable((r, r), symmetric=True)
    )
    Y, Ys = _blocks(tuple((i, s) for s, i in parts), lambda r, c: cp.Variable((r, c)))
    cons = [2 * sym(A @ Q - B @ Y) + 2 * alpha * Q << -1e-6 * np.eye(n)]
    if q_max is None:
        cons.append(Q >> np.eye(n))
        objective = cp.norm(Y, "fro")
    else:
        kappa = cp.Variable()
        cons += [Q >> np.eye(n), Q << q_max * np.eye(n)]
        cons += [
            cp.bmat([[kappa * np.eye(Yi.shape[0]), Yi], [Yi.T, Qi]]) >> 0 for Yi, Qi in zip(Ys, Qs)
        ]
        objective = kappa
    solver, status = solve(
        cp.Problem(cp.Minimize(objective), cons), f"decay-rate {alpha} state feedback"
    )
    K = Y.value @ np.linalg.inv(Q.value)
    eig = np.linalg.eigvals(A - B @ K)
    return K, _checked(
        f"decay-rate {alpha} state feedback", solver, status, eig, alpha, {"Q": Q.value}
    )


def decay_observer(
    AD: np.ndarray,
    C: np.ndarray,
    beta: float,
    parts: tuple[tuple[int, int], ...] | None = None,
    p_max: float = 1e3,
    per_block: bool = False,
) -> tuple[np.ndarray, Certificate]:
    """Linear observer gain L1 with every mode of A^D - L1 C left of -beta (R1.16):
    Po A^D + A^D^T Po - W C - C^T W^T + 2 beta Po <= -1e-6 I, I <= Po <= p_max I, L1 = Po^{-1} W,
    Po and W block-diagonal over ``parts`` ((states, outputs)); min ||W||_F, or
    Σ_i ||W_i||_F^2 with ``per_block``."""
    n, p = C.shape[1], C.shape[0]
    parts = parts or ((n, p),)
    Po, _ = _blocks(
        tuple((s, s) for s, _ in parts), lambda r, c: cp.Variable((r, r), symmetric=True)
    )
    W, Ws = _blocks(parts, lambda r, c: cp.Variable((r, c)))
    cons = [
        2 * sym(Po @ AD - W @ C) + 2 * beta * Po << -1e-6 * np.eye(n),
        Po >> np.eye(n),
        Po << p_max * np.eye(n),
    ]
    objective = sum(cp.sum_squares(Wi) for Wi in Ws) if per_block else cp.norm(W, "fro")
    solver, status = solve(cp.Problem(cp.Minimize(objective), cons), f"decay-rate {beta} observer")
    L = np.linalg.solve(Po.value, W.value)
    eig = np.linalg.eigvals(AD - L @ C)
    return L, _checked(f"decay-rate {beta} observer", solver, status, eig, beta, {"Po": Po.value})


def _checked(
    name: str, solver: str, status: str, eig: np.ndarray, rate: float, extra: dict
) -> Certificate:
    """The returned gain must place every mode left of -rate (to 1e-4): else the solver's
    "optimal" is rejected."""
    worst = float(eig.real.max())
    if worst > -rate + 1e-4:
        raise SynthesisInfeasible(
            name,
            f"{status} but the gain fails verification (max Re(eig) {worst:.6g} > {-rate})",
            solver,
        )
    return Certificate(solver, status, -rate - worst, eig, extra)


def check_certificate(result: MarginResult, name: str) -> MarginResult:
    """A margin result that certifies (t* < 0), or :class:`SynthesisInfeasible` naming the
    solver status and the margin."""
    if not result.margin < 0:
        raise SynthesisInfeasible(
            name,
            f"{result.status} with margin t* = {result.margin:.4g} >= 0 (no certificate)",
            result.solver,
        )
    return result
