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

import os
import re
from collections.abc import Callable, Sequence, Set
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from .run import Run

MAX_SIGNAL_PANELS = 4
#: the most panels one figure holds; the rest go to the next page (``run_more.png``)
PAGE_PANELS = 10
#: the shortest shared prefix a legend drops from its labels (short_names)
MIN_SHARED_PREFIX = 3
#: a run whose values span more than this many times every other run's sets no axis limits
DOMINANT = 5.0
#: the window of a chattering run's mean drawn over it, in the run's time unit
CHATTER_WINDOW = 0.05
#: the opacity of a chattering run's line in an overlay
ROUGH_ALPHA = 0.3
#: columns of a panel's legend
LEGEND_COLUMNS = 6
#: the mark between two sections of a run's panels
SECTION = object()
#: the most figures (pages) of one run
MAX_PAGES = 3
CLIP = (0.5, 99.5)  # percentiles that set a panel's limits when one spike would dominate
BUCKETS = 2000  # per line: more than the pixel columns of any panel at the saved dpi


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


def thin_line(line: Line2D) -> None:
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


def robust_limits(ax: Axes, values: np.ndarray) -> bool:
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
        return 1.0 / float(length), f"t [{name}s, 1 {name} = {float(length):g} {run.time_unit}]"
    return 1.0, f"t [{run.time_unit}]"


def _title(run: Run) -> str:
    settings = run.meta.get("settings", {})
    preset = f", preset {settings['preset']}" if "preset" in settings else ""
    return f"{run.meta.get('scenario')} / {run.meta.get('controller')}{preset}"


def mark_events(axes: Sequence[Axes], run: Run) -> None:
    """The scenario's events as dotted vertical lines, labelled on the first axis; a diverged
    run is marked in red where it stopped."""
    scale, _ = display_time(run)
    for label, t in run.meta.get("events", []):
        for a in axes:
            a.axvline(t * scale, color="0.35", ls=":", lw=0.9)
        axes[0].annotate(
            label,
            (t * scale, 1.0),
            xycoords=("data", "axes fraction"),
            fontsize=7,
            rotation=90,
            va="top",
            ha="right",
            color="0.3",
        )
    if run.diverged_at is not None:
        for a in axes:
            a.axvline(run.diverged_at * scale, color="r", lw=0.8)
        axes[0].annotate(
            f"diverged at {run.diverged_at:g} {run.time_unit}",
            (run.diverged_at * scale, 0.9),
            xycoords=("data", "axes fraction"),
            color="r",
            fontsize=7,
        )


def plot_paths(a: Axes, run: Run) -> None:
    """The scenario's planar paths (reference, trail) in the plane, equal axes."""
    for name, (px, py) in run.meta.get("paths", {}).items():
        a.plot(run[px], run[py], lw=0.9, ls="--" if name == "reference" else "-", label=name)
        a.plot(run[px][:1], run[py][:1], "o", ms=3, color=a.get_lines()[-1].get_color())
    a.set_xlabel(f"x [{unit_of(run, px) or '-'}]")
    a.set_ylabel(f"y [{unit_of(run, py) or '-'}]", fontsize=8)
    a.set_aspect("equal", adjustable="datalim")
    a.legend(fontsize=7, loc="upper right", title="path in the plane (o: start)", title_fontsize=7)


def _lines(
    a: Axes,
    t: np.ndarray,
    series: list[tuple[str, np.ndarray]],
    log: bool,
    emphasis: Set[str] = frozenset(),
    dashed: Set[str] = frozenset(),
) -> None:
    """Named series on one axis: distinct colours (tab20 beyond 10 lines), the emphasised ones
    thick and black, a legend when there are several; |x| on a log scale with ``log``."""
    cmap = None if len(series) <= 10 else matplotlib.colormaps["tab20"]
    for i, (label, y) in enumerate(series):
        style: dict[str, Any] = {"lw": 0.8, "ls": "--" if label in dashed else "-"}
        if cmap is not None:
            style["color"] = cmap(i % 20)
        if label in emphasis:
            style.update(lw=2.0, color="k", zorder=5)
            label = f"{label} (emphasised)"
        if log:
            a.semilogy(t, np.abs(y) + 1e-15, label=f"|{label}|", **style)
        else:
            a.plot(t, y, label=label, **style)
    if len(series) > 1 or emphasis:
        a.legend(fontsize=7, loc="upper right", ncol=min(LEGEND_COLUMNS, len(series)))


def short_names(paths: list[str]) -> dict[str, str]:
    """Legend labels: each path's name without its group and without the prefix of at least
    :data:`MIN_SHARED_PREFIX` characters that all the names share up to a ``.`` or ``_``
    (``signals/uio.norm_S2`` -> ``S2`` beside its siblings)."""
    names = {p: p.partition("/")[2] or p for p in paths}
    if len(names) < 2:
        return names
    common = os.path.commonprefix(list(names.values()))  # noqa: RUF071 (cut at . or _ below)
    cut = max(common.rfind("."), common.rfind("_")) + 1
    if cut < MIN_SHARED_PREFIX:  # d_delta1 and d_delta1_ref keep their names
        return names
    return {p: n[cut:] or n for p, n in names.items()}


def _by_unit(run: Run, paths: list[str]) -> dict[str, list[str]]:
    """Paths grouped by their unit, in order (one unit per axis)."""
    out: dict[str, list[str]] = {}
    for p in paths:
        out.setdefault(unit_of(run, p), []).append(p)
    return out


def _present(run: Run, path: str) -> bool:
    group, _, name = path.partition("/")
    return name in run.arrays.get(group, {})


class _Panels:
    """The panels of one run (:func:`run_panels`), with what its figure declares (run.json's
    ``figure``: estimates, overlays, categories, thresholds, log axes, emphasis)."""

    def __init__(self, run: Run) -> None:
        self.run = run
        meta = run.meta.get("figure") or {}
        self.meta = meta
        self.log, self.emphasis = set(meta.get("log", [])), set(meta.get("emphasis", []))
        self.thresholds: dict[str, list[tuple[float, str]]] = {}
        for path, value, label in meta.get("thresholds", []):
            self.thresholds.setdefault(path, []).append((float(value), label))
        self.shown: set[str] = set()

    def series(
        self, paths: list[str], label: str, log: bool = False, dashed: frozenset[str] = frozenset()
    ) -> Callable:
        """A panel of the arrays ``paths`` (vector ones by component), their thresholds and
        the y-label ``label``; limits clipped to the spike-free range on a linear axis."""
        run = self.run

        def draw(a: Axes, t: np.ndarray) -> None:
            names = short_names(paths)
            series = []
            for p in paths:
                cols = np.asarray(run[p], dtype=float).reshape(len(run.t), -1)
                for i in range(cols.shape[1]):
                    name = names[p] if cols.shape[1] == 1 else f"{names[p]}[{i + 1}]"
                    series.append((name, cols[:, i]))
            _lines(
                a,
                t,
                series,
                log,
                {names[p] for p in paths if p in self.emphasis},
                {names[p] for p in dashed},
            )
            for p in paths:
                for value, text in self.thresholds.get(p, []):
                    a.axhline(value, color="r", lw=0.9, ls="--", label=text)
                    a.legend(fontsize=7, loc="upper left")
            a.set_ylabel(label, fontsize=8)
            values = np.concatenate([np.ravel(run[p]) for p in paths])
            if not log and robust_limits(a, values):
                a.set_title(f"{label} (limits clip the initial spike)", fontsize=7)

        return draw

    def tracking(self) -> list[Callable]:
        """Each tracked signal over its reference, then the tracking errors, one log panel per
        unit, then the inputs, one panel per unit."""
        run = self.run
        pairs = [tuple(p) for p in run.meta.get("tracking", [])]
        self.shown |= {p for pair in pairs for p in pair}
        out = [self.series([m, r], axis_label(run, m), dashed=frozenset({r})) for m, r in pairs]
        for unit, group in _by_unit(run, [m for m, _ in pairs]).items():
            chosen = [(m, r) for m, r in pairs if m in group]

            def errors(
                a: Axes, t: np.ndarray, chosen: list[tuple[str, str]] = chosen, unit: str = unit
            ) -> None:
                _lines(a, t, [(f"{m} - {r}", run[m] - run[r]) for m, r in chosen], log=True)
                a.set_ylabel(
                    f"|tracking error| [{unit}]" if unit else "|tracking error|", fontsize=8
                )

            out.append(errors)
        for unit, group in _by_unit(run, [f"u/{n}" for n in run.arrays["u"]]).items():
            out.append(self.series(group, f"u [{unit}]" if unit else "u"))
        return out

    def estimates(self) -> list[Callable]:
        """Each estimated state over its truth, then the estimation errors per unit (log)."""
        run, out = self.run, list[Callable]()
        for estimate, names in self.meta.get("estimates", []):
            if not _present(run, estimate):
                continue
            self.shown |= {estimate} | {f"state/{n}" for n in names}
            x_hat = np.asarray(run[estimate], dtype=float).reshape(len(run.t), -1)
            source = estimate.partition("/")[2]
            for i, name in enumerate(names):

                def over(
                    a: Axes,
                    t: np.ndarray,
                    i: int = i,
                    truth: str = f"state/{name}",
                    x_hat: np.ndarray = x_hat,
                    source: str = source,
                ) -> None:
                    a.plot(t, run[truth], lw=0.9, label=f"{truth} (truth)")
                    a.plot(t, x_hat[:, i], "--", lw=0.8, label=f"estimate ({source}[{i + 1}])")
                    a.legend(fontsize=7, loc="upper right")
                    a.set_ylabel(axis_label(run, truth), fontsize=8)

                out.append(over)
            for unit, group in _by_unit(run, [f"state/{n}" for n in names]).items():
                idx = [list(names).index(p.partition("/")[2]) for p in group]

                def errors(
                    a: Axes,
                    t: np.ndarray,
                    idx: list[int] = idx,
                    unit: str = unit,
                    names: tuple[str, ...] = names,
                    x_hat: np.ndarray = x_hat,
                ) -> None:
                    _lines(
                        a,
                        t,
                        [
                            (f"{names[i]} - estimate", run[f"state/{names[i]}"] - x_hat[:, i])
                            for i in idx
                        ],
                        log=True,
                    )
                    a.set_ylabel(
                        f"|estimation error| [{unit}]" if unit else "|estimation error|", fontsize=8
                    )

                out.append(errors)
        return out

    def overlays_and_categories(self) -> list[Callable]:
        """The declared overlays (log when they are errors or declared so) and the categorical
        signals as labelled steps."""
        run, out = self.run, list[Callable]()
        for title, paths in self.meta.get("overlays", []):
            present = [p for p in paths if _present(run, p)]
            self.shown |= set(present)
            units = {unit_of(run, p) for p in present}
            if present:
                log = any(is_error(p) or p in self.log for p in present)
                out.append(
                    self.series(
                        present, f"{title} [{units.pop()}]" if len(units) == 1 else title, log
                    )
                )
        for path, labels in self.meta.get("categories", []):
            if not _present(run, path):
                continue
            self.shown.add(path)

            def steps(
                a: Axes, t: np.ndarray, path: str = path, labels: tuple[str, ...] = labels
            ) -> None:
                v = np.asarray(run[path], dtype=float)
                a.step(t, np.where(np.isfinite(v) & (v >= 0), v, -1), where="post", lw=1.0)
                a.set_yticks(range(-1, len(labels)), ["none", *labels], fontsize=7)
                a.set_ylim(-1.5, len(labels) - 0.5)
                a.set_ylabel(path.partition("/")[2], fontsize=8)

            out.append(steps)
        return out

    def others(self) -> list[Callable]:
        """The scenario's panels and the first controller signals not shown yet (none of
        mixed units)."""
        run = self.run
        declared = [
            p for p in run.meta.get("panels", []) if p not in self.shown and _present(run, p)
        ]
        own = [
            f"signals/{n}"
            for n in run.arrays["signals"]
            if f"signals/{n}" not in self.shown
            and f"signals/{n}" not in declared
            and "mixed" not in unit_of(run, f"signals/{n}")
        ][:MAX_SIGNAL_PANELS]
        return [
            self.series([p], axis_label(run, p), is_error(p) or p in self.log)
            for p in declared + own
        ]


def run_panels(run: Run) -> list:
    """What :func:`plot_run` draws, one callable ``draw(axis, t)`` per panel, in sections
    separated by :data:`SECTION` (:func:`paginate` keeps a section on one page where it can):
    tracking and inputs, estimates over their truth, then overlays, categorical signals, the
    scenario's panels and the first controller signals."""
    p = _Panels(run)
    tracking = p.tracking()
    estimates = p.estimates()
    rest = p.overlays_and_categories()
    return [*tracking, SECTION, *estimates, SECTION, *rest, *p.others()]


def paginate(panels: list) -> list[list[Callable]]:
    """Pages of at most :data:`PAGE_PANELS` panels; a section (the panels between two
    :data:`SECTION` marks) that does not fit in what is left of a page starts a new one."""
    sections: list[list[Callable]] = []
    current: list[Callable] = []
    for p in panels + [SECTION]:
        if p is SECTION:
            if current:
                sections.append(current)
            current = []
        else:
            current.append(p)
    pages: list[list[Callable]] = [[]]
    for section in sections:
        if pages[-1] and len(pages[-1]) + len(section) > PAGE_PANELS:
            pages.append([])
        for p in section:
            if len(pages[-1]) == PAGE_PANELS:
                pages.append([])
            pages[-1].append(p)
    return pages


def page_paths(path: str | Path, pages: int) -> list[Path]:
    """``run.png`` and, for a run with more panels than one page holds, ``run_more.png``
    (and ``run_more2.png``, ...) beside it."""
    path = Path(path)
    return [path] + [
        path.with_name(f"{path.stem}_more{'' if i == 1 else i}{path.suffix}")
        for i in range(1, pages)
    ]


def plot_run(run: Run, path: str | Path, title: str = "") -> Path:
    """The panels of :func:`run_panels`, at most :data:`PAGE_PANELS` a figure: ``path`` and,
    when there are more, the next pages beside it (:func:`page_paths`, at most
    :data:`MAX_PAGES` in all; the last says how many panels only the recording shows). Planar paths get a
    panel of their own on the first page. Returns ``path``."""
    pages = paginate(run_panels(run))
    left = sum(len(p) for p in pages[MAX_PAGES:])
    pages = pages[:MAX_PAGES]
    scale, tlabel = display_time(run)
    t = run.t * scale
    for k, (page, out) in enumerate(zip(pages, page_paths(path, len(pages)))):
        paths = bool(run.meta.get("paths")) and k == 0
        rows = max(1, len(page))
        fig = Figure(figsize=(9, 1.9 * rows + 1.0 + 4.0 * paths))
        grid = fig.add_gridspec(rows + paths, 1, height_ratios=[1] * rows + [2.2] * paths)
        axes = [fig.add_subplot(grid[0])]
        axes += [fig.add_subplot(grid[i], sharex=axes[0]) for i in range(1, rows)]
        for a in axes[:-1]:
            a.tick_params(labelbottom=False)
        for a, draw in zip(axes, page):
            draw(a, t)
        axes[-1].set_xlabel(tlabel)
        mark_events(axes, run)
        if paths:
            plot_paths(fig.add_subplot(grid[rows]), run)
        more = f" (page {k + 1} of {len(pages)})" if len(pages) > 1 else ""
        if left and k == len(pages) - 1:
            more += f"; {left} more panels in the recording"
        fig.suptitle((title or _title(run)) + more, fontsize=10)
        save_figure(fig, out)
    return Path(path)


def dominant(values: dict[str, np.ndarray]) -> tuple[str, tuple[float, float], float] | None:
    """A run whose values span more than :data:`DOMINANT` times any other's (a chattering
    controller beside smooth ones): its label, the y-limits that show the others, and its
    largest magnitude; None when no run dominates."""
    spans = {}
    for label, v in values.items():
        v = v[np.isfinite(v)]
        if v.size:
            lo, hi = np.percentile(v, CLIP)
            spans[label] = (lo, hi, float(np.abs(v).max()))
    if len(spans) < 2:
        return None
    width = {k: hi - lo for k, (lo, hi, _) in spans.items()}
    wide = max(width, key=lambda k: width[k])
    others = [k for k in spans if k != wide]
    rest = max(width[k] for k in others)
    if not rest > 0 or width[wide] <= DOMINANT * rest:
        return None
    lo = min(spans[k][0] for k in others)
    hi = max(spans[k][1] for k in others)
    pad = 0.15 * (hi - lo)
    return wide, (lo - pad, hi + pad), spans[wide][2]


def chattering(values: dict[str, np.ndarray]) -> set[str]:
    """The runs whose signal varies more than :data:`DOMINANT` times the smoothest one's (total
    variation per sample): a sliding-mode controller's chattering torque beside smooth ones."""
    tv = {k: float(np.nanmean(np.abs(np.diff(v, axis=0)))) for k, v in values.items() if len(v) > 1}
    if len(tv) < 2 or not min(tv.values()) > 0:
        return set()
    smooth = min(tv.values())
    return {k for k, v in tv.items() if v > DOMINANT * smooth}


def running_mean(y: np.ndarray, t: np.ndarray, window: float) -> np.ndarray:
    """The centred mean of ``y`` over ``window`` (in the run's time unit), shorter at the ends."""
    Ts = float(t[1] - t[0]) if len(t) > 1 else 1.0
    n = max(1, int(round(window / Ts)))
    kernel = np.ones(n)
    num = np.convolve(np.nan_to_num(y), kernel, mode="same")
    return num / np.convolve(np.ones_like(y), kernel, mode="same")


def plot_overlay(
    runs: dict[str, Run],
    paths: list[str],
    path: str | Path,
    title: str = "",
    references: dict[str, str] | None = None,
) -> Path:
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
        rough = chattering({label: np.asarray(run[p], dtype=float) for label, run in runs.items()})
        for label, run in runs.items():
            cols = np.asarray(run[p], dtype=float).reshape(len(run.t), -1)
            values.append(cols.ravel())
            behind = label in rough  # drawn faint and below, so the others show
            for i in range(cols.shape[1]):
                a.plot(
                    run.t * scale,
                    cols[:, i],
                    lw=0.8,
                    color=colors[label],
                    alpha=ROUGH_ALPHA if behind else (1.0 if i == 0 else 0.6),
                    zorder=1 if behind else 3,
                    label=None if behind or i else label,
                )
                if behind:
                    a.plot(
                        run.t * scale,
                        running_mean(cols[:, i], run.t, CHATTER_WINDOW),
                        lw=1.2,
                        color=colors[label],
                        zorder=2,
                    )
        a.set_ylabel(axis_label(first, p), fontsize=8)
        wide = dominant(dict(zip(runs, values)))
        if wide is not None:
            label, (lo, hi), reach = wide
            a.set_ylim(lo, hi)
            a.set_title(
                f"{p}: limits set by the other runs; {label} reaches {reach:.3g} "
                f"{unit_of(first, p)}".rstrip(),
                fontsize=7,
            )
        elif robust_limits(a, np.concatenate(values)):
            a.set_title(f"{p} (limits clip the initial spike)", fontsize=7)
        if rough:
            a.set_title(
                f"{a.get_title() or p}; faint: the chattering of {', '.join(sorted(rough))}"
                f", bold: its {CHATTER_WINDOW:g} s mean",
                fontsize=7,
            )
        if p in refs:
            a = next(axes)
            for label, run in runs.items():
                a.semilogy(
                    run.t * scale,
                    np.abs(run[p] - run[refs[p]]) + 1e-15,
                    lw=0.8,
                    color=colors[label],
                )
            unit = unit_of(first, p)
            a.set_ylabel(
                f"|{p.partition('/')[2]} error|" + (f" [{unit}]" if unit else ""), fontsize=8
            )
    handles = [h for h in fig.axes[0].get_lines() if not str(h.get_label()).startswith("_")]
    fig.legend(handles=handles, loc="upper right", fontsize=8, ncol=min(6, len(handles)))
    fig.axes[-1].set_xlabel(tlabel)
    mark_events(fig.axes, first)
    fig.suptitle(title, fontsize=10, x=0.02, ha="left")
    return save_figure(fig, path)
