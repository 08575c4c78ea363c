import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def readme_commands() -> list[str]:
    text = (ROOT / "README.md").read_text()
    section = text[text.index("## Set-up"):text.index("## Looking at a run")]
    return re.findall(r"```bash\n(.+?)\n```", section)


def test_readme_gives_exactly_two_setup_commands():
    cmds = readme_commands()
    assert len(cmds) == 2
    assert cmds[0].endswith("obs-mujoco run") and "pytest" in cmds[1]


def test_ci_runs_the_readme_test_command():
    ci = (ROOT / ".ci" / "run").read_text().strip().splitlines()
    assert ci[-1] == readme_commands()[1]


def table_rows(text: str) -> list[list[list[str]]]:
    """Every Markdown table of ``text``: its rows, each split into cells at the unescaped |."""
    tables, current = [], []
    for line in text.splitlines() + [""]:
        if line.startswith("|"):
            current.append(re.split(r"(?<!\\)\|", line.strip())[1:-1])
        elif current:
            tables.append(current)
            current = []
    return tables


def test_every_readme_table_renders():
    """Each row of a table has its header's cell count, and a backslash only escapes a |
    (a splice into the middle of a \\|e\\| leaves a lone backslash and shifts the cells)."""
    for path in [ROOT / "README.md", *sorted((ROOT / "obs_mujoco" / "chapters").glob(
            "*/README.md"))]:
        for table in table_rows(path.read_text()):
            widths = {len(row) for row in table}
            assert len(widths) == 1, (path.name, table[0][:2], widths)
            for row in table:
                for cell in row:
                    assert not re.search(r"\\(?!\|)", cell.replace("\\\\", "")), \
                        (path.name, cell[:80])
