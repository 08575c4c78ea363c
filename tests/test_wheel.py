"""A plain (non-editable) install works: the wheel carries every asset (the MJCF models, the Cp
table, the shipped syntheses) and, installed into a fresh environment, runs one scenario of every
chapter and ``reproduce demo`` from another folder."""
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

from shared import one_per_chapter

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(out),
                    str(ROOT)], check=True, capture_output=True, text=True)
    (found,) = out.glob("obs_mujoco-*.whl")
    return found


def test_the_wheel_carries_every_asset(wheel):
    assets = {f"obs_mujoco/assets/{p.relative_to(ROOT / 'assets').as_posix()}"
              for p in (ROOT / "assets").rglob("*") if p.is_file()}
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
    assert len(assets) > 50 and assets <= names, sorted(assets - names)[:5]
    assert "obs_mujoco/chapters/ch07_manipulator/README.md" in names


@pytest.mark.slow
def test_the_installed_wheel_runs_every_chapter_from_another_folder(wheel, tmp_path):
    """A fresh venv with the wheel alone: its dependencies from this environment's
    site-packages, added after the wheel's own (with their .pth files: Pinocchio's cmeel
    prefix), so the wheel's obs_mujoco is the one imported, never the checkout's."""
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    site = next((venv / "lib").glob("python*/site-packages"))
    deps = sysconfig.get_paths()["purelib"]
    (site / "deps.pth").write_text(f"import site; site.addsitedir({deps!r})\n")
    subprocess.run([str(venv / "bin" / "pip"), "install", "-q", "--no-deps", str(wheel)],
                   check=True, capture_output=True)
    where = tmp_path / "elsewhere"
    where.mkdir()
    py = str(venv / "bin" / "python")
    found = subprocess.run([py, "-c", "import obs_mujoco; print(obs_mujoco.__file__)"],
                           capture_output=True, text=True, cwd=where, check=True).stdout
    assert found.startswith(str(site))
    cli = str(venv / "bin" / "obs-mujoco")
    for name in one_per_chapter():
        proc = subprocess.run([cli, "run", name, "--no-record", "--duration", "0.05",
                               "--out", str(where / name)], capture_output=True, text=True,
                              cwd=where)
        assert proc.returncode in (0, 1), f"{name}: {proc.stderr[-500:]}"
        assert (where / name / "run.json").is_file(), name
    proc = subprocess.run([cli, "reproduce", "demo", "--workers", "1", "--out",
                           str(where / "rep")], capture_output=True, text=True, cwd=where)
    assert proc.returncode == 0, proc.stderr[-500:]
    assert (where / "rep" / "demo" / "report.md").is_file()
