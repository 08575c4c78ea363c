import numpy as np

from obs_mujoco import Scenario, run_scenario
from obs_mujoco.recording import rrd_contents, write_rrd


def test_rrd_has_the_scene_and_every_series(tmp_path):
    sc = Scenario.make("demo.pendulum.mujoco", settings={"duration": 0.5})
    setup = sc.build()
    run = run_scenario(sc, setup=setup)
    path = write_rrd(run, tmp_path / "run.rrd", setup.rig.plant, setup.view.ghost, name=sc.name)
    assert not list(tmp_path.glob(".*partial"))
    rows = rrd_contents(path)
    n = len(run.t)
    assert n == 51
    for body in ("link1", "link2"):
        assert rows[f"world/{body}"] == n and rows[f"world/reference/{body}"] == n
    assert rows["world/link1/link1"] >= 1 and rows["world/static/base"] >= 1
    for group, arrays in run.arrays.items():
        for name, a in arrays.items():
            if np.ndim(a) == 1:
                assert rows[f"plots/{group}/{name}"] == n
            else:
                for i in range(a.shape[1]):
                    assert rows[f"plots/{group}/{name}/{i}"] == n


def test_ode_runs_record_time_series_only(tmp_path):
    sc = Scenario.make("demo.pendulum.ode", settings={"duration": 0.2})
    setup = sc.build()
    run = run_scenario(sc, setup=setup)
    rows = rrd_contents(write_rrd(run, tmp_path / "ode.rrd", setup.rig.plant))
    assert not any(k.startswith("world") for k in rows)
    assert rows["plots/u/tau1"] == 21
