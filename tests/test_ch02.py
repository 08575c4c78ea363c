"""Chapter 2 acceptance checks 1-15 (obs_mujoco/chapters/ch02_wind_turbine/README.md#checks). The
designs come from the synthesis cache (seeded from assets/synthesis/ and verified on load); the
slow tests solve them again from an empty cache."""
from functools import lru_cache

import numpy as np
import pytest

from obs_mujoco import Scenario, run_scenario
from obs_mujoco.chapters.ch02_wind_turbine import claims, design
from obs_mujoco.chapters.ch02_wind_turbine.claims import (STEP_DOWN, STEP_UP, estimate_time,
                                                          integral_dip, overspeed,
                                                          settling_after)
from obs_mujoco.chapters.ch02_wind_turbine.model import (RPM, TAU_WIND, Turbine, cp_table,
                                                         ts_model)
from obs_mujoco.errors import SynthesisInfeasible
from obs_mujoco.synthesis.ts_lmi import Region, observer_design

T = Turbine()
TS_TABLE = {14: (8.61, -0.1022, -0.6927, 0.02289), 18: (14.80, -0.2383, -1.1764, 0.02738),
            25: (23.00, -0.5275, -1.8856, 0.03437)}


@lru_cache(maxsize=None)
def s1(controller: str, design_: str = "nominal", **settings) -> object:  # noqa: ANN003
    extra = {"design": design_} if controller != "gs_pi" else {}
    return run_scenario(Scenario.make("ch02.s1", controller, {**extra, **settings}))


def test_1_2_3_the_turbine_and_its_ts_model():
    tsr, pitch, cp = cp_table()
    assert cp.shape == (26, 36) and cp.max() == pytest.approx(0.465861)
    assert T.Cp(7.0, 0.0) == pytest.approx(0.462253, abs=1e-5)
    assert np.degrees(T.beta0(18)) == pytest.approx(14.80, abs=0.05)
    assert np.degrees(T.beta0(25)) == pytest.approx(23.00, abs=0.05)
    m = ts_model()
    for v, (b0, a, b, bd) in TS_TABLE.items():
        i = list(m.v0).index(v)
        assert np.degrees(m.beta0[i]) == pytest.approx(b0, abs=0.01)
        for got, want in ((m.a[i], a), (m.b[i], b), (m.bd[i], bd)):
            assert got == pytest.approx(want, rel=0.03)
    residual = max(abs(m.weights(v) @ (m.b * (T.beta0(v) - m.beta0) + m.bd * (v - m.v0)))
                   for v in np.linspace(14, 25, 111))
    assert residual < 1e-3
    x = np.array([T.w_rated, T.beta0(18.0), T.w_rated])      # wind 18 -> 18.5, pitch fixed
    nonlinear = T.rhs(0, x, [x[1]], [18.5])[0]
    i = list(m.v0).index(18)
    assert nonlinear == pytest.approx(m.bd[i] * 0.5, rel=0.1)


@pytest.mark.parametrize("loop", ["ts_v", "ts_i"])
def test_4_pdc_designs(loop):
    gam = {}
    for d in design.DESIGNS:
        res = design.control(loop, d)
        assert res["status"] == "optimal"
        region = Region(0.0, design.RADIUS[d], 0.7)
        assert region.contains(res["poles"]) and region.contains(res["first_poles"])
        gam[d] = res["gamma"]
    r = design.RADIUS
    if loop == "ts_v":
        prod = [gam[d] * r[d] for d in design.DESIGNS]
        assert max(prod) / min(prod) - 1 < 0.05
    else:
        assert gam["slow"] > gam["nominal"] > gam["fast"]


def test_5_6_observer_designs():
    for d in design.DESIGNS:
        assert not design.book_eps(d)["feasible"]
        assert 0.03 < design.eps_max(d) < 0.3
        obs = design.observer(d)
        assert obs["feasible"] and Region(design.ALPHA_OBS[d], design.RADIUS[d],
                                          0.7).contains(obs["poles"])
    nominal = design.observer("nominal")["poles"]
    assert nominal.real.max() <= -0.70 + 1e-6 and np.abs(nominal).max() <= 1 + 1e-6


@pytest.mark.slow
def test_7_observer_gains_do_not_depend_on_the_scale_of_q():
    A, C = ts_model().ts_obs(TAU_WIND), design.C_OBS
    region, eps = Region(0.7, 1.0, 0.7), 0.9 * design.eps_max("nominal")
    a = observer_design(A, C, region, eps, 1e-4 * np.eye(2))
    b = observer_design(A, C, region, eps, np.eye(2))
    rel = max(np.max(np.abs(x - y)) / np.max(np.abs(y)) for x, y in zip(a.gains, b.gains))
    assert rel < 1e-4
    with pytest.raises(SynthesisInfeasible):
        observer_design(A, C, region, 42.0, 1e-4 * np.eye(2))


def test_8_9_tsv_obs_after_the_steps():
    run = s1("ts_v_obs")
    for t0, t1, v in ((STEP_UP, STEP_DOWN, 18.0), (STEP_DOWN, 140.0, 15.0)):
        assert settling_after(run, t0, t1) < 15
        end = np.searchsorted(run.t, t1) - 1
        assert np.degrees(run["state/beta"][end]) == pytest.approx(np.degrees(T.beta0(v)),
                                                                   abs=0.05)
    err = np.abs(run["signals/obs.v_hat"] - run["w/v"])
    window = (run.t >= STEP_UP + 5) & (run.t <= STEP_UP + 12)
    assert estimate_time(run) <= 12 and err[(run.t > STEP_UP + 12) & (run.t < STEP_DOWN)].max() < 0.1
    assert err[window].max() < 0.5


def test_10_12_overspeed_and_pitch_components():
    tsv, tsi, pi = s1("ts_v_obs"), s1("ts_i"), s1("gs_pi")
    peaks = {k: overspeed(r) for k, r in (("tsv", tsv), ("tsi", tsi), ("pi", pi))}
    assert peaks["tsv"] <= 1.02 * peaks["tsi"] and max(peaks["tsv"], peaks["tsi"]) < peaks["pi"]
    assert all(0.6 <= p <= 1.2 for p in peaks.values()), peaks
    assert integral_dip(tsi) >= 0.1
    ff = tsv["signals/beta_FF"][(tsv.t >= 20) & (tsv.t <= 40)]
    assert np.all(np.diff(ff) >= -1e-12)
    assert np.abs(tsv["signals/beta_FB"]).max() < np.abs(tsi["signals/beta_P"]).max()


def test_remark3_iss_input_decays_and_the_integrator_holds_the_pitch():
    tsv, tsi = s1("ts_v_obs"), s1("ts_i")
    ts = ts_model()
    # δ is the feedforward's mismatch: β_FF (the controller's own signal) minus Σ h_i(v) β_0,i
    truth = tsv["signals/beta_FF"] - np.array([ts.weights(v) @ ts.beta0 for v in tsv["w/v"]])
    delta = claims.iss_input(tsv)
    assert np.abs(delta - truth).max() < 1e-12
    assert np.degrees(np.abs(delta)).max() > 4.0
    assert claims.check_offset({"tsv": tsv, "tsi": tsi}).holds
    end = (tsi.t > STEP_DOWN - claims.LEVEL_END) & (tsi.t < STEP_DOWN)
    x_I = tsi["signals/x_I"][end].mean()
    assert x_I > 0.8 and abs(np.degrees(tsi["signals/beta_int"][end]).mean() - 14.80) < 0.05


def test_eps_42_follows_from_no_norm_of_x_max_and_e_max():
    r = claims.norm_ratios()
    assert r[("2", "2")] == pytest.approx(np.hypot(1.5, 35.0) / np.hypot(0.5, 0.5))
    assert r[("1", "∞")] == pytest.approx(36.5 / 0.5)
    assert not claims.check_eps_derivation({}).holds
    assert min(abs(v / 42 - 1) for v in r.values()) > claims.TOLERANCE


def test_14_the_printed_wind_model_biases_the_estimate():
    run = s1("ts_v_obs", wind_model="literal")
    late = (run.t >= 60) & (run.t < STEP_DOWN)
    assert np.mean(np.abs(run["signals/obs.v_hat"] - run["w/v"])[late]) > 3


def test_15_s4_estimate_started_low():
    run = run_scenario(Scenario("ch02.s4"))
    err = np.abs(run["signals/obs.v_hat"] - run["w/v"])
    assert err[0] == pytest.approx(2.0) and err[run.t >= 10].max() < 0.1


@pytest.mark.slow
def test_13_designs_change_tsv_obs_more_than_ts_i():
    st = {(c, d): settling_after(s1(c, d), STEP_UP, STEP_DOWN)
          for c in ("ts_v_obs", "ts_i") for d in design.DESIGNS}
    v = [st["ts_v_obs", d] for d in design.DESIGNS]
    i = [st["ts_i", d] for d in design.DESIGNS]
    assert v[0] > v[1] > v[2] and v[0] / v[2] > 2
    assert max(i) / min(i) - 1 <= 0.2


@pytest.mark.slow
def test_15_s3_staircase():
    run = run_scenario(Scenario("ch02.s3"))
    assert run.diverged_at is None
    assert (run["state/w"] - T.w_rated).max() * RPM < 1.0


@pytest.mark.slow
def test_the_designs_recompute_from_an_empty_cache(tmp_path, monkeypatch):
    import obs_mujoco.synthesis.cache as cache
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setattr(cache, "SHIPPED", tmp_path / "none")
    shipped = {d: design.control.__wrapped__("ts_v", d)["gamma"] for d in design.DESIGNS}
    for d in design.DESIGNS:
        assert shipped[d] == pytest.approx(design.BOOK_GAMMA["ts_v"][d], rel=0.10)


def test_wind_steps_switch_at_each_edge_inclusive():
    """v(t) = levels[k] for times[k-1] <= t < times[k]: the level changes at the edge itself."""
    from obs_mujoco.chapters.ch02_wind_turbine.scenarios import steps
    v = steps((15.0, 18.0, 15.0), (20.0, 80.0))
    assert [v(t) for t in (-1.0, np.nextafter(20.0, 0.0), 20.0, 79.99, 80.0, 1e9)] == \
        [15.0, 15.0, 18.0, 18.0, 15.0, 15.0]
    assert steps((18.0,), ())(5.0) == 18.0
