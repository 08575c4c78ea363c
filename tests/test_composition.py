"""Models composed from parts with dm_control.mjcf: each generator reproduces its committed
asset (compiled model, every numeric field), and the generated variants load in MuJoCo and
Pinocchio alike."""
import mujoco
import numpy as np

from obs_mujoco.chapters.ch05_mobile_robot.robot_model import SCENE, scene_model
from obs_mujoco.chapters.ch06_flexible_arm.model import ArmParams, mjcf_file as arm_file
from obs_mujoco.chapters.ch06_flexible_arm.model import mjcf_model as arm_model
from obs_mujoco.chapters.ch07_manipulator.model import Arm3Params
from obs_mujoco.chapters.ch07_manipulator.model import mjcf_file as manipulator_file
from obs_mujoco.nominal import NominalModel
from obs_mujoco.plants import ASSETS
from obs_mujoco.plants.composition import field_mismatches


def test_the_robot_on_its_deck_is_the_committed_scene() -> None:
    ref = mujoco.MjModel.from_xml_path(str(ASSETS / SCENE))
    gen = mujoco.MjModel.from_xml_string(scene_model().to_xml_string(precision=17))
    assert field_mismatches(gen, ref) == []
    heavier = mujoco.MjModel.from_xml_string(scene_model(deck_mass=800.0).to_xml_string())
    assert field_mismatches(heavier, ref) == ["body_mass"]      # the check sees a change


def test_payload_is_a_part_attached_by_name() -> None:
    root = arm_model(ArmParams(N=3, payload=0.2))
    payload = root.find("body", "payload")
    assert payload.parent.name == "link2_seg3" and float(payload.inertial.mass) == 0.2


def test_generated_variants_load_in_mujoco_and_pinocchio() -> None:
    for path in (manipulator_file(30.0), arm_file(ArmParams(N=3, payload=0.2))):
        m = mujoco.MjModel.from_xml_path(str(path))
        nominal = NominalModel.from_mjcf(path)       # runs the MuJoCo/Pinocchio cross-check
        assert nominal.model.nq == m.nq
    m = mujoco.MjModel.from_xml_path(str(manipulator_file(30.0)))
    p = Arm3Params(kr=30.0)
    assert np.allclose(m.dof_armature, 30.0 ** 2 * np.array([p.Im1, p.Im2, p.Im3]), rtol=1e-15)


def test_importing_dm_control_leaves_the_root_logger_without_handlers():
    """dm_control logs through absl at import, and absl's first record would install a root
    handler (logging.basicConfig) that then prints every INFO record of Dask to stderr."""
    import subprocess
    import sys
    code = ("import logging, obs_mujoco.plants.composition, dm_control.mjcf; "
            "print(len(logging.getLogger().handlers))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "0"
