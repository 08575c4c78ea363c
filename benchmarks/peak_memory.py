"""Peak memory: the resident set of a fresh process that runs a 3-orbit ch08.s2 (178,171
samples at 0.1 s) and keeps its Run, in MB."""
import subprocess
import sys

NAME, TARGET, UNIT = "peak_memory_mb", 500.0, "MB resident, 3-orbit ch08.s2 run in a fresh process"
CHILD = ("import resource; from obs_mujoco import Scenario, run_scenario; "
         "run = run_scenario(Scenario('ch08.s2')); "
         "print(len(run.t), resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)")


def measure() -> tuple[float, str]:
    out = subprocess.run([sys.executable, "-c", CHILD], capture_output=True, text=True,
                         check=True).stdout.split()
    samples, kb = int(out[-2]), int(out[-1])
    return kb / 1024, f"{samples} samples; ru_maxrss {kb / 1024:.0f} MB (imports included)"


if __name__ == "__main__":
    print(NAME, *measure())
