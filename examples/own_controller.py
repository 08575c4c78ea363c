"""Bring your own controller: a joint PD with gravity compensation on chapter 7's arm, compared
with the book's controller in one call, and saved with its rerun recording."""
import numpy as np

from controllers.base import Controller
from obs_mujoco import Scenario, compare, save_run


class PD(Controller):
    """u = Kp (qd - q) + Kd (qd' - q') + g(q) on the three joints."""

    reads = ("q1", "q2", "q3", "q1_dot", "q2_dot", "q3_dot")   # by name, any order
    commands = ("u1", "u2", "u3")
    signal_units = {"e": "rad"}

    def __init__(self, nominal, kp: float = 400.0, kd: float = 60.0) -> None:  # noqa: ANN001
        self.nominal, self.kp, self.kd = nominal, kp, kd

    def reset(self, t0: float, y0: np.ndarray, r0: np.ndarray) -> None:
        self.e = np.zeros(3)

    def __call__(self, t: float, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        q, v = y[:3], y[3:]
        self.e = r[0] - q                       # r[k]: the k-th derivative of the reference
        return self.kp * self.e + self.kd * (r[1] - v) + self.nominal.gravity(q)

    def signals(self) -> dict:
        return {"e": self.e}


nominal = Scenario.make("ch07.mujoco").build().context.nominal   # Pinocchio, from the same MJCF
runs = compare("ch07.mujoco", {"book (agsmc P2)": None, "my PD": PD(nominal)},
               settings={"duration": 6.0}, figure="runs/own_controller/compare.png")
for label, run in runs.items():
    print(f"{label:16s} RMS e(q1) = {run.metrics['y/q1']['rms']:.4f} rad, "
          f"peak |u| = {run.metrics['input']['peak']:.1f} N m")

setup = Scenario.make("ch07.mujoco", settings={"duration": 6.0}).build()
folder = save_run(runs["my PD"], setup, "runs/own_controller/pd")
print(f"open the recording with: rerun {folder / 'run.rrd'}")
