"""Runs are bitwise the same as the golden arrays written by older commits (see
``tests/data/golden_runs.md``): the core reshape and the fast path changed no arithmetic.

Every golden array must exist in the new run and match to the last bit; new arrays (signals a
chapter now records, e.g. ``truth.dn_applied``) are allowed. One diagnostic is the exception:
``signals/truth.D`` of chapter 7 is computed after the loop at the exact sample times k*Ts (it
used the plant's accumulated time before the fast path), which moves it by a few ulps.

Two runs changed their last bits on purpose: the flexible arm's ODE plant takes its accelerations
from Pinocchio's ABA and computed torque its torque from RNEA, where the golden runs solved
M(q) q̈ = τ - bias and formed M(q) a + bias. Those runs must stay within 1e-12 of the golden
arrays, relative to each array's largest value (measured: 8.4e-14 and 7.9e-16).

The last bits depend on the floating-point kernels numpy and OpenBLAS pick for the CPU. The test
process pins them (``conftest.py``: numpy's SIMD up to X86_V3, OpenBLAS's Haswell core) on any
x86-64 machine with AVX2 and FMA, which is what wrote the arrays (``GOLDEN_ARITHMETIC``). On a
machine where the pin cannot hold (no AVX2, another architecture) the runs are compared within
1e-12 of each array's largest value instead: they differ there by up to 1e-13."""
from pathlib import Path

import numpy as np
import pytest

from obs_mujoco import Scenario, run_scenario
from shared import arithmetic

DATA = Path(__file__).parent / "data"
DIAGNOSTICS = {"signals/truth.D"}
#: the runs whose arithmetic the recursive dynamics algorithms changed (bounded, not bitwise)
RECURSIVE_DYNAMICS = {"ch06_s1", "demo_ode_push"}
#: the kernels of the machine that wrote the arrays compared bit for bit (tests/shared.arithmetic)
GOLDEN_ARITHMETIC = ("X86_V3", "Haswell")
BITWISE = arithmetic() == GOLDEN_ARITHMETIC
CASES = {
    "ch07_mujoco_P2": ("ch07.mujoco", None, {"preset": "P2", "duration": 0.5}),
    "ch07_book_P3": ("ch07.book", None, {"preset": "P3", "duration": 0.5}),
    "demo_ode_push": ("demo.pendulum.ode", None, {"push": 2.0, "duration": 1.5}),
    "demo_mujoco_push": ("demo.pendulum.mujoco", "pd_gravity", {"push": 2.0, "duration": 1.0}),
    "ch05_b1": ("ch05.b1", None, {"duration": 0.3}),
    "ch05_m1": ("ch05.m1", None, {"duration": 0.5, "push_force": 2.0}),
    "ch05_m1_kanayama": ("ch05.m1", "kanayama", {"duration": 0.3}),
    "ch06_s1": ("ch06.s1", None, {"duration": 0.2}),
    "ch06_s3": ("ch06.s3", None, {"duration": 0.1}),
    "ch06_s3_rigid_ct": ("ch06.s3", "rigid_ct", {"duration": 0.05}),
    "ch07_mujoco_P1_dB": ("ch07.mujoco", None, {"preset": "P1", "duration": 0.5,
                                                 "use_dB": True}),
    "ch07_book_smc": ("ch07.book", "smc", {"duration": 0.3}),
    "ch08_s2": ("ch08.s2", None, {"duration": 300.0, "t_switch_T": 0.02}),
    "ch10_book": ("ch10.book", None, {"duration": 12.0, "noise": False}),
}


@pytest.mark.parametrize("key", sorted(CASES))
def test_bitwise_identical_to_the_golden_run(key):
    """Bit for bit under the pinned kernels (within 1e-12 of the largest value where they
    cannot be pinned, and for the runs the recursive algorithms changed)."""
    name, controller, settings = CASES[key]
    run = run_scenario(Scenario.make(name, controller, settings), raise_on_divergence=False)
    with np.load(DATA / f"golden_{key}.npz") as golden:
        assert np.array_equal(golden["t"], run.t)
        names = {f"{g}/{n}" for g, a in run.arrays.items() for n in a}
        expected = set(golden.files) - {"t"}
        assert expected <= names, sorted(expected - names)
        for path in expected - DIAGNOSTICS:
            if key in RECURSIVE_DYNAMICS or not BITWISE:
                scale = float(np.abs(golden[path]).max()) or 1.0
                assert np.abs(run[path] - golden[path]).max() <= 1e-12 * scale, path
            else:
                assert np.array_equal(golden[path], run[path]), path
        for path in expected & DIAGNOSTICS:
            np.testing.assert_allclose(run[path], golden[path], rtol=0, atol=1e-14)
