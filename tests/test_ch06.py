"""Chapter 6 acceptance checks 1-17 (obs_mujoco/chapters/ch06_flexible_arm/README.md#checks;
lumped-link reconstruction)."""

import mujoco
import numpy as np

from obs_mujoco.plants.composition import field_mismatches
import pytest

from obs_mujoco import Run, Scenario
from shared import shared_run
from obs_mujoco.chapters.ch06_flexible_arm.model import (COMMITTED, ArmParams, closed_form_N1,
                                                 mjcf_file, mjcf_text)
from obs_mujoco.nominal import NominalModel, cross_check
from obs_mujoco.plants import ASSETS, load_model
from obs_mujoco.recording import rrd_contents
from obs_mujoco.chapters.ch06_flexible_arm.scenarios import figures_of_merit, tip_deflections

P2, P2H, P1 = ArmParams(), ArmParams(payload=0.3), ArmParams(N=1)


def _run(name: str, controller, items: tuple) -> Run:
    return shared_run(Scenario.make(name, controller, dict(items)))


def run(name: str, controller=None, **s) -> Run:
    return _run(name, controller, tuple(sorted(s.items())))


def errors(r: Run) -> np.ndarray:
    return np.column_stack([r["y/theta1"] - r["r/theta1d"], r["y/theta2"] - r["r/theta2d"]])


def tracking_time(r: Run, i: int) -> float:
    """First time after which |e_i| <= 0.01 rad for good."""
    out = np.nonzero(np.abs(errors(r)[:, i]) > 0.01)[0]
    return float(r.t[out[-1] + 1]) if len(out) else 0.0


def late_error(r: Run, t0: float = 2.0) -> np.ndarray:
    return np.max(np.abs(errors(r)[r.t >= t0]), axis=0)


# ------------------------------------------------------------------------------------ model
def test_generator_reproduces_the_committed_models():
    for (N, Mp), name in COMMITTED.items():
        assert not field_mismatches(mujoco.MjModel.from_xml_path(str(ASSETS / name)),
                                    mujoco.MjModel.from_xml_string(mjcf_text(ArmParams(N=N, payload=Mp))))
    assert mjcf_file(ArmParams(payload=0.2)).read_text() == mjcf_text(ArmParams(payload=0.2))


@pytest.mark.parametrize("p", [P2, P2H, P1])
def test_1_mujoco_and_pinocchio_agree(p):
    path = mjcf_file(p)
    res = cross_check(load_model(path), NominalModel.from_mjcf(path), samples=20, seed=1)
    assert res.max_M < 1e-10 and res.max_bias < 1e-10


def test_2_schur_complement_and_closed_form():
    nom = NominalModel.from_mjcf(mjcf_file(P2))
    rng = np.random.default_rng(2)
    r, f = P2.rigid, P2.flexible
    for _ in range(20):
        M = nom.M(rng.uniform(-1, 1, P2.n))
        H = np.linalg.inv(M)
        Br = np.linalg.inv(H[np.ix_(r, r)] - H[np.ix_(r, f)] @ np.linalg.solve(
            H[np.ix_(f, f)], H[np.ix_(f, r)]))
        np.testing.assert_allclose(Br, M[np.ix_(r, r)], atol=1e-10)
    nom1 = NominalModel.from_mjcf(mjcf_file(P1))
    for _ in range(20):
        q, v = rng.uniform(-1, 1, 4), rng.uniform(-2, 2, 4)
        M, h = closed_form_N1(P1, q, v)
        assert np.max(np.abs(M - nom1.M(q))) < 1e-6 and np.max(np.abs(h - nom1.bias(q, v))) < 1e-10


@pytest.mark.parametrize("p,freqs,eps", [
    (P2, [23.07, 110.27, 395.2, 921.6], 1.8793e-3), (P2H, [20.40, 109.18, 391.1, 921.4], 2.4019e-3),
    (P1, [23.52, 109.84], 1.8075e-3), (ArmParams(N=1, payload=0.3), [20.84, 108.91], 2.3016e-3)])
def test_3_natural_frequencies_and_eps(p, freqs, eps):
    nom = NominalModel.from_mjcf(mjcf_file(p))
    H = np.linalg.inv(nom.M(np.zeros(p.n)))
    lam = np.sort(np.linalg.eigvals(H[np.ix_(p.flexible, p.flexible)] @ np.diag(p.K_f)).real)
    np.testing.assert_allclose(np.sqrt(lam), freqs, rtol=5e-3)
    ctrl = Scenario.make("ch06.s3", settings={"N": p.N, "payload": p.payload}).build().controller
    assert ctrl.eps == pytest.approx(eps, rel=5e-3)


def test_stiffness_lumping_and_rigid_block():
    np.testing.assert_allclose(P2.springs(22.0), [25.142857, 44.0], rtol=1e-6)
    np.testing.assert_allclose(P2.springs(2.5), [2.857143, 5.0], rtol=1e-6)
    M = NominalModel.from_mjcf(mjcf_file(P2)).M(np.zeros(6))
    np.testing.assert_allclose(M[np.ix_(P2.rigid, P2.rigid)],
                               [[0.200982, 0.013519], [0.013519, 0.013018]], atol=2e-6)


# ---------------------------------------------------------------------------- closed loop
def check_4_to_9(r: Run, p: ArmParams, scale: float = 1.0, link2_time: float = 0.8) -> None:
    tau_s0 = r["signals/tau_s"][0]
    assert tau_s0[0] > 0.3 and tau_s0[1] > 0.03                                     # 4
    t1, t2 = tracking_time(r, 0), tracking_time(r, 1)
    assert t1 < 0.4 and t2 < link2_time and t1 < t2                                 # 5
    late = late_error(r)
    assert np.all((2.5e-3 <= late) & (late <= 3.5e-3))                              # 6
    d_err = np.max(np.abs(r["signals/d_hat"] - r["signals/truth.d"])[r.t >= 2])
    assert 0.0095 <= d_err <= 0.0105                                                # 7
    psi = np.abs(tip_deflections(r, p)[0])
    peak = psi.max(axis=0)
    assert peak[0] < 0.02 * scale and peak[1] < 0.05 * scale                        # 8
    assert np.all(r.t[np.argmax(psi, axis=0)] < 0.2)
    mid = (r.t >= 1) & (r.t <= 5)
    assert psi[mid, 0].max() < 2e-3 * scale and psi[mid, 1].max() < 5e-3 * scale


def check_9(r: Run) -> None:
    tau = np.abs(r.stack("u", ["tau1", "tau2"]))
    assert np.all(np.argmax(tau, axis=0) == 0)
    assert 20 <= tau[0, 0] <= 300 and 3 <= tau[0, 1] <= 50
    assert np.max(np.abs(r["signals/tau_f"][r.t > 0.1])) < 0.2
    assert np.max(np.abs(r["signals/z1"][r.t > 0.5])) < 2e-4


def test_4_to_9_book_ode():
    r = run("ch06.s1")
    check_4_to_9(r, P2)
    check_9(r)


def test_4_to_10_mujoco_matches_the_ode():
    ode, mj = run("ch06.s1"), run("ch06.s3")
    check_4_to_9(mj, P2)
    check_9(mj)
    # S3 samples at 1e-4 s, S1 at 2e-4 s: compare on S1's grid
    gap = max(np.max(np.abs(mj[f"state/{j}"][::2] - ode[f"state/{j}"]))
              for j in P2.joint_names())
    assert gap < 1e-3
    a, b = figures_of_merit(ode), figures_of_merit(mj)
    for key in a:
        assert b[key] == pytest.approx(a[key], rel=0.02), key
    assert tracking_time(mj, 1) == pytest.approx(tracking_time(ode, 1), rel=0.02)


@pytest.mark.slow
def test_11_heavier_payload():
    light, heavy = run("ch06.s1"), run("ch06.s2")
    check_4_to_9(heavy, P2H, scale=2.0, link2_time=0.9)
    a, b = figures_of_merit(light), figures_of_merit(heavy)
    for key in ("peak_|psi1|_rad", "peak_|psi2|_rad", "peak_|tau1|_Nm", "peak_|tau2|_Nm"):
        assert b[key] > a[key], key


@pytest.mark.slow
def test_12_one_spring_per_link():
    r = run("ch06.s4")
    check_4_to_9(r, P1)
    check_9(r)


@pytest.mark.slow
def test_13_fast_control_matters():
    on, off = run("ch06.s3", duration=6.0), run("ch06.a-fast-off")
    a, b = figures_of_merit(on), figures_of_merit(off)
    assert b["peak_|psi2|_rad"] >= 1.2 * a["peak_|psi2|_rad"]
    z = lambda r: np.max(np.abs(r["signals/z1"][r.t > 0.5]))
    assert z(off) >= 10 * z(on)


@pytest.mark.slow
def test_14_vibration_check():
    undershoot = lambda r: -tip_deflections(r, P2)[0][:, 1].min()
    on, off = run("ch06.v1"), run("ch06.v1", fast=False)
    assert undershoot(on) <= 0.75 * undershoot(off)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["ch06.a-eps-joint", "ch06.a-no-quasi-steady"])
def test_15_literal_eps_and_no_quasi_steady_shape_fail(name):
    assert np.max(late_error(run(name), 3.0)) > 0.05


@pytest.mark.slow
def test_15_eps_one_diverges_and_stops_cleanly():
    r = run("ch06.a-eps1")
    assert r.diverged_at is not None and 0 < r.diverged_at < 6.0


@pytest.mark.slow
def test_16_disturbance_channel():
    assert np.max(late_error(run("ch06.a-no-d"), 3.0)) < 2e-4
    assert np.max(late_error(run("ch06.a-torque-d"), 3.0)) < 0.01


@pytest.mark.slow
def test_17_control_step_2e_4_gives_the_same_metrics():
    a, b = figures_of_merit(run("ch06.s3")), figures_of_merit(run("ch06.s3", control_dt=2e-4))
    for key in a:
        assert b[key] == pytest.approx(a[key], rel=0.01), key


def test_baselines_run_through_the_same_loop():
    ct = run("ch06.s3", "rigid_ct", duration=2.0)
    pd = run("ch06.s3", "joint_pd", duration=2.0, kp=20.0, kd=2.0)
    assert ct.diverged_at is None and pd.diverged_at is None
    comp = run("ch06.s3", duration=6.0)
    assert figures_of_merit(ct)["late_|e|_rad"] > figures_of_merit(comp)["late_|e|_rad"]


def test_recording_shows_the_arm_bending(tmp_path):
    from typer.testing import CliRunner
    from obs_mujoco.cli import app
    res = CliRunner().invoke(app, ["run", "ch06.s3", "--duration", "0.05", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    rows = rrd_contents(tmp_path / "run.rrd")
    for body in ("hub1", "link1_seg1", "link1_seg2", "hub2", "link2_seg1", "link2_seg2", "payload"):
        assert rows[f"world/{body}"] == 501


