"""Chapter 8 acceptance checks (obs_mujoco/chapters/ch08_spacecraft_attitude/README.md#checks):
1-9 (unit level), the short
CI variant (0.6 T) of 10-19 by default, the full 3 T checks 10-23 as slow tests."""
from math import sqrt

import numpy as np
import pytest

from controllers.magnetic_smc import MagneticSMC, MagneticSMCGains, observer_estimate, \
    observer_update
from obs_mujoco import Run, Scenario, run_scenario
from shared import shared_run
from obs_mujoco.errors import ModelError
from obs_mujoco.chapters.ch08_spacecraft_attitude.model import Inertia
from obs_mujoco.chapters.ch08_spacecraft_attitude.environment import (
    Environment, attitude_matrix, field_inertial, orbit, torques)
from obs_mujoco.chapters.ch08_spacecraft_attitude.measures import (PERIOD, attitude_error_deg,
                                                                  comparison, envelope, window)
from obs_mujoco.chapters.ch08_spacecraft_attitude.model import DISTURBANCES
from obs_mujoco.chapters.ch08_spacecraft_attitude.scenarios import Q0, W0

INERTIA, ENV = Inertia(), Environment()
BOUNDS = ENV.bounds(INERTIA.Jmax, INERTIA.Jmin, INERTIA.L2)
q0 = Q0 / np.linalg.norm(Q0)


def run(name: str, **settings) -> Run:
    return shared_run(Scenario.make(name, settings=settings))


def test_1_inertia_bounds():
    assert INERTIA.L1 == pytest.approx(1.1475, abs=1e-6)
    assert INERTIA.L2 == pytest.approx(0.569048, abs=1e-6)
    assert sqrt(3) * INERTIA.L2 / INERTIA.L1 == pytest.approx(0.8589, abs=1e-4)
    np.testing.assert_allclose(np.linalg.eigvalsh(INERTIA.J_true()), [1.5511, 2.8460, 3.5112],
                               atol=1e-4)
    with pytest.raises(ModelError, match="L1 > sqrt\\(3\\) L2"):
        Inertia(dJ2_bar=0.2)


def test_2_orbit():
    assert ENV.n == pytest.approx(1.05795e-3, rel=1e-5)
    assert ENV.r_o / 1e3 == pytest.approx(7088.18, abs=0.1)
    # the book's 1.728 uses its rounded n = 6.07e-2 deg/s; with 2 pi / T it is 1.7302
    assert np.linalg.norm(W0) / np.radians(6.07e-2) == pytest.approx(1.728, abs=0.002)
    assert np.linalg.norm(W0) / ENV.n == pytest.approx(1.7302, abs=1e-4)


def test_3_initial_sliding_vector():
    np.testing.assert_allclose(W0 + 3.5e-3 * q0[:3], [1.3033e-3, 3.6970e-3, 1.0472e-3], atol=1e-7)
    # Table 8.1's s(t0) row (in 1e-3 1/s) matches kq = 2.5e-3 (README#g1)
    np.testing.assert_allclose((W0 + 2.5e-3 * q0[:3]) * 1e3, [1.18, 2.99, 1.05], atol=6e-3)


def test_4_field():
    e = ENV.vector()
    r, _ = orbit(0.0, e)
    BN = field_inertial(0.0, r, e)
    np.testing.assert_allclose(BN, [-2.1073e-6, -3.3787e-6, 2.13539e-5], atol=1e-9)
    np.testing.assert_allclose(attitude_matrix(q0[:3], q0[3]) @ BN,
                               [-2.16154e-5, 1.5e-8, -2.14933e-6], atol=1e-9)
    norms = [np.linalg.norm(field_inertial(t, orbit(t, e)[0], e))
             for t in np.linspace(0, PERIOD, 600)]
    assert 2.16e-5 <= min(norms) and max(norms) <= 4.33e-5


def test_4_attitude_matrix_convention():
    phi = 0.3
    A = attitude_matrix(np.array([0, 0, np.sin(phi / 2)]), np.cos(phi / 2))
    np.testing.assert_allclose(A, [[np.cos(phi), np.sin(phi), 0], [-np.sin(phi), np.cos(phi), 0],
                                   [0, 0, 1]], atol=1e-15)


def test_5_projection():
    rng = np.random.default_rng(0)
    for _ in range(100):
        B, u = rng.normal(size=3) * 3e-5, rng.normal(size=3) * 1e-4
        DB = np.outer(B, B) / (B @ B)
        CB = np.eye(3) - DB
        assert np.max(np.abs(CB @ B)) < 1e-15 * np.linalg.norm(B)
        M = np.cross(B, u) / (B @ B)
        np.testing.assert_allclose(np.cross(M, B), CB @ u, rtol=1e-12, atol=1e-15 * 1e-4)


def test_6_disturbance_bounds_and_initial_torques():
    assert BOUNDS["gg"] == pytest.approx(5.5254e-6, rel=1e-4)
    assert BOUNDS["aero"] == pytest.approx(1.3346e-7, rel=1e-4)
    assert BOUNDS["solar"] == pytest.approx(1.5741e-7, rel=1e-4)
    assert BOUNDS["mag"] == pytest.approx(2.2494e-5, rel=1e-4)
    assert BOUNDS["S"] == pytest.approx(2.8311e-5, rel=1e-4)
    e = ENV.vector()
    r, v = orbit(0.0, e)
    A = attitude_matrix(q0[:3], q0[3])
    T = torques(r, v, A, INERTIA.J_true(), A @ field_inertial(0.0, r, e), e)
    np.testing.assert_allclose(T[0], [-1.4213e-6, -6.0826e-7, 1.0705e-7], rtol=1e-3)
    np.testing.assert_allclose(T[3], [-6.4937e-7, -5.8398e-6, 6.4892e-6], rtol=1e-3)


def test_7_and_8_equivalent_control_and_dob_gain():
    r = run("ch08.s1", orbits=0.001)
    np.testing.assert_allclose(r["signals/u_eq"][0][:2], [-1.0598e-5, -9.5737e-6], rtol=5e-3)
    assert r["signals/u_eq"][0][2] == pytest.approx(-2.64e-8, rel=0.01)
    ctrl = MagneticSMC(INERTIA, ENV, BOUNDS["S"], 0.1, MagneticSMCGains(), dob=True)
    expected = 1.1 * INERTIA.L1 * 1e-9 / (INERTIA.L1 - sqrt(3) * INERTIA.L2)
    assert ctrl.kss_dob == pytest.approx(expected, rel=1e-12) and 3e-9 < expected < 3e-8


def test_9_observer_sanity_on_the_nominal_plant():
    """Filters bypassed; the nominal plant driven by a constant d with u = 0 (RK4, 0.1 s)."""
    Jn, ke, Ts = INERTIA.Jn, 2.7, 0.1
    d = np.array([1e-5, -2e-5, 5e-6])
    w = np.array([1e-3, -5e-4, 2e-4])
    z = -ke * Jn @ w
    f = lambda w: np.linalg.solve(Jn, d - np.cross(w, Jn @ w))
    zero, eye = np.zeros(3), np.eye(3)
    for k in range(1, 51):
        z = observer_update(z, w, zero, eye, Jn, ke, Ts)
        k1 = f(w); k2 = f(w + Ts / 2 * k1); k3 = f(w + Ts / 2 * k2); k4 = f(w + Ts * k3)
        w = w + Ts / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        ratio = np.max(np.abs(observer_estimate(z, w, Jn, ke) / d - 1))
        if k == 20:
            assert ratio < 0.01
    assert ratio < 1e-3


# ------------------------------------------------------------------------- short CI variant
def test_short_variant_matches_the_first_part_and_the_claims():
    base, dob = run("ch08.s1", orbits=0.6), run("ch08.s2", orbits=0.6)
    t = base.t
    s = base["signals/s"]
    first = [t[np.argmax(np.sign(s[:, i]) != np.sign(s[0, i]))] for i in range(3)]
    assert max(first) < 30                                                     # check 10
    assert np.max(np.abs(s[window(base, 0.1, 0.6)])) < 1e-4
    M = np.abs(base.stack("u", ["M1", "M2", "M3"]))
    assert 40 <= M.max() <= 60 and t[np.argmax(M.max(axis=1))] < 60           # check 11
    assert attitude_error_deg(base)[np.searchsorted(t, 0.5 * PERIOD)] < 20    # check 13 (part)
    c = comparison(base, dob, 0.55, 0.6)
    assert c["effort_ratio"] > 30 and c["reach_ratio"] > 1e3 and c["chatter_ratio"] > 100
    assert c["s_dob"] < 5e-6 and c["estimation_error"] < 5e-7
    assert np.all(dob["signals/kss"][window(dob, 0.5, 0.6)] == pytest.approx(
        MagneticSMC(INERTIA, ENV, BOUNDS["S"], 0.1, MagneticSMCGains(), True).kss_dob))


def test_disturbances_stay_within_their_bounds_and_t_unc_within_its_envelope():
    base = run("ch08.s1", orbits=0.6)
    for name, key in zip(DISTURBANCES, ("gg", "aero", "solar", "mag")):
        assert np.max(np.abs(base[f"signals/truth.{name}"])) <= BOUNDS[key]        # check 21
    t_unc = np.linalg.norm(base["signals/truth.T_unc"], axis=1)
    assert np.all(t_unc <= envelope(base, BOUNDS["S"]))                            # check 20
    assert np.max(t_unc) > 1e-4   # the envelope is tested against something that matters


def test_compiled_plant_matches_a_python_rk4_of_the_same_equations():
    from obs_mujoco.chapters.ch08_spacecraft_attitude.model import plant_params, rhs
    from obs_mujoco.plants.rk4 import rk4_stepper
    p = plant_params(INERTIA.J_true(), ENV)
    x = np.concatenate([q0, W0])
    M = np.array([3.0, -2.0, 1.0])
    ref = x.copy()
    for i in range(10):
        f = lambda t, y: rhs(t, y, M, p)
        t = 0.1 * i
        k1 = f(t, ref); k2 = f(t + 0.05, ref + 0.05 * k1); k3 = f(t + 0.05, ref + 0.05 * k2)
        k4 = f(t + 0.1, ref + 0.1 * k3)
        ref = ref + 0.1 / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        ref[:4] /= np.linalg.norm(ref[:4])
    np.testing.assert_allclose(rk4_stepper(rhs, 0, 4)(0.0, x, M, p, 0.1, 10), ref, atol=1e-15)


# ------------------------------------------------------------------------------ full 3 T
@pytest.mark.slow
def test_full_horizon_checks_10_to_19():
    base, dob = run("ch08.s1"), run("ch08.s2")
    err = attitude_error_deg(base)
    t = base.t
    assert err[np.searchsorted(t, 0.5 * PERIOD)] < 20 and err[np.searchsorted(t, PERIOD)] < 5
    assert np.max(err[window(base, 1, 3)]) < 15 and base["state/q4"][window(base, 1, 3)].min() > 0.99
    kss = base["signals/kss"][window(base, 1, 3)]
    assert 5.5e-4 <= kss.min() and kss.max() <= 6.0e-4                       # check 12
    c = comparison(base, dob, 1.0, 3.0)
    assert c["q_gap"] < 5e-3                                                   # check 14
    assert c["effort_ratio"] >= 30 and c["reach_ratio"] >= 1e3                 # checks 15, 16
    assert np.max(np.abs(dob.stack("u", ["M1", "M2", "M3"])[window(dob, 0.51, 3)])) < 1
    assert c["chatter_ratio"] >= 100                                           # check 17
    assert np.max(np.abs(dob["signals/s"][window(dob, 0.55, 3)])) < 5e-6      # check 18
    assert c["estimation_error"] < 5e-7 and c["T_star_max"] > 5e-6             # check 19


@pytest.mark.slow
def test_22_ideal_case_converges():
    for name, ctrl in (("ch08.v2", "baseline"), ("ch08.v2", "dob")):
        r = run_scenario(Scenario.make(name, ctrl))
        assert attitude_error_deg(r)[-1] < 0.5


@pytest.mark.slow
@pytest.mark.parametrize("variant", ["ch08.v3", "ch08.v4"])
def test_23_conclusions_are_robust(variant):
    base = run_scenario(Scenario.make(variant, "baseline"))
    dob = run_scenario(Scenario.make(variant, "dob"))
    c = comparison(base, dob, 1.0, 3.0)
    assert c["q_gap"] < 5e-3 and c["effort_ratio"] >= 30 and c["reach_ratio"] >= 1e3
    assert c["chatter_ratio"] >= 100 and c["estimation_error"] < 5e-7


# ------------------------------------------------------------------- MuJoCo cross-check of the free body
def mujoco_free_body(q: np.ndarray, w: np.ndarray, duration: float,
                     torque_body: np.ndarray | None = None) -> np.ndarray:
    """Final (q1, q2, q3, q4) of the spacecraft MJCF stepped by MuJoCo (RK4, 0.01 s), torque in
    body axes applied through xfrc_applied in world axes, refreshed every step."""
    import mujoco
    from obs_mujoco.plants import load_model
    from obs_mujoco.chapters.ch08_spacecraft_attitude.scenarios import MJCF
    m = load_model(MJCF)
    d = mujoco.MjData(m)
    d.qpos[3:7] = [q[3], q[0], q[1], q[2]]
    d.qvel[3:6] = w                       # free-joint angular velocity is in body axes
    body = m.body("spacecraft").id
    for _ in range(int(round(duration / m.opt.timestep))):
        if torque_body is not None:
            qq = d.qpos[3:7]
            A = attitude_matrix(np.array(qq[1:]), qq[0])
            d.xfrc_applied[body, 3:6] = A.T @ torque_body
        mujoco.mj_step(m, d)
    out = np.array([d.qpos[4], d.qpos[5], d.qpos[6], d.qpos[3]])
    return out * np.sign(out[3])


def test_mujoco_free_body_matches_the_ode_plant_when_torque_free():
    from dataclasses import replace
    from obs_mujoco.chapters.ch08_spacecraft_attitude.model import plant_params, rhs
    from obs_mujoco.plants.rk4 import rk4_stepper
    quiet = replace(ENV, rho=0.0, A_sol=0.0, m_res=(0.0, 0.0, 0.0), gravity_gradient=False)
    w0 = 20 * W0
    x = rk4_stepper(rhs, 0, 4)(0.0, np.concatenate([q0, w0]), np.zeros(3),
                               plant_params(INERTIA.J_true(), quiet), 0.01, 60000)
    ode = x[:4] * np.sign(x[3])
    mj = mujoco_free_body(q0, w0, 600.0)
    assert np.max(np.abs(mj - ode)) < 1e-12
    assert np.max(np.abs(ode - q0)) > 0.1          # it did tumble


@pytest.mark.slow
def test_mujoco_free_body_with_a_constant_body_torque():
    """Euler's equations and the kinematics (8.8) by RK4 against MuJoCo: the torque is held in
    world axes over each 0.01 s step there, an O(h |omega|) difference (tolerance 1e-5)."""
    J, Jinv = INERTIA.J_true(), np.linalg.inv(INERTIA.J_true())
    T = np.array([3e-6, -2e-6, 1e-6])

    def f(x):
        q, q4, w = x[:3], x[3], x[4:]
        return np.concatenate([0.5 * (q4 * w + np.cross(q, w)), [-0.5 * q @ w],
                               Jinv @ (T - np.cross(w, J @ w))])
    x, h = np.concatenate([q0, W0]), 0.01
    for _ in range(60000):
        k1 = f(x); k2 = f(x + h / 2 * k1); k3 = f(x + h / 2 * k2); k4 = f(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        x[:4] /= np.linalg.norm(x[:4])
    mj = mujoco_free_body(q0, W0, 600.0, T)
    assert np.max(np.abs(mj - x[:4] * np.sign(x[3]))) < 1e-5


def test_ode_runs_are_recorded_with_the_spacecraft_turning(tmp_path):
    from obs_mujoco.outputs import run_to_dir
    from obs_mujoco.recording import rrd_contents
    run = run_to_dir(Scenario.make("ch08.s2", settings={"orbits": 0.005}), tmp_path)
    rows = rrd_contents(tmp_path / "run.rrd")
    assert rows["world/spacecraft"] == len(run.t) and rows["world/spacecraft/bus"] >= 1
