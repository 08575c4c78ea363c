"""Exact answers of the sampled-data loop on a scalar plant x' = u + w: what each sample records
(state before the step, sensed y, commanded and applied u, w at t_k, the reference rows), the
order of controller, monitor, actuators and plant, the last sample, every divergence reason, the
size limit, and the naming of references, monitor signals and ground truth."""
from __future__ import annotations

import math

import numpy as np
import pytest

from controllers.base import Controller, Observer
from obs_mujoco import simulate
from obs_mujoco.errors import ModelError, ScenarioError, SimulationDiverged
from obs_mujoco.loop import _reference_arrays, preflight, seed_random_elements, stream
from obs_mujoco.plants import OdePlant, PlantSpec, SignalGroup
from obs_mujoco.rig import Rig
from obs_mujoco.signals import (Actuators, Constant, GaussianNoise, Saturation, Sensors,
                                TimeFunction)

TS = 0.1


def plant(x0: float = 1.0, truth=None) -> OdePlant:
    spec = PlantSpec(u=SignalGroup.of(("u",), "N"), w=SignalGroup.of(("w",), "N"),
                     y=SignalGroup.of(("y",), "m"), state=SignalGroup.of(("x",), "m"),
                     truth=SignalGroup.of(("twice",), "m") if truth else SignalGroup((), ()))
    return OdePlant(spec, lambda t, x, u, w: u + w, lambda t, x, u: 10 * x, [x0], TS,
                    truth=truth)


class Ramp:
    """r = [t, 1] with its derivative row."""

    names = ("p",)

    def __call__(self, t: float) -> np.ndarray:
        return np.array([[t], [1.0]])


class Log(Controller):
    """u_k = 1 + k; records what it is given."""

    reads, commands = ("y",), ("u",)
    signal_units = {"k": "1", "pair": "m"}

    def __init__(self, out=None) -> None:
        self.seen, self.out = [], out

    def reset(self, t0, y0, r0):
        self.seen.append(("reset", t0, float(y0[0]), r0.tolist()))
        self.k = 0

    def __call__(self, t, y, r):
        assert y.shape == (1,), y.shape
        self.seen.append((round(t, 12), float(y[0]), r.tolist()))
        self.k += 1
        return np.array([float(self.k)]) if self.out is None else self.out(t)

    def signals(self):
        return {"k": float(self.k), "pair": np.array([self.k, -self.k])}


class Monitor(Observer):
    name, reads, reads_u = "mon", ("y",), ("u",)
    signal_units = {"last_u": "N"}

    def __init__(self) -> None:
        self.seen = []

    def reset(self, t0, y0):
        assert t0 == 0.0
        self.seen.append(("reset", float(y0[0])))

    def estimates(self):
        return {}

    def update(self, t, y, u):
        self.seen.append((round(t, 12), float(y[0]), float(u[0])))
        self.u = float(u[0])

    def signals(self):
        return {"last_u": self.u, "bare": 1.0}


def rig(**kw) -> Rig:
    args = dict(plant=plant(), Ts=TS, horizon=0.3, reference=Ramp(),
                disturbance=TimeFunction(("w",), lambda t: np.array([2.0 * t])))
    return Rig(**(args | kw))


def test_each_sample_records_the_state_before_its_step_and_the_held_input():
    ctrl, mon = Log(), Monitor()
    run = simulate(rig(), ctrl, monitors=[mon])
    np.testing.assert_allclose(run.t, [0.0, 0.1, 0.2, 0.3])
    # x' = u + 2t, u_k = k + 1 held: x_{k+1} = x_k + 0.1 u_k + (t_{k+1}^2 - t_k^2)
    x = [1.0]
    for k in range(3):
        x.append(x[-1] + TS * (k + 1) + ((k + 1) ** 2 - k ** 2) * TS ** 2)
    np.testing.assert_allclose(run["state/x"], x, rtol=1e-12)
    np.testing.assert_allclose(run["y/y"], 10 * np.array(x), rtol=1e-12)
    np.testing.assert_array_equal(run["u/u"], [1.0, 2.0, 3.0, 4.0])
    np.testing.assert_allclose(run["w/w"], [0.0, 0.2, 0.4, 0.6], atol=1e-15)
    np.testing.assert_allclose(run["r/p"], run.t)
    np.testing.assert_array_equal(run["r/p_d1"], [1.0] * 4)
    assert ctrl.seen[0] == ("reset", 0.0, 10.0, [[0.0], [1.0]])
    assert [s[0] for s in ctrl.seen[1:]] == [0.0, 0.1, 0.2, 0.3]
    np.testing.assert_allclose([s[1] for s in ctrl.seen[1:]], run["y/y"], rtol=1e-15)
    assert mon.seen[0] == ("reset", 10.0)
    assert [(s[0], s[2]) for s in mon.seen[1:]] == [(0.0, 1.0), (0.1, 2.0), (0.2, 3.0),
                                                     (0.3, 4.0)]
    np.testing.assert_array_equal(run["signals/k"], [1.0, 2.0, 3.0, 4.0])
    np.testing.assert_array_equal(run["signals/pair"], [[1, -1], [2, -2], [3, -3], [4, -4]])
    np.testing.assert_array_equal(run["signals/mon.last_u"], [1.0, 2.0, 3.0, 4.0])
    assert run.units["signals"]["mon.last_u"] == "N" and "mon.bare" not in run.units["signals"]
    assert run.units["signals"]["k"] == "1" and run.units["state"] == {"x": "m"}
    assert run.units["u"] == {"u": "N"} and run.units["y"] == {"y": "m"}
    assert run.units["w"] == {"w": "N"}
    assert run.meta["Ts"] == TS and run.meta["horizon"] == 0.3 and run.meta["diverged_at"] is None
    assert run.meta["seed"] == 0
    assert not any(k.startswith("u_applied") for k in run.arrays["signals"])


def test_the_plant_is_not_advanced_after_the_last_sample():
    r = rig()
    simulate(r, Log())
    assert r.plant.time == pytest.approx(0.3)


def test_actuators_act_between_the_command_and_the_plant():
    r = rig(actuators=Actuators(Saturation(np.array([-1.0]), np.array([2.5]))))
    run = simulate(r, Log())
    np.testing.assert_array_equal(run["u/u"], [1.0, 2.0, 3.0, 4.0])
    np.testing.assert_array_equal(run["signals/u_applied.u"], [1.0, 2.0, 2.5, 2.5])
    x3 = 1.0 + TS * (1 + 2 + 2.5) + 9 * TS ** 2
    assert run["state/x"][-1] == pytest.approx(x3, rel=1e-12)


def test_sensors_act_on_every_measurement_including_the_first():
    noise = GaussianNoise(np.array([0.5]))
    r = rig(sensors=Sensors(noise=noise))
    ctrl = Log()
    run = simulate(r, ctrl, seed=3)
    assert ctrl.seen[0][2] == pytest.approx(run["y/y"][0])
    assert run["y/y"][0] != 10.0 and abs(run["y/y"][0] - 10.0) < 5.0
    assert np.all(run["y/y"] != 10 * run["state/x"])          # every sample is noisy


def test_a_non_finite_command_stops_at_its_sample():
    r = rig(horizon=1.0)
    out = lambda t: np.array([np.nan if t >= 0.25 else 1.0])  # noqa: E731
    with pytest.raises(SimulationDiverged, match="controller output is not finite") as e:
        simulate(r, Log(out))
    run = e.value.run
    assert e.value.time == pytest.approx(0.3) and len(run.t) == 4
    assert math.isnan(run["u/u"][-1]) and run.meta["diverged_at"] == pytest.approx(0.3)
    assert all(len(a) == 4 for g in run.arrays.values() for a in g.values())
    assert "s (controller output is not finite); state: x=" in run.meta["divergence"]
    assert run.meta["diverged_state"] == {"x": pytest.approx(run["state/x"][-1])}


def test_a_state_beyond_its_bound_stops_at_the_next_sample():
    r = rig(horizon=1.0, state_bound=1.25)
    run = simulate(r, Log(), raise_on_divergence=False)
    # x1 = 1.11, x2 = 1.34 > 1.25: the run holds samples 0..1 and stops at t = 0.2
    assert run.meta["diverged_at"] == pytest.approx(0.2) and len(run.t) == 2
    assert "|state| exceeds the bound 1.25" in run.meta["divergence"]
    assert simulate(rig(horizon=1.0, state_bound=1e9), Log()).meta["diverged_at"] is None
    free = simulate(rig(horizon=0.3), Log())
    at = float(np.abs(free["state/x"]).max())
    assert simulate(rig(horizon=0.3, state_bound=at), Log()).meta["diverged_at"] is None


def test_a_state_that_turns_nan_is_named_so():
    p = OdePlant(plant().spec, lambda t, x, u, w: np.array([np.nan if t > 0.15 else 0.0]),
                 lambda t, x, u: x, [1.0], TS)
    run = simulate(rig(plant=p, horizon=1.0), Log(), monitors=[Monitor()],
                   raise_on_divergence=False)
    assert "s (state is not finite); state: x=nan" in run.meta["divergence"]
    assert all(len(a) == len(run.t) for g in run.arrays.values() for a in g.values())
    assert run.meta["diverged_at"] == pytest.approx(0.2)


def test_progress_is_reported_from_zero_to_one():
    """Every n // 100 samples (201 samples: every second), k / (n - 1), then 1.0; a run of one
    sample reports 1.0."""
    seen = []
    simulate(rig(horizon=20.0), Log(), progress=seen.append)
    assert seen == pytest.approx([k / 200 for k in range(0, 201, 2)] + [1.0])
    one = []
    simulate(rig(horizon=0.01), Log(), progress=one.append)
    assert one == [1.0, 1.0]


def test_disturbance_and_reference_shapes_are_checked():
    bad_w = rig(disturbance=TimeFunction(("a", "b"), lambda t: np.zeros(2)))
    with pytest.raises(ScenarioError, match=r"^disturbance gives shape \(2,\), the plant's w "
                                            r"channels \(w\) need \(1,\)$"):
        simulate(bad_w, Log())
    two = OdePlant(PlantSpec(SignalGroup.of(("u",), "N"), SignalGroup.of(("a", "b"), "N"),
                             SignalGroup.of(("y",), "m"), SignalGroup.of(("x",), "m")),
                   lambda t, x, u, w: u, lambda t, x, u: x, [0.0], TS)
    with pytest.raises(ScenarioError, match=r"channels \(a, b\) need \(2,\)$"):
        simulate(rig(plant=two, disturbance=TimeFunction(("w",), lambda t: np.zeros(1))), Log())
    none = OdePlant(PlantSpec(SignalGroup.of(("u",), "N"), SignalGroup((), ()),
                              SignalGroup.of(("y",), "m"), SignalGroup.of(("x",), "m")),
                    lambda t, x, u, w: u, lambda t, x, u: x, [0.0], TS)
    with pytest.raises(ScenarioError, match=r"channels \(none\) need \(0,\)$"):
        simulate(rig(plant=none), Log())

    class Growing:
        names = ("p",)

        def __call__(self, t):
            return np.zeros((1, 1)) if t == 0 else np.zeros((2, 1))

        def sample(self, t):
            return np.zeros((len(t), 2, 1))
    with pytest.raises(ScenarioError, match=r"^reference gives shape \(2, 1\) when sampled, "
                                            r"\(1, 1\) at t = 0$"):
        simulate(rig(reference=Growing()), Log())


def test_preflight_refuses_a_run_larger_than_the_limit(monkeypatch):
    r = rig(horizon=1000.0)
    assert preflight(r, np.zeros((2, 1))) == 10001
    monkeypatch.setenv("OBS_MUJOCO_MAX_RUN_BYTES", "1000000")
    with pytest.raises(ScenarioError, match=r"^horizon 1000 s at a control period of 0.1 s is "
                                            r"1e\+04 samples, about 0.00156 GiB of arrays; the "
                                            r"limit is 0.000931 GiB: shorten --duration$"):
        preflight(r, np.zeros((2, 1)))
    monkeypatch.setenv("OBS_MUJOCO_MAX_RUN_BYTES", str(3.0 * 8 * 10001 * 7))
    assert preflight(r, np.zeros((2, 1))) == 10001               # exactly at the limit


def test_reference_arrays_name_value_and_derivatives():
    R = np.arange(12.0).reshape(2, 3, 2)
    out = _reference_arrays(("a", "b"), R)
    assert list(out) == ["a", "a_d1", "a_d2", "b", "b_d1", "b_d2"]
    np.testing.assert_array_equal(out["b_d2"], R[:, 2, 1])
    out2 = _reference_arrays(("a",), np.array([[1.0], [2.0]]))
    assert list(out2) == ["a"] and out2["a"].tolist() == [1.0, 2.0]
    view = _reference_arrays(("a", "b"), R, copy=False)
    assert np.shares_memory(view["a"], R) and not np.shares_memory(out["a"], R)


def test_a_monitor_clashing_with_a_controller_signal_is_refused():
    class Clash(Log):
        def signals(self):
            return {"mon.last_u": 0.0}
    with pytest.raises(ModelError, match=r"^monitor 'mon' records signal 'mon.last_u', which the "
                                         r"controller records too: rename the monitor$"):
        simulate(rig(), Clash(), monitors=[Monitor()])


def test_ground_truth_of_the_plant_and_of_the_rig():
    twice = lambda t, X, U, W: {"twice": 2 * X[:, 0]}  # noqa: E731
    r = rig(plant=plant(truth=twice), truth={"clock": lambda t: 3 * t})
    run = simulate(r, Log())
    np.testing.assert_allclose(run["signals/truth.twice"], 2 * run["state/x"])
    np.testing.assert_allclose(run["signals/truth.clock"], 3 * run.t)
    assert run.units["signals"]["truth.twice"] == "m"
    wrong = rig(plant=plant(truth=lambda t, X, U, W: {"other": X[:, 0]}))
    with pytest.raises(ModelError, match=r"^plant ground truth gives \['other'\], its spec "
                                         r"declares \['twice'\]$"):
        simulate(wrong, Log())


def test_the_plant_truth_sees_the_applied_input():
    seen = {}

    def truth(t, X, U, W):
        seen["U"], seen["W"] = U.copy(), W.copy()
        return {"twice": 2 * X[:, 0]}
    r = rig(plant=plant(truth=truth), actuators=Actuators(Saturation(np.array([0.0]),
                                                                     np.array([2.0]))))
    simulate(r, Log())
    np.testing.assert_array_equal(seen["U"][:, 0], [1.0, 2.0, 2.0, 2.0])
    np.testing.assert_allclose(seen["W"][:, 0], [0.0, 0.2, 0.4, 0.6], atol=1e-15)


class Drawing:
    def __init__(self):
        self.seeds = []

    def reseed(self, seed):
        self.seeds.append(seed)


def test_each_random_element_draws_the_stream_of_its_role_whatever_else_is_there():
    """The controller's and a monitor's streams are the same with and without sensor noise, and
    every stream differs from the others (keyed by the role's name, not the position)."""
    noisy = rig(sensors=Sensors(noise=GaussianNoise(np.array([0.1]))))
    ctrl, mon, plain = Drawing(), Drawing(), object()
    root = seed_random_elements(noisy, 7, ctrl, (plain, mon))
    assert root.entropy == 7
    alone_ctrl, alone_mon = Drawing(), Drawing()
    seed_random_elements(rig(), 7, alone_ctrl, (plain, alone_mon))
    for a, b in ((ctrl, alone_ctrl), (mon, alone_mon)):
        assert a.seeds[0].spawn_key == b.seeds[0].spawn_key
        assert np.array_equal(a.seeds[0].generate_state(4), b.seeds[0].generate_state(4))
    assert mon.seeds[0].spawn_key == stream(root, "monitor.1.Drawing").spawn_key
    keys = {ctrl.seeds[0].spawn_key, mon.seeds[0].spawn_key,
            stream(root, "sensors.noise").spawn_key}
    assert len(keys) == 3
    given = np.random.SeedSequence(9)
    assert seed_random_elements(noisy, given) is given


def test_sensor_and_actuator_faults_see_the_sample_time():
    from obs_mujoco.signals import LossOfEffectiveness, SensorDrift
    r = rig(horizon=0.3, sensors=Sensors(faults=[SensorDrift("y", 0.0, 5.0)]),
            actuators=Actuators(faults=[LossOfEffectiveness("u", 0.15, 0.5)]))
    ctrl = Log()
    run = simulate(r, ctrl)
    np.testing.assert_allclose(run["y/y"], 10 * run["state/x"] + 5.0 * run.t, rtol=1e-12)
    np.testing.assert_array_equal(run["signals/u_applied.u"], [1.0, 2.0, 1.5, 2.0])
    assert ctrl.seen[0][2] == 10.0                             # y_0 drifted by 5 * 0


def test_preflight_counts_every_column(monkeypatch):
    """3 * 8 bytes * samples * columns, the inputs twice (commanded and applied), one column at
    least."""
    from types import SimpleNamespace
    spec = PlantSpec(SignalGroup.of(("u1", "u2", "u3"), "N"), SignalGroup((), ()),
                     SignalGroup((), ()), SignalGroup((), ()))
    fake = SimpleNamespace(plant=SimpleNamespace(spec=spec), horizon=0.9, Ts=0.1)
    bare = SimpleNamespace(plant=SimpleNamespace(spec=PlantSpec(*(SignalGroup((), ()),) * 4)),
                           horizon=0.9, Ts=0.1)
    for rig_, columns in ((fake, 6), (bare, 1)):
        monkeypatch.setenv("OBS_MUJOCO_MAX_RUN_BYTES", str(3.0 * 8 * 10 * columns))
        assert preflight(rig_, np.zeros(0)) == 10
        monkeypatch.setenv("OBS_MUJOCO_MAX_RUN_BYTES", str(3.0 * 8 * 10 * columns - 1))
        with pytest.raises(ScenarioError):
            preflight(rig_, np.zeros(0))


def test_an_assembled_run_is_a_copy_unless_asked_for_views():
    from obs_mujoco.loop import _assemble, _Record, _SignalRows
    r = rig()
    n = 3
    rec = _Record(X=np.zeros((n, 1)), Y=np.zeros((n, 1)), U=np.zeros((n, 1)), W=np.zeros((n, 1)),
                  R=np.zeros((n, 2, 1)), applied=None, signals=_SignalRows(n, {"k": 0.0}))
    t = np.arange(n) * TS
    copied = _assemble(r, Log(), [], t[:2], rec, 2)
    viewed = _assemble(r, Log(), [], t[:2], rec, 2, copy=False)
    rec.X[0], rec.R[0, 0, 0], rec.signals.data[0, 0] = 5.0, 6.0, 7.0
    assert copied["state/x"][0] == 0.0 and copied["r/p"][0] == 0.0
    assert copied["signals/k"][0] == 0.0 and len(copied["signals/k"]) == 2
    assert viewed["state/x"][0] == 5.0 and viewed["r/p"][0] == 6.0 and viewed["signals/k"][0] == 7.0
    assert copied.meta == {}


def test_a_controller_that_draws_random_numbers_gets_the_stream_of_its_role():
    class Drawer(Log):
        def reseed(self, seed):
            self.seed = seed
    class DrawingMonitor(Drawing, Observer):
        name, reads, reads_u = "d", ("y",), ("u",)

        def reset(self, t0, y0): ...
        def estimates(self): return {}
        def update(self, t, y, u): ...
        def signals(self): return {}

    ctrl, mon = Drawer(), DrawingMonitor()
    simulate(rig(), ctrl, seed=11, monitors=[mon])
    root = np.random.SeedSequence(11)
    assert ctrl.seed.spawn_key == stream(root, "controller").spawn_key
    assert mon.seeds[0].spawn_key == stream(root, "monitor.0.DrawingMonitor").spawn_key
    assert ctrl.seed.entropy == mon.seeds[0].entropy == 11


def test_progress_every_sample_of_a_short_run_and_a_two_sample_run():
    seen = []
    simulate(rig(horizon=5.0), Log(), progress=seen.append)      # 51 samples: every one
    assert seen == pytest.approx([k / 50 for k in range(51)] + [1.0])
    two = []
    simulate(rig(horizon=TS), Log(), progress=two.append)
    assert two == [0.0, 1.0, 1.0]


def test_a_controller_reading_one_of_two_outputs_gets_only_it():
    spec = PlantSpec(u=SignalGroup.of(("u",), "N"), w=SignalGroup.of(("w",), "N"),
                     y=SignalGroup.of(("y", "z"), "m"), state=SignalGroup.of(("x",), "m"))
    p = OdePlant(spec, lambda t, x, u, w: u + w, lambda t, x, u: np.array([10 * x[0], -x[0]]),
                 [1.0], TS)

    class ReadsZ(Log):
        reads = ("z",)
    ctrl = ReadsZ()
    run = simulate(rig(plant=p), ctrl)
    np.testing.assert_allclose([s[1] for s in ctrl.seen[1:]], run["y/z"])


def two_states(x0: list[float]) -> OdePlant:
    spec = PlantSpec(u=SignalGroup.of(("u",), "N"), w=SignalGroup.of(("w",), "N"),
                     y=SignalGroup.of(("y",), "m"), state=SignalGroup.of(("a", "b"), "m"))
    return OdePlant(spec, lambda t, x, u, w: np.zeros(2), lambda t, x, u: x[:1], x0, TS)


def test_the_bound_is_on_the_largest_entry_not_the_euclidean_norm():
    """|x| = 1.27 > 1 with both entries at 0.9: no divergence; one entry 1e-9 above: one."""
    assert simulate(rig(plant=two_states([0.9, -0.9]), state_bound=1.0),
                    Log()).meta["diverged_at"] is None
    run = simulate(rig(plant=two_states([0.9, 1.0 + 1e-9]), state_bound=1.0), Log(),
                   raise_on_divergence=False)
    assert run.meta["diverged_at"] == pytest.approx(0.1)
    assert simulate(rig(plant=two_states([0.9, 1.0]), state_bound=1.0),
                    Log()).meta["diverged_at"] is None                 # exactly at the bound


def test_a_huge_finite_command_is_not_called_non_finite():
    """u = 1e200 overflows u·u; the exact check then finds every entry finite."""
    run = simulate(rig(plant=two_states([0.0, 0.0])), Log(lambda t: np.array([1e200])))
    assert run.meta["diverged_at"] is None and np.all(run["u/u"] == 1e200)


def test_the_disturbance_is_sampled_once_per_sample_before_the_loop():
    """The record's w row k is w(t_k), computed before the first sample (in time order)."""
    calls = []

    def w(t):
        calls.append(t)
        return np.array([2.0 * t])
    run = simulate(rig(disturbance=TimeFunction(("w",), w)), Log())
    assert calls[:4] == pytest.approx([0.0, 0.1, 0.2, 0.3])
    np.testing.assert_array_equal(run["w/w"], 2.0 * run.t)
