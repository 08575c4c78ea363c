"""The robustness atlas: how far each chapter's design survives each challenge, against its
baseline.

A chapter declares its atlas (:class:`ChapterAtlas`, :func:`declare`): the scenario, the
survival criterion, the book's design and the baseline, the axes (challenges or the chapter's
own settings) with their range and resolution, and the two principal axes of its 2-D map. The
atlas searches each (design, axis) for its boundary (:mod:`.boundary`), all searches' rounds
together as one batch of runs on Dask, and evaluates the map as a grid. Every run is a Parquet
row under ``DIR/results`` (its settings and challenges, seed, metrics), so an interrupted
atlas resumes with the runs it lacks and gives the same atlas.
"""

from __future__ import annotations

import json
import os
import uuid
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from .boundary import Boundary, Search, holds_share, search
from .challenges import is_challenge, kind_of
from .errors import OutputError, ScenarioError
from .folders import ATLAS_SPEC, check_atlas_folder, locked
from .scenario import Scenario, Value
from .survival import Survival


@dataclass(frozen=True)
class Design:
    """A design the atlas evaluates: a label, the scenario controller (None: the default) and
    its settings, and its own criterion where it differs from the chapter's (a monitor of the
    same run, e.g. ch10's UIO against a Luenberger observer)."""

    label: str
    controller: str | None = None
    settings: tuple[tuple[str, Value], ...] = ()
    survival: Survival | None = None


@dataclass(frozen=True)
class Axis:
    """One axis: a challenge or a scenario setting, its severity growing from ``nominal``
    (default: the challenge's neutral value, or the setting's default) to ``extreme``, found to
    ``resolution`` (whole steps when ``integer``), over ``seeds`` runs at each severity."""

    key: str
    extreme: float
    resolution: float
    nominal: float | None = None
    integer: bool = False
    seeds: int = 1
    unit: str = ""


@dataclass(frozen=True)
class ChapterAtlas:
    """A chapter's atlas declaration (see the module doc); ``why`` says where the criterion's
    bound comes from (the book's claim, or why this bound)."""

    chapter: str
    scenario: str
    survival: Survival
    why: str
    design: Design
    baseline: Design | None
    axes: tuple[Axis, ...]
    grid: tuple[str, str]
    settings: tuple[tuple[str, Value], ...] = ()

    def designs(self) -> tuple[Design, ...]:
        return (self.design,) if self.baseline is None else (self.design, self.baseline)

    def criterion_of(self, design: Design) -> Survival:
        return design.survival or self.survival

    def axis(self, key: str) -> Axis:
        for a in self.axes:
            if a.key == key:
                return a
        raise ScenarioError(
            f"the {self.chapter} atlas has no axis '{key}'", [a.key for a in self.axes], given=key
        )


_ATLASES: dict[str, ChapterAtlas] = {}


def declare(atlas: ChapterAtlas) -> ChapterAtlas:
    """Register a chapter's atlas (its axes checked against the scenario now)."""
    if atlas.chapter in _ATLASES:
        raise ScenarioError(f"the {atlas.chapter} atlas is declared twice")
    for axis in atlas.axes:
        _ = severity_point(atlas, atlas.design, axis, nominal(atlas, axis), 0)
    _ATLASES[atlas.chapter] = atlas
    return atlas


def atlases() -> dict[str, ChapterAtlas]:
    from .scenario import registry

    registry()  # loads the chapters, which declare their atlases
    return dict(sorted(_ATLASES.items(), key=lambda kv: kv[0]))


def select(target: str) -> list[ChapterAtlas]:
    """The atlases of ``all``, a chapter (``ch07``) or the chapter of a scenario."""
    found = atlases()
    if target == "all":
        return list(found.values())
    if target in found:
        return [found[target]]
    by_scenario = [a for a in found.values() if a.scenario == target]
    if by_scenario:
        return by_scenario
    raise ScenarioError(
        f"no atlas for '{target}'",
        ["all", *found, *(a.scenario for a in found.values())],
        given=target,
    )


def nominal(atlas: ChapterAtlas, axis: Axis) -> float:
    """Where an axis's severity starts: its declared nominal, the challenge's neutral value or
    the scenario setting's default."""
    if axis.nominal is not None:
        return axis.nominal
    if is_challenge(axis.key):
        return kind_of(axis.key)[0].neutral
    value = Scenario(atlas.scenario).settings()[axis.key]
    return float(value)


def severity_point(
    atlas: ChapterAtlas, design: Design, axis: Axis, value: float, seed: int
) -> Scenario:
    """The run of ``design`` at severity ``value`` of ``axis`` (and ``seed``)."""
    v: Value = int(value) if axis.integer else float(value)
    settings = dict(atlas.settings) | dict(design.settings) | {"seed": seed}
    return Scenario.make(atlas.scenario, design.controller, settings | {axis.key: v})


def grid_point(
    atlas: ChapterAtlas, design: Design, values: dict[str, float], seed: int
) -> Scenario:
    """The run of ``design`` at one node of the 2-D map."""
    settings: dict[str, Any] = dict(atlas.settings) | dict(design.settings) | {"seed": seed}
    for key, value in values.items():
        settings[key] = int(value) if atlas.axis(key).integer else float(value)
    return Scenario.make(atlas.scenario, design.controller, settings)


@dataclass(frozen=True)
class Options:
    """How hard the atlas looks: ``resolution`` multiplies each continuous axis's own,
    ``seeds`` (0: each axis's own) the runs per severity of a random axis, ``grid`` the map's
    nodes per axis."""

    resolution: float = 1.0
    seeds: int = 0
    grid: int = 5
    axes: tuple[str, ...] = ()
    designs: tuple[str, ...] = ()

    @classmethod
    def quick(cls, **changes: Any) -> Options:
        """A coarse look (4 x the continuous axes' resolution, 2 seeds, a 3 x 3 map)."""
        return replace(cls(resolution=4.0, seeds=2, grid=3), **changes)

    def seeds_of(self, axis: Axis) -> int:
        return axis.seeds if self.seeds == 0 or axis.seeds == 1 else self.seeds

    def resolution_of(self, axis: Axis) -> float:
        """A continuous axis's resolution times the factor; an integer axis keeps its own
        (whole steps: a coarser one saves a round or two and loses the boundary)."""
        return axis.resolution if axis.integer else axis.resolution * self.resolution


# ----------------------------------------------------------------------------- running points
class Points:
    """The runs of an atlas folder: those already in ``results/`` are read, the others run on
    Dask (a local cluster of ``workers`` processes, or ``scheduler``), each row written as it
    finishes (:func:`~obs_mujoco.campaign.evaluate_point`)."""

    def __init__(self, out: Path, client: Any) -> None:
        from .campaign import done_keys

        self.results = out / "results"
        self.results.mkdir(parents=True, exist_ok=True)
        self.client = client
        self.rows: dict[str, dict[str, Any]] = {}
        for key in done_keys(out):
            self.rows[key] = pq.read_table(self.results / f"{key}.parquet").to_pylist()[0]

    def run(self, todo: Sequence[Scenario], on_done: Callable[[int], None] | None = None) -> None:
        from distributed import as_completed

        from .campaign import _write_part, evaluate_point, point_key

        pending = {point_key(sc): sc for sc in todo if point_key(sc) not in self.rows}
        futures = [self.client.submit(evaluate_point, sc, pure=False) for sc in pending.values()]
        for _, row in as_completed(futures, with_results=True):
            _write_part(self.results, row)
            self.rows[row["key"]] = row
            if on_done is not None:
                on_done(len(pending))

    def row(self, sc: Scenario) -> dict[str, Any]:
        from .campaign import point_key

        return self.rows[point_key(sc)]


@contextmanager
def points_on(out: Path, scheduler: str | None, workers: int) -> Iterator[Points]:
    """A :class:`Points` of the folder, its client open while the block runs."""
    from distributed import Client

    from .campaign import SCHEDULER_TIMEOUT, _local_cluster, _silenced

    cluster = None if scheduler else _local_cluster(workers)
    try:
        try:
            client = Client(scheduler or cluster, timeout=SCHEDULER_TIMEOUT)
        except (OSError, TimeoutError) as exc:
            raise ScenarioError(
                f"no Dask scheduler answers at {scheduler} within {SCHEDULER_TIMEOUT:g} s ({exc})"
            ) from None
        with client:
            yield Points(out, client)
    finally:
        if cluster is not None:
            with _silenced("distributed"):
                cluster.close()


# --------------------------------------------------------------------------------- the atlas
@dataclass
class Evaluation:
    """One severity (or map node) of one design: its runs' verdicts and criterion metrics."""

    chapter: str
    design: str
    axis: str
    value: float
    seed: int
    key: str
    holds: bool
    metric: float
    value2: float = float("nan")


@dataclass
class Result:
    """The atlas of the chapters asked: each (chapter, design, axis)'s boundary, every
    evaluation, and the options it was found with."""

    boundaries: dict[tuple[str, str, str], Boundary] = field(default_factory=dict)
    evaluations: list[Evaluation] = field(default_factory=list)
    options: Options = field(default_factory=Options)

    def table(self) -> pd.DataFrame:
        return pd.DataFrame([asdict(e) for e in self.evaluations])


def _searches(
    selected: list[ChapterAtlas], options: Options
) -> dict[tuple[str, str, str], tuple[ChapterAtlas, Design, Axis, Search]]:
    out = {}
    for atlas in selected:
        for design in atlas.designs():
            if options.designs and design.label not in options.designs:
                continue
            for axis in atlas.axes:
                if options.axes and axis.key not in options.axes:
                    continue
                s = search(
                    nominal(atlas, axis), axis.extreme, options.resolution_of(axis), axis.integer
                )
                out[(atlas.chapter, design.label, axis.key)] = (atlas, design, axis, s)
    return out


def find_boundaries(
    selected: list[ChapterAtlas],
    points: Points,
    options: Options,
    on_round: Callable[[int, int], None] | None = None,
) -> Result:
    """Every search's rounds, run together round by round; then the 2-D maps."""
    result = Result(options=options)
    active = _searches(selected, options)
    asked = {sid: next(s) for sid, (_, _, _, s) in active.items()}
    rounds = 0
    while asked:
        rounds += 1
        todo = {
            (sid, v, seed): severity_point(atlas, design, axis, v, seed)
            for sid, values in asked.items()
            for atlas, design, axis, _ in [active[sid]]
            for v in values
            for seed in range(options.seeds_of(axis))
        }
        points.run(list(dict.fromkeys(todo.values())))
        if on_round is not None:
            on_round(rounds, len(todo))
        verdicts: dict[Any, dict[float, list[bool]]] = {}
        for (sid, v, seed), sc in todo.items():
            atlas, design, _, _ = active[sid]
            row = points.row(sc)
            criterion = atlas.criterion_of(design)
            held = criterion.holds(row)
            verdicts.setdefault(sid, {}).setdefault(v, []).append(held)
            result.evaluations.append(
                Evaluation(
                    *sid,
                    value=v,
                    seed=seed,
                    key=row["key"],
                    holds=held,
                    metric=criterion.metric(row),
                )
            )
        nxt = {}
        for sid, by_value in verdicts.items():
            s = active[sid][3]
            try:
                nxt[sid] = s.send({v: holds_share(h) for v, h in by_value.items()})
            except StopIteration as done:
                result.boundaries[sid] = done.value
        asked = nxt
    _maps(selected, points, options, result)
    return result


def map_values(atlas: ChapterAtlas, key: str, n: int) -> np.ndarray:
    """The map's nodes on one axis: ``n`` from nominal to extreme (whole ones on an integer
    axis)."""
    axis = atlas.axis(key)
    values = np.linspace(nominal(atlas, axis), axis.extreme, n)
    return np.unique(np.round(values)) if axis.integer else values


def _maps(selected: list[ChapterAtlas], points: Points, options: Options, result: Result) -> None:
    todo = []
    for atlas in selected:
        kx, ky = atlas.grid
        seeds = max(options.seeds_of(atlas.axis(kx)), options.seeds_of(atlas.axis(ky)))
        for design in atlas.designs():
            if options.designs and design.label not in options.designs:
                continue
            for x in map_values(atlas, kx, options.grid):
                for y in map_values(atlas, ky, options.grid):
                    for seed in range(seeds):
                        sc = grid_point(atlas, design, {kx: x, ky: y}, seed)
                        todo.append((atlas, design, float(x), float(y), seed, sc))
    points.run([t[-1] for t in todo])
    for atlas, design, x, y, seed, sc in todo:
        row = points.row(sc)
        criterion = atlas.criterion_of(design)
        result.evaluations.append(
            Evaluation(
                atlas.chapter,
                design.label,
                "map",
                x,
                seed,
                row["key"],
                criterion.holds(row),
                criterion.metric(row),
                value2=y,
            )
        )


def specification(selected: list[ChapterAtlas], options: Options) -> dict[str, Any]:
    """What an atlas folder is bound to: the chapters, the options and the package versions
    (its runs are reused by their settings; a criterion's change only changes the verdicts)."""
    from .runner import package_versions

    return {
        "chapters": [a.chapter for a in selected],
        "options": asdict(options),
        "versions": dict(package_versions()),
    }


def bind(out: Path, spec: dict[str, Any]) -> None:
    """Bind the folder to the atlas (or refuse another atlas: nothing is written)."""
    path = out / ATLAS_SPEC
    if path.is_file():
        try:
            old = json.loads(path.read_text())
        except (OSError, ValueError) as exc:
            raise OutputError(f"{path}: unreadable atlas specification ({exc})") from None
        if old != json.loads(json.dumps(spec)):
            raise ScenarioError(
                f"{out} holds another atlas (other chapters, options or package versions); "
                f"choose another --out"
            )
        return
    out.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.partial-{os.getpid()}-{uuid.uuid4().hex[:8]}")
    try:
        tmp.write_text(json.dumps(spec, indent=2))
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def run_atlas(
    selected: list[ChapterAtlas],
    out_dir: str | Path,
    options: Options,
    scheduler: str | None = None,
    workers: int = 2,
    on_round: Callable[[int, int], None] | None = None,
) -> Result:
    """Find the atlas of ``selected`` in ``out_dir`` (resumed from its runs), write its
    evaluations (``atlas.parquet``: each verdict and criterion metric beside its run's row,
    ``run.setting.<challenge>``, ``run.setting.seed``, ``run.<metric>``) and return it."""
    out = check_atlas_folder(Path(out_dir))
    out.parent.mkdir(parents=True, exist_ok=True)
    spec = specification(selected, options)
    with locked(out, "atlas"):
        bind(out, spec)
        with points_on(out, scheduler, workers) as points:
            result = find_boundaries(selected, points, options, on_round)
            runs = pd.DataFrame([points.rows[e.key] for e in result.evaluations])
        table = result.table()
        if len(table):  # each evaluation beside its run's row: challenges, seed, metrics
            table = pd.concat([table, runs.drop(columns=["key"]).add_prefix("run.")], axis=1)
        _write_table(out / "atlas.parquet", table)
    return result


def _write_table(path: Path, table: pd.DataFrame) -> None:
    tmp = path.with_name(f".{path.name}.partial-{os.getpid()}-{uuid.uuid4().hex[:8]}")
    try:
        pq.write_table(pa.Table.from_pandas(table, preserve_index=False), tmp)
        os.replace(tmp, path)
    except OSError as exc:
        raise OutputError(f"writing {path}: {exc.strerror or exc}") from None
    finally:
        tmp.unlink(missing_ok=True)
