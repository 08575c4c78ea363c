"""Which folders the testbed may write or replace: nothing a user owns is ever deleted.

Every command that writes a folder (``run --out``, :func:`~obs_mujoco.outputs.save_run`,
``ScenarioEnv.save``, ``reproduce --out``, ``campaign --out``) asks here first, before it
simulates anything:

* never ``/``, the home folder, the working folder or any folder above it;
* never inside a run folder or a campaign folder (their contents are the testbed's own);
* a run folder is replaced only when it is missing, empty or holds exactly one run (the files a
  run writes, :data:`RUN_FILES`, with ``run.json`` among them);
* a campaign folder is written only when it is missing, empty or already a campaign folder (it
  holds ``campaign.json``); a report folder only when it is missing, empty or holds an earlier
  report of the same chapter.

Anything else is refused with :class:`~obs_mujoco.errors.OutputError` (exit 3) naming what the
folder holds.
"""

from __future__ import annotations

import fcntl
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from .errors import OutputError

#: the files one run folder holds (run.rrd without ``--no-record``; the figure's further pages
#: when it has more panels than one page holds)
RUN_FILES = frozenset(
    {"run.npz", "run.json", "run.rrd", "run.png", "run_more.png", "run_more2.png"}
)
#: the file that makes a folder a campaign folder
CAMPAIGN_SPEC = "campaign.json"
#: the file that makes a folder an atlas folder
ATLAS_SPEC = "atlas.json"
#: what a chapter's report folder holds besides its figures and the campaigns its claims run
REPORT = "report.md"
#: entries shown when a refused folder is named
SHOWN = 4


def is_run_folder(folder: Path) -> bool:
    """A folder holding one run: ``run.json`` and nothing but :data:`RUN_FILES`."""
    names = _names(folder)
    return "run.json" in names and names <= RUN_FILES


def holds_run(folder: Path) -> bool:
    """A folder with a run's ``run.json`` and ``run.npz`` (whatever else it holds)."""
    return (folder / "run.json").is_file() and (folder / "run.npz").is_file()


def is_campaign_folder(folder: Path) -> bool:
    return (folder / CAMPAIGN_SPEC).is_file()


def _holds_campaigns(folder: Path) -> bool:
    """A folder of campaign folders only (chapter 9's ``monte-carlo/`` in its report)."""
    names = _names(folder)
    return folder.is_dir() and bool(names) and all(is_campaign_folder(folder / n) for n in names)


def _names(folder: Path) -> set[str]:
    try:
        return {p.name for p in folder.iterdir()}
    except OSError:
        return set()


def _holds(folder: Path) -> str:
    names = sorted(_names(folder))
    shown = ", ".join(names[:SHOWN]) + (
        f" and {len(names) - SHOWN} more" if len(names) > SHOWN else ""
    )
    return f"it holds {shown}"


def refuse_protected(out: Path, option: str = "--out") -> Path:
    """``out`` made absolute (links resolved); refuses ``/``, the home folder, the working
    folder and its ancestors, and any folder inside a run or campaign folder."""
    target = out.expanduser().resolve()
    cwd, home = Path.cwd().resolve(), Path.home().resolve()
    if target in (Path(target.anchor), home, cwd) or target in cwd.parents:
        raise OutputError(
            f"{option} {out}: refusing to write into {target} (the root, the home "
            f"or the working folder, or a folder above it); choose a new folder"
        )
    for parent in target.parents:
        if holds_run(parent) or is_campaign_folder(parent):
            kind = "run" if holds_run(parent) else "campaign"
            raise OutputError(
                f"{option} {out}: {parent} is a {kind} folder; choose a folder outside it"
            )
    if target.exists() and not target.is_dir():
        raise OutputError(f"{option} {out} is a file, not a folder")
    return target


def check_run_folder(out: Path, option: str = "--out") -> Path:
    """A folder a run may replace: missing, empty or one whole run (else exit 3, naming what it
    holds)."""
    target = refuse_protected(out, option)
    if target.is_dir() and _names(target) and not is_run_folder(target):
        raise OutputError(
            f"{option} {out} is not a run folder ({_holds(target)}); a run "
            f"replaces only an empty folder or an earlier run: choose a new folder"
        )
    return target


def check_campaign_folder(out: Path, option: str = "--out") -> Path:
    """A folder a campaign may write: missing, empty or a campaign folder."""
    target = refuse_protected(out, option)
    if target.is_dir() and _names(target) and not is_campaign_folder(target):
        raise OutputError(
            f"{option} {out} is not a campaign folder (no {CAMPAIGN_SPEC}; "
            f"{_holds(target)}): choose a new folder"
        )
    return target


def check_atlas_folder(out: Path, option: str = "--out") -> Path:
    """A folder an atlas may write: missing, empty or an atlas folder (it only adds files)."""
    target = refuse_protected(out, option)
    if target.is_dir() and _names(target) and not (target / ATLAS_SPEC).is_file():
        raise OutputError(
            f"{option} {out} is not an atlas folder (no {ATLAS_SPEC}; {_holds(target)}): "
            f"choose a new folder"
        )
    return target


def report_title(chapter: str) -> str:
    """The first line of a chapter's report.md (how an earlier report is recognised)."""
    return f"# Chapter {chapter}: claims ledger"


def is_report(path: Path, chapter: str) -> bool:
    """``path`` is a report.md this testbed wrote for ``chapter`` (its first line)."""
    try:
        return path.read_text().partition("\n")[0] == report_title(chapter)
    except (OSError, UnicodeDecodeError):
        return False


def check_report_folder(out: Path, chapter: str, option: str = "--out") -> Path:
    """A folder a chapter's report may write: missing, empty or an earlier report of that
    chapter (its report.md, figures, the campaign folders its claims ran, directly or in a
    folder of campaigns, and its atlas folder)."""
    target = refuse_protected(out, option)
    if not target.is_dir() or not _names(target):
        return target
    strays = [
        p.name
        for p in target.iterdir()
        if p.name != REPORT
        and p.suffix != ".png"
        and not is_campaign_folder(p)
        and not _holds_campaigns(p)
        and not (p / ATLAS_SPEC).is_file()
    ]
    if not is_report(target / REPORT, chapter) or strays:
        raise OutputError(
            f"{option} {out} is not a report folder of {chapter} "
            f"({_holds(target)}): choose a new folder"
        )
    return target


@contextmanager
def locked(out: Path, what: str = "run") -> Iterator[None]:
    """Hold the exclusive lock of ``out`` (``.<name>.lock`` beside it) while the block runs;
    fail at once (exit 3) if another process holds it. The lock file is removed when the block
    ends (while still held, and a lock taken on a file removed meanwhile is taken again), so
    that no empty lock files are left beside the folders."""
    lock = out.parent / f".{out.name}.lock"
    while True:
        try:
            fh = open(lock, "a")  # noqa: SIM115 (held until the writer ends, then closed)
        except OSError as exc:
            raise OutputError(f"cannot create the lock {lock}: {exc.strerror}") from None
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            fh.close()
            raise OutputError(
                f"another {what} is writing {out} now; wait for it or choose another --out"
            ) from None
        try:
            if os.stat(lock).st_ino == os.fstat(fh.fileno()).st_ino:
                break
        except FileNotFoundError:
            pass
        fh.close()  # the file was removed by its last holder: take a new one
    try:
        yield
    finally:
        lock.unlink(missing_ok=True)
        fh.close()
