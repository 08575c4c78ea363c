"""Exact answers of the rerun recording on synthetic runs: which series get an entity and which
are merged (and named) into another, component names, body poses against MuJoCo, every geometry
type, the ghost and paths, the kept samples, the blueprint's views, and the file's stores."""
from __future__ import annotations

import mujoco
import numpy as np
import pytest
import rerun as rr
import rerun.blueprint as rrb

from obs_mujoco.errors import ObsMujocoError
from obs_mujoco.plants import MujocoPlant
from obs_mujoco import recording as recmod
from obs_mujoco.recording import (blueprint, body_poses, component_names, rrd_contents,
                                  rrd_stores, series_entities, write_rrd)
from obs_mujoco.run import Run

T = np.linspace(0.0, 1.0, 11)


def run_of(arrays, units=None, meta=None) -> Run:
    return Run(T.copy(), arrays, units or {}, meta or {})


def test_component_names():
    assert component_names("s", 1) == ["s"]
    assert component_names("s", 3) == ["s1", "s2", "s3"]


def test_series_entities_merge_equal_columns_of_one_unit_and_name_both():
    """Tracked arrays come first and keep their entity; an equal column (same unit) of the same
    group, or a state, is merged into the entity listed first and named in its label; other
    groups, other units and vector components stay apart."""
    x = np.sin(T)
    run = run_of({"state": {"q": x.copy(), "v": np.cos(T)},
                  "y": {"q": x.copy(), "other": x.copy(), "scaled": 2 * x},
                  "u": {"tau": x.copy()},
                  "r": {"qd": x.copy(), "qd_d1": x.copy()},
                  "signals": {"e": np.column_stack([x, 3 * x]), "same": x.copy()}},
                 units={"state": {"q": "rad", "v": "rad/s"},
                        "y": {"q": "rad", "other": "rad", "scaled": "rad"},
                        "u": {"tau": "rad"}, "r": {"qd": "rad", "qd_d1": "rad"},
                        "signals": {"e": "rad", "same": "m"}},
                 meta={"tracking": [["y/q", "r/qd"]]})
    ent = series_entities(run)
    assert {e: lab for e, (lab, _, _) in ent.items()} == {
        "plots/y/q": "y/q = y/other = state/q [rad]",
        "plots/r/qd": "r/qd [rad]",
        "plots/y/scaled": "y/scaled [rad]",
        "plots/r/qd_d1": "r/qd_d1 [rad]",
        "plots/u/tau": "u/tau [rad]",
        "plots/signals/e/e1": "signals/e1 [rad]",
        "plots/signals/e/e2": "signals/e2 [rad]",
        "plots/signals/same": "signals/same [m]",
        "plots/state/v": "state/v [rad/s]"}
    assert list(ent)[:2] == ["plots/y/q", "plots/r/qd"]           # tracked first
    assert ent["plots/signals/e/e2"][1] == "signals/e"
    np.testing.assert_array_equal(ent["plots/signals/e/e2"][2], 3 * x)
    np.testing.assert_array_equal(ent["plots/y/q"][2], x)


def test_a_vector_keeps_its_components_after_one_is_merged():
    x = np.sin(T)
    run = run_of({"y": {"a": x.copy(), "v": np.column_stack([x, 2 * x, 3 * x])}})
    ent = series_entities(run)
    assert {e: lab for e, (lab, _, _) in ent.items()} == {
        "plots/y/a": "y/a = y/v1", "plots/y/v/v2": "y/v2", "plots/y/v/v3": "y/v3"}


def test_equal_digests_are_confirmed_sample_by_sample():
    """Columns are merged only when equal (a digest collision cannot merge them)."""
    a, b = np.sin(T), np.sin(T) + 1e-15 * (T > 0.5)
    run = run_of({"y": {"a": a, "b": b}}, {"y": {"a": "m", "b": "m"}})
    assert set(series_entities(run)) == {"plots/y/a", "plots/y/b"}


def test_unitless_series_have_bare_labels_and_panels_keep_their_entity():
    x = np.cos(T)
    run = run_of({"signals": {"a": x.copy(), "b": x.copy()}}, meta={"panels": ["signals/b"]})
    labels = {e: lab for e, (lab, _, _) in series_entities(run).items()}
    assert labels == {"plots/signals/b": "signals/b = signals/a"}      # the panel owns it
    merged = run_of({"signals": {"a": x.copy(), "b": x.copy()}})
    assert {e: lab for e, (lab, _, _) in series_entities(merged).items()} == {
        "plots/signals/a": "signals/a = signals/b"}


SCENE = """<mujoco><option timestep="0.01" gravity="0 0 0"/>
<worldbody><geom name="floor" type="plane" size="0 0 0.1"/>
  <geom name="post" type="box" size="0.1 0.2 0.3" pos="1 0 0"/>
  <body name="link"><joint name="j" type="hinge" axis="0 0 1"/>
    <geom name="cap" type="capsule" size="0.05 0.2" pos="0.2 0 0"/>
    <geom name="cyl" type="cylinder" size="0.05 0.1"/>
    <geom name="ball" type="sphere" size="0.07" pos="0.4 0 0"/>
    <geom name="egg" type="ellipsoid" size="0.05 0.06 0.07"/>
    <body name="tip" pos="0.5 0 0"><joint name="k" type="hinge" axis="0 0 1"/>
      <geom name="slab" type="box" size="0.05 0.02 0.01" rgba="1 0 0 1"/></body>
  </body></worldbody>
<actuator><motor name="m" joint="j"/></actuator></mujoco>"""


def scene_run(plant: MujocoPlant, n: int = 11) -> Run:
    t = np.linspace(0, 1, n)
    return Run(t, {"state": {"j": t.copy(), "k": -t, "j_vel": np.ones(n), "k_vel": -np.ones(n)},
                   "u": {"m": np.zeros(n)}, "r": {"jd": 0.5 * t},
                   "signals": {"px": np.cos(t), "py": np.sin(t)}},
               {"state": {"j": "rad", "k": "rad"}, "u": {"m": "N*m"}}, {})


def test_body_poses_are_those_of_mujoco():
    m = mujoco.MjModel.from_xml_string(SCENE)
    qpos = np.array([[0.0, 0.0], [0.5, -0.3], [2.0, 1.0]])
    pos, quat = body_poses(m, qpos)
    assert pos.shape == (3, m.nbody, 3) and quat.shape == (3, m.nbody, 4)
    d = mujoco.MjData(m)
    for k, q in enumerate(qpos):
        d.qpos[:] = q
        mujoco.mj_forward(m, d)
        np.testing.assert_allclose(pos[k], d.xpos, atol=1e-15)
        np.testing.assert_allclose(quat[k], d.xquat, atol=1e-15)
    assert recmod._xyzw(np.array([1.0, 2.0, 3.0, 4.0])).tolist() == [2.0, 3.0, 4.0, 1.0]


def test_the_scene_ghost_and_paths_are_recorded(tmp_path):
    plant = MujocoPlant("scene", xml=SCENE)
    run = scene_run(plant)
    path = write_rrd(run, tmp_path / "s.rrd", plant, ghost={"j": "r/jd"}, name="A b/c",
                     paths={"trail": ("signals/px", "signals/py")})
    rows, stores = rrd_contents(path), rrd_stores(path)
    assert rows["world/link"] == rows["world/tip"] == 11
    assert rows["world/reference/link"] == rows["world/reference/tip"] == 11
    geoms = {"world/static/floor", "world/static/post", "world/link/cap", "world/link/cyl",
             "world/link/ball", "world/link/egg", "world/tip/slab"}
    assert geoms <= stores["static"]
    # the ghost moves bodies only: no world-fixed geometry under the reference
    assert "world/reference/static/floor" not in stores["static"]
    assert {"world/reference/link/cap", "world/reference/tip/slab"} <= stores["static"]
    assert "world/paths/trail" in stores["static"]
    (app, _), = stores["Recording"]
    assert app == "obs_mujoco_A_b_c"
    assert rows["plots/u/m"] == 11 and "plots/u/m" in stores["series"]
    assert not any(e.startswith("world") for e in stores["series"])     # named series only
    assert not list(tmp_path.glob(".*partial"))


def test_the_ghost_pose_follows_its_reference_array():
    plant = MujocoPlant("scene", xml=SCENE)
    run = scene_run(plant)
    real = recmod._qpos_of(run, plant, None)
    ghost = recmod._qpos_of(run, plant, {"j": "r/jd"})
    np.testing.assert_array_equal(real[:, 0], run["state/j"])
    np.testing.assert_array_equal(ghost[:, 0], run["r/jd"])
    np.testing.assert_array_equal(ghost[:, 1], run["state/k"])
    np.testing.assert_array_equal(real[:, 0], run["state/j"])       # the real pose untouched


def test_a_long_run_keeps_every_kth_sample_and_the_last(tmp_path):
    plant = MujocoPlant("scene", xml=SCENE)
    run = scene_run(plant, n=101)
    rows = rrd_contents(write_rrd(run, tmp_path / "k.rrd", plant, max_points=10))
    assert rows["world/link"] == 10 and rows["plots/u/m"] == 10
    rows = rrd_contents(write_rrd(run, tmp_path / "all.rrd", plant))
    assert rows["world/link"] == 101


def test_an_ode_run_can_replay_a_scene(tmp_path, monkeypatch):
    t = np.linspace(0, 1, 6)
    run = Run(t, {"state": {"a": t, "b": -t}}, {}, {})
    scene = ("demo_double_pendulum.xml", lambda r: np.column_stack([r["state/a"],
                                                                    r["state/b"]]))
    SpyStream.made = []
    monkeypatch.setattr(recmod.rr, "RecordingStream", SpyStream)
    path = write_rrd(run, tmp_path / "o.rrd", None, scene=scene)
    (stream,) = SpyStream.made
    entity, coords, static = stream.calls[0]
    assert (entity, static) == ("world", True) and coords == rr.ViewCoordinates.RIGHT_HAND_Z_UP
    assert all(static for _, _, static in stream.calls)
    assert isinstance(stream.saved_blueprint.root_container, rrb.Horizontal)   # the 3-D view
    rows, stores = rrd_contents(path), rrd_stores(path)
    assert rows["world/link1"] == 6 and rows["world/link2"] == 6
    assert any(s.startswith("world/link1/") for s in stores["static"])


def views(bp: rrb.Blueprint) -> list:
    """The space views of a blueprint, depth first."""
    out, stack = [], [bp.root_container]
    while stack:
        c = stack.pop(0)
        if isinstance(c, rrb.View):
            out.append(c)
        stack += list(getattr(c, "contents", []) or [])
    return out


def test_blueprint_lays_out_scene_tracking_inputs_panels_and_signals():
    run = run_of({}, meta={"tracking": [["y/q1", "r/q1d"]], "panels": ["signals/d_hat"]})
    names = [v.name for v in views(blueprint(run, scene=True))]
    assert names == ["scene", "y/q1 and r/q1d", "inputs", "signals/d_hat",
                     "controller and monitor signals"]
    flat = [v.name for v in views(blueprint(run, scene=False))]
    assert flat == names[1:]


def test_rerun_cli_missing_is_a_clear_error(monkeypatch, tmp_path):
    monkeypatch.setattr(recmod.sys, "executable", str(tmp_path / "python"))
    monkeypatch.setattr(recmod.shutil, "which", lambda name: None)
    with pytest.raises(ObsMujocoError, match="the rerun command-line tool is not installed"):
        recmod.rerun_cli()


def test_a_file_rerun_cannot_open_is_reported_by_name(tmp_path):
    gone = tmp_path / "gone.rrd"
    with pytest.raises(ObsMujocoError, match=f"^rerun rrd print failed on {gone}: .*couldn't "
                                             f"open"):
        rrd_contents(gone)
    with pytest.raises(ObsMujocoError, match="rerun rrd print failed"):
        rrd_stores(gone)


class Capture:
    """A recording stream that keeps what is logged."""

    def __init__(self) -> None:
        self.logged = {}

    def log(self, path, obj, static=False):
        assert static
        self.logged.setdefault(path, []).append(obj)


def values(batch) -> list:
    return batch.as_arrow_array().to_pylist()


def rgba(r, g, b, a) -> int:
    return (r << 24) | (g << 16) | (b << 8) | a


def test_every_geometry_type_is_logged_with_its_size_pose_and_colour():
    xml = SCENE.replace('<geom name="egg" type="ellipsoid" size="0.05 0.06 0.07"/>',
                        '<geom name="egg" type="ellipsoid" size="0.05 0.06 0.07" '
                        'rgba="0 0.5 1 0.5" pos="0.1 0.2 0.3" euler="0 0 90"/>')
    m = mujoco.MjModel.from_xml_string(xml)
    cap = Capture()
    recmod._log_geometry(cap, m, "world")
    by_name = {path.rsplit("/", 1)[1]: objs for path, objs in cap.logged.items()}
    assert set(cap.logged) == {"world/static/floor", "world/static/post", "world/link/cap",
                               "world/link/cyl", "world/link/ball", "world/link/egg",
                               "world/tip/slab"}
    pose, shape = by_name["egg"]
    assert values(pose.translation) == [pytest.approx([0.1, 0.2, 0.3])]
    np.testing.assert_allclose(values(pose.quaternion)[0], [0, 0, np.sqrt(0.5), np.sqrt(0.5)],
                               atol=1e-6)                      # x, y, z, w
    assert values(shape.half_sizes) == [pytest.approx([0.05, 0.06, 0.07])]
    assert values(shape.colors) == [rgba(0, 127, 255, 127)]
    _, capsule = by_name["cap"]
    assert values(capsule.lengths) == [pytest.approx(0.4)] and values(capsule.radii) == [
        pytest.approx(0.05)]
    assert values(capsule.translations) == [pytest.approx([0, 0, -0.2])]
    _, cyl = by_name["cyl"]
    assert values(cyl.lengths) == [pytest.approx(0.2)] and values(cyl.radii) == [
        pytest.approx(0.05)]
    _, ball = by_name["ball"]
    assert values(ball.half_sizes) == [pytest.approx([0.07] * 3)]
    _, floor = by_name["floor"]
    assert values(floor.half_sizes) == [pytest.approx([5.0, 5.0, 1e-3])]   # an infinite plane
    _, post = by_name["post"]
    assert values(post.half_sizes) == [pytest.approx([0.1, 0.2, 0.3])]
    _, slab = by_name["slab"]
    assert values(slab.colors) == [rgba(255, 0, 0, 255)]
    grey = [rgba(127, 127, 127, 255)]                           # MuJoCo's default geom colour
    for name in ("cap", "cyl", "ball", "floor", "post"):
        assert values(by_name[name][1].colors) == grey, name
    ghost = Capture()
    recmod._log_geometry(ghost, m, "world/reference", alpha=0.25)
    assert not any("static" in p for p in ghost.logged)          # bodies only
    assert values(ghost.logged["world/reference/tip/slab"][1].colors) == [rgba(255, 0, 0, 63)]


def test_a_finite_plane_and_a_mesh_like_geom():
    """A plane with a size is drawn at that size; a height field (no shape of its own in the
    recording) as its bounding box."""
    m = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><geom name="deck" type="plane" size="2 3 0.1"/>'
        '<body name="b"><joint type="hinge"/><geom name="hull" type="hfield" hfield="h"/>'
        '<inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/></body></worldbody>'
        '<asset><hfield name="h" nrow="2" ncol="2" size="1 1 0.1 0.1"/></asset></mujoco>')
    cap = Capture()
    recmod._log_geometry(cap, m, "world")
    assert values(cap.logged["world/static/deck"][1].half_sizes) == [pytest.approx([2, 3, 1e-3])]
    box = cap.logged["world/b/hull"][1]
    aabb = m.geom_aabb[1]
    assert values(box.centers) == [pytest.approx(aabb[:3])]
    assert values(box.half_sizes) == [pytest.approx(aabb[3:])]
    for shape in (cap.logged["world/static/deck"][1], box):
        assert values(shape.colors) == [rgba(127, 127, 127, 255)]


def test_unnamed_bodies_and_geoms_get_positional_names():
    xml = ('<mujoco><worldbody><body><joint type="hinge"/><geom size="0.1"/></body>'
           '</worldbody></mujoco>')
    m = mujoco.MjModel.from_xml_string(xml)
    cap = Capture()
    recmod._log_geometry(cap, m, "world")
    assert set(cap.logged) == {"world/body1/geom0"}


def test_blueprint_views_show_their_entities():
    run = run_of({}, meta={"tracking": [["y/q1", "r/q1d"]], "panels": ["signals/d_hat"]})
    bp = blueprint(run, scene=True)
    root = bp.root_container
    assert isinstance(root, rrb.Horizontal) and list(root.column_shares) == [2, 3]
    scene, grid = root.contents
    assert (scene.name, scene.origin) == ("scene", "world")
    tracked, inputs, panel, signals = grid.contents
    assert list(tracked.contents) == ["plots/y/q1/**", "plots/r/q1d/**"]
    assert inputs.origin == "plots/u" and signals.origin == "plots/signals"
    assert list(panel.contents) == ["plots/signals/d_hat/**"]
    assert bp.collapse_panels is True
    flat = blueprint(run, scene=False)
    assert isinstance(flat.root_container, rrb.Grid)


def test_the_file_holds_view_coordinates_path_strips_and_coloured_named_series(tmp_path):
    import subprocess
    plant = MujocoPlant("scene", xml=SCENE)
    path = write_rrd(scene_run(plant, 3), tmp_path / "v.rrd", plant,
                     paths={"trail": ("signals/px", "signals/py")})
    text = subprocess.run([recmod.rerun_cli(), "rrd", "print", "-v", str(path)],
                          capture_output=True, text=True, env=dict(recmod.os.environ,
                                                                   RERUN_ANALYTICS="0")).stdout
    assert "- /world - data columns: [/world@ViewCoordinates:xyz]" in text
    assert ("/world/paths/trail@LineStrips3D:radii /world/paths/trail@LineStrips3D:strips"
            in text)
    for entity in ("/plots/u/m", "/plots/r/jd", "/plots/state/j"):
        assert (f"{entity}@SeriesLines:colors {entity}@SeriesLines:names" in text), entity


def test_the_columns_sent_hold_the_kept_times_the_poses_the_ghost_and_the_series(tmp_path,
                                                                                monkeypatch):
    sent = {}
    real = recmod.rr.send_columns

    def spy(entity, indexes, columns, recording=None):
        sent[entity] = (indexes[0], {str(c.component_descriptor()): c.as_arrow_array().to_pylist()
                                     for c in columns})
        return real(entity, indexes=indexes, columns=columns, recording=recording)
    monkeypatch.setattr(recmod.rr, "send_columns", spy)
    plant = MujocoPlant("scene", xml=SCENE)
    run = scene_run(plant, n=21)
    write_rrd(run, tmp_path / "c.rrd", plant, ghost={"j": "r/jd"}, max_points=8)
    keep = recmod.kept_samples(21, 8)
    time, cols = sent["world/link"]
    assert time.timeline_name() == "sim_time"
    times = [t.value for t in time.as_arrow_array().to_pylist()]   # nanoseconds
    assert times == [int(round(x * 1e9)) for x in run.t[keep]]
    pos, quat = body_poses(plant.model, recmod._qpos_of(run, plant, None)[keep])
    b = plant.body_id("tip")
    np.testing.assert_allclose(np.array(sent["world/tip"][1]["Transform3D:translation"])[:, 0],
                               pos[:, b], atol=1e-6)
    np.testing.assert_allclose(np.array(sent["world/tip"][1]["Transform3D:quaternion"])[:, 0],
                               quat[:, b][:, [1, 2, 3, 0]], atol=1e-6)
    gpos, _ = body_poses(plant.model, recmod._qpos_of(run, plant, {"j": "r/jd"})[keep])
    np.testing.assert_allclose(
        np.array(sent["world/reference/tip"][1]["Transform3D:translation"])[:, 0], gpos[:, b],
        atol=1e-6)
    assert np.abs(gpos[:, b] - pos[:, b]).max() > 0.1           # the ghost is its own pose
    scal = np.array(sent["plots/u/m"][1]["Scalars:scalars"])[:, 0]
    np.testing.assert_array_equal(scal, run["u/m"][keep])
    assert "world" not in sent and "world/static/floor" not in sent   # static: logged once
    assert "world/world" not in sent                                  # the world body is fixed


class SpyStream(recmod.rr.RecordingStream):
    """The real recording stream, keeping its ids, its blueprint and every ``log`` call."""

    made: list = []

    def __init__(self, application_id, recording_id=None, **kwargs):
        super().__init__(application_id, recording_id=recording_id, **kwargs)
        self.ids, self.calls = (application_id, recording_id), []
        SpyStream.made.append(self)

    def save(self, path, default_blueprint=None):  # noqa: ANN001, ANN201
        self.saved_blueprint = default_blueprint
        return super().save(path, default_blueprint=default_blueprint)

    def log(self, entity, obj, static=False, **kwargs):  # noqa: ANN001, ANN201
        self.calls.append((entity, obj, static))
        return super().log(entity, obj, static=static, **kwargs)


def test_the_stream_ids_static_logs_ghost_and_path_strips(tmp_path, monkeypatch):
    import uuid
    SpyStream.made = []
    monkeypatch.setattr(recmod.rr, "RecordingStream", SpyStream)
    plant = MujocoPlant("scene", xml=SCENE)
    out = write_rrd(scene_run(plant, 5), tmp_path / "a" / "b" / "r.rrd", plant,
                    ghost={"j": "r/jd"}, paths={"trail": ("signals/px", "signals/py")})
    write_rrd(scene_run(plant, 5), tmp_path / "plain.rrd", name="ch05.s1 x/y")
    assert out.is_file()
    first, second = SpyStream.made
    assert first.ids[0] == "obs_mujoco_obs_mujoco" and second.ids[0] == "obs_mujoco_ch05_s1_x_y"
    assert str(uuid.UUID(first.ids[1])) == first.ids[1] != second.ids[1]
    assert all(static for _, _, static in first.calls + second.calls)
    assert isinstance(first.saved_blueprint.root_container, rrb.Horizontal)    # with the scene
    assert isinstance(second.saved_blueprint.root_container, rrb.Grid)         # plots only
    logged = {entity: obj for entity, obj, _ in first.calls}
    assert values(logged["world/reference/tip/slab"].colors) == [rgba(255, 0, 0, 63)]
    strip = logged["world/paths/trail"]
    assert values(strip.radii) == [pytest.approx(0.004)]
    t = np.linspace(0, 1, 5)
    np.testing.assert_allclose(np.array(values(strip.strips)[0]),
                               np.column_stack([np.cos(t), np.sin(t), np.full(5, 1e-3)]),
                               rtol=1e-6)
