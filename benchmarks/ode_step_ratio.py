"""ODE plants: ch08.s2 (3 orbits, Ts = 0.1 s, DOB from 0.5 T) wall time per control step over a
minimal hand-written RK4 step of the same compiled right-hand side (four calls and the stage
arithmetic in Python, no controller, no recording), measured in the same run. The note gives
the 3-orbit wall time."""
import numpy as np

from obs_mujoco import Scenario
from obs_mujoco.bench import best_time, timed_run
from obs_mujoco.chapters.ch08_spacecraft_attitude.model import Inertia, plant_params, rhs
from obs_mujoco.chapters.ch08_spacecraft_attitude.environment import Environment

NAME, TARGET, UNIT = "ode_step_ratio", 2.0, "ch08.s2 step / minimal RK4 step of the same rhs"
SCENARIO = Scenario.make("ch08.s2")


def minimal_rk4_step(steps: int = 20000) -> float:
    p = plant_params(Inertia().J_true(), Environment())
    x0 = np.array([0.123, 0.707, 0.0, 0.696, 8.7e-4, 1.2e-3, 1.0e-3])
    M, h = np.array([1.0, -2.0, 0.5]), 0.1

    def once() -> None:
        x, t = x0.copy(), 0.0
        for _ in range(steps):
            k1 = rhs(t, x, M, p)
            k2 = rhs(t + 0.5 * h, x + 0.5 * h * k1, M, p)
            k3 = rhs(t + 0.5 * h, x + 0.5 * h * k2, M, p)
            k4 = rhs(t + h, x + h * k3, M, p)
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            x[:4] /= np.sqrt(x[:4] @ x[:4])
            t += h
    once()  # compile
    return best_time(once) / steps


def measure() -> tuple[float, str]:
    bare = minimal_rk4_step()
    wall, step = timed_run(SCENARIO, Scenario.make("ch08.s2", settings={"orbits": 0.001}))
    return step / bare, (f"3-orbit ch08.s2 run {wall:.1f} s ({step * 1e6:.1f} us per step, "
                         f"minimal RK4 {bare * 1e6:.1f} us)")


if __name__ == "__main__":
    print(NAME, *measure())
