"""One run written to its directory: run.npz, run.json (with metrics), run.rrd and a PNG.

A run folder holds one whole run or none. Everything is written into a fresh sibling folder
unique to the process (``.<name>.partial-<pid>-<token>``), the recording is read back and its
sample counts checked, and the folder is then swapped in by renames: a reader sees the old run or
the new run, never a mix. A second writer of the same folder fails at once (an exclusive lock on
``.<name>.lock`` beside it); folders left by a killed writer are removed by the next one.
"""

from __future__ import annotations

import os
import shutil
import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from .errors import OutputError
from .figures import plot_run
from .folders import check_run_folder, locked
from .loop import Progress
from .rig import Setup
from .run import MAX_POINTS, Run, kept_samples
from .runner import run_scenario
from .scenario import Scenario


def check_output(out: Path) -> Path:
    """The folder a run may replace (:func:`~obs_mujoco.folders.check_run_folder`: missing,
    empty or one whole run), made absolute; its parent a writable folder (created if
    missing)."""
    target = check_run_folder(out)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create {target.parent}: {exc.strerror}") from None
    if not os.access(target.parent, os.W_OK | os.X_OK):
        raise OutputError(f"cannot write into {target.parent} (permission denied)")
    return target


@contextmanager
def exclusive(out: Path) -> Iterator[None]:
    """Hold the lock of ``out`` (fail at once if another process holds it) and remove the
    folders a killed writer left beside it."""
    with locked(out, "run"):
        for stale in out.parent.glob(f".{out.name}.partial-*"):
            shutil.rmtree(stale, ignore_errors=True)
        for stale in out.parent.glob(f".{out.name}.old-*"):
            shutil.rmtree(stale, ignore_errors=True)
        yield


def verify_recording(path: Path, run: Run, points: int = MAX_POINTS) -> None:
    """Read the .rrd back: every series must be there with one row per recorded sample."""
    from .recording import rrd_contents, series_entities

    rows = rrd_contents(path)
    expected = len(kept_samples(len(run.t), points))
    bad = {e: rows.get(e, 0) for e in series_entities(run) if rows.get(e, 0) != expected}
    if not rows or bad:
        raise OutputError(
            f"{path}: the recording read back is incomplete "
            f"({len(rows)} entities, rows {dict(list(bad.items())[:3])})"
        )


def swap_in(tmp: Path, out: Path) -> None:
    """Replace ``out`` by ``tmp`` with two renames (the old folder is removed afterwards)."""
    old = out.parent / f".{out.name}.old-{os.getpid()}-{uuid.uuid4().hex[:8]}"
    if out.exists():
        os.rename(out, old)
    os.rename(tmp, out)
    shutil.rmtree(old, ignore_errors=True)


def max_points(run: Run, record_hz: float) -> int:
    """The samples a saved series keeps (run.npz and run.rrd): one every ``1/record_hz`` and
    the last (0: at most :data:`~obs_mujoco.run.MAX_POINTS`; at or above the control rate,
    every sample)."""
    if record_hz <= 0 or len(run.t) < 2:
        return MAX_POINTS
    Ts = float(run.t[1] - run.t[0])
    k = max(1, int(round(1.0 / (record_hz * Ts))))
    return len(run.t) if k == 1 else -(-len(run.t) // k) + 1


def run_to_dir(
    scenario: Scenario,
    out_dir: str | Path,
    record: bool = True,
    progress: Progress | None = None,
    record_hz: float = 0.0,
) -> Run:
    """Simulate and write everything, also (and especially) when the run diverges: the arrays
    up to the divergence are saved and ``run.json`` names its time and state."""
    out = check_output(Path(out_dir))
    setup = scenario.build()
    with exclusive(out):
        run = run_scenario(scenario, setup=setup, raise_on_divergence=False, progress=progress)
        write_run(run, setup, scenario.name, out, record, record_hz)
    return run


def save_run(run: Run, setup: Setup, out_dir: str | Path, record: bool = True) -> Path:
    """Save a finished run of ``setup`` (e.g. with your own controller, or a dm_env episode) as
    a run folder: run.npz, run.json, run.png and, with ``record``, the rerun recording."""
    out = check_output(Path(out_dir))
    with exclusive(out):
        write_run(run, setup, str(run.meta.get("scenario", out.name)), out, record)
    return out


def write_run(
    run: Run, setup: Setup, name: str, out: Path, record: bool = True, record_hz: float = 0.0
) -> None:
    """Write a finished run (and its recording) into ``out`` as one whole folder: everything
    goes to a partial sibling first, is read back, and is swapped in by renames."""
    tmp = out.parent / f".{out.name}.partial-{os.getpid()}-{uuid.uuid4().hex[:8]}"
    try:
        tmp.mkdir()
        points = max_points(run, record_hz)
        run.save(tmp, max_points=points)
        if record:
            from .recording import write_rrd  # rerun only when a recording is written

            v = setup.view
            write_rrd(
                run,
                tmp / "run.rrd",
                setup.rig.plant,
                v.ghost,
                name=name,
                paths=v.paths,
                scene=v.scene,
                max_points=points,
            )
            verify_recording(tmp / "run.rrd", run, points)
        plot_run(run, tmp / "run.png")
        check_run_folder(out)  # still one run (or nothing) now that it is replaced
        swap_in(tmp, out)
    except OSError as exc:
        raise OutputError(f"writing {out}: {exc.strerror or exc}") from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
