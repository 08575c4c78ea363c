"""Mutation testing of one module with mutmut, run on a scratch copy of the repository so that
the checkout is never touched:

    python tests/mutation.py obs_mujoco/metrics.py          # the module's mapped tests
    python tests/mutation.py obs_mujoco/synthesis/lmi.py    # one file of a mapped package
    python tests/mutation.py --list                          # the modules and their tests
    python tests/mutation.py obs_mujoco/loop.py --only NAME...   # re-run these mutants only

Each module is mutated against the tests that exercise it (the map below, never the bitwise
golden-run test, which flags any change and so cannot tell a bug from an intended one). The
score printed is killed / (killed + survived); timeouts and crashes (a mutant that segfaults
Pinocchio or MuJoCo fails its tests) count as killed, mutants no test reaches as survived. Survivors judged equivalent are listed with the reason in tests/MUTANTS.md.
"""
from __future__ import annotations

import argparse
import fnmatch
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: module (or glob) -> the test files that exercise it
MAP = {
    "obs_mujoco/metrics.py": ["tests/test_metrics.py", "tests/test_metrics_exact.py"],
    "obs_mujoco/signals.py": ["tests/test_signals.py", "tests/test_signals_exact.py",
                              "tests/test_loop.py"],
    "obs_mujoco/loop.py": ["tests/test_loop.py", "tests/test_loop_exact.py", "tests/test_wiring.py",
                           "tests/test_seed.py"],
    "obs_mujoco/claims.py": ["tests/test_claims_rule.py", "tests/test_ch01.py",
                             "tests/test_demo.py"],
    # the per-chapter recordings and the Dask end-to-end runs take minutes per mutant: left to
    # the default suite
    "obs_mujoco/recording.py": ["tests/test_recording_exact.py"] + [
        f"tests/test_recording.py::{t}" for t in (
            "test_rrd_has_the_scene_every_named_series_and_a_blueprint",
            "test_ode_runs_record_time_series_only", "test_kept_samples_is_every_kth_and_the_last",
            "test_long_runs_are_recorded_every_kth_sample",
            "test_identical_series_are_recorded_once_and_named_together")],
    "obs_mujoco/campaign.py": ["tests/test_campaign_exact.py"] + [
        f"tests/test_campaign.py::{t}" for t in (
            "test_vary_specifications_parse", "test_combinations_grid_times_draws_reproducible",
            "test_points_are_validated_up_front", "test_outcome_rates_count_divergence",
            "test_load_results_of_an_empty_folder_is_empty")],
    "obs_mujoco/plants/*": ["tests/test_plants.py", "tests/test_plants_exact.py",
                            "tests/test_mujoco_plant_exact.py", "tests/test_loop.py"],
    "obs_mujoco/nominal/*": ["tests/test_nominal.py", "tests/test_nominal_exact.py"],
    "obs_mujoco/synthesis/*": ["tests/test_synthesis.py", "tests/test_synthesis_paths.py",
                               "tests/test_synthesis_uio.py", "tests/test_synthesis_dmvt.py",
                               "tests/test_synthesis_taylor_game.py", "tests/test_synthesis_ts.py",
                               "tests/test_synthesis_polynomial.py", "tests/test_kronecker.py"],
    "controllers/*": ["tests/test_controllers_joint.py", "tests/test_controllers_observers.py",
                      "tests/test_controllers_laws.py", "tests/test_observer.py"],
}
COPY = ("obs_mujoco", "controllers", "assets", "tests", "examples", "benchmarks", "README.md",
        "pyproject.toml", "constraints.txt")
_RESULT = re.compile(r"^\s*(\S+): (\w[\w ]*)$")


def config(module: str, tests: list[str]) -> str:
    """The [tool.mutmut] table of the scratch copy."""
    q = lambda items: "[" + ", ".join(f'"{x}"' for x in items) + "]"  # noqa: E731
    return (f"\n[tool.mutmut]\nsource_paths = {q(['obs_mujoco', 'controllers'])}\n"
            f"only_mutate = {q([module])}\n"
            f"also_copy = {q(['assets/', 'README.md', 'examples/', 'benchmarks/'])}\n"
            f"pytest_add_cli_args = {q(['-p', 'no:cacheprovider', '-m', 'not slow', '-q'])}\n"
            f"pytest_add_cli_args_test_selection = {q(tests)}\n"
            # a mutant that runs four times longer than the tests did counts as a timeout
            # (killed); mutmut's default of 15 lets a mutated solver loop for minutes
            f"timeout_multiplier = 4.0\n")


def score(results: str) -> tuple[dict[str, int], list[str]]:
    """Counts per status and the surviving mutants of ``mutmut results --all true``."""
    counts: dict[str, int] = {}
    survivors = []
    for line in results.splitlines():
        m = _RESULT.match(line)
        if m:
            counts[m.group(2)] = counts.get(m.group(2), 0) + 1
            if m.group(2) in ("survived", "no tests"):
                survivors.append(m.group(1))
    return counts, survivors


def tests_of(module: str) -> list[str] | None:
    """The mapped tests of ``module``: its own entry, or that of the package glob holding it."""
    if module in MAP:
        return MAP[module]
    return next((tests for key, tests in MAP.items() if fnmatch.fnmatch(module, key)), None)


def run(module: str, children: int, show: bool, keep: Path | None,
        tests: list[str] | None = None, only: list[str] | None = None) -> int:
    tests = tests or tests_of(module)
    if keep is not None and keep.exists():
        print(f"error: {keep} exists; --keep needs a new folder", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory(prefix="obs-mutmut-") as tmp:
        work = keep or Path(tmp)
        for item in COPY:
            src = ROOT / item
            (shutil.copytree if src.is_dir() else shutil.copy2)(src, work / item)
        with open(work / "pyproject.toml", "a") as fh:
            fh.write(config(module, tests))
        mutmut = [sys.executable, "-m", "mutmut"]
        subprocess.run(mutmut + ["run", "--max-children", str(children)] + (only or []),
                       cwd=work, check=False)
        out = subprocess.run(mutmut + ["results", "--all", "true"], cwd=work, text=True,
                             capture_output=True, check=False).stdout
        counts, survivors = score(out)
        diffs = {name: subprocess.run(mutmut + ["show", name], cwd=work, text=True,
                                      capture_output=True, check=False).stdout
                 for name in survivors} if show else {}
    killed = counts.get("killed", 0) + counts.get("timeout", 0) + counts.get("segfault", 0)
    total = killed + counts.get("survived", 0) + counts.get("no tests", 0)
    print(f"{module}: {counts}; score {killed}/{total} = {killed / max(total, 1):.0%}")
    for name in survivors:
        print("  survived:", name)
        if name in diffs:
            print("\n".join("    " + line for line in diffs[name].splitlines()
                            if line.startswith(("+", "-")) and not line.startswith(("+++", "---"))))
    return 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("module", nargs="?", help="a key of the map (e.g. obs_mujoco/metrics.py)")
    ap.add_argument("--list", action="store_true", help="print the modules and their tests")
    ap.add_argument("--max-children", type=int, default=2, help="parallel mutant runs")
    ap.add_argument("--show", action="store_true", help="print the diff of every survivor")
    ap.add_argument("--tests", nargs="+", help="run these test files instead of the map's "
                                               "(e.g. to score the map before new tests)")
    ap.add_argument("--only", nargs="+", metavar="MUTANT",
                    help="run these mutants only (names as printed, e.g. a previous run's "
                         "survivors after new tests; the score counts the mutants run)")
    ap.add_argument("--keep", type=Path, help="run in this new folder and keep it (then "
                                              "'python -m mutmut show NAME' there)")
    a = ap.parse_args()
    if a.list or not a.module:
        for k, v in MAP.items():
            print(f"{k}: {' '.join(v)}")
        return 0
    if tests_of(a.module) is None:
        print(f"error: no test map for {a.module}; valid: {', '.join(MAP)}", file=sys.stderr)
        return 2
    return run(a.module, a.max_children, a.show, a.keep, a.tests, a.only)


if __name__ == "__main__":
    sys.exit(main())
