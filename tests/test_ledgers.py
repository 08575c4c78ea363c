"""The claims ledger of every chapter: each row states where the book says it, the book's value
and its criterion, and keeps the status and measured value pinned in ``data/ledger_pins.json``
(a change that flips a status or moves a number shows here; after an intended change, rerun
with ``OBS_MUJOCO_REPIN=1`` and review the diff of the pins). The README's chapter table shows
the same status counts."""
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

def pins() -> dict:
    return json.loads(PINS.read_text())


@pytest.mark.parametrize("chapter", [pytest.param(c, marks=[] if c in QUICK else
                                                  [pytest.mark.slow]) for c in chapters()])
def test_every_row_keeps_its_status_and_measured_value(chapter, tmp_path):
    results = evaluate(chapter, tmp_path, run=shared_run)
    assert duplicate_figures(results) == []
    assert all(r.figure is not None and r.figure.is_file() for r in results)
    got = {r.claim.id: [r.status, r.outcome.measured] for r in results}
    if os.environ.get("OBS_MUJOCO_REPIN"):
        table = pins() if PINS.is_file() else {}
        table[chapter] = got
        PINS.write_text(json.dumps(table, indent=1, ensure_ascii=False, sort_keys=True) + "\n")
    assert got == pins()[chapter]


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
