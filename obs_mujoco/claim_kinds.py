"""The common kinds of ledger row, each declared once: the criterion text, the check and the
standard figure all come from the one declaration, so a threshold or a window is written once.

* :func:`bound`: the largest |signal| over a window stays below a limit (a convergence band);
* :func:`printed`: a number measured on a run against the book's printed number (within
  :data:`~obs_mujoco.claims.TOLERANCE` unless the declaration says otherwise).

A row with a criterion of its own still passes ``check=`` and ``figure=`` to
:class:`~obs_mujoco.claims.Claim`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from .claims import TOLERANCE, Claim, Outcome, within
from .figures import save_figure, unit_of
from .run import Run
from .scenario import Scenario

#: what |x| is drawn at where it is exactly 0 on a log axis
LOG_FLOOR = 1e-12


@dataclass(frozen=True)
class Signal:
    """What a row measures on a run: its samples, (N,) or (N, k), with a label and a unit."""

    label: str
    unit: str
    of: Callable[[Run], np.ndarray]
    #: for a gap between two run arrays: (measured, reference), drawn over the gap by ``bound``
    pair: tuple[str, str] | None = None

    @classmethod
    def gap(cls, label: str, unit: str, measured: str, reference: str) -> Signal:
        """``run[measured] - run[reference]``, the two arrays shown above it in the figure."""
        return cls(label, unit, lambda run: run[measured] - run[reference], (measured, reference))


@dataclass(frozen=True)
class Window:
    """The times a row checks, ``[t0, t1]`` in the run's time unit (``t1`` None: to the end)."""

    t0: float
    t1: float | None = None

    def mask(self, t: np.ndarray) -> np.ndarray:
        return (t >= self.t0) & (t <= (t[-1] if self.t1 is None else self.t1))

    def text(self, run: Run | None = None, end: float | None = None) -> str:
        last = self.t1 if self.t1 is not None else (run.t[-1] if run is not None else end)
        return f"[{self.t0:g}, {last:g}]"


@dataclass(frozen=True)
class Also:
    """A further condition of a :func:`bound` row: a number of the run, how the measured text
    shows it (a format of ``value``), whether it holds and the criterion's words for it."""

    text: str
    value: Callable[[Run], float]
    holds: Callable[[float], bool] | None = None
    criterion: str = ""


def with_unit(text: str, unit: str) -> str:
    """``text unit``, or the text alone for a dimensionless signal (unit "" or "1")."""
    return text if unit in ("", "1") else f"{text} {unit}"


def largest(run: Run, signal: Signal, window: Window) -> float:
    """max |signal| over the window (every component)."""
    return float(np.max(np.abs(np.asarray(signal.of(run))[window.mask(run.t)])))


#: the measured panel is zoomed on the checked window when the whole run spans this many times
#: more (a divergence after the window would flatten what the row checks)
ZOOM_RATIO = 5.0


def _draw_shown(
    a: Axes, r: Run, shown: tuple[tuple[str, str], ...], window: Window, unit: str
) -> None:
    """The (measured, reference) pairs over time, zoomed on the window when the rest of the run
    dwarfs it."""
    inside, values = window.mask(r.t), []
    for measured_path, reference in shown:
        (line,) = a.plot(r.t, r[measured_path], lw=0.9, label=measured_path)
        a.plot(r.t, r[reference], "--", color=line.get_color(), lw=0.8, label=reference)
        values += [np.asarray(r[measured_path]), np.asarray(r[reference])]
    a.axvspan(r.t[inside][0], r.t[inside][-1], color="0.93", zorder=0)
    every, checked = np.concatenate(values), np.concatenate([v[inside] for v in values])
    lo, hi = float(checked.min()), float(checked.max())
    if hi > lo and every.max() - every.min() > ZOOM_RATIO * (hi - lo):
        pad = 0.2 * (hi - lo)
        a.set_ylim(lo - pad, hi + pad)
        a.set_title("zoomed on the checked window", fontsize=7)
    a.legend(fontsize=7, ncol=len(shown))
    a.set_ylabel(with_unit("measured and reference", f"[{unit}]" if unit not in ("", "1") else ""))


def bound(
    *,
    id: str,
    text: str,
    book_value: str | None,
    where: str,
    run: tuple[str, Scenario],
    signal: Signal,
    limit: float,
    window: Window,
    measured: str,
    title: str,
    also: tuple[Also, ...] = (),
    shown: tuple[tuple[str, str], ...] = (),
    **claim: Any,
) -> Claim:
    """A row "max |signal| on the window < limit" (and every :class:`Also`). ``measured`` formats
    ``value`` (the largest |signal|) and ``window`` (its times); ``shown``: (measured, reference)
    array pairs drawn above it in the figure."""
    key, _ = run
    horizon = "the run's end" if window.t1 is None else f"{window.t1:g}"
    criterion = with_unit(
        f"max |{signal.label}| on [{window.t0:g}, {horizon}] < {limit:g}", signal.unit
    )
    criterion += "".join(f" and {a.criterion}" for a in also if a.criterion)

    def check(runs: dict[str, Run]) -> Outcome:
        r = runs[key]
        value = largest(r, signal, window)
        parts = [measured.format(value=value, window=window.text(r))]
        holds = value < limit
        for a in also:
            v = a.value(r)
            parts.append(a.text.format(value=v))
            holds = holds and (a.holds is None or a.holds(v))
        return Outcome("; ".join(parts), holds)

    pairs = shown + ((signal.pair,) if signal.pair is not None else ())

    def figure(runs: dict[str, Run], path: Path) -> Path:
        r = runs[key]
        fig = Figure(figsize=(9, 6 if pairs else 3.6))
        axes = fig.subplots(2 if pairs else 1, 1, sharex=True, squeeze=False)[:, 0]
        if pairs:
            _draw_shown(axes[0], r, pairs, window, unit_of(r, pairs[0][0]) or signal.unit)
        x = np.abs(np.asarray(signal.of(r), dtype=float).reshape(len(r.t), -1))
        a = axes[-1]
        for i in range(x.shape[1]):
            a.semilogy(
                r.t,
                x[:, i] + LOG_FLOOR,
                lw=0.8,
                label=f"|{signal.label}{i + 1 if x.shape[1] > 1 else ''}|",
            )
        a.axhline(limit, color="r", lw=0.8, label=with_unit(f"criterion {limit:g}", signal.unit))
        a.axvspan(
            window.t0,
            window.t1 if window.t1 is not None else r.t[-1],
            color="0.93",
            zorder=0,
            label=f"checked on {window.text(r)} {r.time_unit}",
        )
        a.set_ylabel(f"|{signal.label}| [{signal.unit}]")
        a.set_xlabel(f"t [{r.time_unit}]")
        a.legend(fontsize=7, ncol=5)
        fig.suptitle(
            f"{title}: max |{signal.label}| on {window.text(r)} {r.time_unit} "
            + with_unit(f"= {largest(r, signal, window):.2e}", signal.unit),
            fontsize=9,
        )
        return save_figure(fig, path)

    return Claim(
        id, text, book_value, (run,), check, figure, where=where, criterion=criterion, **claim
    )


def printed(
    *,
    id: str,
    text: str,
    book_value: str | None,
    where: str,
    run: tuple[str, Scenario],
    signal: Signal,
    book: float,
    at: float,
    measured: str,
    title: str,
    tolerance: float = TOLERANCE,
    **claim: Any,
) -> Claim:
    """A row "the signal at time ``at`` is the book's printed ``book`` within ``tolerance``".
    ``measured`` formats ``value``, ``percent`` (its difference from the book's, in %), ``book``
    and ``at``."""
    key, _ = run
    criterion = f"{signal.label}({at:g}) within {tolerance:.0%} of {book:g}"

    def value(r: Run) -> float:
        return float(np.asarray(signal.of(r))[int(np.argmin(np.abs(r.t - at)))])

    def check(runs: dict[str, Run]) -> Outcome:
        v = value(runs[key])
        return Outcome(
            measured.format(value=v, percent=100 * (v / book - 1), book=book, at=at),
            within(v, book, tolerance),
        )

    def figure(runs: dict[str, Run], path: Path) -> Path:
        r = runs[key]
        fig = Figure(figsize=(9, 3.6))
        a = fig.subplots()
        a.plot(r.t, signal.of(r), lw=0.9, label=f"{signal.label} ({key})")
        a.axhline(book, color="k", ls="--", lw=0.8, label=f"book: {signal.label}({at:g}) = {book}")
        a.axhspan(
            (1 - tolerance) * book,
            (1 + tolerance) * book,
            color="0.9",
            zorder=0,
            label=f"±{tolerance:.0%}",
        )
        v = value(r)
        a.annotate(
            f"{signal.label}({at:g}) = {v:.3f}", (at, v), fontsize=8, ha="right", va="bottom"
        )
        a.set_xlabel(f"t [{r.time_unit}]")
        a.set_ylabel(f"{signal.label} [{signal.unit}]")
        a.legend(fontsize=7)
        fig.suptitle(title, fontsize=9)
        return save_figure(fig, path)

    return Claim(
        id, text, book_value, (run,), check, figure, where=where, criterion=criterion, **claim
    )
