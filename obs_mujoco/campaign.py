"""Parameter sweeps and Monte Carlo campaigns on Dask.

Each point of the campaign is a :class:`Scenario` (plain data, so it ships to any worker). The
points run on a Dask ``LocalCluster`` by default or on the scheduler at ``scheduler``; each
finished point is written at once as one Parquet part ``results/<key>.parquet``, so an interrupted
campaign resumes where it stopped and loses nothing. ``load_results`` reads the whole table.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import os
from pathlib import Path
from typing import Any, Callable, Sequence

import pandas as pd

from .metrics import run_metrics
from .runner import run_scenario
from .scenario import Scenario


def points(name: str, controller: str | None, grid: dict[str, Sequence[Any]],
           seeds: Sequence[int], fixed: dict[str, Any] | None = None) -> list[Scenario]:
    """Every combination of the grid values and seeds, validated up front."""
    keys = list(grid)
    out = []
    for values in itertools.product(*(grid[k] for k in keys)):
        for seed in seeds:
            settings = dict(fixed or {}, **dict(zip(keys, values)), seed=seed)
            out.append(Scenario.make(name, controller, settings))
    return out


def point_key(sc: Scenario) -> str:
    """A stable name for a point: a hash of scenario, controller and settings."""
    text = json.dumps([sc.name, sc.controller, sorted(sc.settings().items())], default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def evaluate_point(sc: Scenario) -> dict[str, Any]:
    """Simulate one point (divergence is a result, not an error) and flatten its metrics."""
    run = run_scenario(sc, raise_on_divergence=False)
    row: dict[str, Any] = {"key": point_key(sc), "scenario": sc.name,
                           "controller": sc.controller, "diverged_at": run.diverged_at}
    row.update({f"setting.{k}": v for k, v in sc.settings().items()})
    for group, values in run_metrics(run).items():
        for metric, v in values.items():
            row[f"{group}.{metric}"] = v
    return row


def _write_part(results: Path, row: dict[str, Any]) -> None:
    tmp = results / f".{row['key']}.partial"
    pd.DataFrame([row]).to_parquet(tmp, index=False)
    os.replace(tmp, results / f"{row['key']}.parquet")


def done_keys(out_dir: str | Path) -> set[str]:
    results = Path(out_dir) / "results"
    return {p.stem for p in results.glob("*.parquet")} if results.is_dir() else set()


def load_results(out_dir: str | Path) -> pd.DataFrame:
    results = Path(out_dir) / "results"
    parts = sorted(results.glob("*.parquet")) if results.is_dir() else []
    if not parts:
        return pd.DataFrame()
    return pd.concat([pd.read_parquet(p) for p in parts], ignore_index=True)


def run_campaign(todo: list[Scenario], out_dir: str | Path, scheduler: str | None = None,
                 workers: int = 2,
                 on_done: Callable[[int, int], None] | None = None) -> pd.DataFrame:
    """Run the points not yet in ``out_dir/results`` and return the whole table."""
    from distributed import Client, LocalCluster, as_completed

    results = Path(out_dir) / "results"
    results.mkdir(parents=True, exist_ok=True)
    finished = done_keys(out_dir)
    pending = [sc for sc in todo if point_key(sc) not in finished]
    if pending:
        cluster = None if scheduler else LocalCluster(n_workers=workers, threads_per_worker=1,
                                                      processes=True, dashboard_address=None)
        try:
            with Client(scheduler or cluster) as client:
                futures = [client.submit(evaluate_point, sc, pure=False) for sc in pending]
                for i, fut in enumerate(as_completed(futures), 1):
                    _write_part(results, fut.result())
                    if on_done is not None:
                        on_done(i, len(pending))
        finally:
            if cluster is not None:
                cluster.close()
    return load_results(out_dir)
