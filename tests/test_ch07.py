"""Chapter 7 acceptance checks 1-18 (obs_mujoco/chapters/ch07_manipulator/README.md#checks)."""

import mujoco
import numpy as np

from obs_mujoco.plants.composition import field_mismatches
import pytest

from obs_mujoco import Run, Scenario
from shared import shared_run
from obs_mujoco.chapters.ch07_manipulator.model import (COMMITTED, Arm3Formula, Arm3Params, mjcf_file, mjcf_text)
from obs_mujoco.nominal import NominalModel, cross_check
from obs_mujoco.plants import ASSETS, load_model
from obs_mujoco.recording import rrd_contents
from obs_mujoco.chapters.ch07_manipulator.claims import errors

Q0 = np.array([-0.1, -0.3, 0.2])
OFF = {"friction": False, "tau1": False, "dB": False, "dn": False}


def max_abs_after(run, x: np.ndarray, t0: float) -> float:  # noqa: ANN001
    """max |x| over t >= t0 (computed here, apart from the ledger's own)."""
    return float(np.max(np.abs(x[run.t >= t0])))


def gamma_at(run, t: float) -> float:  # noqa: ANN001
    """Γ̂ at the sample nearest t."""
    return float(run["signals/Gamma_hat"][int(np.argmin(np.abs(run.t - t)))])


def _run(name: str, items: tuple) -> Run:
    return shared_run(Scenario.make(name, settings=dict(items)))


def book(**s) -> Run:
    return _run("ch07.book", tuple(sorted(s.items())))


def mujoco_run(**s) -> Run:
    return _run("ch07.mujoco", tuple(sorted(s.items())))


# ------------------------------------------------------------------------------------ model
def test_committed_mjcf_files_are_what_the_generator_writes():
    for kr, name in COMMITTED.items():
        assert not field_mismatches(mujoco.MjModel.from_xml_path(str(ASSETS / name)),
                                    mujoco.MjModel.from_xml_string(mjcf_text(Arm3Params(kr=kr))))
    other = mjcf_file(30.0)
    assert other.read_text() == mjcf_text(Arm3Params(kr=30.0))
    assert load_model(other).dof_armature[0] == pytest.approx(900 * 0.01)


@pytest.mark.parametrize("kr", [1.0, 100.0])
def test_1_consistent_inertia_equals_mujoco_and_pinocchio(kr):
    path = mjcf_file(kr)
    mj, nom = load_model(path), NominalModel.from_mjcf(path)
    cons = Arm3Formula(Arm3Params(kr=kr), rotor_cross=False)
    cross = Arm3Formula(Arm3Params(kr=kr), rotor_cross=True)
    d, Mmj = mujoco.MjData(mj), np.zeros((3, 3))
    rng = np.random.default_rng(3)
    expected = kr * 0.01 * (np.ones((3, 3)) - np.eye(3))
    for _ in range(200):
        q = rng.uniform(-np.pi, np.pi, 3)
        d.qpos[:] = q
        mujoco.mj_forward(mj, d)
        mujoco.mj_fullM(mj, d, Mmj)
        assert np.max(np.abs(cons.M(q) - Mmj)) < 1e-9
        assert np.max(np.abs(cons.M(q) - nom.M(q))) < 1e-9
        np.testing.assert_allclose(cross.M(q) - cons.M(q), expected, atol=1e-12)


def test_2_bias_equals_mujoco_and_pinocchio_and_guards_gravity():
    path = mjcf_file(100.0)
    mj, nom = load_model(path), NominalModel.from_mjcf(path)
    cons = Arm3Formula(Arm3Params())
    d = mujoco.MjData(mj)
    rng = np.random.default_rng(4)
    for _ in range(200):
        q, v = rng.uniform(-np.pi, np.pi, 3), rng.uniform(-2, 2, 3)
        d.qpos[:], d.qvel[:] = q, v
        mujoco.mj_forward(mj, d)
        assert np.max(np.abs(cons.bias(q, v) - d.qfrc_bias)) < 1e-9
        assert np.max(np.abs(cons.bias(q, v) - nom.bias(q, v))) < 1e-9
    assert cross_check(mj, nom, 50).max_bias < 1e-9
    nom.model.gravity.linear = np.array([0.0, 0.0, -9.81])
    assert cross_check(mj, nom, 50).max_bias > 1.0


def skew_violation(f: Arm3Formula, n: int = 200) -> float:
    rng, worst, h = np.random.default_rng(5), 0.0, 1e-6
    for _ in range(n):
        q, v = rng.uniform(-np.pi, np.pi, 3), rng.uniform(-2, 2, 3)
        Bdot = (f.M(q + h * v) - f.M(q - h * v)) / (2 * h)
        N = Bdot - 2 * f.C(q, v)
        worst = max(worst, np.max(np.abs(N + N.T)))
    return worst


def test_3_consistent_coriolis_is_skew_and_printed_is_not():
    assert skew_violation(Arm3Formula(Arm3Params())) < 1e-6
    assert skew_violation(Arm3Formula(Arm3Params(), "printed")) > 10


def test_4_printed_inertia_on_a_grid():
    p = Arm3Params(kr=1.0)
    printed, cons = Arm3Formula(p, "printed"), Arm3Formula(p)
    grid = np.linspace(-np.pi, np.pi, 25)
    low, gap = np.inf, 0.0
    for a in grid:
        for b in grid:
            for c in grid:
                q = np.array([a, b, c])
                B = printed.M(q)
                assert np.array_equal(B, B.T)
                low = min(low, np.linalg.eigvalsh(B)[0])
                gap = max(gap, np.max(np.abs(B - cons.M(q))))
    assert low == pytest.approx(0.428, abs=1e-3)
    assert gap == pytest.approx(4.368, abs=1e-3)


def test_5_gravity_at_the_initial_pose():
    for model in ("consistent", "printed"):
        np.testing.assert_allclose(Arm3Formula(Arm3Params(), model).gravity(Q0),
                                   [421.86, 156.36, 30.77], atol=0.01)
    assert Arm3Formula(Arm3Params(), "printed_literal_I").gravity(Q0)[0] == \
        pytest.approx(513.89, abs=0.01)


# ---------------------------------------------------------------------------- ODE closed loop
def analytic_error(t: np.ndarray) -> np.ndarray:
    e0, r0 = np.array([-0.5, -0.3, 0.2]), np.array([-1.5, -1.6, 0.0])
    return e0 * np.exp(-3 * t)[:, None] + r0 * ((np.exp(-1.5 * t) - np.exp(-3 * t)) / 1.5)[:, None]


@pytest.mark.parametrize("preset", ["P1", "P2"])
def test_6_unperturbed_error_follows_the_analytic_curve(preset):
    run = book(preset=preset, duration=6.0, **OFF)
    e = errors(run)
    assert np.max(np.abs(e - analytic_error(run.t))) < 1e-3
    np.testing.assert_allclose(e[run.t == 1.0][0], [-0.198, -0.200, 0.010], atol=1e-3)
    assert gamma_at(run, 6.0) < 0.01


@pytest.mark.slow
@pytest.mark.parametrize("preset", ["P1", "P2"])
def test_6_unperturbed_error_at_fine_step(preset):
    run = book(preset=preset, duration=6.0, h=1e-4, **OFF)
    assert np.max(np.abs(errors(run) - analytic_error(run.t))) < 1e-4


def test_7_initial_sliding_variable_and_torques():
    for preset in ("P1", "P2"):
        run = book(preset=preset, duration=0.01)
        assert np.all(np.asarray(run["signals/s"][0]) == 0.0)
        np.testing.assert_allclose(run.stack("u", ["u1", "u2", "u3"])[0],
                                   [728.5, 737.2, 250.0], atol=0.5)
    kr1 = book(preset="P1", kr=1.0, duration=0.01)
    np.testing.assert_allclose(kr1.stack("u", ["u1", "u2", "u3"])[0], [657.3, 284.8, 64.9],
                               atol=0.5)
    p4 = book(preset="P4", duration=0.01)
    assert p4["signals/s"][0] == pytest.approx(-3.69, abs=1e-12)   # G r(0)
    p3 = book(preset="P3", duration=0.01)
    np.testing.assert_allclose(p3.stack("u", ["u1", "u2", "u3"])[0], [1869.7, 1076.6, 314.8],
                               atol=0.5)


def test_8_printed_law_slides_but_does_not_track():
    run = book(preset="P1")
    assert max_abs_after(run, run["signals/s"], 2.0 + 1e-9) < 2e-3
    assert np.all(np.diff(run["signals/Gamma_hat"]) >= 0)
    assert 0.1 <= gamma_at(run, 12.0) <= 0.5
    assert max_abs_after(run, errors(run)[:, 0], 4.0) > 0.05


def test_9_printed_law_direct_drive_drifts():
    run = book(preset="P1", kr=1.0)
    assert max_abs_after(run, run["signals/s"], 2.0 + 1e-9) < 0.3
    e = errors(run)
    assert max_abs_after(run, e[:, 0], 4.0) > 2 and max_abs_after(run, e[:, 2], 4.0) > 2
    assert 2 <= gamma_at(run, 1.0) <= 4


def test_10_perjoint_reconstruction_tracks():
    run = book(preset="P2")
    assert max_abs_after(run, errors(run), 4.0) < 5e-3
    assert max_abs_after(run, run["signals/s"], 2.0 + 1e-9) < 3e-3
    assert gamma_at(run, 12.0) < 0.5
    assert np.max(np.abs(run.stack("y", ["q1", "q2", "q3"]))) <= 0.52


@pytest.mark.slow
def test_10_perjoint_reconstruction_at_fine_step():
    run = book(preset="P2", h=1e-4)
    assert max_abs_after(run, errors(run), 10.0) < 1e-4


def check_11(run: Run) -> None:
    total = run["signals/s"].sum(axis=1)
    assert total.min() == pytest.approx(-3.69, abs=1e-12) and np.argmin(total) == 0
    assert max_abs_after(run, errors(run), 4.0) < 1e-3
    assert 1.5 <= gamma_at(run, 12.0) <= 2.2


def test_11_reaching_reconstruction():
    check_11(book(preset="P3"))


@pytest.mark.slow
def test_11_reaching_reconstruction_at_fine_step():
    check_11(book(preset="P3", h=1e-4))


@pytest.mark.parametrize("kr,tol", [(100.0, 0.01), (1.0, 0.02)])
def test_12_printed_and_consistent_plants_agree(kr, tol):
    cons, printed = book(preset="P1", kr=kr), book(preset="P1", kr=kr, model="printed")
    assert gamma_at(printed, 12) == pytest.approx(gamma_at(cons, 12), rel=tol)
    if kr == 100.0:
        a, b = max_abs_after(cons, errors(cons), 2.0), max_abs_after(printed, errors(printed), 2.0)
        assert abs(a - b) <= max(0.02 * a, 1e-4)


@pytest.mark.parametrize("preset", ["P1", "P2", "P3", "P4"])
def test_13_first_second_is_step_insensitive(preset):
    a = book(preset=preset, duration=1.0)
    b = book(preset=preset, duration=1.0, h=5e-4)
    assert gamma_at(b, 1.0) == pytest.approx(gamma_at(a, 1.0), rel=0.02)


def test_true_lumped_perturbation_is_recorded_and_small_with_gears():
    run = book(preset="P2")
    D = run["signals/truth.D"]
    assert D.shape == (len(run.t), 3)
    assert 0.05 < np.max(np.abs(D)) < 0.45    # README#g9: |D_i| < 0.45 rad/s^2 for kr = 100
    assert np.max(np.abs(book(preset="P2", duration=0.5, **OFF)["signals/truth.D"])) < 1e-9


# ------------------------------------------------------------------------ MuJoCo closed loop
def test_14_mujoco_perjoint_tracks_and_matches_the_ode_gain():
    run = mujoco_run(preset="P2")
    assert max_abs_after(run, errors(run), 4.0) < 5e-3
    assert gamma_at(run, 12.0) == pytest.approx(gamma_at(book(preset="P2"), 12.0), rel=0.05)


def test_15_mujoco_reproduces_the_direct_drive_drift():
    e = errors(mujoco_run(preset="P1", kr=1.0))
    run = mujoco_run(preset="P1", kr=1.0)
    assert max_abs_after(run, e[:, 0], 4.0) > 2 and max_abs_after(run, e[:, 2], 4.0) > 2


@pytest.mark.slow
def test_16_mujoco_reaching_at_10_khz_matches_the_fine_ode():
    run = mujoco_run(preset="P3", control_hz=10000.0, physics_dt=1e-4)
    assert gamma_at(run, 12.0) == pytest.approx(gamma_at(book(preset="P3", h=1e-4), 12.0),
                                                rel=0.01)


def test_17_faster_sampling_narrows_the_sliding_band():
    slow = mujoco_run(preset="P2", duration=4.0)
    fast = mujoco_run(preset="P2", duration=4.0, control_hz=10000.0, physics_dt=1e-4)
    band = lambda r: max_abs_after(r, r["signals/s"], 2.0 + 1e-9)
    assert band(fast) * 5 <= band(slow)


def hf_amplitude(run: Run) -> np.ndarray:
    """max over t > 2 s of |u - 21-sample moving average|, per joint."""
    u = run.stack("u", ["u1", "u2", "u3"])
    kernel = np.ones(21) / 21
    avg = np.column_stack([np.convolve(u[:, i], kernel, mode="same") for i in range(3)])
    inside = (run.t > 2.0) & (run.t < run.t[-1] - 0.011)
    return np.max(np.abs(u - avg)[inside], axis=0)


def test_18_boundary_layer_removes_the_chattering():
    assert np.all(hf_amplitude(mujoco_run(preset="P2", sgn_eps=1e-3)) < 10)
    assert np.all(hf_amplitude(mujoco_run(preset="P2")) > 50)


def test_mismatched_pinocchio_model_still_tracks():
    run = mujoco_run(preset="P2", mismatch=0.9)
    assert max_abs_after(run, errors(run), 4.0) < 3e-3
    assert gamma_at(run, 12.0) > gamma_at(mujoco_run(preset="P2"), 12.0)




def test_mujoco_recording_shows_the_arm_and_its_reference(tmp_path):
    from typer.testing import CliRunner
    from obs_mujoco.cli import app
    res = CliRunner().invoke(app, ["run", "ch07.mujoco", "--set", "preset=P3", "--duration", "0.5",
                                   "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    rows = rrd_contents(tmp_path / "run.rrd")
    for body in ("link1", "link2", "link3", "rotor2", "rotor3"):
        assert rows[f"world/{body}"] == 501 and rows[f"world/reference/{body}"] == 501
    assert rows["plots/signals/Gamma_hat"] == 501 and rows["plots/signals/s/s3"] == 501


@pytest.mark.parametrize("preset", ["P2", "P3"])
def test_cli_runs_the_mujoco_presets_to_the_end(tmp_path, preset):
    import json
    from typer.testing import CliRunner
    from obs_mujoco.cli import app
    res = CliRunner().invoke(app, ["run", "ch07.mujoco", "--set", f"preset={preset}", "--no-record",
                                   "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    meta = json.loads((tmp_path / "run.json").read_text())
    assert meta["diverged_at"] is None and meta["settings"]["preset"] == preset
    assert all(meta["metrics"][f"y/q{i}"]["final"] < 5e-3 for i in (1, 2, 3))


def test_compare_presets_against_the_baselines(tmp_path):
    from typer.testing import CliRunner
    from obs_mujoco.cli import app
    res = CliRunner().invoke(app, ["compare", "ch07.mujoco", "--controllers",
                                   "agsmc:preset=P1,agsmc:preset=P2,smc,computed_torque",
                                   "--duration", "1", "--no-record", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    for name in ("agsmc:preset=P1", "agsmc:preset=P2", "smc", "computed_torque"):
        assert name in res.output
    assert (tmp_path / "compare.png").stat().st_size > 10_000
    res = CliRunner().invoke(app, ["compare", "ch07.mujoco", "--controllers", "agsmc:preset=P9",
                                   "--out", str(tmp_path)])
    assert res.exit_code == 2 and "P1, P2, P3, P4" in res.output
