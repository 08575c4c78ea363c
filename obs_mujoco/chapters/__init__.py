"""The chapters of the testbed, listed explicitly. Each is a package with ``model.py`` (the
book model, its environment, MJCF generators), ``scenarios.py`` (registration and controller
factories), ``claims.py`` (the claims ledger and its figures) and ``README.md`` (the chapter in
this project's words: model, scenario, the source's gaps and their resolution, what reproduces).

Adding a chapter (``tests/test_layout.py`` checks the steps marked *):

1. * A package ``chNN_<topic>`` here with the four parts above, and its id in :data:`CHAPTERS`
   (the registry is explicit: nothing is discovered).
2. ``model.py``: the book's model as an ODE, discrete-time or MJCF plant behind
   :class:`~obs_mujoco.plants.Plant`; every signal named, with its unit.
3. ``scenarios.py``: each scenario registered once with
   :func:`~obs_mujoco.scenario.register`, its settings validated (bounds, choices) and its
   controllers as :class:`~obs_mujoco.scenario.ControllerDef` with gains dataclasses; faults and
   noise address channels by name.
4. * ``claims.py``: :func:`~obs_mujoco.claims.describe` the chapter, then declare each row with the
   book's words verbatim (or none), where the book says it, its criterion and its figure.
5. * ``README.md``: the gaps as anchors ``g<N>`` that the code cites as ``README#g<N>``, and a
   "what reproduces" section that follows the rows.
6. * The main README's chapter table row with the ledger's status counts, and the pins in
   ``tests/data/ledger_pins.json`` (``OBS_MUJOCO_REPIN=1``).
7. * ``atlas.py``: the chapter's robustness atlas (:func:`~obs_mujoco.atlas.declare`): its
   survival criterion (the book's claim, or why this bound, also in the README), the book's
   design and the baseline, at least five axes and the two of its 2-D map.
"""

from __future__ import annotations

import importlib
import os
import re
from pathlib import Path

#: chapter id -> package name under ``obs_mujoco.chapters``
CHAPTERS = {
    "demo": "demo_pendulum",
    "ch01": "ch01_power_system",
    "ch02": "ch02_wind_turbine",
    "ch03": "ch03_dg_graphical_games",
    "ch04": "ch04_anaerobic_digestion",
    "ch05": "ch05_mobile_robot",
    "ch06": "ch06_flexible_arm",
    "ch07": "ch07_manipulator",
    "ch08": "ch08_spacecraft_attitude",
    "ch09": "ch09_mars_rendezvous_fdi",
    "ch10": "ch10_vehicle_lateral_uio",
}


def load_all() -> None:
    """Import every chapter's scenarios, claims and atlas (they register themselves)."""
    for package in CHAPTERS.values():
        for module in ("scenarios", "claims", "atlas"):
            if module != "atlas" or (Path(__file__).parent / package / "atlas.py").is_file():
                importlib.import_module(f"{__name__}.{package}.{module}")


#: a reference to a chapter's README in a text shown to users: ``README#g4``,
#: ``README.md#g4`` or ``chapters/ch07_manipulator/README.md#g4``
_README_REF = re.compile(r"(?:(?:obs_mujoco/)?chapters/(\w+)/)?README(?:\.md)?#([\w-]+)")


def readme(chapter: str) -> Path:
    """The README of a chapter (``ch07``), where the package is installed."""
    return Path(__file__).resolve().parent / CHAPTERS[chapter] / "README.md"


def link_readmes(text: str, chapter: str, base: Path | None = None, markdown: bool = False) -> str:
    """``text`` with every README reference turned into a path that opens: with ``markdown`` a
    link relative to ``base`` (the report's folder), else a path relative to the working folder
    when the README is below it and absolute otherwise. A reference naming another chapter's
    package points to that chapter's README."""
    packages = {v: k for k, v in CHAPTERS.items()}
    where = (base or Path.cwd()).resolve()

    def path(m: re.Match[str]) -> str:
        target = readme(packages.get(m.group(1) or "", chapter))
        rel = os.path.relpath(target, where)
        if markdown:
            return f"[{m.group(0)}]({rel}#{m.group(2)})"
        return f"{target if rel.startswith('..') else rel}#{m.group(2)}"

    return _README_REF.sub(path, text)
