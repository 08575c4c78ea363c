import numpy as np
import pytest
from scipy.linalg import expm

from obs_mujoco.errors import ModelError, SimulationDiverged
from obs_mujoco.plants import ForceChannel, MujocoPlant, OdePlant, PlantSpec, SignalGroup
from obs_mujoco.signals import Zero

SPEC = PlantSpec(SignalGroup.of(("u",), "N"), SignalGroup.of((), "N"),
                 SignalGroup.of(("x", "v"), "SI"), SignalGroup.of(("x", "v"), "SI"))
NO_W = Zero(())


def oscillator(step):
    A = np.array([[0.0, 1.0], [-4.0, -0.4]])
    rhs = lambda t, x, u, w: A @ x + np.array([0.0, u[0]])
    return A, OdePlant(SPEC, rhs, lambda t, x, u: x.copy(), np.array([1.0, 0.0]), step)


def test_ode_rk4_matches_the_exact_zoh_solution():
    A, plant = oscillator(1e-3)
    plant.reset()
    Ts, u = 0.05, 0.7
    x = np.array([1.0, 0.0])
    # exact discretisation with the input held: augmented matrix exponential
    M = np.zeros((3, 3)); M[:2, :2] = A; M[1, 2] = 1.0
    E = expm(M * Ts)
    for _ in range(40):
        plant.advance(np.array([u]), NO_W, Ts)
        x = E[:2, :2] @ x + E[:2, 2] * u
    np.testing.assert_allclose(plant.state, x, atol=1e-12)
    assert plant.time == pytest.approx(2.0)


def test_ode_input_is_held_exactly():
    spec = PlantSpec(SignalGroup.of(("u",), "1"), SignalGroup.of((), "1"),
                     SignalGroup.of(("x",), "1"), SignalGroup.of(("x",), "1"))
    plant = OdePlant(spec, lambda t, x, u, w: u.copy(), lambda t, x, u: x.copy(), [0.0], 0.01)
    plant.advance(np.array([0.3]), NO_W, 0.1)
    assert plant.state[0] == pytest.approx(0.03, abs=1e-15)


def test_ode_step_must_divide_the_period():
    _, plant = oscillator(1e-3)
    with pytest.raises(ModelError, match=r"does not divide the control period Ts=0.0015"):
        plant.advance(np.array([0.0]), NO_W, 0.0015)
    with pytest.raises(ModelError, match="Ts must be > 0"):
        plant.advance(np.array([0.0]), NO_W, 0.0)


def test_ode_rejects_wrong_input_shape():
    _, plant = oscillator(1e-3)
    with pytest.raises(ModelError, match=r"expects \(1,\) for u"):
        plant.advance(np.zeros(2), NO_W, 0.01)


HINGE = """<mujoco><option timestep="0.001" gravity="0 0 0"/>
<worldbody><body name="arm"><joint name="j" type="hinge" axis="0 0 1"/>
<inertial pos="0 0 0" mass="1" diaginertia="0.5 0.5 0.5"/></body></worldbody>
<actuator><motor name="m" joint="j"/></actuator>
<sensor><jointpos name="p" joint="j"/><jointvel name="v" joint="j"/></sensor></mujoco>"""


def test_mujoco_sensors_read_the_reached_state_and_w_enters_qfrc():
    for integrator in ("Euler", "RK4", "implicitfast"):
        xml = HINGE.replace('gravity="0 0 0"', f'gravity="0 0 0" integrator="{integrator}"')
        plant = MujocoPlant("hinge", xml=xml,
                            disturbances=[ForceChannel("tau_d", "qfrc:j", "N*m")])
        plant.reset()
        w = lambda t: np.array([0.5])
        plant.advance(np.array([1.0]), w, 0.01)  # (1 + 0.5) / 0.5 = 3 rad/s^2
        y = plant.measure()
        np.testing.assert_allclose(y, plant.state, atol=0)  # sensors at the reached state
        assert y[1] == pytest.approx(3.0 * 0.01, rel=1e-9)
        assert plant.time == pytest.approx(0.01)


def test_mujoco_xfrc_channel_pushes_a_body():
    plant = MujocoPlant("hinge", xml=HINGE,
                        disturbances=[ForceChannel("tz", "xfrc:arm:tz", "N*m")])
    plant.advance(np.array([0.0]), lambda t: np.array([2.0]), 0.01)
    assert plant.measure()[1] == pytest.approx(4.0 * 0.01, rel=1e-9)


def test_mujoco_physics_step_must_divide_the_period():
    plant = MujocoPlant("hinge", xml=HINGE)
    with pytest.raises(ModelError, match="physics_dt=0.001 does not divide"):
        plant.advance(np.array([0.0]), NO_W, 0.0025)


def test_mujoco_names_are_checked_with_the_file():
    with pytest.raises(ModelError, match="hinge: no actuator named 'nope'"):
        MujocoPlant("hinge", xml=HINGE, actuators=["nope"])
    with pytest.raises(ModelError, match="target 'force:j'"):
        MujocoPlant("hinge", xml=HINGE, disturbances=[ForceChannel("a", "force:j", "N")])


def test_malformed_and_missing_mjcf_name_the_file(tmp_path):
    bad = tmp_path / "broken.xml"
    bad.write_text("<mujoco><worldbody><body></mujoco>")
    with pytest.raises(ModelError, match=f"malformed MJCF file {bad}"):
        MujocoPlant(bad)
    with pytest.raises(ModelError, match="MJCF file not found: .*nope.xml"):
        MujocoPlant("nope.xml")


def test_mujoco_warnings_stop_as_divergence():
    plant = MujocoPlant("hinge", xml=HINGE, disturbances=[ForceChannel("d", "qfrc:j", "N*m")])
    with pytest.raises(SimulationDiverged, match=r"t=0.01 s \(MuJoCo warning mjWARN_BADCTRL"):
        plant.advance(np.array([1e300]), lambda t: np.zeros(1), 0.01)
    plant.reset()
    with pytest.raises(SimulationDiverged, match="mjWARN_BADQACC in hinge"):
        plant.advance(np.array([0.0]), lambda t: np.array([1e300]), 0.01)


def test_named_parameter_accessors_validate():
    plant = MujocoPlant("hinge", xml=HINGE)
    plant.set_body_mass("arm", 2.0)
    assert plant.body_mass("arm") == 2.0
    assert plant.model.body_inertia[plant.body_id("arm")][2] == pytest.approx(1.0)
    with pytest.raises(ModelError, match="mass of body 'arm' must be > 0, got -1"):
        plant.set_body_mass("arm", -1.0)
    with pytest.raises(ModelError, match="no body named 'hand'"):
        plant.set_body_mass("hand", 1.0)
    with pytest.raises(ModelError, match="damping of joint 'j' must be >= 0"):
        plant.set_joint_damping("j", -0.1)
