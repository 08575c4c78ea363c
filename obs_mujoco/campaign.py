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
import logging
import os
import signal
import sys
import time
import uuid
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from .errors import ObsMujocoError, OutputError, ScenarioError
from .folders import CAMPAIGN_SPEC, check_campaign_folder, locked
from .metrics import run_metrics
from .run import Run
from .runner import package_versions, run_scenario
from .scenario import Scenario
from .variation import check_count

SCHEDULER_TIMEOUT = 10.0  # s
#: the dask setting (logging.distributed) the local workers read from their environment
WORKER_LOG_LEVEL = "DASK_LOGGING__DISTRIBUTED"
#: where parts that are not this campaign's points are moved (never deleted)
SET_ASIDE = "set_aside"
#: a list longer than this is shown by its length in a message
SHOWN_POINTS = 3


def points(
    name: str,
    controller: str | None,
    varied: Sequence[dict[str, Any]],
    seeds: Sequence[int],
    fixed: dict[str, Any] | None = None,
) -> list[Scenario]:
    """Each varied combination (see :func:`obs_mujoco.variation.combinations`) with each seed
    and the fixed settings, validated up front (a bad name or value, or more than
    :data:`~obs_mujoco.variation.MAX_CAMPAIGN_POINTS` points, raises :class:`ScenarioError`
    before anything runs). The run seed is the campaign's own axis (``seeds``)."""
    check_count(len(varied or [{}]) * len(seeds))
    if "seed" in (fixed or {}) or any("seed" in c for c in varied):
        raise ScenarioError(
            "the run seed is the campaign's own axis: give --seeds N for the "
            "seeds 0..N-1 (not --vary seed=... or --set seed=...)"
        )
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
    row: dict[str, Any] = {
        "key": point_key(sc),
        "scenario": sc.name,
        "controller": sc.controller,
        "status": "done",
        "message": "",
        "diverged_at": float("nan"),
    }
    row.update({f"setting.{k}": v for k, v in sc.settings().items()})
    row.update({f"version.{k}": v for k, v in package_versions().items()})
    start = time.perf_counter()
    try:
        with np.errstate(all="ignore"):  # a diverging point is a result, its overflows too
            run = run_scenario(sc, raise_on_divergence=False)
    except ObsMujocoError as exc:
        return row | {
            "status": "error",
            "message": str(exc),
            "units": "{}",
            "wall_time": time.perf_counter() - start,
        }
    row["wall_time"] = time.perf_counter() - start
    if run.diverged_at is not None:
        row.update(
            status="diverged",
            message=run.meta.get("divergence", ""),
            diverged_at=_float(run.diverged_at),
        )
    metrics = run.meta.get("metrics") or run_metrics(run)  # with the scenario's own group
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
    per = {
        "iae": "{u}*s",
        "ise": "({u})^2*s",
        "itae": "{u}*s^2",
        "rms": "{u}",
        "max": "{u}",
        "final": "{u}",
        "settling_time": "s",
        "energy": "({u})^2*s",
        "peak": "{u}",
        "total_variation": "{u}",
    }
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
    and pandas' round trip costs it 60 ms a part). The temporary name is this process's own."""
    path = results / f"{row['key']}.parquet"
    tmp = results / f".{row['key']}.partial-{os.getpid()}-{uuid.uuid4().hex[:8]}"
    try:
        pq.write_table(pa.Table.from_pylist([row]), tmp)
        back = pq.read_table(tmp, columns=["key"]).column("key").to_pylist()
        if back != [row["key"]]:
            raise OutputError(f"{tmp}: the part read back is not the row written")
        os.replace(tmp, path)
    except OSError as exc:
        raise OutputError(f"writing {path}: {exc.strerror or exc}") from None
    finally:
        tmp.unlink(missing_ok=True)


def _part_key(path: Path) -> str | None:
    """The key a part holds (None: not one readable row)."""
    try:
        keys = pq.read_table(path, columns=["key"]).column("key").to_pylist()
    except Exception:
        return None
    return keys[0] if len(keys) == 1 else None


def set_aside(
    out_dir: Path, path: Path, why: str, on_note: Callable[[str], None] | None = None
) -> Path:
    """Move a file out of the results into ``DIR/set_aside/`` (never deleted) and say so."""
    folder = out_dir / SET_ASIDE
    folder.mkdir(exist_ok=True)
    dest = folder / path.name
    n = 1
    while dest.exists():
        dest, n = folder / f"{path.stem}.{n}{path.suffix}", n + 1
    os.replace(path, dest)
    (on_note or _warn)(
        f"warning: {path} {why}; moved to {dest} (recomputed if it is a point of this campaign)"
    )
    return dest


def _warn(text: str) -> None:
    print(text, file=sys.stderr)


def done_keys(
    out_dir: str | Path,
    expected: set[str] | None = None,
    on_note: Callable[[str], None] | None = None,
) -> set[str]:
    """The points whose part reads back with its own key (the file's name) and, with
    ``expected``, is one of the campaign's points. A damaged part, a part under another
    point's name or a part of another campaign is set aside (:func:`set_aside`)."""
    out = Path(out_dir)
    results = out / "results"
    found = set()
    for p in sorted(results.glob("*.parquet")) if results.is_dir() else ():
        k = _part_key(p)
        if k is None:
            set_aside(out, p, "is not a readable campaign part", on_note)
        elif k != p.stem:
            set_aside(out, p, f"holds point {k}, not the point its name says", on_note)
        elif expected is not None and k not in expected:
            set_aside(out, p, "is not a point of this campaign", on_note)
        else:
            found.add(k)
    return found


def read_spec(out_dir: Path) -> dict[str, Any] | None:
    """The campaign.json of a folder (None: none); a damaged one is an I/O error (exit 3)."""
    path = out_dir / CAMPAIGN_SPEC
    if not path.is_file():
        return None
    try:
        spec = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise OutputError(
            f"{path}: unreadable campaign specification ({exc}); move it away or "
            f"choose another --out"
        ) from None
    if not isinstance(spec, dict):
        raise OutputError(
            f"{path}: not a campaign specification (a JSON object); move it away "
            f"or choose another --out"
        )
    return spec


def check_bound(out_dir: Path, spec: dict[str, Any]) -> None:
    """Refuse a folder bound to a different campaign (nothing is written)."""
    old = read_spec(out_dir)
    if old is None:
        return
    diff = [k for k in sorted(set(old) | set(spec)) if old.get(k) != spec.get(k)]
    if diff:
        shown = "; ".join(
            f"{k}: {_short(old.get(k))} here, {_short(spec.get(k))} asked" for k in diff
        )
        raise ScenarioError(f"{out_dir} holds another campaign ({shown}); choose another --out")


def _short(value: Any) -> str:
    return (
        f"{len(value)} points"
        if isinstance(value, list) and len(value) > SHOWN_POINTS
        else repr(value)
    )


def bind(out_dir: Path, spec: dict[str, Any]) -> None:
    """Bind the folder to the campaign's specification (written atomically), or refuse a
    different one."""
    check_bound(out_dir, spec)
    if read_spec(out_dir) is not None:
        return
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / CAMPAIGN_SPEC
    tmp = path.with_name(f".{path.name}.partial-{os.getpid()}-{uuid.uuid4().hex[:8]}")
    try:
        tmp.write_text(json.dumps(spec, indent=2, default=str))
        os.replace(tmp, path)
    except OSError as exc:
        raise OutputError(f"writing {path}: {exc.strerror or exc}") from None
    finally:
        tmp.unlink(missing_ok=True)


def specification(todo: list[Scenario], varied: Sequence[str] = ()) -> dict[str, Any]:
    """What a campaign folder is bound to: its points, the settings it varies and the package
    versions."""
    return {
        "points": sorted(point_key(sc) for sc in todo),
        "varied": list(varied),
        "scenarios": sorted({sc.name for sc in todo}),
        "controllers": sorted({str(sc.controller) for sc in todo}),
        "versions": dict(package_versions()),
    }


def parts(results: Path) -> list[Path]:
    """The Parquet parts of a results folder (other files are not read)."""
    return sorted(results.glob("*.parquet")) if results.is_dir() else []


def unify(results: Path) -> None:
    """Give every part one schema: the union of the parts' columns with one type each
    (a failed point has no metrics: they become null; a column that is text in one part and
    missing in another stays text), so that the folder reads as one table whatever the parts'
    order. Only a part whose schema differs is read and rewritten."""
    schemas = {p: pq.read_schema(p) for p in parts(results)}
    if not schemas:
        return
    common = pa.unify_schemas(
        [s.remove_metadata() for s in schemas.values()], promote_options="permissive"
    )
    for p, schema in schemas.items():
        if schema.remove_metadata().equals(common):
            continue
        table = pq.read_table(p)
        columns = [
            table.column(f.name).cast(f.type)
            if f.name in table.column_names
            else pa.nulls(len(table), f.type)
            for f in common
        ]
        tmp = p.with_name(f".{p.name}.partial-{os.getpid()}-{uuid.uuid4().hex[:8]}")
        try:
            pq.write_table(pa.Table.from_arrays(columns, schema=common), tmp)
            os.replace(tmp, p)
        finally:
            tmp.unlink(missing_ok=True)


def load_results(out_dir: str | Path) -> pd.DataFrame:
    """The campaign's table (its Parquet parts), sorted by the varied settings and the seed."""
    found = parts(Path(out_dir) / "results")
    if not found:
        return pd.DataFrame()
    table = pq.ParquetDataset([str(p) for p in found]).read().to_pandas()
    bound = read_spec(Path(out_dir)) or {}
    varied = bound.get("varied", [])
    order = [f"setting.{v}" for v in varied] + ["setting.seed"]
    order += [c for c in table.columns if c.startswith("setting.") and c not in order]
    order = [c for c in order if c in table]
    return table.sort_values(order, kind="stable").reset_index(drop=True)


def run_campaign(
    todo: list[Scenario],
    out_dir: str | Path,
    scheduler: str | None = None,
    workers: int = 2,
    on_done: Callable[[dict[str, Any], int], None] | None = None,
    varied: Sequence[str] = (),
    on_note: Callable[[str], None] | None = None,
) -> pd.DataFrame:
    """Run the points not yet in ``out_dir/results`` and return the whole table;
    ``on_done(row, pending)`` after each point written, ``on_note(text)`` for a part set
    aside. ``varied`` names the settings the campaign varies (for its report).

    The folder must be missing, empty or a campaign folder
    (:func:`~obs_mujoco.folders.check_campaign_folder`) and is locked for the campaign's
    duration (a second campaign on it fails at once, exit 3); the scheduler is reached before
    the folder is bound, so an unreachable one leaves nothing behind."""
    if not todo:
        raise ScenarioError("a campaign needs at least one point (--seeds must be >= 1)")
    out = check_campaign_folder(Path(out_dir))
    out.parent.mkdir(parents=True, exist_ok=True)
    spec = specification(todo, varied)
    with locked(out, "campaign"):
        check_bound(out, spec)
        finished = done_keys(out, set(spec["points"]), on_note)
        pending = [sc for sc in todo if point_key(sc) not in finished]
        if pending:
            _run_pending(pending, out, spec, scheduler, workers, on_done)
        else:
            bind(out, spec)
        unify(out / "results")
        return load_results(out)


def _run_pending(
    pending: list[Scenario],
    out: Path,
    spec: dict[str, Any],
    scheduler: str | None,
    workers: int,
    on_done: Callable[[dict[str, Any], int], None] | None,
) -> None:
    """Connect (a local cluster or ``scheduler``), bind the folder, then run and write each
    pending point as it finishes."""
    from distributed import Client, as_completed

    cluster = None if scheduler else _local_cluster(workers)
    try:
        try:
            client = Client(scheduler or cluster, timeout=SCHEDULER_TIMEOUT)
        except (OSError, TimeoutError) as exc:
            raise ScenarioError(
                f"no Dask scheduler answers at {scheduler} within {SCHEDULER_TIMEOUT:g} s ({exc})"
            ) from None
        with client:
            bind(out, spec)
            results = out / "results"
            results.mkdir(exist_ok=True)
            futures = [client.submit(evaluate_point, sc, pure=False) for sc in pending]
            for _, row in as_completed(futures, with_results=True):
                _write_part(results, row)
                if on_done is not None:
                    on_done(row, len(pending))
    finally:
        if cluster is not None:
            with _silenced("distributed"):  # its shutdown warnings say nothing to a user
                cluster.close()


def _local_cluster(workers: int) -> Any:
    """A local Dask cluster whose worker processes ignore SIGINT (an interrupt, which Ctrl-C
    sends to the whole process group, is this process's to handle: it closes the cluster) and
    log only errors (a point's failure is its row; the cancelled tasks of an interrupted
    campaign say nothing to a user)."""
    from distributed import LocalCluster

    handler = signal.signal(signal.SIGINT, signal.SIG_IGN)  # inherited by the processes
    level = os.environ.get(WORKER_LOG_LEVEL)
    os.environ[WORKER_LOG_LEVEL] = "error"  # read by each worker's dask
    try:
        return LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        )
    finally:
        signal.signal(signal.SIGINT, handler)
        if level is None:
            os.environ.pop(WORKER_LOG_LEVEL)
        else:
            os.environ[WORKER_LOG_LEVEL] = level


@contextmanager
def _silenced(logger: str) -> Iterator[None]:
    """Only errors of ``logger`` while the block runs."""
    log = logging.getLogger(logger)
    level = log.level
    log.setLevel(logging.ERROR)
    try:
        yield
    finally:
        log.setLevel(level)
