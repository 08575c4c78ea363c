import numpy as np
import pytest

from obs_mujoco import Scenario, run_scenario
from obs_mujoco.recording import rrd_contents, rrd_stores, series_entities, write_rrd
from obs_mujoco.outputs import run_to_dir
from obs_mujoco.run import MAX_POINTS, Run, kept_samples
from shared import one_per_chapter


def test_rrd_has_the_scene_every_named_series_and_a_blueprint(tmp_path):
    sc = Scenario.make("demo.pendulum.mujoco", settings={"duration": 0.5})
    setup = sc.build()
    run = run_scenario(sc, setup=setup)
    path = write_rrd(run, tmp_path / "run.rrd", setup.rig.plant, setup.view.ghost, name=sc.name)
    assert not list(tmp_path.glob(".*partial"))
    rows, stores = rrd_contents(path), rrd_stores(path)
    n = len(run.t)
    assert n == 51
    for body in ("link1", "link2"):
        assert rows[f"world/{body}"] == n and rows[f"world/reference/{body}"] == n
    assert {"world/link1/link1", "world/static/base"} <= stores["static"]
    labels = {e: label for e, (label, _, _) in series_entities(run).items()}
    for group, arrays in run.arrays.items():
        for name, a in arrays.items():
            comps = [name] if np.ndim(a) == 1 else [f"{name}{i + 1}" for i in range(a.shape[1])]
            for comp in comps:
                # each component is recorded under its own entity or named in the label of the
                # entity holding the identical series
                holders = [e for e, lab in labels.items()
                           if f"{group}/{comp}" in lab.partition(" [")[0].split(" = ")]
                assert len(holders) == 1, (group, comp)
                assert rows[holders[0]] == n and holders[0] in stores["series"], holders
    assert set(labels) <= set(rows)
    (app, rec_id), = stores["Recording"]
    assert app == "obs_mujoco_demo_pendulum_mujoco" and len(stores["Blueprint"]) == 1
    again = rrd_stores(write_rrd(run, tmp_path / "again.rrd", setup.rig.plant, name=sc.name))
    assert next(iter(again["Recording"]))[1] != rec_id           # one recording id per file
    assert next(iter(again["Recording"]))[0] == app              # one application per scenario


def test_ode_runs_record_time_series_only(tmp_path):
    sc = Scenario.make("demo.pendulum.ode", settings={"duration": 0.2})
    setup = sc.build()
    run = run_scenario(sc, setup=setup)
    rows = rrd_contents(write_rrd(run, tmp_path / "ode.rrd", setup.rig.plant))
    assert not any(k.startswith("world") for k in rows)
    assert rows["plots/u/tau1"] == 21


def test_kept_samples_is_every_kth_and_the_last():
    assert np.array_equal(kept_samples(MAX_POINTS), np.arange(MAX_POINTS))
    for n in (MAX_POINTS + 1, 10 * MAX_POINTS, 178171):
        idx = kept_samples(n)
        assert len(idx) <= MAX_POINTS and idx[0] == 0 and idx[-1] == n - 1
        k = idx[1] - idx[0]
        assert np.all(np.diff(idx[:-1]) == k) and 0 < idx[-1] - idx[-2] <= k
        assert len(kept_samples(n, len(idx))) == len(idx)   # the smallest stride that fits
    assert list(kept_samples(51, 10)) == [0, 6, 12, 18, 24, 30, 36, 42, 48, 50]


def test_long_runs_are_recorded_every_kth_sample(tmp_path):
    sc = Scenario.make("demo.pendulum.ode", settings={"duration": 0.5})
    setup = sc.build()
    run = run_scenario(sc, setup=setup)
    rows = rrd_contents(write_rrd(run, tmp_path / "few.rrd", setup.rig.plant, max_points=10))
    assert rows["plots/u/tau1"] == 10


def test_identical_series_are_recorded_once_and_named_together():
    t = np.linspace(0.0, 1.0, 5)
    q = np.sin(t)
    run = Run(t, {"state": {"q1": q, "q2": 2 * q}, "y": {"q1": q.copy()}, "u": {"tau": 3 * q},
                  "r": {"q1r": np.zeros(5), "q1r_d1": np.zeros(5), "q2r": np.zeros(5)},
                  "w": {}, "signals": {"s": np.column_stack([q + 1, 2 * q])}},
              {"state": {"q1": "rad", "q2": "rad"}, "y": {"q1": "rad"}},
              {"tracking": [("y/q1", "r/q1r"), ("state/q2", "r/q2r")]})
    ent = {e: label for e, (label, _, _) in series_entities(run).items()}
    assert ent["plots/y/q1"] == "y/q1 = state/q1 [rad]"       # the tracked array holds it
    assert ent["plots/state/q2"] == "state/q2 [rad]"        # other groups keep their own
    assert ent["plots/signals/s/s2"] == "signals/s2"
    assert ent["plots/r/q1r"] == "r/q1r = r/q1r_d1"           # tracked references keep their own
    assert ent["plots/r/q2r"] == "r/q2r" and ent["plots/signals/s/s1"] == "signals/s1"
    assert "plots/state/q1" not in ent and "plots/r/q1r_d1" not in ent
    assert len(ent) == 7


def test_a_long_run_saves_every_kth_sample_with_the_metrics_of_all(tmp_path):
    sc = Scenario.make("demo.pendulum.ode", settings={"duration": 0.5})
    run = run_scenario(sc)
    run.save(tmp_path, max_points=10)
    back = Run.load(tmp_path)
    idx = kept_samples(len(run.t), 10)
    assert np.array_equal(back.t, run.t[idx])
    assert np.array_equal(back["u/tau1"], run["u/tau1"][idx])
    assert back.meta["saved"]["samples"] == 10 and back.meta["saved"]["of"] == len(run.t) == 51
    for pair in ("y/q1", "y/q2"):          # the metrics of all 51 samples, not of the 10 saved
        assert back.metrics[pair]["rms"] == run.metrics[pair]["rms"]
        assert back.metrics[pair]["max"] == run.metrics[pair]["max"]
    run.save(tmp_path / "all")
    assert "saved" not in Run.load(tmp_path / "all").meta


@pytest.mark.parametrize("name", one_per_chapter())
def test_each_chapters_recording_reads_back_with_blueprint_named_series_and_own_id(name,
                                                                                 tmp_path):
    setup = Scenario(name).build()
    sc = Scenario.make(name, settings={"duration": 4 * setup.rig.Ts})
    run = run_to_dir(sc, tmp_path / "a")
    stores = rrd_stores(tmp_path / "a" / "run.rrd")
    (app, rec_id), = stores["Recording"]
    assert app == "obs_mujoco_" + name.replace(".", "_")
    assert len(stores["Blueprint"]) == 1
    assert set(series_entities(run)) <= stores["series"]
    assert any(e.startswith("plots/u/") for e in stores["series"])
    # the same run recorded again is another recording of the same application
    again = rrd_stores(write_rrd(run, tmp_path / "b.rrd", setup.rig.plant, name=sc.name))
    (app_b, rec_b), = again["Recording"]
    assert app_b == app and rec_b != rec_id


@pytest.mark.slow
@pytest.mark.parametrize("name, limit_mb", [("ch08.s2", 60), ("ch06.s3", 30)])
def test_default_runs_of_the_long_scenarios_fit_inspection(name, limit_mb, tmp_path):
    run_to_dir(Scenario(name), tmp_path / "r")
    total = sum(f.stat().st_size for f in (tmp_path / "r").iterdir())
    assert total < limit_mb * 2 ** 20
    back = Run.load(tmp_path / "r")
    assert len(back.t) <= MAX_POINTS and back.meta["saved"]["of"] > MAX_POINTS
