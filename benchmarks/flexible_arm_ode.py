"""The flexible arm's ODE plant: wall time of a whole 12 s ch06.s1 run (N = 2, RK4 and control
at 2e-4 s, accelerations by Pinocchio's ABA), in seconds; it took 6.0 s on this machine with
M(q)^-1 by crba + nonLinearEffects + numpy.linalg.solve, so the target is half of that."""
from obs_mujoco import Scenario
from obs_mujoco.bench import timed_run

NAME, TARGET, UNIT = "flexible_arm_ode_s", 3.0, "s, a 12 s ch06.s1 run"


def measure() -> tuple[float, str]:
    wall, step = timed_run(Scenario.make("ch06.s1"),
                           Scenario.make("ch06.s1", settings={"duration": 0.01}))
    return wall, f"{step * 1e6:.1f} us per control step"


if __name__ == "__main__":
    print(NAME, *measure())
