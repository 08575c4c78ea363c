"""Benchmark figures: ratios measured in one process, in one run (never timed assertions).

Each script in ``benchmarks/`` defines ``NAME``, ``TARGET``, ``UNIT`` and ``measure() -> float``;
:func:`run_all` imports them, measures, and writes ``bench.json`` mapping every name to
``{"value", "target", "unit", "meets"}`` (a figure whose script sets ``HIGHER_IS_BETTER`` meets
its target from above, every other from below) (``value`` null with a ``note`` when a figure needs a
chapter that is not there yet).
"""

from __future__ import annotations

import importlib.util
import json
import platform
import time
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any

from .errors import OutputError

if TYPE_CHECKING:
    from .scenario import Scenario

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
ORDER = (
    "plain_loop_ratio",
    "loop_overhead",
    "recording_cost",
    "ode_step_ratio",
    "flexible_arm_ratio",
    "flexible_arm_ode_s",
    "scaling",
    "campaign_speedup",
    "peak_memory_mb",
    "reproduce_all_s",
)


def best_time(fn: Callable[[], object], repeat: int = 3) -> float:
    """Smallest wall time of ``repeat`` calls (the least disturbed by the rest of the machine)."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _load(path: Path) -> ModuleType:
    spec = importlib.util.spec_from_file_location(f"benchmarks.{path.stem}", path)
    if spec is None or spec.loader is None:
        raise OutputError(f"cannot load the benchmark {path}")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def run_all(out: Path, on_figure: Callable[[str], None] | None = None) -> dict[str, dict]:
    mods = {m.NAME: m for m in (_load(p) for p in sorted(BENCHMARKS.glob("*.py")))}
    figures: dict[str, Any] = {}
    for name in ORDER:
        if on_figure is not None:
            on_figure(name)
        mod = mods.get(name)
        if mod is None:
            figures[name] = {
                "value": None,
                "target": None,
                "unit": "",
                "note": "no benchmark script yet",
            }
            continue
        value, note = mod.measure()
        higher = getattr(mod, "HIGHER_IS_BETTER", False)
        meets = None if value is None else (value >= mod.TARGET if higher else value <= mod.TARGET)
        figures[name] = {
            "value": value,
            "target": mod.TARGET,
            "unit": mod.UNIT,
            "meets": meets,
            "higher_is_better": higher,
            "note": note,
        }
    result = {
        "machine": f"{platform.machine()}, {platform.processor() or 'cpu'}, "
        f"Python {platform.python_version()}",
        **figures,
    }
    out.write_text(json.dumps(result, indent=2))
    return result


def closed_loop_step(scenario: Scenario, record: bool) -> float:
    """Seconds per control step of a run: simulate and (``record``) write the .rrd. Building the
    scenario (parsing the MJCF, once per run) is outside the timed part."""
    import tempfile

    from .recording import write_rrd
    from .runner import run_scenario

    best = float("inf")
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(3):
            setup = scenario.build()
            t0 = time.perf_counter()
            run = run_scenario(scenario, setup=setup)
            if record:
                write_rrd(run, Path(tmp) / "run.rrd", setup.rig.plant, setup.view.ghost)
            best = min(best, (time.perf_counter() - t0) / (len(run.t) - 1))
    return best


def bare_robot_step(mjcf: str | Path, steps: int = 4000) -> float:
    """Seconds for one mj_step plus one crba plus one nonLinearEffects on the same model."""
    import mujoco
    import numpy as np
    import pinocchio as pin

    m = mujoco.MjModel.from_xml_path(str(mjcf))
    d = mujoco.MjData(m)
    model = pin.buildModelFromMJCF(str(mjcf))
    data = model.createData()
    q, v = pin.neutral(model), np.zeros(model.nv)

    def once() -> None:
        for _ in range(steps):
            mujoco.mj_step(m, d)
            pin.crba(model, data, q)
            pin.nonLinearEffects(model, data, q, v)

    return best_time(once) / steps


def timed_run(scenario: Scenario, warm_up: Scenario) -> tuple[float, float]:
    """Wall time of one whole run and its time per control step, after ``warm_up`` (a short
    run that compiles the numba kernels or loads them from the cache)."""
    from .runner import run_scenario

    run_scenario(warm_up)
    t0 = time.perf_counter()
    run = run_scenario(scenario)
    wall = time.perf_counter() - t0
    return wall, wall / (len(run.t) - 1)
