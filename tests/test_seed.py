"""One SeedSequence per run, a named stream of it for every random element; plants take no seed."""
import hashlib
import inspect
import subprocess
import sys

import numpy as np

from obs_mujoco import Scenario, run_scenario
from obs_mujoco.plants import MujocoPlant, OdePlant


def test_sensor_noise_is_drawn_from_the_stream_named_sensors_noise():
    """demo.pendulum.mujoco: the joint sensors read qpos, qvel exactly, so y - state is the
    noise; it is standard_normal((N, 4)) * std of the run's child stream whose spawn key is the
    first four bytes (little-endian) of sha256("sensors.noise")."""
    std, seed = 1e-3, 7
    run = run_scenario(Scenario.make("demo.pendulum.mujoco",
                                     settings={"noise_std": std, "duration": 0.3, "seed": seed}))
    noise = run.stack("y", ["q1", "q2", "q1_dot", "q2_dot"]) - \
        run.stack("state", ["q1", "q2", "q1_dot", "q2_dot"])
    word = int.from_bytes(hashlib.sha256(b"sensors.noise").digest()[:4], "little")
    child = np.random.SeedSequence(seed, spawn_key=(word,))
    expected = np.random.default_rng(child).standard_normal(noise.shape) * std
    np.testing.assert_allclose(noise, expected, rtol=0, atol=1e-15)
    assert run.meta["seed"] == seed


def test_the_same_seed_gives_the_same_run_in_another_process_and_folder(tmp_path):
    settings = {"noise_std": 1e-3, "duration": 0.3, "seed": 3}
    here = run_scenario(Scenario.make("demo.pendulum.mujoco", settings=settings))
    code = ("import numpy as np; from obs_mujoco import Scenario, run_scenario; "
            f"r = run_scenario(Scenario.make('demo.pendulum.mujoco', settings={settings!r})); "
            "np.save('u.npy', r['u/tau1'])")
    subprocess.run([sys.executable, "-c", code], cwd=tmp_path, check=True)
    assert np.array_equal(np.load(tmp_path / "u.npy"), here["u/tau1"])


def test_plants_take_no_seed():
    for plant in (MujocoPlant, OdePlant):
        assert list(inspect.signature(plant.reset).parameters) == ["self"]
