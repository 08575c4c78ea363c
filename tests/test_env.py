"""The dm_env environments: specs, the loop's arithmetic step by step (bitwise), every scenario
steps, divergence ends an episode, the reward, saving an episode."""
import dm_env
import numpy as np
import pytest

import obs_mujoco.env as env_mod
from obs_mujoco import Run, Scenario, SynthesisInfeasible, registry, run_scenario
from obs_mujoco.errors import ScenarioError
from shared import one_per_chapter


def _drive(env: env_mod.ScenarioEnv) -> list[dm_env.TimeStep]:
    steps = [env.reset()]
    while not steps[-1].last():
        steps.append(env.step(env.controller_action()))
    return steps


def _same(a: Run, b: Run) -> bool:
    return a.arrays.keys() == b.arrays.keys() and all(
        a.arrays[g].keys() == b.arrays[g].keys()
        and all(np.array_equal(a.arrays[g][k], b.arrays[g][k], equal_nan=True) for k in b.arrays[g])
        for g in b.arrays) and np.array_equal(a.t, b.t)


@pytest.mark.parametrize("name,settings", [
    ("ch07.mujoco", {"duration": 0.5}),                                    # MuJoCo, disturbances
    ("ch09.fault", {"duration": 31.0, "level": 1, "noise": True, "seed": 3}),   # noise, faults, monitors
])
def test_driving_the_scenario_controller_gives_the_arrays_of_simulate(name, settings) -> None:
    env = env_mod.make(name, **settings)
    steps = _drive(env)
    run = run_scenario(Scenario.make(name, None, settings))
    assert len(steps) == len(run.t) + 1 and steps[-1].step_type == dm_env.StepType.LAST
    assert steps[-1].discount == 1.0                    # the horizon truncates
    assert _same(env.run(), run)
    # the observation is the named measurement of the sample
    assert steps[5].observation[env.spec.y.names[0]] == run[f"y/{env.spec.y.names[0]}"][5]


def test_specs_name_the_signals_with_units_and_bounds() -> None:
    env = env_mod.make("ch09.fault")
    obs = env.observation_spec()
    assert list(obs)[:6] == ["theta_x", "theta_y", "theta_z", "w_x", "w_y", "w_z"]
    assert obs["w_x"].name == "w_x [rad/s]" and "reference" in obs
    act = env.action_spec()
    assert act.shape == (12,) and np.all(act.minimum == 0) and np.all(act.maximum == 1)
    assert env_mod.make("ch07.mujoco").action_spec().name.startswith("u1 [N*m]")


SCENARIOS = [pytest.param(n, marks=[] if n in one_per_chapter() else [pytest.mark.slow])
             for n in sorted(registry())]


@pytest.mark.parametrize("name", SCENARIOS)
def test_every_scenario_steps_with_a_zero_action(name) -> None:
    """One scenario per chapter in the default suite, every scenario in the slow suite."""
    try:
        env = env_mod.make(name)
    except SynthesisInfeasible as exc:   # infeasible at the defaults: tested in its chapter
        pytest.skip(f"{name}: {exc}")
    ts = env.reset()
    assert ts.first() and set(ts.observation) == set(env.observation_spec())
    act = np.zeros(env.action_spec().shape)
    for _ in range(3):
        ts = env.step(act)
    assert ts.step_type in (dm_env.StepType.MID, dm_env.StepType.LAST)
    assert all(np.all(np.isfinite(v)) for v in ts.observation.values())
    env.action_spec().validate(act)


def test_divergence_terminates_the_episode_and_the_run_says_so() -> None:
    env = env_mod.make("demo.pendulum.mujoco", state_bound=0.5, duration=2.0)
    ts = env.reset()
    n = 0
    while not ts.last():
        ts = env.step(np.array([50.0, 50.0]))
        n += 1
    assert ts.discount == 0.0 and n < 200
    run = env.run()
    assert run.diverged_at is not None and len(run.t) == n
    assert env.step(np.zeros(2)).first()                 # stepping after the end restarts


def test_reward_is_minus_the_squared_tracking_error() -> None:
    env = env_mod.make("demo.pendulum.ode", reward=True, duration=0.2)
    steps = _drive(env)
    run = env.run()
    e = sum((run[m] - run[r]) ** 2 for m, r in env.setup.view.tracking)
    assert np.allclose([s.reward for s in steps[1:]], -e, rtol=0, atol=1e-15)
    assert env_mod.make("demo.pendulum.ode", duration=0.2).reset() is not None


def test_an_episode_is_saved_like_any_run(tmp_path) -> None:
    env = env_mod.make("demo.pendulum.ode", duration=0.3)
    _drive(env)
    env.save(tmp_path / "ep")
    back = Run.load(tmp_path / "ep")
    assert back.meta["source"] == "dm_env episode" and (tmp_path / "ep" / "run.rrd").is_file()
    assert np.array_equal(back["y/q1"], env.run()["y/q1"])


@pytest.mark.parametrize("name", SCENARIOS)
def test_dm_env_conformance_suite_passes(name) -> None:
    """dm_env's own EnvironmentTestMixin on the scenario, with the tracking reward where the
    scenario tracks something (else reward=True is refused with a clear error): every reward is
    a float64."""
    import unittest
    from dm_env import test_utils
    try:
        env_mod.make(name, reward=True)
        reward = True
    except SynthesisInfeasible as exc:
        pytest.skip(f"{name}: {exc}")
    except ScenarioError as exc:
        assert "tracks no measured or true state" in str(exc)
        reward = False

    class Conformance(test_utils.EnvironmentTestMixin, unittest.TestCase):
        def make_object_under_test(self):  # noqa: ANN202
            return env_mod.make(name, reward=reward)
    result = unittest.TestResult()
    unittest.defaultTestLoader.loadTestsFromTestCase(Conformance).run(result)
    assert result.testsRun >= 4
    assert result.wasSuccessful(), [str(f[1])[-300:] for f in result.failures + result.errors]
    step = env_mod.make(name, reward=reward)
    step.reset()
    assert type(step.step(np.zeros(step.action_spec().shape)).reward) is np.float64
