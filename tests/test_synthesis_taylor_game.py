"""Exact answers of the truncated Taylor models (chapter 1's polynomial model) and of the
policy-iteration pieces of chapter 3 (critic fit, policy improvement, and Algorithm 1 reaching
the discrete LQR gain on a single unit)."""
from __future__ import annotations

from math import cos, factorial, sin

import numpy as np
import pytest
from scipy.linalg import solve_discrete_are, solve_discrete_lyapunov

from obs_mujoco.synthesis.graphical_game import (Episodes, fit_critic, improved_gain,
                                                 policy_iteration, quadratic_basis,
                                                 weights_to_matrix)
from obs_mujoco.synthesis.kronecker import polynomial_field
from obs_mujoco.synthesis.taylor import Truncated, kronecker_coefficients


# ---- truncated polynomials ----------------------------------------------------------------

def test_truncated_arithmetic_drops_terms_above_the_degree():
    x = Truncated.variable(2, 2, 0)
    y = Truncated.variable(2, 2, 1)
    p = (1 + x) * (1 - y) * (2 + x)
    assert p.terms == {(0, 0): 2.0, (1, 0): 3.0, (0, 1): -2.0, (2, 0): 1.0, (1, 1): -3.0}
    assert (x * x * x).terms == {}
    assert (2 - x).terms == {(0, 0): 2.0, (1, 0): -1.0}
    assert (x - x).terms == {} and (-x).terms == {(1, 0): -1.0}
    assert ((-x) * x * y).terms == {} and ((-x) + y).terms == {(1, 0): -1.0, (0, 1): 1.0}
    assert (-x).sin_at(0.0).terms == {(1, 0): -1.0}                 # -x, without x^3 (degree 2)
    assert (x + 0.5).terms == {(1, 0): 1.0, (0, 0): 0.5} and (3.0 * y).terms == {(0, 1): 3.0}
    assert Truncated(2, 2, {(1, 0): 0.0, (0, 1): 2.0}).terms == {(0, 1): 2.0}
    assert Truncated(2, 2).terms == {}
    assert Truncated.constant(2, 2, 3).terms == {(0, 0): 3.0}
    assert x.power(0).terms == {(0, 0): 1.0}
    assert (x + y).power(2).terms == {(2, 0): 1.0, (1, 1): 2.0, (0, 2): 1.0}
    assert p.coefficient((1, 0)) == -3.0 == p.coefficient((0, 1, 0)[:2][::-1])
    assert p.coefficient((0, 0)) == 1.0 and p.coefficient((1, 1)) == 0.0


@pytest.mark.parametrize("c", [0.0, 0.7, -2.0])
def test_sin_and_cos_expansions_have_the_taylor_coefficients(c):
    deg = 6
    xi = Truncated.variable(1, deg, 0)
    s, co = xi.sin_at(c), xi.cos_at(c)
    ds = (sin(c), cos(c), -sin(c), -cos(c))
    dc = (cos(c), -sin(c), -cos(c), sin(c))
    for k in range(deg + 1):
        assert s.coefficient((0,) * k) == pytest.approx(ds[k % 4] / factorial(k), abs=1e-15)
        assert co.coefficient((0,) * k) == pytest.approx(dc[k % 4] / factorial(k), abs=1e-15)
    assert s.coefficient((0,) * (deg + 1)) == 0.0
    assert (s.n, s.degree, co.degree) == (1, deg, deg) and (s * xi).coefficient((0,) * deg) \
        == pytest.approx(ds[(deg - 1) % 4] / factorial(deg - 1), abs=1e-15)
    # of a polynomial: sin(c + 2x - y) to degree 3 against the series evaluated at a point
    n = 2
    z = 2 * Truncated.variable(n, 3, 0) - Truncated.variable(n, 3, 1)
    p = z.sin_at(c)
    h = np.array([1e-2, -2e-2])
    val = sum(cf * h[0] ** e[0] * h[1] ** e[1] for e, cf in p.terms.items())
    assert val == pytest.approx(sin(c + 2 * h[0] - h[1]), abs=2e-7)   # |arg|^4 / 24


def test_expansion_needs_a_polynomial_without_constant_term():
    with pytest.raises(ValueError, match="^the expansion needs a polynomial without constant "
                                         "term$"):
        (Truncated.variable(1, 3, 0) + 1.0).sin_at(0.0)


def test_kronecker_coefficients_reproduce_each_homogeneous_part():
    n = 2
    x = [Truncated.variable(n, 3, i) for i in range(n)]
    rows = [x[0] * x[0] * x[1] - 2 * x[1] * x[1] + x[0], 3 * x[0] * x[1] + x[1] * x[1] * x[1]]
    A2 = kronecker_coefficients(rows, 2)
    A3 = kronecker_coefficients(rows, 3)
    A1 = kronecker_coefficients(rows, 1)
    assert A2.shape == (2, 4) and A3.shape == (2, 8)
    v = np.array([0.3, -0.7])
    want = np.array([v[0] ** 2 * v[1] - 2 * v[1] ** 2 + v[0], 3 * v[0] * v[1] + v[1] ** 3])
    np.testing.assert_allclose(polynomial_field([A1, A2, A3], v), want, rtol=1e-14)
    np.testing.assert_allclose(A2 @ np.kron(v, v), [-2 * v[1] ** 2, 3 * v[0] * v[1]],
                               rtol=1e-14)
    np.testing.assert_allclose(A2[:, 1], A2[:, 2])          # symmetric: x1 x2 = x2 x1 split
    np.testing.assert_allclose(kronecker_coefficients(rows[1:], 2), A2[1:], rtol=0)  # one row


# ---- policy iteration (chapter 3) ---------------------------------------------------------

def test_quadratic_basis_and_weights_round_trip():
    z = np.array([[2.0, 3.0], [1.0, -1.0]])
    np.testing.assert_array_equal(quadratic_basis(z), [[4.0, 6.0, 9.0], [1.0, -1.0, 1.0]])
    rng = np.random.default_rng(0)
    W = rng.standard_normal(6)
    P = weights_to_matrix(W, 3)
    np.testing.assert_array_equal(P, P.T)
    Z = rng.standard_normal((5, 3))
    np.testing.assert_allclose(np.einsum("ka,ab,kb->k", Z, P, Z), quadratic_basis(Z) @ W,
                               rtol=1e-13)
    assert P[0, 1] == W[1] / 2 and P[1, 1] == W[3]


def test_critic_fit_is_the_lyapunov_solution_with_zero_residual():
    """z_{k+1} = M z_k with cost z'Qz: the fit gives P = M'PM + Q exactly."""
    M = np.array([[0.9, 0.2], [-0.1, 0.7]])
    Q = np.array([[2.0, 0.3], [0.3, 1.0]])
    z = np.random.default_rng(1).standard_normal((40, 2))
    z_next = z @ M.T
    P, res = fit_critic(z, z_next, np.einsum("ka,ab,kb->k", z, Q, z))
    np.testing.assert_allclose(P, solve_discrete_lyapunov(M.T, Q), rtol=1e-9)
    assert res < 1e-10
    _, res_noisy = fit_critic(z, z_next + 0.1, np.einsum("ka,ab,kb->k", z, Q, z))
    assert res_noisy > 1e-3


def test_improved_gain_minimises_the_stage_cost_plus_critic():
    """u* = argmin ½ R u² + V(z' + b u): -2 b'P z' / (R + 2 b'P b), fitted as K eps."""
    P = np.array([[2.0, 0.5], [0.5, 1.0]])
    b = np.array([0.3, 1.0])
    R = 0.5
    rng = np.random.default_rng(2)
    eps = rng.standard_normal((20, 2))
    K_true = np.array([-0.4, 0.25])
    u = rng.standard_normal(20)
    drift = eps @ np.array([[1.0, 0.1], [0.0, 0.9]]).T
    # choose z_next so that the minimiser is exactly K_true eps
    u_star = eps @ K_true
    scale = -(R + 2 * b @ P @ b) / 2
    Pb = P @ b
    affine = drift + np.outer(u_star * scale / (Pb @ Pb) - drift @ Pb / (Pb @ Pb), Pb)
    z_next = affine + np.outer(u, b)
    np.testing.assert_allclose(improved_gain(P, b, z_next, u, eps, R), K_true, atol=1e-12)
    for k in range(3):                      # and it is the minimiser of the one-step cost
        zp = affine[k]
        cost = lambda v: 0.5 * R * v ** 2 + (zp + b * v) @ P @ (zp + b * v)  # noqa: E731
        assert cost(u_star[k]) <= min(cost(u_star[k] + 1e-3), cost(u_star[k] - 1e-3))


class OneUnit:
    """A single unit z+ = A z + b u with ½(z'Qz + R u²): Algorithm 1 is Hewer's iteration."""

    N, R = 1, 0.5
    A = np.array([[1.0, 0.1], [0.0, 1.05]])
    b = np.array([0.0, 0.1])
    Q = np.eye(2)

    def input_direction(self, i: int) -> np.ndarray:
        return self.b

    def spectral_radius(self, K: np.ndarray) -> float:
        return float(np.abs(np.linalg.eigvals(self.A + np.outer(self.b, K[0]))).max())

    def collect(self, K: np.ndarray, seed: int = 0) -> Episodes:
        rng = np.random.default_rng(seed)
        eps, nxt, us, U = [], [], [], []
        z = rng.standard_normal(2)
        for k in range(400):
            if k % 50 == 0:
                z = rng.standard_normal(2)
            u = K[0] @ z + 0.3 * rng.standard_normal()
            z1 = self.A @ z + self.b * u
            eps.append(z[None])
            nxt.append(z1[None])
            us.append([u])
            U.append([0.5 * (z @ self.Q @ z + self.R * u * u)])
            z = z1
        return Episodes(np.array(eps), np.array(nxt), np.array(us), np.array(U))


@pytest.mark.parametrize("critic", ["global", "local"])
def test_policy_iteration_reaches_the_lqr_gain_on_one_unit(critic):
    game = OneUnit()
    K0 = np.array([[-5.0, -8.0]])
    assert game.spectral_radius(K0) < 1
    hist = policy_iteration(game, game.collect, K0, iterations=6, critic=critic)
    P = solve_discrete_are(game.A, game.b[:, None], game.Q, np.array([[game.R]]))
    K_lqr = -(game.b @ P @ game.A) / (game.R + game.b @ P @ game.b)
    np.testing.assert_allclose(hist.K[-1][0], K_lqr, rtol=0.03)
    assert len(hist.K) == 7 and len(hist.rho) == 7 and len(hist.dK) == 6
    assert hist.rho[0] == game.spectral_radius(K0) and all(r < 1 for r in hist.rho)
    assert hist.dK[0] == pytest.approx(np.abs(hist.K[1] - hist.K[0]).max())
    assert hist.dK[-1] < 0.05 * hist.dK[0]
    assert all(0 < r < 0.5 for r in hist.residual)
    rec = hist.record()
    assert rec["K"][0] == K0.tolist() and rec["rho"] == hist.rho and rec["dK"] == hist.dK
    assert rec["residual"] == hist.residual


def test_policy_iteration_names_a_bad_critic():
    with pytest.raises(ValueError, match="^critic must be global or local, got 'both'$"):
        policy_iteration(OneUnit(), OneUnit().collect, np.zeros((1, 2)), 1, critic="both")


class Units:
    """N uncoupled copies of :class:`OneUnit`, unit i's data drawn with seed i."""

    R = OneUnit.R

    def __init__(self, N: int) -> None:
        self.N = N

    def input_direction(self, i: int) -> np.ndarray:
        b = np.zeros(2 * self.N)
        b[2 * i:2 * i + 2] = OneUnit.b
        return b

    def spectral_radius(self, K: np.ndarray) -> float:
        return max(OneUnit().spectral_radius(K[i:i + 1]) for i in range(self.N))

    def collect(self, K: np.ndarray) -> Episodes:
        parts = [OneUnit().collect(K[i:i + 1], seed=i) for i in range(self.N)]
        return Episodes(*(np.concatenate([getattr(p, f) for p in parts], axis=1)
                          for f in ("eps", "eps_next", "u", "U")))


def test_the_local_critic_of_each_unit_sees_its_own_data_only():
    """With three uncoupled units the local critic of unit i is the one-unit run on unit i's data,
    to the last bit; the global critic fits all four errors and lands elsewhere (near the same
    LQR gain)."""
    K0 = [[-5, -8], [-4, -7], [-5, -7]]                 # integers: the gains are floats
    game = Units(3)
    local = policy_iteration(game, game.collect, K0, iterations=3, critic="local")
    for i in range(3):
        alone = policy_iteration(OneUnit(), lambda K, i=i: OneUnit().collect(K, seed=i),
                                 np.array(K0[i:i + 1], float), iterations=3)
        np.testing.assert_allclose(local.K[-1][i], alone.K[-1][0], rtol=1e-12)
    default = policy_iteration(game, game.collect, K0, iterations=3)
    assert default.K[1].dtype == float
    np.testing.assert_array_equal(default.K[-1],
                                  policy_iteration(game, game.collect, K0, 3,
                                                   critic="global").K[-1])
    assert np.abs(default.K[-1] - local.K[-1]).max() > 1e-6
    np.testing.assert_allclose(default.K[-1], local.K[-1], rtol=0.1)
