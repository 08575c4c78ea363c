"""Chapter 5 acceptance checks (obs_mujoco/chapters/ch05_mobile_robot/README.md#checks):
transformation (A1, A2), the book benchmark B1 (oracle and filter mode) and the f = 0 variant B0.

The testbed's controller is sampled at the RK4 step (a continuous controller integrated inside
the right-hand side would not be). At h = 1e-4 this leaves a sampled-data residual of sigma3 that grows with
the unstable zero dynamics: 6.4e-3 at 2.4 s but 1.26e-2 at 2.5 s; it halves with h (5.3e-3 at
h = 5e-5). B1-d is therefore checked on [1.4, 2.4] s at 1e-4 and on the full window [1.4, 2.5] s at
5e-5 (slow)."""
from functools import lru_cache

import numpy as np
import pytest

from obs_mujoco import Run, Scenario, run_scenario
from shared import shared_run
from obs_mujoco.chapters.ch05_mobile_robot.model import printed_chained
from obs_mujoco.unicycle import to_chained
from obs_mujoco.chapters.ch05_mobile_robot.claims import at, zero_dynamics_gain


def window_max(run, name: str, t0: float, t1: float) -> float:  # noqa: ANN001
    """max |signals/name| on [t0, t1] (computed here, apart from the ledger's own)."""
    inside = (run.t >= t0) & (run.t <= t1)
    return float(np.max(np.abs(run[f"signals/{name}"][inside])))


def _run(name: str, items: tuple) -> Run:
    return shared_run(Scenario.make(name, settings=dict(items)))


def run(name: str, **s) -> Run:
    return _run(name, tuple(sorted(s.items())))


def unicycle_test(transform, v_lat: float = 0.0) -> float:
    """Worst mismatch of finite-difference chained derivatives along random unicycle motion."""
    rng = np.random.default_rng(0)
    worst, h = 0.0, 1e-6
    for _ in range(50):
        x, y, th = rng.uniform(-2, 2, 3)
        w1, w2 = rng.uniform(-1, 1, 2)
        move = lambda s: (x + s * (w1 * np.cos(th) - v_lat * np.sin(th)),
                          y + s * (w1 * np.sin(th) + v_lat * np.cos(th)), th + s * w2)
        c0 = transform(*move(0.0), w1, w2)
        dc = (transform(*move(h), w1, w2)[:3] - transform(*move(-h), w1, w2)[:3]) / (2 * h)
        expected = np.array([c0[3], c0[4], c0[1] * c0[3] - v_lat])
        worst = max(worst, float(np.max(np.abs(dc - expected))))
    return worst


def test_A1_corrected_transformation_and_lateral_drift():
    assert unicycle_test(to_chained) < 1e-6
    assert unicycle_test(to_chained, v_lat=0.3) < 1e-6   # a lateral drift enters x3' only


def test_A2_printed_transformation_fails_for_heading_from_x():
    assert unicycle_test(printed_chained) > 0.1


def test_B1_a_initial_values():
    r = run("ch05.b1", duration=0.01)
    assert at(r, "sigma1", 0) == pytest.approx(-1.0) and at(r, "s", 0) == pytest.approx(1.5)
    assert at(r, "sigma2", 0) == pytest.approx(-2.0, abs=0.1)
    assert -10 < at(r, "sigma3", 0) < -2.5


def test_B1_b_to_e_book_benchmark():
    r = run("ch05.b1")
    t, S = r.t, r.arrays["signals"]
    k = int(np.argmax(S["x1e"]))
    assert S["x1e"][k] > 1.0 and t[k] < 0.2                                          # b
    assert window_max(r, "x1e", 1.2, 3.8) < 1e-3
    k = int(np.argmin(r["y/u1"]))
    assert -2 < r["y/u1"][k] < -1 and 0.3 < t[k] < 0.5
    late = t >= 1.2
    assert np.max(np.abs(r["y/u1"][late] - S["u1d"][late])) < 1e-3
    assert window_max(r, "s", 0.3, 2.5) < 1e-2                                        # c
    assert window_max(r, "sigma3", 1.4, 2.4) < 1e-2                                   # d
    assert window_max(r, "sigma2", 1.8, 2.5) < 1e-2
    assert window_max(r, "sigma1", 1.7, 2.5) < 1e-3
    inside = (t >= 1.7) & (t <= 2.5)                                                  # e
    assert np.max(np.abs(S["x2e"][inside] + S["x3e"][inside])) < 1e-3
    assert np.min(S["x3e"][(t >= 1.5) & (t <= 2.5)]) > 0.9
    assert at(r, "x3e", 3.0) > 10
    assert r.diverged_at is not None and r.diverged_at < 4.0
    assert all(np.all(np.isfinite(a)) for g in r.arrays.values() for a in g.values())
    assert "bound 1e+06" in r.meta["divergence"]


def test_B1_e_zero_dynamics_change_sign_at_2_07_s():
    t = np.linspace(0, 4, 40001)
    c = zero_dynamics_gain(t)
    assert t[np.argmax(c < 0)] == pytest.approx(2.07, abs=0.01)
    assert np.trapezoid(c[t >= 2], t[t >= 2]) == pytest.approx(-12, abs=1.5)


@pytest.mark.slow
def test_B1_d_f_at_half_the_step():
    fine, coarse = run("ch05.b1", h=5e-5, duration=2.6), run("ch05.b1", duration=2.6)
    assert window_max(fine, "sigma3", 1.4, 2.5) < 1e-2                                # d
    assert abs(at(fine, "x3e", 2.0) - at(coarse, "x3e", 2.0)) < 1e-3                 # f


def test_B1_g_plotted_signals_inside_the_book_axes():
    r = run("ch05.b1")
    early = r.t <= 2.0
    axes = {"x1e": (-1, 2), "sigma1": (-1, 2), "sigma2": (-5, 10), "sigma3": (-100, 200)}
    for name, (lo, hi) in axes.items():
        x = r[f"signals/{name}"][early]
        assert lo <= x.min() and x.max() <= hi, name
    assert -4 <= r["y/u1"][early].min() and r["y/u1"][early].max() <= 2
    assert -2 <= r["y/u2"][early].min() and r["y/u2"][early].max() <= 2
    s = r["signals/s"][(r.t > 0.1) & early]
    assert -2 <= s.min() and s.max() <= 1


def test_B1F_filter_mode():
    r = run("ch05.b1", mode="filter", obs="sat")
    inside = (r.t >= 0.5) & (r.t <= 2.5)
    assert np.max(np.abs(r["signals/d_F"] - r["signals/truth.d"])[inside]) < 0.15    # a
    assert window_max(r, "sigma1", 1.5, 2.5) < 0.05                                   # b
    assert at(r, "x3e", 3.0) > 10


def test_B0_f_zero_is_bounded_but_not_zero():
    r = run("ch05.b0")
    assert r.diverged_at is None                                                       # a
    assert window_max(r, "x1e", 1.2, 4.0) < 1e-3
    assert window_max(r, "sigma3", 1.5, 4.0) < 1e-2
    assert window_max(r, "sigma1", 2.5, 4.0) < 1e-3
    assert abs(at(r, "x2e", 4.0) + at(r, "x3e", 4.0)) < 1e-3                          # b
    assert 0 < at(r, "x3e", 4.0) < 1
    assert window_max(r, "s", 0.2, 4.0) < 0.06                                        # c
    assert window_max(r, "s", 0.2, 4.0) > 1e-3


@pytest.mark.slow
def test_exact_form_runs_and_keeps_the_defect():
    r = run("ch05.b1", form="exact", duration=3.2)
    assert window_max(r, "x1e", 1.2, 3.2) < 1e-3 and at(r, "x3e", 3.0) > 10


# ------------------------------------------------------------------------------ MuJoCo robot
import mujoco  # noqa: E402

from obs_mujoco.chapters.ch05_mobile_robot.robot_model import SCENE, ReducedDiffDrive, selection, yaw  # noqa: E402
from obs_mujoco.plants import load_model  # noqa: E402
from obs_mujoco.recording import rrd_contents, rrd_stores  # noqa: E402


def robot(name="ch05.m1", controller=None, **s) -> Run:
    return _robot(name, controller, tuple(sorted(s.items())))


@lru_cache(maxsize=None)
def _robot(name, controller, items) -> Run:
    return run_scenario(Scenario.make(name, controller, dict(items)), raise_on_divergence=False)


def test_M1_a_reduced_dynamics():
    red = ReducedDiffDrive()
    m, r, b = 4.6, 0.05, 0.24
    Iz = 0.043333 + 4.0 * 0.02 ** 2 + 2 * (2.03125e-4 + 0.3 * 0.12 ** 2)
    a, c, Iw = m * r * r / 4, Iz * r * r / b ** 2, 3.75e-4
    np.testing.assert_allclose(red.M_red, [[a + c + Iw, a - c], [a - c, a + c + Iw]], atol=1e-9)
    # MuJoCo's own inertia projected with its S (world-frame linear velocity: R(theta) rows)
    model = load_model(SCENE)
    data = mujoco.MjData(model)
    th = 0.7
    data.qpos[:7] = [0.3, -0.2, 0.0499, np.cos(th / 2), 0, 0, np.sin(th / 2)]
    mujoco.mj_forward(model, data)
    M = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, M)
    S = np.zeros((model.nv, 2))
    S[0] = np.cos(th) * r / 2 * np.array([1, 1])
    S[1] = np.sin(th) * r / 2 * np.array([1, 1])
    S[5] = [r / b, -r / b]
    S[6, 0] = S[7, 1] = 1.0
    np.testing.assert_allclose(S.T @ M @ S, red.M_red, atol=1e-9)
    eta = np.array([3.0, 1.0])
    v, w = r * eta.sum() / 2, r * (eta[0] - eta[1]) / b
    J = selection()[[0, 5]]
    np.testing.assert_allclose(red.h_red(eta), J.T @ np.array([-0.08 * w ** 2, 0.08 * v * w]),
                               atol=1e-9)


def test_M1_b_tracking_on_the_robot():
    r = robot()
    late, mid = r.t >= 2.0, r.t >= 1.5
    assert np.max(np.abs(r["signals/x1e"][mid])) < 1e-3
    assert np.max(np.abs(r["signals/x2e"][late])) < 0.15
    assert np.max(np.abs(r["signals/x3e"][late])) < 0.15


def test_M1_c_robot_matches_the_ideal_plant():
    mj, ideal = robot(), robot("ch05.ideal")
    for k in ("x1e", "x2e", "x3e"):
        assert np.max(np.abs(mj[f"signals/{k}"] - ideal[f"signals/{k}"])) < 0.05, k


def test_M1_d_no_wheel_spin():
    r = robot()
    th = np.array([yaw(q) for q in r.stack("state", ["root_qw", "root_qx", "root_qy", "root_qz"])])
    vx, vy = r["state/root_vx"], r["state/root_vy"]
    late = r.t > 0.05
    v_true = vx * np.cos(th) + vy * np.sin(th)
    v_lat = -vx * np.sin(th) + vy * np.cos(th)
    assert np.max(np.abs(v_true - r["signals/v_odo"])[late]) < 0.01
    assert np.max(np.abs(v_lat + r["signals/truth.d"])[late]) < 0.02
    assert np.max(np.abs(r.stack("u", ["tau_R", "tau_L"]))) < 1.0


def test_M1_e_the_start_up_gate_matters():
    r = robot(gate=False, duration=0.3)
    assert np.max(np.abs(r.stack("u", ["tau_R", "tau_L"])[r.t <= 0.2])) > 1.0


def test_M2_push_recovers():
    base, pushed = robot(), robot("ch05.m2")
    after = base.t >= 8.0
    assert np.max(np.abs(pushed["w/push_x"])) == 2.0
    for k in ("x2e", "x3e"):
        assert np.max(np.abs(pushed[f"signals/{k}"] - base[f"signals/{k}"])[after]) < 0.03
        assert np.max(np.abs(pushed[f"signals/{k}"] - base[f"signals/{k}"])) > 0.005


def test_baseline_tracker_converges_without_drift():
    r = robot(controller="kanayama", drift_scale=0.0)
    late = r.t >= 5.0
    for k in ("e_x", "e_y", "e_th"):
        assert np.max(np.abs(r[f"signals/{k}"][late])) < 0.02, k


def test_robot_recording_has_the_scene_reference_and_trail(tmp_path):
    from typer.testing import CliRunner
    from obs_mujoco.cli import app
    res = CliRunner().invoke(app, ["run", "ch05.m1", "--duration", "0.5", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    rows = rrd_contents(tmp_path / "run.rrd")
    for body in ("chassis", "wheel_R", "wheel_L", "deck"):
        assert rows[f"world/{body}"] == 501
    static = rrd_stores(tmp_path / "run.rrd")["static"]
    assert {"world/paths/reference", "world/paths/trail"} <= static
