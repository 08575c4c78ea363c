"""Scaling: time per control step of ch07.mujoco (P2, 1 kHz, no recording) for horizons of 1,
4 and 16 s; the figure is the largest over the smallest (flat = 1: no growth from appending to
lists or reallocating)."""
from obs_mujoco import Scenario
from obs_mujoco.bench import closed_loop_step

NAME, TARGET, UNIT = "scaling", 1.2, "largest / smallest per-step time over 1, 4, 16 s"


def measure() -> tuple[float, str]:
    per_step = {T: closed_loop_step(Scenario.make("ch07.mujoco", settings={
        "preset": "P2", "duration": T}), record=False) for T in (1.0, 4.0, 16.0)}
    values = list(per_step.values())
    return max(values) / min(values), ", ".join(f"{T:g} s: {v * 1e6:.1f} us"
                                                for T, v in per_step.items())


if __name__ == "__main__":
    print(NAME, *measure())
