"""The ``obs-mujoco`` command line (typer + rich).

Exit codes: 0 success; 1 a run diverged (its partial run is saved); 2 bad input (unknown
scenario, controller, setting or value, an invalid model, an infeasible synthesis; the valid
names are listed); 3 an I/O failure (the path is named; nothing half-written is left); 4 an
internal error (a bug: the traceback is printed with ``--debug``). Errors are one line.
"""

from __future__ import annotations

import dataclasses
import os
import sys
from functools import partial
from pathlib import Path
from typing import Any

import typer
from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, Progress, TaskID, TextColumn, TimeElapsedColumn
from rich.table import Table
from typer.core import TyperGroup

from .chapters import link_readmes
from .claims import chapters, evaluate, write_report
from .errors import ObsMujocoError, OutputError, ScenarioError
from .figures import plot_overlay
from .folders import check_run_folder, refuse_protected
from .metrics import run_metrics
from .outputs import run_to_dir
from .scenario import Scenario, get, registry
from .summary import run_summary, show

DEFAULT_SCENARIO = "ch07.mujoco"
console = Console(stderr=True)
_out = Console(width=max(Console().width, 140))


class _Group(TyperGroup):
    """Suggests the close command names (or lists them all) when a command is mistyped."""

    def resolve_command(self, ctx: Any, args: list[str]) -> Any:
        name = args[0] if args else None
        if name and not name.startswith("-") and self.get_command(ctx, name) is None:
            ctx.fail(
                str(ScenarioError(f"no command '{name}'", self.list_commands(ctx), given=name))
            )
        return super().resolve_command(ctx, args)


app = typer.Typer(
    cls=_Group,
    add_completion=False,
    no_args_is_help=True,
    help="Observer-based controllers of the book on ODE and MuJoCo plants.",
)


def exit_code(exc: BaseException) -> int:
    """The documented exit code of an error."""
    if isinstance(exc, (OutputError, OSError)):
        return 3
    return 2 if isinstance(exc, ObsMujocoError) else 4


def _fail(exc: ObsMujocoError) -> None:
    console.print(f"[red]error:[/red] {escape(str(exc))}", soft_wrap=True)
    raise typer.Exit(exit_code(exc))


def _parse_sets(sets: list[str]) -> dict[str, str]:
    out = {}
    for item in sets:
        key, eq, value = item.partition("=")
        if not eq or not key:
            raise ScenarioError(f"--set expects key=value, got '{item}'")
        out[key.strip()] = value.strip()
    return out


def _make(name: str, controller: str | None, sets: list[str], duration: float | None) -> Scenario:
    settings = _parse_sets(sets)
    if duration is not None:
        settings["duration"] = str(duration)
    return Scenario.make(name, controller, settings)


def _progress() -> Progress:
    return Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        TextColumn("{task.percentage:>3.0f}%"),
        TimeElapsedColumn(),
        console=console,
        transient=True,
    )


@app.command("list")
def list_cmd() -> None:
    """List scenarios and their controllers, one line each."""
    reg = registry()
    width = max(len(n) for n in reg)
    for name, d in reg.items():
        ctrls = [f"{d.default_controller} (default)"] + [
            c.name for c in d.controllers if c.name != d.default_controller
        ]
        print(f"{name:<{width}}  controllers: {', '.join(ctrls)}  -  {d.doc}")


@app.command()
def run(
    scenario: str = typer.Argument(DEFAULT_SCENARIO, help="scenario name (obs-mujoco list)"),
    controller: str | None = typer.Option(None, help="controller name"),
    set_: list[str] = typer.Option(
        [], "--set", help="key=value, any scenario or controller setting (repeatable)"
    ),
    duration: float | None = typer.Option(
        None,
        help="horizon in the scenario's time "
        "unit (s; days for chapter 4; obs-mujoco show "
        "SCENARIO says)",
    ),
    out: Path | None = typer.Option(None, help="output directory (runs/<scenario>)"),
    no_record: bool = typer.Option(False, "--no-record", help="skip the .rrd recording"),
    record_hz: float = typer.Option(
        0.0,
        "--record-hz",
        help="the rate run.npz and "
        "run.rrd keep, in Hz (0: every sample up to 20,000 "
        "per series, else every k-th and the last; the "
        "control rate keeps every sample)",
    ),
    view: bool = typer.Option(
        False, "--view", help="open the recording in the rerun viewer (when a display is present)"
    ),
    json_: bool = typer.Option(False, "--json", help="print run.json to stdout"),
) -> None:
    """Run one scenario and write run.npz, run.json, run.rrd and run.png; print a summary.
    ``obs-mujoco show SCENARIO`` lists every setting, controller, signal and claim."""
    try:
        if not record_hz >= 0 or record_hz == float("inf"):
            raise ScenarioError(f"--record-hz must be a finite number >= 0, got {record_hz}")
        sc = _make(scenario, controller, set_, duration)
        out_dir = out or Path("runs") / sc.name
        with _progress() as prog:
            task = prog.add_task(f"{sc.name} / {sc.controller}", total=1.0)
            r = run_to_dir(
                sc,
                out_dir,
                record=not no_record,
                record_hz=record_hz,
                progress=lambda f: prog.update(task, completed=f),
            )
    except ObsMujocoError as exc:
        _fail(exc)
    if json_:
        print((out_dir / "run.json").read_text())
    shown = console if json_ else _out  # with --json stdout holds the JSON alone
    shown.print(run_summary(r, sc, out_dir))
    if sc.definition.note:
        shown.print(escape(link_readmes(sc.definition.note, sc.definition.chapter)), soft_wrap=True)
    if r.diverged_at is not None:
        console.print(
            f"[red]diverged:[/red] {escape(r.meta['divergence'])}; partial run in {out_dir}",
            soft_wrap=True,
        )
        raise typer.Exit(1)
    console.print(
        f"wrote {out_dir}/ (run.npz, run.json, run.png"
        f"{'' if no_record else ', run.rrd'})"
        f"{'' if no_record else f'; open the recording with {_rerun()} {out_dir}/run.rrd'}",
        soft_wrap=True,
    )
    if view and not no_record:
        _open_viewer(out_dir / "run.rrd")


def _rerun() -> str:
    """How to call this environment's rerun from the user's shell: ``rerun`` when it is the one
    on the PATH, else its path (e.g. ``.venv/bin/rerun`` with the environment not activated)."""
    import shutil

    exe = Path(sys.executable).with_name("rerun")
    if not exe.exists() or shutil.which("rerun") == str(exe):
        return "rerun"
    rel = os.path.relpath(exe)
    return rel if not rel.startswith("..") else str(exe)


def _open_viewer(path: Path) -> None:
    """Start the rerun viewer on ``path`` when a display is present, else say how to open it."""
    import subprocess

    if not (
        os.environ.get("DISPLAY")
        or os.environ.get("WAYLAND_DISPLAY")
        or sys.platform in ("darwin", "win32")
    ):
        console.print(
            f"no display here: copy {path} to a machine with one and run "
            f"`rerun {path.name}` there (pip install rerun-sdk==0.41.*)"
        )
        return
    from .recording import rerun_cli

    subprocess.Popen([rerun_cli(), str(path)], start_new_session=True)
    console.print(f"opened {path} in the rerun viewer")


def _controller_spec(spec: str) -> tuple[str, dict[str, str]]:
    """``name`` or ``name:key=value:key=value`` (e.g. ``agsmc:preset=P2``)."""
    name, *items = spec.split(":")
    return name, _parse_sets(items)


@app.command()
def compare(
    scenario: str = typer.Argument(..., help="scenario name"),
    controllers: str = typer.Option(
        "",
        help="comma-separated controllers, each NAME or "
        "NAME:key=value[:key=value] (default: the "
        "scenario's comparison set)",
    ),
    set_: list[str] = typer.Option([], "--set", help="key=value scenario setting"),
    duration: float | None = typer.Option(None, help="horizon in s"),
    out: Path | None = typer.Option(None, help="output directory"),
    no_record: bool = typer.Option(False, "--no-record"),
) -> None:
    """Run several controllers on one scenario; print a metrics table, write an overlay PNG."""
    try:
        defn = get(scenario)
        specs = (
            [c for c in controllers.split(",") if c]
            or list(defn.comparison)
            or [c.name for c in defn.controllers]
        )
        shared = _parse_sets(set_)
        if duration is not None:
            shared["duration"] = str(duration)
        todo = {}
        for spec in specs:
            name, own = _controller_spec(spec)
            todo[spec] = Scenario.make(scenario, name, {**shared, **own})
        out_dir = out or Path("runs") / f"compare-{scenario}"
        refuse_protected(out_dir)  # every folder checked before anything runs
        for label in todo:
            check_run_folder(out_dir / label.replace(":", "_"))
        runs = {}
        with _progress() as prog:
            for label, sc in todo.items():
                task = prog.add_task(label, total=1.0)
                runs[label] = run_to_dir(
                    sc,
                    out_dir / label.replace(":", "_"),
                    record=not no_record,
                    progress=partial(_advance, prog, task),
                )
    except ObsMujocoError as exc:
        _fail(exc)
    first = next(iter(runs.values()))
    t0 = first.meta.get("metrics_window", [0.0])[0]
    table = Table(
        "controller",
        "tracked",
        f"IAE (t >= {t0:g})",
        "RMS",
        "max |e|",
        "final |e|",
        "settling",
        "energy",
        "peak |u|",
        "TV(u)",
        "diverged at",
        title=f"{scenario}: tracking over t >= {t0:g} {first.time_unit}"
        f" (settling: whole run), inputs once per controller",
    )
    for n, r in runs.items():
        m = r.metrics or run_metrics(r)
        inp = m.get("input", {})
        pairs = [k for k in m if k not in ("input", "scenario")]
        for i, key in enumerate(pairs or [None]):
            v = m.get(key, {}) if key else {}
            cells = [
                f"{v[c]:.3g}" if key else "-"
                for c in ("iae", "rms", "max", "final", "settling_time")
            ]
            once = (
                [f"{inp.get(c, 0):.3g}" for c in ("energy", "peak", "total_variation")]
                if i == 0
                else ["", "", ""]
            )
            table.add_row(
                n if i == 0 else "",
                key or "-",
                *cells,
                *once,
                ("-" if r.diverged_at is None else f"{r.diverged_at:.4g} s") if i == 0 else "",
            )
    _out.print(table)
    merit_rows = [
        (n, r.meta["metrics"]["scenario"])
        for n, r in runs.items()
        if "scenario" in r.meta.get("metrics", {})
    ]
    if merit_rows:
        keys = list(merit_rows[0][1])
        extra = Table("controller", *keys, title=f"{scenario}: the chapter's figures of merit")
        for n, merits in merit_rows:
            extra.add_row(n, *(f"{merits[k]:.3g}" for k in keys))
        _out.print(extra)
    paths = (
        [m for m, _ in first.meta["tracking"]]
        + [f"u/{u}" for u in first.arrays["u"]]
        + [
            p
            for p in first.meta.get("panels", [])
            if all(
                p.partition("/")[2] in r.arrays.get(p.partition("/")[0], {}) for r in runs.values()
            )
        ]
    )
    fig = plot_overlay(
        runs,
        paths,
        out_dir / "compare.png",
        f"{scenario}: controllers",
        dict(first.meta["tracking"]),
    )
    console.print(f"wrote {fig}")


@app.command()
def reproduce(
    chapter: str = typer.Argument(..., help="chapter (e.g. ch07) or all"),
    out: Path | None = typer.Option(None, help="output directory"),
    workers: int = typer.Option(2, help="processes running the scenarios (1: this one)"),
    with_atlas: bool = typer.Option(
        False, "--atlas", help="also the chapter's robustness atlas (--quick), in the report"
    ),
) -> None:
    """Run a chapter's book scenarios and write report.md with the claims and figures."""
    try:
        if workers < 1:
            raise ScenarioError(f"--workers must be >= 1, got {workers}")
        todo = chapters() if chapter == "all" else [chapter]
        for ch in todo:
            out_dir = (out or Path("runs") / "reproduce") / ch
            with _progress() as prog:
                task = prog.add_task(ch, total=None)

                def step(desc: str, i: int, n: int, task: Any = task, ch: str = ch) -> None:
                    prog.update(task, description=f"{ch}: {desc}", completed=i, total=n)

                results = evaluate(ch, out_dir, step, workers=workers)
            path = write_report(ch, results, out_dir)
            if with_atlas:
                _atlas_section(ch, out_dir, path, workers)
            table = Table("claim", "measured", "status", title=f"chapter {ch}")
            for r in results:
                color = "green" if r.status != "not reproduced" else "red"
                table.add_row(r.claim.id, r.outcome.measured, f"[{color}]{r.status}[/{color}]")
            _out.print(table)
            console.print(f"wrote {path}")
    except ObsMujocoError as exc:
        _fail(exc)


def _atlas_section(chapter: str, out_dir: Path, report: Path, workers: int) -> None:
    """The chapter's quick atlas in ``out_dir/atlas``, its table appended to the report."""
    from .atlas import Options, run_atlas, select
    from .atlas_report import summary, write_atlas

    selected = select(chapter)
    with _progress() as prog:
        task = prog.add_task(f"{chapter}: atlas", total=None)
        result = run_atlas(
            selected,
            out_dir / "atlas",
            Options.quick(),
            workers=workers,
            on_round=lambda k, n: prog.update(task, description=f"{chapter}: atlas round {k}"),
        )
    write_atlas(out_dir / "atlas", selected, result)
    with report.open("a") as fh:
        fh.write("\n" + summary(selected[0], result, "atlas/atlas.md"))


@app.command()
def campaign(
    scenario: str = typer.Argument(..., help="scenario name"),
    controller: str | None = typer.Option(None, help="controller name"),
    vary: list[str] = typer.Option(
        [],
        "--vary",
        help="name=start:stop:num | "
        "name=v1,v2 | name~normal(mu,sd) | "
        "name~uniform(a,b) (repeatable)",
    ),
    samples: int = typer.Option(0, help="number of joint random draws (with ~)"),
    seeds: int = typer.Option(1, help="number of run seeds per point (0..N-1), >= 1"),
    seed: int = typer.Option(0, help="seed of the random draws"),
    set_: list[str] = typer.Option([], "--set", help="key=value fixed setting"),
    duration: float | None = typer.Option(None, help="horizon in s of every point"),
    out: Path | None = typer.Option(None, help="campaign directory"),
    workers: int = typer.Option(2, help="local cluster: process workers, one thread each"),
    scheduler: str | None = typer.Option(
        None, help="address of a running Dask scheduler (instead of a local cluster)"
    ),
) -> None:
    """A sweep / Monte Carlo on Dask: DIR/results/*.parquet (resumable), then report.md."""
    from .campaign import parts, points, run_campaign
    from .campaign_report import write_report as campaign_report
    from .variation import combinations, parse

    out_dir = out or Path("runs") / f"campaign-{scenario}"
    todo: list[Scenario] = []
    try:
        if seeds < 1:
            raise ScenarioError(f"--seeds must be >= 1, got {seeds}")
        if workers < 1 and scheduler is None:
            raise ScenarioError(f"--workers must be >= 1, got {workers}")
        specs = [parse(v) for v in vary]
        fixed = _parse_sets(set_)
        if duration is not None:
            fixed["duration"] = str(duration)
        todo = points(scenario, controller, combinations(specs, samples, seed), range(seeds), fixed)
        tally = {"done": 0, "diverged": 0, "error": 0}
        with _progress() as prog:
            task = prog.add_task(f"campaign {scenario}", total=len(todo))

            def step(row: dict, pending: int) -> None:
                tally[row["status"]] += 1
                prog.update(
                    task,
                    total=pending,
                    completed=sum(tally.values()),
                    description=f"campaign {scenario}: {tally['done']} done, "
                    f"{tally['diverged']} diverged, {tally['error']} failed",
                )

            table = run_campaign(
                todo,
                out_dir,
                scheduler,
                workers,
                on_done=step,
                varied=[s.name for s in specs],
                on_note=lambda text: console.print(escape(text), soft_wrap=True),
            )
        report = campaign_report(out_dir)
    except ObsMujocoError as exc:
        _fail(exc)
    except KeyboardInterrupt:
        kept = len(parts(out_dir / "results"))
        console.print(
            f"interrupted: {kept} of {len(todo)} points kept in {out_dir}/results; "
            f"rerun the same command to resume",
            soft_wrap=True,
        )
        raise typer.Exit(130) from None
    _print_head(table, [s.name for s in specs])
    counts = table["status"].value_counts()
    console.print(
        f"{len(table)} points in {out_dir}/results ({counts.get('done', 0)} done, "
        f"{counts.get('diverged', 0)} diverged, {counts.get('error', 0)} failed); "
        f"report: {report}"
    )


def _print_head(table: Any, varied: list[str], rows: int = 10) -> None:
    """The first rows of a campaign's table: varied settings, seed, status, key metrics."""
    from .campaign_report import metric_columns

    cols = [f"setting.{v}" for v in varied] + ["setting.seed", "status"] + metric_columns(table)[:4]
    cols = [c for c in cols if c in table]
    t = Table(
        *[c.removeprefix("setting.") for c in cols],
        title=f"first {min(rows, len(table))} of {len(table)} points",
    )
    for _, r in table.head(rows).iterrows():
        t.add_row(*[f"{r[c]:.4g}" if isinstance(r[c], float) else str(r[c]) for c in cols])
    _out.print(t)


@app.command()
def atlas(
    target: str = typer.Argument("all", help="a chapter (ch07), a scenario or all"),
    axes: str | None = typer.Option(None, help="comma-separated axes (default: all declared)"),
    controllers: str | None = typer.Option(
        None, help="comma-separated designs, by label or controller (default: both)"
    ),
    seeds: int = typer.Option(0, help="runs per severity of a random axis (0: each axis's own)"),
    resolution: float = typer.Option(
        1.0, help="multiplies each continuous axis's resolution (integer axes keep theirs)"
    ),
    grid: int = typer.Option(5, help="nodes per axis of the 2-D map"),
    quick: bool = typer.Option(
        False, help="a coarse look: 4 x the continuous resolution, 2 seeds, a 3 x 3 map"
    ),
    out: Path | None = typer.Option(None, help="atlas directory (default runs/atlas-TARGET)"),
    workers: int = typer.Option(2, help="local cluster: process workers, one thread each"),
    scheduler: str | None = typer.Option(
        None, help="address of a running Dask scheduler (instead of a local cluster)"
    ),
) -> None:
    """How far each design survives each challenge against its baseline: boundaries by
    bisection on Dask (resumable), then atlas.md with its figures."""
    from .atlas import Options, run_atlas, select
    from .atlas_report import rows, write_atlas

    out_dir = out or Path("runs") / f"atlas-{target}"
    try:
        if workers < 1 and scheduler is None:
            raise ScenarioError(f"--workers must be >= 1, got {workers}")
        if resolution <= 0 or grid < 2 or seeds < 0:
            raise ScenarioError(
                f"--resolution must be > 0, --grid >= 2 and --seeds >= 0 "
                f"(got {resolution:g}, {grid}, {seeds})"
            )
        selected = select(target)
        chosen = tuple(x.strip() for x in (axes or "").split(",") if x.strip())
        for key in chosen:
            if not any(key in (a.key for a in at.axes) for at in selected):
                selected[0].axis(key)  # raises, listing the axes
        wanted = tuple(x.strip() for x in (controllers or "").split(",") if x.strip())
        labels = tuple(
            d.label
            for at in selected
            for d in at.designs()
            if not wanted or d.label in wanted or d.controller in wanted
        )
        base = Options.quick() if quick else Options()
        options = dataclasses.replace(
            base,
            resolution=base.resolution * resolution,
            seeds=seeds or base.seeds,
            grid=grid if not quick or grid != 5 else base.grid,
            axes=chosen,
            designs=labels if wanted else (),
        )
        with _progress() as prog:
            task = prog.add_task(f"atlas {target}", total=None)

            def step(k: int, n: int) -> None:
                prog.update(task, description=f"atlas {target}: round {k} ({n} runs)")

            result = run_atlas(selected, out_dir, options, scheduler, workers, step)
        path = write_atlas(out_dir, selected, result)
    except ObsMujocoError as exc:
        _fail(exc)
    table = Table(
        "chapter", "axis", "design survives", "baseline survives", "ratio", title=f"atlas {target}"
    )
    for at in selected:
        for r in rows(at, result):
            table.add_row(
                at.chapter, r["axis"], r["survives up to"], r["baseline survives up to"], r["ratio"]
            )
    _out.print(table)
    console.print(f"wrote {path}")


@app.command("docs")
def docs_cmd(
    out: Path = typer.Option(Path("site"), help="where the site is built"),
    results: bool = typer.Option(
        True, "--results/--no-results", help="fresh ledger and atlas results first"
    ),
    chapters_: str | None = typer.Option(
        None, "--chapters", help="comma-separated chapters whose results to refresh (default all)"
    ),
    atlas_from: Path | None = typer.Option(
        None, help="an atlas folder to show instead of running `atlas all --quick`"
    ),
    workers: int = typer.Option(2, help="processes running the scenarios"),
) -> None:
    """The documentation site: fresh reproduce and atlas results into docs/results, then
    mkdocs build --strict into --out (open OUT/index.html)."""
    from . import docs_site

    try:
        root = docs_site.project_root()
        refuse_protected(out)
        results_dir = root / "docs" / docs_site.RESULTS
        if results:
            chosen = [c.strip() for c in (chapters_ or "").split(",") if c.strip()]
            for ch in chosen or chapters():
                work = Path("runs") / "docs" / ch
                with _progress() as prog:
                    task = prog.add_task(ch, total=None)

                    def step(desc: str, i: int, n: int, task: Any = task, ch: str = ch) -> None:
                        prog.update(task, description=f"{ch}: {desc}", completed=i, total=n)

                    found = evaluate(ch, work, step, workers=workers)
                docs_site.copy_results(Path(write_report(ch, found, work)).parent, results_dir / ch)
            atlas_dir = atlas_from
            if atlas_dir is None:
                from .atlas import Options, run_atlas, select
                from .atlas_report import write_atlas

                atlas_dir = Path("runs") / "docs" / "atlas"
                selected = select("all")
                write_atlas(
                    atlas_dir,
                    selected,
                    run_atlas(selected, atlas_dir, Options.quick(), None, workers),
                )
            docs_site.copy_results(atlas_dir, results_dir / "atlas")
            (results_dir / "commit.txt").write_text(docs_site.commit(root) + "\n")
        docs_site.build(root, out)
    except ObsMujocoError as exc:
        _fail(exc)
    console.print(f"wrote {out}/ (open {out}/index.html)")


@app.command("campaign-report")
def campaign_report_cmd(folder: Path = typer.Argument(..., help="campaign directory")) -> None:
    """Write report.md and its figures for a campaign folder."""
    from .campaign_report import write_report as campaign_report

    try:
        path = campaign_report(folder)
    except ObsMujocoError as exc:
        _fail(exc)
    console.print(f"wrote {path}")


@app.command()
def bench(out: Path = typer.Option(Path("bench.json"), help="where to write the figures")) -> None:
    """Run the benchmarks (ratios measured in one run) and print their table."""
    from .bench import run_all

    with _progress() as prog:
        task = prog.add_task("bench", total=None)
        result = run_all(out, on_figure=lambda n: prog.update(task, description=f"bench: {n}"))
    table = Table(
        "figure",
        "value",
        "target",
        "meets",
        "unit",
        "measured",
        title=f"benchmarks on {result['machine']}",
    )
    for name, f in result.items():
        if name == "machine":
            continue
        value = "-" if f["value"] is None else f"{f['value']:.2f}"
        target = (
            "-"
            if f["target"] is None
            else f"{'>=' if f.get('higher_is_better') else '<='} {f['target']:g}"
        )
        meets = {True: "[green]yes[/green]", False: "[red]no[/red]", None: "-"}[f.get("meets")]
        table.add_row(name, value, target, meets, f["unit"], f.get("note", ""))
    _out.print(table)
    console.print(f"wrote {out}")


@app.command("show")
def show_cmd(
    scenario: str | None = typer.Argument(
        None, help=f"scenario name (default: {DEFAULT_SCENARIO})"
    ),
) -> None:
    """Every setting of a scenario (default, bounds, meaning), its controllers and their gains,
    its signals with units and its chapter's claims."""
    if scenario is None:
        console.print(f"the default scenario {DEFAULT_SCENARIO} (obs-mujoco list shows them all)")
        scenario = DEFAULT_SCENARIO
    try:
        tables = show(scenario)
    except ObsMujocoError as exc:
        _fail(exc)
    for table in tables:
        _out.print(table)


def _advance(prog: Progress, task: TaskID, fraction: float) -> None:
    """A run's progress as the completed fraction of its task."""
    prog.update(task, completed=fraction)


def usage_message(exc: Exception) -> str:
    """A usage error as one line, with the close option names suggested ("did you mean")."""
    close, option = getattr(exc, "possibilities", None), getattr(exc, "option_name", None)
    if close and option:
        text = f"no option {option}; did you mean {' or '.join(sorted(close))}?"
    else:
        text = " ".join(getattr(exc, "format_message", lambda: str(exc))().split())
    command = getattr(getattr(exc, "ctx", None), "command_path", "")
    return f"{text} (see {command} --help)" if command else text


def main() -> None:
    """Run the command line; ``--debug`` (anywhere) shows the traceback of an unexpected error."""
    debug = "--debug" in sys.argv
    if debug:
        sys.argv.remove("--debug")
    try:
        code = app(standalone_mode=False)
    except typer.TyperException as exc:  # usage errors: bad option, missing argument
        console.print(f"[red]error:[/red] {escape(usage_message(exc))}", soft_wrap=True)
        code = 2
    except (typer.Abort, KeyboardInterrupt):
        console.print("interrupted; no run folder was changed")
        code = 130
    except Exception as exc:
        if debug:
            raise
        what = exc.filename if isinstance(exc, OSError) and exc.filename else ""
        kind = "I/O error" if isinstance(exc, OSError) else "internal error"
        console.print(
            f"[red]{kind}:[/red] {escape(str(what) + ': ' if what else '')}"
            f"{escape(str(exc) or type(exc).__name__)}"
            f"{'' if isinstance(exc, OSError) else ' (run with --debug for the traceback)'}",
            soft_wrap=True,
        )
        code = exit_code(exc)
    sys.exit(code if isinstance(code, int) else 0)


if __name__ == "__main__":
    main()
