"""The code's habits, checked like the rest: ``ruff`` (lint and format) and ``mypy`` on
``obs_mujoco/`` and ``controllers/`` with the configuration in ``pyproject.toml``."""
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", *args], cwd=ROOT, capture_output=True, text=True)


@pytest.mark.parametrize("command", [("ruff", "check"), ("ruff", "format", "--check")],
                         ids=["ruff check", "ruff format"])
def test_ruff(command):
    done = _run(*command)
    assert done.returncode == 0, done.stdout + done.stderr


def test_mypy():
    done = _run("mypy")
    assert done.returncode == 0, done.stdout + done.stderr
    assert "Success: no issues found" in done.stdout
