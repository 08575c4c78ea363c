"""The documentation site builds strictly from the committed pages and the code: a page per
chapter, a reference entry per public name and command, results shown with their commit."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

import obs_mujoco
from obs_mujoco.chapters import CHAPTERS, readme
from obs_mujoco.docs_site import chapter_page

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.xdist_group("docs")  # one worker builds the site


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    out = tmp_path_factory.mktemp("site")
    env = dict(os.environ, NO_MKDOCS_2_WARNING="1")
    proc = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-q", "-f", str(ROOT / "mkdocs.yml"),
         "-d", str(out)],
        capture_output=True, text=True, env=env, cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    return out


def test_every_chapter_has_its_page_from_its_readme(site):
    for chapter in CHAPTERS:
        page = (site / "chapters" / chapter / "index.html").read_text()
        title = readme(chapter).read_text().splitlines()[0].lstrip("# ").strip()
        assert title.split()[0] in page and 'id="atlas"' in page, chapter


def test_every_public_name_and_command_has_its_reference_entry(site):
    api = (site / "reference" / "api" / "index.html").read_text()
    for name in obs_mujoco.__all__:
        assert f'id="obs_mujoco.{name}"' in api, name
    for name in ("obs_mujoco.env.make", "controllers.base.Controller", "obs_mujoco.plants.base.Plant"):
        assert f'id="{name}"' in api, name
    assert ":class:" not in api and ":mod:" not in api  # the docstrings' roles are dropped
    cli = (site / "reference" / "cli" / "index.html").read_text()
    for command in ("run", "show", "reproduce", "campaign", "atlas", "docs", "bench"):
        assert f"obs-mujoco {command}" in cli, command


def test_the_challenge_page_is_the_vocabulary(site):
    page = (site / "challenges" / "index.html").read_text()
    assert "delay.action" in page and "param.&lt;name&gt;" in page


def test_a_chapter_page_shows_its_ledger_figures_and_their_commit(tmp_path):
    results = tmp_path / "results"
    (results / "ch07").mkdir(parents=True)
    (results / "commit.txt").write_text("abc1234\n")
    (results / "ch07" / "report.md").write_text(
        "# ch07 report\n\n| claim | figure |\n|---|---|\n"
        "| see [README#g4](../../obs_mujoco/chapters/ch07_manipulator/README.md#g4) "
        "| ![Thm1](Thm1.png) |\n"
    )
    (results / "ch07" / "Thm1.png").write_bytes(b"\x89PNG")
    text, figures = chapter_page("ch07", tmp_path, ROOT)
    assert "Results of commit `abc1234`" in text
    assert "[README#g4](#g4)" in text and "![Thm1](ch07/Thm1.png)" in text
    assert figures == {"ch07/Thm1.png": b"\x89PNG"}
    bare, none = chapter_page("ch05", tmp_path, ROOT)
    assert "No ledger results in this build" in bare and none == {}
