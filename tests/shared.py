"""What several test files share: runs simulated once per worker process (whichever test or
claims ledger asks first), and small test doubles (an RK4 written out, a two-rule TS model, a
solver whose returned point a test corrupts)."""
import ctypes
import platform
from collections.abc import Iterator
from contextlib import contextmanager
from functools import lru_cache
from pathlib import Path
from typing import Callable

import numpy as np

from obs_mujoco import Run, Scenario, registry, run_scenario


@lru_cache(maxsize=None)
def arithmetic() -> tuple[str, str]:
    """What decides the last bits of a run on this machine: numpy's highest enabled x86 SIMD
    group (or the machine, elsewhere) and the core OpenBLAS chose ("unknown" if not found)."""
    from numpy._core._multiarray_umath import __cpu_features__ as features

    simd = next((g for g in ("X86_V4", "X86_V3", "X86_V2") if features.get(g)),
                platform.machine())
    libs = sorted(Path(np.__file__).parent.parent.glob("numpy.libs/libscipy_openblas64_*.so"))
    if not libs:
        return simd, "unknown"
    corename = ctypes.CDLL(str(libs[0])).scipy_openblas_get_corename64_
    corename.restype = ctypes.c_char_p
    return simd, corename().decode()


def shared_run(sc: Scenario) -> Run:
    """The run of ``sc`` (a diverged run is returned, not raised)."""
    return run_scenario(sc, raise_on_divergence=False)


def one_per_chapter() -> list[str]:
    """The first scenario (by name) of every chapter."""
    first: dict[str, str] = {}
    for name, d in sorted(registry().items()):
        first.setdefault(d.chapter, name)
    return sorted(first.values())


def rk4(f: Callable[[np.ndarray], np.ndarray], x: np.ndarray, h: float,
        steps: int) -> np.ndarray:
    """``steps`` classical RK4 steps of x' = f(x), written out independently of the code under
    test."""
    for _ in range(steps):
        k1 = f(x)
        k2 = f(x + h / 2 * k1)
        k3 = f(x + h / 2 * k2)
        k4 = f(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


class TwoRules:
    """Two TS rules on the wind speed, weights linear between 12 and 20 m/s (chapter 2's
    interface: rule centres, offsets, the local models and the pitch-to-wind map)."""

    v0 = np.array([12.0, 20.0])
    beta0 = np.array([0.05, 0.3])
    a = np.array([-0.3, -0.5])
    b = np.array([-2.0, -3.0])
    bd = np.array([0.05, 0.08])

    def weights(self, v: float) -> np.ndarray:
        w = min(max((v - 12.0) / 8.0, 0.0), 1.0)
        return np.array([1 - w, w])

    def wind_from_pitch(self, beta: float) -> float:
        return 12.0 + 8.0 * (beta - 0.05) / 0.25


def after_solve(monkeypatch, module, change: Callable[[list], None]) -> None:  # noqa: ANN001
    """Let ``module``'s solver return its status, then ``change`` the problem's variables
    (``change(problem.variables())``) before the synthesis checks them."""
    real = module.solve

    def solve_then_change(problem, name, solvers=None):  # noqa: ANN001, ANN202
        result = real(problem, name, solvers)
        change(problem.variables())
        return result
    monkeypatch.setattr(module, "solve", solve_then_change)


def zero_if(keep: Callable[[object], bool]) -> Callable[[list], None]:
    """A ``change`` for :func:`after_solve`: every variable for which ``keep`` is false is set to
    zero."""
    def change(variables: list) -> None:
        for v in variables:
            if not keep(v):
                v.value = np.zeros(v.shape)
    return change


@contextmanager
def external_cluster(folder: Path, workers: int = 2) -> Iterator[tuple[str, list]]:
    """A Dask scheduler and ``workers`` worker processes (no nanny), as the README's scale-out
    commands start them; yields the scheduler's address and the processes (scheduler first),
    all stopped at the end."""
    import json
    import os
    import signal
    import subprocess
    import sys
    import time

    sched_file = folder / "scheduler.json"
    log = open(folder / "dask.log", "w")

    def start(args: list[str]) -> subprocess.Popen:
        return subprocess.Popen([sys.executable, "-m", "dask", *args], stdout=log,
                                stderr=subprocess.STDOUT, start_new_session=True)

    procs = [start(["scheduler", "--scheduler-file", str(sched_file), "--port", "0",
                    "--no-dashboard"])]
    try:
        end = time.monotonic() + 60
        while not sched_file.exists():
            if time.monotonic() > end:
                raise TimeoutError(f"{sched_file} not written within 60 s")
            time.sleep(0.2)
        address = json.loads(sched_file.read_text())["address"]
        for _ in range(workers):
            procs.append(start(["worker", address, "--nthreads", "1", "--no-nanny",
                                "--no-dashboard"]))
        yield address, procs
    finally:
        for p in procs:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
        log.close()
