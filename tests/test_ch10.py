"""Chapter 10 (reconstructed) acceptance checks 1-9
(obs_mujoco/chapters/ch10_vehicle_lateral_uio/README.md#checks)."""
from dataclasses import replace

import numpy as np
import pytest

from obs_mujoco import Run, Scenario, SynthesisInfeasible
from shared import shared_run
from obs_mujoco.chapters.ch10_vehicle_lateral_uio.claims import (detection, settle_time,
                                                                 state_errors, window_mean)
from obs_mujoco.chapters.ch10_vehicle_lateral_uio.model import (CBAR, VehicleModel,
                                                                VehicleParams, Bbar, Ebar,
                                                                vertices, zero_dynamics)
from obs_mujoco.chapters.ch10_vehicle_lateral_uio.scenarios import T_FA, T_FA_END, T_FS
from obs_mujoco.synthesis import decoupling, design_lpv_uio

P = VehicleParams()


def run(**settings) -> Run:
    return shared_run(Scenario.make("ch10.book", settings=settings))


def design(v_min=15.0, v_max=25.0, alpha=0.5):
    p = replace(P, v_min=v_min, v_max=v_max)
    return p, design_lpv_uio(VehicleModel(p).vertex_matrices(), Ebar(p), CBAR, alpha)


def test_1_decoupling_matrices():
    E = Ebar(P)
    assert np.linalg.matrix_rank(E) == np.linalg.matrix_rank(CBAR @ E) == 2
    H, T = decoupling(E, CBAR)
    assert np.max(np.abs(T @ E)) < 1e-12 and np.max(np.abs(T @ Bbar(P))) < 1e-12
    np.testing.assert_allclose(H, [[0.1, 0], [0.072, 0], [1, 0], [0, 1]], atol=1e-12)


def test_2_lmi_gives_decay_rate_and_keeps_the_zero_dynamics():
    p, d = design()
    cert = d.certificate
    assert cert.status == "optimal" and cert.solver == "CLARABEL"
    assert cert.extra["tau"] == pytest.approx(0.53, abs=0.02)
    Pm = cert.extra["P"]
    for F, v in zip(d.F, vertices(p)):
        lmi = F.T @ Pm + Pm @ F + 2 * 0.5 * Pm
        assert np.max(np.linalg.eigvalsh((lmi + lmi.T) / 2)) < 0
        eig = np.linalg.eigvals(F)
        assert np.max(eig.real) <= -0.5
        for z in zero_dynamics(p, *v):
            assert np.min(np.abs(eig - z)) < 1e-6


def test_3_wide_speed_range_is_infeasible():
    with pytest.raises(SynthesisInfeasible, match="solver status infeasible") as e:
        design(10.0, 30.0, 0.0)
    assert e.value.status == "infeasible"
    with pytest.raises(SynthesisInfeasible):
        design(alpha=2.0)   # an impossible decay rate on the nominal box


def test_3_infeasible_scenario_setting_raises_with_status():
    with pytest.raises(SynthesisInfeasible, match="decay rate 2.0.*infeasible"):
        Scenario.make("ch10.book", settings={"alpha": 2.0}).build()


def test_4_state_estimates_converge():
    r = run()
    e = state_errors(r)[r.t > 2.0]
    assert np.sqrt(np.mean(e[:, 0] ** 2)) < 1e-3 and np.sqrt(np.mean(e[:, 1] ** 2)) < 1e-3
    assert np.max(np.abs(e)) < 5e-3


def test_5_fault_estimates_follow_the_steps():
    r = run()
    assert settle_time(r, "signals/uio.fa_lp", T_FA, 0.01, 0.01) < 0.5
    assert settle_time(r, "signals/uio.fs_lp", T_FS, 0.02, 0.02) < 0.5
    assert settle_time(r, "signals/uio.fa_lp", T_FA_END, 0.0, 0.01) < 0.5
    for path, windows in (("signals/uio.fa_lp", [(11, 20, 0.01), (21, 30, 0.01), (31, 40, 0.0)]),
                          ("signals/uio.fs_lp", [(11, 20, 0.0), (21, 30, 0.02), (31, 40, 0.02)])):
        for a, b, truth in windows:
            assert window_mean(r, path, a, b) == pytest.approx(truth, abs=0.02 * 0.02)


def test_6_faults_are_decoupled():
    r = run()
    fa = [window_mean(r, "signals/uio.fa_lp", a, b) for a, b in ((11, 20), (21, 30))]
    assert abs(fa[1] - fa[0]) < 2e-4
    assert abs(window_mean(r, "signals/uio.fs_lp", 11, 20)) < 2e-4
    clean = run(noise=False)
    t = clean.t
    keep = (t > 5) & ~np.any([(t >= s) & (t < s + 0.5) for s in (T_FA, T_FS, T_FA_END)], axis=0)
    assert np.max(np.abs(clean["signals/uio.fa_hat"] - clean["signals/truth.f_a"])[keep]) < 1e-4
    assert np.max(np.abs(clean["signals/uio.fs_hat"] - clean["signals/truth.f_s"])[keep]) < 2e-4


def test_7_detection_without_false_alarms():
    d = detection(run())
    assert d["false_a"] == 0 and d["false_s"] == 0
    assert d["delay_a"] < 0.1 and d["delay_s"] < 0.1


def test_8_raw_estimate_noise_is_the_scaled_sensor_noise():
    r = run()
    window = (r.t > 2) & (r.t < T_FA)
    assert 0.8 <= np.std(r["signals/uio.fs_hat"][window]) / 1e-3 <= 1.3
    assert 0.8 <= np.std(r["signals/uio.fa_hat"][window]) / (0.05 * P.m / P.Cf) <= 1.3


@pytest.mark.slow
def test_9_robustness_variant_degrades():
    nominal, robust = run(), run(stiffness_scale=0.9)
    rms = lambda x: np.sqrt(np.mean(x ** 2))
    assert rms(state_errors(robust)[robust.t > 2]) > 10 * rms(state_errors(nominal)[nominal.t > 2])


def test_noise_is_one_draw_per_sample_from_the_runs_sensor_noise_stream():
    """The sensor noise draws from the run's stream "sensors.noise" (the child of
    SeedSequence(seed) keyed by that name): one draw per sample, the rows of
    standard_normal((N+1, 2)) of that stream."""
    from obs_mujoco.loop import stream
    clean, noisy = run(noise=False, duration=0.01), run(duration=0.01)
    child = stream(np.random.SeedSequence(0), "sensors.noise")
    ref = np.random.default_rng(child).standard_normal((11, 2)) * [0.05, 0.001]
    np.testing.assert_allclose(noisy["y/a_y"] - clean["y/a_y"], ref[:, 0], atol=1e-15)
    np.testing.assert_allclose(noisy["y/r"] - clean["y/r"], ref[:, 1], atol=1e-15)




def test_speed_profile_must_stay_in_the_polytope():
    from obs_mujoco.errors import ScenarioError
    with pytest.raises(ScenarioError, match=r"speed profile \[14, 26\] m/s .* polytope \[15, 25\]"):
        Scenario.make("ch10.book", settings={"v_amp": 6.0}).build()
    slow = run(v_mean=17.0, v_amp=1.5, duration=12.0)
    assert np.max(np.abs(slow["signals/truth.v_x"] - 17.0)) <= 1.5
    assert np.sqrt(np.mean(state_errors(slow)[slow.t > 2] ** 2)) < 1e-3
