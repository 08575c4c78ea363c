import json
import os
import signal

import numpy as np
import pandas as pd
import pytest

from obs_mujoco.campaign import done_keys, grid, load_results, point_key, points, run_campaign
from obs_mujoco.campaign_report import outcome_rates, quantile_table, write_report
from obs_mujoco.errors import ScenarioError
from obs_mujoco.variation import Axis, Draw, combinations, parse


def test_vary_specifications_parse() -> None:
    assert parse("mass_scale=0.8:1.2:3") == Axis("mass_scale", (0.8, 1.0, 1.2))
    assert parse("preset=P1,P2") == Axis("preset", ("P1", "P2"))
    assert parse("x~normal(1, 0.1)") == Draw("x", "normal", 1.0, 0.1)
    assert parse("x~uniform(0,2)") == Draw("x", "uniform", 0.0, 2.0)
    for bad, msg in (("x=1:2", "start:stop:num"), ("x=1:2:0", "num must be"),
                     ("x~gauss(0,1)", "normal"), ("x~uniform(2,1)", "a <= b"),
                     ("x~normal(0,-1)", ">= 0"), ("x", "expected"), ("x=a:2:3", "not a number")):
        with pytest.raises(ScenarioError, match=msg):
            parse(bad)


def test_combinations_grid_times_draws_reproducible() -> None:
    specs = [parse("a=1,2"), parse("b~uniform(0,1)"), parse("c~normal(0,1)")]
    pts = combinations(specs, samples=4, seed=7)
    assert len(pts) == 8 and [p["a"] for p in pts] == ["1"] * 4 + ["2"] * 4
    assert pts == combinations(specs, samples=4, seed=7)        # the same command, same points
    assert pts[0]["b"] != combinations(specs, samples=4, seed=8)[0]["b"]
    rng = np.random.default_rng(7)    # joint draws from one generator, variable by variable
    b, c = rng.uniform(0, 1, 4), rng.normal(0, 1, 4)
    assert [p["b"] for p in pts[:4]] == b.tolist() and [p["c"] for p in pts[:4]] == c.tolist()
    assert [p["b"] for p in pts[4:]] == b.tolist()              # the same draws on every axis value
    with pytest.raises(ScenarioError, match="--samples"):
        combinations([parse("b~uniform(0,1)")], samples=0, seed=0)
    with pytest.raises(ScenarioError, match="twice"):
        combinations([parse("a=1"), parse("a=2")], samples=0, seed=0)


def test_points_are_validated_up_front() -> None:
    with pytest.raises(ScenarioError, match="unknown setting 'nope'"):
        points("demo.pendulum.ode", None, grid(nope=[1]), range(1))
    with pytest.raises(ScenarioError, match="mass_scale"):
        points("demo.pendulum.ode", None, grid(mass_scale=[-1.0]), range(1))


def test_campaign_runs_on_dask_resumes_and_reports(tmp_path) -> None:
    todo = points("demo.pendulum.ode", None, grid(mass_scale=[0.8, 1.0]), range(2),
                  {"duration": 0.5})
    assert len({point_key(sc) for sc in todo}) == 4
    table = run_campaign(todo, tmp_path, workers=1, varied=["mass_scale"])
    assert len(table) == 4 and set(table["setting.mass_scale"]) == {0.8, 1.0}
    assert list(table["setting.mass_scale"]) == [0.8, 0.8, 1.0, 1.0]     # sorted by settings
    assert (table["wall_time"] > 0).all() and table["version.mujoco"].notna().all()
    assert json.loads(table["units"].iloc[0])["y/q1.rms"] == "rad"
    exact = table[table["setting.mass_scale"] == 1.0]["y/q1.max"]
    off = table[table["setting.mass_scale"] == 0.8]["y/q1.max"]
    assert off.min() > exact.max()
    assert len(pd.read_parquet(tmp_path / "results")) == 4
    # an interrupted campaign: one result lost; the rerun computes only that one
    lost = sorted((tmp_path / "results").glob("*.parquet"))[0]
    lost.unlink()
    calls = []
    table = run_campaign(todo, tmp_path, workers=1, on_done=lambda row, n: calls.append(n),
                         varied=["mass_scale"])
    assert calls == [1] and len(table) == 4 and len(done_keys(tmp_path)) == 4
    report = write_report(tmp_path).read_text()
    q = quantile_table(table, ["y/q1.max"])
    assert f"{q.loc['y/q1.max', 'q50']:.4g}" in report and "report_mass_scale.png" in report
    assert (tmp_path / "report_mass_scale.png").stat().st_size > 10_000


def test_outcome_rates_count_divergence() -> None:
    table = pd.DataFrame({"setting.bound": [0.01, 0.01, 1e3, 1e3],
                          "status": ["diverged", "diverged", "done", "error"]})
    rates = outcome_rates(table, "bound")
    assert rates.loc[0.01, "diverged"] == 1.0
    assert rates.loc[1e3, "done"] == 0.5 and rates.loc[1e3, "error"] == 0.5


@pytest.mark.slow
def test_external_scheduler_and_workers_survive_a_killed_worker(tmp_path) -> None:
    """A scheduler and two workers as separate processes (what the README's scale-out
    commands start); one worker is killed after the first point: nothing finished is lost and
    the campaign completes on the other."""
    from shared import external_cluster

    with external_cluster(tmp_path) as (address, procs):
        from distributed import Client
        with Client(address, timeout=30) as c:
            c.wait_for_workers(2, timeout=60)
        todo = points("demo.pendulum.mujoco", None, grid(mass_scale=[0.8, 0.9, 1.0, 1.1]),
                      range(2), {"duration": 3.0})
        first: list[str] = []

        def kill_after_first(row: dict, pending: int) -> None:
            first.append(row["key"])
            if len(first) == 1:
                os.killpg(procs[2].pid, signal.SIGKILL)
        table = run_campaign(todo, tmp_path / "camp", scheduler=address,
                             on_done=kill_after_first)
        assert procs[2].wait(timeout=10) != 0          # really killed
        assert len(table) == 8 and (table["status"] == "done").all()
        assert first[0] in set(table["key"]) and len(set(first)) == 8


def test_load_results_of_an_empty_folder_is_empty(tmp_path) -> None:
    assert load_results(tmp_path).empty
