"""The robustness atlas: the boundary search is right (synthetic thresholds exactly, closed-form
margins of demo.scalar within one resolution step), resumes to the same atlas, and its folder
and report behave."""

import math
import os
import signal

import numpy as np
import pytest

from obs_mujoco.atlas import Options, run_atlas, select
from obs_mujoco.atlas_report import write_atlas
from obs_mujoco.boundary import FAILS_NOMINAL, INSIDE, WHOLE_RANGE, holds_share, search
from obs_mujoco.errors import OutputError
from obs_mujoco.scenario import Scenario
from obs_mujoco.survival import Bound, Survival

pytestmark = pytest.mark.xdist_group("atlas")  # one worker builds the module's atlas


def drive(s, holds):
    """Run a search against a criterion ``holds(value)``; (boundary, values asked)."""
    asked = []
    values = next(s)
    while True:
        asked += values
        try:
            values = s.send({v: holds(v) for v in values})
        except StopIteration as done:
            return done.value, asked


@pytest.mark.parametrize("threshold", [0.37, 1.0, 2.999])
def test_a_monotone_criterion_gives_its_threshold_within_the_resolution(threshold):
    b, _ = drive(search(0.0, 5.0, 0.01), lambda v: v <= threshold)
    assert b.outcome == INSIDE and b.survives <= threshold < b.fails
    assert b.fails - b.survives <= 0.01


def test_an_integer_axis_gives_the_exact_threshold():
    b, asked = drive(search(0, 20, 1, integer=True), lambda v: v <= 7)
    assert (b.survives, b.fails) == (7, 8) and all(float(v).is_integer() for v in asked)
    assert len(asked) <= 2 + math.ceil(math.log2(20))


def test_a_decreasing_axis_and_the_edge_cases():
    b, _ = drive(search(1.0, 0.05, 0.01), lambda v: v >= 0.3)
    assert b.fails < 0.3 <= b.survives and b.survives - b.fails <= 0.01
    assert drive(search(0, 4, 1, True), lambda v: True)[0].outcome == WHOLE_RANGE
    nominal_fails = drive(search(0, 4, 1, True), lambda v: False)[0]
    assert nominal_fails.outcome == FAILS_NOMINAL and nominal_fails.survives is None


def test_a_random_axis_survives_at_ninety_percent_of_its_seeds():
    assert holds_share([True] * 9 + [False]) and not holds_share([True] * 8 + [False] * 2)


def test_survival_bounds_and_divergence():
    s = Survival("tracks", (Bound(("a", "b"), "<=", 1.0), Bound(("c",), ">=", 2.0)))
    assert s.holds({"status": "done", "a": 0.5, "b": 1.0, "c": 2.0})
    assert not s.holds({"status": "done", "a": 0.5, "b": 1.1, "c": 2.0})
    assert not s.holds({"status": "diverged", "a": 0.5, "b": 0.5, "c": 3.0})
    assert not s.holds({"status": "done", "a": 0.5, "c": 3.0})  # a metric missing
    assert s.metric({"status": "diverged"}) == math.inf
    assert s.criterion() == "max of a, b <= 1 and c >= 2"


# ------------------------------------------------------------- closed-form margins, end to end
ANALYTIC = Options(axes=("param.plant.gain", "delay.action", "rate.scale"), grid=2)


@pytest.fixture(scope="module")
def scalar_atlas(tmp_path_factory):
    out = tmp_path_factory.mktemp("atlas")
    return out, run_atlas(select("demo"), out, ANALYTIC, workers=2)


def test_the_search_finds_the_closed_form_margins(scalar_atlas):
    _, result = scalar_atlas
    b = result.boundaries
    gain = b[("demo", "k = 5", "param.plant.gain")]
    assert gain.survives <= 4.0 < gain.fails and gain.fails - gain.survives <= 0.01
    assert (b[("demo", "k = 5", "delay.action")].survives, b[("demo", "k = 5", "delay.action")].fails) == (2, 3)
    assert b[("demo", "k = 2.5", "delay.action")].survives == 5
    assert b[("demo", "k = 5", "rate.scale")].survives == 4
    assert b[("demo", "k = 2.5", "param.plant.gain")].outcome == WHOLE_RANGE


def test_every_evaluation_is_a_parquet_row_with_its_challenge_seed_metrics_and_verdict(
    scalar_atlas,
):
    import pandas as pd

    out, result = scalar_atlas
    table = pd.read_parquet(out / "atlas.parquet")
    assert len(table) == len(result.evaluations)
    delayed = table[(table["axis"] == "delay.action") & (table["design"] == "k = 5")]
    assert np.array_equal(delayed["value"], delayed["run.setting.delay.action"])
    assert set(delayed["run.setting.seed"]) == {0}
    assert (delayed["holds"] == (delayed["run.y/x.max"] <= 1.0)).all()


def test_the_atlas_resumes_to_the_same_result_without_new_runs(scalar_atlas):
    out, result = scalar_atlas
    runs = len(list((out / "results").glob("*.parquet")))
    again = run_atlas(select("demo"), out, ANALYTIC, workers=1)
    assert again.boundaries == result.boundaries
    assert again.table().equals(result.table())
    assert len(list((out / "results").glob("*.parquet"))) == runs


def test_the_report_has_the_table_the_figures_and_the_map(scalar_atlas):
    out, result = scalar_atlas
    text = write_atlas(out, select("demo"), result).read_text()
    assert "| design | axis | survives up to | baseline survives up to | ratio |" in text
    row = "| k = 5 | `delay.action` (from 0) | 2 periods (fails at 3) | 5 periods (fails at 6) | 0.40 |"
    assert row in text
    assert "survives less than the baseline" in text
    for name in ("atlas_demo_delay.action.png", "atlas_demo_map.png"):
        assert (out / name).is_file() and name in text


def test_the_atlas_never_writes_into_a_folder_it_does_not_own(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    with pytest.raises(OutputError, match="not an atlas folder"):
        run_atlas(select("demo"), mine, ANALYTIC, workers=1)
    assert [p.name for p in mine.iterdir()] == ["notes.txt"]


def test_the_cli_atlas_quick_and_its_errors(tmp_path):
    from typer.testing import CliRunner

    from obs_mujoco.cli import app

    res = CliRunner().invoke(app, ["atlas", "ch99"])
    assert res.exit_code == 2 and "no atlas for 'ch99'" in res.output
    res = CliRunner().invoke(app, ["atlas", "demo", "--axes", "delay.nope"])
    assert res.exit_code == 2 and "no axis 'delay.nope'" in res.output
    out = tmp_path / "a"
    res = CliRunner().invoke(
        app,
        ["atlas", "demo", "--quick", "--resolution", "0.25", "--axes", "delay.action",
         "--out", str(out)],
        terminal_width=200,
    )
    assert res.exit_code == 0, res.output
    assert "2 periods (fails at 3)" in res.output and (out / "atlas.md").is_file()


@pytest.mark.slow
def test_a_killed_worker_gives_the_same_atlas(tmp_path, scalar_atlas):
    """A scheduler and two workers as processes; one is killed after the first round: the
    atlas completes on the other and equals the one found without the kill."""
    from shared import external_cluster

    from obs_mujoco.atlas import find_boundaries, points_on

    with external_cluster(tmp_path) as (address, procs):

        def kill_after_first(k: int, n: int) -> None:
            if k == 1:
                os.killpg(procs[2].pid, signal.SIGKILL)

        with points_on(tmp_path / "killed", address, 0) as points:
            points.client.wait_for_workers(2, timeout=60)
            result = find_boundaries(select("demo"), points, ANALYTIC, kill_after_first)
        assert procs[2].wait(timeout=10) != 0
        assert result.boundaries == scalar_atlas[1].boundaries
        assert np.array_equal(result.table()["holds"], scalar_atlas[1].table()["holds"])


# ------------------------------------------------------------------------- chapters' atlases
def test_every_chapter_declares_its_atlas_with_five_axes_and_a_map():
    from obs_mujoco.atlas import atlases
    from obs_mujoco.chapters import CHAPTERS, readme

    found = atlases()
    assert set(found) == set(CHAPTERS)
    for chapter, atlas in found.items():
        keys = [a.key for a in atlas.axes]
        assert len(keys) >= 5 and len(set(keys)) == len(keys), chapter
        assert set(atlas.grid) <= set(keys), chapter
        text = " ".join(readme(chapter).read_text().split())
        assert '<a id="atlas"></a>' in text and atlas.survival.text in text, chapter


@pytest.mark.slow
@pytest.mark.parametrize("chapter", ["ch01", "ch02", "ch03", "ch04", "ch05", "ch06", "ch07",
                                     "ch08", "ch09", "ch10"])
def test_the_book_design_survives_at_nominal(chapter):
    from obs_mujoco.atlas import atlases
    from obs_mujoco.campaign import evaluate_point

    atlas = atlases()[chapter]
    design = atlas.design
    row = evaluate_point(
        Scenario.make(atlas.scenario, design.controller, dict(atlas.settings) | dict(design.settings))
    )
    assert atlas.criterion_of(design).holds(row), (row["status"], atlas.survival.criterion())


@pytest.mark.slow
def test_reproduce_with_atlas_appends_the_chapters_table(tmp_path):
    from typer.testing import CliRunner

    from obs_mujoco.cli import app

    out = tmp_path / "rep"
    res = CliRunner().invoke(
        app, ["reproduce", "demo", "--atlas", "--out", str(out), "--workers", "1"]
    )
    assert res.exit_code == 0, res.output
    report = (out / "demo" / "report.md").read_text()
    assert "## Robustness atlas" in report and "| k = 5 | `delay.action` (from 0) |" in report
    assert (out / "demo" / "atlas" / "atlas.md").is_file()
    again = CliRunner().invoke(
        app, ["reproduce", "demo", "--atlas", "--out", str(out), "--workers", "1"]
    )
    assert again.exit_code == 0, again.output  # its own report folder, atlas included
