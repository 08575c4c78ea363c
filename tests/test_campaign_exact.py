"""Exact answers of the campaign pieces that need no cluster: points and keys, one point's row
(done, diverged, error), metric units, parts written and read back, damaged parts dropped, the
folder's binding, the union of columns and the table's order."""
from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from obs_mujoco import campaign
from obs_mujoco.campaign import (bind, done_keys, evaluate_point, grid, load_results,
                                 metric_units, point_key, points, run_campaign, specification,
                                 unify)
from obs_mujoco.errors import ScenarioError, SynthesisInfeasible
from obs_mujoco.run import Run
from obs_mujoco.scenario import Scenario

FAST = {"duration": 0.2}


def test_points_grid_and_keys():
    assert grid(a=[1, 2], b=["x"]) == [{"a": 1, "b": "x"}, {"a": 2, "b": "x"}]
    assert grid() == [{}]
    pts = points("demo.pendulum.ode", "pd_gravity", [{"push": 1.0}, {"push": 2.0}], [0, 1],
                 fixed=FAST)
    assert [(p.settings()["push"], p.settings()["seed"]) for p in pts] == [
        (1.0, 0), (1.0, 1), (2.0, 0), (2.0, 1)]
    assert all(p.settings()["duration"] == 0.2 and p.controller == "pd_gravity" for p in pts)
    assert len(points("demo.pendulum.ode", None, [], [3])) == 1
    keys = {point_key(p) for p in pts}
    assert len(keys) == 4 and all(len(k) == 16 for k in keys)
    assert point_key(pts[0]) == point_key(Scenario.make("demo.pendulum.ode", "pd_gravity",
                                                        dict(FAST, push=1.0, seed=0)))


def test_a_point_row_holds_settings_metrics_units_and_versions():
    sc = Scenario.make("demo.pendulum.ode", settings=FAST)
    row = evaluate_point(sc)
    assert row["status"] == "done" and row["message"] == "" and math.isnan(row["diverged_at"])
    assert row["key"] == point_key(sc) and row["scenario"] == "demo.pendulum.ode"
    assert row["setting.duration"] == 0.2 and row["setting.seed"] == 0
    assert any(k.startswith("version.") for k in row) and row["wall_time"] > 0
    metric_cols = [k for k in row if "." in k and k.split(".")[0] not in ("setting", "version")]
    assert metric_cols and all(isinstance(row[k], float) for k in metric_cols)
    units = json.loads(row["units"])
    assert set(units) == set(metric_cols)


def test_a_failing_point_is_an_error_row(monkeypatch):
    def infeasible(sc, raise_on_divergence):
        raise SynthesisInfeasible("design", "infeasible", "CLARABEL")
    monkeypatch.setattr(campaign, "run_scenario", infeasible)
    row = evaluate_point(Scenario.make("demo.pendulum.ode", settings=FAST))
    assert row["status"] == "error"
    assert row["message"] == ("synthesis 'design' infeasible: solver status infeasible "
                              "(CLARABEL)")
    assert 0 <= row["wall_time"] < 60 and row["units"] == "{}"   # a string in every part


def test_a_diverged_point_keeps_its_time_and_reason(monkeypatch):
    t = np.linspace(0, 1, 11)
    run = Run(t, {"u": {"tau": t}}, {"u": {"tau": "N*m"}},
              {"diverged_at": 0.7, "divergence": "state is not finite",
               "metrics": {"input": {"rms": 0.5, "peak": None}}})
    from obs_mujoco.errors import SimulationDiverged

    def fake(sc, raise_on_divergence):
        if raise_on_divergence is not False:
            raise SimulationDiverged(0.7, np.zeros(1), ["x"], "state is not finite", run)
        return run
    monkeypatch.setattr(campaign, "run_scenario", fake)
    sc = Scenario.make("demo.pendulum.ode", "pd_gravity", settings=FAST)
    row = evaluate_point(sc)
    assert row["status"] == "diverged" and row["message"] == "state is not finite"
    assert row["diverged_at"] == 0.7 and row["input.rms"] == 0.5
    assert math.isnan(row["input.peak"]) and row["controller"] == "pd_gravity"
    assert 0 <= row["wall_time"] < 60
    del run.meta["divergence"], run.meta["metrics"]           # no reason given, no metrics
    row = evaluate_point(sc)
    assert row["message"] == "" and any(k.startswith("input.") for k in row)


def test_metric_units_follow_the_signal():
    t = np.zeros(3)
    run = Run(t, {}, {"y": {"q": "rad"}, "u": {"a": "N", "b": "N"}}, {})
    metrics = {"y/q": {"iae": 1, "ise": 1, "itae": 1, "rms": 1, "settling_time": 1, "odd": 1},
               "input": {"energy": 1, "peak": 1, "total_variation": 1}, "y/none": {"rms": 1}}
    assert metric_units(run, metrics) == {
        "y/q.iae": "rad*s", "y/q.ise": "(rad)^2*s", "y/q.itae": "rad*s^2", "y/q.rms": "rad",
        "y/q.settling_time": "s", "y/q.odd": "rad", "input.energy": "(N)^2*s",
        "input.peak": "N", "input.total_variation": "N", "y/none.rms": ""}
    assert metric_units(run, {"y/none": {"iae": 1}, "z/q": {"rms": 1}}) == {"y/none.iae": "",
                                                                           "z/q.rms": ""}
    assert metric_units(Run(t, {}, {}, {}), {"input": {"rms": 1}}) == {"input.rms": "mixed"}
    mixed = Run(t, {}, {"u": {"a": "N", "b": "N*m"}}, {})
    assert metric_units(mixed, {"input": {"max": 1, "final": 1}}) == {"input.max": "mixed",
                                                                      "input.final": "mixed"}


def test_parts_are_read_back_and_damaged_ones_are_dropped(tmp_path):
    results = tmp_path / "results"
    results.mkdir()
    campaign._write_part(results, {"key": "a1", "x": 1.0})
    assert (results / "a1.parquet").is_file() and not list(results.glob(".*"))
    import pyarrow.parquet as pq
    assert pq.read_schema(results / "a1.parquet").names == ["key", "x"]   # no index column
    (results / "b2.parquet").write_bytes(b"torn")
    pd.DataFrame([{"key": "c3"}, {"key": "c4"}]).to_parquet(results / "c3.parquet")
    assert done_keys(tmp_path) == {"a1"}
    assert not (results / "b2.parquet").exists() and not (results / "c3.parquet").exists()
    assert done_keys(tmp_path / "none") == set()


def test_a_part_that_does_not_read_back_is_an_output_error(tmp_path, monkeypatch):
    from obs_mujoco.errors import OutputError
    results = tmp_path / "results"
    results.mkdir()
    import pyarrow as pa
    monkeypatch.setattr(campaign.pq, "read_table",
                        lambda p, columns: pa.table({"key": ["zz"]}))
    with pytest.raises(OutputError, match=r"\.a1\.partial-\d+-[0-9a-f]{8}: the part read back is not "
                       r"the row "
                                          r"written"):
        campaign._write_part(results, {"key": "a1"})
    assert not (results / "a1.parquet").exists()


def test_a_folder_is_bound_to_one_specification(tmp_path):
    todo = points("demo.pendulum.ode", None, [{"push": 1.0}], [0, 1], FAST)
    spec = specification(todo, ["push"])
    assert spec["points"] == sorted(point_key(p) for p in todo) and spec["varied"] == ["push"]
    assert spec["scenarios"] == ["demo.pendulum.ode"] and spec["controllers"] == ["computed_torque"]
    out = tmp_path / "c"
    bind(out, spec)
    bind(out, spec)                                     # the same: accepted
    other = dict(spec, varied=["mass"])
    with pytest.raises(ScenarioError, match=r"holds another campaign \(varied: \['push'\] here, "
                                            r"\['mass'\] asked\); choose another --out$"):
        bind(out, other)
    assert json.loads((out / "campaign.json").read_text()) == json.loads(json.dumps(spec))
    assert (out / "campaign.json").read_text().startswith('{\n  "points": [')
    assert "versions" in spec
    nested = tmp_path / "a" / "b"
    bind(nested, {"k": 1, "where": tmp_path})                 # parents made, a path as text
    assert json.loads((nested / "campaign.json").read_text())["where"] == str(tmp_path)
    with pytest.raises(ScenarioError, match=r"\(extra: None here, 2 asked; k: 1 here, 3 asked\)"):
        bind(nested, {"k": 3, "where": str(tmp_path), "extra": 2})
    (tmp_path / "empty").mkdir()
    bind(tmp_path / "empty", {"k": 1})                        # an existing empty folder


def pq_names(path) -> list[str]:
    import pyarrow.parquet as pq
    return pq.read_schema(path).names


def test_points_with_equal_settings_keep_their_order(tmp_path):
    results = tmp_path / "results"
    results.mkdir()
    for key, m in (("p1", 2.0), ("p2", 1.0)):
        pd.DataFrame([{"key": key, "setting.seed": 0, "m": m}]).to_parquet(
            results / f"{key}.parquet", index=False)
    assert load_results(tmp_path)["key"].tolist() == ["p1", "p2"]   # not sorted by metrics


def test_unify_and_load_results_give_one_sorted_table(tmp_path):
    results = tmp_path / "results"
    results.mkdir()
    rows = [{"key": "a", "status": "done", "setting.push": 1.0, "setting.seed": 1, "m": 1.0},
            {"key": "b", "status": "done", "setting.push": 3.0, "setting.seed": 0, "m": 2.0},
            {"key": "c", "status": "error", "setting.push": 2.0, "setting.seed": 0}]
    for r in rows:
        pd.DataFrame([r]).to_parquet(results / f"{r['key']}.parquet", index=False)
    unify(results)
    for r in rows:
        part = pd.read_parquet(results / f"{r['key']}.parquet")
        assert list(part.columns) == ["key", "status", "setting.push", "setting.seed", "m"]
        assert "__index_level_0__" not in pq_names(results / f"{r['key']}.parquet")
    assert math.isnan(pd.read_parquet(results / "c.parquet")["m"].iloc[0])
    (tmp_path / "campaign.json").write_text(json.dumps({"varied": ["push"]}))
    table = load_results(tmp_path)
    assert table["key"].tolist() == ["a", "c", "b"]              # by push, then seed
    assert list(table.index) == [0, 1, 2] and "index" not in table
    (tmp_path / "campaign.json").write_text("{}")
    assert load_results(tmp_path)["key"].tolist() == ["c", "b", "a"]   # by seed, then push
    (tmp_path / "campaign.json").unlink()
    assert load_results(tmp_path)["key"].tolist() == ["c", "b", "a"]
    assert load_results(tmp_path / "empty").empty


def test_run_campaign_refuses_no_points_and_a_silent_scheduler(tmp_path, monkeypatch):
    with pytest.raises(ScenarioError, match=r"^a campaign needs at least one point"):
        run_campaign([], tmp_path / "x")
    monkeypatch.setattr(campaign, "SCHEDULER_TIMEOUT", 0.5)
    todo = points("demo.pendulum.ode", None, [], [0], FAST)
    with pytest.raises(ScenarioError, match=r"^no Dask scheduler answers at tcp://127.0.0.1:9 "
                                            r"within 0.5 s"):
        run_campaign(todo, tmp_path / "y", scheduler="tcp://127.0.0.1:9")


def test_a_finished_campaign_reruns_nothing(tmp_path, monkeypatch):
    todo = points("demo.pendulum.ode", None, [], [0], FAST)
    out = tmp_path / "done"
    bind(out, specification(todo))
    (out / "results").mkdir()
    row = {"key": point_key(todo[0]), "status": "done", "setting.seed": 0}
    campaign._write_part(out / "results", row)
    monkeypatch.setattr(campaign, "evaluate_point", lambda sc: pytest.fail("recomputed"))
    seen = []
    table = run_campaign(todo, out, on_done=lambda r, n: seen.append(r))
    assert seen == [] and table["key"].tolist() == [row["key"]]


def test_a_small_campaign_on_a_local_cluster(tmp_path):
    """Two points on one local worker: each row written as its part, reported once with the
    number pending, the table sorted by the varied setting; a second call reruns nothing."""
    todo = points("demo.pendulum.ode", "pd_gravity", [{"push": 2.0}, {"push": 1.0}], [0], FAST)
    seen = []
    table = run_campaign(todo, tmp_path / "c", workers=1, varied=["push"],
                         on_done=lambda row, pending: seen.append((row["key"], pending)))
    keys = {point_key(p) for p in todo}
    assert {k for k, _ in seen} == keys and all(n == 2 for _, n in seen)
    assert {p.stem for p in (tmp_path / "c" / "results").glob("*.parquet")} == keys
    assert table["setting.push"].tolist() == [1.0, 2.0] and set(table["status"]) == {"done"}
    assert json.loads((tmp_path / "c" / "campaign.json").read_text())["varied"] == ["push"]
    again = run_campaign(todo, tmp_path / "c", workers=1, varied=["push"],
                         on_done=lambda row, pending: seen.append("rerun"))
    assert "rerun" not in seen and again.equals(table)
