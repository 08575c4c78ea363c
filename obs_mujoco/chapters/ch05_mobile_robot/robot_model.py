"""Chapter 5 in MuJoCo: the differential-drive robot of ``assets/mjcf/ch05_diffdrive.xml`` and its
reduced (rolling, no-slip) dynamics from Pinocchio (README.md):

    v = S eta,  eta = (phi_R', phi_L'),  M_red = S^T M(q) S,  h_red = S^T nle(q, S eta)

with the constant S of the body-frame free-flyer velocity (v_x = r/2 (phi_R' + phi_L'),
omega_z = r/b (phi_R' - phi_L')).
"""

from __future__ import annotations

from collections.abc import Callable
from math import cos, sin

import mujoco
import numpy as np
import pinocchio as pin

from ...nominal import NominalModel
from ...plants import Perturbation
from ...plants.composition import mjcf
from ...plants.mujoco_plant import ASSETS
from ...rotations import yaw

ROBOT, SCENE = "ch05_diffdrive.xml", "ch05_diffdrive_scene.xml"
WHEEL_RADIUS, TRACK = 0.05, 0.24


def selection(r: float = WHEEL_RADIUS, b: float = TRACK) -> np.ndarray:
    """S (8 x 2): free-flyer (v, omega in the body frame), then wheel_R, wheel_L."""
    S = np.zeros((8, 2))
    S[0] = [r / 2, r / 2]
    S[5] = [r / b, -r / b]
    S[6, 0] = S[7, 1] = 1.0
    return S


class ReducedDiffDrive:
    """M_red, h_red of the robot (Pinocchio from the robot MJCF)."""

    r, b = WHEEL_RADIUS, TRACK

    def __init__(self, nominal: NominalModel | None = None) -> None:
        self.nominal = nominal or NominalModel.from_mjcf(ROBOT)
        self.S = selection(self.r, self.b)
        self.q = pin.neutral(self.nominal.model)  # level chassis: M_red does not depend on pose
        self.M_red = self.S.T @ self.nominal.M(self.q) @ self.S

    def h_red(self, eta: np.ndarray) -> np.ndarray:
        return self.S.T @ self.nominal.bias(self.q, self.S @ eta)

    def torques(self, eta_dot: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """tau = M_red eta' + h_red(eta)."""
        return self.M_red @ eta_dot + self.h_red(eta)

    def wheel_rates(self, v: float, omega: float) -> np.ndarray:
        """eta from forward speed and yaw rate."""
        return np.array([(v + self.b / 2 * omega) / self.r, (v - self.b / 2 * omega) / self.r])


class DriftingDeck(Perturbation):
    """The deck under the robot moves sideways to the robot's heading theta with the speed
    v_lat = -d_M(t): its two velocity actuators get (-v_lat sin theta, v_lat cos theta) before
    every physics step, so that the ground drift is the chapter's disturbance d of (5.1).
    Ground truth ``d`` = d_M(t)."""

    names, units, adds_force = ("d",), ("m/s",), False

    def __init__(self, d_M: Callable[[float], float]) -> None:
        self.d_M = d_M

    def bind(self, model: mujoco.MjModel) -> None:
        root = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "root")
        self._quat = slice(int(model.jnt_qposadr[root]) + 3, int(model.jnt_qposadr[root]) + 7)
        self._vx, self._vy = (
            mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, n)
            for n in ("deck_vx", "deck_vy")
        )

    def apply(self, model: mujoco.MjModel, data: mujoco.MjData, t: float) -> None:
        heading = yaw(data.qpos[self._quat])
        v_lat = -self.d_M(t)
        data.ctrl[self._vx], data.ctrl[self._vy] = -v_lat * sin(heading), v_lat * cos(heading)

    def truth(self, t: np.ndarray, qpos: np.ndarray, qvel: np.ndarray) -> dict[str, np.ndarray]:
        return {"d": np.array([self.d_M(tk) for tk in t])}


def scene_model(
    deck_half_size: float = 30.0, deck_mass: float = 500.0, deck_kv: float = 5e4
) -> mjcf.RootElement:
    """The robot on its drifting deck, composed: the robot-only model (the file Pinocchio
    reads) with a deck body added, free to translate in the plane (two slide joints driven by
    stiff velocity actuators, so that the deck's commanded velocity is the lateral drift d) and a
    light. With the defaults it is the committed ``ch05_diffdrive_scene.xml``."""
    scene = mjcf.from_path(str(ASSETS / ROBOT))
    scene.model = "ddr_scene"
    scene.worldbody.add("light", pos=[0, 0, 3], dir=[0, 0, -1])
    deck = scene.worldbody.add("body", name="deck")
    deck.add("joint", name="deck_x", type="slide", axis=[1, 0, 0])
    deck.add("joint", name="deck_y", type="slide", axis=[0, 1, 0])
    deck.add("inertial", pos=[0, 0, -0.025], mass=deck_mass, diaginertia=[1e5, 1e5, 2e5])
    deck.add(
        "geom",
        name="deck_geom",
        type="box",
        size=[deck_half_size, deck_half_size, 0.025],
        pos=[0, 0, -0.025],
        friction=[1.0, 0.005, 0.0001],
        condim=3,
        rgba=[0.85, 0.85, 0.8, 1],
    )
    for axis in ("x", "y"):
        scene.actuator.add(
            "velocity", name=f"deck_v{axis}", joint=f"deck_{axis}", kv=deck_kv, ctrlrange=[-5, 5]
        )
    return scene
