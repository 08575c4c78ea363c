"""Flexible arm: ch06.s3 (N = 2, payload 0.145 kg, 1e-4 s control and physics, no recording)
wall time per control step over one mj_step + crba + nonLinearEffects on the same model,
measured in the same run. The note gives the 12 s wall time."""
from obs_mujoco import Scenario
from obs_mujoco.bench import bare_robot_step, timed_run
from obs_mujoco.chapters.ch06_flexible_arm.model import ArmParams, mjcf_file

NAME, TARGET, UNIT = "flexible_arm_ratio", 3.0, "ch06.s3 step / (mj_step + crba + nle)"


def measure() -> tuple[float, str]:
    bare = bare_robot_step(mjcf_file(ArmParams()))
    wall, step = timed_run(Scenario.make("ch06.s3"),
                           Scenario.make("ch06.s3", settings={"duration": 0.01}))
    return step / bare, (f"12 s ch06.s3 run {wall:.1f} s ({step * 1e6:.1f} us per step, "
                         f"{bare * 1e6:.2f} us bare)")


if __name__ == "__main__":
    print(NAME, *measure())
