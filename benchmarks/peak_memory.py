"""Peak memory: the resident set of a fresh process that runs a 3-orbit ch08.s2 (178,171
samples at 0.1 s) and keeps its Run, in MB. The process is run twice and the second is
reported: the first may compile the numba kernels (LLVM holds a few hundred MB while it does),
which is the compiler's memory, not the run's; both are printed.

The peak is the child's VmHWM (``/proc/self/status``, the high-water mark of its own address
space): ``ru_maxrss`` of a forked and exec'd child also counts the pages it shared with the
parent before the exec, so inside ``obs-mujoco bench`` it reported the bench process's size.
Where ``/proc`` is missing, ``ru_maxrss`` is used."""
import subprocess
import sys

NAME, TARGET, UNIT = "peak_memory_mb", 500.0, "MB resident, 3-orbit ch08.s2 run in a fresh process"
CHILD = ("import re, resource; from pathlib import Path; "
         "from obs_mujoco import Scenario, run_scenario; "
         "run = run_scenario(Scenario('ch08.s2')); "
         "status = Path('/proc/self/status'); "
         "hwm = re.search(r'VmHWM:\\s+(\\d+) kB', status.read_text()) if status.exists() else None; "
         "print(len(run.t), int(hwm.group(1)) if hwm else "
         "resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)")


def _child() -> tuple[int, float]:
    out = subprocess.run([sys.executable, "-c", CHILD], capture_output=True, text=True,
                         check=True).stdout.split()
    return int(out[-2]), int(out[-1]) / 1024


def measure() -> tuple[float, str]:
    _, first = _child()
    samples, mb = _child()
    return mb, (f"{samples} samples; peak resident set {mb:.0f} MB with the numba cache warm "
                f"(first process, which may compile it: {first:.0f} MB); imports included")


if __name__ == "__main__":
    print(NAME, *measure())
