"""The testbed against a hand-written loop: ch07.mujoco with computed torque on the nominal
Pinocchio model, no disturbance, no model error, no recording (1 kHz control, 1 ms physics), per
control step, over the same computed torque written out by hand in the same process: read qpos
and qvel, evaluate the same reference, one pinocchio.rnea, set ctrl, one mj_step."""
import time

import mujoco
import numpy as np
import pinocchio as pin

from controllers.computed_torque import ComputedTorqueGains
from obs_mujoco import Scenario
from obs_mujoco.bench import closed_loop_step
from obs_mujoco.chapters.ch07_manipulator.model import mjcf_file
from obs_mujoco.chapters.ch07_manipulator.scenarios import Q0, REFERENCE

NAME, TARGET, UNIT = "plain_loop_ratio", 1.3, "testbed computed-torque step / hand-written loop"
SCENARIO = Scenario.make("ch07.mujoco", "computed_torque", {"tau1": False, "dn": False})


def hand_written_step(steps: int = 12000, Ts: float = 1e-3) -> float:
    """Seconds per step of the minimal loop (best of three)."""
    path = str(mjcf_file(100.0))
    m = mujoco.MjModel.from_xml_path(path)
    model = pin.buildModelFromMJCF(path)
    model.gravity.linear = np.array(m.opt.gravity)
    data = model.createData()
    g = ComputedTorqueGains()
    best = float("inf")
    for _ in range(3):
        d = mujoco.MjData(m)
        d.qpos[:] = Q0
        mujoco.mj_forward(m, d)
        t0 = time.perf_counter()
        for k in range(steps):
            r = REFERENCE(k * Ts)
            q, v = d.qpos.copy(), d.qvel.copy()
            d.ctrl[:] = pin.rnea(model, data, q, v, r[2] - g.kd * (v - r[1]) - g.kp * (q - r[0]))
            mujoco.mj_step(m, d)
        best = min(best, (time.perf_counter() - t0) / steps)
    return best


def measure() -> tuple[float, str]:
    plain = hand_written_step()
    step = closed_loop_step(SCENARIO, record=False)
    return step / plain, f"{step * 1e6:.1f} us per step, hand-written {plain * 1e6:.1f} us"


if __name__ == "__main__":
    print(NAME, *measure())
