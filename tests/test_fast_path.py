"""The optimised loop gives bitwise the same runs as the code before the optimisation.

``tests/data/golden_*.npz`` were written by commit "Chapter 7: ..." (before the fast path) with
the same scenarios; every array must match to the last bit. One diagnostic is the exception: the
true lumped perturbation ``signals/truth.D`` is now computed after the loop at the exact sample
times k*Ts (it used the plant's accumulated time), which moves it by a few ulps."""
from pathlib import Path

import numpy as np
import pytest

from obs_mujoco import Scenario, simulate

DATA = Path(__file__).parent / "data"
DIAGNOSTICS = {"signals/truth.D"}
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
        for path in names - DIAGNOSTICS:
            assert np.array_equal(golden[path], run[path]), path
        for path in names & DIAGNOSTICS:
            np.testing.assert_allclose(run[path], golden[path], rtol=0, atol=1e-14)
