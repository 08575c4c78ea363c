"""One run written to its directory: run.npz, run.json (with metrics), run.rrd and a PNG."""
from __future__ import annotations

from pathlib import Path
from typing import Callable

from .errors import SimulationDiverged
from .figures import plot_run
from .loop import simulate
from .metrics import run_metrics
from .recording import write_rrd
from .run import Run
from .scenario import Scenario


def run_to_dir(scenario: Scenario, out_dir: str | Path, record: bool = True,
               progress: Callable[[float], None] | None = None) -> Run:
    """Simulate and write everything, also (and especially) when the run diverges: the arrays
    up to the divergence are saved and ``run.json`` names its time and state."""
    out = Path(out_dir)
    setup = scenario.build()
    try:
        run = simulate(scenario, setup=setup, progress=progress)
    except SimulationDiverged as exc:
        run = exc.run
    run.meta["metrics"] = run_metrics(run)
    own = scenario.definition.metrics
    if own is not None and len(run.t) > 1:
        run.meta["metrics"]["scenario"] = own(run)
    run.save(out)
    if record:
        write_rrd(run, out / "run.rrd", setup.plant, setup.ghost, name=scenario.name,
                  paths=setup.paths, scene=setup.scene)
    plot_run(run, out / "run.png")
    return run
