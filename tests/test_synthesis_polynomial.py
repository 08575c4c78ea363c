"""Chapter 1's polynomial syntheses checked without the solver's word: the augmented system
against the plant and observer written out, the interconnection operators, the decay-rate
gains (poles, block structure, rejection), and the analysis certificate sampled along V'."""
from __future__ import annotations

import numpy as np
import pytest

from obs_mujoco.errors import SynthesisInfeasible
from shared import after_solve, zero_if
from obs_mujoco.synthesis import polynomial as poly
from obs_mujoco.synthesis.kronecker import kron_power, polynomial_field
from obs_mujoco.synthesis.polynomial import (PolyGains, PolySystem, analysis, augmented,
                                             augmented_rate, check_certificate, decay_feedback,
                                             decay_observer, decentralized, isolated,
                                             lyapunov_rate, theorem1)

RNG = np.random.default_rng(11)
N = 4
PARTS = [np.array([0, 1]), np.array([2, 3])]


def sym_coeffs(n: int, k: int, rng) -> np.ndarray:
    """Random A_k with the symmetric Kronecker structure (invariant under factor swaps)."""
    from itertools import permutations
    raw = rng.standard_normal((n,) + (n,) * k) * 0.3
    out = np.zeros_like(raw)
    perms = list(permutations(range(1, k + 1)))
    for p in perms:
        out += np.transpose(raw, (0,) + p)
    return (out / len(perms)).reshape(n, n ** k)


A_FULL = (RNG.standard_normal((N, N)) * 0.5, sym_coeffs(N, 2, RNG), sym_coeffs(N, 3, RNG))
B2 = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])
C2 = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]])


def test_isolated_and_decentralised_models_keep_own_monomials_only():
    x = RNG.standard_normal(N)
    for k in (1, 2, 3):
        Ak = A_FULL[k - 1]
        AD = decentralized(Ak, PARTS, k)
        want = np.zeros(N)
        for idx in PARTS:
            xi = np.zeros(N)
            xi[idx] = x[idx]
            want[idx] = (Ak @ kron_power(xi, k))[idx]
            np.testing.assert_allclose(isolated(Ak, idx, k) @ kron_power(x[idx], k),
                                       (Ak @ kron_power(xi, k))[idx], rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(AD @ kron_power(x, k), want, rtol=1e-12, atol=1e-14)


def test_augmented_system_is_the_plant_and_observer_written_out():
    """Z = [X; eps]: X' = Σ A_k X^[k] - B Σ K_k X̂^[k],  X̂' = Σ A^D_k X̂^[k] + B U
    + Σ L_k (Y^[k] - (C X̂)^[k]), eps' = X' - X̂' (decentralised model, nonzero gains)."""
    sys = PolySystem(A_FULL, B2, C2)
    AD = tuple(decentralized(A_FULL[k - 1], PARTS, k) for k in (1, 2, 3))
    K = tuple(RNG.standard_normal((2, N ** k)) * 0.2 for k in (1, 2, 3))
    L = tuple(RNG.standard_normal((N, 2 ** k)) * 0.2 for k in (1, 2, 3))
    AA = augmented(sys, PolyGains(K, L), AD)
    X, Xh = RNG.standard_normal(N), RNG.standard_normal(N)
    U = -polynomial_field(list(K), Xh)
    Xd = polynomial_field(list(A_FULL), X) + B2 @ U
    Y = C2 @ X
    Xhd = (polynomial_field(list(AD), Xh) + B2 @ U
           + sum(Lk @ (kron_power(Y, k) - kron_power(C2 @ Xh, k))
                 for k, Lk in enumerate(L, start=1)))
    Z = np.concatenate([X, X - Xh])
    np.testing.assert_allclose(augmented_rate(AA, Z), np.concatenate([Xd, Xd - Xhd]),
                               rtol=1e-10, atol=1e-12)
    # centralised by default
    AAc = augmented(sys, PolyGains(K, L))
    Xhd_c = Xhd - polynomial_field(list(AD), Xh) + polynomial_field(list(A_FULL), Xh)
    np.testing.assert_allclose(augmented_rate(AAc, Z), np.concatenate([Xd, Xd - Xhd_c]),
                               rtol=1e-10, atol=1e-12)


def test_zero_gains_have_the_shapes_of_1_5_and_1_7():
    g = PolyGains.zero(PolySystem(A_FULL, B2, C2))
    assert [k.shape for k in g.K] == [(2, 4), (2, 16), (2, 64)]
    assert [l.shape for l in g.L] == [(4, 2), (4, 4), (4, 8)]
    assert not any(k.any() for k in g.K + g.L)


A_WEAK = np.array([[0.0, 1.0, 0.1, 0.0], [1.0, 0.0, 0.0, 0.1], [0.1, 0.0, 0.0, 1.0],
                   [0.0, 0.1, 1.0, 0.0]])   # two unstable subsystems, weakly coupled


def test_decay_feedback_places_every_mode_and_keeps_the_block_structure():
    A = A_WEAK
    K, cert = decay_feedback(A, B2, 0.7, parts=((2, 1), (2, 1)))
    assert np.linalg.eigvals(A - B2 @ K).real.max() < -0.7
    assert not K[0, 2:].any() and not K[1, :2].any()              # u_i sees its own states
    assert cert.margin == pytest.approx(-0.7 - np.linalg.eigvals(A - B2 @ K).real.max())
    Q = cert.extra["Q"]
    assert not Q[:2, 2:].any() and np.linalg.eigvalsh(Q).min() >= 1 - 1e-3   # solver tolerance
    K2, cert2 = decay_feedback(A, B2, 0.7, q_max=50.0)
    assert np.linalg.eigvals(A - B2 @ K2).real.max() < -0.7
    assert np.linalg.eigvalsh(cert2.extra["Q"]).max() <= 50 * (1 + 1e-6)


def test_decay_observer_places_every_mode():
    AD = A_WEAK
    for per_block in (False, True):
        L, cert = decay_observer(AD, C2, 0.9, parts=((2, 1), (2, 1)), per_block=per_block)
        assert np.linalg.eigvals(AD - L @ C2).real.max() < -0.9
        assert not L[:2, 1].any() and not L[2:, 0].any()           # local outputs only
        assert np.linalg.eigvalsh(cert.extra["Po"]).max() <= 1e3 * (1 + 1e-6)


def test_a_gain_short_of_the_rate_is_rejected(monkeypatch):
    after_solve(monkeypatch, poly, zero_if(lambda v: v.attributes["symmetric"]))
    A = np.array([[0.5, 0.0], [0.0, -1.0]])
    with pytest.raises(SynthesisInfeasible, match=r"'decay-rate 0.5 state feedback' infeasible:"
                       r" solver status optimal but the gain fails verification \(max Re\(eig\)"
                       r" 0.5 > -0.5\)"):
        decay_feedback(A, np.eye(2), 0.5)
    with pytest.raises(SynthesisInfeasible, match=r"'decay-rate 0.5 observer'.*max Re\(eig\) "
                                                  r"0.5 > -0.5"):
        decay_observer(A, np.eye(2), 0.5)


def cubic_damped(n: int = 2) -> PolySystem:
    """x' = A1 x - x∘x∘x + u, y = x: stable, with a negative quartic Lyapunov rate."""
    A1 = np.array([[-1.0, 0.5], [-0.5, -1.0]])
    A3 = np.zeros((n, n ** 3))
    for i in range(n):
        A3[i, i * n * n + i * n + i] = -1.0
    return PolySystem((A1, np.zeros((n, n * n)), A3), np.eye(n), np.eye(n))


def test_analysis_certifies_a_stable_cubic_loop_and_V_dot_is_negative():
    sys = cubic_damped()
    AA = augmented(sys, PolyGains.zero(sys))
    r = check_certificate(analysis(AA), "cubic loop")
    assert -1 <= r.margin < 0 and r.solver == "CLARABEL"
    P = r.values["P"]
    assert np.linalg.eigvalsh(P).min() >= 1 - 1e-6
    Z = RNG.standard_normal((500, 4)) * np.array([[0.1], [1.0], [5.0], [0.01]])[
        RNG.integers(0, 4, 500)]
    assert lyapunov_rate(AA, P, Z).max() < 0                       # sampled V' < 0


def test_an_unstable_loop_has_no_certificate():
    sys = cubic_damped()
    unstable = PolySystem((sys.A[0] + 2 * np.eye(2),) + sys.A[1:], sys.B, sys.C)
    r = analysis(augmented(unstable, PolyGains.zero(unstable)))
    assert r.margin >= 0
    with pytest.raises(SynthesisInfeasible, match=r"'open loop' infeasible: solver status "
                                                  r"optimal with margin t\* = .* >= 0 \(no "
                                                  r"certificate\)"):
        check_certificate(r, "open loop")


def test_theorem1_unpacks_its_gains():
    sys = cubic_damped()
    r = theorem1(sys, gains="zero")
    for k, shape in ((1, (2, 2)), (2, (2, 4)), (3, (2, 8))):
        assert r.values[f"K{k}"].shape == shape and not r.values[f"K{k}"].any()
    assert "gK" not in r.values and r.values["mu_k"] > 0
    free = theorem1(sys, slack=True)
    assert free.margin <= r.margin + 1e-6                          # free gains can only help
    assert free.values["K1"].shape == (2, 2) and free.values["L3"].shape == (2, 8)
    np.testing.assert_allclose(free.values["K1"].ravel(),
                               free.values["gK"][:4] / free.values["mu_k"], rtol=1e-12)


def test_gram_diagonal_is_the_quartic_rate_along_each_axis():
    """At Z = c e_j only z_j^2 of the reduced quadratic basis is nonzero, so the quartic Gram
    block's diagonal entry at z_j^2 is the quartic part of V' = 2 Z^T P 𝔸3 Z^[3] along e_j:
    2 e_j^T P 𝔸3 e_j^[3]."""
    from obs_mujoco.synthesis.polynomial import gram_diagonal
    sys = cubic_damped()
    rng = np.random.default_rng(21)
    K = tuple(rng.standard_normal((2, 2 ** k)) * 0.3 for k in (1, 2, 3))
    L = tuple(rng.standard_normal((2, 2 ** k)) * 0.3 for k in (1, 2, 3))
    AA = augmented(sys, PolyGains(K, L))
    q = AA[0].shape[0]
    Araw = rng.standard_normal((q, q))
    P = Araw @ Araw.T + np.eye(q)
    diag = gram_diagonal(AA, P)
    assert diag.shape == (q,)
    for j in range(q):
        e = np.eye(q)[j]
        assert diag[j] == pytest.approx(2 * e @ P @ AA[2] @ kron_power(e, 3), rel=1e-12,
                                        abs=1e-12)
    plain = gram_diagonal(augmented(sys, PolyGains.zero(sys)), np.eye(q))
    np.testing.assert_allclose(plain, [-2.0, -2.0, -2.0, -2.0])   # the cubic damping, P = I


@pytest.mark.parametrize("q_max", [None, 50.0])
def test_decay_feedback_on_a_scalar_plant_is_the_minimum_gain(q_max):
    """x' = a x + u: the LMI 2(aQ - Y) + 2αQ <= -1e-6 with Q >= 1 is met with least |Y| (or least
    κ >= Y²/Q) at Q = 1, Y = a + α + 5e-7: the pole sits at -α - 5e-7."""
    a, alpha = 0.4, 0.7
    K, cert = decay_feedback(np.array([[a]]), np.array([[1.0]]), alpha, q_max=q_max)
    assert K[0, 0] == pytest.approx(a + alpha + 5e-7, abs=2e-7)
    assert cert.extra["Q"][0, 0] == pytest.approx(1.0, abs=1e-6)
    assert (cert.solver, cert.status) == ("CLARABEL", "optimal")
    np.testing.assert_allclose(cert.eigenvalues, [a - K[0, 0]], rtol=1e-12)


@pytest.mark.parametrize("per_block", [False, True])
def test_decay_observer_on_a_scalar_plant_is_the_minimum_gain(per_block):
    a, beta = -0.2, 0.9
    L, cert = decay_observer(np.array([[a]]), np.array([[1.0]]), beta, per_block=per_block)
    assert L[0, 0] == pytest.approx(a + beta + 5e-7, abs=2e-7)
    assert (cert.solver, cert.status) == ("CLARABEL", "optimal")
    np.testing.assert_allclose(cert.eigenvalues, [a - L[0, 0]], rtol=1e-12)
    assert cert.margin == pytest.approx(-beta - (a - L[0, 0]), rel=1e-12)


def test_infeasible_decay_designs_and_analysis_name_themselves():
    with pytest.raises(SynthesisInfeasible, match=r"^synthesis 'decay-rate 0.7 state feedback' "
                                                  r"infeasible"):
        decay_feedback(np.array([[0.4]]), np.array([[1.0]]), 0.7, q_max=0.5)   # 1 <= Q <= 0.5
    with pytest.raises(SynthesisInfeasible, match=r"^synthesis 'decay-rate 0.9 observer' "
                                                  r"infeasible"):
        decay_observer(np.array([[0.4]]), np.array([[1.0]]), 0.9, p_max=0.5)
    sys = cubic_damped()
    with pytest.raises(SynthesisInfeasible, match=r"^synthesis 'analysis LMI' infeasible"):
        analysis(augmented(sys, PolyGains.zero(sys)), p_max=0.5)


def test_a_rejected_gain_names_the_solver(monkeypatch):
    after_solve(monkeypatch, poly, zero_if(lambda v: v.attributes["symmetric"]))
    with pytest.raises(SynthesisInfeasible, match=r"fails verification .* \(CLARABEL\)$"):
        decay_feedback(np.array([[0.5, 0.0], [0.0, -1.0]]), np.eye(2), 0.5)


@pytest.mark.parametrize("margin", [0.0, 0.5])
def test_a_margin_that_is_not_negative_is_no_certificate(margin):
    from obs_mujoco.synthesis.polynomial import MarginResult
    r = MarginResult(margin, "SCS", "optimal", {})
    with pytest.raises(SynthesisInfeasible, match=rf"^synthesis 'm' infeasible: solver status "
                                                  rf"optimal with margin t\* = {margin:g} >= 0 "
                                                  rf"\(no certificate\) \(SCS\)$"):
        check_certificate(r, "m")
    assert check_certificate(MarginResult(-1e-12, "SCS", "optimal", {}), "m").margin == -1e-12


def test_lyapunov_rate_of_a_linear_field():
    """V' = 2 zᵀ P A1 z when the quadratic and cubic parts are zero."""
    A1 = np.array([[-1.0, 2.0], [0.5, -3.0]])
    P = np.array([[2.0, 0.3], [0.3, 1.0]])
    Z = RNG.standard_normal((7, 2))
    AA = (A1, np.zeros((2, 4)), np.zeros((2, 8)))
    np.testing.assert_allclose(poly.lyapunov_rate(AA, P, Z),
                               [2 * z @ P @ A1 @ z for z in Z], rtol=1e-12)


def test_decay_observer_with_fewer_outputs_than_states():
    """Two states, one output (parts by default: one block of 2 states and 1 output)."""
    AD = np.array([[0.0, 1.0], [0.5, 0.0]])
    C = np.array([[1.0, 0.0]])
    L, cert = decay_observer(AD, C, 0.5)
    assert L.shape == (2, 1) and np.linalg.eigvals(AD - L @ C).real.max() < -0.5


def test_a_pole_exactly_at_the_tolerance_is_accepted(monkeypatch):
    """K placing the pole at exactly -rate + 1e-4 passes the check (the bound is inclusive)."""
    rate = 0.5
    y = -(-rate + 1e-4)

    def place(variables):
        for v in variables:
            v.value = np.ones(v.shape) if v.attributes["symmetric"] else np.full(v.shape, y)
    after_solve(monkeypatch, poly, place)
    K, cert = decay_feedback(np.zeros((1, 1)), np.ones((1, 1)), rate)
    assert cert.eigenvalues.real.max() == -rate + 1e-4
    assert cert.margin == -rate - (-rate + 1e-4)


def test_two_input_decay_feedback_and_observer_have_the_least_frobenius_gains():
    """B = C = I: with Q = Po = I the LMI asks sym(Y) >= S = sym(A) + (alpha + 5e-7) I; S is
    positive definite here, so the least |Y|_F is Y = S itself (a least spectral norm would
    accept, e.g., lambda_max(S) I as well)."""
    A, alpha = np.array([[1.0, 2.0], [0.0, 1.0]]), 0.5
    S = (A + A.T) / 2 + (alpha + 5e-7) * np.eye(2)
    K, cert = decay_feedback(A, np.eye(2), alpha)
    np.testing.assert_allclose(K, S, atol=2e-6)
    np.testing.assert_allclose(cert.extra["Q"], np.eye(2), atol=2e-6)
    L, cert = decay_observer(A, np.eye(2), alpha)
    np.testing.assert_allclose(L, S, atol=2e-6)
