"""Several controllers on one scenario in one call: the registered ones by name (with gain
overrides) and your own objects side by side, with an overlay figure."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from controllers.base import Controller

from .figures import plot_overlay
from .run import Run
from .runner import run_scenario
from .scenario import Scenario


def compare(
    scenario: str,
    controllers: dict[str, str | Controller | None],
    settings: dict[str, Any] | None = None,
    figure: str | Path | None = None,
) -> dict[str, Run]:
    """The run of each controller: a value is a registered controller's name (None: the
    scenario's default) or a :class:`~controllers.base.Controller` object of your own; the
    scenario ``settings`` are shared. With ``figure``, the tracked signals, the inputs and the
    scenario's panels of every run on shared axes are written there."""
    runs = {}
    for label, c in controllers.items():
        if isinstance(c, Controller):
            runs[label] = run_scenario(
                Scenario.make(scenario, None, settings or {}),
                controller=c,
                raise_on_divergence=False,
            )
        else:
            runs[label] = run_scenario(
                Scenario.make(scenario, c, settings or {}), raise_on_divergence=False
            )
    if figure is not None and runs:
        first = next(iter(runs.values()))
        paths = [m for m, _ in first.meta["tracking"]] + [f"u/{u}" for u in first.arrays["u"]]
        plot_overlay(
            runs, paths, figure, f"{scenario}: {', '.join(runs)}", dict(first.meta["tracking"])
        )
    return runs
