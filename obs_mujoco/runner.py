"""A registered scenario from settings to a finished :class:`Run`: build, simulate, then attach
the settings, derived signals, metrics and provenance."""
from __future__ import annotations

import importlib.metadata
from functools import lru_cache

from .errors import SimulationDiverged
from .loop import Progress, simulate
from .metrics import run_metrics
from .rig import Setup
from .run import Run
from .scenario import Scenario

PACKAGES = ("obs-mujoco", "mujoco", "pin", "numpy", "scipy", "cvxpy", "rerun-sdk")


@lru_cache(maxsize=1)
def package_versions() -> dict[str, str]:
    out = {}
    for p in PACKAGES:
        try:
            out[p] = importlib.metadata.version(p)
        except importlib.metadata.PackageNotFoundError:
            out[p] = "not installed"
    return out


def model_files(setup: Setup) -> dict[str, str]:
    """Every model file the run read (the plant's MJCF, the nominal models' of the controller
    context) with its SHA-256."""
    out = dict(getattr(setup.rig.plant, "model_files", {}))
    for value in vars(setup.context).values() if hasattr(setup.context, "__dict__") else ():
        out.update(getattr(value, "model_files", {}))
    return out


def complete(run: Run, scenario: Scenario, setup: Setup) -> Run:
    """Attach to a simulated run what makes it a scenario's run: settings, view, versions, model
    files, the synthesis record, derived signals and metrics."""
    run.meta.update(scenario=scenario.name, controller=scenario.controller,
                    settings=scenario.settings(),
                    tracking=setup.view.tracking, panels=list(setup.view.panels),
                    time_unit=setup.view.time_unit,
                    versions=dict(package_versions()))
    run.meta["models"] = model_files(setup)
    if setup.controller.synthesis is not None:
        run.meta["synthesis"] = setup.controller.synthesis
    if setup.view.derived is not None and len(run.t):
        run.arrays["signals"].update(setup.view.derived(run))
    run.meta["metrics"] = run_metrics(run)
    own = scenario.definition.metrics
    if own is not None and len(run.t) > 1:
        run.meta["metrics"]["scenario"] = own(run)
    return run


def run_scenario(scenario: Scenario, *, setup: Setup | None = None,
                 raise_on_divergence: bool = True, progress: Progress | None = None) -> Run:
    """Simulate ``scenario`` (or its ``setup``, already built: the caller keeps the plant, e.g.
    for the recording). A diverged run raises :class:`SimulationDiverged` carrying the partial
    run, complete with its metadata, or is returned with ``raise_on_divergence=False``."""
    setup = setup or scenario.build()
    settings = scenario.settings()
    try:
        run = simulate(setup.rig, setup.controller, seed=int(settings["seed"]),
                       monitors=setup.monitors, progress=progress)
        failure = None
    except SimulationDiverged as exc:
        run, failure = exc.run, exc
    complete(run, scenario, setup)
    if failure is not None and raise_on_divergence:
        raise failure
    return run
