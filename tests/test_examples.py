"""The examples under examples/ are the README's, and they run as written."""
import shlex
from pathlib import Path

import pandas as pd
import pytest


ROOT = Path(__file__).resolve().parents[1]
CAMPAIGNS = sorted((ROOT / "examples").glob("campaign_*.sh"))


def _command(script: Path) -> str:
    return next(line for line in script.read_text().splitlines()
                if line.startswith("obs-mujoco "))


def test_campaign_examples_are_the_readme_commands() -> None:
    readme = (ROOT / "README.md").read_text()
    assert {p.stem.split("_")[1] for p in CAMPAIGNS} == {"ch05", "ch06", "ch07"}
    for script in CAMPAIGNS:
        assert _command(script) in readme, script.name


@pytest.mark.slow
@pytest.mark.parametrize("script", CAMPAIGNS, ids=lambda p: p.stem)
def test_campaign_example_runs_and_writes_its_report(script: Path, tmp_path) -> None:
    """As a user runs it: ``bash examples/<script>`` from another folder, with this
    environment's commands on the PATH."""
    import subprocess
    import sys
    args = shlex.split(_command(script))[1:]
    path = f"{Path(sys.executable).parent}:/usr/bin:/bin"
    proc = subprocess.run(["bash", str(script)], cwd=tmp_path, capture_output=True, text=True,
                          env={"PATH": path, "HOME": str(Path.home())})
    assert proc.returncode == 0, proc.stderr[-1000:]
    out = tmp_path / args[args.index("--out") + 1]
    table = pd.read_parquet(out / "results")
    assert (table["status"] == "done").all() and len(table) >= 3
    report = (out / "report.md").read_text()
    assert "## Quantiles" in report and len(list(out.glob("report_*.png"))) >= 1


PYTHON_EXAMPLES = sorted((ROOT / "examples").glob("*.py"))
#: the examples that run a campaign (minutes): in the slow suite
CAMPAIGN_EXAMPLES = ("challenges",)


def test_every_python_example_is_in_the_readme() -> None:
    readme = (ROOT / "README.md").read_text()
    assert PYTHON_EXAMPLES and all(f"examples/{p.name}" in readme for p in PYTHON_EXAMPLES)


@pytest.mark.parametrize(
    "script",
    [pytest.param(p, marks=pytest.mark.slow) if p.stem in CAMPAIGN_EXAMPLES else p
     for p in PYTHON_EXAMPLES],
    ids=lambda p: p.stem,
)
def test_python_example_runs(script: Path, tmp_path, monkeypatch, capsys) -> None:
    import runpy
    monkeypatch.chdir(tmp_path)
    runpy.run_path(str(script), run_name="__main__")
    out = capsys.readouterr().out
    assert "rad" in out or "return" in out
    if script.stem == "challenges":
        assert "computed_torque" in out and (tmp_path / "runs/challenges-ch07/report.md").is_file()
    if script.stem == "own_controller":
        assert (tmp_path / "runs/own_controller/pd/run.rrd").is_file()
        assert (tmp_path / "runs/own_controller/compare.png").is_file()
    if script.stem == "run_and_inspect":     # its horizon shows its point: P1 does not track
        ratio = float(out.split("P1 / P2 RMS ratio:")[1].split()[0])
        p2 = float(out.split("with P2:")[1].split()[0])
        assert ratio > 100 and p2 < 1e-3
    if script.stem == "dm_env_agent":
        assert (tmp_path / "runs/dm_env_episode/run.json").is_file()


def test_the_example_scripts_find_the_cli_without_an_active_environment(tmp_path) -> None:
    """Run as a new user does (`bash examples/...` from another folder, nothing activated): the
    scripts use the checkout's .venv; without one they fail with one line saying what to do."""
    import subprocess
    probe = f'. "{ROOT}/examples/find_cli.sh"; obs-mujoco list'
    proc = subprocess.run(["bash", "-c", probe], capture_output=True, text=True, cwd=tmp_path,
                          env={"PATH": "/usr/bin:/bin"})
    if (ROOT / ".venv" / "bin" / "obs-mujoco").exists():
        assert proc.returncode == 0 and "ch07.mujoco" in proc.stdout, proc.stderr
    else:
        assert proc.returncode == 127 and "activate its environment" in proc.stderr
    copy = tmp_path / "examples"
    copy.mkdir()
    (copy / "find_cli.sh").write_text((ROOT / "examples" / "find_cli.sh").read_text())
    proc = subprocess.run(["bash", "-c", f'. "{copy}/find_cli.sh"; obs-mujoco list'],
                          capture_output=True, text=True, env={"PATH": "/usr/bin:/bin"})
    assert proc.returncode == 127
    assert proc.stderr.strip() == ("error: obs-mujoco not found: activate its environment "
                                   "(source .venv/bin/activate) or run the README's set-up "
                                   "command")
    for script in CAMPAIGNS:
        assert '. "$(dirname "$0")/find_cli.sh"' in script.read_text().splitlines()
