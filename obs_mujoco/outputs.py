"""One run written to its directory: run.npz, run.json (with metrics), run.rrd and a PNG."""
from __future__ import annotations

from pathlib import Path

from .figures import plot_run
from .loop import Progress
from .recording import write_rrd
from .run import Run
from .runner import run_scenario
from .scenario import Scenario


def run_to_dir(scenario: Scenario, out_dir: str | Path, record: bool = True,
               progress: Progress | None = None) -> Run:
    """Simulate and write everything, also (and especially) when the run diverges: the arrays
    up to the divergence are saved and ``run.json`` names its time and state."""
    out = Path(out_dir)
    setup = scenario.build()
    run = run_scenario(scenario, setup=setup, raise_on_divergence=False, progress=progress)
    run.save(out)
    if record:
        v = setup.view
        write_rrd(run, out / "run.rrd", setup.rig.plant, v.ghost, name=scenario.name,
                  paths=v.paths, scene=v.scene)
    plot_run(run, out / "run.png")
    return run
