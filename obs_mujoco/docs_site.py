"""The documentation site's generated pages, from the code: each chapter's page (its README,
included, and its ledger from ``docs/results``), the challenge vocabulary, the atlas, the Python
API reference (``obs_mujoco.__all__`` and the interfaces) and the command-line reference (the
typer app). ``docs/hooks.py`` adds them to the mkdocs build; ``obs-mujoco docs`` first writes
fresh results (``reproduce`` and the quick atlas) into ``docs/results``."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

from .chapters import CHAPTERS, readme

#: where ``obs-mujoco docs`` writes the results the pages show, below the docs folder
RESULTS = "results"
#: the interfaces the API reference documents besides ``obs_mujoco.__all__``
INTERFACES = (
    "obs_mujoco.plants.base.Plant",
    "controllers.base.Controller",
    "controllers.base.Observer",
    "obs_mujoco.env.make",
    "obs_mujoco.env.ScenarioEnv",
    "obs_mujoco.challenges",
    "obs_mujoco.atlas.ChapterAtlas",
)
_README_LINK = re.compile(r"\[([^\]]*)\]\([^)]*README\.md#([\w-]+)\)")
_IMAGE = re.compile(r"!\[([^\]]*)\]\(([^)/]+\.png)\)")
#: a docstring's Sphinx role before its code (``:class:`~obs_mujoco.rig.Setup```, rendered)
_ROLE = re.compile(r":(?:mod|class|func|meth|attr|data|exc|obj):(<code>)~?")


def commit(root: Path) -> str:
    """The checkout's commit (``unknown`` outside git)."""
    try:
        out = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
        )
    except (OSError, subprocess.TimeoutExpired):
        return "unknown"
    return out.stdout.strip() or "unknown"


def _provenance(results: Path, root: Path) -> str:
    made = (
        (results / "commit.txt").read_text().strip() if (results / "commit.txt").is_file() else ""
    )
    return (
        f"Results of commit `{made}` (this site: commit `{commit(root)}`); "
        "`obs-mujoco docs` rewrites them."
    )


def chapter_page(chapter: str, docs: Path, root: Path) -> tuple[str, dict[str, bytes]]:
    """A chapter's page (its README, then its ledger when ``docs/results/<chapter>`` holds a
    report) and the figures it shows, by their path below ``chapters/``."""
    text = readme(chapter).read_text()
    report = docs / RESULTS / chapter / "report.md"
    figures: dict[str, bytes] = {}
    if not report.is_file():
        return text + (
            "\n## Ledger\n\nNo ledger results in this build: `obs-mujoco docs` runs "
            f"`obs-mujoco reproduce {chapter}` and shows its table and figures here.\n"
        ), figures
    body = report.read_text().split("\n", 2)[-1]  # the report's title is the page's
    body = _README_LINK.sub(r"[\1](#\2)", body)
    for name in _IMAGE.findall(body):
        path = report.parent / name[1]
        if path.is_file():
            figures[f"{chapter}/{name[1]}"] = path.read_bytes()
    body = _IMAGE.sub(rf"![\1]({chapter}/\2)", body)
    return text + f"\n## Ledger\n\n{_provenance(docs / RESULTS, root)}\n\n{body}\n", figures


def chapters_index() -> str:
    rows = "\n".join(f"- [{ch}]({ch}.md)" for ch in CHAPTERS)
    return (
        "# Chapters\n\nOne page per chapter: the chapter in this project's words (its README), "
        f"its claims ledger and its robustness atlas.\n\n{rows}\n"
    )


def challenges_page() -> str:
    from .challenges import vocabulary_table

    return (
        "# Challenges\n\nEvery scenario takes the same challenges, as settings with a dotted "
        'name (`--set delay.action=2`, `--vary "param.*.mass~uniform(0.8,1.2)"`, '
        '`Scenario.make(name, challenges={"dropout.p": 0.1})`); a value may carry a schedule '
        "(`1.2@step(5)`, `1.2@ramp(2,8)`). `obs-mujoco show SCENARIO` lists those that apply "
        "and the plant's physical parameters.\n\n" + vocabulary_table() + "\n"
    )


def atlas_page(docs: Path, root: Path) -> tuple[str, dict[str, bytes]]:
    """The atlas's page (``docs/results/atlas/atlas.md``) and its figures."""
    source = docs / RESULTS / "atlas" / "atlas.md"
    if not source.is_file():
        return (
            "# Robustness atlas\n\nNo atlas results in this build: `obs-mujoco docs` runs "
            "`obs-mujoco atlas all --quick` and shows its tables and figures here. Each "
            "chapter's page states its criterion and its quick table.\n",
            {},
        )
    text = source.read_text()
    figures = {
        f"atlas/{name}": (source.parent / name).read_bytes()
        for _, name in _IMAGE.findall(text)
        if (source.parent / name).is_file()
    }
    text = _IMAGE.sub(r"![\1](atlas/\2)", text)
    head, _, rest = text.partition("\n")
    return f"{head}\n\n{_provenance(docs / RESULTS, root)}\n{rest}", figures


def api_page() -> str:
    """``::: name`` for every public name of obs_mujoco and the interfaces."""
    import obs_mujoco

    names = [f"obs_mujoco.{n}" for n in obs_mujoco.__all__] + list(INTERFACES)
    blocks = "\n\n".join(f"::: {n}" for n in names)
    return (
        "# Python API\n\nThe public names of `obs_mujoco` (its `__all__`) and the interfaces a "
        "plant, controller or observer implements, from their docstrings.\n\n" + blocks + "\n"
    )


def cli_page() -> str:
    """Every command's ``--help``, from the typer app."""
    import typer
    from typer.testing import CliRunner

    from .cli import app

    runner = CliRunner()

    def help_of(*args: str) -> str:
        res = runner.invoke(app, [*args, "--help"], terminal_width=100, color=False)
        return res.output.strip("\n")

    group = typer.main.get_command(app)
    ctx = group.make_context("obs-mujoco", [], resilient_parsing=True)
    parts = ["# Command line\n", f"```\n{help_of()}\n```\n"]
    for name in group.list_commands(ctx):  # type: ignore[attr-defined]
        parts.append(f"## obs-mujoco {name}\n\n```\n{help_of(name)}\n```\n")
    return "\n".join(parts)


def project_root() -> Path:
    """The checkout holding ``mkdocs.yml`` (the site builds from a checkout, not a wheel)."""
    from .errors import ScenarioError

    root = Path(__file__).resolve().parents[1]
    if not (root / "mkdocs.yml").is_file():
        raise ScenarioError(
            f"the site builds from a checkout of obs-mujoco: no mkdocs.yml in {root}"
        )
    return root


def copy_results(source: Path, target: Path) -> None:
    """A report's or an atlas's markdown and figures (only those) into ``target``, replacing
    the earlier ones there (``target`` is generated content below ``docs/results``)."""
    import shutil

    if target.is_dir():
        shutil.rmtree(target)
    target.mkdir(parents=True)
    for f in source.iterdir():
        if f.is_file() and f.suffix in (".md", ".png"):
            shutil.copy2(f, target / f.name)


def build(root: Path, out: Path) -> None:
    """``mkdocs build --strict`` of the checkout into ``out`` (a failure names mkdocs's
    complaint)."""
    import os
    import sys

    from .errors import OutputError

    env = dict(os.environ, NO_MKDOCS_2_WARNING="1")
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "mkdocs",
            "build",
            "--strict",
            "-q",
            "-f",
            str(root / "mkdocs.yml"),
            "-d",
            str(out),
        ],
        capture_output=True,
        text=True,
        env=env,
    )
    if proc.returncode != 0:
        lines = [ln for ln in (proc.stderr or proc.stdout).splitlines() if ln.strip()]
        raise OutputError(f"mkdocs build failed: {lines[-1] if lines else proc.returncode}")


def without_roles(html: str) -> str:
    """A rendered page with the docstrings' Sphinx roles dropped (the code they mark stays)."""
    return _ROLE.sub(r"\1", html)


def pages(docs: Path, root: Path) -> dict[str, str | bytes]:
    """Every generated page and figure, by its path below the docs folder."""
    out: dict[str, str | bytes] = {"chapters/index.md": chapters_index()}
    for chapter in CHAPTERS:
        text, figures = chapter_page(chapter, docs, root)
        out[f"chapters/{chapter}.md"] = text
        out |= {f"chapters/{k}": v for k, v in figures.items()}
    atlas, figures = atlas_page(docs, root)
    out["atlas.md"] = atlas
    out |= figures
    out["challenges.md"] = challenges_page()
    out["reference/api.md"] = api_page()
    out["reference/cli.md"] = cli_page()
    return out
