"""Behaviour tests of the joint-space controllers, each on its own: the law's output at given
measurements against the equation written out again here, and the closed loop on an exactly
known two-joint model (tracking and convergence numbers)."""
from __future__ import annotations

import numpy as np
import pytest

from controllers.adaptive_global_smc import AdaptiveGlobalSMC, AdaptiveGlobalSMCGains
from controllers.computed_torque import ComputedTorque, ComputedTorqueGains
from controllers.pd import PDGains, PDGravity
from controllers.smc import SMCGains, SlidingModeControl

Q, V, U = ("q1", "q2"), ("v1", "v2"), ("u1", "u2")
M0 = np.array([[2.0, 0.3], [0.3, 1.0]])


def inertia(q: np.ndarray) -> np.ndarray:
    """A configuration-dependent inertia of two joints (symmetric positive definite)."""
    c = np.cos(q[1])
    return M0 + 0.4 * np.array([[2 * c, c], [c, 0.0]])


def bias(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Coriolis-like, friction and gravity terms n(q, q̇)."""
    return np.array([0.5 * v[0] * v[1] + 3.0 * np.sin(q[0]), -0.2 * v[0] ** 2 + 0.1 * v[1]])


def gravity(q: np.ndarray) -> np.ndarray:
    return bias(q, np.zeros(2))


def inverse_dynamics(q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    return inertia(q) @ a + bias(q, v)


def reference(t: float) -> np.ndarray:
    """r = [qd, q̇d, q̈d] of a smooth trajectory."""
    return np.array([[0.5 * np.sin(t), 0.3 * np.cos(2 * t)],
                     [0.5 * np.cos(t), -0.6 * np.sin(2 * t)],
                     [-0.5 * np.sin(t), -1.2 * np.cos(2 * t)]])


def closed_loop(ctrl, T: float, Ts: float = 1e-3, x0=(0.4, -0.3, 0.0, 0.0),
                disturbance=lambda t: np.zeros(2), ref=reference):
    """M(q) q̈ + n(q, q̇) = u + d, semi-implicit Euler at Ts; returns (t, e) with e = q - qd."""
    q, v = np.array(x0[:2]), np.array(x0[2:])
    ctrl.reset(0.0, np.concatenate([q, v]), ref(0.0))
    ts, es, extra = [], [], []
    for k in range(int(round(T / Ts))):
        t = k * Ts
        r = ref(t)
        u = ctrl(t, np.concatenate([q, v]), r)
        extra.append(ctrl.signals())
        ts.append(t)
        es.append(q - r[0])
        a = np.linalg.solve(inertia(q), u + disturbance(t) - bias(q, v))
        v = v + Ts * a
        q = q + Ts * v
    return np.array(ts), np.array(es), extra


Y = np.array([0.3, -0.2, 0.7, -0.4])
R = np.array([[0.1, 0.2], [0.5, -0.5], [1.0, -2.0]])


# ---- PD with gravity compensation --------------------------------------------------------

def test_pd_law_is_minus_kp_e_minus_kd_edot_plus_gravity():
    ctrl = PDGravity(gravity, Q, V, U, PDGains(kp=7.0, kd=1.5))
    ctrl.reset(0.0, Y, R)
    assert ctrl.reads == Q + V and ctrl.commands == U
    e, ed = Y[:2] - R[0], Y[2:] - R[1]
    np.testing.assert_allclose(ctrl(0.0, Y, R), -7.0 * e - 1.5 * ed + gravity(Y[:2]), rtol=0,
                               atol=1e-15)
    np.testing.assert_array_equal(ctrl.signals()["e"], e)
    np.testing.assert_array_equal(ctrl.signals()["e_dot"], ed)
    ctrl.reset(0.0, Y, R)
    assert not ctrl.signals()["e"].any() and not ctrl.signals()["e_dot"].any()


def test_pd_regulates_to_a_set_point_with_exact_gravity():
    """A constant set point: with the gravity cancelled exactly the error decays to zero."""
    target = lambda t: np.array([[0.2, -0.1], [0.0, 0.0], [0.0, 0.0]])  # noqa: E731
    _, e, _ = closed_loop(PDGravity(gravity, Q, V, U, PDGains(kp=40.0, kd=12.0)), 6.0,
                          ref=target)
    assert np.abs(e[0]).max() > 0.1
    assert np.abs(e[-1]).max() < 1e-4


def test_pd_without_gravity_keeps_a_steady_offset():
    """The same loop without the gravity term settles at e = g(q)/kp, not at zero."""
    target = lambda t: np.array([[0.2, -0.1], [0.0, 0.0], [0.0, 0.0]])  # noqa: E731
    _, e, _ = closed_loop(PDGravity(lambda q: np.zeros(2), Q, V, U, PDGains(kp=40.0, kd=12.0)),
                          6.0, ref=target)
    np.testing.assert_allclose(e[-1, 0], -3.0 * np.sin(0.2 + e[-1, 0]) / 40.0, rtol=1e-3)


def test_joint_error_tracking_needs_a_rate_per_position():
    with pytest.raises(ValueError, match="^2 joint positions but 1 rates$"):
        PDGravity(gravity, Q, ("v1",), U, PDGains())


def test_pd_default_gains():
    assert PDGains() == PDGains(kp=20.0, kd=2.0)


# ---- computed torque ---------------------------------------------------------------------

def test_computed_torque_calls_inverse_dynamics_with_the_commanded_acceleration():
    calls = []

    def recorder(q, v, a):
        calls.append((q.copy(), v.copy(), a.copy()))
        return inverse_dynamics(q, v, a)

    ctrl = ComputedTorque(recorder, Q, V, U, ComputedTorqueGains(kp=9.0, kd=4.0))
    ctrl.reset(0.0, Y, R)
    u = ctrl(0.0, Y, R)
    e, ed = Y[:2] - R[0], Y[2:] - R[1]
    a = R[2] - 4.0 * ed - 9.0 * e
    (q, v, a_seen), = calls
    np.testing.assert_array_equal(q, Y[:2])
    np.testing.assert_array_equal(v, Y[2:])
    np.testing.assert_allclose(a_seen, a, rtol=0, atol=1e-15)
    np.testing.assert_allclose(u, inertia(Y[:2]) @ a + bias(Y[:2], Y[2:]), rtol=1e-14)
    np.testing.assert_array_equal(ctrl.signals()["e"], e)


def test_computed_torque_error_follows_the_second_order_decay():
    """Exact model: ë + kd ė + kp e = 0; with kp = 25, kd = 10 (double pole at -5) the error is
    (e0 + (5 e0 + ė0) t) e^{-5t}, matched within the Euler step's error."""
    ctrl = ComputedTorque(inverse_dynamics, Q, V, U, ComputedTorqueGains(kp=25.0, kd=10.0))
    t, e, _ = closed_loop(ctrl, 3.0, Ts=1e-4)
    e0 = np.array([0.4, -0.3]) - reference(0)[0]
    ed0 = -reference(0)[1]
    exact = (e0 + np.outer(t, 5 * e0 + ed0)) * np.exp(-5 * t)[:, None]
    assert np.abs(e - exact).max() < 2e-3
    assert np.abs(e[-1]).max() < 1e-4


def test_computed_torque_default_gains():
    assert ComputedTorqueGains() == ComputedTorqueGains(kp=100.0, kd=20.0)


# ---- plain sliding mode ------------------------------------------------------------------

def test_smc_law_at_a_sample():
    g = SMCGains(lam=2.0, k=1.5, K=0.7)
    ctrl = SlidingModeControl(inertia, bias, Q, V, U, g)
    ctrl.reset(0.0, Y, R)
    assert ctrl.reads == Q + V and ctrl.commands == U
    e, ed = Y[:2] - R[0], Y[2:] - R[1]
    s = ed + 2.0 * e
    u = bias(Y[:2], Y[2:]) - inertia(Y[:2]) @ (-R[2] + 2.0 * ed + 1.5 * s + 0.7 * np.sign(s))
    np.testing.assert_allclose(ctrl(0.0, Y, R), u, rtol=0, atol=1e-14)
    np.testing.assert_array_equal(ctrl.signals()["s"], s)
    np.testing.assert_array_equal(ctrl.signals()["e"], e)
    ctrl.reset(0.0, Y, R)
    assert not ctrl.signals()["s"].any()


def test_smc_switching_term_is_zero_on_the_surface():
    g = SMCGains(lam=2.0, k=1.5, K=0.7)
    ctrl = SlidingModeControl(inertia, bias, Q, V, U, g)
    y = np.concatenate([R[0], R[1]]) + np.array([0.0, 0.1, 0.0, 0.0])   # joint 1 on s = 0
    ctrl.reset(0.0, y, R)
    u = ctrl(0.0, y, R)
    s = np.array([0.0, 0.2])
    want = bias(y[:2], y[2:]) - inertia(y[:2]) @ (-R[2] + 1.5 * s + 0.7 * np.sign(s))
    assert np.all(np.isfinite(u))
    np.testing.assert_allclose(u, want, rtol=0, atol=1e-14)


def test_smc_reaches_the_surface_in_finite_time_despite_a_bounded_disturbance():
    """ṡ = M⁻¹d - k s - K sgn(s): with K above the bound of M⁻¹d, s reaches a band of the order
    of K Ts and stays there; the tracking error then decays at rate lam."""
    g = SMCGains(lam=3.0, k=2.0, K=4.0)
    d = lambda t: np.array([1.5 * np.sin(3 * t), -1.0])  # noqa: E731
    t, e, sig = closed_loop(SlidingModeControl(inertia, bias, Q, V, U, g), 4.0, disturbance=d)
    s = np.array([x["s"] for x in sig])
    reached = np.argmax(np.all(np.abs(s) < 0.02, axis=1))
    assert 0 < t[reached] < 1.0
    assert np.abs(s[reached:]).max() < 0.02
    assert np.abs(e[-1]).max() < 0.02 / 3.0 + 1e-3


def test_smc_default_gains():
    assert SMCGains() == SMCGains(lam=3.0, k=2.5, K=2.0)


# ---- adaptive global sliding mode (chapter 7) ---------------------------------------------

def agsmc_reference_law(preset: str, e, ed, qdd, r0, G, t, g, Gamma):
    """(7.6)-(7.11) written out: returns (v, s, rate)."""
    per_joint = preset in ("P2", "P3")
    z = ed + g.lam * e - r0 * np.exp(-g.beta * t)
    if per_joint:
        s = G * z
        x = G * s
        rate = {"norm2": np.linalg.norm(x), "norm1": np.abs(x).sum(),
                "abs": np.linalg.norm(s)}[g.law]
    else:
        s = np.array([G @ z])
        x = s[0] * G
        rate = abs(s[0]) * {"norm2": np.linalg.norm(G), "norm1": np.abs(G).sum(),
                            "abs": 1.0}[g.law]
    sw = np.sign(x) if g.sgn_eps == 0 else x / (np.abs(x) + g.sgn_eps)
    v = -qdd + g.lam * ed + g.beta * r0 * np.exp(-g.beta * t) + g.k * x + Gamma * sw
    return v, s, rate


@pytest.mark.parametrize("preset", ["P1", "P2", "P3", "P4"])
@pytest.mark.parametrize("law", ["norm2", "norm1", "abs"])
@pytest.mark.parametrize("sgn_eps", [0.0, 0.05])
def test_agsmc_law_and_adaptation_at_two_samples(preset, law, sgn_eps):
    G = (1.5, 0.9)
    g = AdaptiveGlobalSMCGains(preset=preset, lam=2.5, beta=1.2, k=1.7, kappa=0.8, law=law,
                               sgn_eps=sgn_eps, Gamma0=0.3, G=G)
    Ts = 0.01
    ctrl = AdaptiveGlobalSMC(inertia, bias, Q, V, U, Ts, g)
    y0 = np.array([0.2, -0.1, 0.3, 0.4])
    ctrl.reset(0.0, y0, R)
    global_term = preset in ("P1", "P2")
    r0 = (y0[2:] - R[1]) + 2.5 * (y0[:2] - R[0]) if global_term else np.zeros(2)
    np.testing.assert_allclose(ctrl.r0, r0, rtol=0, atol=1e-15)
    Gamma = 0.3
    for t, y in ((0.5, Y), (0.51, Y + 0.05)):
        e, ed = y[:2] - R[0], y[2:] - R[1]
        v, s, rate = agsmc_reference_law(preset, e, ed, R[2], r0, np.array(G), t, g, Gamma)
        u = ctrl(t, y, R)
        np.testing.assert_allclose(u, bias(y[:2], y[2:]) - inertia(y[:2]) @ v, rtol=0,
                                   atol=1e-13)
        sig = ctrl.signals()
        assert sig["Gamma_hat"] == pytest.approx(Gamma, abs=1e-15)   # u_k used Γ̂_k
        np.testing.assert_allclose(np.atleast_1d(sig["s"]), s, rtol=0, atol=1e-14)
        assert np.ndim(sig["s"]) == (1 if preset in ("P2", "P3") else 0)
        np.testing.assert_allclose(sig["e"], e, atol=1e-15)
        np.testing.assert_allclose(sig["e_dot"], ed, atol=1e-15)
        Gamma = Gamma + Ts * 0.8 * rate                               # (7.9), forward Euler
        assert ctrl.Gamma_hat == pytest.approx(Gamma, rel=1e-13)
    ctrl.reset(0.0, y0, R)
    assert ctrl.Gamma_hat == 0.3


def test_agsmc_global_term_starts_on_the_surface():
    """With r(0) stored from the first sample, z(0) = 0: the sliding variable starts at zero
    (the "global" property), whereas the reaching presets start off it."""
    y0 = np.array([0.2, -0.1, 0.3, 0.4])
    for preset, on_surface in (("P1", True), ("P2", True), ("P3", False), ("P4", False)):
        ctrl = AdaptiveGlobalSMC(inertia, bias, Q, V, U, 1e-3,
                                 AdaptiveGlobalSMCGains(preset=preset, G=(1.5, 0.9)))
        ctrl.reset(0.0, y0, R)
        ctrl(0.0, y0, R)
        assert (np.abs(ctrl.signals()["s"]).max() < 1e-15) == on_surface, preset


def test_agsmc_per_joint_tracks_under_a_matched_disturbance():
    """P2 on the exact model with a bounded disturbance: the error falls fifty-fold in 4 s and the
    adaptive gain grows fast while the surface is left, then slowly (sampled sgn chatters)."""
    g = AdaptiveGlobalSMCGains(preset="P2", G=(1.5, 0.9), sgn_eps=0.0)
    d = lambda t: np.array([2.0 * np.sin(2 * t), 1.0])  # noqa: E731
    t, e, sig = closed_loop(AdaptiveGlobalSMC(inertia, bias, Q, V, U, 1e-3, g), 6.0,
                            disturbance=d)
    Gam = np.array([x["Gamma_hat"] for x in sig])
    assert np.all(np.diff(Gam) >= 0)
    assert np.abs(e[t >= 4]).max() < 0.02 * np.abs(e[0]).max()        # 0.0114 of 0.6
    assert Gam[-1] > 0.5
    assert Gam[-1] - Gam[t >= 5][0] < 0.5 * (Gam[t >= 1][0] - Gam[0])


def test_agsmc_book_gains():
    g = AdaptiveGlobalSMCGains()
    assert (g.preset, g.lam, g.beta, g.k, g.kappa, g.law, g.sgn_eps, g.Gamma0, g.G) == \
        ("P1", 3.0, 1.5, 2.5, 3.0, "norm2", 0.0, 0.0, (1.5, 0.9, 1.2))


# ---- the flexible arm's controllers (chapter 6) --------------------------------------------

class LumpedNominal:
    """A nominal model of two hubs and two springs (joints in the order hub1, spring1, hub2,
    spring2) with a configuration-dependent inertia and bias; the hubs' rows depend on the
    spring states too, so a law that forgets to zero them is seen."""

    nv = 4

    def M(self, q: np.ndarray) -> np.ndarray:
        c = np.cos(q[2])
        return np.array([[3.0 + c + 0.3 * np.cos(q[1]), 0.4, 0.8 + 0.5 * c, 0.1],
                         [0.4, 0.5, 0.2, 0.05],
                         [0.8 + 0.5 * c, 0.2, 1.2, 0.3],
                         [0.1, 0.05, 0.3, 0.4]])

    def bias(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        return np.array([0.3 * v[0] * v[2] + 2.0 * np.sin(q[0]) + 0.2 * v[1] + 0.5 * q[3],
                         0.1 * v[1] + 0.2 * q[0], -0.15 * v[0] ** 2 + 0.3 * v[3] * v[1],
                         0.05 * v[3] - 0.1 * q[2]])


RIGID, FLEX = np.array([0, 2]), np.array([1, 3])
QF, VF = ("h1", "d1", "h2", "d2"), ("h1_dot", "d1_dot", "h2_dot", "d2_dot")
YF = np.array([0.3, 0.02, -0.4, -0.01, 0.5, 0.3, -0.2, 0.1])
RF = np.array([[0.1, -0.2], [0.2, 0.1], [-0.3, 0.4]])
K_F = np.array([40.0, 25.0])
D_R = np.array([0.5, 0.2])


def rigid_terms(nom: LumpedNominal, y: np.ndarray):
    """M and h at the rigid configuration (spring deflections and rates zeroed)."""
    q, v = y[:4].copy(), y[4:].copy()
    q[FLEX] = 0.0
    v[FLEX] = 0.0
    return nom.M(q), nom.bias(q, v)


def test_rigid_computed_torque_ignores_the_springs():
    from controllers.rigid_computed_torque import RigidComputedTorque
    nom = LumpedNominal()
    ctrl = RigidComputedTorque(nom, RIGID, FLEX, D_R, QF, VF, ("tau1", "tau2"),
                               ComputedTorqueGains(kp=16.0, kd=8.0))
    ctrl.reset(0.0, YF, RF)
    assert ctrl.reads == QF + VF and not ctrl.signals()["e"].any()
    M, h = rigid_terms(nom, YF)
    theta, omega = YF[RIGID], YF[4:][RIGID]
    a = RF[2] - 8.0 * (omega - RF[1]) - 16.0 * (theta - RF[0])
    tau = M[np.ix_(RIGID, RIGID)] @ a + h[RIGID] + D_R * omega
    np.testing.assert_allclose(ctrl(0.0, YF, RF), tau, rtol=1e-14)
    np.testing.assert_array_equal(ctrl.signals()["e"], theta - RF[0])
    np.testing.assert_array_equal(YF, np.array([0.3, 0.02, -0.4, -0.01, 0.5, 0.3, -0.2, 0.1]))
    other = YF.copy()
    other[[1, 3, 5, 7]] = [0.5, -0.5, 2.0, 3.0]            # any spring state: the same torque
    np.testing.assert_allclose(ctrl(0.0, other, RF), tau, rtol=1e-14)


def composite_reference(nom, y, r, p, g, eps):
    """(6.26)-(6.29) and the fast law about (6.16), README#g18-g19, written out with NumPy."""
    M, h = rigid_terms(nom, y)
    H = np.linalg.inv(M)
    theta, omega = y[:4][RIGID], y[4:][RIGID]
    delta, omega_d = y[:4][FLEX], y[4:][FLEX]
    dhat = p + g.n_obs * theta
    e1, e2 = theta - r[0], omega - r[1]
    s = e2 + g.k * e1 + dhat
    a_s = r[2] - g.k * e2 - g.k * dhat - g.rho * np.tanh(s)
    tau_s = h[RIGID] + D_R * omega + M[np.ix_(RIGID, RIGID)] @ a_s
    delta_bar = ((-M[np.ix_(FLEX, RIGID)] @ a_s - h[FLEX]) / K_F if g.quasi_steady
                 else np.zeros(2))
    z1 = delta - delta_bar
    H21, H22 = H[np.ix_(FLEX, RIGID)], H[np.ix_(FLEX, FLEX)]
    gain = (g.R1 * g.R2 + (1.0 if g.fast_law == "exact" else 0.0)) / eps
    w = H22 @ (K_F * z1) - gain * z1 - (g.R1 + g.R2) / np.sqrt(eps) * omega_d
    if not g.fast:
        tau_f = np.zeros(2)
    elif g.fast_inverse == "energy_lsq":
        W = np.linalg.inv(H22)
        tau_f = np.linalg.solve(H21.T @ W @ H21, H21.T @ W @ w)
    else:
        tau_f = np.linalg.pinv(H21) @ w
    return tau_s, tau_f, dhat, e1, s, delta_bar, z1


@pytest.mark.parametrize("variant", [
    {}, {"fast": False}, {"fast_law": "exact"}, {"fast_inverse": "pinv"},
    {"quasi_steady": False}, {"eps": 0.02}, {"eps_rule": "joint"}])
def test_composite_control_law_and_observer_over_two_samples(variant):
    from controllers.ndo_smc_backstepping import CompositeFlexibleControl, CompositeGains
    nom = LumpedNominal()
    g = CompositeGains(**({"k": 6.0, "rho": 4.0, "n_obs": 8.0, "R1": 3.0, "R2": 5.0} | variant))
    Ts = 0.002
    ctrl = CompositeFlexibleControl(nom, RIGID, FLEX, K_F, D_R, QF, VF, ("tau1", "tau2"), Ts, g)
    H = np.linalg.inv(nom.M(np.zeros(4)))
    eps = {"modal": 1 / np.linalg.eigvals(H[np.ix_(FLEX, FLEX)] @ np.diag(K_F)).real.min(),
           "joint": 1 / K_F.min()}[g.eps_rule] if g.eps == 0 else g.eps
    assert ctrl.eps == pytest.approx(eps, rel=1e-12)
    ctrl.reset(0.0, YF, RF)
    p = -8.0 * YF[RIGID]
    np.testing.assert_allclose(ctrl.p, p)
    for y in (YF, YF * 0.9 + 0.01):
        tau_s, tau_f, dhat, e1, s, delta_bar, z1 = composite_reference(nom, y, RF, p, g, eps)
        u = ctrl(0.0, y, RF)
        sig = ctrl.signals()
        for name, want in (("tau_s", tau_s), ("tau_f", tau_f), ("d_hat", dhat), ("e", e1),
                           ("s", s), ("delta_bar", delta_bar), ("z1", z1)):
            np.testing.assert_allclose(sig[name], want, rtol=1e-10, atol=1e-12, err_msg=name)
        np.testing.assert_allclose(u, tau_s + tau_f, rtol=1e-10, atol=1e-12)
        assert sig["eps"] == ctrl.eps
        # (6.26) discretised exactly for θ, ω held: p' = -n p - n (n θ + ω)
        decay = np.exp(-8.0 * Ts)
        theta, omega = y[:4][RIGID], y[4:][RIGID]
        p = decay * p + (1 - decay) * (-(8.0 * theta + omega))
        np.testing.assert_allclose(ctrl.p, p, rtol=1e-12)


def test_composite_fast_inverse_of_a_non_square_coupling():
    """Three spring coordinates and two hubs: Hbar21 is 3 x 2, so the energy-weighted least
    squares and the pseudo-inverse differ, each as written in README#g19."""
    from controllers.ndo_smc_backstepping import CompositeFlexibleControl, CompositeGains
    rng = np.random.default_rng(8)
    Araw = rng.standard_normal((5, 5))
    M5 = Araw @ Araw.T + 5 * np.eye(5)

    class Five:
        nv = 5

        def M(self, q):
            return M5

        def bias(self, q, v):
            return 0.1 * np.arange(5.0)
    rigid, flex = np.array([0, 3]), np.array([1, 2, 4])
    K_f = np.array([30.0, 40.0, 50.0])
    names = tuple(f"q{i}" for i in range(5)), tuple(f"v{i}" for i in range(5))
    y = np.array([0.1, 0.01, -0.02, 0.2, 0.03, 0.0, 0.1, -0.1, 0.0, 0.2])
    out = {}
    for inverse in ("energy_lsq", "pinv"):
        ctrl = CompositeFlexibleControl(Five(), rigid, flex, K_f, np.zeros(2), *names,
                                        ("t1", "t2"), 0.001, CompositeGains(fast_inverse=inverse))
        ctrl.reset(0.0, y, RF)
        ctrl(0.0, y, RF)
        out[inverse] = ctrl.signals()["tau_f"].copy()
        H = np.linalg.inv(M5)
        H21, H22 = H[np.ix_(flex, rigid)], H[np.ix_(flex, flex)]
        sig = ctrl.signals()
        eps = ctrl.eps
        w = (H22 @ (K_f * sig["z1"]) - (100.0 / eps) * sig["z1"]
             - (20.0 / np.sqrt(eps)) * y[5:][flex])
        W = np.linalg.inv(H22)
        want = (np.linalg.solve(H21.T @ W @ H21, H21.T @ W @ w) if inverse == "energy_lsq"
                else np.linalg.pinv(H21) @ w)
        np.testing.assert_allclose(out[inverse], want, rtol=1e-10)
    assert np.abs(out["energy_lsq"] - out["pinv"]).max() > 1e-3


def test_ndo_estimates_a_constant_kinematic_disturbance():
    """θ' = ω + d with a constant d: the observer's dhat = p + n θ converges to d at rate n."""
    from controllers.ndo_smc_backstepping import CompositeFlexibleControl, CompositeGains
    Ts, d = 1e-3, np.array([0.3, -0.2])
    ctrl = CompositeFlexibleControl(LumpedNominal(), RIGID, FLEX, K_F, D_R, QF, VF,
                                    ("tau1", "tau2"), Ts, CompositeGains(n_obs=10.0))
    theta, omega = np.array([0.1, 0.2]), np.array([0.5, -0.4])
    y = np.zeros(8)
    y[RIGID], y[4 + RIGID] = theta, omega
    ctrl.reset(0.0, y, RF)
    for k in range(1000):                       # 1 s = 10 time constants
        y[RIGID], y[4 + RIGID] = theta, omega
        ctrl(k * Ts, y, RF)
        theta = theta + Ts * (omega + d)       # exact for ω and d constant
    # sampled, the estimate settles at d + (n Ts / (1 - e^{-n Ts}) - 1)(ω + d) (θ ramps within
    # a period while the observer holds it); the start-up error has decayed by e^{-10}
    nTs = 10.0 * Ts
    steady = d + (nTs / (1 - np.exp(-nTs)) - 1) * (omega + d)
    np.testing.assert_allclose(ctrl.signals()["d_hat"], steady, rtol=0, atol=3e-5)
    assert np.abs(steady - d).max() > 3e-3


def test_composite_book_gains():
    from controllers.ndo_smc_backstepping import CompositeGains
    g = CompositeGains()
    assert (g.k, g.rho, g.n_obs, g.R1, g.R2, g.eps, g.eps_rule, g.fast, g.fast_law,
            g.fast_inverse, g.quasi_steady) == (10.0, 10.0, 10.0, 10.0, 10.0, 0.0, "modal",
                                                True, "book", "energy_lsq", True)
