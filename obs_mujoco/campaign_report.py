"""The report of a campaign folder: ``report.md`` with the quantiles of each metric, the
outcome (done / diverged / error) rate per value of each varied setting, and one figure per
varied setting (each metric against it: a box per value for a few values, a scatter for draws).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from .challenges import is_challenge, kind_of
from .errors import OutputError
from .figures import save_figure

QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)
OUTCOMES = ("done", "diverged", "error")
MAX_BOXES = 12  # more distinct values than this: a scatter plot
_TRACKING = (".rms", ".max", ".settling_time")
_INPUT = ("input.peak", "input.energy")


def metric_columns(table: pd.DataFrame) -> list[str]:
    """The figures of merit a report shows: tracking RMS, max and settling time per tracked
    signal, peak and energy of the input, and the scenario's own metrics."""
    return [
        c
        for c in table.columns
        if (c.endswith(_TRACKING) and not c.startswith(("setting.", "version.")))
        or c in _INPUT
        or c.startswith("scenario.")
    ]


def quantile_table(table: pd.DataFrame, metrics: list[str]) -> pd.DataFrame:
    """Quantiles of each metric over the points that ran to the end."""
    done = table[table["status"] == "done"]
    rows = {
        m: [float(done[m].quantile(q)) if done[m].notna().any() else np.nan for q in QUANTILES]
        + [int(done[m].notna().sum())]
        for m in metrics
    }
    return pd.DataFrame.from_dict(
        rows, orient="index", columns=[f"q{int(100 * q)}" for q in QUANTILES] + ["n"]
    )


def _groups(values: pd.Series) -> pd.Series:
    """The value of a setting, or its quantile bin when it takes many values (draws)."""
    if values.nunique() <= MAX_BOXES:
        return values
    return pd.qcut(values.astype(float), 5, duplicates="drop").astype(str)


def outcome_rates(table: pd.DataFrame, setting: str) -> pd.DataFrame:
    """Fraction of points done / diverged / error per value (or bin) of a setting."""
    g = _groups(table[f"setting.{setting}"])
    counts = pd.crosstab(g, table["status"]).reindex(columns=OUTCOMES, fill_value=0)
    return counts.div(counts.sum(axis=1), axis=0)


def outcome_shares(table: pd.DataFrame, setting: str) -> pd.DataFrame:
    """:func:`outcome_rates` as text for the report: ``67 % (2 of 3)`` per value and outcome."""
    g = _groups(table[f"setting.{setting}"])
    counts = pd.crosstab(g, table["status"]).reindex(columns=OUTCOMES, fill_value=0)
    totals = counts.sum(axis=1)
    shares = counts.apply(lambda col: [f"{c / n:.0%} ({c} of {n})" for c, n in zip(col, totals)])
    shares.index.name = setting
    return shares


def _axis_label(setting: str) -> str:
    """A varied setting's axis label, a challenge's with its unit."""
    return f"{setting} [{kind_of(setting)[0].unit}]" if is_challenge(setting) else setting


def _boxes(a: Axes, done: pd.DataFrame, col: str, metric: str, values: list) -> None:
    """One box per value of ``col``; several controllers side by side, one colour each."""
    controllers = sorted(done["controller"].unique()) or [""]
    width = 0.8 / len(controllers)
    for i, c in enumerate(controllers):
        rows = done[done["controller"] == c] if len(controllers) > 1 else done
        data = [rows.loc[rows[col] == v, metric].dropna().to_numpy() for v in values]
        shift = (i - (len(controllers) - 1) / 2) * width
        color = f"C{i}"
        a.boxplot(
            data,
            positions=np.arange(len(values)) + shift,
            widths=width * 0.9,
            patch_artist=True,
            boxprops={"facecolor": color, "alpha": 0.5},
            medianprops={"color": "k"},
            manage_ticks=False,
        )
        if len(controllers) > 1:
            a.plot([], [], "s", color=color, alpha=0.5, label=c)
    a.set_xticks(range(len(values)), [f"{v:g}" if isinstance(v, float) else str(v) for v in values])
    if len(controllers) > 1:
        a.legend(fontsize=6)


def _figure(table: pd.DataFrame, setting: str, metrics: list[str], path: Path) -> Path:
    done = table[table["status"] == "done"]
    units = units_of(table)
    col = f"setting.{setting}"
    n = len(metrics) + 1
    cols = min(3, n)
    rows = -(-n // cols)
    fig = Figure(figsize=(4 * cols, 3 * rows))
    axes = np.atleast_1d(fig.subplots(rows, cols)).ravel()
    boxes = table[col].nunique() <= MAX_BOXES
    label = _axis_label(setting)
    for a, m in zip(axes, metrics):
        if boxes:
            _boxes(a, done, col, m, sorted(table[col].unique()))
        else:
            for c, rows_c in done.groupby("controller"):
                a.plot(rows_c[col], rows_c[m], ".", ms=4, label=f"{c} (done)")
            a.legend(fontsize=7)
        a.set_title(m, fontsize=8)
        a.set_ylabel(f"[{units[m]}]" if units.get(m) else "", fontsize=7)
        a.set_xlabel(label)
        a.tick_params(labelsize=7)
    rates = outcome_rates(table, setting)
    ax = axes[len(metrics)]
    bottom = np.zeros(len(rates))
    for outcome, color in zip(OUTCOMES, ("tab:green", "tab:orange", "tab:red")):
        ax.bar(range(len(rates)), rates[outcome], bottom=bottom, color=color, label=outcome)
        bottom += rates[outcome].to_numpy()
    ax.set_xticks(range(len(rates)), [str(i) for i in rates.index], fontsize=6, rotation=30)
    ax.set_ylabel("fraction of points")
    ax.set_title("outcome per value", fontsize=8)
    ax.set_xlabel(label)
    ax.legend(fontsize=7)
    for a in axes[n:]:
        a.set_visible(False)
    fig.suptitle(
        f"campaign: metrics against {setting} ({len(done)} of {len(table)} points done)", fontsize=9
    )
    return save_figure(fig, path)


def _cell(v: object) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def units_of(table: pd.DataFrame) -> dict[str, str]:
    """The metric units the points recorded (the first point that has them)."""
    for text in table.get("units", pd.Series(dtype=str)).dropna():
        units = json.loads(text) if text else {}
        if units:  # a failed point records none
            return units
    return {}


def markdown_table(df: pd.DataFrame) -> str:
    """A DataFrame as a Markdown table (index first, floats to 4 significant digits)."""
    head = "| " + " | ".join([df.index.name or ""] + [str(c) for c in df.columns]) + " |"
    rule = "|" + "---|" * (len(df.columns) + 1)
    lines = [head, rule]
    for idx, row in df.iterrows():
        cells = [_cell(v) for v in [idx, *row]]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _with_units(q: pd.DataFrame, units: dict[str, str]) -> pd.DataFrame:
    q.index = [f"{m} [{units[m]}]" if units.get(m) else m for m in q.index]
    q.index.name = "metric"
    return q


def challenge_axes(varied: list[str]) -> list[str]:
    """The report's lines naming the varied challenges (none: no line)."""
    rows = []
    for v in varied:
        if is_challenge(v):
            kind, _ = kind_of(v)
            rows.append(f"- `{v}` ({kind.unit}): {kind.doc}")
    return ["Challenge axes:", "", *rows, ""] if rows else []


def write_report(out_dir: str | Path) -> Path:
    """``report.md`` and one PNG per varied setting in the campaign folder."""
    from .campaign import load_results, read_spec

    out = Path(out_dir)
    spec = read_spec(out)
    if spec is None:
        raise OutputError(f"{out} is not a campaign folder (no campaign.json)")
    table = load_results(out)
    if table.empty:
        raise OutputError(f"{out}/results holds no finished point")
    metrics = metric_columns(table)
    counts = table["status"].value_counts().reindex(OUTCOMES, fill_value=0)
    lines = [
        f"# Campaign {', '.join(spec.get('scenarios', []))} "
        f"({', '.join(spec.get('controllers', []))})",
        "",
        f"{len(table)} points: {counts['done']} done, {counts['diverged']} diverged, "
        f"{counts['error']} failed. Varied: {', '.join(spec.get('varied', [])) or 'seed'}. "
        'Read the whole table with `obs_mujoco.campaign.load_results("DIR")`, DIR this '
        "folder.",
        "",
        *challenge_axes(spec.get("varied", [])),
        "## Quantiles of the metrics (points done)",
        "",
        markdown_table(_with_units(quantile_table(table, metrics), units_of(table))),
        "",
    ]
    for setting in spec.get("varied", []):
        if f"setting.{setting}" not in table:
            continue
        stem = re.sub(r"[^\w.-]", "_", setting)  # a glob's * is no file name
        fig = _figure(table, setting, metrics, out / f"report_{stem}.png")
        lines += [
            f"## Against {setting}",
            "",
            f"![{setting}]({fig.name})",
            "",
            "Outcomes per value (share of its points, and their count):",
            "",
            markdown_table(outcome_shares(table, setting)),
            "",
        ]
    failed = table[table["status"] != "done"]
    if len(failed):
        lines += [
            "## Points not done",
            "",
            "| key | status | diverged at | message |",
            "|---|---|---|---|",
        ]
        for _, r in failed.iterrows():
            lines.append(
                f"| {r['key']} | {r['status']} | {r['diverged_at']:.4g} | "
                f"{str(r['message'])[:120].replace('|', '/')} |"
            )
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path
