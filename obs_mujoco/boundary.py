"""The boundary search of the robustness atlas: the largest severity at which a criterion still
holds, by bracketing and bisection, assuming it holds up to a threshold and fails beyond.

A search is a generator: it yields the severities of its next round (several searches run
their rounds together, each round one batch of runs) and receives, for each, whether the
criterion held (on a random axis: whether it held for at least :data:`SEED_FRACTION` of the
seeds). It returns the :class:`Boundary`.
"""

from __future__ import annotations

import math
from collections.abc import Generator
from dataclasses import dataclass

#: a random axis's severity survives when the criterion holds for this share of its seeds
SEED_FRACTION = 0.9

#: what a search found: the boundary inside the range, the whole range survived, the design
#: failing at the nominal severity already
INSIDE, WHOLE_RANGE, FAILS_NOMINAL = "inside", "whole range", "fails at nominal"


@dataclass(frozen=True)
class Boundary:
    """The largest severity found to hold (``survives``; None when even the nominal one
    fails), the smallest found to fail (``fails``; None when the whole range holds) and which
    case it is (:data:`INSIDE`, :data:`WHOLE_RANGE`, :data:`FAILS_NOMINAL`)."""

    survives: float | None
    fails: float | None
    outcome: str


Search = Generator[list[float], dict[float, bool], Boundary]


def _middle(lo: float, hi: float, integer: bool) -> float:
    if integer:
        return float(math.floor((lo + hi) / 2))
    return (lo + hi) / 2


def search(nominal: float, extreme: float, resolution: float, integer: bool = False) -> Search:
    """Bracket [nominal, extreme] (the severity grows from ``nominal`` toward ``extreme``, in
    either direction), then bisect until the bracket is no wider than ``resolution`` (on an
    ``integer`` axis whole steps, at least 1: a resolution of 1 ends on neighbours)."""
    verdict = yield [nominal, extreme]
    if not verdict[nominal]:
        return Boundary(None, nominal, FAILS_NOMINAL)
    if verdict[extreme]:
        return Boundary(extreme, None, WHOLE_RANGE)
    lo, hi = nominal, extreme
    step = max(1.0, resolution) if integer else resolution
    while abs(hi - lo) > step:
        mid = _middle(lo, hi, integer) if lo < hi else -_middle(-lo, -hi, integer)
        if mid in (lo, hi):
            break
        held = (yield [mid])[mid]
        lo, hi = (mid, hi) if held else (lo, mid)
    return Boundary(lo, hi, INSIDE)


def holds_share(verdicts: list[bool]) -> bool:
    """Whether a severity survives over its seeds (:data:`SEED_FRACTION` of them)."""
    return sum(verdicts) >= SEED_FRACTION * len(verdicts)
