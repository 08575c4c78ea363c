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
    assert row["wall_time"] >= 0 and "units" not in row


def test_a_diverged_point_keeps_its_time_and_reason(monkeypatch):
    t = np.linspace(0, 1, 11)
    run = Run(t, {"u": {"tau": t}}, {"u": {"tau": "N*m"}},
              {"diverged_at": 0.7, "divergence": "state is not finite",
               "metrics": {"input": {"rms": 0.5, "peak": None}}})
    monkeypatch.setattr(campaign, "run_scenario", lambda sc, raise_on_divergence: run)
    row = evaluate_point(Scenario.make("demo.pendulum.ode", settings=FAST))
    assert row["status"] == "diverged" and row["message"] == "state is not finite"
    assert row["diverged_at"] == 0.7 and row["input.rms"] == 0.5
    assert math.isnan(row["input.peak"])


def test_metric_units_follow_the_signal():
    t = np.zeros(3)
    run = Run(t, {}, {"y": {"q": "rad"}, "u": {"a": "N", "b": "N"}}, {})
    metrics = {"y/q": {"iae": 1, "ise": 1, "itae": 1, "rms": 1, "settling_time": 1, "odd": 1},
               "input": {"energy": 1, "peak": 1, "total_variation": 1}, "y/none": {"rms": 1}}
    assert metric_units(run, metrics) == {
        "y/q.iae": "rad*s", "y/q.ise": "(rad)^2*s", "y/q.itae": "rad*s^2", "y/q.rms": "rad",
        "y/q.settling_time": "s", "y/q.odd": "rad", "input.energy": "(N)^2*s",
        "input.peak": "N", "input.total_variation": "N", "y/none.rms": ""}
    mixed = Run(t, {}, {"u": {"a": "N", "b": "N*m"}}, {})
    assert metric_units(mixed, {"input": {"max": 1, "final": 1}}) == {"input.max": "mixed",
                                                                      "input.final": "mixed"}


def test_parts_are_read_back_and_damaged_ones_are_dropped(tmp_path):
    results = tmp_path / "results"
    results.mkdir()
    campaign._write_part(results, {"key": "a1", "x": 1.0})
    assert (results / "a1.parquet").is_file() and not list(results.glob(".*"))
    (results / "b2.parquet").write_bytes(b"torn")
    pd.DataFrame([{"key": "c3"}, {"key": "c4"}]).to_parquet(results / "c3.parquet")
    assert done_keys(tmp_path) == {"a1"}
    assert not (results / "b2.parquet").exists() and not (results / "c3.parquet").exists()
    assert done_keys(tmp_path / "none") == set()


def test_a_part_that_does_not_read_back_is_an_output_error(tmp_path, monkeypatch):
    from obs_mujoco.errors import OutputError
    results = tmp_path / "results"
    results.mkdir()
    monkeypatch.setattr(campaign.pd, "read_parquet", lambda p: pd.DataFrame([{"key": "zz"}]))
    with pytest.raises(OutputError, match=r"\.a1\.partial: the part read back is not the row "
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


def test_unify_and_load_results_give_one_sorted_table(tmp_path):
    results = tmp_path / "results"
    results.mkdir()
    rows = [{"key": "a", "status": "done", "setting.seed": 1, "setting.push": 1.0, "m": 1.0},
            {"key": "b", "status": "done", "setting.seed": 0, "setting.push": 2.0, "m": 2.0},
            {"key": "c", "status": "error", "setting.seed": 0, "setting.push": 3.0}]
    for r in rows:
        pd.DataFrame([r]).to_parquet(results / f"{r['key']}.parquet", index=False)
    unify(results)
    for r in rows:
        part = pd.read_parquet(results / f"{r['key']}.parquet")
        assert list(part.columns) == ["key", "status", "setting.seed", "setting.push", "m"]
    assert math.isnan(pd.read_parquet(results / "c.parquet")["m"].iloc[0])
    (tmp_path / "campaign.json").write_text(json.dumps({"varied": ["push"]}))
    table = load_results(tmp_path)
    assert table["key"].tolist() == ["a", "b", "c"]              # by push, then seed
    (tmp_path / "campaign.json").unlink()
    assert load_results(tmp_path)["key"].tolist() == ["b", "c", "a"]   # by seed, then push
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
