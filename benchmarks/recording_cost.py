"""Recording cost: the loop_overhead run (ch07.mujoco, P2, 1 kHz) with the .rrd recording,
over the same run without it."""
from obs_mujoco import Scenario
from obs_mujoco.bench import closed_loop_step

NAME, TARGET, UNIT = "recording_cost", 1.10, "run with recording / run without"
SCENARIO = Scenario.make("ch07.mujoco", settings={"preset": "P2"})  # 12 s


def measure() -> tuple[float, str]:
    without = closed_loop_step(SCENARIO, record=False)
    with_rrd = closed_loop_step(SCENARIO, record=True)
    return with_rrd / without, (f"{with_rrd * 1e6:.1f} us per step with, "
                                f"{without * 1e6:.1f} us without")


if __name__ == "__main__":
    print(NAME, *measure())
