"""PNG figures of runs (matplotlib, headless)."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .run import Run  # noqa: E402

MAX_SIGNAL_PANELS = 4


def save_figure(fig: plt.Figure, path: str | Path) -> Path:
    """Lay out, write as PNG and close."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def axis_label(run: Run, path: str) -> str:
    """``name [unit]`` of a run array ``group/name`` (the name alone when it has no unit)."""
    group, _, name = path.partition("/")
    unit = run.units.get(group, {}).get(name)
    return f"{name} [{unit}]" if unit else name


def plot_run(run: Run, path: str | Path, title: str = "") -> Path:
    """Tracking (measured against reference), inputs and the first controller signals."""
    pairs = run.meta.get("tracking", [])
    shown = {p for pair in pairs for p in pair}
    signals = [n for n in run.arrays["signals"] if f"signals/{n}" not in shown][:MAX_SIGNAL_PANELS]
    rows = len(pairs) + 1 + len(signals)
    fig, axes = plt.subplots(rows, 1, figsize=(8, 1.8 * rows + 0.6), sharex=True, squeeze=False)
    ax = iter(axes[:, 0])
    for measured, ref in pairs:
        a = next(ax)
        a.plot(run.t, run[measured], label=measured)
        a.plot(run.t, run[ref], "--", label=ref)
        a.set_ylabel(axis_label(run, measured), fontsize=8)
        a.legend(fontsize=7, loc="upper right")
    a = next(ax)
    for name, u in run.arrays["u"].items():
        a.plot(run.t, u, label=name, lw=0.8)
    a.set_ylabel("u", fontsize=8)
    a.legend(fontsize=7, loc="upper right")
    for name in signals:
        a = next(ax)
        a.plot(run.t, np.asarray(run.arrays["signals"][name]).reshape(len(run.t), -1), lw=0.8)
        a.set_ylabel(axis_label(run, f"signals/{name}"), fontsize=8)
    axes[-1, 0].set_xlabel(f"t [{run.meta.get('time_unit', 's')}]")
    if run.diverged_at is not None:
        for a in axes[:, 0]:
            a.axvline(run.diverged_at, color="r", lw=0.8)
    fig.suptitle(title or f"{run.meta.get('scenario')} / {run.meta.get('controller')}")
    return save_figure(fig, path)


def plot_overlay(runs: dict[str, Run], paths: list[str], path: str | Path,
                 title: str = "", references: dict[str, str] | None = None) -> Path:
    """The same arrays of several runs (e.g. controllers) on shared axes; ``references`` maps a
    plotted path to the reference path drawn dashed (taken from the first run)."""
    fig, axes = plt.subplots(len(paths), 1, figsize=(8, 1.9 * len(paths) + 0.6), sharex=True,
                             squeeze=False)
    first = next(iter(runs.values()))
    for a, p in zip(axes[:, 0], paths):
        if references and p in references:
            a.plot(first.t, first[references[p]], "k--", lw=0.8, label=references[p])
        for label, run in runs.items():
            cols = np.asarray(run[p]).reshape(len(run.t), -1)
            for i in range(cols.shape[1]):
                name = label if cols.shape[1] == 1 else f"{label} [{i + 1}]"
                a.plot(run.t, cols[:, i], lw=0.8, label=name)
        a.set_ylabel(p, fontsize=8)
        a.legend(fontsize=7, loc="upper right")
    axes[-1, 0].set_xlabel(f"t [{first.meta.get('time_unit', 's')}]")
    fig.suptitle(title)
    return save_figure(fig, path)
