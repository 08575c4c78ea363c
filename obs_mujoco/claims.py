"""The claims ledger: what the book says, what the testbed measures, and whether they agree.

A chapter module registers :class:`Claim` objects. ``reproduce`` runs every scenario the claims
need (each once), evaluates each check on the runs, draws the figures and writes ``report.md``.
A claim that fails is reported as ``not reproduced``; nothing is hidden.
"""

from __future__ import annotations

from collections.abc import Callable
from contextvars import ContextVar
from dataclasses import dataclass
from pathlib import Path

from .chapters import CHAPTERS, link_readmes
from .errors import OutputError, ScenarioError
from .folders import check_report_folder, is_report, refuse_protected, report_title
from .run import Run
from .runner import run_scenario
from .scenario import Scenario, registry

REPRODUCED, NOT_REPRODUCED, RECONSTRUCTED = "reproduced", "not reproduced", "reconstructed"
#: a value the project tuned a reconstructed parameter to produce: never counts as reproduced
CALIBRATED = "calibrated"
STATUSES = (REPRODUCED, CALIBRATED, RECONSTRUCTED, NOT_REPRODUCED)
#: what the report says of a row whose book value is None
BOOK_PRINTS_NONE = "the book prints none"
#: the default relative tolerance of a numeric claim against the book's number
TOLERANCE = 0.10


def within(measured: float, book: float, tol: float = TOLERANCE) -> bool:
    """|measured - book| <= tol |book|: a numeric claim's default criterion (the bound itself
    included, up to the rounding of the subtraction)."""
    return abs(measured - book) <= tol * abs(book) * (1 + 1e-12)


@dataclass(frozen=True)
class Outcome:
    """What a check measured (as text, with units) and whether the claim holds."""

    measured: str
    holds: bool


#: a row's check, from its runs to the outcome; and its figure, from its runs to the PNG written
Check = Callable[[dict[str, Run]], Outcome]
Draw = Callable[[dict[str, Run], Path], Path]


@dataclass(frozen=True)
class Claim:
    """One statement of the book (or of this project's reconstruction) checked on runs.

    ``book_value`` is the book's number or statement as printed, ``where`` its place (section,
    figure, table), ``criterion`` the rule the status rests on (a numeric claim: within a stated
    tolerance of the book's number, :data:`TOLERANCE` unless the figure's reading precision says
    otherwise). ``runs`` maps a key to the scenario whose run the check reads;
    ``reconstructed`` marks a claim about a design the project had to rebuild, ``calibrated`` a
    value a reconstructed parameter was tuned to produce (neither is ever called reproduced).
    """

    id: str
    text: str
    book_value: str | None
    runs: tuple[tuple[str, Scenario], ...]
    check: Check
    figure: Draw | None = None
    reconstructed: bool = False
    note: str = ""  # why it does or does not reproduce (printed under the table)
    calibrated: bool = False
    where: str = ""
    criterion: str = ""

    def status(self, outcome: Outcome) -> str:
        if not outcome.holds:
            return NOT_REPRODUCED
        if self.calibrated:
            return CALIBRATED
        return RECONSTRUCTED if self.reconstructed else REPRODUCED


@dataclass(frozen=True)
class ClaimResult:
    claim: Claim
    outcome: Outcome
    status: str
    figure: Path | None


_LEDGER: dict[str, list[Claim]] = {}
#: the folder of the report being evaluated (a claim that runs a campaign writes it there)
_OUTPUT: ContextVar[Path | None] = ContextVar("claims_output", default=None)


#: the processes the evaluation in progress may use (``reproduce --workers``)
_WORKERS: ContextVar[int] = ContextVar("claims_workers", default=1)


def output_dir() -> Path | None:
    """The report folder of the evaluation in progress (None outside :func:`evaluate`)."""
    return _OUTPUT.get()


def evaluation_workers() -> int:
    """The processes the evaluation in progress was given (1 outside :func:`evaluate`): a
    claim that runs a study of its own (a campaign) runs it on as many, never more."""
    return _WORKERS.get()


_PREAMBLE: dict[str, str] = {}


def describe(chapter: str, text: str) -> None:
    """A paragraph printed at the top of the chapter's report (what the ledger rests on)."""
    _PREAMBLE[chapter] = text


def declare(chapter: str, claim: Claim) -> Claim:
    claims = _LEDGER.setdefault(chapter, [])
    if any(c.id == claim.id for c in claims):
        raise ScenarioError(f"claim '{claim.id}' declared twice in chapter {chapter}")
    claims.append(claim)
    return claim


def chapters() -> list[str]:
    registry()  # imports every chapter module, which declares its claims
    return sorted(_LEDGER)


def claims_of(chapter: str) -> list[Claim]:
    if chapter not in chapters():
        raise ScenarioError(f"no claims for chapter '{chapter}'", chapters() + ["all"])
    return list(_LEDGER[chapter])


def _run(sc: Scenario) -> Run:
    return run_scenario(sc, raise_on_divergence=False)


def evaluate(
    chapter: str,
    out_dir: str | Path,
    on_run: Callable[[str, int, int], None] | None = None,
    run: Callable[[Scenario], Run] = _run,
    workers: int = 1,
) -> list[ClaimResult]:
    """Run what the chapter's claims need (each distinct scenario once, by ``run``: a caller
    may pass one that reuses runs it already has) and check them. With ``workers`` > 1 the
    default ``run`` runs the scenarios on that many spawned processes (a script calling this
    needs the ``if __name__ == "__main__":`` guard); a caller's ``run`` is called here, in
    order. ``on_run(scenario, done, total)`` follows each finished run."""
    out = check_report_folder(Path(out_dir), chapter)
    out.mkdir(parents=True, exist_ok=True)
    if not (out / "report.md").is_file():  # marks the folder as this chapter's report
        (out / "report.md").write_text(f"{report_title(chapter)}\n\n(evaluation in progress)\n")
    token, given = _OUTPUT.set(out), _WORKERS.set(workers)
    try:
        return _evaluate(chapter, out, on_run, run, workers if run is _run else 1)
    finally:
        _OUTPUT.reset(token)
        _WORKERS.reset(given)


def _evaluate(
    chapter: str,
    out: Path,
    on_run: Callable[[str, int, int], None] | None,
    run: Callable[[Scenario], Run],
    workers: int,
) -> list[ClaimResult]:
    from .workers import map_completed

    claims = claims_of(chapter)
    needed = list(dict.fromkeys(sc for c in claims for _, sc in c.runs))
    cache: dict[Scenario, Run] = {}
    for i, (sc, result) in enumerate(map_completed(run, needed, workers)):
        if on_run is not None:
            on_run(f"{sc.name} {dict(sc.overrides)}", i + 1, len(needed))
        cache[sc] = result
    results = []
    for c in claims:
        runs = {key: cache[sc] for key, sc in c.runs}
        outcome = c.check(runs)
        fig = c.figure(runs, out / f"{c.id}.png") if c.figure is not None else None
        results.append(ClaimResult(c, outcome, c.status(outcome), fig))
    return results


def duplicate_figures(results: list[ClaimResult]) -> list[list[str]]:
    """Groups of claims whose figures are byte-identical (each claim must show what it
    measures, so a report should have none)."""
    import hashlib

    by_hash: dict[str, list[str]] = {}
    for r in results:
        if r.figure is not None and Path(r.figure).is_file():
            digest = hashlib.sha256(Path(r.figure).read_bytes()).hexdigest()
            by_hash.setdefault(digest, []).append(r.claim.id)
    return [ids for ids in by_hash.values() if len(ids) > 1]


def _cell(text: str | None) -> str:
    return (text or "-").replace("|", "\\|").replace("\n", " ")


def write_report(chapter: str, results: list[ClaimResult], out_dir: str | Path) -> Path:
    out = refuse_protected(Path(out_dir))
    if not is_report(out / "report.md", chapter) and (out / "report.md").exists():
        raise OutputError(f"{out / 'report.md'} is not a report of {chapter}: choose a new folder")
    out.mkdir(parents=True, exist_ok=True)
    counts = {s: sum(r.status == s for r in results) for s in STATUSES}
    lines = [report_title(chapter), ""]
    if chapter in _PREAMBLE:
        lines += [_PREAMBLE[chapter], ""]
    lines += [
        ", ".join(f"{n} {s}" for s, n in counts.items()),
        "",
        "| claim | where | book value (as printed) | criterion | measured | status | figure |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in results:
        c = r.claim
        fig = f"![{c.id}]({r.figure.name})" if r.figure else "-"
        book = _cell(c.book_value or BOOK_PRINTS_NONE)
        lines.append(
            f"| **{c.id}**: {_cell(c.text)} | {_cell(c.where)} | {book} | "
            f"{_cell(c.criterion)} | {_cell(r.outcome.measured)} | {r.status} | {fig} |"
        )
    notes = [f"- **{r.claim.id}**: {r.claim.note}" for r in results if r.claim.note]
    if notes:
        lines += ["", "## Notes", ""] + notes
    path = out / "report.md"
    text = (
        link_readmes("\n".join(lines), chapter, out, markdown=True)
        if chapter in CHAPTERS
        else "\n".join(lines)
    )
    path.write_text(text + "\n")
    return path
