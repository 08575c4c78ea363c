"""Behaviour tests of the remaining control laws, each on its own: the output at given
measurements against the equation written out again here, the controller states over samples,
and a closed-loop number where the law has a loop of its own to close."""
from __future__ import annotations

from math import cos, sin, sqrt
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.optimize import lsq_linear

from controllers.detector import ThresholdDetector
from controllers.diffdrive import TAU_MAX, ChainedTorqueAdapter, KanayamaGains, KanayamaTracker
from controllers.graphical_game import DistributedPolicy
from controllers.kalman import KalmanFilter
from controllers.luenberger import LuenbergerObserver
from controllers.magnetic_smc import MagneticSMC, MagneticSMCGains
from controllers.open_loop import OpenLoopProfile
from controllers.recursive_tsmc import RecursiveTSMC, TSMCGains, phi, sgn, sig
from controllers.thruster_attitude import AttitudeGains, PIDAllocation
from controllers.tracking_feedback import TrackingFeedback
from controllers.ts_wind import GainScheduledPI, GSPIGains, TSIntegralControl, TSvLaw
from obs_mujoco.unicycle import from_chained
from shared import TwoRules


# ---- state feedback to an operating point (chapter 4) -------------------------------------

def test_tracking_feedback_law_and_its_clip():
    K = np.array([[1.0, 0.5], [0.2, 2.0]])
    fb = TrackingFeedback(K, np.array([1.0, 2.0]), np.array([0.3, 0.4]), ("x1", "x2"),
                          ("u1", "u2"), u_min=0.05)
    fb.reset(0.0, np.zeros(2), None)
    assert fb.signals() == {"rho": pytest.approx(0.7)}
    x = np.array([1.1, 2.05])
    want = np.array([0.3, 0.4]) - K @ (x - [1.0, 2.0])
    np.testing.assert_allclose(fb(0.0, x, None), want, rtol=1e-15)
    assert fb.signals()["rho"] == pytest.approx(want.sum(), rel=1e-15)
    np.testing.assert_allclose(fb(0.0, np.array([3.0, 5.0]), None), [0.05, 0.05])  # clipped
    np.testing.assert_allclose(fb.from_estimates(0.0, None, None, {"x_hat": x}), want)
    plain = TrackingFeedback(K, [0, 0], [0, 0], ("a", "b"), ("u", "v"))
    assert plain.u_min == 0.0 and plain.synthesis is None
    assert TrackingFeedback(K, [0, 0], [0, 0], ("a",), ("u",),
                            synthesis={"K": "Theorem 1"}).synthesis == {"K": "Theorem 1"}


def test_open_loop_profile_ignores_the_measurement():
    ol = OpenLoopProfile(lambda t: [round(t), 2 * round(t)], ("u1", "u2"))
    ol.reset(0.0, np.zeros(3), None)
    out = ol(2.0, np.array([9.0, 9.0, 9.0]), None)
    assert out.dtype == np.float64                   # an integer profile is a float input
    np.testing.assert_array_equal(out, [2.0, 4.0])
    assert ol.commands == ("u1", "u2") and ol.reads == ()


# ---- distributed policy of the graphical game (chapter 3) ---------------------------------

class Chain:
    """Three units in a chain 0 -> 1 -> 2, unit 0 pinned to the leader."""

    N = 3

    def errors(self, X: np.ndarray, x0: np.ndarray) -> np.ndarray:
        return np.array([x0 - X[0], X[0] - X[1], X[1] - X[2]])


def test_distributed_policy_without_filters_uses_the_measured_states():
    K = np.array([[1.0, 0.5], [2.0, 0.1], [0.3, 0.3]])
    pol = DistributedPolicy(Chain(), K, None, tuple(f"y{i}" for i in range(6)),
                            ("u0", "u1", "u2"))
    y = np.array([0.1, 0.2, 0.3, 0.5, -0.1, 0.0])
    pol.reset(0.0, y, np.zeros((1, 2)))
    assert pol.signals() == {}
    assert pol.signal_units == {"x_hat": "pu", "eps_hat": "pu", "trace_Psi": "pu^2"}
    assert pol.synthesis is None
    assert DistributedPolicy(Chain(), K, None, (), (), synthesis={"a": 1}).synthesis == {"a": 1}
    x0 = np.array([1.0, 0.0])
    u = pol(0.0, y, x0[None, :])
    eps = Chain().errors(y.reshape(3, 2), x0)
    np.testing.assert_allclose(u, np.sum(K * eps, axis=1), rtol=1e-15)
    np.testing.assert_array_equal(pol.signals()["eps_hat"], eps.reshape(-1))
    np.testing.assert_array_equal(pol.signals()["trace_Psi"], np.zeros(3))


def test_distributed_policy_with_filters_corrects_then_predicts_with_its_own_input():
    A, B, C = np.eye(2) * 0.9, np.array([[0.0], [1.0]]), np.eye(2)
    make = lambda i: KalmanFilter(f"kf{i}", A, B, np.eye(2), C, 0.01 * np.eye(2),  # noqa: E731
                                  0.04 * np.eye(2), np.zeros(2), np.eye(2), ("a", "b"), ("u",))
    filters = [make(i) for i in range(3)]
    twins = [make(i) for i in range(3)]
    K = np.array([[1.0, 0.5], [2.0, 0.1], [0.3, 0.3]])
    pol = DistributedPolicy(Chain(), K, filters, tuple(f"y{i}" for i in range(6)),
                            ("u0", "u1", "u2"))
    y = np.array([0.1, 0.2, 0.3, 0.5, -0.1, 0.0])
    pol.reset(0.0, y, None)
    for f in twins:
        f.reset(0.0, np.zeros(2))
    u = pol(0.0, y, np.array([[1.0, 0.0]]))
    X = np.array([f.correct(y[2 * i:2 * i + 2]) for i, f in enumerate(twins)])
    want = np.sum(K * Chain().errors(X, np.array([1.0, 0.0])), axis=1)
    np.testing.assert_allclose(u, want, rtol=1e-14)
    np.testing.assert_allclose(pol.signals()["x_hat"], X.reshape(-1), rtol=1e-14)
    for i, (f, twin) in enumerate(zip(filters, twins)):
        assert pol.signals()["trace_Psi"][i] == pytest.approx(np.trace(twin.Psi), rel=1e-14)
        twin.predict(want[i:i + 1])
        np.testing.assert_allclose(f.x_prior, twin.x_prior, rtol=1e-14)


def test_distributed_policy_reseeds_each_filter_from_its_own_child():
    make = lambda i: KalmanFilter(f"kf{i}", np.eye(2), np.zeros((2, 1)), np.eye(2),  # noqa: E731
                                  np.eye(2), np.eye(2), np.eye(2), np.zeros(2), np.eye(2),
                                  ("a", "b"), ("u",), init_std=1.0)
    pol = DistributedPolicy(Chain(), np.ones((3, 2)), [make(i) for i in range(3)],
                            tuple(f"y{i}" for i in range(6)), ("u0", "u1", "u2"))
    pol.reseed(np.random.SeedSequence(5))
    pol.reset(0.0, np.zeros(6), None)
    children = np.random.SeedSequence(5).spawn(3)
    for f, child in zip(pol.filters, children):
        np.testing.assert_array_equal(f.x_prior, np.random.default_rng(child).standard_normal(2))


# ---- the mobile robot's wheel-torque controllers (chapter 5) ------------------------------

class Reduced:
    """Reduced dynamics of a differential drive: eta = wheel rates, tau = m eta' + c eta."""

    r, b = 0.05, 0.3

    def torques(self, eta_dot: np.ndarray, eta: np.ndarray) -> np.ndarray:
        return 0.02 * np.asarray(eta_dot) + 0.001 * np.asarray(eta)

    def wheel_rates(self, v: float, omega: float) -> np.ndarray:
        return np.array([(v + self.b / 2 * omega) / self.r, (v - self.b / 2 * omega) / self.r])


class Circle:
    """The chained-form reference of the unit circle driven forward at v = 0.5 m/s, omega =
    0.5 rad/s (constant inputs u1d, u2d; exact flow)."""

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        self.xd = np.array([0.0, 0.0, 1.0])      # theta, x cos + y sin, x sin - y cos

    def inputs(self, t: float):
        return np.array([0.5, 0.0, 0.0]), np.array([0.0, 0.0, 0.0])

    def advance(self, t: float, h: float) -> None:
        th = self.xd[0] + 0.5 * h               # the pose turns on the unit circle
        self.xd = np.array([th, 0.0, 1.0])


def quat_of_yaw(th: float) -> np.ndarray:
    return np.array([cos(th / 2), 0.0, 0.0, sin(th / 2)])


def robot_y(px, py, th, wR, wL) -> np.ndarray:
    return np.concatenate([[px, py], quat_of_yaw(th), [wR, wL]])


def test_kanayama_law_at_a_sample():
    g = KanayamaGains(Kx=2.0, Ky=10.0, Kth=4.0, k_wheel=20.0)
    red = Reduced()
    ctrl = KanayamaTracker(Circle(), red, 0.01, g)
    y = robot_y(0.1, -0.9, 0.2, 3.0, 2.0)
    ctrl.reset(0.0, y, None)
    tau = ctrl(0.0, y, None)
    xr, yr, thr = from_chained(0.0, 0.0, 1.0)
    v_r, om_r = 0.0 + 1.0 * 0.5, 0.5
    c, s = cos(0.2), sin(0.2)
    ex, ey = c * (xr - 0.1) + s * (yr + 0.9), -s * (xr - 0.1) + c * (yr + 0.9)
    eth = thr - 0.2
    v = v_r * cos(eth) + 2.0 * ex
    om = om_r + v_r * (10.0 * ey + 4.0 * sin(eth))
    eta = np.array([3.0, 2.0])
    want = np.clip(red.torques(20.0 * (red.wheel_rates(v, om) - eta), eta), -TAU_MAX, TAU_MAX)
    np.testing.assert_allclose(tau, want, rtol=1e-12)
    out = ctrl.signals()
    assert (out["e_x"], out["e_y"], out["e_th"]) == pytest.approx((ex, ey, eth), abs=1e-14)
    assert (out["ref_x"], out["ref_y"]) == pytest.approx((xr, yr), abs=1e-14)
    assert ctrl.reference.xd[0] == pytest.approx(0.005)          # advanced by Ts


def test_kanayama_tracks_the_circle_on_a_kinematic_robot():
    """A robot whose wheels follow the commanded rates at once (torque / m integrated) closes
    the loop: the pose error on the circle falls below 2 mm in 20 s."""
    red, Ts = Reduced(), 0.01
    ctrl = KanayamaTracker(Circle(), red, Ts, KanayamaGains())
    px, py, th = 0.2, -0.8, 0.3      # the circle starts at (0, -1)
    eta = np.zeros(2)
    y = robot_y(px, py, th, *eta)
    ctrl.reset(0.0, y, None)
    for k in range(2000):
        tau = ctrl(k * Ts, robot_y(px, py, th, *eta), None)
        eta = eta + Ts * (tau - 0.001 * eta) / 0.02
        v, om = red.r * (eta[0] + eta[1]) / 2, red.r * (eta[0] - eta[1]) / red.b
        px, py, th = px + Ts * v * cos(th), py + Ts * v * sin(th), th + Ts * om
    e = ctrl.signals()
    assert abs(e["e_x"]) + abs(e["e_y"]) < 2e-3 and abs(e["e_th"]) < 2e-2


class FixedInner:
    """A chained-form controller stub that returns fixed (v1, v2) and records what it saw."""

    def __init__(self) -> None:
        self.reference = Circle()
        self.seen = []

    def reset(self, t0, y0, r0):
        self.seen.append(("reset", np.array(y0)))
        self.started = (t0, r0)

    def __call__(self, t, x, r):
        self.seen.append(("call", np.array(x)))
        self.when = (t, r)
        return np.array([0.4, -0.2])

    def signals(self):
        return {"x3_dot_hat": 0.7}


def test_chained_torque_adapter_maps_v1_v2_to_wheel_torques_by_5_Ea():
    red, inner = Reduced(), FixedInner()
    ad = ChainedTorqueAdapter(inner, red)
    y = robot_y(0.3, -0.2, 0.4, 10.0, 6.0)
    ad.reset(0.25, y, "r0")
    assert inner.started == (0.25, "r0")
    tau = ad(0.5, y, "r")
    assert inner.when == (0.5, "r")
    v, om = red.r * 16.0 / 2, red.r * 4.0 / red.b
    c, s = cos(0.4), sin(0.4)
    x3 = 0.3 * s + 0.2 * c
    x = np.array([0.4, 0.3 * c - 0.2 * s, x3, om, v - x3 * om])
    np.testing.assert_allclose(inner.seen[1][1], x, rtol=1e-12)
    np.testing.assert_allclose(inner.seen[0][1], x, rtol=1e-12)
    v_dot = -0.2 + 0.7 * om + x3 * 0.4
    eta_dot = red.wheel_rates(v_dot, 0.4)
    want = np.clip(red.torques(eta_dot, np.array([10.0, 6.0])), -TAU_MAX, TAU_MAX)
    np.testing.assert_allclose(tau, want, rtol=1e-12)
    out = ad.signals()
    assert out["u1"] == pytest.approx(om) and out["u2"] == pytest.approx(v - x3 * om)
    assert (out["v_odo"], out["omega_odo"]) == pytest.approx((v, om))
    assert out["x3_dot_hat"] == 0.7
    assert (out["ref_x"], out["ref_y"]) == pytest.approx(from_chained(0.0, 0.0, 1.0)[:2])


def test_odometry_unwraps_the_heading_across_pi():
    inner = FixedInner()
    ad = ChainedTorqueAdapter(inner, Reduced())
    ad.reset(0.0, robot_y(0, 0, 3.1, 0, 0), None)
    ad(0.0, robot_y(0, 0, 3.2, 0, 0), None)      # yaw() gives 3.2 - 2 pi
    assert inner.seen[-1][1][0] == pytest.approx(3.2, abs=1e-12)


class Strong(Reduced):
    """Reduced dynamics demanding far more than the motors give, in both directions."""

    def torques(self, eta_dot, eta):
        return np.array([1e3, -1e3])


def test_a_second_reset_takes_the_heading_afresh():
    """After a run that wound the heading past 2 pi, a reset reads the new heading as it is."""
    for make in (lambda: ChainedTorqueAdapter(FixedInner(), Reduced()),
                 lambda: KanayamaTracker(Circle(), Reduced(), 0.01, KanayamaGains())):
        ctrl = make()
        ctrl.reset(0.0, robot_y(0, 0, 0.0, 0, 0), None)
        for th in np.linspace(0.0, 6.0, 13):
            ctrl(0.0, robot_y(0, 0, th, 0, 0), None)
        assert ctrl.odometry.theta == pytest.approx(6.0)
        ctrl.reset(0.0, robot_y(0, 0, 0.1, 0, 0), None)
        assert ctrl.odometry.theta == pytest.approx(0.1)


def test_torques_are_clipped_at_tau_max_both_ways():
    assert TAU_MAX == 3.0
    ctrl = KanayamaTracker(Circle(), Strong(), 0.01, KanayamaGains())
    y = robot_y(5.0, 5.0, 0.0, 0.0, 0.0)
    ctrl.reset(0.0, y, None)
    np.testing.assert_array_equal(ctrl(0.0, y, None), [3.0, -3.0])
    ad = ChainedTorqueAdapter(FixedInner(), Strong())
    ad.reset(0.0, y, None)
    np.testing.assert_array_equal(ad(0.0, y, None), [3.0, -3.0])


class Ramp(Circle):
    """A reference whose inputs depend on time and which records when it is advanced."""

    def inputs(self, t: float):
        return np.array([0.5 + 0.1 * t, 0.1, 0.0]), np.array([0.2 * t, 0.3, 0.0])

    def advance(self, t: float, h: float) -> None:
        self.advanced = (t, h)
        self.xd = self.xd + np.array([0.1, 0.2, 0.3])


def test_kanayama_reads_the_reference_at_its_time_and_reports_chained_errors():
    red = Reduced()
    ref = Ramp()
    gains = KanayamaGains(k_wheel=1.0)                      # torques below the limit
    ctrl = KanayamaTracker(ref, red, 0.02, gains)
    y = robot_y(0.1, -0.9, 0.2, 0.0, 0.0)
    ctrl.reset(0.0, y, None)
    ref.xd = np.array([0.1, 0.4, 0.8])
    ctrl(2.0, y, None)
    assert ref.advanced == (2.0, 0.02)
    v_r = 0.4 + 0.8 * 0.7                                   # u2d + x3d u1d at t = 2
    xr, yr, thr = from_chained(0.1, 0.4, 0.8)
    c, s = cos(0.2), sin(0.2)
    ey = -s * (xr - 0.1) + c * (yr + 0.9)
    eth = thr - 0.2
    out = ctrl.signals()
    x = (0.2, 0.1 * c - 0.9 * s, 0.1 * s + 0.9 * c)         # to_chained of the pose
    assert set(out) == {"e_x", "e_y", "e_th", "x1e", "x2e", "x3e", "ref_x", "ref_y"}
    assert (out["x1e"], out["x2e"], out["x3e"]) == pytest.approx(
        (x[0] - 0.1, x[1] - 0.4, x[2] - 0.8), abs=1e-14)
    om = 0.7 + v_r * (20.0 * ey + 6.0 * sin(eth))
    v = v_r * cos(eth) + 3.0 * out["e_x"]
    eta = np.zeros(2)
    want = red.torques(1.0 * (red.wheel_rates(v, om) - eta), eta)
    assert np.abs(want).max() < 3.0
    ctrl2 = KanayamaTracker(Ramp(), red, 0.02, gains)
    ctrl2.reset(0.0, y, None)
    ctrl2.reference.xd = np.array([0.1, 0.4, 0.8])
    np.testing.assert_allclose(ctrl2(2.0, y, None), want, rtol=1e-12)


# ---- recursive terminal sliding mode (chapter 5) ------------------------------------------

def test_sig_phi_sgn():
    assert sig(-8.0, 1 / 3) == pytest.approx(-2.0) and sig(0.0, 0.5) == 0.0
    assert sig(4.0, 0.5) == pytest.approx(2.0) and sig(1.0, 0.3) == 1.0
    assert (sgn(3.0), sgn(-0.1), sgn(0.0)) == (1.0, -1.0, 0.0)
    a, e = 5 / 9, 0.1
    for x in (-0.7, -0.01, 0.0, 0.2, 1.3):
        f, f1, f2 = phi(x, a, e)
        assert f == pytest.approx(x * (x * x + e * e) ** ((a - 1) / 2), rel=1e-14, abs=1e-300)
        h = 1e-5
        d = lambda x: phi(x, a, e)[0]  # noqa: E731
        assert f1 == pytest.approx((d(x + h) - d(x - h)) / (2 * h), rel=1e-7)
        d1 = lambda x: phi(x, a, e)[1]  # noqa: E731
        assert f2 == pytest.approx((d1(x + h) - d1(x - h)) / (2 * h), rel=1e-5, abs=1e-6)
    assert phi(0.3, 1.0, e) == pytest.approx((0.3, 1.0, 0.0), abs=1e-14)   # a = 1: identity


def test_tsmc_oracle_mode_needs_the_oracle():
    with pytest.raises(ValueError, match=r"^mode 'oracle' needs the true disturbance \(the "
                                         r"oracle input\)$"):
        RecursiveTSMC(TSMCGains(mode="oracle"), 0.01, Circle(), lambda *a: (0, 0, 0), None)
    RecursiveTSMC(TSMCGains(mode="filter"), 0.01, Circle(), lambda *a: (0, 0, 0), None)


def test_tsmc_observer_estimates_and_the_first_channel():
    """One sample: d_hat of (5.12), v1 of (5.5), z advanced by (5.10) over Ts."""
    g = TSMCGains(mode="filter", gate=True, k=10.0, beta=2.0, eps_obs=3.0, z0_offset=0.5)
    drift = lambda x1, x2, u1, u2, v1, v2: (0.2 * x1, 0.0, 0.0)  # noqa: E731
    ctrl = RecursiveTSMC(g, 0.01, Circle(), drift, None)
    y = np.array([0.1, 0.3, -0.9, 0.6, 0.1])
    ctrl.reset(0.0, y, None)
    assert ctrl.z == pytest.approx(-0.4) and ctrl.v2 == 0.0
    ctrl(0.0, y, None)
    out = ctrl.signals()
    s, f = 0.5, 0.2 * 0.1
    d_hat = -10 * s - 2 * 1.0 - 3 * s ** 0.6 - abs(f) - f
    assert out["s"] == pytest.approx(s) and out["d_hat"] == pytest.approx(d_hat, rel=1e-12)
    zdot = 0.3 * 0.6 - 2.0 - 10 * s - abs(f) - 3 * s ** 0.6
    assert ctrl.z == pytest.approx(-0.4 + 0.01 * zdot, rel=1e-12)
    e1, e2 = 0.1, 0.6 - 0.5
    ph = phi(e1, 3 / 5, 1e-2)
    S = e2 + 5 * ph[0]
    assert out["S"] == pytest.approx(S, rel=1e-12)
    assert out["v1"] == pytest.approx(-5 * sig(S, 3 / 5) - 5 * ph[1] * e2, rel=1e-12)
    assert out["d_used"] == 0.0 and not ctrl.gate_open   # the gate holds until s changes sign
    assert out["v2"] == 0.0 and ctrl.v2 == pytest.approx(0.01 * out["w"], rel=1e-12)


def test_tsmc_filter_gate_opens_when_the_observer_surface_changes_sign():
    drift = lambda *a: (0.0, 0.0, 0.0)  # noqa: E731
    ctrl = RecursiveTSMC(TSMCGains(mode="filter", z0_offset=0.05), 0.01, Circle(), drift, None)
    y = np.array([0.0, 0.0, -1.0, 0.5, 0.0])
    ctrl.reset(0.0, y, None)
    opened = None
    for k in range(200):
        ctrl(k * 0.01, y, None)
        if ctrl.gate_open:
            opened = k
            break
    assert opened is not None and opened > 0
    assert ctrl.signals()["s"] < 0                        # s(0) = z0_offset > 0 flipped
    # the filter starts at the observer's estimate, at rest (its derivatives zero)
    np.testing.assert_array_equal(ctrl.dF, [ctrl.signals()["d_hat"], 0.0, 0.0])
    ungated = RecursiveTSMC(TSMCGains(mode="filter", gate=False), 0.01, Circle(), drift, None)
    ungated.reset(0.0, y, None)
    assert ungated.gate_open


def test_tsmc_oracle_mode_uses_the_true_disturbance():
    d = (0.3, 0.1, -0.2)
    drift = lambda *a: (0.0, 0.0, 0.0)  # noqa: E731
    ctrl = RecursiveTSMC(TSMCGains(), 0.01, Circle(), drift, lambda t: d)
    y = np.array([0.0, 0.1, -0.9, 0.5, 0.0])
    ctrl.reset(0.0, y, None)
    ctrl(0.0, y, None)
    out = ctrl.signals()
    assert out["d_used"] == 0.3
    assert out["x3_dot_hat"] == pytest.approx(0.1 * 0.5 + 0.3)


# ---- Luenberger monitor (chapter 10 baseline) ---------------------------------------------

def test_luenberger_update_by_its_equation():
    A = np.array([[-2.0, -10.0], [0.5, -3.0]])
    B, C, D = np.array([1.0, 0.5]), np.array([[1.0, 0.2], [0.0, 1.0]]), np.array([0.3, 0.0])
    L = np.array([[2.0, 0.0], [0.1, 1.5]])
    obs = LuenbergerObserver(A, B, C, D, L, 0.01, ThresholdDetector(np.array([0.1, 0.1]), 0.0))
    obs.reset(0.0, np.zeros(2))
    assert obs.signals() == {}
    x, u_prev = np.zeros(2), 0.0
    for t, y, u in ((0.01, np.array([0.5, 0.2]), 0.4), (0.02, np.array([0.4, 0.05]), -0.1)):
        assert obs.estimates() == {"vy_hat": x[0], "r_hat": x[1]}
        res = y - C @ x - D * u_prev
        obs.update(t, y, np.array([u]))
        s = obs.signals()
        assert set(s) == {"vy_hat", "r_hat", "res_ay", "res_r", "alarm_a", "alarm_s"}
        assert (s["vy_hat"], s["r_hat"]) == (x[0], x[1])         # the estimate of sample k
        np.testing.assert_allclose([s["res_ay"], s["res_r"]], res, rtol=1e-14)
        assert (s["alarm_a"], s["alarm_s"]) == tuple(float(abs(r) > 0.1) for r in res)
        x = x + 0.01 * (A @ x + B * u + L @ res)
        u_prev = u
        np.testing.assert_allclose(obs.x, x, rtol=1e-14)


# ---- magnetic sliding mode attitude control (chapter 8) -----------------------------------

INERTIA = SimpleNamespace(L1=40.0, L2=2.0, Jn=np.diag([30.0, 28.0, 12.0]), dJ1_bar=0.1,
                          Jmax=30.0)
ENV = SimpleNamespace(period=5939.0, n=2 * np.pi / 5939.0)


def magnetic_reference(t, y, st, g, dob, Jn, Ts, T):
    """(8.20)-(8.27), (8.46), (8.53b)/(8.56), (O-1)-(O-2) written out: (M, s, kss, T_hat,
    next state)."""
    q, q4, w, B = y[0:3], y[3], y[4:7], y[7:10]
    Iq, ID, wf, uf, z = (st[i:i + 3].copy() for i in range(0, 15, 3))
    DB = np.outer(B, B) / (B @ B)
    CB = np.eye(3) - DB
    That = z + g.ke * Jn @ wf
    n = ENV.n
    s = w + g.kq * q + n * g.kq * g.kintq * Iq + ID
    ueq = (-g.kq * Jn @ (0.5 * (q4 * w + np.cross(q, w))) + np.cross(w, Jn @ w)
           - n * g.kq * g.kintq * Jn @ q)
    den = INERTIA.L1 - sqrt(3) * INERTIA.L2
    on = dob and t >= g.t_switch_T * T
    if on:
        ueq = ueq - That
        kss = 1.1 * INERTIA.L1 * g.e_inf / den
    else:
        wn, qn, Jm = np.linalg.norm(w), np.linalg.norm(q), INERTIA.Jmax
        kss = 1.1 * (sqrt(3) * (INERTIA.L1 + INERTIA.L2) / den * 1e-5 + INERTIA.L2 / den
                     * ((INERTIA.L1 + 2.1 * Jm) * wn ** 2 + Jm * 0.5 * g.kq * wn
                        + n * Jm * g.kq * g.kintq * qn))
    u = ueq - kss * np.sign(s) - g.ks * s
    M = np.cross(B, u) / (B @ B)
    Jw = Jn @ wf
    z1 = z + Ts * (-g.ke * z - g.ke ** 2 * Jw + g.ke * np.cross(wf, Jw) - g.ke * CB @ uf)
    tau = g.tau0_T * T * max(0.0, 1 - t / (3.0 * T))
    a = 1 - np.exp(-Ts / tau) if tau > 0 else 1.0
    nxt = np.concatenate([Iq + Ts * q, ID + Ts * np.linalg.solve(Jn, DB @ u),
                          wf + a * (w - wf), uf + a * (u - uf), z1])
    return M, s, kss, That, nxt


@pytest.mark.parametrize("dob", [False, True])
def test_magnetic_smc_sample_by_sample(dob):
    g = MagneticSMCGains(t_switch_T=0.5)
    Ts, T = 1.0, ENV.period
    ctrl = MagneticSMC(INERTIA, ENV, 1e-5, Ts, g, dob)
    y0 = np.array([0.1, -0.05, 0.02, 0.99, 1e-3, -2e-3, 5e-4, 2e-5, -1e-5, 3e-5])
    ctrl.reset(0.0, y0, None)
    st = np.zeros(15)
    st[6:9] = y0[4:7]
    st[12:15] = -g.ke * INERTIA.Jn @ y0[4:7]
    np.testing.assert_allclose(ctrl.state, st)
    for t in (0.0, 1.0, 0.5 * T, 0.5 * T + 1, 4.0 * T):
        y = y0 * (1 + 0.01 * t / T)
        M, s, kss, That, st = magnetic_reference(t, y, st, g, dob, INERTIA.Jn, Ts, T)
        got = ctrl(t, y, None)
        out = ctrl.signals()
        np.testing.assert_allclose(got, M, rtol=1e-10, atol=1e-18)
        np.testing.assert_allclose(out["s"], s, rtol=1e-12, atol=1e-18)
        assert out["kss"] == pytest.approx(kss, rel=1e-12)
        np.testing.assert_allclose(out["T_hat"], That, rtol=1e-10, atol=1e-18)
        assert set(out) == {"s", "u_eq", "u_reach", "kss", "T_hat", "dob_on"}
        u = out["u_eq"] + out["u_reach"]
        B = y[7:10]
        np.testing.assert_allclose(got, np.cross(B, u) / (B @ B), rtol=1e-12)   # (8.20)
        np.testing.assert_allclose(out["u_reach"], -kss * np.sign(s) - g.ks * s, rtol=1e-12,
                                   atol=1e-18)
        assert out["u_eq"].shape == out["u_reach"].shape == (3,)
        assert out["dob_on"] == float(dob and t >= 0.5 * T)
        np.testing.assert_allclose(ctrl.state, st, rtol=1e-10, atol=1e-18)
    assert ctrl.kss_dob == pytest.approx(1.1 * 40.0 * 1e-9 / (40.0 - sqrt(3) * 2.0))


def test_magnetic_smc_constant_filter_time():
    g = MagneticSMCGains(tau_constant=True)
    ctrl = MagneticSMC(INERTIA, ENV, 1e-5, 1.0, g, False)
    y = np.array([0.1, -0.05, 0.02, 0.99, 1e-3, -2e-3, 5e-4, 2e-5, -1e-5, 3e-5])
    ctrl.reset(0.0, np.r_[y[:4], 0.0, 0.0, 0.0, y[7:]], None)
    ctrl(10.0 * ENV.period, y, None)             # long after 3 orbits: τ still τ0
    a = 1 - np.exp(-1.0 / (1e-3 * ENV.period))
    np.testing.assert_allclose(ctrl.state[6:9], a * y[4:7], rtol=1e-12)


# ---- thruster PID with bounded allocation (chapter 9) -------------------------------------

def test_pid_allocation_every_fourth_sample_and_saturated_on_times():
    J = np.array([100.0, 120.0, 80.0])
    M = np.hstack([np.eye(6), -np.eye(6)])[:, :8]
    ctrl = PIDAllocation(AttitudeGains(), J, M, lambda t: np.zeros(3), period=0.4, Ts=0.1,
                         theta_names=("a", "b", "c"), rate_names=("p", "q", "r"),
                         u_names=tuple(f"u{i}" for i in range(8)))
    ctrl.reset(0.0, np.zeros(6), None)
    assert ctrl.signals()["tau_c"].shape == (3,) and ctrl.signals()["F_ref"].shape == (3,)
    y = np.array([-50.0, -50.0, -50.0, 0.0, 0.0, 0.0])     # a torque far beyond one thruster
    first = ctrl(0.0, y, None)
    assert first.max() == 1.0 and first.min() == 0.0
    outs = [ctrl(0.1 * k, y * (1 + k), None) for k in range(1, 9)]
    for u in outs[:3]:                                      # held over k = 1..3
        np.testing.assert_array_equal(u, first)
    # recomputed at k = 4 and k = 8 only: the integral holds the samples 0, 4 and 8
    np.testing.assert_allclose(ctrl.integ, (y + 5 * y + 9 * y)[:3] * 0.4)


def test_pid_allocation_gains_hold_and_bounds():
    J = np.array([100.0, 120.0, 80.0])
    rng = np.random.default_rng(4)
    M = rng.standard_normal((6, 8))
    g = AttitudeGains(wn=0.1, zeta=0.7)
    F = lambda t: np.array([0.1, 0.0, -0.1]) * t  # noqa: E731
    ctrl = PIDAllocation(g, J, M, F, period=0.5, Ts=0.1, theta_names=("a", "b", "c"),
                         rate_names=("p", "q", "r"), u_names=tuple(f"u{i}" for i in range(8)))
    np.testing.assert_allclose(ctrl.Kp, J * 0.01)
    np.testing.assert_allclose(ctrl.Kd, J * 2 * 0.7 * 0.1)
    np.testing.assert_allclose(ctrl.Ki, J * 0.2 * 0.001)
    y = np.array([0.02, -0.01, 0.03, 0.001, 0.0, -0.002])
    ctrl.reset(0.0, y, None)
    u0 = ctrl(0.0, y, None)
    integ = y[:3] * 0.5
    tau = -(ctrl.Kp * y[:3] + ctrl.Kd * y[3:] + ctrl.Ki * integ)
    W = np.diag([1, 1, 1, 0.3, 0.3, 0.3])
    want = lsq_linear(np.vstack([W @ M, 1e-2 * np.eye(8)]),
                      np.r_[W @ np.r_[tau, F(0.0)], np.zeros(8)], bounds=(0, 1),
                      method="bvls").x
    np.testing.assert_allclose(u0, want, atol=1e-9)
    np.testing.assert_allclose(ctrl.signals()["tau_c"], tau)
    assert u0.min() >= 0.0 and u0.max() <= 1.0
    for k in range(1, 5):                         # held until the next period
        np.testing.assert_array_equal(ctrl(0.1 * k, y * 3, None), u0)
    ctrl(0.5, y, None)
    np.testing.assert_allclose(ctrl.integ, 2 * y[:3] * 0.5)
    assert ctrl.reads == ("a", "b", "c", "p", "q", "r")
    assert ctrl.signals()["F_ref"].tolist() == F(0.5).tolist()
    big = ctrl(0.6, np.array([5.0, 5.0, 5.0, 1.0, 1.0, 1.0]), None)   # held: no recompute
    np.testing.assert_array_equal(big, ctrl.u)
    PIDAllocation(g, J, M, F, 1000.0000001, 1.0, ("a", "b", "c"), ("p", "q", "r"),
                  tuple(f"u{i}" for i in range(8)))            # within 1e-9 of the period
    with pytest.raises(ValueError, match="0.55 s is not a multiple of 0.1 s"):
        PIDAllocation(g, J, M, F, 0.55, 0.1, ("a", "b", "c"), ("p", "q", "r"),
                      tuple(f"u{i}" for i in range(8)))


# ---- wind-turbine pitch laws (chapter 2) --------------------------------------------------

def test_ts_v_law_is_feedforward_plus_feedback():
    law = TSvLaw(TwoRules(), np.array([[2.0], [4.0]]))
    assert law.signals() == {"beta_FF": 0.0, "beta_FB": 0.0}
    u = law(0.0, np.array([0.1, 0.2]), None, {"v_hat": 14.0})
    h = np.array([0.75, 0.25])
    ff, fb = h @ [0.05, 0.3], -(h @ [2.0, 4.0]) * 0.1
    np.testing.assert_allclose(u, [ff + fb], rtol=1e-14)
    assert law.signals() == {"beta_FF": pytest.approx(ff), "beta_FB": pytest.approx(fb)}


def test_ts_integral_control_bumpless_start_and_integration():
    ctl = TSIntegralControl(TwoRules(), [np.array([2.0, 0.5]), np.array([3.0, 0.8])], 0.1)
    y0 = np.array([0.0, 0.175])                   # v from pitch: 16 m/s, h = (0.5, 0.5)
    ctl.reset(0.0, y0, None)
    assert ctl.x_I == pytest.approx(-0.175 / 0.65)
    np.testing.assert_allclose(ctl(0.0, y0, None), [0.175], rtol=1e-13)   # bumpless
    y = np.array([0.2, 0.175])
    u = ctl(0.1, y, None)
    x_I = -0.175 / 0.65
    np.testing.assert_allclose(u, [-2.5 * 0.2 - 0.65 * x_I], rtol=1e-13)
    assert ctl.x_I == pytest.approx(x_I + 0.1 * 0.2)
    assert ctl.signals() == pytest.approx({"beta_P": -2.5 * 0.2, "beta_int": -0.65 * x_I,
                                           "v_hat_beta": 16.0, "x_I": x_I})


def test_gain_scheduled_pi_of_the_nrel_baseline():
    g = GSPIGains()
    assert (g.K_P, g.K_I, g.theta_K_deg) == (0.01882681, 0.008068634, 6.302336)
    pi = GainScheduledPI(97.0, 0.05, g)
    beta0 = np.radians(5.0)
    pi.reset(0.0, np.array([0.0, beta0]), None)
    assert pi.signals() == {"GK": pytest.approx(1 / (1 + 5.0 / 6.302336))}
    np.testing.assert_allclose(pi(0.0, np.array([0.0, beta0]), None), [beta0], rtol=1e-13)
    GK = 1 / (1 + 5.0 / 6.302336)
    assert pi.signals()["GK"] == pytest.approx(GK)
    u = pi(0.05, np.array([0.01, beta0]), None)
    int_e = beta0 / (GK * g.K_I)
    np.testing.assert_allclose(u, [GK * (g.K_P * 0.97 + g.K_I * int_e)], rtol=1e-13)
    assert pi.int_e == pytest.approx(int_e + 0.05 * 0.97)


@pytest.mark.parametrize("form", ["book", "exact"])
def test_tsmc_closes_the_loop_on_the_chained_benchmark_without_drift(form):
    """The chained plant (5.1) + (5.3) with f = 0 and the book's disturbance (5.30), RK4 at the
    control period 1 ms, oracle mode: x1 is within 3e-3 of its reference after 1 s and within
    1e-5 after 2 s (the first channel's terminal surface), and the recursive surfaces sigma3,
    sigma1 collapse."""
    from functools import partial

    from obs_mujoco.chapters.ch05_mobile_robot.model import (ChainedDynamics, ChainedReference,
                                                             disturbance, drift)
    h = 1e-3
    ctrl = RecursiveTSMC(TSMCGains(form=form), h, ChainedReference(False, np.zeros(3)),
                         partial(drift, on=False), disturbance)
    x, dyn = np.array([1.0, 0.0, -1.0, 2.0, -1.0]), ChainedDynamics(False)
    ctrl.reset(0.0, x, None)
    rows = []
    for k in range(3000):
        t = k * h
        v = ctrl(t, x, None)
        f = lambda tt, xx: dyn.rhs(tt, xx, v, np.array([disturbance(tt)[0]]))  # noqa: E731
        k1 = f(t, x)
        k2 = f(t + h / 2, x + h / 2 * k1)
        k3 = f(t + h / 2, x + h / 2 * k2)
        k4 = f(t + h, x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        s = ctrl.signals()
        rows.append((t, s["x1e"], s["sigma1"], s["sigma3"]))
    r = np.array(rows)
    assert abs(r[0, 1]) == 1.0
    assert np.abs(r[r[:, 0] >= 1.0, 1]).max() < 3e-3
    assert np.abs(r[r[:, 0] >= 2.0, 1]).max() < 1e-5
    assert np.abs(r[r[:, 0] >= 2.0, 3]).max() < 5e-3
    late = np.abs(r[r[:, 0] >= 2.5, 2]).max()
    assert late < 1e-3 < np.abs(r[:, 2]).max()


class RecordingDrift:
    """A drift using all six arguments, recording each call."""

    def __init__(self) -> None:
        self.calls = []

    def __call__(self, x1, x2, u1, u2, v1, v2):
        self.calls.append((x1, x2, u1, u2, v1, v2))
        return 0.1 * x1 + 0.2 * x2, 0.3 * u1 + 0.4 * u2, 0.5 * v1 + 0.6 * v2


def test_tsmc_evaluates_the_drift_at_the_plant_and_at_the_reference():
    drift = RecordingDrift()
    ref = Circle()
    ctrl = RecursiveTSMC(TSMCGains(gate=False), 0.01, ref, drift, lambda t: (0.0, 0.0, 0.0))
    y = np.array([0.1, 0.3, -0.9, 0.6, 0.2])
    ctrl.reset(0.0, y, None)
    ctrl.v2 = 0.7
    ctrl(0.0, y, None)
    v1 = ctrl.signals()["v1"]
    assert drift.calls[0] == pytest.approx((0.1, 0.3, 0.6, 0.2, v1, 0.7))
    xd = np.array([0.0, 0.0, 1.0])
    u1d, u2d = ref.inputs(0.0)
    assert drift.calls[1] == pytest.approx((xd[0], xd[1], u1d[0], u2d[0], u1d[1], u2d[1]))
    out = ctrl.signals()
    assert set(out) == {"x1e", "x2e", "x3e", "s", "sigma1", "sigma2", "sigma3", "S", "u1d",
                        "u2d", "v1", "v2", "w", "d_hat", "d_F", "d_used", "x3_dot_hat"}
    assert (out["u1d"], out["u2d"], out["v2"]) == (0.5, 0.0, 0.7)
    assert (out["x2e"], out["x3e"]) == pytest.approx((0.3, -1.9))
    f = 0.1 * 0.1 + 0.2 * 0.3
    assert out["x3_dot_hat"] == pytest.approx(0.3 * 0.6 + f)
    assert out["d_F"] == 0.0 and ctrl.dF.tolist() == [0.0, 0.0, 0.0]   # no filter in oracle


class Moving(Circle):
    """A reference held at a state with inputs whose derivatives are all nonzero."""

    def reset(self) -> None:
        self.xd = np.array([0.05, 0.1, 0.9])

    def inputs(self, t: float):
        return np.array([0.5, 0.2, -0.1]), np.array([0.3, 0.4, 0.25])


@pytest.mark.parametrize("form,mode", [("book", "oracle"), ("exact", "oracle"),
                                       ("book", "filter"), ("exact", "filter")])
def test_tsmc_recursive_surfaces_and_law_of_5_17_to_5_22(form, mode):
    """sigma1, sigma2, sigma3 and the law w of one sample written out for both forms: (5.22) as
    printed (``book``) and (5.Ex) (``exact``), README#g9."""
    drift = RecordingDrift()
    g = TSMCGains(form=form, rho1=3.0, rho2=2.0, delta=5.0, mu=1.5, k=10.0, beta=2.0,
                  eps_obs=3.0, z0_offset=0.2, mode=mode, gate=False)
    d = (0.3, -0.1, 0.2)
    ctrl = RecursiveTSMC(g, 0.01, Moving(), drift, (lambda t: d) if mode == "oracle" else None)
    y = np.array([0.1, 0.3, -0.9, 0.6, 0.2])
    ctrl.reset(0.0, y, None)
    ctrl.v2 = 0.7
    if mode == "filter":                        # the filter's states: the law's D, D', D''
        ctrl.dF = np.array(d)
    ctrl(0.0, y, None)
    out = ctrl.signals()
    x1, x2, x3, u1, u2 = y
    v1, v2 = out["v1"], 0.7
    xd = np.array([0.05, 0.1, 0.9])
    u1d, u2d = np.array([0.5, 0.2, -0.1]), np.array([0.3, 0.4, 0.25])
    assert (out["u1d"], out["u2d"]) == (0.5, 0.3)
    f, f1, f2 = drift(x1, x2, u1, u2, v1, v2)
    fd, fd1, fd2 = drift(*xd[:2], u1d[0], u2d[0], u1d[1], u2d[1])
    x2e, x3e, x2e1, x2e2 = x2 - xd[1], x3 - xd[2], u2 - u2d[0], v2 - u2d[1]
    if form == "book":
        x3e1 = d[0] + f - fd + x2e * u1d[0]
        x3e2 = d[1] + f1 - fd1 + x2e1 * u1d[0] + x2e * u1d[1]
    else:
        x3e1 = x2 * u1 - xd[1] * u1d[0] + f - fd + d[0]
        x3e2 = u2 * u1 + x2 * v1 + f1 + d[1] - u2d[0] * u1d[0] - xd[1] * u1d[1] - fd1
    s1, s1d, s1dd = x2e + x3e, x2e1 + x3e1, x2e2 + x3e2
    q1 = phi(s1, 5 / 9, 1e-2)
    s2 = s1d + 3.0 * q1[0]
    s2d = s1dd + 3.0 * q1[1] * s1d
    q2 = phi(s2, 5 / 7, 1e-2)
    sobs = 0.2
    s3 = sobs + s2d + 2.0 * q2[0]
    assert out["s"] == pytest.approx(sobs)
    assert out["sigma1"] == pytest.approx(s1, rel=1e-12)
    assert out["sigma2"] == pytest.approx(s2, rel=1e-12)
    assert out["sigma3"] == pytest.approx(s3, rel=1e-12)
    # the law: S' of the observer in oracle mode, T1, T2, the reaching term
    zdot = x2 * u1 - 2.0 - 10.0 * sobs - abs(f) - 3.0 * sig(sobs, 3 / 5)
    d_hat = -10.0 * sobs - 2.0 - 3.0 * sig(sobs, 3 / 5) - abs(f) - f
    S_dot = zdot - (x2 * u1 + f + d[0]) if mode == "oracle" else d_hat - d[0]
    T1 = 3.0 * (q1[2] * s1d ** 2 + q1[1] * s1dd)
    T2 = 2.0 * q2[1] * s2d
    reach = -5.0 * s3 - 1.5 * sig(s3, 3 / 5)
    if form == "book":
        w = (-2 * x2e1 * u1d[1] + u2d[2] - x2e2 * u1d[0] - x2e * u1d[2] + fd2 - d[2] - T1 - T2
             - f2 - S_dot + reach)
    else:
        e1, e2 = x1 - xd[0], u1 - u1d[0]
        ph1 = phi(e1, 3 / 5, 1e-2)
        S = e2 + 5 * ph1[0]
        v1dot = 15 * sig(S, 1 / 5) - 5 * (ph1[2] * e2 ** 2 + ph1[1] * (v1 - u1d[1])) + u1d[2]
        K = (-u2d[2] + v2 * u1 + 2 * u2 * v1 + x2 * v1dot + f2 + d[2] - u2d[1] * u1d[0]
             - 2 * u2d[0] * u1d[1] - xd[1] * u1d[2] - fd2)
        w = -K - T1 - T2 - S_dot + reach
    assert out["w"] == pytest.approx(w, rel=1e-12)
    assert ctrl.v2 == pytest.approx(0.7 + 0.01 * w, rel=1e-12)


def test_tsmc_saturated_observer_switching():
    """obs = sat: sw = clip(s / 0.01, -1, 1) inside the band (5.10)-(5.12)."""
    g = TSMCGains(mode="filter", obs="sat", k=10.0, beta=2.0, eps_obs=3.0, z0_offset=0.004)
    drift = lambda *a: (0.2, 0.0, 0.0)  # noqa: E731
    ctrl = RecursiveTSMC(g, 0.01, Circle(), drift, None)
    y = np.array([0.1, 0.3, -0.9, 0.6, 0.1])
    ctrl.reset(0.0, y, None)
    z0 = ctrl.z
    ctrl(0.0, y, None)
    s, sw, f = 0.004, 0.4, 0.2
    d_hat = -10 * s - 2 * sw - 3 * s ** 0.6 - abs(f) * sw - f
    assert ctrl.signals()["d_hat"] == pytest.approx(d_hat, rel=1e-12)
    zdot = 0.3 * 0.6 - 2 * sw - 10 * s - abs(f) * sw - 3 * s ** 0.6
    assert ctrl.z == pytest.approx(z0 + 0.01 * zdot, rel=1e-12)
    for s0, want in ((0.05, 1.0), (-0.05, -1.0)):       # saturated outside the band
        ctrl = RecursiveTSMC(TSMCGains(mode="filter", obs="sat", z0_offset=s0), 0.01, Circle(),
                             drift, None)
        ctrl.reset(0.0, y, None)
        ctrl(0.0, y, None)
        d_sat = -10 * s0 - 2 * want - 3 * sig(s0, 0.6) - 0.2 * want - 0.2
        assert ctrl.signals()["d_hat"] == pytest.approx(d_sat, rel=1e-12)
    sign = RecursiveTSMC(TSMCGains(mode="filter", obs="sign", z0_offset=0.004), 0.01, Circle(),
                         drift, None)                     # obs = sign: sgn(s) inside the band too
    sign.reset(0.0, y, None)
    sign(0.0, y, None)
    d_sign = -10 * 0.004 - 2 * 1.0 - 3 * 0.004 ** 0.6 - 0.2 * 1.0 - 0.2
    assert sign.signals()["d_hat"] == pytest.approx(d_sign, rel=1e-12)


def test_tsmc_estimate_filter_is_third_order_from_the_gate():
    """Once open, d_F follows F' = [F1, F2, wf^3 (d_hat - F0) - 3 wf^2 F1 - 3 wf F2] by forward
    Euler, and the law uses D = F (d_used = F0)."""
    h, wf = 0.001, 40.0
    drift = lambda *a: (0.0, 0.0, 0.0)  # noqa: E731
    ctrl = RecursiveTSMC(TSMCGains(mode="filter", gate=False), h, Circle(), drift, None)
    y = np.array([0.0, 0.1, -0.9, 0.5, 0.0])
    ctrl.reset(0.0, y, None)
    F = np.zeros(3)
    for k in range(30):
        yk = y + 0.01 * np.sin(0.3 * k)
        ctrl(k * h, yk, None)
        out = ctrl.signals()
        assert out["d_used"] == pytest.approx(F[0], abs=1e-12)
        assert out["d_F"] == pytest.approx(F[0], abs=1e-12)
        jerk = wf ** 3 * (out["d_hat"] - F[0]) - 3 * wf ** 2 * F[1] - 3 * wf * F[2]
        F = F + h * np.array([F[1], F[2], jerk])
        np.testing.assert_allclose(ctrl.dF, F, rtol=1e-10, atol=1e-12)
    assert abs(F[2]) > 1.0                               # the filter's states did move
