"""Parameter sweeps and Monte Carlo campaigns on Dask.

Each point of the campaign is a :class:`Scenario` (plain data, so it ships to any worker). The
points run on a Dask ``LocalCluster`` by default or on the scheduler at ``scheduler``; each
finished point is written at once as one Parquet part ``results/<key>.parquet`` and read back
(an unreadable part is recomputed on resume), so an interrupted campaign resumes where it
stopped and loses nothing. A point that fails (an infeasible synthesis, an invalid rate) is a
row with its status and message; every part has one schema (floats stay floats, NaN for a
missing value), so ``pd.read_parquet(DIR / "results")`` reads the whole table. A campaign
folder is bound to its specification (``campaign.json``): a different one is refused.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import os
import time
from pathlib import Path
from typing import Any, Callable, Sequence

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from .errors import ObsMujocoError, OutputError, ScenarioError
from .metrics import run_metrics
from .runner import package_versions, run_scenario
from .run import Run
from .scenario import Scenario

SCHEDULER_TIMEOUT = 10.0   # s


def points(name: str, controller: str | None, varied: Sequence[dict[str, Any]],
           seeds: Sequence[int], fixed: dict[str, Any] | None = None) -> list[Scenario]:
    """Each varied combination (see :func:`obs_mujoco.variation.combinations`) with each seed
    and the fixed settings, validated up front (a bad name or value raises
    :class:`ScenarioError` before anything runs)."""
    out = []
    for combo in varied or [{}]:
        for seed in seeds:
            out.append(Scenario.make(name, controller, dict(fixed or {}, **combo, seed=seed)))
    return out


def grid(**axes: Sequence[Any]) -> list[dict[str, Any]]:
    """The Cartesian product of setting values, for :func:`points`."""
    keys = list(axes)
    return [dict(zip(keys, values)) for values in itertools.product(*axes.values())]


def point_key(sc: Scenario) -> str:
    """A stable name for a point: a hash of scenario, controller and settings."""
    text = json.dumps([sc.name, sc.controller, sorted(sc.settings().items())], default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _float(v: Any) -> float:
    return float("nan") if v is None else float(v)


def evaluate_point(sc: Scenario) -> dict[str, Any]:
    """Simulate one point (divergence is a result, not an error) and flatten its metrics; a
    point that cannot run is a row with status ``error`` and the message."""
    row: dict[str, Any] = {"key": point_key(sc), "scenario": sc.name, "controller": sc.controller,
                           "status": "done", "message": "", "diverged_at": float("nan")}
    row.update({f"setting.{k}": v for k, v in sc.settings().items()})
    row.update({f"version.{k}": v for k, v in package_versions().items()})
    start = time.perf_counter()
    try:
        run = run_scenario(sc, raise_on_divergence=False)
    except ObsMujocoError as exc:
        return row | {"status": "error", "message": str(exc),
                      "wall_time": time.perf_counter() - start}
    row["wall_time"] = time.perf_counter() - start
    if run.diverged_at is not None:
        row.update(status="diverged", message=run.meta.get("divergence", ""),
                   diverged_at=_float(run.diverged_at))
    metrics = run.meta.get("metrics") or run_metrics(run)   # with the scenario's own group
    for group, values in metrics.items():
        for metric, v in values.items():
            row[f"{group}.{metric}"] = _float(v)
    row["units"] = json.dumps(metric_units(run, metrics))
    return row


def metric_units(run: Run, metrics: dict[str, dict[str, Any]]) -> dict[str, str]:
    """The unit of each metric column: tracking metrics in the tracked signal's unit (IAE in
    unit*s, ISE unit^2*s, ITAE unit*s^2, settling time s), input metrics in the input's unit
    ("mixed" when the inputs differ)."""
    out = {}
    inputs = set(run.units.get("u", {}).values())
    u_in = inputs.pop() if len(inputs) == 1 else "mixed"
    per = {"iae": "{u}*s", "ise": "({u})^2*s", "itae": "{u}*s^2", "rms": "{u}", "max": "{u}",
           "final": "{u}", "settling_time": "s", "energy": "({u})^2*s", "peak": "{u}",
           "total_variation": "{u}"}
    for group, values in metrics.items():
        if group == "input":
            unit = u_in
        else:
            g, _, name = group.partition("/")
            unit = run.units.get(g, {}).get(name, "")
        for metric in values:
            out[f"{group}.{metric}"] = per.get(metric, "{u}").format(u=unit) if unit else ""
    return out


def _write_part(results: Path, row: dict[str, Any]) -> None:
    """Write one row as a Parquet part and read its key back before it counts as done (with
    pyarrow directly: the client writes the parts while the workers compute, on the same cores,
    and pandas' round trip costs it 60 ms a part)."""
    tmp = results / f".{row['key']}.partial"
    pq.write_table(pa.Table.from_pylist([row]), tmp)
    back = pq.read_table(tmp, columns=["key"]).column("key").to_pylist()
    if back != [row["key"]]:
        raise OutputError(f"{tmp}: the part read back is not the row written")
    os.replace(tmp, results / f"{row['key']}.parquet")


def _readable(path: Path) -> bool:
    try:
        return len(pd.read_parquet(path)) == 1
    except Exception:  # noqa: BLE001 - any damage means: recompute
        return False


def done_keys(out_dir: str | Path) -> set[str]:
    """Points whose part reads back; damaged or empty parts are removed (recomputed)."""
    results = Path(out_dir) / "results"
    out = set()
    for p in sorted(results.glob("*.parquet")) if results.is_dir() else ():
        if _readable(p):
            out.add(p.stem)
        else:
            p.unlink()
    return out


def bind(out_dir: Path, spec: dict[str, Any]) -> None:
    """Bind the folder to the campaign's specification, or refuse a different one."""
    path = out_dir / "campaign.json"
    if path.is_file():
        old = json.loads(path.read_text())
        diff = [k for k in sorted(set(old) | set(spec)) if old.get(k) != spec.get(k)]
        if diff:
            shown = "; ".join(f"{k}: {old.get(k)!r} here, {spec.get(k)!r} asked" for k in diff)
            raise ScenarioError(f"{out_dir} holds another campaign ({shown}); choose another "
                                f"--out")
        return
    out_dir.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(spec, indent=2, default=str))


def specification(todo: list[Scenario], varied: Sequence[str] = ()) -> dict[str, Any]:
    """What a campaign folder is bound to: its points, the settings it varies and the package
    versions."""
    return {"points": sorted(point_key(sc) for sc in todo), "varied": list(varied),
            "scenarios": sorted({sc.name for sc in todo}),
            "controllers": sorted({str(sc.controller) for sc in todo}),
            "versions": dict(package_versions())}


def unify(results: Path) -> None:
    """Give every part the union of the parts' columns (a failed point has no metrics: they
    become NaN), so that the folder reads as one table. The columns come from the parts'
    schemas; only a part that lacks some is read and rewritten."""
    names = {p: pq.read_schema(p).names for p in sorted(results.glob("*.parquet"))}
    columns = list(dict.fromkeys(c for cols in names.values() for c in cols))
    for p, cols in names.items():
        missing = [c for c in columns if c not in cols]
        if missing:
            df = pd.read_parquet(p).assign(**{c: float("nan") for c in missing})[columns]
            tmp = p.with_name(f".{p.name}.partial")
            df.to_parquet(tmp, index=False)
            os.replace(tmp, p)


def load_results(out_dir: str | Path) -> pd.DataFrame:
    results = Path(out_dir) / "results"
    parts = sorted(results.glob("*.parquet")) if results.is_dir() else []
    if not parts:
        return pd.DataFrame()
    table = pd.read_parquet(results)
    spec = Path(out_dir) / "campaign.json"
    varied = json.loads(spec.read_text()).get("varied", []) if spec.is_file() else []
    order = [f"setting.{v}" for v in varied] + ["setting.seed"]
    order += [c for c in table.columns if c.startswith("setting.") and c not in order]
    order = [c for c in order if c in table]
    return table.sort_values(order, kind="stable").reset_index(drop=True)


def run_campaign(todo: list[Scenario], out_dir: str | Path, scheduler: str | None = None,
                 workers: int = 2, on_done: Callable[[dict[str, Any], int], None] | None = None,
                 varied: Sequence[str] = ()) -> pd.DataFrame:
    """Run the points not yet in ``out_dir/results`` and return the whole table;
    ``on_done(row, pending)`` after each point written. ``varied`` names the settings the
    campaign varies (for its report)."""
    from distributed import Client, LocalCluster, as_completed

    if not todo:
        raise ScenarioError("a campaign needs at least one point (--seeds must be >= 1)")
    out = Path(out_dir)
    bind(out, specification(todo, varied))
    results = out / "results"
    results.mkdir(parents=True, exist_ok=True)
    finished = done_keys(out)
    pending = [sc for sc in todo if point_key(sc) not in finished]
    if pending:
        cluster = None if scheduler else LocalCluster(n_workers=workers, threads_per_worker=1,
                                                      processes=True, dashboard_address=None)
        try:
            try:
                client = Client(scheduler or cluster, timeout=SCHEDULER_TIMEOUT)
            except (OSError, TimeoutError) as exc:
                raise ScenarioError(f"no Dask scheduler answers at {scheduler} within "
                                    f"{SCHEDULER_TIMEOUT:g} s ({exc})") from None
            with client:
                futures = [client.submit(evaluate_point, sc, pure=False) for sc in pending]
                for _, row in as_completed(futures, with_results=True):
                    _write_part(results, row)
                    if on_done is not None:
                        on_done(row, len(pending))
        finally:
            if cluster is not None:
                cluster.close()
    unify(results)
    return load_results(out_dir)
