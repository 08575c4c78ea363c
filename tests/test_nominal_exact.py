"""Exact answers of the Pinocchio nominal model and its cross-checks on models with every joint
type: the velocity map of ball and free joints (kinetic energy equal in both libraries), the
consistency check and its refusals, the dof permutation, per-body and payload mismatches."""
from __future__ import annotations

import re

import mujoco
import numpy as np
import pytest

from obs_mujoco.errors import ModelError
from obs_mujoco.nominal import Mismatch, NominalModel, cross_check
from obs_mujoco.nominal.cross_check import _joint_maps, consistency, dof_permutation
from obs_mujoco.plants import load_model

ALL_JOINTS = """<mujoco model="all"><option gravity="0 0 -9.81"/>
<worldbody>
  <body name="base" pos="0 0 1"><freejoint name="free"/>
    <inertial pos="0.1 0 0" quat="0.9 0.1 0.2 0.3" mass="3" diaginertia="0.3 0.2 0.4"/>
    <body name="rod" pos="0.2 0 0"><joint name="slide" type="slide" axis="1 0 0"/>
      <inertial pos="0 0.1 0" mass="1" diaginertia="0.05 0.04 0.03"/>
      <body name="arm" pos="0 0.3 0"><joint name="hinge" type="hinge" axis="0 1 1"/>
        <inertial pos="0.2 0 0" mass="0.7" diaginertia="0.02 0.03 0.04"/>
        <body name="wrist" pos="0.4 0 0"><joint name="ball" type="ball"/>
          <inertial pos="0 0 0.1" mass="0.4" diaginertia="0.01 0.02 0.02"/>
        </body></body></body></body>
</worldbody></mujoco>"""

CHAIN = """<mujoco model="chain"><option gravity="0 -9.81 0"/>
<worldbody>
  <body name="a"><joint name="j1" type="hinge" axis="0 0 1"/>
    <inertial pos="0.5 0 0" mass="1" diaginertia="0.1 0.1 0.1"/>
    <body name="b" pos="1 0 0"><joint name="j2" type="slide" axis="1 0 0"/>
      <inertial pos="0.2 0 0" mass="0.5" diaginertia="0.01 0.02 0.03"/>
      <body name="tool" pos="0.3 0 0">
        <inertial pos="0 0 0" mass="0.2" diaginertia="0.001 0.001 0.001"/></body>
    </body></body>
</worldbody></mujoco>"""


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("mjcf")
    out = {}
    for name, text in (("all", ALL_JOINTS), ("chain", CHAIN)):
        (d / f"{name}.xml").write_text(text)
        out[name] = d / f"{name}.xml"
    return out


def test_every_joint_type_has_the_same_kinetic_energy_in_both_libraries(files):
    """qvel (MuJoCo) -> v = T qvel (Pinocchio): ½ qvel' M_mj qvel = ½ v' M_pin v."""
    mj, nom = load_model(files["all"]), NominalModel.from_mjcf(files["all"])
    assert nom.nv == mj.nv == 6 + 1 + 1 + 3
    assert nom.dof_names() == ["free", "slide", "hinge", "ball"]
    rng = np.random.default_rng(5)
    d = mujoco.MjData(mj)
    M = np.zeros((mj.nv, mj.nv))
    for _ in range(4):
        qpos, q, T = _joint_maps(mj, nom, rng)
        assert abs(np.linalg.norm(qpos[3:7]) - 1) < 1e-12
        assert abs(np.linalg.norm(q[3:7]) - 1) < 1e-12
        np.testing.assert_array_equal(q[3:7], np.r_[qpos[4:7], qpos[3]])     # w last
        np.testing.assert_array_equal(q[:3], qpos[:3])
        d.qpos[:] = qpos
        mujoco.mj_forward(mj, d)
        mujoco.mj_fullM(mj, d, M)
        qvel = rng.standard_normal(mj.nv)
        v = T @ qvel
        assert 0.5 * qvel @ M @ qvel == pytest.approx(0.5 * v @ nom.M(q) @ v, rel=1e-10)
        np.testing.assert_allclose(T[6:, 6:], np.eye(5))                   # 1-dof and ball
        np.testing.assert_allclose(T[3:6, 3:6], np.eye(3))                 # free angular
        R = T[:3, :3].T
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)         # a rotation
    assert consistency(mj, nom) < 1e-8


def test_consistency_refuses_a_different_mass_or_inertia(files):
    mj, nom = load_model(files["all"]), NominalModel.from_mjcf(files["all"])
    mj.body_mass[2] += 0.01
    with pytest.raises(ModelError, match=r"moving mass 5.1 kg differs from MuJoCo's 5.11 kg$"):
        consistency(mj, nom)
    mj.body_mass[2] -= 0.01
    mj.body_inertia[3] *= 1.5
    with pytest.raises(ModelError, match="mass matrix differs from MuJoCo's by"):
        consistency(mj, nom)


def test_dof_permutation_and_cross_check_on_a_hinge_and_slide_chain(files):
    mj, nom = load_model(files["chain"]), NominalModel.from_mjcf(files["chain"])
    np.testing.assert_array_equal(dof_permutation(mj, nom), [0, 1])
    res = cross_check(mj, nom, samples=30, seed=2)
    assert res.samples == 30
    assert res.max_M < 1e-10 and res.max_bias < 1e-10 and res.max_gravity < 1e-10
    mj.body_mass[2] *= 1.1                                             # the plant differs
    res = cross_check(mj, nom, samples=30, seed=2)
    assert res.max_M > 1e-3 and res.max_gravity > 1e-2 and res.max_bias > 1e-2


def test_cross_check_supports_one_dof_joints_only(files):
    mj, nom = load_model(files["all"]), NominalModel.from_mjcf(files["all"])
    with pytest.raises(ModelError, match="cross_check supports hinge and slide joints, joint "
                                         "'free' is not one"):
        dof_permutation(mj, nom)


def test_a_joint_missing_from_mujoco_is_named(files):
    nom = NominalModel.from_mjcf(files["chain"])
    other = mujoco.MjModel.from_xml_string(CHAIN.replace('name="j2"', 'name="k2"'))
    with pytest.raises(ModelError, match="Pinocchio joint 'j2' not in the MuJoCo model"):
        dof_permutation(other, nom)
    with pytest.raises(ModelError, match="Pinocchio joint 'j2' not in the MuJoCo model"):
        _joint_maps(other, nom, np.random.default_rng(0))
    extra = mujoco.MjModel.from_xml_string(CHAIN.replace(
        '<body name="tool" pos="0.3 0 0">', '<body name="tool" pos="0.3 0 0">'
        '<joint name="j3" type="hinge"/>'))
    with pytest.raises(ModelError, match="Pinocchio has 2 dofs, MuJoCo 3"):
        dof_permutation(extra, nom)


def test_body_scale_and_payload_change_only_what_they_name(files):
    nom = NominalModel.from_mjcf(files["chain"])
    q, v = np.array([0.4, 0.1]), np.array([0.3, -0.2])
    # the tool is welded to b: scaling it changes the second joint's inertia by its share
    tool = NominalModel.from_mjcf(files["chain"], Mismatch(body_scale={"tool": 2.0}))
    dM = tool.M(q) - nom.M(q)
    assert dM[1, 1] == pytest.approx(0.2, rel=1e-10)                  # slide: + m_tool
    assert dM[0, 0] > 0.2 * (0.1 + 0.3) ** 2 and abs(dM[0, 1]) < 1e-12
    both = NominalModel.from_mjcf(files["chain"], Mismatch(mass_scale=0.5,
                                                           body_scale={"tool": 2.0}))
    np.testing.assert_allclose(both.M(q), 0.5 * tool.M(q), rtol=1e-12)
    np.testing.assert_allclose(both.bias(q, v), 0.5 * tool.bias(q, v), rtol=1e-12)
    # a 0.3 kg point at the tool's centre of mass: 1.5 times the mass the scaling added, without
    # its rotational inertia (izz = 0.001 about the hinge axis)
    load = NominalModel.from_mjcf(files["chain"], Mismatch(payload=("tool", 0.3, (0.0, 0, 0))))
    np.testing.assert_allclose(load.M(q) - nom.M(q), 1.5 * (dM - np.diag([0.001, 0.0])),
                               rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(load.gravity(q) - nom.gravity(q),
                               1.5 * (tool.gravity(q) - nom.gravity(q)), rtol=1e-9)
    with pytest.raises(ModelError, match=r"no body named 'hand' in the Pinocchio model"):
        NominalModel.from_mjcf(files["chain"], Mismatch(payload=("hand", 0.1, (0, 0, 0))))
    with pytest.raises(ModelError, match="payload mass must be >= 0, got -0.1"):
        Mismatch(payload=("tool", -0.1, (0, 0, 0)))
    with pytest.raises(ModelError, match="mismatch scale for tool must be > 0, got 0"):
        Mismatch(body_scale={"tool": 0.0})
    assert Mismatch().is_identity and not Mismatch(payload=("tool", 0.0, (0, 0, 0))).is_identity


def test_consistency_tolerances_scale_with_the_mass_and_the_matrix(files):
    mj, nom = load_model(files["all"]), NominalModel.from_mjcf(files["all"])
    total = float(mj.body_mass[1:].sum())                      # 5.1 kg: tolerance 5.1e-8 kg
    mj.body_mass[2] += 3e-8
    consistency(mj, nom)                                       # inside tol * mass
    mj.body_mass[2] += 3e-8
    with pytest.raises(ModelError, match="moving mass"):
        consistency(mj, nom)                                   # 6e-8 > 5.1e-8
    mj.body_mass[2] -= 6e-8
    light_mj, light = load_model(files["chain"]), NominalModel.from_mjcf(files["chain"])
    assert float(light_mj.body_mass[1:].sum()) == pytest.approx(1.7)   # tolerance 1.7e-8 kg
    light_mj.body_mass[2] += 1.85e-8                           # above 1.7e-8, below 2e-8
    with pytest.raises(ModelError, match="moving mass"):
        consistency(light_mj, light)
    assert total > 2
    d = mujoco.MjData(mj)
    mujoco.mj_forward(mj, d)
    worst = consistency(mj, nom)
    assert worst == consistency(mj, nom)                        # the same states every call
    mj.body_inertia[4] += 5e-8                                 # |M| > 1: a gap within tol |M|
    assert consistency(mj, nom) > worst


def test_a_massive_body_welded_to_the_world_is_not_moving_mass(tmp_path):
    """A 5 kg stand fixed to the world after the chain: MuJoCo's moving mass leaves it out, as
    Pinocchio does. Placed before the chain, Pinocchio's parser reads only that first tree (no
    joint at all): the consistency check refuses the model, naming the masses."""
    after = tmp_path / "after.xml"
    after.write_text(CHAIN.replace('</worldbody>', '<body name="stand" pos="0 0 -1"><inertial '
                                   'pos="0 0 0" mass="5" diaginertia="1 1 1"/></body>'
                                   '</worldbody>'))
    nom = NominalModel.from_mjcf(after)
    assert nom.nv == 2 and consistency(load_model(after), nom) < 1e-8
    first = tmp_path / "first.xml"
    first.write_text(CHAIN.replace('<worldbody>', '<worldbody><body name="stand" pos="0 0 -1">'
                                   '<inertial pos="0 0 0" mass="5" diaginertia="1 1 1"/>'
                                   '</body>'))
    with pytest.raises(ModelError, match=f"^{first}: Pinocchio's moving mass 0 kg differs from "
                                         f"MuJoCo's 1.7 kg$"):
        NominalModel.from_mjcf(first)


def test_cross_check_samples_are_seeded_and_span_the_ranges(files):
    """The sampled states are reproducible for a seed and differ between seeds; the result is
    that of the states drawn as stated (|q| <= q_range, |v| <= v_range)."""
    mj, nom = load_model(files["chain"]), NominalModel.from_mjcf(files["chain"])
    mj.body_mass[2] *= 1.2
    a = cross_check(mj, nom, samples=25, seed=4)
    assert a == cross_check(mj, nom, samples=25, seed=4)
    assert a != cross_check(mj, nom, samples=25, seed=5)
    rng = np.random.default_rng(4)
    d = mujoco.MjData(mj)
    worst = np.zeros(3)
    M = np.zeros((2, 2))
    for _ in range(25):
        q, v = rng.uniform(-np.pi, np.pi, 2), rng.uniform(-2.0, 2.0, 2)
        d.qpos[:], d.qvel[:] = q, v
        mujoco.mj_forward(mj, d)
        mujoco.mj_fullM(mj, d, M)
        bias = d.qfrc_bias.copy()
        d.qvel[:] = 0
        mujoco.mj_forward(mj, d)
        worst = np.maximum(worst, [np.abs(nom.M(q) - M).max(), np.abs(nom.bias(q, v) - bias).max(),
                                   np.abs(nom.gravity(q) - d.qfrc_bias).max()])
    assert (a.max_M, a.max_bias, a.max_gravity) == pytest.approx(tuple(worst), rel=1e-12)


def test_the_nominal_model_names_its_file_and_its_provenance(files):
    from obs_mujoco.plants.mujoco_plant import model_files
    nom = NominalModel.from_mjcf(files["chain"])
    assert nom.source == str(files["chain"])
    assert nom.model_files == model_files(files["chain"]) and len(nom.model_files) == 1
    with pytest.raises(ModelError, match=r"^mismatch scale for mass_scale must be > 0, got 0.0$"):
        Mismatch(mass_scale=0.0)


ONE_LINK = """<mujoco model="one"><worldbody><body name="a"><joint name="j" type="hinge"/>
  <inertial pos="0.1 0 0" mass="1.7" diaginertia="0.01 0.01 0.01"/></body></worldbody></mujoco>"""


def test_consistency_names_a_dof_count_mismatch_at_equal_mass(files, tmp_path):
    """The chain's moving mass, 1.7 kg, on one hinge: the masses agree, the dofs do not."""
    (tmp_path / "one.xml").write_text(ONE_LINK)
    chain = NominalModel.from_mjcf(files["chain"])
    with pytest.raises(ModelError, match=r"chain.xml: Pinocchio has 2 dofs, MuJoCo 1$"):
        consistency(load_model(tmp_path / "one.xml"), chain)


def test_a_light_models_matrix_tolerance_is_absolute(tmp_path, monkeypatch):
    """|M| = 0.027 < 1: the mass-matrix tolerance is tol itself, so a gap of 1.5 tol fails."""
    (tmp_path / "one.xml").write_text(ONE_LINK)
    mj, nom = load_model(tmp_path / "one.xml"), NominalModel.from_mjcf(tmp_path / "one.xml")
    M = nom.M
    monkeypatch.setattr(nom, "M", lambda q: M(q) + 1.5e-8)
    assert abs(M(np.zeros(1))).max() < 1
    with pytest.raises(ModelError, match="mass matrix differs from MuJoCo's by 1.5e-08"):
        consistency(mj, nom)


def test_a_file_pinocchio_cannot_parse_is_named_with_the_parsers_message(files, monkeypatch):
    import obs_mujoco.nominal.pinocchio_model as pm

    def refuse(path):  # noqa: ANN001, ANN202
        raise RuntimeError("unsupported tag <flex>")
    monkeypatch.setattr(pm.pin, "buildModelFromMJCF", refuse)
    with pytest.raises(ModelError, match=rf"^Pinocchio could not parse MJCF file "
                                         rf"{re.escape(str(files['chain']))}: unsupported tag "
                                         rf"<flex>$") as e:
        NominalModel.from_mjcf(files["chain"])
    assert e.value.__cause__ is None and e.value.__suppress_context__


def test_mismatch_errors_name_the_file(files):
    where = re.escape(str(files["chain"]))
    with pytest.raises(ModelError, match=rf"^{where}: mismatch names body 'hand', which does "
                                         rf"not exist"):
        NominalModel.from_mjcf(files["chain"], Mismatch(body_scale={"hand": 2.0}))
    with pytest.raises(ModelError, match=rf"^{where}: no body named 'hand' in the Pinocchio "
                                         rf"model$"):
        NominalModel.from_mjcf(files["chain"], Mismatch(payload=("hand", 0.1, (0, 0, 0))))
