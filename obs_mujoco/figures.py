"""PNG figures of runs, drawn with matplotlib's object API (``matplotlib.figure.Figure``):
importing the package never switches the user's backend.

Every axis carries its unit (from the run), every panel with several lines a legend, the time
axis the chapter's natural unit (orbits for chapter 8, days for chapter 4); planar paths are
drawn in the plane; a diverged run is marked where it stopped; error panels are on a log scale;
an axis is never set by one initial spike (the limits clip at the 0.5-99.5 % quantiles, said in
the panel's title). A line of more than 8000 samples is drawn through the first, last, lowest and
highest sample of each of 2000 equal runs of samples (more than the pixel columns of a panel, so
the same pixels in a fraction of the drawing time).
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from .run import Run

MAX_SIGNAL_PANELS = 4
CLIP = (0.5, 99.5)     # percentiles that set a panel's limits when one spike would dominate
BUCKETS = 2000         # per line: more than the pixel columns of any panel at the saved dpi


def save_figure(fig: Figure, path: str | Path) -> Path:
    """Lay out (leaving room for the figure title) and write as PNG."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    top = 1.0 - 0.3 / fig.get_figheight() if getattr(fig, "_suptitle", None) else 1.0
    for ax in fig.axes:
        for line in ax.get_lines():
            thin_line(line)
    fig.tight_layout(rect=(0, 0, 1, top))
    fig.savefig(path, dpi=110)
    return path


def envelope_indices(x: np.ndarray, y: np.ndarray, buckets: int = BUCKETS) -> np.ndarray | None:
    """Indices that keep, in each of ``buckets`` equal runs of samples, the first, the last, the
    smallest and the largest y (a line drawn through them covers the same pixels as the full
    one); None when there is nothing to thin (few samples, x not increasing, y not finite)."""
    n = len(y)
    if n <= 4 * buckets or not (np.all(np.diff(x) >= 0) and np.all(np.isfinite(y))):
        return None
    edges = np.linspace(0, n, buckets + 1).astype(int)
    starts, ends = edges[:-1], edges[1:] - 1
    lows = np.minimum.reduceat(y, starts)
    highs = np.maximum.reduceat(y, starts)
    seg = np.repeat(np.arange(buckets), np.diff(edges))
    idx_min = np.flatnonzero(y == lows[seg])
    idx_max = np.flatnonzero(y == highs[seg])
    first_min = idx_min[np.unique(seg[idx_min], return_index=True)[1]]
    first_max = idx_max[np.unique(seg[idx_max], return_index=True)[1]]
    return np.unique(np.concatenate([starts, ends, first_min, first_max]))


def thin_line(line) -> None:  # noqa: ANN001
    """Replace a long line's data by its per-bucket envelope (`envelope_indices`); lines with
    markers keep every point."""
    if line.get_marker() not in ("None", None, "", " "):
        return
    x = np.asarray(line.get_xdata(), dtype=float)
    y = np.asarray(line.get_ydata(), dtype=float)
    keep = envelope_indices(x, y) if x.shape == y.shape and x.ndim == 1 else None
    if keep is not None:
        line.set_data(x[keep], y[keep])


def unit_of(run: Run, path: str) -> str:
    """The unit of a run array ``group/name`` ('' when it has none)."""
    group, _, name = path.partition("/")
    return run.units.get(group, {}).get(name, "")


def axis_label(run: Run, path: str) -> str:
    """``name [unit]`` of a run array ``group/name`` (the name alone when it has no unit)."""
    name, unit = path.partition("/")[2], unit_of(run, path)
    return f"{name} [{unit}]" if unit else name


def robust_limits(ax, values: np.ndarray) -> bool:  # noqa: ANN001
    """Clip the y-limits to the 0.5-99.5 % quantiles when the full range is more than 5 times
    theirs (one initial spike); True when clipped."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size < 10:
        return False
    lo, hi = np.percentile(v, CLIP)
    full = v.max() - v.min()
    if hi > lo and full > 5 * (hi - lo):
        pad = 0.1 * (hi - lo)
        ax.set_ylim(lo - pad, hi + pad)
        return True
    return False


_ERROR = re.compile(r"(^|[._])(e|eps|err|error|norm|res|residual)(_|\d|$)")


def is_error(name: str) -> bool:
    """An error, residual or norm signal (``e``, ``eps_norm``, ``uio.norm_S2``, ``res_r``),
    drawn as |x| on a log scale."""
    return bool(_ERROR.search(name.rpartition("/")[2]))


def display_time(run: Run) -> tuple[float, str]:
    """The factor that turns the run's time into the chapter's natural unit for figures (orbits
    for chapter 8) and the time-axis label."""
    shown = run.meta.get("time_display")
    if shown:
        name, length = shown
        return 1.0 / float(length), f"t [{name}s, 1 {name} = {float(length):g} " \
                                    f"{run.meta.get('time_unit', 's')}]"
    return 1.0, f"t [{run.meta.get('time_unit', 's')}]"


def _title(run: Run) -> str:
    settings = run.meta.get("settings", {})
    preset = f", preset {settings['preset']}" if "preset" in settings else ""
    return f"{run.meta.get('scenario')} / {run.meta.get('controller')}{preset}"


def mark_events(axes, run: Run) -> None:  # noqa: ANN001
    """The scenario's events as dotted vertical lines, labelled on the first axis; a diverged
    run is marked in red where it stopped."""
    scale, _ = display_time(run)
    for label, t in run.meta.get("events", []):
        for a in axes:
            a.axvline(t * scale, color="0.35", ls=":", lw=0.9)
        axes[0].annotate(label, (t * scale, 1.0), xycoords=("data", "axes fraction"),
                         fontsize=7, rotation=90, va="top", ha="right", color="0.3")
    if run.diverged_at is not None:
        for a in axes:
            a.axvline(run.diverged_at * scale, color="r", lw=0.8)
        axes[0].annotate(f"diverged at {run.diverged_at:g} {run.meta.get('time_unit', 's')}",
                         (run.diverged_at * scale, 0.9), xycoords=("data", "axes fraction"),
                         color="r", fontsize=7)


def plot_paths(a, run: Run) -> None:  # noqa: ANN001
    """The scenario's planar paths (reference, trail) in the plane, equal axes."""
    for name, (px, py) in run.meta.get("paths", {}).items():
        a.plot(run[px], run[py], lw=0.9, ls="--" if name == "reference" else "-", label=name)
        a.plot(run[px][:1], run[py][:1], "o", ms=3, color=a.get_lines()[-1].get_color())
    a.set_xlabel(f"x [{unit_of(run, px) or '-'}]")
    a.set_ylabel(f"y [{unit_of(run, py) or '-'}]", fontsize=8)
    a.set_aspect("equal", adjustable="datalim")
    a.legend(fontsize=7, loc="upper right", title="path in the plane (o: start)",
             title_fontsize=7)


def plot_run(run: Run, path: str | Path, title: str = "") -> Path:
    """Each tracked signal over its reference with its error on a log scale, the inputs, the
    scenario's panels and the first controller signals."""
    pairs = run.meta.get("tracking", [])
    shown = {p for pair in pairs for p in pair} | set(run.meta.get("panels", []))
    panels = [p for p in run.meta.get("panels", []) if p.partition("/")[2] in
              run.arrays.get(p.partition("/")[0], {})]
    signals = [f"signals/{n}" for n in run.arrays["signals"]
               if f"signals/{n}" not in shown][:MAX_SIGNAL_PANELS]
    rows = 2 * len(pairs) + 1 + len(panels) + len(signals)
    paths = bool(run.meta.get("paths"))
    fig = Figure(figsize=(9, 1.9 * rows + 0.8 + 4.0 * paths))
    grid = fig.add_gridspec(rows + paths, 1, height_ratios=[1] * rows + [2.2] * paths)
    axes = [fig.add_subplot(grid[0])]
    axes += [fig.add_subplot(grid[i], sharex=axes[0]) for i in range(1, rows)]
    for a in axes[:-1]:
        a.tick_params(labelbottom=False)
    scale, tlabel = display_time(run)
    t = run.t * scale
    ax = iter(axes)
    for measured, ref in pairs:
        a = next(ax)
        a.plot(t, run[measured], lw=0.9, label=measured)
        a.plot(t, run[ref], "--", lw=0.8, label=ref)
        a.set_ylabel(axis_label(run, measured), fontsize=8)
        a.legend(fontsize=7, loc="upper right")
        a = next(ax)
        e = np.abs(run[measured] - run[ref])
        a.semilogy(t, e + 1e-15, lw=0.8, label=f"|{measured} - {ref}|")
        unit = unit_of(run, measured)
        a.set_ylabel(f"|error| [{unit}]" if unit else "|error|", fontsize=8)
        a.legend(fontsize=7, loc="upper right")
    a = next(ax)
    for name, u in run.arrays["u"].items():
        a.plot(t, u, label=name, lw=0.8)
    units = sorted(set(run.units.get("u", {}).values()))
    a.set_ylabel(f"u [{', '.join(units)}]" if units else "u", fontsize=8)
    if len(run.arrays["u"]) > 1:
        a.legend(fontsize=7, loc="upper right", ncol=min(6, len(run.arrays["u"])))
    if robust_limits(a, run.stack("u", list(run.arrays["u"])) if run.arrays["u"] else []):
        a.set_title("inputs (limits clip the initial spike)", fontsize=7)
    for p in panels + signals:
        a = next(ax)
        cols = np.asarray(run[p], dtype=float).reshape(len(run.t), -1)
        name = p.partition("/")[2]
        log = is_error(name)
        for i in range(cols.shape[1]):
            label = name if cols.shape[1] == 1 else f"{name}{i + 1}"
            if log:
                a.semilogy(t, np.abs(cols[:, i]) + 1e-15, lw=0.8, label=f"|{label}|")
            else:
                a.plot(t, cols[:, i], lw=0.8, label=label)
        a.set_ylabel(axis_label(run, p), fontsize=8)
        if cols.shape[1] > 1:
            a.legend(fontsize=7, loc="upper right", ncol=min(6, cols.shape[1]))
        if not log and robust_limits(a, cols):
            a.set_title(f"{name} (limits clip the initial spike)", fontsize=7)
    axes[-1].set_xlabel(tlabel)
    mark_events(axes, run)
    if paths:
        plot_paths(fig.add_subplot(grid[rows]), run)
    fig.suptitle(title or _title(run), fontsize=10)
    return save_figure(fig, path)


def plot_overlay(runs: dict[str, Run], paths: list[str], path: str | Path,
                 title: str = "", references: dict[str, str] | None = None) -> Path:
    """The same arrays of several runs (e.g. controllers) on shared axes; ``references`` maps a
    plotted path to the reference path drawn dashed (from the first run), and each such pair
    gets an error panel on a log scale. One legend for the figure."""
    first = next(iter(runs.values()))
    scale, tlabel = display_time(first)
    refs = references or {}
    rows = len(paths) + sum(p in refs for p in paths)
    fig = Figure(figsize=(9, 1.9 * rows + 1.2))
    axes = iter(np.atleast_1d(fig.subplots(rows, 1, sharex=True)))
    colors = {label: f"C{i % 10}" for i, label in enumerate(runs)}
    for p in paths:
        a = next(axes)
        if p in refs:
            a.plot(first.t * scale, first[refs[p]], "k--", lw=0.8, label="reference")
        values = []
        for label, run in runs.items():
            cols = np.asarray(run[p], dtype=float).reshape(len(run.t), -1)
            values.append(cols.ravel())
            for i in range(cols.shape[1]):
                a.plot(run.t * scale, cols[:, i], lw=0.8, color=colors[label],
                       alpha=1.0 if i == 0 else 0.6, label=label if i == 0 else None)
        a.set_ylabel(axis_label(first, p), fontsize=8)
        if robust_limits(a, np.concatenate(values)):
            a.set_title(f"{p} (limits clip the initial spike)", fontsize=7)
        if p in refs:
            a = next(axes)
            for label, run in runs.items():
                a.semilogy(run.t * scale, np.abs(run[p] - run[refs[p]]) + 1e-15, lw=0.8,
                           color=colors[label])
            a.set_ylabel(f"|{p.partition('/')[2]} error|", fontsize=8)
    handles = [h for h in fig.axes[0].get_lines() if not h.get_label().startswith("_")]
    fig.legend(handles=handles, loc="upper right", fontsize=8, ncol=min(6, len(handles)))
    fig.axes[-1].set_xlabel(tlabel)
    mark_events(fig.axes, first)
    fig.suptitle(title, fontsize=10, x=0.02, ha="left")
    return save_figure(fig, path)
