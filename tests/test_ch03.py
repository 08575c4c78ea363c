"""Chapter 3 acceptance checks K1-K8 (obs_mujoco/chapters/ch03_dg_graphical_games/README.md#checks)
and the discrete-time plant it runs on."""
import numpy as np
import pytest

from controllers.kalman import KalmanFilter, steady_state_gain
from obs_mujoco import Scenario, run_scenario
from obs_mujoco.chapters.ch03_dg_graphical_games import claims
from obs_mujoco.chapters.ch03_dg_graphical_games.claims import pooled_sync_rms
from obs_mujoco.chapters.ch03_dg_graphical_games.learning import VARIANTS, Learning, learn
from obs_mujoco.chapters.ch03_dg_graphical_games.model import TS, DGNetwork, leader
from obs_mujoco.chapters.ch03_dg_graphical_games.scenarios import UNITS
from obs_mujoco.errors import ModelError
from obs_mujoco.plants import DiscretePlant, PlantSpec, SignalGroup
from obs_mujoco.synthesis.graphical_game import (Episodes, policy_iteration, quadratic_basis,
                                                 weights_to_matrix)

NET = DGNetwork()


def test_discrete_plant_steps_once_per_sample_with_the_held_input():
    spec = PlantSpec(u=SignalGroup.of(("u",), "1"), w=SignalGroup.of(("w",), "1"),
                     y=SignalGroup.of(("x",), "1"), state=SignalGroup.of(("x",), "1"))
    plant = DiscretePlant(spec, lambda k, x, u, w: 0.5 * x + u + w + k, lambda k, x: x.copy(),
                          np.array([1.0]), 0.1)
    plant.advance(np.array([2.0]), lambda t: np.array([10 * t]), 0.1)   # k = 0: w(0) = 0
    plant.advance(np.array([0.0]), lambda t: np.array([10 * t]), 0.1)   # k = 1: w(0.1) = 1
    assert plant.state[0] == pytest.approx(0.5 * (0.5 + 2.0) + 1.0 + 1.0)
    assert plant.time == pytest.approx(0.2)
    with pytest.raises(ModelError, match="sample period 0.1 s is stepped with Ts = 0.2 s"):
        plant.advance(np.array([0.0]), lambda t: np.zeros(1), 0.2)
    assert plant.reset()[0] == 1.0


def test_k1_the_filter_converges_to_the_stationary_filter():
    Lw, Lv = np.array([[NET.sigma_w ** 2]]), NET.sigma_v ** 2 * np.eye(2)
    K_ss, Psi_ss = steady_state_gain(NET.A, np.eye(2), np.outer(NET.Bd, NET.Bd) * Lw[0, 0], Lv)
    f = KalmanFilter("kf", NET.A, NET.Bmat[0][:, None], NET.Bd, np.eye(2), Lw, Lv, np.zeros(2),
                     0.09 * np.eye(2), (), ())
    f.reset(0.0, None)
    for k in range(60):
        f.correct(np.zeros(2))
        if k == 50:
            assert np.max(np.abs(f.gain - K_ss)) < 1e-3
            assert abs(np.trace(f.Psi) / np.trace(Psi_ss) - 1) < 0.01
        f.predict(np.zeros(1))
    t1 = run_scenario(Scenario("ch03.t1"))
    assert abs(t1["signals/kf1.trace_Psi"][-1] / np.trace(Psi_ss) - 1) < 1e-6
    t5 = run_scenario(Scenario("ch03.t5"))
    err = t5["signals/x_hat"] - t5.stack("state", [f"v{i}_{c}" for i in UNITS for c in "ab"])
    assert np.sqrt(np.mean(err[-300:] ** 2, axis=0)).max() < 0.01


def test_k2_model():
    A = NET.A
    assert np.max(np.abs(A.T @ A - np.eye(2))) < 1e-12
    x, norms = np.array([1.0, 0.0]), []
    for k in range(600):
        norms.append(np.linalg.norm(x))
        np.testing.assert_allclose(x, leader(k * TS)[0], atol=1e-12)
        x = A @ x
    assert np.ptp(norms) < 1e-12
    assert NET.spectral_radius(NET.initial_gains()) == pytest.approx(0.98342, abs=1e-4)
    for b in NET.Bmat:
        assert np.linalg.matrix_rank(np.column_stack([b, A @ b])) == 2


def test_the_closed_loop_matrix_is_the_error_dynamics():
    """M(K) of (3.5) against the errors of the stepped network, noise-free."""
    rng = np.random.default_rng(1)
    K, X, x0 = NET.initial_gains(), rng.standard_normal((NET.N, 2)), np.array([1.0, 0.0])
    eps = NET.errors(X, x0)
    u = np.sum(K * eps, axis=1)
    nxt = NET.errors(NET.step(X, u, np.zeros(NET.N)), NET.A @ x0)
    np.testing.assert_allclose(nxt.ravel(), NET.closed_loop(K) @ eps.ravel(), atol=1e-14)
    for i in range(NET.N):   # b_i is the derivative of eps(k+1) along u_i
        du = np.zeros(NET.N)
        du[i] = 1.0
        delta = NET.errors(NET.step(X, u + du, np.zeros(NET.N)), NET.A @ x0) - nxt
        np.testing.assert_allclose(delta.ravel(), NET.input_direction(i), atol=1e-14)


def test_the_critic_basis_represents_every_quadratic_form():
    rng = np.random.default_rng(2)
    P = rng.standard_normal((4, 4))
    P = P + P.T
    a, b = np.triu_indices(4)
    W = np.where(a == b, P[a, b], 2 * P[a, b])
    z = rng.standard_normal((7, 4))
    np.testing.assert_allclose(quadratic_basis(z) @ W, np.einsum("ka,ab,kb->k", z, P, z))
    np.testing.assert_allclose(weights_to_matrix(W, 4), P)


def test_k3_reference_learning():
    h = learn(NET, VARIANTS["reference"])
    assert max(h.residual) < 1e-8
    assert max(h.rho) < 1
    assert h.dK[7] < 1e-3
    assert 0.950 <= h.rho[-1] <= 0.962


def exact_values(K: np.ndarray) -> np.ndarray:
    """V_i(z) = Σ_k U_i(k) of the noise-free stacked errors z(k+1) = M(K) z(k) under u_j = K_j
    z_j: P_i = M' P_i M + S_i, S_i the stage cost (3.6) as a quadratic form in z."""
    from scipy.linalg import solve_discrete_lyapunov
    N, M = NET.N, NET.closed_loop(K)
    gain = np.zeros((N, 2 * N))                    # u = gain @ z
    for j in range(N):
        gain[j, 2 * j:2 * j + 2] = K[j]
    out = []
    for i in range(N):
        S = NET.R * np.outer(gain[i], gain[i])
        S += NET.R_cross * sum(NET.E[i, j] * np.outer(gain[j], gain[j]) for j in range(N))
        S[2 * i:2 * i + 2, 2 * i:2 * i + 2] += NET.Q * np.eye(2)
        out.append(solve_discrete_lyapunov(M.T, 0.5 * S))
    return np.array(out)


def test_the_recorded_value_functions_are_the_policies_values_and_grow():
    """Theorem 1 part 2 fails on this reconstruction: the recorded critics equal the exact
    values of the policies (discrete Lyapunov equation), and some unit's value grows."""
    h = learn(NET, VARIANTS["reference"])
    assert len(h.P) == len(h.K) - 1
    for K, P in zip(h.K, h.P):
        exact = exact_values(K)
        assert np.abs(P - exact).max() < 1e-6 * np.abs(exact).max()
    first, second = exact_values(h.K[0]), exact_values(h.K[1])
    grew = [np.linalg.eigvalsh(second[i] - first[i]).max() for i in range(NET.N)]
    assert max(grew) > 0.5 * np.linalg.eigvalsh(first[3]).max()
    assert not claims.check_values({}).holds


def test_the_policy_iteration_reads_no_drift_but_the_filters_do():
    """(3.29) from the same data gives the same gains whatever drift the game reports; the
    learning with filters that assume no drift loses admissibility."""
    data = Episodes(*(np.random.default_rng(0).normal(size=s) for s in
                      ((200, NET.N, 2), (200, NET.N, 2), (200, NET.N))),
                    U=np.random.default_rng(1).random((200, NET.N)))

    class NoDrift:
        N, R = NET.N, NET.R
        input_direction = staticmethod(NET.input_direction)

        @staticmethod
        def spectral_radius(K: np.ndarray) -> float:
            return float("nan")

    a = policy_iteration(NET, lambda K: data, NET.initial_gains(), 2)
    b = policy_iteration(NoDrift(), lambda K: data, NET.initial_gains(), 2)
    assert all(np.array_equal(x, y) for x, y in zip(a.K, b.K))
    no_drift = learn(NET, claims.DRIFT_LEARNINGS["no drift (A = I)"])
    assert max(no_drift.rho) > 1 and not claims.check_drift({}).holds


def test_k4_learning_with_filters_and_noise():
    h, ref = learn(NET, VARIANTS["filters"]), learn(NET, VARIANTS["reference"])
    assert max(h.rho) < 1 and h.dK[7] < 1e-2 and 0.950 <= h.rho[-1] <= 0.970
    assert np.max(np.abs(h.K[-1] - ref.K[-1])) < 0.3


def test_k5_learned_gains_synchronise_faster_than_k0():
    learned, k0 = run_scenario(Scenario("ch03.t6")), run_scenario(Scenario("ch03.t6", "initial"))
    assert max(learned[f"signals/sync_{i}"][200:].max() for i in UNITS) < 0.01
    assert max(k0[f"signals/sync_{i}"][200] for i in UNITS) > 0.05


def test_k6_synchronisation_under_noise():
    """Pooled over units and components the RMS is below 0.05 pu for every seed tried; per
    channel the bound holds for five of the six seeds 0-5 (README#g10)."""
    per_channel = []
    for seed in range(6):
        run = run_scenario(Scenario.make("ch03.t5", settings={"seed": seed}))
        assert pooled_sync_rms(run) < 0.04
        x0 = run.stack("r", ["v0_a", "v0_b"])
        per_channel.append(max(np.sqrt(np.mean((run.stack("state", [f"v{i}_a", f"v{i}_b"])
                                                 - x0)[300:] ** 2, axis=0)).max() for i in UNITS))
    assert sum(v < 0.05 for v in per_channel) == 5 and max(per_channel) < 0.055


def test_k7_the_local_learning_completes_and_its_critic_cannot_fit():
    h = learn(NET, VARIANTS["local"])
    assert len(h.rho) == 16 and len(h.dK) == 15
    assert min(h.residual) > 0.5            # (3.28) cannot hold with V_i(eps_i) alone
    run = run_scenario(Scenario("ch03.t4"))
    assert run.meta["synthesis"]["learning"] == "local"
    assert run.meta["synthesis"]["rho"] == h.rho


def test_k8_the_same_seeds_give_the_same_history():
    a = learn.__wrapped__(NET, Learning(iterations=3, episodes=10))
    b = learn.__wrapped__(NET, Learning(iterations=3, episodes=10))
    assert all(np.array_equal(x, y) for x, y in zip(a.K, b.K))
    c = learn.__wrapped__(NET, Learning(iterations=3, episodes=10, seed=1))
    assert not np.array_equal(a.K[-1], c.K[-1])


def test_process_noise_is_a_named_recorded_channel_from_the_seed():
    run = run_scenario(Scenario.make("ch03.t5", settings={"samples": 20}))
    W = run.stack("w", [f"w{i}" for i in UNITS])
    assert np.std(W) == pytest.approx(0.01, rel=0.3)
    # the state moves by exactly B_d w beyond the noise-free map
    X = run.stack("state", [f"v{i}_{c}" for i in UNITS for c in "ab"]).reshape(-1, NET.N, 2)
    U = run.stack("u", [f"u{i}" for i in UNITS])
    step = NET.step(X[:-1], U[:-1], W[:-1])
    np.testing.assert_allclose(X[1:], step, atol=1e-15)
