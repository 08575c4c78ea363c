"""Exact behaviour of the time signals, noise and faults (the answers computed by hand or from
the same generator), and their error messages."""
import numpy as np
import pytest

from obs_mujoco.errors import ScenarioError
from obs_mujoco.plants import SignalGroup
from obs_mujoco.signals import (Actuators, AdditiveBias, Constant, GaussianNoise,
                                LossOfEffectiveness, Pulse, SampledNoise, Saturation, SensorDrift,
                                Sensors, SineWave, Sinusoid, Stuck, TimeFunction, Zero,
                                sample_reference)


def test_sinusoid_rows_are_the_derivatives_and_sample_equals_the_calls():
    s = Sinusoid(("a", "b"), (2.0, 0.5), (3.0, 1.0), phase=(0.1, 0.0), offset=(1.0, -1.0))
    t = 0.4
    r = s(t)
    assert r.shape == (3, 2)
    assert r[0, 0] == 1.0 + 2.0 * np.sin(3.0 * t + 0.1)
    assert r[1, 0] == pytest.approx(2.0 * 3.0 * np.cos(3.0 * t + 0.1), rel=1e-14)
    assert r[2, 1] == pytest.approx(-0.5 * np.sin(t), rel=1e-12)
    times = np.array([0.0, 0.4, 1.7])
    assert np.array_equal(s.sample(times), np.stack([s(x) for x in times]))
    with pytest.raises(ScenarioError, match="amplitude needs 2 values"):
        Sinusoid(("a", "b"), (1.0,), (1.0, 1.0))
    with pytest.raises(ScenarioError, match="omega needs 2 values"):
        Sinusoid(("a", "b"), (1.0, 1.0), (1.0,))
    with pytest.raises(ScenarioError, match="phase must be finite"):
        Sinusoid(("a",), (1.0,), (1.0,), phase=(np.inf,))
    assert Sinusoid(("a",), (1.0,), (1.0,), order=1)(0.0).shape == (2, 1)


def test_constant_sample_is_the_set_point_at_every_time_and_a_fresh_copy():
    c = Constant(("a", "b"), (1.5, -2.0), order=1)
    assert np.array_equal(c(3.0), [[1.5, -2.0], [0.0, 0.0]])
    s = c.sample(np.arange(3.0))
    assert s.shape == (3, 2, 2) and np.array_equal(s[2], c(0.0))
    s[0, 0, 0] = 99.0
    assert c(0.0)[0, 0] == 1.5 and c.sample(np.arange(1.0))[0, 0, 0] == 1.5


def test_sample_reference_stacks_the_calls_of_a_reference_without_sample():
    class Ramp:
        names = ("x",)

        def __call__(self, t: float) -> list:
            return [[2 * t], [2]]                          # ints and lists are converted
    r = sample_reference(Ramp(), np.array([0.0, 0.5, 1.0]))
    assert r.dtype == float and r.shape == (3, 2, 1)
    assert np.array_equal(r[:, 0, 0], [0.0, 1.0, 2.0]) and np.all(r[:, 1, 0] == 2.0)
    c = Constant(("a",), (4.0,))
    assert np.array_equal(sample_reference(c, np.arange(2.0)), c.sample(np.arange(2.0)))


def test_zero_time_function_pulse_and_sine_wave():
    z = Zero(("a", "b", "c"))
    assert np.array_equal(z(1.0), np.zeros(3)) and not z(0.0).flags.writeable
    tf = TimeFunction(("a", "b"), lambda t: [int(t), 2 * int(t)])
    out = tf(3.0)
    assert out.dtype == float and np.array_equal(out, [3.0, 6.0]) and out.shape == (2,)
    p = Pulse(("a", "b"), (1.0, -2.0), 2.0, 0.5)
    assert np.array_equal(p(2.0), [1.0, -2.0]) and np.array_equal(p(2.49), [1.0, -2.0])
    assert np.array_equal(p(2.5), [0.0, 0.0]) and np.array_equal(p(1.99), [0.0, 0.0])
    w = SineWave(("a", "b"), (0.1, 2.0), (1.0, 0.5))
    assert np.array_equal(w(1.2), np.array([0.1, 2.0]) * np.sin(np.array([1.0, 0.5]) * 1.2))
    with pytest.raises(ScenarioError, match="amplitude must be finite"):
        SineWave(("a",), (np.nan,), (1.0,))


def test_sampled_noise_is_one_draw_per_sample_in_order_from_the_seed():
    n = SampledNoise(("a", "b"), (1.0, 0.5), 0.1)
    with pytest.raises(ScenarioError, match="SampledNoise has no generator.*reseed"):
        n(0.0)
    n.reseed(np.random.SeedSequence(7))
    ref = np.random.default_rng(np.random.SeedSequence(7))
    draws = [ref.standard_normal(2) * np.array([1.0, 0.5]) for _ in range(4)]
    assert np.array_equal(n(0.3), draws[3])                   # k = round(0.3 / 0.1) = 3
    assert np.array_equal(n(0.0), draws[0]) and np.array_equal(n(0.1), draws[1])
    assert np.array_equal(n(0.149), draws[1]) and np.array_equal(n(0.21), draws[2])
    n.reseed(np.random.SeedSequence(7))                       # a new seed starts over
    assert np.array_equal(n(0.1), draws[1])


def test_gaussian_noise_adds_scaled_draws_to_its_channels_only():
    g = GaussianNoise(np.array([2.0, 0.1]), channels=("a", "c"))
    sensors = Sensors(g)
    sensors.bind(SignalGroup.of(("a", "b", "c"), "1"))
    y = np.array([1.0, 5.0, -1.0])
    with pytest.raises(ScenarioError, match="GaussianNoise has no generator.*reseed"):
        sensors(0.0, y)
    g.reseed(np.random.SeedSequence(3))
    noise = np.random.default_rng(np.random.SeedSequence(3)).standard_normal(2) * [2.0, 0.1]
    assert np.array_equal(sensors(0.0, y), [1.0 + noise[0], 5.0, -1.0 + noise[1]])
    every = GaussianNoise(np.array([1.0, 1.0]))
    every.reseed(np.random.SeedSequence(3))
    y2 = np.zeros(2)
    every.add(y2, None)
    assert np.array_equal(y2, np.random.default_rng(np.random.SeedSequence(3)).standard_normal(2))


def test_a_channel_the_plant_lacks_is_refused_naming_it_and_the_valid_ones():
    y = SignalGroup.of(("a", "b"), "1")
    with pytest.raises(ScenarioError, match="^sensor noise: no plant measurement named 'c'; "
                                            "valid: a, b$"):
        Sensors(GaussianNoise(np.ones(1), channels=("c",))).bind(y)
    with pytest.raises(ScenarioError, match="sensor fault: no plant measurement named 'z'"):
        Sensors(faults=[SensorDrift("z", 0.0, 1.0)]).bind(y)
    with pytest.raises(ScenarioError, match="actuator fault: no plant input named 'u9'"):
        Actuators(faults=[Stuck("u9", 0.0)]).bind(SignalGroup.of(("u1",), "N"))


def test_faults_act_on_their_channel_from_their_time():
    x = np.array([1.0, 2.0])
    AdditiveBias("b", 1.0, 0.5, 2.0).apply(1.0, x, 1)
    assert np.array_equal(x, [1.0, 2.5])
    AdditiveBias("b", 1.0, 0.5, 2.0).apply(2.0, x, 1)             # t1 excluded
    assert np.array_equal(x, [1.0, 2.5])
    b = AdditiveBias("a", 1.0, -3.0, 2.0)
    assert (b.value_at(0.99), b.value_at(1.0), b.value_at(2.0)) == (0.0, -3.0, 0.0)
    LossOfEffectiveness("a", 1.0, 0.25).apply(1.0, x, 0)
    assert x[0] == 0.25
    with pytest.raises(ScenarioError, match=r"factor must be in \[0, 1\], got 1.5"):
        LossOfEffectiveness("a", 0.0, 1.5)
    drift = np.array([0.0, 0.0])
    SensorDrift("b", 2.0, 0.5).apply(4.0, drift, 1)
    SensorDrift("b", 2.0, 0.5).apply(1.0, drift, 1)
    assert np.array_equal(drift, [0.0, 1.0])
    stuck = Stuck("a", 1.0)
    u = np.array([3.0])
    stuck.apply(0.5, u, 0)
    assert u[0] == 3.0
    stuck.apply(1.0, u, 0)
    u[0] = 7.0
    stuck.apply(1.5, u, 0)
    assert u[0] == 3.0                                         # held at its value at t0
    stuck.reset()
    stuck.apply(2.0, u, 0)
    assert u[0] == 3.0 and Stuck("a", 0.0, 9.0)._held is None
    v = np.array([1.0])
    Stuck("a", 0.0, 9.0).apply(0.0, v, 0)
    assert v[0] == 9.0


def test_actuators_saturate_then_apply_faults_and_sensors_add_noise_then_faults():
    sat = Saturation(np.array([-1.0, -1.0]), np.array([1.0, 2.0]))
    act = Actuators(sat, [AdditiveBias("u1", 0.0, 0.5)])
    act.bind(SignalGroup.of(("u1", "u2"), "1"))
    u = np.array([3, -5])                                   # ints are converted
    out = act(0.0, u)
    assert np.array_equal(out, [1.5, -1.0]) and np.array_equal(u, [3, -5]) and act.active
    assert not Actuators().active and Actuators(faults=[AdditiveBias("u1", 0, 1)]).active
    with pytest.raises(ScenarioError, match="Saturation lower"):
        Saturation(np.array([1.0]), np.array([0.0]))
    s = Sensors(faults=[SensorDrift("a", 0.0, 1.0)])
    s.bind(SignalGroup.of(("a", "b"), "1"))
    y = np.array([1.0, 1.0])
    assert np.array_equal(s(2.0, y), [3.0, 1.0]) and np.array_equal(y, [1.0, 1.0])
    assert s.active and not Sensors().active


def test_messages_name_the_setting_and_defaults_are_zero_phase_and_offset():
    for kwargs, name in (({"amplitude": (np.nan,)}, "amplitude"), ({"omega": (np.inf,)}, "omega"),
                         ({"offset": (np.nan,)}, "offset")):
        args = {"amplitude": (1.0,), "omega": (1.0,), **kwargs}
        with pytest.raises(ScenarioError, match=rf"^{name} must be finite"):
            Sinusoid(("a",), args["amplitude"], args["omega"], offset=kwargs.get("offset", ()))
    with pytest.raises(ScenarioError, match=r"^std must be finite"):
        SampledNoise(("a",), (np.nan,), 0.1)
    with pytest.raises(ScenarioError, match=r"^omega must be finite"):
        SineWave(("a",), (1.0,), (np.nan,))
    s = Sinusoid(("a",), (2.0,), (3.0,))
    assert s(0.5)[0, 0] == 2.0 * np.sin(3.0 * 0.5)           # no phase, no offset
    assert s(0.0)[0, 0] == 0.0


def test_integer_values_become_floats_and_shapes_are_the_channels():
    class IntRef:
        names = ("x",)

        def __call__(self, t: float) -> np.ndarray:
            return np.array([[1], [0]])
    assert sample_reference(IntRef(), np.arange(2.0)).dtype == float
    assert Pulse(("a",), (2,), 0.0, 1.0)(0.5).dtype == float
    assert TimeFunction(("a", "b"), lambda t: [[1.0], [2.0]])(0.0).shape == (2,)
    drift = Sensors(faults=[SensorDrift("a", 0.0, 0.5)])
    drift.bind(SignalGroup.of(("a", "b"), "1"))
    assert drift(1.0, np.array([1, 1])).tolist() == [1.5, 1.0]
    from obs_mujoco.signals import Trajectory
    assert Trajectory(("x",), lambda t: np.array([[t]]))(2.5)[0, 0] == 2.5


def test_exact_error_messages_of_unseeded_noise_and_a_generator_given_at_construction():
    with pytest.raises(ScenarioError, match=r"^GaussianNoise has no generator: the run's seed was "
                                            r"not spawned to it \(reseed\)$"):
        GaussianNoise(np.array([1.0])).add(np.zeros(1), None)
    with pytest.raises(ScenarioError, match=r"^SampledNoise has no generator: the run's seed was "
                                            r"not spawned to it \(reseed\)$"):
        SampledNoise(("a",), (1.0,), 0.1)(0.0)
    given = SampledNoise(("a",), (1.0,), 0.1, rng=np.random.default_rng(5))
    assert given(0.0)[0] == np.random.default_rng(5).standard_normal(1)[0]


def test_limits_and_factors_at_their_boundaries_are_accepted():
    LossOfEffectiveness("u", 0.0, 0.0)
    LossOfEffectiveness("u", 0.0, 1.0)
    u = np.array([5.0])
    Saturation(np.array([1.0]), np.array([1.0])).apply(u)
    assert u[0] == 1.0


def test_unbound_faults_say_how_to_bind_them():
    with pytest.raises(ScenarioError, match="faults are not bound to the plant's signals"):
        Actuators(faults=[AdditiveBias("u1", 0.0, 1.0)])(0.0, np.zeros(1))
    with pytest.raises(ScenarioError, match="faults are not bound to the plant's signals"):
        Sensors(faults=[SensorDrift("a", 0.0, 1.0)])(0.0, np.zeros(1))
