"""Kronecker algebra and the augmented polynomial system (chapter 1 checks A1-A7): identities on
random data of random dimensions."""
from math import comb

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from obs_mujoco.synthesis import kronecker as kr
from obs_mujoco.synthesis import polynomial as pl

RTOL = 1e-10
dims = st.integers(min_value=1, max_value=4)
seeds = st.integers(min_value=0, max_value=2 ** 31)


def close(a: np.ndarray, b: np.ndarray) -> bool:
    return np.allclose(a, b, rtol=RTOL, atol=RTOL * max(1.0, float(np.abs(b).max(initial=0))))


@settings(max_examples=25, deadline=None)
@given(n=dims, m=dims, seed=seeds)
def test_commutation(n: int, m: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    a, b = rng.normal(size=m), rng.normal(size=n)
    U = kr.commutation(n, m)
    assert close(U @ np.kron(a, b), np.kron(b, a))
    assert np.array_equal(U.T, kr.commutation(m, n))
    A, B = rng.normal(size=(3, m)), rng.normal(size=(n, 2))
    # B ⊗ A = U_{s×p} (A ⊗ B) U_{q×t} for A p×q, B s×t
    assert close(np.kron(B, A), kr.commutation(n, 3) @ np.kron(A, B) @ kr.commutation(m, 2))


@settings(max_examples=25, deadline=None)
@given(n=dims, seed=seeds)
def test_power_permutation_invariance_1_25(n: int, seed: int) -> None:
    """(1.25): U_{n^i × n^j} X^[i+j] = X^[i+j]."""
    x = np.random.default_rng(seed).normal(size=n)
    for i, j in ((1, 1), (1, 2), (2, 1), (2, 2)):
        assert close(kr.commutation(n ** i, n ** j) @ kr.kron_power(x, i + j), kr.kron_power(x, i + j))


@settings(max_examples=25, deadline=None)
@given(n=dims, seed=seeds)
def test_reduced_powers_and_T(n: int, seed: int) -> None:
    x = np.random.default_rng(seed).normal(size=n)
    for j in (2, 3):
        assert kr.alpha(n, j) == comb(n + j - 1, j) == len(kr.monomials(n, j))
        assert close(kr.T_matrix(n, j) @ kr.reduced_power(x, j), kr.kron_power(x, j))
        assert close(kr.T_pinv(n, j) @ kr.T_matrix(n, j), np.eye(kr.alpha(n, j)))


def test_vec_mat_conventions() -> None:
    rng = np.random.default_rng(0)
    A, B, C = rng.normal(size=(2, 3)), rng.normal(size=(3, 4)), rng.normal(size=(4, 5))
    assert close(kr.vec(A @ B @ C), np.kron(C.T, A) @ kr.vec(B))
    v, a, b = rng.normal(size=6), rng.normal(size=2), rng.normal(size=3)
    assert np.isclose(v @ np.kron(a, b), a @ kr.mat(v, 2, 3) @ b)
    M = rng.normal(size=(2, 3))
    assert np.array_equal(kr.mat(kr.vec(M.T), 2, 3), M)


@settings(max_examples=20, deadline=None)
@given(n=st.integers(1, 3), e_seed=seeds)
def test_power_difference_expansions_1_9_1_10(n: int, e_seed: int) -> None:
    rng = np.random.default_rng(e_seed)
    x, e = rng.normal(size=n), rng.normal(size=n)
    xh = x - e
    k = np.kron
    assert close(kr.kron_power(x, 2) - kr.kron_power(xh, 2), k(x, e) + k(e, x) - k(e, e))
    x2, e2 = kr.kron_power(x, 2), kr.kron_power(e, 2)
    rhs = (k(x2, e) + k(k(x, e), x) - k(x, e2) + k(e, x2) - k(k(e, x), e) - k(e2, x)
           + kr.kron_power(e, 3))
    assert close(kr.kron_power(x, 3) - kr.kron_power(xh, 3), rhs)


@pytest.mark.parametrize("i,j", [(1, 1), (1, 2), (2, 1), (2, 2), (3, 1), (1, 3)])
def test_M_operator_identity_and_lemma1(i: int, j: int) -> None:
    """K9: X^[i]^T (P ⊗ I) M_ij(A) X^[j] = X^T P A X^[i+j-1]; Lemma 1 (1.34) with the
    corrected factor I_{q^{i-1}}: M_ij(G H) = (G ⊗ I) M_ij(H)."""
    rng = np.random.default_rng(10 * i + j)
    q = 3
    P = rng.normal(size=(q, q))
    P = P + P.T
    A = rng.normal(size=(q, q ** (i + j - 1)))
    x = rng.normal(size=q)
    lhs = kr.kron_power(x, i) @ np.kron(P, np.eye(q ** (i - 1))) @ kr.M_op(A, i, j, q) \
        @ kr.kron_power(x, j)
    assert np.isclose(lhs, x @ P @ A @ kr.kron_power(x, i + j - 1), rtol=RTOL)
    G, H = rng.normal(size=(2, 4)), rng.normal(size=(4, q ** (i + j - 1)))
    assert close(kr.M_op(G @ H, i, j, q), np.kron(G, np.eye(q ** (i - 1))) @ kr.M_op(H, i, j, q))


def random_system(seed: int, n: int = 3, m: int = 1, p: int = 2) -> tuple[pl.PolySystem,
                                                                           pl.PolyGains]:
    rng = np.random.default_rng(seed)
    A = tuple(kr.symmetric_coefficients(rng.normal(size=(n, kr.alpha(n, k))), n, k)
              for k in (1, 2, 3))
    sys = pl.PolySystem(A, rng.normal(size=(n, m)), rng.normal(size=(p, n)))
    gains = pl.PolyGains(tuple(rng.normal(size=(m, n ** k)) for k in (1, 2, 3)),
                         tuple(rng.normal(size=(n, p ** k)) for k in (1, 2, 3)))
    return sys, gains


def direct_rates(sys: pl.PolySystem, g: pl.PolyGains, x: np.ndarray,
                 xh: np.ndarray) -> np.ndarray:
    """[X'; X' - X̂'] from (1.4), (1.5), (1.7) directly."""
    u = -kr.polynomial_field(list(g.K), xh)
    dx = kr.polynomial_field(list(sys.A), x) + sys.B @ u
    y, yh = sys.C @ x, sys.C @ xh
    dxh = (kr.polynomial_field(list(sys.A), xh) + sys.B @ u
           + sum(L @ (kr.kron_power(y, k) - kr.kron_power(yh, k)) for k, L in enumerate(g.L, 1)))
    return np.concatenate([dx, dx - dxh])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_augmented_system_matches_direct_A4(seed: int) -> None:
    sys, g = random_system(seed)
    rng = np.random.default_rng(100 + seed)
    x, xh = rng.normal(size=3), rng.normal(size=3)
    Z = np.concatenate([x, x - xh])
    assert close(pl.augmented_rate(pl.augmented(sys, g), Z), direct_rates(sys, g, x, xh))


def test_book_block_form_A5() -> None:
    """The book's (1.11) with the orderings Z2, Z3 and the signs of (1.7) and (1.10)."""
    sys, g = random_system(3)
    n = 3
    rng = np.random.default_rng(7)
    x, e = rng.normal(size=n), rng.normal(size=n)
    k = np.kron
    B = sys.B
    A1, A2, A3 = sys.A
    K1, K2, K3 = g.K
    L1, L2, L3 = g.L
    C2, C3 = kr.matrix_power(sys.C, 2), kr.matrix_power(sys.C, 3)
    F2, F3 = A2 - L2 @ C2, A3 - L3 @ C3
    O = np.zeros((n, n))
    Abar1 = np.block([[A1 - B @ K1, B @ K1], [O, A1 - L1 @ sys.C]])
    Z2 = [kr.kron_power(x, 2), k(e, x), k(x, e), kr.kron_power(e, 2)]
    x2, e2 = kr.kron_power(x, 2), kr.kron_power(e, 2)
    Z3 = [kr.kron_power(x, 3), k(e, x2), k(k(x, e), x), k(e2, x), k(x2, e), k(k(e, x), e),
          k(x, e2), kr.kron_power(e, 3)]
    top2 = [A2 - B @ K2, B @ K2, B @ K2, -B @ K2]
    bot2 = [np.zeros_like(F2), F2, F2, -F2]
    signs3 = [1, 1, -1, 1, -1, -1, 1]
    top3 = [A3 - B @ K3] + [s * B @ K3 for s in signs3]
    bot3 = [np.zeros_like(F3)] + [s * F3 for s in signs3]
    Z = np.concatenate([x, e])
    book = (Abar1 @ Z
            + np.concatenate([sum(M @ z for M, z in zip(top2, Z2)),
                              sum(M @ z for M, z in zip(bot2, Z2))])
            + np.concatenate([sum(M @ z for M, z in zip(top3, Z3)),
                              sum(M @ z for M, z in zip(bot3, Z3))]))
    assert close(book, pl.augmented_rate(pl.augmented(sys, g), Z))


@pytest.mark.parametrize("split,extra", [((0.5, 0.5), 0.0), ((1.0, 1.0), 1.0)])
def test_lyapunov_operator_A6(split: tuple[float, float], extra: float) -> None:
    """𝒵^T(𝒫𝓜 + 𝓜^T𝒫)𝒵 = V' (+ 2 Z^T P 𝔸2 Z^[2] with the book's split); 𝒯 𝒵~ = 𝒵."""
    sys, g = random_system(4)
    AA = pl.augmented(sys, g)
    q = 6
    rng = np.random.default_rng(8)
    Z = rng.normal(size=q)
    P = rng.normal(size=(q, q))
    P = P @ P.T
    ZZ = np.concatenate([Z, kr.kron_power(Z, 2)])
    SP = pl.script_P(P, q)
    Mop = pl.lyapunov_operator(AA, split)
    quad = ZZ @ (SP @ Mop + Mop.T @ SP) @ ZZ
    vdot = 2 * Z @ P @ pl.augmented_rate(AA, Z)
    assert np.isclose(quad, vdot + extra * 2 * Z @ P @ AA[1] @ kr.kron_power(Z, 2), rtol=RTOL)
    assert close(pl.reduction(q) @ np.concatenate([Z, kr.reduced_power(Z, 2)]), ZZ)


def test_gain_affine_decomposition_A7() -> None:
    """𝓜 = 𝒜 + ℬ𝒦 + ℒ𝒞: 𝓜 minus its value at K = L = 0 is the sum over gain entries of the
    entry times the direction used by Theorem 1."""
    sys, g = random_system(5)
    for split in ((0.5, 0.5), (1.0, 1.0)):
        full = pl.lyapunov_operator(pl.augmented(sys, g), split) @ pl.reduction(6)
        zero = pl.lyapunov_operator(pl.augmented(sys, pl.PolyGains.zero(sys)), split) \
            @ pl.reduction(6)
        dK = pl._gain_directions(sys, split, "K")
        dL = pl._gain_directions(sys, split, "L")
        gk = np.concatenate([k.ravel() for k in g.K])
        gl = np.concatenate([L.ravel() for L in g.L])
        recon = zero + sum(v * D for v, D in zip(gk, dK)) + sum(v * D for v, D in zip(gl, dL))
        assert close(recon, full)


def test_gram_null_space_vanishes_on_every_Z() -> None:
    """w^T S w = 0 for every S in the null space and every Z (w = Z~^[2])."""
    q = 3
    N = pl.gram_null_space(q)
    rng = np.random.default_rng(9)
    _, _, Vt = np.linalg.svd(N)
    basis = Vt[np.linalg.matrix_rank(N):]
    for coeffs in rng.normal(size=(3, len(basis))):
        S = (coeffs @ basis).reshape(6, 6)
        S = (S + S.T) / 2
        w = kr.reduced_power(rng.normal(size=q), 2)
        assert abs(w @ S @ w) < 1e-10


@pytest.mark.parametrize("k", [0, 1, 2, 3])
def test_kron_power_of_each_row_of_a_batch(k: int) -> None:
    """A 3 × 2 batch: row r of the result is x_r^[k] = x_r ⊗ ... ⊗ x_r (k factors)."""
    X = np.array([[1.0, 2.0], [-0.5, 3.0], [0.0, 1.5]])
    rows = []
    for x in X:
        p = np.ones(1)
        for _ in range(k):
            p = np.kron(x, p)
        rows.append(p)
    np.testing.assert_array_equal(kr.kron_power(X, k), np.array(rows))
    np.testing.assert_array_equal(kr.kron_power(X[1], k), rows[1])


def test_vec_stacks_columns() -> None:
    np.testing.assert_array_equal(kr.vec(np.array([[1, 2, 3], [4, 5, 6]])), [1, 4, 2, 5, 3, 6])
