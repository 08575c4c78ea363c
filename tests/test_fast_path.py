"""The optimised loop gives bitwise the same runs as the code before the optimisation.

``tests/data/golden_*.npz`` were written by commit "Chapter 7: ..." (before the fast path) with
the same scenarios; every array must match to the last bit."""
from pathlib import Path

import numpy as np
import pytest

from obs_mujoco import Scenario, simulate

DATA = Path(__file__).parent / "data"
CASES = {
    "ch07_mujoco_P2": ("ch07.mujoco", {"preset": "P2", "duration": 0.5}),
    "ch07_book_P3": ("ch07.book", {"preset": "P3", "duration": 0.5}),
    "demo_mujoco_noise": ("demo.pendulum.mujoco", {"noise_std": 1e-3, "push": 2.0,
                                                   "duration": 1.5}),
}


@pytest.mark.parametrize("key", sorted(CASES))
def test_bitwise_identical_to_the_reference_run(key):
    name, settings = CASES[key]
    run = simulate(Scenario.make(name, settings=settings))
    with np.load(DATA / f"golden_{key}.npz") as golden:
        assert np.array_equal(golden["t"], run.t)
        names = {f"{g}/{n}" for g, a in run.arrays.items() for n in a}
        assert names == set(golden.files) - {"t"}
        for path in names:
            assert np.array_equal(golden[path], run[path]), path
