"""Controllers and observers are wired by the signal names they declare."""
import numpy as np
import pytest

from controllers.base import Controller, Observer
from obs_mujoco import Scenario, ScenarioError, run_scenario, registry, simulate
from obs_mujoco.errors import ModelError, SynthesisInfeasible
from obs_mujoco.plants import OdePlant, PlantSpec, SignalGroup
from obs_mujoco.rig import Rig
from obs_mujoco.signals import Constant
from obs_mujoco.wiring import wire_controller, wire_observer


class Reversed(Controller):
    """The inner controller with its output (and ``commands``) in reverse order."""

    def __init__(self, inner: Controller) -> None:
        self.inner = inner
        self.reads, self.commands = inner.reads, tuple(reversed(inner.commands))
        self.signal_units = inner.signal_units

    def reset(self, t0, y0, r0):
        self.inner.reset(t0, y0, r0)

    def __call__(self, t, y, r):
        return self.inner(t, y, r)[::-1]

    def signals(self):
        return self.inner.signals()


def demo_setup(**settings):
    return Scenario.make("demo.pendulum.ode", "computed_torque", {"duration": 0.5, **settings}).build()


def test_a_missing_measurement_is_named_with_the_available_ones():
    setup = demo_setup()
    setup.controller.reads = ("q1", "q9", "q1_dot", "q2_dot")
    with pytest.raises(ScenarioError, match=r"no plant measurement named 'q9'; valid: q1, q2, "
                                            r"q1_dot, q2_dot"):
        simulate(setup.rig, setup.controller)


def test_commands_must_cover_every_plant_input():
    setup = demo_setup()
    setup.controller.commands = ("tau1", "tau1")
    with pytest.raises(ScenarioError, match="missing tau2"):
        simulate(setup.rig, setup.controller)
    setup.controller.commands = ("tau1", "tau3")
    with pytest.raises(ScenarioError, match="no plant input named 'tau3'"):
        simulate(setup.rig, setup.controller)


def test_commands_in_another_order_are_put_in_the_plants_order():
    a = demo_setup(push=2.0)
    b = demo_setup(push=2.0)
    plain = simulate(a.rig, a.controller)
    swapped = simulate(b.rig, Reversed(b.controller))
    for name in ("tau1", "tau2"):
        assert np.array_equal(plain[f"u/{name}"], swapped[f"u/{name}"])
    assert np.array_equal(plain["state/q2"], swapped["state/q2"])


def test_a_controller_gets_its_measurements_in_its_declared_order():
    seen = []

    class Probe(Controller):
        reads, commands = ("q2_dot", "q1"), ("tau1", "tau2")

        def reset(self, t0, y0, r0):
            seen.append(y0.copy())

        def __call__(self, t, y, r):
            return np.zeros(2)

    setup = demo_setup()
    simulate(setup.rig, Probe())
    q1, q2_dot = -np.pi / 2, 0.0   # the demo's initial pose, at rest
    assert seen[0].tolist() == [q2_dot, q1]


def test_an_observer_reading_a_missing_input_is_refused():
    class Obs(Observer):
        name, reads, reads_u = "obs", ("q1",), ("force",)

        def reset(self, t0, y0): ...
        def estimates(self): return {}
        def update(self, t, y, u): ...
        def signals(self): return {}

    setup = demo_setup()
    with pytest.raises(ScenarioError, match="observer 'obs': no plant input named 'force'"):
        wire_observer(Obs(), setup.rig.plant.spec)


@pytest.mark.parametrize("name", sorted(registry()))
def test_every_registered_controller_and_monitor_resolves_and_records_what_it_reports(name):
    """Wired by name against its plant; over three samples, each row its writer filled equals
    its signals() (names, shapes, values)."""
    defn = registry()[name]
    for cdef in defn.controllers[:1] if name.startswith("ch06.a-") else defn.controllers:
        try:
            setup = Scenario(name, cdef.name).build()
        except SynthesisInfeasible:   # e.g. ch01's Theorem 1 at its defaults: tested there
            continue
        spec = setup.rig.plant.spec
        wire, _ = wire_controller(setup.controller, spec)
        assert set(setup.controller.commands) == set(spec.u.names)
        assert set(setup.controller.reads) <= set(spec.y.names)
        for m in setup.monitors:
            wire_observer(m, spec)
        setup.rig.horizon = 2 * setup.rig.Ts
        run = simulate(setup.rig, setup.controller, monitors=setup.monitors)
        assert len(run.t) == 3
        for key, value in setup.controller.signals().items():
            np.testing.assert_array_equal(run[f"signals/{key}"][-1], value,
                                          err_msg=f"{cdef.name}: {key}")
        for m in setup.monitors:
            for key, value in m.signals().items():
                np.testing.assert_array_equal(run[f"signals/{m.name}.{key}"][-1], value,
                                              err_msg=f"{m.name}: {key}")


def test_a_class_that_redefines_signals_must_redefine_a_direct_row_writer():
    from controllers.base import JointErrorTracking

    with pytest.raises(TypeError, match="Extra redefines signals"):
        class Extra(JointErrorTracking):
            def signals(self):
                return {"s": self._e, **super().signals()}

    class Flattened(Reversed):   # Reversed inherits the flattening writer: allowed
        def signals(self):
            return {"k": 1.0, "v": np.array([[2.0, 3.0]])}

    row = np.zeros(3)
    Flattened(demo_setup().controller).write_signals(row)
    assert row.tolist() == [1.0, 2.0, 3.0]


def test_plant_truth_must_be_what_its_spec_declares():
    spec = PlantSpec(u=SignalGroup.of(("u",), "1"), w=SignalGroup.of((), ""),
                     y=SignalGroup.of(("x",), "1"), state=SignalGroup.of(("x",), "1"),
                     truth=SignalGroup.of(("f",), "1"))
    plant = OdePlant(spec, lambda t, x, u, w: -x + u, lambda t, x, u: x.copy(), np.zeros(1), 0.01,
                     truth=lambda t, X, U, W: {"g": X[:, 0]})

    class Zero(Controller):
        reads, commands = ("x",), ("u",)
        def reset(self, t0, y0, r0): ...
        def __call__(self, t, y, r): return np.zeros(1)

    rig = Rig(plant=plant, Ts=0.01, horizon=0.05, reference=Constant(("r",), (0.0,)))
    with pytest.raises(ModelError, match=r"gives \['g'\], its spec declares \['f'\]"):
        simulate(rig, Zero())


def test_plant_side_perturbations_are_recorded_as_ground_truth():
    """ch07's Δn acts inside the MuJoCo plant and is recorded as truth.dn_applied = -Δn(q, q̇);
    ch05's drifting deck records the drift speed it imposes."""
    from obs_mujoco.chapters.ch07_manipulator.model import delta_n
    run = run_scenario(Scenario.make("ch07.mujoco", settings={"duration": 0.2}))
    q, v = run.stack("state", ["q1", "q2", "q3"]), run.stack("state", ["q1_dot", "q2_dot", "q3_dot"])
    expected = -np.array([delta_n(a, b) for a, b in zip(q, v)])
    assert np.array_equal(run["signals/truth.dn_applied"], expected)
    assert np.abs(expected).max() > 0.5
    off = run_scenario(Scenario.make("ch07.mujoco", settings={"duration": 0.2, "dn": False}))
    assert "truth.dn_applied" not in off.arrays["signals"]
    robot = run_scenario(Scenario.make("ch05.m1", settings={"duration": 0.2}))
    from obs_mujoco.chapters.ch05_mobile_robot.model import disturbance
    assert np.allclose(robot["signals/truth.d"], [0.05 * disturbance(t)[0] for t in robot.t],
                       rtol=0, atol=1e-15)
