import numpy as np
import pytest

from obs_mujoco.errors import ScenarioError
from obs_mujoco.plants import SignalGroup
from obs_mujoco.signals import (Actuators, AdditiveBias, Constant, GaussianNoise,
                                LossOfEffectiveness, Pulse, Saturation, SensorDrift, Sensors,
                                Sinusoid, Stuck, sig)


def test_sinusoid_derivatives_match_finite_differences():
    ref = Sinusoid(("a", "b"), (0.4, 0.35), (2.0, 3.0), phase=(np.pi / 2, 0.0), offset=(1, 0))
    t, h = 0.7, 1e-5
    r = ref(t)
    assert r.shape == (3, 2)
    np.testing.assert_allclose(r[0], [1 + 0.4 * np.cos(1.4), 0.35 * np.sin(2.1)], atol=1e-15)
    np.testing.assert_allclose(r[1], (ref(t + h)[0] - ref(t - h)[0]) / (2 * h), atol=1e-8)
    np.testing.assert_allclose(r[2], (ref(t + h)[1] - ref(t - h)[1]) / (2 * h), atol=1e-8)


def test_constant_reference_has_zero_derivatives():
    r = Constant(("x",), (2.5,))(3.0)
    assert r[0, 0] == 2.5 and np.all(r[1:] == 0)


def test_sinusoid_rejects_wrong_lengths():
    with pytest.raises(ScenarioError, match="amplitude"):
        Sinusoid(("a", "b"), (1.0,), (1.0, 1.0))


def test_sig_is_signed_power():
    np.testing.assert_allclose(sig(np.array([-8.0, 0.0, 4.0]), 0.5), [-np.sqrt(8), 0, 2])


def test_pulse_is_on_only_in_its_window():
    p = Pulse(("w",), (3.0,), 1.0, 0.1)
    assert p(0.99)[0] == 0 and p(1.0)[0] == 3 and p(1.0999)[0] == 3 and p(1.1)[0] == 0


def test_actuator_chain_saturates_then_applies_faults():
    act = Actuators(Saturation(np.array([-1.0, -1, -1]), np.array([1.0, 1, 1])),
                    [LossOfEffectiveness("u1", 1.0, 0.5), AdditiveBias("u2", 2.0, 0.25),
                     Stuck("u3", 1.5)])
    act.bind(SignalGroup.of(("u1", "u2", "u3"), "1"))
    np.testing.assert_allclose(act(0.0, np.array([3.0, 0.2, -0.3])), [1.0, 0.2, -0.3])
    np.testing.assert_allclose(act(1.5, np.array([3.0, 0.2, 0.9])), [0.5, 0.2, 0.9])
    np.testing.assert_allclose(act(2.0, np.array([0.4, 0.2, -0.8])), [0.2, 0.45, 0.9])
    act.reset()
    np.testing.assert_allclose(act(2.0, np.array([0.4, 0.2, -0.8])), [0.2, 0.45, -0.8])


def test_loss_of_effectiveness_factor_is_checked():
    with pytest.raises(ScenarioError, match="factor"):
        LossOfEffectiveness("u1", 0.0, 1.5)


Y2 = SignalGroup.of(("y1", "y2"), "1")


def _bound(sensors: Sensors) -> Sensors:
    sensors.bind(Y2)
    return sensors


def test_sensor_noise_is_seeded_and_drift_grows():
    def make() -> Sensors:
        return _bound(Sensors(GaussianNoise(np.full(2, 0.1), rng=np.random.default_rng(7)),
                              [SensorDrift("y2", 1.0, 0.5)]))
    a, b = make(), make()
    ya = [a(t, np.zeros(2)) for t in (0.0, 2.0)]
    yb = [b(t, np.zeros(2)) for t in (0.0, 2.0)]
    assert all(np.array_equal(p, q) for p, q in zip(ya, yb))
    clean = _bound(Sensors(faults=[SensorDrift("y2", 1.0, 0.5)]))
    assert clean(3.0, np.zeros(2))[1] == pytest.approx(1.0)


def test_sine_wave_disturbance_is_amplitude_times_sine_per_channel():
    from obs_mujoco.signals import SineWave
    w = SineWave(("a", "b"), (0.1, -2.0), (1.0, 3.0))
    for t in (0.0, 0.7, 12.3):
        assert np.array_equal(w(t), np.array([0.1, -2.0]) * np.sin(np.array([1.0, 3.0]) * t))
    assert w(np.pi / 6)[1] == pytest.approx(-2.0, rel=1e-15)
    with pytest.raises(ScenarioError, match="omega"):
        SineWave(("a",), (1.0,), (np.nan,))
