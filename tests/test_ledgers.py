"""The claims ledger of every chapter: each row states where the book says it, the book's value
and its criterion, and keeps the status and measured value pinned in ``data/ledger_pins.json``
(a change that flips a status or moves a number shows here; after an intended change, rerun
with ``OBS_MUJOCO_REPIN=1`` and review the diff of the pins). Numbers match to the last printed
digit, noise-level ones (roundoff, solver accuracy, which differ between machines) as such. The
README's chapter table shows the same status counts."""
import json
import os
import re
from pathlib import Path

import pytest

from obs_mujoco.claims import STATUSES, chapters, claims_of, duplicate_figures, evaluate
from shared import shared_run

PINS = Path(__file__).parent / "data" / "ledger_pins.json"
README = Path(__file__).parents[1] / "README.md"
#: chapters whose whole ledger evaluates in a few seconds (the others are in the slow suite)
QUICK = {"ch01", "ch03", "ch05", "ch06", "ch07", "ch10", "demo"}

#: a measured number at or below this is noise whose digits differ between machines (roundoff,
#: a solver's accuracy): two such numbers match
NOISE_FLOOR = 1e-5
#: a number standing alone (the digits of a name such as x2e or u1 are text)
_NUMBER = re.compile(r"(?<![A-Za-z_\d.])[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def pins() -> dict:
    return json.loads(PINS.read_text())


def _last_digit(text: str) -> float:
    """One unit of the last printed digit of a number: 0.338 -> 0.001, 9.3e-06 -> 1e-07."""
    mantissa, _, exponent = text.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 10.0 ** (int(exponent or 0) - decimals)


def same_measure(got: str, pinned: str) -> bool:
    """The same text around the numbers, and each number within one unit of the pinned one's
    last printed digit (a rounding that tips over) or both at most :data:`NOISE_FLOOR`."""
    if _NUMBER.sub("#", got) != _NUMBER.sub("#", pinned):
        return False
    for a, b in zip(_NUMBER.findall(got), _NUMBER.findall(pinned)):
        x, y = float(a), float(b)
        if not (abs(x - y) <= 1.000001 * _last_digit(b) or max(abs(x), abs(y)) <= NOISE_FLOOR):
            return False
    return True


def test_same_measure_allows_rounding_and_noise_only():
    assert same_measure("t* = 0.339, differ by 6.0e-06", "t* = 0.338, differ by 9.3e-06")
    assert same_measure("residual 2e-14; x2e 3.88 s", "residual 1e-14; x2e 3.88 s")
    assert not same_measure("t* = 0.340", "t* = 0.338")
    assert not same_measure("differ by 2.0e-05", "differ by 9.3e-06")
    assert not same_measure("x2e 3.88 s", "x3e 3.88 s") and not same_measure("a 1", "b 1")
    assert _last_digit("12") == 1 and _last_digit("-1.000") == 1e-3


@pytest.mark.parametrize("chapter", [pytest.param(c, marks=[] if c in QUICK else
                                                  [pytest.mark.slow]) for c in chapters()])
def test_every_row_keeps_its_status_and_measured_value(chapter, tmp_path):
    results = evaluate(chapter, tmp_path, run=shared_run, workers=2)  # ch09's study: 2 workers
    assert duplicate_figures(results) == []
    assert all(r.figure is not None and r.figure.is_file() for r in results)
    got = {r.claim.id: [r.status, r.outcome.measured] for r in results}
    if os.environ.get("OBS_MUJOCO_REPIN"):
        table = pins() if PINS.is_file() else {}
        table[chapter] = got
        PINS.write_text(json.dumps(table, indent=1, ensure_ascii=False, sort_keys=True) + "\n")
    pinned = pins()[chapter]
    assert got.keys() == pinned.keys()
    moved = {k: (got[k], pinned[k]) for k in got
             if got[k][0] != pinned[k][0] or not same_measure(got[k][1], pinned[k][1])}
    assert not moved, moved


@pytest.mark.parametrize("chapter", chapters())
def test_every_row_states_where_the_value_and_the_criterion(chapter):
    for c in claims_of(chapter):
        assert c.where and c.criterion, c.id
        # a book claim quotes the book; a row of the project's own says it is not in the book
        assert c.book_value or c.reconstructed or c.where.startswith("not in the book"), c.id


def test_the_readme_table_counts_each_status_as_the_pins():
    text = README.read_text()
    for chapter, rows in pins().items():
        if chapter == "demo":
            continue
        counts = {s: sum(st == s for st, _ in rows.values()) for s in STATUSES}
        line = next(l for l in text.splitlines() if f"chapters/{chapter}_" in l)
        shown = re.search(r"ledger: ([^|]*?)\)", line)
        assert shown, f"README row of {chapter} has no ledger counts"
        assert shown.group(1) == ", ".join(f"{n} {s}" for s, n in counts.items()), chapter


def test_the_ledger_reads_the_gains_the_chapter_tests_compute():
    from test_ch07 import book, gamma_at
    rows = pins()["ch07"]
    assert f"{gamma_at(book(preset='P3'), 12.0):.3f}" in rows["7.5-P3"][1]
    assert f"{gamma_at(book(preset='P1'), 12.0):.3f}" in rows["7.5-P1"][1]
