"""Survival criteria: what a design must still do under a challenge, as bounds on the metrics of
a run (the columns of a campaign row: ``y/q1.max``, ``scenario.<metric>``). A diverged or failed
run does not survive."""

from __future__ import annotations

import math
import operator
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

_OPS = {"<=": operator.le, ">=": operator.ge}


@dataclass(frozen=True)
class Bound:
    """``max(columns) <= value`` (or ``min(columns) >= value``), in ``unit``."""

    columns: tuple[str, ...]
    op: str
    value: float
    unit: str = ""

    def __post_init__(self) -> None:
        if self.op not in _OPS:
            raise ValueError(f"a bound's op is <= or >=, got {self.op!r}")

    def measured(self, row: Mapping[str, Any]) -> float:
        """The worst of the columns (NaN when one is missing)."""
        values = [float(row.get(c, math.nan)) for c in self.columns]
        if any(math.isnan(v) for v in values):
            return math.nan
        return max(values) if self.op == "<=" else min(values)

    def holds(self, row: Mapping[str, Any]) -> bool:
        v = self.measured(row)
        return not math.isnan(v) and _OPS[self.op](v, self.value)

    def text(self) -> str:
        what = self.columns[0] if len(self.columns) == 1 else f"max of {', '.join(self.columns)}"
        if self.op == ">=":
            what = what.replace("max of", "min of")
        return f"{what} {self.op} {self.value:g}{' ' + self.unit if self.unit else ''}"


@dataclass(frozen=True)
class Survival:
    """A design survives a run when the run finished and every bound holds. ``text`` says
    what it means in the chapter's words (its README states it and why this bound); the first
    bound's measured value is the criterion metric the atlas draws against severity."""

    text: str
    bounds: tuple[Bound, ...]

    def holds(self, row: Mapping[str, Any]) -> bool:
        return row.get("status") == "done" and all(b.holds(row) for b in self.bounds)

    def metric(self, row: Mapping[str, Any]) -> float:
        """The first bound's measured value (infinite when the run diverged or failed)."""
        return self.bounds[0].measured(row) if row.get("status") == "done" else math.inf

    def criterion(self) -> str:
        return " and ".join(b.text() for b in self.bounds)
