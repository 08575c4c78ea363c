"""run.json names what produced the run: every dependency's version, Python, the platform and
the git commit of the checkout; pyproject bounds every dependency and constraints.txt pins it."""
import re
import tomllib
from pathlib import Path

from obs_mujoco import Run, Scenario, run_to_dir

ROOT = Path(__file__).resolve().parents[1]


def test_run_json_records_versions_python_platform_and_commit(tmp_path) -> None:
    run_to_dir(Scenario.make("demo.pendulum.ode", settings={"duration": 0.1}), tmp_path / "r",
               record=False)
    meta = Run.load(tmp_path / "r").meta
    for pkg in ("mujoco", "pin", "numpy", "numba", "clarabel", "cvxpy", "dm-control", "dm-env",
                "rerun-sdk", "scs"):
        assert meta["versions"][pkg] not in ("", "not installed"), pkg
    prov = meta["provenance"]
    assert prov["python"].startswith("3.") and prov["platform"]
    if (ROOT / ".git").exists():                   # run from a checkout
        assert re.fullmatch(r"[0-9a-f]{40}(\+dirty)?", prov["git_commit"] or "")
    else:
        assert prov["git_commit"] is None


def test_every_dependency_is_bounded_and_pinned() -> None:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    extras = project["optional-dependencies"]
    own = f"{project['name']}["  # an extra of this package itself (test takes docs)
    deps = [d for d in project["dependencies"] + sum(extras.values(), []) if not d.startswith(own)]
    pins = {re.split(r"==", line)[0].lower().replace("_", "-")
            for line in (ROOT / "constraints.txt").read_text().splitlines()
            if line and not line.startswith("#")}
    for dep in deps:
        name = re.split(r"[\s\[<>=!~]", dep, maxsplit=1)[0].lower()
        assert re.search(r"(>=|==|<)", dep), f"{dep} has no version bound"
        assert name in pins, f"{name} is not pinned in constraints.txt"
