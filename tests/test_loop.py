import pickle

import numpy as np
import pytest

from obs_mujoco import Run, Scenario, SimulationDiverged, run_scenario
from obs_mujoco.errors import ScenarioError
from obs_mujoco.outputs import run_to_dir
from obs_mujoco.plants import Plant


def arrays_equal(a: Run, b: Run) -> bool:
    return np.array_equal(a.t, b.t) and all(
        np.array_equal(a.arrays[g][n], b.arrays[g][n]) for g in a.arrays for n in a.arrays[g])


def test_fixed_seed_is_bitwise_deterministic_and_seeds_differ():
    sc = Scenario.make("demo.pendulum.mujoco", settings={"noise_std": 1e-3, "duration": 1.0})
    a, b = run_scenario(sc), run_scenario(sc)
    assert arrays_equal(a, b)
    c = run_scenario(sc.with_settings(seed=1))
    assert not np.array_equal(a["u/tau1"], c["u/tau1"])


def test_pickled_scenario_gives_the_same_run():
    sc = Scenario.make("demo.pendulum.ode", "pd_gravity", {"push": 2.0, "duration": 1.5})
    back = pickle.loads(pickle.dumps(sc))
    assert back == sc and back.settings()["push"] == 2.0
    assert arrays_equal(run_scenario(sc), run_scenario(back))


def test_arrays_are_preallocated_on_the_sample_grid():
    run = run_scenario(Scenario.make("demo.pendulum.ode", settings={"duration": 0.5}))
    assert run.t.shape == (51,) and run.t[-1] == pytest.approx(0.5)
    assert run["signals/e"].shape == (51, 2)
    assert set(run.arrays) == {"state", "y", "u", "r", "w", "signals"}


def test_disturbance_is_recorded_and_acts_on_both_plants():
    sc = {"push": 5.0, "duration": 1.3}
    for name in ("demo.pendulum.mujoco", "demo.pendulum.ode"):
        quiet = run_scenario(Scenario.make(name, settings={"duration": 1.3}))
        pushed = run_scenario(Scenario.make(name, settings=sc))
        on = (pushed.t >= 1.0) & (pushed.t < 1.1)
        assert np.all(pushed["w/tau_d1"][on] == 5.0) and np.all(pushed["w/tau_d1"][~on] == 0)
        assert np.max(np.abs(pushed["signals/e"] - quiet["signals/e"])) > 1e-3


def test_controller_never_sees_the_hidden_state(monkeypatch):
    """Replace what the plant reports as ground truth by garbage: the inputs must not change."""
    sc = Scenario.make("demo.pendulum.mujoco", settings={"duration": 1.0})
    clean = run_scenario(sc)
    rng = np.random.default_rng(0)
    plant = type(sc.build().rig.plant)
    monkeypatch.setattr(plant, "state", property(lambda self: rng.uniform(-5, 5, 4)))
    monkeypatch.setattr(plant, "write_state",
                        lambda self, out: out.__setitem__(slice(None), rng.uniform(-5, 5, 4)))
    garbled = run_scenario(sc)
    assert np.array_equal(clean["u/tau1"], garbled["u/tau1"])
    assert not np.array_equal(clean["state/q1"], garbled["state/q1"])
    setup = sc.build()
    assert not any(isinstance(v, Plant) for v in vars(setup.controller).values())
    assert not any(isinstance(v, Plant) for v in vars(setup.context).values())


def test_divergence_stops_with_time_and_state_and_keeps_the_partial_run(tmp_path):
    sc = Scenario.make("demo.pendulum.ode", "pd_gravity",
                       {"kp": 2000.0, "kd": 40.0, "state_bound": 50.0})
    with pytest.raises(SimulationDiverged, match=r"diverged at t=[\d.]+ s .*bound 50.*q1=") as e:
        run_scenario(sc)
    partial = e.value.run
    assert 0 < len(partial.t) < 501 and partial.diverged_at == pytest.approx(e.value.time)
    saved = run_to_dir(sc, tmp_path, record=True)
    back = Run.load(tmp_path)
    assert np.array_equal(saved.t, back.t)
    assert back.meta["diverged_at"] == pytest.approx(e.value.time)
    assert len(back.t) == len(partial.t) and (tmp_path / "run.rrd").is_file()
    assert "q1" in back.meta["diverged_state"]


def test_invalid_settings_are_rejected_with_names():
    with pytest.raises(ScenarioError, match="setting 'Ts' must be > 0.0, got -0.01"):
        Scenario.make("demo.pendulum.ode", settings={"Ts": -0.01})
    with pytest.raises(ScenarioError, match=r"unknown setting 'Kp'.*did you mean kp\? \(12 "
                                            r"valid: obs-mujoco show demo.pendulum.ode\)"):
        Scenario.make("demo.pendulum.ode", settings={"Kp": 1})
    with pytest.raises(ScenarioError, match="unknown setting 'zzz'.*valid: Ts, damping"):
        Scenario.make("demo.pendulum.ode", settings={"zzz": 1})
    with pytest.raises(ScenarioError, match="no controller 'lqr'; valid: computed_torque"):
        Scenario.make("demo.pendulum.ode", "lqr")
    with pytest.raises(ScenarioError, match="expects float, got 'fast'"):
        Scenario.make("demo.pendulum.ode", settings={"Ts": "fast"})
    from obs_mujoco.errors import ModelError
    with pytest.raises(ModelError, match="physics_dt=0.003 does not divide the control period"):
        run_scenario(Scenario.make("demo.pendulum.mujoco", settings={"physics_dt": 0.003}))


def test_run_saves_and_loads(tmp_path):
    run = run_scenario(Scenario.make("demo.pendulum.ode", settings={"duration": 0.3}))
    run.save(tmp_path)
    back = Run.load(tmp_path)
    assert arrays_equal(run, back)
    assert back.units["u"]["tau1"] == "N*m" and back.meta["scenario"] == "demo.pendulum.ode"


def test_a_controller_failing_on_infinities_is_a_divergence_with_the_run_up_to_it():
    from obs_mujoco.errors import SimulationDiverged
    from obs_mujoco.runner import run_scenario
    from obs_mujoco.scenario import Scenario

    from controllers.base import Controller

    class Breaks(Controller):
        reads, commands = ("x",), ("u",)

        def reset(self, t0, y0, r0):
            pass

        def __call__(self, t, y, r):
            if t >= 0.5:
                raise np.linalg.LinAlgError("Array must not contain infs or NaNs.")
            return -5.0 * y

    with pytest.raises(SimulationDiverged, match="the controller failed") as info:
        run_scenario(Scenario("demo.scalar"), controller=Breaks())
    assert info.value.time == 0.5 and len(info.value.run.t) == 5
