"""Exact answers of the MuJoCo plant: names and SI units of every coordinate, sensor and
actuator, the three disturbance channels (a kinematic qpos channel integrates exactly), the
perturbation hooks, parameter setters, and the generated-model cache."""
from __future__ import annotations

import mujoco
import numpy as np
import pytest

from obs_mujoco.errors import ModelError
from obs_mujoco.plants import ForceChannel, MujocoPlant
from obs_mujoco.plants import mujoco_plant as mp
from obs_mujoco.plants.mujoco_plant import Perturbation, generated_mjcf, model_files

SCENE = """<mujoco><option timestep="0.001" gravity="0 0 0"/>
<worldbody>
  <body name="cart"><joint name="slider" type="slide" axis="1 0 0"/>
    <inertial pos="0 0 0" mass="2" diaginertia="0.1 0.1 0.1"/>
    <body name="pole"><joint name="hinge" type="hinge" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="1" diaginertia="0.5 0.5 0.5"/>
      <site name="tip" pos="1 0 0"/></body></body>
  <body name="ball" pos="0 2 0"><joint name="socket" type="ball"/>
    <inertial pos="0 0 0" mass="1" diaginertia="0.2 0.2 0.2"/></body>
  <body name="puck" pos="3 0 0"><freejoint name="free"/>
    <inertial pos="0 0 0" mass="0.5" diaginertia="0.01 0.01 0.01"/></body>
</worldbody>
<actuator><motor name="push" joint="slider"/><motor name="turn" joint="hinge"/>
  <motor name="spin" site="tip" gear="0 0 0 0 0 1"/></actuator>
<sensor><jointpos name="x" joint="slider"/><jointvel name="xd" joint="slider"/>
  <jointpos name="th" joint="hinge"/><jointvel name="thd" joint="hinge"/>
  <framepos name="tip_pos" objtype="site" objname="tip"/>
  <framequat name="tip_quat" objtype="site" objname="tip"/>
  <gyro name="gyro" site="tip"/><accelerometer name="acc" site="tip"/>
  <velocimeter name="vel" site="tip"/><actuatorfrc name="f_push" actuator="push"/>
  <framelinvel name="lin" objtype="site" objname="tip"/>
  <frameangvel name="ang" objtype="site" objname="tip"/>
  <force name="force" site="tip"/><torque name="torque" site="tip"/>
  <subtreecom name="com" body="cart"/></sensor></mujoco>"""


def plant(**kw) -> MujocoPlant:
    return MujocoPlant("scene", xml=SCENE, **kw)


def test_coordinates_sensors_and_actuators_are_named_with_si_units():
    p = plant()
    s = p.spec
    assert s.state.names == (
        "slider", "hinge", "socket_qw", "socket_qx", "socket_qy", "socket_qz",
        "free_x", "free_y", "free_z", "free_qw", "free_qx", "free_qy", "free_qz",
        "slider_dot", "hinge_dot", "socket_wx", "socket_wy", "socket_wz",
        "free_vx", "free_vy", "free_vz", "free_wx", "free_wy", "free_wz")
    assert s.state.units == ("m", "rad") + ("1",) * 4 + ("m",) * 3 + ("1",) * 4 + (
        "m/s", "rad/s") + ("rad/s",) * 3 + ("m/s",) * 3 + ("rad/s",) * 3
    assert s.u.names == ("push", "turn", "spin") and s.u.units == ("N*m", "N*m", "N")
    y = dict(zip(s.y.names, s.y.units))
    assert (y["x"], y["xd"], y["th"], y["thd"]) == ("m", "m/s", "rad", "rad/s")
    assert [n for n in s.y.names if n.startswith("tip_pos")] == ["tip_pos_0", "tip_pos_1",
                                                                 "tip_pos_2"]
    assert y["tip_pos_0"] == "m" and y["tip_quat_3"] == "1" and y["gyro_1"] == "rad/s"
    assert y["acc_2"] == "m/s^2" and y["vel_0"] == "m/s" and y["f_push"] == "N*m"
    assert y["lin_0"] == "m/s" and y["ang_0"] == "rad/s" and y["force_0"] == "N"
    assert y["torque_0"] == "N*m" and y["com_0"] == "SI"      # a sensor without a known unit
    assert len(s.y) == p.model.nsensordata
    sub = plant(sensors=["th", "tip_pos"], actuators=["turn"])
    assert sub.spec.y.names == ("th", "tip_pos_0", "tip_pos_1", "tip_pos_2")
    assert sub.spec.u.names == ("turn",) and sub.spec.w.names == () and sub.spec.truth.names == ()
    sub.advance(np.array([1.0]), lambda t: np.zeros(0), 0.002)
    assert sub.data.ctrl.tolist() == [0.0, 1.0, 0.0]           # the named actuator only
    np.testing.assert_array_equal(sub.measure(), sub.data.sensordata[[2, 4, 5, 6]])


def test_unnamed_joints_get_a_positional_name():
    p = MujocoPlant("anon", xml=SCENE.replace(' name="slider"', "").replace(
        'joint="slider"', 'joint="hinge"'))
    assert p.spec.state.names[0] == "joint0" and "joint0_dot" in p.spec.state.names


def test_kinematic_qpos_channel_integrates_q_dot_equals_v_plus_w():
    """q' = v + w with w(t) = t on a slider at rest: q(T) = T^2 / 2 exactly at the midpoint
    rule, over substeps of any integrator."""
    for integrator in ("Euler", "RK4"):
        xml = SCENE.replace('gravity="0 0 0"', f'gravity="0 0 0" integrator="{integrator}"')
        p = MujocoPlant("scene", xml=xml, disturbances=[ForceChannel("slip", "qpos:slider",
                                                                     "m/s")])
        p.advance(np.zeros(3), lambda t: np.array([t]), 0.01)
        assert p.state[0] == pytest.approx(0.01 ** 2 / 2, rel=1e-9)
        assert p.measure()[0] == pytest.approx(p.state[0])
        assert p.spec.w.names == ("slip",) and p.spec.w.units == ("m/s",)


def test_disturbance_channels_are_checked():
    with pytest.raises(ModelError, match=r"^disturbance 'd': component 'fw' not in fx, fy, fz, "
                                         r"tx, ty, tz$"):
        plant(disturbances=[ForceChannel("d", "xfrc:pole:fw", "N")])
    with pytest.raises(ModelError, match="^scene: no body named 'arm'$"):
        plant(disturbances=[ForceChannel("d", "xfrc:arm:fx", "N")])
    with pytest.raises(ModelError, match="^disturbance 'd': qpos: needs a hinge or slide$"):
        plant(disturbances=[ForceChannel("d", "qpos:socket", "rad/s")])
    with pytest.raises(ModelError, match="^scene: no joint named 'elbow'$"):
        plant(disturbances=[ForceChannel("d", "qfrc:elbow", "N")])
    with pytest.raises(ModelError, match="^scene: no sensor named 'lidar'$"):
        plant(sensors=["lidar"])


def test_xfrc_components_and_qfrc_enter_where_named():
    chans = [ForceChannel("fx", "xfrc:puck:fx", "N"), ForceChannel("tz", "xfrc:puck:tz", "N*m"),
             ForceChannel("tq", "qfrc:hinge", "N*m")]
    p = plant(disturbances=chans)
    p.advance(np.zeros(3), lambda t: np.array([0.5, 0.02, 1.0]), 0.001)
    b = p.body_id("puck")
    np.testing.assert_array_equal(p.data.xfrc_applied[b], [0.5, 0, 0, 0, 0, 0.02])
    assert p.data.qfrc_applied[1] == 1.0 and p.data.qfrc_applied[0] == 0.0
    v = p.state[p.model.nq:]
    assert v[5] == pytest.approx(0.5 / 0.5 * 0.001, rel=1e-9)     # free_vx = F/m dt
    assert v[10] == pytest.approx(0.02 / 0.01 * 0.001, rel=1e-9)  # free_wz = T/I dt


class Spring(Perturbation):
    """A spring on the hinge: qfrc += -k q, reported as its torque."""

    names, units = ("spring_tau",), ("N*m",)

    def __init__(self, k: float) -> None:
        self.k, self.calls = k, 0

    def bind(self, model):
        self.dof = int(model.jnt_dofadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT,
                                                           "hinge")])

    def apply(self, model, data, t):
        self.calls += 1
        data.qfrc_applied[self.dof] += -self.k * data.qpos[1]

    def truth(self, t, qpos, qvel):
        return {"spring_tau": -self.k * qpos[:, 1]}


def test_perturbations_act_every_substep_and_report_their_truth():
    s = Spring(8.0)
    p = plant(perturbations=[s], qpos0=[0, 0.1, 1, 0, 0, 0, 3, 0, 0, 1, 0, 0, 0])
    assert p.spec.truth.names == ("spring_tau",) and p.spec.truth.units == ("N*m",)
    p.advance(np.zeros(3), lambda t: np.zeros(0), 0.005)
    assert s.calls == 5
    # the force is not accumulated across substeps (cleared before each): it is -k q of the
    # last substep's start, not five times that
    assert p.data.qfrc_applied[1] == pytest.approx(-8.0 * p.data.qpos[1], rel=1e-3)
    X = np.tile(p.state, (3, 1))
    out = p.truth(np.zeros(3), X, np.zeros((3, 3)), np.zeros((3, 0)))
    np.testing.assert_allclose(out["spring_tau"], -8.0 * X[:, 1])
    assert p.state[1] < 0.1                                     # the spring pulled it back


def test_initial_state_and_physics_step():
    p = plant(qvel0=[1.0] + [0.0] * 10, physics_dt=0.0005)
    assert p.model.opt.timestep == 0.0005
    assert p.state[p.model.nq] == 1.0 and p.time == 0.0
    p.advance(np.zeros(3), lambda t: np.zeros(0), 0.001)
    assert p.time == pytest.approx(0.001) and p.state[0] == pytest.approx(0.001)
    p.reset()
    assert p.time == 0.0 and p.state[0] == 0.0
    with pytest.raises(ModelError, match="^scene: qpos0 needs 13 values and qvel0 11$"):
        plant(qpos0=[0.0])
    with pytest.raises(ModelError, match="^scene: qpos0 needs 13 values"):
        plant(qvel0=[0.0] * 12)
    for bad in (1e-8, np.nan, -1.0):
        with pytest.raises(ModelError, match=f"^physics_dt must be >= 1e-07 s, got {bad}$"):
            plant(physics_dt=bad)


def test_joint_parameter_setters_cover_every_dof_of_the_joint():
    p = plant()
    p.set_joint_damping("free", 0.3)
    np.testing.assert_array_equal(p.model.dof_damping[5:11], [0.3] * 6)
    assert p.model.dof_damping[4] == 0.0
    p.set_joint_frictionloss("socket", 0.2)
    np.testing.assert_array_equal(p.model.dof_frictionloss[2:5], [0.2] * 3)
    p.set_joint_damping("hinge", 0.0)
    assert p.model.dof_damping[1] == 0.0 and p.model.dof_damping[0] == 0.0
    with pytest.raises(ModelError, match=r"^scene: frictionloss of joint 'hinge' must be >= 0, "
                                         r"got nan$"):
        p.set_joint_frictionloss("hinge", np.nan)
    p.set_body_mass("pole", 3.0)
    np.testing.assert_allclose(p.model.body_inertia[p.body_id("pole")], [1.5] * 3)
    with pytest.raises(ModelError, match="must be > 0, got inf"):
        p.set_body_mass("pole", np.inf)


def test_as_slice():
    assert mp._as_slice(np.array([3, 4, 5])) == slice(3, 6)
    idx = np.array([3, 5])
    assert mp._as_slice(idx) is idx
    assert mp._as_slice(np.array([5, 4])).tolist() == [5, 4]
    empty = np.array([], dtype=int)
    assert mp._as_slice(empty) is empty


def test_generated_models_are_cached_by_content_and_rewritten_when_edited(tmp_path,
                                                                          monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    text = SCENE
    path = generated_mjcf("scene", text)
    assert path.parent == tmp_path / "obs_mujoco" / "mjcf"
    assert path.name == f"scene_{mp.sha256(text.encode())[:16]}.xml"
    assert path.read_text() == text and not list(path.parent.glob(".*partial"))
    path.write_text("edited")
    assert generated_mjcf("scene", text).read_text() == text
    assert generated_mjcf("x", text, committed="ch07_planar3r.xml") == \
        mp.ASSETS / "ch07_planar3r.xml"
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "h"))
    assert mp.cache_dir() == tmp_path / "h" / ".cache" / "obs_mujoco" / "mjcf"


def test_model_files_hash_the_model_and_its_includes(tmp_path):
    (tmp_path / "part.xml").write_text("<mujoco/>")
    main = tmp_path / "main.xml"
    main.write_text('<mujoco><include file="part.xml"/><include file="gone.xml"/></mujoco>')
    files = model_files(main)
    assert files == {str(main): mp.sha256(main.read_bytes()),
                     str(tmp_path / "part.xml"): mp.sha256(b"<mujoco/>")}
    assert mp.mjcf_path("ch07_planar3r.xml") == mp.ASSETS / "ch07_planar3r.xml"
    with pytest.raises(ModelError, match="^MJCF file not found: "):
        mp.mjcf_path(tmp_path / "none.xml")


def test_generated_text_errors_name_the_generator():
    with pytest.raises(ModelError, match="^malformed MJCF generated for gen: "):
        MujocoPlant("gen", xml="<mujoco><worldbody><body></worldbody></mujoco>")
    with pytest.raises(ModelError, match="^MJCF generated for gen: <geom> mass=-1"):
        MujocoPlant("gen", xml='<mujoco><worldbody><geom size="1" mass="-1"/></worldbody>'
                               '</mujoco>')


def test_the_warning_log_keeps_the_last_twenty_messages():
    before = list(mp.WARNING_LOG)
    try:
        for i in range(25):
            mp._on_warning(f"m{i}")
        assert mp.WARNING_LOG == [f"m{i}" for i in range(5, 25)]
    finally:
        mp.WARNING_LOG[:] = before


def test_a_relative_path_that_exists_is_used_as_given(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "local.xml").write_text(SCENE)
    assert mp.mjcf_path("local.xml") == mp.Path("local.xml")
    p = MujocoPlant("local.xml")
    assert p.model_files == model_files("local.xml") and len(p.model_files) == 1
    assert plant().model_files == {}                      # generated text has no files


def test_mujoco_refusals_name_the_file_or_generator(tmp_path):
    with pytest.raises(ModelError, match=r"^malformed MJCF generated for gen: "):
        MujocoPlant("gen", xml='<mujoco><worldbody><geom type="nosuch"/></worldbody></mujoco>')
    bad = tmp_path / "bad.xml"
    bad.write_text('<mujoco><worldbody><geom type="nosuch"/></worldbody></mujoco>')
    with pytest.raises(ModelError, match=f"^malformed MJCF file {bad}: "):
        MujocoPlant(bad)
    (tmp_path / "part.xml").write_text('<mujoco><include file="deep.xml"/></mujoco>')
    (tmp_path / "deep.xml").write_text('<mujoco><worldbody><geom size="1" mass="-1"/>'
                                       '</worldbody></mujoco>')
    main = tmp_path / "main.xml"
    main.write_text('<mujoco><include file="part.xml"/></mujoco>')
    with pytest.raises(ModelError, match=f"^MJCF file {tmp_path / 'deep.xml'}: <geom> mass=-1"):
        MujocoPlant(main)


def test_autoreset_is_disabled_without_losing_the_models_own_flags():
    xml = SCENE.replace('<option timestep="0.001" gravity="0 0 0"/>',
                        '<option timestep="0.001" gravity="0 0 0"><flag contact="disable"/>'
                        '</option>')
    p = MujocoPlant("flags", xml=xml, physics_dt=1e-7)
    flags = int(p.model.opt.disableflags)
    assert flags & int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
    assert flags & int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    assert p.model.opt.timestep == 1e-7


def test_a_warning_stops_the_run_with_mujocos_message():
    from obs_mujoco.errors import SimulationDiverged
    p = plant(actuators=["push"])
    with pytest.raises(SimulationDiverged) as e:
        p.advance(np.array([1e300]), lambda t: np.zeros(0), 0.001)
    assert mp.WARNING_LOG and mp.WARNING_LOG[-1].strip() in str(e.value)
    assert "mjWARN_BADCTRL in scene: " in str(e.value)


def test_no_actuators_and_no_sensors():
    p = plant(actuators=[], sensors=[])
    p.advance(np.zeros(0), lambda t: np.zeros(0), 0.002)
    assert p.measure().shape == (0,) and p.spec.u.names == () and p.spec.y.names == ()


def test_a_force_channel_and_a_force_perturbation_add_up():
    s = Spring(8.0)
    p = plant(disturbances=[ForceChannel("tq", "qfrc:hinge", "N*m")], perturbations=[s],
              qpos0=[0, 0.1, 1, 0, 0, 0, 3, 0, 0, 1, 0, 0, 0])
    p.advance(np.zeros(3), lambda t: np.array([2.0]), 0.001)
    assert p.data.qfrc_applied[1] == pytest.approx(2.0 - 8.0 * 0.1, rel=1e-12)


@pytest.mark.parametrize("integrator", ["Euler", "RK4", "implicitfast"])
def test_the_plant_steps_exactly_as_mj_step(integrator):
    xml = SCENE.replace('gravity="0 0 0"', f'gravity="0 0 -9.81" integrator="{integrator}"')
    p = MujocoPlant("scene", xml=xml, qvel0=[0.5, 1.0] + [0.0] * 9)
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    d.qvel[:2] = [0.5, 1.0]
    mujoco.mj_forward(m, d)
    for _ in range(3):
        p.advance(np.array([0.3, -0.2, 0.1]), lambda t: np.zeros(0), 0.005)
        d.ctrl[:] = [0.3, -0.2, 0.1]
        for _ in range(5):
            mujoco.mj_step(m, d)
    np.testing.assert_array_equal(p.state, np.concatenate([d.qpos, d.qvel]))
    # the position- and velocity-stage sensors are those of the state reached (the acceleration
    # stage ones, accelerometer, force and torque, are left from the last physics step)
    mujoco.mj_forward(m, d)
    stage = [i for s in range(m.nsensor) if m.sensor_needstage[s] != mujoco.mjtStage.mjSTAGE_ACC
             for i in range(m.sensor_adr[s], m.sensor_adr[s] + m.sensor_dim[s])]
    assert len(stage) > 20
    np.testing.assert_allclose(p.measure()[stage], d.sensordata[stage], rtol=0, atol=1e-12)


class Clock(Perturbation):
    """Records the model, time and data it is given; reports qpos and qvel widths."""

    names, units, adds_force = ("width",), ("1",), False

    def __init__(self) -> None:
        self.times, self.models = [], []

    def apply(self, model, data, t):
        self.times.append(t)
        self.models.append(model)

    def truth(self, t, qpos, qvel):
        return {"width": np.full(len(t), 100 * qpos.shape[1] + qvel.shape[1]) + t}


def test_perturbations_get_the_model_the_substep_time_and_split_arrays():
    c = Clock()
    p = plant(perturbations=[c])
    p.advance(np.zeros(3), lambda t: np.zeros(0), 0.003)
    np.testing.assert_allclose(c.times, [0.0, 0.001, 0.002], atol=1e-15)
    assert all(m is p.model for m in c.models)
    t = np.array([0.5, 1.5])
    out = p.truth(t, np.zeros((2, 13 + 11)), np.zeros((2, 3)), np.zeros((2, 0)))
    np.testing.assert_array_equal(out["width"], [100 * 13 + 11 + 0.5, 100 * 13 + 11 + 1.5])


def test_joint_setters_touch_only_the_joints_dofs_and_masses_scale_inertia():
    p = plant()
    p.set_joint_frictionloss("socket", 0.2)
    np.testing.assert_array_equal(p.model.dof_frictionloss, [0, 0, 0.2, 0.2, 0.2] + [0] * 6)
    p.set_joint_damping("hinge", 0.4)
    np.testing.assert_array_equal(p.model.dof_damping, [0, 0.4] + [0] * 9)
    with pytest.raises(ModelError, match="^scene: no joint named 'elbow'$"):
        p.set_joint_damping("elbow", 0.1)
    with pytest.raises(ModelError, match="^scene: no joint named 'elbow'$"):
        plant(disturbances=[ForceChannel("d", "qpos:elbow", "m/s")])
    p.set_body_mass("cart", 3.0)                              # from 2 kg: inertia x 1.5
    np.testing.assert_allclose(p.model.body_inertia[p.body_id("cart")], [0.15] * 3)
    with pytest.raises(ModelError, match="must be > 0, got 0"):
        p.set_body_mass("cart", 0.0)
    light = MujocoPlant("light", xml=SCENE.replace(
        '<site name="tip" pos="1 0 0"/>', '<site name="tip" pos="1 0 0"/><body name="tag"/>'))
    light.set_body_mass("tag", 0.5)                           # a massless body gets a mass
    assert light.body_mass("tag") == 0.5
    assert np.all(np.isfinite(light.model.body_inertia[light.body_id("tag")]))


def test_a_body_name_with_a_colon_takes_a_wrench():
    xml = SCENE.replace('name="puck"', 'name="robot:puck"')
    p = MujocoPlant("colon", xml=xml, disturbances=[ForceChannel("f", "xfrc:robot:puck:fx", "N")])
    p.advance(np.zeros(3), lambda t: np.array([1.0]), 0.001)
    assert p.data.xfrc_applied[p.body_id("robot:puck"), 0] == 1.0


def test_a_free_joints_setter_stops_at_its_six_dofs():
    xml = ('<mujoco><worldbody><body name="p"><freejoint name="f"/>'
           '<inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/></body>'
           '<body name="q"><joint name="h" type="hinge"/>'
           '<inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/></body></worldbody></mujoco>')
    p = MujocoPlant("order", xml=xml)
    p.set_joint_damping("f", 0.5)
    np.testing.assert_array_equal(p.model.dof_damping, [0.5] * 6 + [0.0])


def test_a_divergence_names_mujocos_last_message_or_none():
    from obs_mujoco.errors import SimulationDiverged
    saved = list(mp.WARNING_LOG)
    try:
        p = plant(actuators=["push"])
        mp.WARNING_LOG[:] = ["an older message"]
        with pytest.raises(SimulationDiverged) as e:
            p.advance(np.array([1e300]), lambda t: np.zeros(0), 0.001)
        assert "an older message" not in str(e.value) and mp.WARNING_LOG[-1].strip() in str(e.value)
        mujoco.set_mju_user_warning(lambda msg: None)           # a handler that keeps nothing
        mp.WARNING_LOG.clear()
        p.reset()
        with pytest.raises(SimulationDiverged, match=r"MuJoCo warning mjWARN_BADCTRL in scene\)"):
            p.advance(np.array([1e300]), lambda t: np.zeros(0), 0.001)
    finally:
        mujoco.set_mju_user_warning(mp._on_warning)
        mp.WARNING_LOG[:] = saved


def test_write_state_gives_the_state_into_a_row():
    p = plant(qpos0=[0.2, 0.1, 1, 0, 0, 0, 3, 0, 0, 1, 0, 0, 0], qvel0=[0.5, 1.0] + [0.0] * 9)
    p.advance(np.array([0.3, -0.2, 0.1]), lambda t: np.zeros(0), 0.003)
    X = np.full((2, len(p.spec.state)), np.nan)
    p.write_state(X[1])
    np.testing.assert_array_equal(X[1], p.state)
    assert np.isnan(X[0]).all() and X[1, 0] != 0.2


def test_a_zero_disturbance_skips_the_force_maps_exactly():
    """With Zero on the channels the plant leaves qfrc/xfrc_applied at the zeros of reset; a
    perturbation still acts and still starts each substep from cleared forces."""
    from obs_mujoco.signals import Zero
    channels = [ForceChannel("tq", "qfrc:hinge", "N*m"), ForceChannel("fx", "xfrc:pole:fx", "N")]
    q0 = [0, 0.1, 1, 0, 0, 0, 3, 0, 0, 1, 0, 0, 0]
    finals = []
    for perturbations in ((), (Spring(8.0),)):
        states = []
        for w in (Zero(("tq", "fx")), lambda t: np.zeros(2)):
            p = plant(disturbances=channels, perturbations=perturbations, qpos0=q0,
                      qvel0=[0.5, 1.0] + [0.0] * 9)
            for _ in range(3):
                p.advance(np.array([0.3, -0.2, 0.1]), w, 0.004)
            states.append(p.state)
        np.testing.assert_array_equal(states[0], states[1])
        finals.append(states[0])
    assert finals[1][1] < finals[0][1] - 1e-6                    # the spring pulled the hinge
