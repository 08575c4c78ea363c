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


# --------------------------------------------------------------------- streams by name, nested
def _truth(settings: dict) -> dict:
    from obs_mujoco.loop import drawn_truth, seed_random_elements
    setup = Scenario.make("ch09.fault", settings=settings).build()
    seed_random_elements(setup.rig, 11, setup.controller, setup.monitors)
    return drawn_truth(setup.rig, setup.controller, setup.monitors)["plant"]


def test_ch09_monte_carlo_truth_is_the_same_with_the_imu_noise_on_or_off():
    on = _truth({"level": 1, "noise": True})
    off = _truth({"level": 1, "noise": False})
    assert on == off and on["x0"] != _truth({"level": 0, "noise": True}).get("x0")


class _RandomKick:
    """A test double: a MuJoCo perturbation that draws one value from its stream."""
    names, units, adds_force = ("kick",), ("N*m",), False

    def bind(self, model) -> None:  # noqa: ANN001
        pass

    def reseed(self, seed: np.random.SeedSequence) -> None:
        self.value = float(np.random.default_rng(seed).standard_normal())

    def apply(self, model, data, t: float) -> None:  # noqa: ANN001
        pass

    def truth(self, t, qpos, qvel) -> dict:  # noqa: ANN001
        return {"kick": np.full(len(t), self.value)}


class _RandomBias:
    """A test double: an actuator fault whose bias is drawn from its stream."""
    channel = "tau1"

    def reseed(self, seed: np.random.SeedSequence) -> None:
        self.value = float(np.random.default_rng(seed).standard_normal())

    def apply(self, t: float, x: np.ndarray, i: int) -> None:
        x[i] += self.value

    def reset(self) -> None:
        pass


def test_nested_random_elements_draw_from_their_own_named_streams():
    """A perturbation inside the MuJoCo plant and a fault inside the actuators are seeded by
    name; switching the sensor noise on changes neither draw."""
    from obs_mujoco.chapters.demo_pendulum.model import MJCF
    from obs_mujoco.loop import random_roles, seed_random_elements, stream
    from obs_mujoco.rig import Rig
    from obs_mujoco.signals import Actuators, Constant, GaussianNoise, Sensors
    draws = []
    for noise in (None, GaussianNoise(np.full(4, 1e-3))):
        kick, bias = _RandomKick(), _RandomBias()
        plant = MujocoPlant(MJCF, actuators=["tau1", "tau2"], perturbations=[kick])
        rig = Rig(plant=plant, Ts=0.01, horizon=0.1, reference=Constant(("r",), (0.0,)),
                  sensors=Sensors(noise), actuators=Actuators(faults=[bias]))
        roles = random_roles(rig, None)
        assert roles["plant.perturbation._RandomKick.kick"] is kick
        assert roles["actuators.fault.tau1._RandomBias"] is bias
        root = seed_random_elements(rig, 4)
        expected = np.random.default_rng(stream(root, "plant.perturbation._RandomKick.kick"))
        assert kick.value == expected.standard_normal()
        draws.append((kick.value, bias.value))
    assert draws[0] == draws[1] and draws[0][0] != draws[0][1]
