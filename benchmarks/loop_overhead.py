"""Loop overhead: ch07.mujoco (P2, 1 kHz control, 1 ms physics, recording on) wall time per
control step over the bare work it cannot avoid, measured in the same run: one mj_step, one
pinocchio.crba and one pinocchio.nonLinearEffects on the same model."""
from obs_mujoco import Scenario
from obs_mujoco.bench import bare_robot_step, closed_loop_step
from obs_mujoco.chapters.ch07_manipulator.model import mjcf_file

NAME, TARGET, UNIT = "loop_overhead", 3.0, "closed-loop step / (mj_step + crba + nle)"
SCENARIO = Scenario.make("ch07.mujoco", settings={"preset": "P2"})  # 12 s


def measure() -> tuple[float, str]:
    bare = bare_robot_step(mjcf_file(100.0))
    step = closed_loop_step(SCENARIO, record=True)
    return step / bare, f"{step * 1e6:.1f} us per step, {bare * 1e6:.2f} us bare"


if __name__ == "__main__":
    print(NAME, *measure())
