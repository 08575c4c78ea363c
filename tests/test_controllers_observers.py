"""Behaviour tests of the observers and monitors, each on its own: one update against the
equation written out again here, which input sample it uses (an input step), and convergence of
the estimate on a model it matches."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from scipy.linalg import expm

from controllers.detector import ThresholdDetector
from controllers.kalman import KalmanFilter, steady_state_gain
from controllers.lpv_observer import LPVModel, LPVObserver
from controllers.lpv_uio import LPVUnknownInputObserver
from controllers.polynomial import DecentralizedObserver, PolynomialFeedback, PolynomialObserver
from controllers.thruster_fdi import InnovationGLR, PadeFilter, UIOBank
from controllers.ts_wind import TSWindObserver
from shared import TwoRules, rk4

RNG = np.random.default_rng(7)


# ---- threshold detector -------------------------------------------------------------------

def test_threshold_detector_is_strict_in_time_and_level():
    det = ThresholdDetector(np.array([0.5, 1.0]), t_start=2.0)
    np.testing.assert_array_equal(det(2.0, np.array([9.0, 9.0])), [0.0, 0.0])   # t = t_start
    np.testing.assert_array_equal(det(2.1, np.array([0.5, -1.0])), [0.0, 0.0])  # |r| = h
    np.testing.assert_array_equal(det(2.1, np.array([-0.51, 1.01])), [1.0, 1.0])
    np.testing.assert_array_equal(det(2.1, np.array([0.6, 0.2])), [1.0, 0.0])
    assert det(2.1, np.array([0.6, 0.2])).dtype == float


# ---- Kalman filter ------------------------------------------------------------------------

A2 = np.array([[1.0, 0.1], [-0.2, 0.95]])
B2 = np.array([[0.0], [0.1]])
C2 = np.array([[1.0, 0.0]])


def kalman(**kw) -> KalmanFilter:
    args = dict(name="kf", A=A2, B=B2, Bd=np.array([0.0, 1.0]), C=C2, Lw=np.array([[0.04]]),
                Lv=np.array([[0.09]]), x_hat0=np.array([0.5, -0.5]), Psi0=np.eye(2),
                reads=("y",), reads_u=("u",))
    return KalmanFilter(**(args | kw))


def test_kalman_correct_and_predict_by_the_book_equations():
    kf = kalman()
    kf.reset(0.0, np.zeros(1))
    assert kf.signals() == {}
    assert kf.signal_units == {"x_hat": "pu", "trace_Psi": "pu^2"}
    np.testing.assert_array_equal(kf.estimates()["x_hat"], [0.5, -0.5])
    y, u = np.array([0.8]), np.array([2.0])
    P, x = np.eye(2), np.array([0.5, -0.5])
    K = P @ C2.T @ np.linalg.inv(C2 @ P @ C2.T + 0.09)                 # (3.14)
    x_post = x + K @ (y - C2 @ x)
    G = np.eye(2) - K @ C2
    P_post = G @ P @ G.T + K * 0.09 @ K.T                              # Joseph form
    kf.update(0.0, y, u)
    np.testing.assert_allclose(kf.gain, K, rtol=1e-14)
    np.testing.assert_allclose(kf.signals()["x_hat"], x_post, rtol=1e-14)
    assert kf.signals()["trace_Psi"] == pytest.approx(np.trace(P_post), rel=1e-14)
    Qw = np.array([[0.0, 0.0], [0.0, 0.04]])
    np.testing.assert_allclose(kf.x_prior, A2 @ x_post + B2 @ u, rtol=1e-14)  # (3.11)
    np.testing.assert_allclose(kf.Psi_prior, A2 @ P_post @ A2.T + Qw, rtol=1e-14)  # (3.13)
    np.testing.assert_allclose(kf.estimates()["x_hat"], A2 @ x_post + B2 @ u, rtol=1e-14)


def test_kalman_gain_converges_to_the_riccati_solution():
    kf = kalman()
    kf.reset(0.0, np.zeros(1))
    for _ in range(300):
        kf.update(0.0, np.zeros(1), np.zeros(1))
    K, P = steady_state_gain(A2, C2, kf.Qw, kf.Lv)
    np.testing.assert_allclose(kf.gain, K, rtol=1e-9)
    np.testing.assert_allclose(kf.Psi, P, rtol=1e-9)


def test_kalman_estimate_tracks_a_noisy_plant_at_its_predicted_variance():
    """On the model it was designed for, the posterior error's sample variance is the filter's
    Ψ within the sampling error of 4000 steps."""
    kf, rng = kalman(), np.random.default_rng(7)   # its own draws, whatever the test order
    kf.reset(0.0, np.zeros(1))
    x = np.array([0.0, 0.0])
    err = []
    for k in range(4000):
        y = C2 @ x + 0.3 * rng.standard_normal(1)
        u = np.array([np.sin(0.01 * k)])
        kf.update(0.0, y, u)
        err.append(kf.signals()["x_hat"] - x)
        x = A2 @ x + B2 @ u + np.array([0.0, 0.2]) * rng.standard_normal()
    err = np.array(err[100:])
    np.testing.assert_allclose(np.var(err, axis=0), np.diag(kf.Psi), rtol=0.15)
    assert abs(err.mean(axis=0)).max() < 0.05


def test_kalman_batches_share_one_covariance_and_the_initial_draw_needs_a_seed():
    kf = kalman(x_hat0=np.zeros((3, 2)))
    kf.reset(0.0, np.zeros(1))
    kf.update(0.0, np.array([[0.1], [0.2], [0.3]]), np.zeros((3, 1)))
    single = kalman(x_hat0=np.zeros(2))
    single.reset(0.0, np.zeros(1))
    single.update(0.0, np.array([0.2]), np.zeros(1))
    np.testing.assert_allclose(kf.signals()["x_hat"][1], single.signals()["x_hat"], rtol=1e-15)
    drawn = kalman(init_std=0.5)
    with pytest.raises(ValueError, match="kf.*reseed"):
        drawn.reset(0.0, np.zeros(1))
    drawn.reseed(np.random.SeedSequence(3))
    drawn.reset(0.0, np.zeros(1))
    offset = np.random.default_rng(np.random.SeedSequence(3)).standard_normal(2) * 0.5
    np.testing.assert_array_equal(drawn.estimates()["x_hat"], np.array([0.5, -0.5]) + offset)


# ---- LPV observer with DMVT nonlinearities (chapter 4) ------------------------------------

def lpv_model() -> LPVModel:
    return LPVModel(A0=np.array([[-1.0, 0.2], [0.0, -0.5]]), A1=np.array([[-0.3, 0.0],
                                                                          [0.1, -0.2]]),
                    B=np.array([[1.0, 0.0], [0.0, 0.5]]), E=np.array([0.2, 0.1]),
                    G=np.array([[0.4], [-0.3]]), H=np.array([[0.0, 1.0]]),
                    gamma=lambda th: th / (1.0 + th), C=np.array([[1.0, 0.0]]))


def test_lpv_observer_rate_is_4_40():
    m = lpv_model()
    L0, L1 = np.array([[2.0], [0.5]]), np.array([[0.3], [0.1]])
    K0, K1 = np.array([[0.7]]), np.array([[0.2]])
    obs = LPVObserver(m, L0, L1, np.zeros(2), 0.1, ("y",), "qc", ("u1", "u2"), K0=K0, K1=K1)
    assert obs.reads == ("y", "qc") and obs.reads_u == ("u1", "u2")
    x, y, qc, u = np.array([0.3, 0.8]), np.array([0.1]), 0.6, np.array([0.2, 0.5])
    rho = 0.7
    inn = y - m.C @ x
    theta = np.maximum(m.H @ x + (K0 + rho * K1) @ inn, 0.0)
    want = ((m.A0 + rho * m.A1) @ x + m.G @ m.gamma(theta) + m.B @ u + m.E * qc
            + (L0 + rho * L1) @ inn)
    np.testing.assert_allclose(obs.rhs(x, y, qc, u), want, rtol=1e-14)
    x[1] = -5.0                     # γ is evaluated at max(ϑ̂, 0)
    inn = y - m.C @ x
    want = (m.A0 + rho * m.A1) @ x + m.B @ u + m.E * qc + (L0 + rho * L1) @ inn
    np.testing.assert_allclose(obs.rhs(x, y, qc, u), want, rtol=1e-14)


def test_lpv_observer_integrates_rk4_substeps_with_inputs_held():
    m = lpv_model()
    L0, L1 = np.array([[2.0], [0.5]]), np.array([[0.3], [0.1]])
    obs = LPVObserver(m, L0, L1, np.array([0.4, 0.9]), 0.1, ("y",), "qc", ("u1", "u2"),
                      substeps=4)
    obs.reset(0.0, np.zeros(2))
    y, u = np.array([0.1, 0.6]), np.array([0.2, 0.5])
    x = rk4(lambda x: obs.rhs(x, y[:1], 0.6, u), np.array([0.4, 0.9]), 0.025, 4)
    obs.update(0.0, y, u)
    np.testing.assert_allclose(obs.estimates()["x_hat"], x, rtol=1e-14)
    np.testing.assert_array_equal(obs.signals()["x_hat"], [0.4, 0.9])    # the sample's
    assert obs.signals()["rho"] == pytest.approx(0.7)
    obs.reset(0.0, np.zeros(2))
    np.testing.assert_array_equal(obs.estimates()["x_hat"], [0.4, 0.9])


def test_lpv_observer_splits_outputs_from_the_measured_input():
    """Two measured outputs and q_c last: y[:-1] are the outputs, y[-1] is q_c; 10 substeps by
    default."""
    m = LPVModel(A0=-np.eye(3), A1=np.zeros((3, 3)), B=np.zeros((3, 1)), E=np.array([1.0, 0, 0]),
                 G=np.zeros((3, 1)), H=np.zeros((1, 3)), gamma=lambda th: th,
                 C=np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]))
    obs = LPVObserver(m, np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 2.0]]), np.zeros((3, 2)),
                      np.zeros(3), 0.1, ("y1", "y2"), "qc", ("u",))
    assert obs.n == 10 and obs.h == pytest.approx(0.01)
    assert obs.reads == ("y1", "y2", "qc")
    obs.reset(0.0, np.zeros(3))
    obs.update(0.0, np.array([0.5, 0.25, 3.0]), np.zeros(1))
    x = obs.estimates()["x_hat"]
    # x1' = -x1 + qc, x2' = -x2 + (y1 - x2), x3' = -x3 + 2 (y2 - x3): exact first-order steps
    np.testing.assert_allclose(x, [3.0 * (1 - np.exp(-0.1)), 0.25 * (1 - np.exp(-0.2)),
                                   (0.5 / 3) * (1 - np.exp(-0.3))], rtol=1e-8)


def test_lpv_observer_converges_on_the_plant_it_models():
    """The plant is the observer's own model at L = 0: the estimate error decays."""
    m = lpv_model()
    L0, L1 = np.array([[2.0], [0.5]]), np.zeros((2, 1))
    Ts = 0.05
    obs = LPVObserver(m, L0, L1, np.array([1.0, 1.0]), Ts, ("y",), "qc", ("u1", "u2"))
    plant = LPVObserver(m, np.zeros((2, 1)), np.zeros((2, 1)), np.array([0.2, 0.3]), Ts,
                        ("y",), "qc", ("u1", "u2"))
    obs.reset(0.0, np.zeros(2))
    plant.reset(0.0, np.zeros(2))
    for k in range(200):
        x = plant.x_hat
        u = np.array([0.3 + 0.1 * np.sin(0.2 * k), 0.2])
        obs.update(k * Ts, np.array([x[0], 0.5]), u)
        plant.update(k * Ts, np.array([0.0, 0.5]), u)
    err = np.abs(obs.x_hat - plant.x_hat).max()
    assert err < 2e-3 * 0.8            # from 0.8 to 8.4e-4 in 10 time units (y held per period)


# ---- LPV unknown input observer (chapter 10) ----------------------------------------------

def uio_parts():
    """A 4-state design with two vertices and a model of the matching shapes."""
    H = np.array([[0.5, 0.0], [0.0, 0.4], [1.0, 0.0], [0.0, 1.0]])
    T = np.eye(4) - 0.1 * np.ones((4, 4))
    F = [np.array([[-2.0, 0.1, 0, 0], [0, -3.0, 0, 0], [0, 0, -4.0, 0.2], [0, 0, 0, -5.0]]),
         np.array([[-2.5, 0, 0, 0], [0.2, -3.5, 0, 0], [0, 0, -4.5, 0], [0, 0.1, 0, -5.5]])]
    K = [np.array([[1.0, 0.0], [0.0, 1.0], [0.5, 0.0], [0.0, 0.5]]),
         np.array([[1.2, 0.1], [0.0, 0.9], [0.4, 0.0], [0.1, 0.6]])]
    design = SimpleNamespace(H=H, T=T, F=F, K=K)
    model = SimpleNamespace(
        p=SimpleNamespace(a1=10.0, a2=8.0), Bbar=np.array([[0.3], [0.2], [0.1], [0.4]]),
        Df=np.array([[2.0, 0.5], [0.0, 1.5]]), D=np.array([0.7, 0.0]),
        C=lambda vx: np.array([[0.1 * vx, 0.2], [0.0, 1.0]]),
        weights=lambda vx: np.array([(30 - vx) / 20, (vx - 10) / 20]))
    return design, model


def test_uio_one_sample_by_its_equations():
    design, model = uio_parts()
    det = ThresholdDetector(np.array([1e-9, 10.0]), t_start=0.0)    # channel 1 alarms, 2 never
    dt, tau_e = 0.01, 0.1
    obs = LPVUnknownInputObserver(design, model, dt, np.array([0.1, 0.2, 0.3, 0.4]), tau_e, det)
    obs.reset(0.0, np.zeros(3))
    zeta, z, fl, u_prev = np.array([0.1, 0.2, 0.3, 0.4]), np.zeros(2), np.zeros(2), 0.0
    for t, y, delta in ((0.0, np.array([0.5, 0.1, 20.0]), 0.3),
                        (0.01, np.array([0.6, 0.2, 22.0]), -0.2)):
        est = obs.estimates()
        X = zeta + design.H @ z
        assert (est["vy_hat"], est["r_hat"]) == pytest.approx((X[0], X[1]), abs=1e-15)
        vx = y[2]
        mu = model.weights(vx)
        Fm = mu[0] * design.F[0] + mu[1] * design.F[1]
        Km = mu[0] * design.K[0] + mu[1] * design.K[1]
        fhat = np.linalg.solve(model.Df, y[:2] - model.C(vx) @ X[:2] - model.D * u_prev
                               - (z - X[2:]))                              # (R10.15)
        fl = fl + dt / (tau_e + dt) * (fhat - fl)
        obs.update(t, y, np.array([delta]))
        s = obs.signals()
        assert set(s) == {"vy_hat", "r_hat", "fa_hat", "fs_hat", "fa_lp", "fs_lp", "alarm_a",
                          "alarm_s"}
        assert (s["vy_hat"], s["r_hat"]) == pytest.approx((X[0], X[1]), abs=1e-15)
        np.testing.assert_allclose([s["fa_hat"], s["fs_hat"]], fhat, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose([s["fa_lp"], s["fs_lp"]], fl, rtol=1e-12, atol=1e-15)
        assert (s["alarm_a"], s["alarm_s"]) == (float(t > 0.0), 0.0)   # after t_start
        decay = np.exp(-np.array([10.0, 8.0]) * dt)
        z_next = decay * z + (1 - decay) * y[:2]                           # (R10.8)
        TB = (design.T @ model.Bbar)[:, 0]
        f = lambda zt, zz: Fm @ zt + TB * delta + Km @ zz  # noqa: E731
        zm = (z + z_next) / 2
        k1 = f(zeta, z)
        k2 = f(zeta + dt / 2 * k1, zm)
        k3 = f(zeta + dt / 2 * k2, zm)
        k4 = f(zeta + dt * k3, z_next)
        zeta = zeta + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        z, u_prev = z_next, delta
        np.testing.assert_allclose(obs.zeta, zeta, rtol=1e-12)
        np.testing.assert_allclose(obs.z, z, rtol=1e-15)


def test_uio_fault_estimate_uses_the_input_held_while_y_was_measured():
    """An input step at sample 1: the fault estimate of sample 1 subtracts D u_0 (the input
    held while y_1 formed), not D u_1."""
    design, model = uio_parts()
    obs = LPVUnknownInputObserver(design, model, 0.01, np.zeros(4), 0.1,
                                  ThresholdDetector(np.ones(2), 0.0))
    obs.reset(0.0, np.zeros(3))
    y = np.array([0.2, 0.1, 20.0])
    obs.update(0.0, y, np.array([0.0]))
    X = obs.zeta + design.H @ obs.z
    residual = y[:2] - model.C(20.0) @ X[:2] - (obs.z - X[2:])
    obs.update(0.01, y, np.array([1.0]))     # the step: u_1 = 1 is held after y_1
    got = [obs.signals()["fa_hat"], obs.signals()["fs_hat"]]
    np.testing.assert_allclose(got, np.linalg.solve(model.Df, residual), rtol=1e-12)
    late = np.linalg.solve(model.Df, residual - model.D * 1.0)
    assert np.abs(np.array(got) - late).max() > 0.1


# ---- polynomial observer and feedback (chapter 1) -----------------------------------------

def kron_power(x: np.ndarray, k: int) -> np.ndarray:
    out = np.ones(1)
    for _ in range(k):
        out = np.kron(x, out)
    return out


def poly_parts():
    A = (np.array([[0.0, 1.0], [-1.0, -0.5]]), 0.1 * RNG.standard_normal((2, 4)),
         0.05 * RNG.standard_normal((2, 8)))
    L = (np.array([[1.5], [0.8]]), np.array([[0.2], [0.1]]), np.array([[0.05], [0.0]]))
    return A, np.array([[0.0], [1.0]]), np.array([[1.0, 0.0]]), L


def test_polynomial_observer_rate_is_1_5():
    A, B, C, L = poly_parts()
    obs = PolynomialObserver(A, B, C, L, ("y",), ("u",), Ts=0.01, x_hat0=np.array([0.2, -0.1]),
                             substeps=3)
    obs.reset(0.0, np.zeros(1))
    x, y, u = np.array([0.2, -0.1]), np.array([0.4]), np.array([0.7])

    def rate(x):
        return (sum(Ak @ kron_power(x, k + 1) for k, Ak in enumerate(A)) + B @ u
                + sum(Lk @ (kron_power(y, k + 1) - kron_power(C @ x, k + 1))
                      for k, Lk in enumerate(L)))
    x = rk4(rate, x, 0.01 / 3, 3)
    obs.update(0.0, y, u)
    np.testing.assert_allclose(obs.estimates()["x_hat"], x, rtol=1e-13)
    np.testing.assert_array_equal(obs.signals()["x_hat"], [0.2, -0.1])


def test_polynomial_observer_with_fewer_terms_pads_with_zeros_and_converges():
    """Linear terms only (A_1, L_1): the error obeys e' = (A_1 - L_1 C) e, matched by the
    matrix exponential over 2 s within the RK4 error."""
    A1, C = np.array([[0.0, 1.0], [-1.0, -0.5]]), np.array([[1.0, 0.0], [0.0, 0.0]])
    L1 = np.array([[3.0, 0.0], [2.0, 0.0]])       # two outputs (the second unused): p = 2
    B = np.array([[0.0], [1.0]])
    obs = PolynomialObserver((A1,), B, C, (L1,), ("y", "y0"), ("u",), Ts=0.01,
                             x_hat0=np.array([1.0, -1.0]))
    assert obs.name == "obs" and obs.substeps == 1 and obs.h == 0.01
    plant = PolynomialObserver((A1,), B, C, (np.zeros((2, 2)),), ("y", "y0"), ("u",), Ts=0.01)
    obs.reset(0.0, np.zeros(1))
    plant.reset(0.0, np.zeros(1))
    for k in range(200):
        u = np.array([np.cos(0.05 * k)])
        obs.update(0.0, C @ plant.x_hat, u)
        plant.update(0.0, np.zeros(2), u)
    e = obs.x_hat - plant.x_hat
    np.testing.assert_allclose(e, expm(2.0 * (A1 - L1 @ C)) @ np.array([1.0, -1.0]),
                               atol=1e-3)


def test_polynomial_observer_pads_injections_by_the_number_of_outputs():
    """Three states, two outputs, linear terms only: the missing L_2, L_3 are zeros of
    n x p^2 and n x p^3 (the output count, not the state count)."""
    A1 = -np.eye(3)
    C = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    L1 = np.array([[1.0, 0.0], [0.0, 1.0], [0.5, 0.5]])
    obs = PolynomialObserver((A1,), np.zeros((3, 1)), C, (L1,), ("a", "b"), ("u",), Ts=0.01)
    obs.reset(0.0, np.zeros(2))
    obs.update(0.0, np.array([1.0, 2.0]), np.zeros(1))
    rate = L1 @ np.array([1.0, 2.0])                            # at x̂ = 0
    np.testing.assert_allclose(obs.x_hat, 0.01 * rate, rtol=2e-2)


def test_decentralised_observer_splits_measurements_and_inputs():
    A, B, C, L = poly_parts()
    parts = [PolynomialObserver(A, B, C, L, ("y1",), ("u1",), 0.01, name="a"),
             PolynomialObserver(A, B, C, L, ("y2",), ("u2",), 0.01, np.array([0.1, 0.1]))]
    dec = DecentralizedObserver(parts)
    assert dec.reads == ("y1", "y2") and dec.reads_u == ("u1", "u2") and dec.name == "obs"
    assert DecentralizedObserver(parts, name="local").name == "local"
    alone = [PolynomialObserver(A, B, C, L, (n,), ("u",), 0.01, x0)
             for n, x0 in (("y", None), ("y", np.array([0.1, 0.1])))]
    dec.reset(0.0, np.zeros(2))
    for a in alone:
        a.reset(0.0, np.zeros(1))
    dec.update(0.0, np.array([0.3, -0.4]), np.array([1.0, 2.0]))
    alone[0].update(0.0, np.array([0.3]), np.array([1.0]))
    alone[1].update(0.0, np.array([-0.4]), np.array([2.0]))
    np.testing.assert_array_equal(dec.estimates()["x_hat"],
                                  np.concatenate([a.x_hat for a in alone]))
    np.testing.assert_array_equal(dec.signals()["x_hat"], [0.0, 0.0, 0.1, 0.1])


def test_polynomial_feedback_is_minus_sum_k_x_power_k():
    K = (np.array([[1.0, 2.0]]), np.array([[0.5, 0.0, 0.0, -1.0]]),
         np.array([[0.1] * 8]))
    fb = PolynomialFeedback(K, ("x1", "x2"), ("u",), synthesis={"gamma": 2.0})
    assert fb.synthesis == {"gamma": 2.0}
    x = np.array([0.3, -0.7])
    want = -(K[0] @ x + K[1] @ kron_power(x, 2) + K[2] @ kron_power(x, 3))
    np.testing.assert_allclose(fb(0.0, x, None), want, rtol=1e-14)
    np.testing.assert_allclose(fb.from_estimates(0.0, None, None, {"x_hat": x}), want,
                               rtol=1e-14)
    assert fb.reads == ("x1", "x2") and fb.commands == ("u",)


# ---- TS wind observer (chapter 2) ---------------------------------------------------------

@pytest.mark.parametrize("literal", [False, True])
def test_ts_wind_observer_rate_and_rk4(literal):
    ts = TwoRules()
    L = [np.array([1.0, 0.4]), np.array([1.5, 0.6])]
    obs = TSWindObserver(ts, L, tau=5.0, Ts=0.05, v_hat0=15.0, literal=literal)
    assert TSWindObserver(ts, L, 5.0, 0.05, 15.0).literal is False
    obs.reset(0.0, np.zeros(2))
    assert obs.signals() == {}
    assert obs.estimates() == {"dw_hat": 0.0, "v_hat": 15.0}
    x, dw, beta = np.array([0.1, 16.0]), 0.3, 0.2
    h = ts.weights(16.0)
    innov = dw - 0.1
    beta0 = 0.0 if literal else ts.beta0
    v_rest = 0.0 if literal else h @ ts.v0
    want = np.array([h @ (ts.a * 0.1 + ts.bd * (16.0 - ts.v0) + ts.b * (beta - beta0))
                     + (h @ np.array([1.0, 1.5])) * innov,
                     -(16.0 - v_rest) / 5.0 + (h @ np.array([0.4, 0.6])) * innov])
    np.testing.assert_allclose(obs.rhs(x, dw, beta), want, rtol=1e-14)
    obs.update(0.0, np.array([dw, beta]), np.zeros(0))
    want = rk4(lambda x: obs.rhs(x, dw, beta), np.array([0.0, 15.0]), 0.05, 1)
    np.testing.assert_allclose(obs.x, want, rtol=1e-14)
    assert obs.signals() == {"dw_hat": 0.0, "v_hat": 15.0}


# ---- chapter 9 monitors: Padé filter, UIO bank, innovation GLR ----------------------------

def test_pade_filter_starts_at_steady_state_and_is_a_first_order_filter():
    pade = PadeFilter(a=0.8, b=0.5, c=0.4, d=0.1)
    u = np.array([1.0, 2.0])
    x = 0.5 / 0.2 * u
    ud0 = pade(u)
    np.testing.assert_allclose(ud0, 0.4 * x + 0.1 * u)
    np.testing.assert_allclose(pade.x, 0.8 * x + 0.5 * u)     # = x: at rest
    step = np.array([3.0, 2.0])
    ud1 = pade(step)
    np.testing.assert_allclose(ud1, 0.4 * x + 0.1 * step)
    np.testing.assert_allclose(pade.x, 0.8 * x + 0.5 * step)
    pade.reset()
    assert pade.x is None
    np.testing.assert_allclose(pade(step), (0.4 * 0.5 / 0.2 + 0.1) * step)


def test_uio_bank_residuals_by_9_51():
    rng = np.random.default_rng(1)
    n = 5
    members = [(name, 0.5 * np.eye(n) + 0.05 * rng.standard_normal((n, n)),
                rng.standard_normal((n, 5)), 0.1 * rng.standard_normal((n, 3)))
               for name in ("a", "b")]
    bank = UIOBank(members, PadeFilter(0.5, 0.5, 1.0, 0.0), ("w1", "w2", "w3"), ("T1", "T2"))
    assert bank.signal_units == {"e_a": "rad/s", "norm_a": "rad/s", "e_b": "rad/s",
                                 "norm_b": "rad/s"}
    y0 = np.array([0.1, -0.2, 0.3])
    bank.reset(0.0, y0)
    x0 = np.r_[y0, 0.0, 0.0]
    z = [x0 + m[3] @ y0 for m in members]
    ud_state = None
    for y, u in ((np.array([0.2, 0.0, 0.1]), np.array([1.0, 0.0])),
                 (np.array([0.3, 0.1, -0.1]), np.array([0.0, 1.0]))):
        ud_state = u.copy() if ud_state is None else ud_state       # a = b = 0.5: x0 = u
        ud = ud_state
        ud_state = 0.5 * ud_state + 0.5 * u
        bank.update(0.0, y, u)
        for i, (name, Phi, Gamma, L2) in enumerate(members):
            e = y - (z[i][:3] - L2[:3] @ y)
            np.testing.assert_allclose(bank.signals()[f"e_{name}"], e, rtol=1e-13)
            assert bank.signals()[f"norm_{name}"] == pytest.approx(np.linalg.norm(e), rel=1e-13)
            z[i] = Phi @ z[i] + Gamma @ np.concatenate([ud, y])
    assert bank.estimates() == {}


def test_glr_statistic_over_its_window():
    """g_k = max over m <= min(k, M_w) of ||s_k - s_{k-m}||^2 / (2m), s the running sum of the
    whitened innovations; checked against a direct computation over 12 samples, M_w = 4."""
    rng = np.random.default_rng(2)
    Ad, Bu = 0.9 * np.eye(4), rng.standard_normal((4, 2))
    C, K, W = np.eye(3, 4), 0.3 * rng.standard_normal((4, 3)), np.diag([2.0, 1.0, 0.5])
    glr = InnovationGLR(Ad, Bu, C, K, W, PadeFilter(0.0, 1.0, 1.0, 0.0), 4, ("w1", "w2", "w3"),
                        ("T1", "T2"))
    y0 = np.array([0.1, 0.2, 0.3])
    glr.reset(0.0, y0)
    x = np.r_[y0, 0.0]
    sums, prev = [], None
    for k in range(12):
        y, u = rng.standard_normal(3), rng.standard_normal(2)
        ud = u if prev is None else prev     # a = 0, b = c = 1, d = 0: a one-sample delay
        prev = u
        nu_w = W @ (y - C @ x)
        x = Ad @ x + Bu @ ud + K @ (y - C @ x)
        sums.append((sums[-1] if sums else 0.0) + nu_w)
        glr.update(0.0, y, u)
        ms = range(1, min(k, 4) + 1)
        want = max((np.sum((sums[k] - sums[k - m]) ** 2) / (2 * m) for m in ms), default=0.0)
        assert glr.signals()["glr"] == pytest.approx(want, rel=1e-12, abs=1e-15), k
        np.testing.assert_allclose(glr.signals()["innovation"], nu_w, rtol=1e-13)
    assert glr.estimates() == {}


def test_the_compiled_glr_statistic_has_the_bits_of_the_array_expression():
    """glr_statistic against max(sum((s_k - s_{k-m})², axis=1) / 2m) over random rings of 201
    rows, every lag count from 0 (g = 0) to the window; a NaN in the ring gives NaN."""
    from controllers.thruster_fdi import glr_statistic
    rng = np.random.default_rng(5)
    window = 200
    twice_m = 2 * np.arange(1, window + 1)
    for k in [0, 1, 2, 199, 200, 201, *rng.integers(0, 5000, 200).tolist()]:
        sums = rng.standard_normal((window + 1, 3)) * rng.uniform(1e-3, 1e3)
        lags = min(k, window)
        past = sums[(k - np.arange(1, lags + 1)) % (window + 1)]
        want = float(np.max(np.sum((sums[k % (window + 1)] - past) ** 2, axis=1)
                            / twice_m[:lags])) if lags else 0.0
        assert glr_statistic(sums, k, lags, twice_m) == want, k
    sums[(k - 3) % (window + 1), 1] = np.nan
    assert np.isnan(glr_statistic(sums, k, window, twice_m))
