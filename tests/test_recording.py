import numpy as np

from obs_mujoco import Scenario, run_scenario
from obs_mujoco.recording import MAX_POINTS, rrd_contents, rrd_stores, stride, write_rrd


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
    for group, arrays in run.arrays.items():
        for name, a in arrays.items():
            entities = ([f"plots/{group}/{name}"] if np.ndim(a) == 1 else
                        [f"plots/{group}/{name}/{name}{i + 1}" for i in range(a.shape[1])])
            for e in entities:
                assert rows[e] == n and e in stores["series"], e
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


def test_long_runs_are_recorded_every_kth_sample(tmp_path):
    assert stride(MAX_POINTS) == 1 and stride(MAX_POINTS + 1) == 2 and stride(10 * MAX_POINTS) == 10
    sc = Scenario.make("demo.pendulum.ode", settings={"duration": 0.5})
    setup = sc.build()
    run = run_scenario(sc, setup=setup)
    rows = rrd_contents(write_rrd(run, tmp_path / "few.rrd", setup.rig.plant, max_points=10))
    assert rows["plots/u/tau1"] == len(run.t[::stride(len(run.t), 10)]) == 9
