"""A registered scenario from settings to a finished :class:`Run`: build, simulate, then attach
the settings, derived signals, metrics and provenance."""

from __future__ import annotations

import importlib.metadata
import platform
import re
import subprocess
from functools import lru_cache
from pathlib import Path

from controllers.base import Controller

from .errors import SimulationDiverged
from .loop import Progress, simulate
from .metrics import metric_notes, metrics_window, run_metrics
from .rig import Setup
from .run import Run
from .scenario import Scenario

SOLVERS_AND_KERNELS = ("scs",)  # used through cvxpy, not declared by obs-mujoco itself


def _dependencies() -> list[str]:
    """obs-mujoco and every distribution it declares (extras excluded), by name."""
    try:
        reqs = importlib.metadata.requires("obs-mujoco") or []
    except importlib.metadata.PackageNotFoundError:
        reqs = []
    names = [re.split(r"[\s\[<>=!~;]", r, maxsplit=1)[0] for r in reqs if "extra ==" not in r]
    return ["obs-mujoco", *names, *SOLVERS_AND_KERNELS]


@lru_cache(maxsize=1)
def package_versions() -> dict[str, str]:
    """The installed version of obs-mujoco and of every dependency it declares."""
    out = {}
    for p in _dependencies():
        try:
            out[p] = importlib.metadata.version(p)
        except importlib.metadata.PackageNotFoundError:
            out[p] = "not installed"
    return out


@lru_cache(maxsize=1)
def provenance() -> dict[str, str | None]:
    """Python, the platform and, when run from a git checkout, its commit (with ``+dirty`` when
    the tree has changes)."""
    root = Path(__file__).resolve().parents[1]
    commit = None
    try:
        head = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5
        )
        if head.returncode == 0:
            dirty = subprocess.run(
                ["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                capture_output=True,
                text=True,
                timeout=5,
            ).stdout.strip()
            commit = head.stdout.strip() + ("+dirty" if dirty else "")
    except (OSError, subprocess.TimeoutExpired):
        pass
    return {
        "python": platform.python_version(),
        "platform": platform.platform(),
        "git_commit": commit,
    }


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
    settings = scenario.settings()
    if not settings["duration"]:  # name the horizon actually run
        settings["duration"] = setup.rig.horizon
    run.meta.update(
        scenario=scenario.name,
        controller=scenario.controller,
        settings=settings,
        tracking=setup.view.tracking,
        panels=list(setup.view.panels),
        time_unit=setup.view.time_unit,
        events=list(setup.view.events) + list(setup.built().events),
        time_display=setup.view.time_display,
        paths={k: list(v) for k, v in setup.view.paths.items()},
        versions=dict(package_versions()),
        provenance=dict(provenance()),
    )
    v = setup.view
    run.meta["figure"] = {
        "estimates": [[e, list(n)] for e, n in v.estimates],
        "overlays": [[t, list(ps)] for t, ps in v.overlays],
        "categories": [[c, list(labels)] for c, labels in v.categories],
        "thresholds": [list(th) for th in v.thresholds],
        "log": list(v.log),
        "emphasis": list(v.emphasis),
    }
    run.meta["models"] = model_files(setup)
    if setup.challenges:
        run.meta["challenges"] = setup.challenges
    if setup.built().synthesis is not None:
        run.meta["synthesis"] = setup.built().synthesis
    if setup.view.derived is not None and len(run.t):
        derived = setup.view.derived(run)
        run.arrays["signals"].update(derived)
        run.units.setdefault("signals", {}).update(
            {n: u for n, u in setup.view.derived_units.items() if n in derived}
        )
    run.meta["metrics"] = run_metrics(run)
    run.meta["metrics_window"] = list(metrics_window(run))
    run.meta["metric_notes"] = metric_notes(run)
    own = scenario.definition.metrics
    if own is not None and len(run.t) > 1:
        run.meta["metrics"]["scenario"] = own(run)
    return run


def run_scenario(
    scenario: Scenario,
    *,
    setup: Setup | None = None,
    controller: Controller | None = None,
    raise_on_divergence: bool = True,
    progress: Progress | None = None,
) -> Run:
    """Simulate ``scenario`` (or its ``setup``, already built: the caller keeps the plant, e.g.
    for the recording) with its controller, or with ``controller`` (your own, wired by the names
    it declares). A diverged run raises :class:`SimulationDiverged` carrying the partial run,
    complete with its metadata, or is returned with ``raise_on_divergence=False``."""
    setup = setup or scenario.build()
    if controller is not None:
        setup.controller = controller
    settings = scenario.settings()
    try:
        run = simulate(
            setup.rig,
            setup.built(),
            seed=int(settings["seed"]),
            monitors=setup.monitors,
            progress=progress,
        )
        failure = None
    except SimulationDiverged as exc:
        run, failure = exc.run, exc
    complete(run, scenario, setup)
    if controller is not None:
        run.meta["controller"] = f"{type(controller).__name__} (own controller)"
    if failure is not None and raise_on_divergence:
        raise failure
    return run
