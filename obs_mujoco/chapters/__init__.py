"""The chapters of the testbed, listed explicitly. Each is a package with ``model.py`` (the
book model, its environment, MJCF generators), ``scenarios.py`` (registration and controller
factories), ``claims.py`` (the claims ledger and its figures) and ``README.md`` (the chapter in
this project's words: model, scenario, the source's gaps and their resolution, what reproduces).
"""
from __future__ import annotations

import importlib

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
    """Import every chapter's scenarios and claims (they register themselves)."""
    for package in CHAPTERS.values():
        for module in ("scenarios", "claims"):
            importlib.import_module(f"{__name__}.{package}.{module}")
