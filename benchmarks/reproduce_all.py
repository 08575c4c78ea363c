"""`obs-mujoco reproduce all`: the wall time of evaluating every chapter's claims ledger (runs,
checks, figures, report) from one process, its runs on 2 worker processes as the command runs
them, in seconds."""
import tempfile
import time
from pathlib import Path

from obs_mujoco.claims import chapters, evaluate, write_report

NAME, TARGET, UNIT = "reproduce_all_s", 45.0, "s, every chapter's ledger, runs on 2 workers"


def measure() -> tuple[float, str]:
    times = {}
    with tempfile.TemporaryDirectory() as tmp:
        for ch in chapters():
            t0 = time.perf_counter()
            write_report(ch, evaluate(ch, Path(tmp) / ch, workers=2), Path(tmp) / ch)
            times[ch] = time.perf_counter() - t0
    slowest = sorted(times.items(), key=lambda kv: -kv[1])[:4]
    return sum(times.values()), "slowest: " + ", ".join(f"{c} {s:.0f} s" for c, s in slowest)


if __name__ == "__main__":
    print(NAME, *measure())
