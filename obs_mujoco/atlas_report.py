"""The atlas's report: ``atlas.md`` (per chapter the criterion and the table
``design | axis | survives up to | baseline survives up to | ratio``), one figure per axis (the
criterion metric against severity, both designs, the bound and the boundaries marked) and the
2-D map of each design."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from .atlas import Axis, ChapterAtlas, Result, map_values, nominal
from .boundary import FAILS_NOMINAL, SEED_FRACTION, WHOLE_RANGE, Boundary
from .figures import save_figure


def _label(atlas: ChapterAtlas, key: str) -> str:
    unit = atlas.axis(key).unit
    return f"{key} [{unit}]" if unit else key


def reach(b: Boundary | None, axis: Axis) -> str:
    """A boundary as the table shows it."""
    unit = f" {axis.unit}" if axis.unit and axis.unit not in ("x", "1") else ""
    if b is None:
        return "not searched"
    if b.outcome == FAILS_NOMINAL:
        return "fails at nominal"
    if b.outcome == WHOLE_RANGE:
        return f">= {b.survives:g}{unit} (whole range)"
    return f"{b.survives:.4g}{unit} (fails at {b.fails:.4g})"


def margin(b: Boundary | None, start: float) -> float:
    """How far from nominal a design survives (0 when it fails there already)."""
    if b is None or b.survives is None:
        return 0.0
    return abs(b.survives - start)


def ratio(design: Boundary | None, baseline: Boundary | None, start: float) -> str:
    """The design's margin over the baseline's (">=" or "<=" where a side survives the whole
    range, so the true ratio is bounded only)."""
    m, mb = margin(design, start), margin(baseline, start)
    if mb == 0.0:
        return "n/a (the baseline fails at nominal)" if m > 0 else "n/a"
    text = f"{m / mb:.2f}"
    whole_d = design is not None and design.outcome == WHOLE_RANGE
    whole_b = baseline is not None and baseline.outcome == WHOLE_RANGE
    if whole_d and not whole_b:
        return f">= {text}"
    if whole_b and not whole_d:
        return f"<= {text}"
    return text


def rows(atlas: ChapterAtlas, result: Result) -> list[dict[str, str]]:
    """The chapter's table rows, one per axis."""
    out = []
    for axis in atlas.axes:
        b = result.boundaries.get((atlas.chapter, atlas.design.label, axis.key))
        base = (
            result.boundaries.get((atlas.chapter, atlas.baseline.label, axis.key))
            if atlas.baseline
            else None
        )
        if b is None and base is None:
            continue
        start = nominal(atlas, axis)
        out.append(
            {
                "design": atlas.design.label,
                "axis": f"`{axis.key}` (from {start:g})",
                "survives up to": reach(b, axis),
                "baseline survives up to": reach(base, axis) if atlas.baseline else "no baseline",
                "ratio": ratio(b, base, start) if atlas.baseline else "",
                "_less": "yes" if atlas.baseline and margin(b, start) < margin(base, start) else "",
            }
        )
    return out


def _axis_figure(
    atlas: ChapterAtlas, axis: Axis, table: pd.DataFrame, result: Result, path: Path
) -> Path:
    """The criterion metric against the axis's severity, both designs, bound and boundaries."""
    fig = Figure(figsize=(7, 4))
    a: Axes = fig.subplots()
    bound = atlas.survival.bounds[0]
    finite = []
    for i, design in enumerate(atlas.designs()):
        sel = table[(table["design"] == design.label) & (table["axis"] == axis.key)]
        if sel.empty:
            continue
        color = f"C{i}"
        mean = sel.groupby("value")["metric"].median().sort_index()
        shown = mean.replace(np.inf, np.nan)
        finite += list(shown.dropna())
        a.plot(shown.index, shown.values, "o-", color=color, label=f"{design.label} (median)")
        if sel["seed"].nunique() > 1:
            pts = sel.replace(np.inf, np.nan)
            a.plot(pts["value"], pts["metric"], ".", color=color, alpha=0.3, ms=3)
        lost = mean[~np.isfinite(mean)]
        for v in lost.index:
            a.axvline(v, color=color, lw=0.5, ls=":")
        b = result.boundaries.get((atlas.chapter, design.label, axis.key))
        if b is not None and b.survives is not None:
            a.axvline(b.survives, color=color, ls="--", lw=1.2, label=f"{design.label} boundary")
    crit = atlas.criterion_of(atlas.design).bounds[0]
    a.axhline(crit.value, color="k", lw=1, label=f"criterion: {crit.text()}")
    if finite and min(finite) > 0 and max(finite) / min(finite) > 100:
        a.set_yscale("log")
    a.set_xlabel(_label(atlas, axis.key))
    unit = f" [{bound.unit}]" if bound.unit else ""
    a.set_ylabel(f"{bound.columns[0] if len(bound.columns) == 1 else 'worst of the bound'}{unit}")
    title = f"{atlas.chapter} {atlas.scenario}: against {axis.key} (dotted: a run lost)"
    a.set_title(title, fontsize=9)
    a.legend(fontsize=7)
    return save_figure(fig, path)


def _map_figure(atlas: ChapterAtlas, table: pd.DataFrame, grid: int, path: Path) -> Path:
    """Each design's share of surviving runs over the two principal axes, the boundary drawn."""
    kx, ky = atlas.grid
    xs, ys = map_values(atlas, kx, grid), map_values(atlas, ky, grid)
    designs = atlas.designs()
    fig = Figure(figsize=(5 * len(designs), 4))
    axes = np.atleast_1d(fig.subplots(1, len(designs)))
    sel_all = table[table["axis"] == "map"]
    for a, design in zip(axes, designs):
        sel = sel_all[sel_all["design"] == design.label]
        share = np.full((len(ys), len(xs)), np.nan)
        for (x, y), g in sel.groupby(["value", "value2"]):
            i, j = int(np.argmin(abs(ys - y))), int(np.argmin(abs(xs - x)))
            share[i, j] = g["holds"].mean()
        mesh = a.pcolormesh(xs, ys, share, vmin=0, vmax=1, cmap="RdYlGn", shading="nearest")
        if np.isfinite(share).all() and len(xs) > 1 and len(ys) > 1:
            a.contour(xs, ys, share, levels=[SEED_FRACTION - 1e-9], colors="k", linewidths=1.5)
        a.set_xlabel(_label(atlas, kx))
        a.set_ylabel(_label(atlas, ky))
        a.set_title(f"{design.label}: share of runs surviving (black: boundary)", fontsize=8)
        fig.colorbar(mesh, ax=a, label="share surviving")
    fig.suptitle(f"{atlas.chapter} {atlas.scenario}: {atlas.survival.criterion()}", fontsize=8)
    return save_figure(fig, path)


def _markdown(rows_: list[dict[str, str]]) -> list[str]:
    cols = ["design", "axis", "survives up to", "baseline survives up to", "ratio"]
    out = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    out += ["| " + " | ".join(r[c] for c in cols) + " |" for r in rows_]
    return out


def write_atlas(out_dir: str | Path, selected: list[ChapterAtlas], result: Result) -> Path:
    """``atlas.md`` and its figures in ``out_dir``."""
    out = Path(out_dir)
    table = result.table()
    lines = [
        "# Robustness atlas",
        "",
        "How far each chapter's design survives each challenge, against its baseline: the largest "
        "severity at which the chapter's criterion still holds, found by bracketing and "
        f"bisection (a random axis: for {SEED_FRACTION:.0%} of its seeds). Ratio: the design's "
        "distance from nominal over the baseline's. Every run is a row under `results/`; "
        "`atlas.parquet` holds each evaluation's verdict and criterion metric.",
        "",
    ]
    for atlas in selected:
        chapter_rows = rows(atlas, result)
        sub = table[table["chapter"] == atlas.chapter] if len(table) else table
        lines += [
            f"## {atlas.chapter}: {atlas.scenario}",
            "",
            f"Survives when: {atlas.survival.text} ({atlas.survival.criterion()}). {atlas.why}",
            "",
            f"Designs: {atlas.design.label} (the book's)"
            + (f", baseline {atlas.baseline.label}." if atlas.baseline else "; no baseline."),
            "",
            *_markdown(chapter_rows),
            "",
        ]
        less = [r["axis"] for r in chapter_rows if r["_less"]]
        if less:
            worse = ", ".join(less)
            lines += [f"The book's design survives less than the baseline on {worse}.", ""]
        for axis in atlas.axes:
            if len(sub) and (sub["axis"] == axis.key).any():
                name = f"atlas_{atlas.chapter}_{_stem(axis.key)}.png"
                fig = _axis_figure(atlas, axis, sub, result, out / name)
                lines += [f"![{axis.key}]({fig.name})", ""]
        if len(sub) and (sub["axis"] == "map").any():
            name = f"atlas_{atlas.chapter}_map.png"
            fig = _map_figure(atlas, sub, result.options.grid, out / name)
            lines += [f"![map]({fig.name})", ""]
    path = out / "atlas.md"
    path.write_text("\n".join(lines) + "\n")
    return path


def summary(atlas: ChapterAtlas, result: Result, link: str) -> str:
    """The chapter's atlas as a section of its ledger report (``reproduce --atlas``)."""
    lines = [
        "## Robustness atlas",
        "",
        f"Survives when: {atlas.survival.text} ({atlas.survival.criterion()}). "
        f"Figures and the map: [{link}]({link}).",
        "",
        *_markdown(rows(atlas, result)),
    ]
    return "\n".join(lines) + "\n"


def _stem(key: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "._-" else "_" for ch in key)


def headline(atlas: ChapterAtlas, result: Result) -> str:
    """The chapter's headline margin: its first axis, design against baseline."""
    first = rows(atlas, result)[:1]
    if not first:
        return "not searched"
    r = first[0]
    key = atlas.axes[0].key
    return f"{key}: {r['survives up to']} vs {r['baseline survives up to']}"
