"""The project's layout: chapter packages, an explicit registry, a small loop, controllers that
import nothing from chapters, and documents that cite only what the repository holds."""
import ast
import re
from pathlib import Path

import pytest

from obs_mujoco import registry
from obs_mujoco.chapters import CHAPTERS

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "obs_mujoco"
CODE = [p for d in ("obs_mujoco", "controllers", "tests", "benchmarks", "examples")
        for p in sorted((ROOT / d).rglob("*.py")) if "__pycache__" not in p.parts]
ASSETS = sorted((ROOT / "assets").rglob("*.xml"))
#: citations of documents a user of the package does not have
OUTSIDE = [
    re.compile(r"\bspec(?:'s|s/| G\d| Gaps| §| [Ss]ection| Mapping| \d| check| item| table| \()"),
    re.compile(r"(?<!\w)\(spec[ )]|\bthe spec\b"),
    re.compile(r"\bch\d\d-[a-z-]+\.md"),
    re.compile(r"\bconventions\b", re.I),
    re.compile(r"(?<![\w#])G\d{1,2}\b"),   # a gap cited without its README
]


def functions(path: Path):
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            yield node.name, node.end_lineno - node.lineno + 1


def test_every_chapter_is_a_package_with_its_four_parts():
    for package in CHAPTERS.values():
        folder = PACKAGE / "chapters" / package
        for part in ("model.py", "scenarios.py", "claims.py", "README.md"):
            assert (folder / part).is_file(), f"{package}/{part}"
    assert not (PACKAGE / "models").exists() and not (PACKAGE / "scenarios").exists()
    assert {d.chapter for d in registry().values()} == set(CHAPTERS)


def test_the_registry_is_explicit():
    for path in PACKAGE.rglob("*.py"):
        assert "pkgutil" not in path.read_text(), path


def test_no_function_of_the_loop_is_over_60_lines():
    sizes = dict(functions(PACKAGE / "loop.py"))
    assert max(sizes.values()) <= 60, sizes


def test_controllers_import_nothing_from_chapters():
    for path in (ROOT / "controllers").glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module:
                assert "chapters" not in node.module, f"{path.name} imports {node.module}"


@pytest.mark.parametrize("path", CODE + ASSETS, ids=lambda p: str(p.relative_to(ROOT)))
def test_no_document_outside_the_repository_is_cited(path):
    if path.name == "test_layout.py":
        return
    for lineno, line in enumerate(path.read_text().splitlines(), 1):
        for pattern in OUTSIDE:
            assert not pattern.search(line), f"{path.name}:{lineno}: {line.strip()}"


def test_chapter_readmes_define_the_anchors_the_code_cites():
    cited = re.compile(r"README(?:\.md)?#(g\d+|checks|mujoco)")
    for path in CODE:
        text = path.read_text()
        for anchor in set(cited.findall(text)):
            owners = [p for p in (PACKAGE / "chapters").glob("*/README.md")
                      if f'id="{anchor}"' in p.read_text()]
            assert owners, f"{path.name} cites README#{anchor}, which no chapter README defines"


def test_every_gains_dataclass_is_frozen_and_documents_every_field():
    """Step 3 of "adding a controller" (controllers/__init__.py)."""
    import dataclasses
    import importlib
    import inspect
    import pkgutil

    import controllers
    found = []
    for info in pkgutil.iter_modules(controllers.__path__):
        module = importlib.import_module(f"controllers.{info.name}")
        for name, obj in vars(module).items():
            if name.endswith("Gains") and inspect.isclass(obj) and obj.__module__ == module.__name__:
                found.append(name)
                assert dataclasses.is_dataclass(obj) and obj.__dataclass_params__.frozen, name
                for f in dataclasses.fields(obj):
                    assert f.metadata.get("doc"), f"{name}.{f.name} has no doc"
    assert len(found) >= 10


def test_the_checklists_name_what_the_layout_tests_check():
    from obs_mujoco import chapters
    import controllers
    assert "Adding a chapter" in chapters.__doc__ and "Adding a controller" in controllers.__doc__
    for step in ("CHAPTERS", "README#g<N>", "ledger_pins.json", "describe"):
        assert step in chapters.__doc__, step


def test_every_scenario_declares_its_settings_as_a_frozen_documented_dataclass():
    """Builders take a typed object (``s.mismatch``), never a settings dict."""
    import dataclasses

    from obs_mujoco.scenario import Scenario
    for name, defn in registry().items():
        assert dataclasses.is_dataclass(defn.params) and defn.params.__dataclass_params__.frozen
        for f in dataclasses.fields(defn.params):
            assert f.metadata.get("doc"), f"{name}: setting {f.name} has no doc"
        typed = defn.typed(Scenario(name).settings())
        assert isinstance(typed, defn.params)
    for path in (PACKAGE / "chapters").glob("*/scenarios.py"):
        source = path.read_text()
        assert not re.search(r"\bs\[['\"]", source), f"{path.parent.name} indexes a settings dict"
        assert "Setting(" not in source, f"{path.parent.name} declares Setting tuples"
