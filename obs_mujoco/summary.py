"""What the command line prints about a run and about a scenario: the run summary after
``obs-mujoco run`` and the description of ``obs-mujoco show SCENARIO``."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
from rich.markup import escape
from rich.table import Table

from .challenge_rig import offers, parameters_of
from .challenges import PhysicalParameter
from .metrics import metrics_window, run_metrics
from .rig import Setup
from .run import Run
from .scenario import COMMON, FLAG, ONE_OF, Scenario, Setting, get

#: above this many inputs of one unit, the summary shows their peaks on one row
MANY_INPUTS = 4


def _size(path: Path) -> str:
    n = path.stat().st_size
    return f"{n / 2**20:.1f} MB" if n >= 2**20 else f"{n / 2**10:.0f} kB"


def _saved(out_dir: Path) -> dict:
    """run.json's ``saved`` entry (empty when every sample was saved)."""
    try:
        return json.loads((out_dir / "run.json").read_text()).get("saved", {})
    except (OSError, ValueError):
        return {}


def run_summary(run: Run, scenario: Scenario, out_dir: Path) -> Table:
    """Scenario, controller and its settings, the horizon run, the scenario's own figures of
    merit (with units), the tracking errors over the metrics window (after the transient) and
    the settling time, the peak inputs, divergence and the files."""
    defn, unit = scenario.definition, run.time_unit
    cdef = defn.controller(scenario.controller)
    values = scenario.settings()
    gains = ", ".join(f"{s.name}={values[s.name]}" for s in cdef.settings)
    table = Table("", "", title=f"{scenario.name}", show_header=False)

    def add(*cells: str) -> None:
        table.add_row(*map(escape, cells))

    add("scenario", defn.doc)
    add(
        "controller",
        f"{cdef.name}: {cdef.doc}" + (f" ({gains})" if gains else " (no tunable gains)"),
    )
    changed = ", ".join(f"{k}={v}" for k, v in scenario.overrides) or "none"
    add("settings changed", changed)
    t = run.t
    add(
        "horizon run", f"{t[-1]:g} {unit} ({len(t)} samples every {run.meta.get('Ts', 0):g} {unit})"
    )
    units = dict(defn.metric_units)
    for name, value in run.metrics.get("scenario", {}).items():
        add(name, merit(value, units.get(name, "")))
    t0, _ = metrics_window(run)
    for label, text in estimation_errors(run, t0):
        add(label, text)
    for measured, ref in run.meta.get("tracking", []):
        m = run.metrics.get(measured) or run_metrics(run)[measured]
        u = run.units.get(measured.partition("/")[0], {}).get(measured.partition("/")[2], "")
        ts = m["settling_time"]
        settle = f"settles at {ts:.3g} {unit}" if np.isfinite(ts) else "never settles"
        add(
            f"{measured} - {ref}",
            f"RMS {m['rms']:.3g}, max {m['max']:.3g} {u} for t >= {t0:g} {unit}; {settle}",
        )
    inputs = run.arrays["u"]
    in_units = set(run.units.get("u", {}).get(n, "") for n in inputs)
    if len(inputs) > MANY_INPUTS and len(in_units) == 1:  # one row: u1 0.04, u2 0.02, ...
        add(
            f"peak |u| [{in_units.pop()}]",
            ", ".join(f"{n} {np.abs(u).max():.3g}" for n, u in inputs.items()),
        )
    for name, series in inputs.items() if len(inputs) <= MANY_INPUTS or len(in_units) else ():
        add(f"peak |u/{name}|", f"{np.abs(series).max():.4g} {run.units['u'].get(name, '')}")
    add(
        "diverged",
        "no"
        if run.diverged_at is None
        else f"at t = {run.diverged_at:g} {unit}: {run.meta.get('divergence', '')}",
    )
    files = sorted(out_dir.iterdir()) if out_dir.is_dir() else []
    add("files", f"{out_dir}/: " + ", ".join(f"{p.name} {_size(p)}" for p in files))
    saved = _saved(out_dir)
    if saved:
        add(
            "saved samples",
            f"one in {saved['every']} and the last: {saved['samples']} of "
            f"{saved['of']} (metrics from all; --record-hz "
            f"{1 / run.meta.get('Ts', 1):g} keeps every sample)",
        )
    return table


def estimation_errors(run: Run, t0: float) -> list[tuple[str, str]]:
    """For each observer estimate the figure draws over its truth: the RMS estimation error of
    each state over the metrics window, one row per unit."""
    rows = []
    late = run.t >= t0
    unit_t = run.time_unit
    for estimate, names in (run.meta.get("figure") or {}).get("estimates", []):
        group, _, name = estimate.partition("/")
        if name not in run.arrays.get(group, {}) or not late.any():
            continue
        x_hat = np.asarray(run[estimate], dtype=float).reshape(len(run.t), -1)
        by_unit: dict[str, list[str]] = {}
        for i, n in enumerate(names):
            e = run[f"state/{n}"][late] - x_hat[late, i]
            by_unit.setdefault(run.units.get("state", {}).get(n, ""), []).append(
                f"{n} {np.sqrt(np.mean(e**2)):.3g}"
            )
        for unit, parts in by_unit.items():
            rows.append(
                (
                    f"RMS estimation error [{unit}]" if unit else "RMS estimation error",
                    f"{', '.join(parts)} for t >= {t0:g} {unit_t}",
                )
            )
    return rows


def merit(value: float, unit: str) -> str:
    """A scenario's figure of merit as text: a flag as no / yes, an index as its name, a number
    with its unit; NaN as "-" (not defined in this run, e.g. no delay without a detection)."""
    if value is None or not np.isfinite(value):
        return "- (not defined in this run)"
    if unit == FLAG:
        return "yes" if value else "no"
    if unit.startswith(ONE_OF):
        names = unit.removeprefix(ONE_OF).split("|")
        return names[int(value)] if 0 <= int(value) < len(names) else f"{value:g}"
    return f"{value:.4g} {unit}".rstrip()


def _bounds(s: Setting) -> str:
    if s.choices:
        return " | ".join(map(str, s.choices))
    low = "" if s.minimum is None else f"{'>' if s.exclusive else '>='} {s.minimum:g}"
    high = "" if s.maximum is None else f"<= {s.maximum:g}"
    return ", ".join(b for b in (low, high) if b)


def settings_table(title: str, settings: tuple[Setting, ...]) -> Table:
    table = Table("setting", "default", "choices / bounds", "meaning (unit)", title=escape(title))
    for s in settings:
        table.add_row(*map(escape, (s.name, str(s.default), _bounds(s), s.doc)))
    if not settings:
        table.add_row("-", "-", "-", "no tunable gains (the scenario's own)")
    return table


def challenge_tables(
    name: str, setup: Setup, declared: tuple[PhysicalParameter, ...]
) -> list[Table]:
    """The challenges the scenario accepts (with the names each takes) and its physical
    parameters with units."""
    table = Table(
        "challenge", "unit", "bounds", "applies to", "what it does", title=f"{name}: challenges"
    )
    for o in offers(setup, declared, setup.fixed_rate):
        named = ", ".join(o.names)
        shown = named if len(named) <= 60 else f"{len(o.names)} names (see below)"
        table.add_row(*map(escape, (o.pattern, o.unit, o.bounds, shown, o.doc)))
    params = Table(
        "param.<name>", "unit", "what it is", title=f"{name}: physical parameters (param.<name>)"
    )
    for pname, (unit, doc) in parameters_of(setup, declared).items():
        params.add_row(escape(pname), escape(unit), escape(doc))
    return [table, params] if params.row_count else [table]


def show(name: str) -> list[Table]:
    """Every setting, the controllers and their gains, the signals with units, the claims."""
    from .claims import claims_of

    defn = get(name)
    setup = Scenario(name).build()
    all_default = defn.all_settings(None)
    unit = setup.view.time_unit
    all_default["duration"] = dataclasses.replace(
        all_default["duration"],
        doc=f"horizon in {unit} (0: the scenario's own, {setup.rig.horizon:g} {unit})",
    )
    out = [
        settings_table(
            f"{name}: {defn.doc}",
            tuple(all_default[s.name] for s in defn.settings)
            + tuple(all_default[c.name] for c in COMMON),
        )
    ]
    for c in defn.controllers:
        values = defn.all_settings(c.name)
        mark = " (default)" if c.name == defn.default_controller else ""
        out.append(
            settings_table(
                f"controller {c.name}{mark}: {c.doc}", tuple(values[s.name] for s in c.settings)
            )
        )
    spec = setup.rig.plant.spec
    signals = Table("group", "signals [unit]", title=f"{name}: signals")
    for group in ("u", "w", "y", "state", "truth"):
        grp = getattr(spec, group)
        if len(grp):
            signals.add_row(
                group, escape(", ".join(f"{n} [{u}]" for n, u in zip(grp.names, grp.units)))
            )
    out.append(signals)
    out += challenge_tables(name, setup, defn.parameters)
    claims = Table(
        "claim",
        "what the book states",
        title=f"chapter {defn.chapter}: claims (obs-mujoco reproduce {defn.chapter})",
    )
    for claim in claims_of(defn.chapter):
        claims.add_row(escape(claim.id), escape(claim.text))
    out.append(claims)
    return out
