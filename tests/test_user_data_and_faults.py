"""Nothing a user owns is ever deleted, and campaigns, caches, seeds and bad input hold under
the faults of the second reliability review: one test (or more) per numbered case."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from obs_mujoco import Run, Scenario, run_scenario, run_to_dir, save_run
from obs_mujoco.campaign import (_write_part, done_keys, evaluate_point, load_results, points,
                                 run_campaign, unify)
from obs_mujoco.campaign_report import write_report as campaign_report
from obs_mujoco.errors import OutputError, ScenarioError, SynthesisInfeasible
from obs_mujoco.folders import locked
from obs_mujoco.synthesis import cache

CLI = [sys.executable, "-m", "obs_mujoco.cli"]
QUICK = Scenario.make("demo.pendulum.ode", settings={"duration": 0.2})


def cli(*args, cwd=None, **kw):  # noqa: ANN001, ANN201
    return subprocess.run(CLI + list(args), capture_output=True, text=True, cwd=cwd, **kw)


def tree(folder: Path) -> dict[str, bytes]:
    """Every file below ``folder`` with its bytes (what must survive a refused command)."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


@pytest.fixture
def user_folder(tmp_path: Path) -> Path:
    folder = tmp_path / "mine"
    (folder / "sub").mkdir(parents=True)
    (folder / "important.txt").write_text("do not lose me")
    (folder / "sub" / "thesis.tex").write_text("\\chapter{One}")
    return folder


# ------------------------------------------------------------------ 1: data loss
def test_1_run_out_on_a_user_folder_is_refused_before_simulating_and_keeps_it(user_folder):
    before = tree(user_folder)
    proc = cli("run", "demo.pendulum.ode", "--duration", "0.2", "--out", str(user_folder))
    assert proc.returncode == 3, proc.stderr
    assert f"--out {user_folder} is not a run folder (it holds important.txt, sub)" in proc.stderr
    assert tree(user_folder) == before
    assert sorted(p.name for p in user_folder.parent.iterdir()) == ["mine"]   # no lock, no tmp


def test_1_out_dot_is_refused_and_the_working_folder_kept(tmp_path):
    (tmp_path / "notes.txt").write_text("notes")
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "x.csv").write_text("1,2")
    before = tree(tmp_path)
    proc = cli("run", "demo.pendulum.ode", "--duration", "0.2", "--out", ".", cwd=tmp_path)
    assert proc.returncode == 3 and "refusing to write into" in proc.stderr
    assert "the working folder" in proc.stderr and tree(tmp_path) == before


def test_1_out_root_and_home_are_refused_before_anything_runs(tmp_path, monkeypatch):
    start = time.perf_counter()
    proc = cli("run", "ch07.mujoco", "--out", "/")
    assert proc.returncode == 3 and "refusing to write into /" in proc.stderr
    assert time.perf_counter() - start < 60 and not Path("/..lock").exists()
    (tmp_path / "home").mkdir()
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    with pytest.raises(OutputError, match="refusing to write into"):
        run_to_dir(QUICK, "~")
    (tmp_path / "work").mkdir()
    monkeypatch.chdir(tmp_path / "work")
    with pytest.raises(OutputError, match="refusing to write into"):
        run_to_dir(QUICK, tmp_path)                        # an ancestor of the working folder


def test_1_a_campaign_folder_and_a_nested_run_are_not_run_folders(tmp_path):
    camp = tmp_path / "camp"
    run_campaign(points("demo.pendulum.ode", None, [{}], range(1), {"duration": 0.2}), camp,
                 workers=1)
    before = tree(camp)
    with pytest.raises(OutputError, match=r"is not a run folder \(it holds campaign.json"):
        run_to_dir(QUICK, camp)
    assert tree(camp) == before
    outer = tmp_path / "outer"
    run_to_dir(QUICK, outer, record=False)
    run_to_dir(QUICK, tmp_path / "elsewhere", record=False)
    os.rename(tmp_path / "elsewhere", outer / "nested")        # a run holding a run
    before = tree(outer)
    with pytest.raises(OutputError, match="is not a run folder"):
        run_to_dir(QUICK, outer)
    assert tree(outer) == before
    with pytest.raises(OutputError, match=f"{outer} is a run folder; choose a folder outside"):
        run_to_dir(QUICK, outer / "inner")                      # --out inside a run folder
    with pytest.raises(OutputError, match="is a campaign folder"):
        run_to_dir(QUICK, camp / "results" / "x")


def test_1_an_earlier_run_or_an_empty_folder_is_still_replaced(tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    run_to_dir(QUICK, empty, record=False)
    run_to_dir(QUICK.with_settings(duration=0.3), empty, record=False)
    assert Run.load(empty).t[-1] == pytest.approx(0.3)


def test_1_env_save_of_an_empty_name_keeps_the_working_folder(tmp_path, monkeypatch):
    from obs_mujoco import env
    monkeypatch.chdir(tmp_path)
    (tmp_path / "keep.txt").write_text("mine")
    e = env.make("demo.pendulum.ode", duration=0.05)
    e.reset()
    while not e.step(e.controller_action()).last():
        pass
    before = tree(tmp_path)
    for name in ("", ".", tmp_path):
        with pytest.raises(OutputError, match="refusing to write into"):
            e.save(name)
    with pytest.raises(OutputError, match="refusing to write into"):
        save_run(e.run(), e.setup, "")
    assert tree(tmp_path) == before and sorted(os.listdir(tmp_path)) == ["keep.txt"]


def test_1_reproduce_and_campaign_refuse_a_user_folder(user_folder):
    """reproduce --out DIR writes DIR/<chapter>: a user's folder of that name is refused."""
    (user_folder / "demo").mkdir()
    (user_folder / "demo" / "report.md").write_text("# my own report")
    before = tree(user_folder)
    proc = cli("reproduce", "demo", "--out", str(user_folder), "--workers", "1")
    assert proc.returncode == 3 and "is not a report folder of demo" in proc.stderr
    proc = cli("campaign", "demo.pendulum.ode", "--duration", "0.2", "--out", str(user_folder))
    assert proc.returncode == 3 and "is not a campaign folder (no campaign.json" in proc.stderr
    assert tree(user_folder) == before


# ------------------------------------------------------------------ 2: one schema
def test_2_an_error_part_sorting_first_leaves_the_table_readable(tmp_path):
    """The failed point's part sorts first (key 000...), the done point's last: the table and
    the report read whatever the order, and ``units`` is text in both parts."""
    results = tmp_path / "results"
    results.mkdir()
    bad = evaluate_point(QUICK.with_settings(Ts=0.0015, physics_dt=0.001))
    good = evaluate_point(QUICK)
    assert bad["status"] == "error" and good["status"] == "done"
    _write_part(results, bad | {"key": "0" * 16})
    _write_part(results, good | {"key": "f" * 16})
    (tmp_path / "campaign.json").write_text(json.dumps({"points": ["0" * 16, "f" * 16],
                                                        "varied": ["Ts"]}))
    unify(results)
    whole = pd.read_parquet(results)
    assert len(whole) == 2 and whole["units"].tolist()[0] == "{}"
    assert pq.read_schema(results / f"{'0' * 16}.parquet").equals(
        pq.read_schema(results / f"{'f' * 16}.parquet"))
    assert np.isnan(whole.loc[whole.status == "error", "y/q1.iae"]).all()
    assert len(load_results(tmp_path)) == 2
    report = campaign_report(tmp_path).read_text()
    assert "2 points: 1 done, 0 diverged, 1 failed" in report
    assert "| 0.0015 | 0% (0 of 1) | 0% (0 of 1) | 100% (1 of 1) |" in report   # shares, counts


def test_2_a_rate_that_is_no_whole_substep_ratio_is_a_readable_error_row(tmp_path):
    proc = cli("campaign", "demo.pendulum.ode", "--vary", "Ts=0.01,0.0015,0.02",
               "--duration", "0.2", "--workers", "1", "--out", str(tmp_path / "c"))
    assert proc.returncode == 0, proc.stderr
    table = pd.read_parquet(tmp_path / "c" / "results")
    assert sorted(table["status"]) == ["done", "done", "error"]


# ------------------------------------------------------------------ 3: parts that lie
def test_3_resume_accepts_a_part_only_under_its_own_key_of_this_campaign(tmp_path):
    todo = points("demo.pendulum.ode", None, [{"Ts": 0.01}, {"Ts": 0.02}], range(1),
                  {"duration": 0.2})
    out = tmp_path / "c"
    run_campaign(todo, out, workers=1)
    other = tmp_path / "other"
    run_campaign(points("demo.pendulum.ode", None, [{"Ts": 0.005}], range(1),
                        {"duration": 0.2}), other, workers=1)
    parts = sorted((out / "results").glob("*.parquet"))
    parts[1].write_bytes(parts[0].read_bytes())          # point A under point B's name
    foreign = next((other / "results").glob("*.parquet"))
    (out / "results" / foreign.name).write_bytes(foreign.read_bytes())
    notes: list[str] = []
    table = run_campaign(todo, out, workers=1, on_note=notes.append)
    assert sorted(table["key"]) == sorted(p.stem for p in parts)       # each point once
    assert len(notes) == 2 and all(n.startswith("warning: ") for n in notes)
    assert any("holds point" in n for n in notes)
    assert any("not a point of this campaign" in n for n in notes)
    aside = sorted(p.name for p in (out / "set_aside").iterdir())
    assert aside == sorted([parts[1].name, foreign.name])            # kept, not deleted
    assert (out / "results" / parts[1].name).read_bytes() != parts[0].read_bytes()
    assert "2 points: 2 done" in campaign_report(out).read_text()


# ------------------------------------------------------------------ 4: one campaign a folder
def test_4_a_second_campaign_on_the_same_folder_fails_at_once(tmp_path):
    out = tmp_path / "c"
    with locked(out, "campaign"):
        with pytest.raises(OutputError, match=f"another campaign is writing {out}"):
            run_campaign([QUICK], out, workers=1)
    assert not out.exists()


def _write_many(folder: str, tag: int) -> int:
    """Write the same 150 keys as the other process; return the writes that failed."""
    failed = 0
    for i in range(150):
        try:
            _write_part(Path(folder), {"key": f"{i:016x}", "status": "done", "writer": tag})
        except Exception:  # noqa: BLE001 - counted
            failed += 1
    return failed


def test_4_two_processes_writing_the_same_parts_never_collide(tmp_path):
    import multiprocessing
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(2) as pool:
        failed = pool.starmap(_write_many, [(str(tmp_path), 1), (str(tmp_path), 2)])
    assert failed == [0, 0]
    keys = [pq.read_table(p).column("key")[0].as_py() == p.stem
            for p in tmp_path.glob("*.parquet")]
    assert len(keys) == 150 and all(keys)
    assert not list(tmp_path.glob(".*partial*"))


# ------------------------------------------------------------------ 5: a point limit
def test_5_a_million_point_grid_is_refused_at_once_with_its_count(tmp_path):
    start = time.perf_counter()
    proc = cli("campaign", "demo.pendulum.ode", "--vary", "Ts=0.01:0.02:1000", "--vary",
               "push=0:1:1000", "--out", str(tmp_path / "c"))
    assert proc.returncode == 2 and "1,000,000 points, more than the limit of 20,000" \
        in proc.stderr
    assert time.perf_counter() - start < 60 and not (tmp_path / "c").exists()
    with pytest.raises(ScenarioError, match="30,000 points"):
        points("demo.pendulum.ode", None, [{}] * 10_000, range(3))


# ------------------------------------------------------------------ 6: bad input is exit 2/3
def test_6_a_stray_file_in_results_is_not_read(tmp_path):
    out = tmp_path / "c"
    todo = points("demo.pendulum.ode", None, [{}], range(1), {"duration": 0.2})
    run_campaign(todo, out, workers=1)
    (out / "results" / "notes.txt").write_text("my notes")
    table = run_campaign(todo, out, workers=1)
    assert len(table) == 1 and (out / "results" / "notes.txt").read_text() == "my notes"
    assert campaign_report(out).is_file()


def test_6_a_damaged_campaign_json_is_named_with_exit_3(tmp_path):
    out = tmp_path / "c"
    out.mkdir()
    (out / "campaign.json").write_text('{"points": ["ab')
    proc = cli("campaign", "demo.pendulum.ode", "--duration", "0.2", "--out", str(out))
    assert proc.returncode == 3 and "campaign.json: unreadable campaign specification" \
        in proc.stderr
    assert (out / "campaign.json").read_text() == '{"points": ["ab'


def test_6_seed_in_vary_infinite_draws_and_a_missing_scheduler_are_bad_input(tmp_path,
                                                                            monkeypatch):
    proc = cli("campaign", "demo.pendulum.ode", "--vary", "seed=1,2", "--out", str(tmp_path / "a"))
    assert proc.returncode == 2 and "give --seeds N" in proc.stderr
    proc = cli("campaign", "demo.pendulum.ode", "--vary", "push~uniform(0,inf)", "--samples",
               "2", "--out", str(tmp_path / "b"))
    assert proc.returncode == 2 and "must be finite numbers" in proc.stderr
    import obs_mujoco.campaign as campaign
    monkeypatch.setattr(campaign, "SCHEDULER_TIMEOUT", 1.0)
    with pytest.raises(ScenarioError, match="no Dask scheduler answers"):
        run_campaign([QUICK], tmp_path / "d", scheduler="tcp://127.0.0.1:9")
    assert not (tmp_path / "d").exists() and list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------ 7: disk full, SIGINT
def test_7_a_full_disk_names_the_part(tmp_path, monkeypatch):
    import obs_mujoco.campaign as campaign

    def full(*a, **k):  # noqa: ANN002, ANN003, ANN202
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(campaign.pq, "write_table", full)
    with pytest.raises(OutputError, match=r"writing .*/abc\.parquet: No space left on device"):
        _write_part(tmp_path, {"key": "abc", "status": "done"})
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_7_sigint_keeps_the_points_done_and_says_how_to_resume(tmp_path):
    out = tmp_path / "c"
    proc = subprocess.Popen(CLI + ["campaign", "demo.pendulum.ode", "--vary",
                                   "Ts=0.01,0.02,0.005,0.004", "--seeds", "5", "--duration",
                                   "20", "--workers", "1", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    deadline = time.time() + 120
    while not list((out / "results").glob("*.parquet")) and time.time() < deadline:
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    kept = len(list((out / "results").glob("*.parquet")))
    assert proc.returncode == 130 and 1 <= kept < 20
    assert f"interrupted: {kept} of 20 points kept" in err
    assert "rerun the same command to resume" in err
    assert "WARNING" not in err and "Traceback" not in err


# ------------------------------------------------------------------ 8, 9, 10: caches
@pytest.fixture
def ch09_cache(tmp_path, monkeypatch):
    """An empty user cache, the shipped S1 design copied into a private shipped folder, and
    the solver replaced by the shipped answer (so that a recompute is seen, and quick)."""
    from obs_mujoco.chapters.ch09_mars_rendezvous_fdi import design
    from obs_mujoco.chapters.ch09_mars_rendezvous_fdi.model import Chaser
    (path,) = cache.SHIPPED.glob("ch09_uio_S1_*.json")
    good = json.loads(path.read_text())
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "user"))
    monkeypatch.setattr(cache, "SHIPPED", tmp_path / "shipped")
    solved: list[str] = []

    def solve(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
        solved.append(args[-1])
        return design._uio_from(cache._restore(good["result"]))
    monkeypatch.setattr(design, "hinf_uio", solve)
    user = cache.cache_dir() / path.name
    user.parent.mkdir(parents=True)
    return design, Chaser(), good, user, solved


@pytest.mark.parametrize("damage", ["L1 x 1.5 (hash redone)", "L1 NaN (hash redone)",
                                    "L1 x 1.5 (hash kept)"])
def test_8_a_cached_uio_is_checked_by_hash_finiteness_and_every_gain(ch09_cache, damage):
    design, chaser, good, user, solved = ch09_cache
    bad = json.loads(json.dumps(good))
    L1 = np.array(bad["result"]["L1"]["array"])
    L1 = L1 * 1.5 if "1.5" in damage else np.where(np.arange(L1.size).reshape(L1.shape) == 0,
                                                   np.nan, L1)
    bad["result"]["L1"]["array"] = L1.tolist()
    if "redone" in damage:
        bad["sha256"] = cache.content_hash(bad["result"])
    user.write_text(json.dumps(bad, allow_nan=True))
    uio = design.design_uio(chaser, "S1")
    assert solved == ["ch09 Theorem 1 UIO S1"]                  # recomputed
    np.testing.assert_array_equal(uio.L1, np.array(good["result"]["L1"]["array"]))
    assert json.loads(user.read_text()) == good                  # and the entry replaced
    design.design_uio(chaser, "S1")
    assert len(solved) == 1


@pytest.mark.parametrize("text", ["{}", "[1, 2]", '{"feasible": false, "status": "poisoned"}',
                                  "{truncated"])
def test_9_a_cache_file_of_any_wrong_shape_is_recomputed_and_replaced(tmp_path, monkeypatch,
                                                                      text):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setattr(cache, "SHIPPED", tmp_path / "none")
    inputs = {"A": np.eye(2)}
    k = cache.key("design", inputs)
    path = cache.cache_dir() / f"{k}.json"
    path.parent.mkdir(parents=True)
    path.write_text(text)
    computed = []

    def compute():  # noqa: ANN202
        computed.append(1)
        return {"K": np.ones((1, 2))}
    got = cache.cached("design", inputs, compute, lambda r: r["K"].shape == (1, 2))
    assert computed == [1] and got["K"].shape == (1, 2)
    assert json.loads(path.read_text())["result"]["K"]["array"] == [[1.0, 1.0]]
    # a well-hashed document of the wrong shape: verify raises, which is damage too
    path.write_text(json.dumps(cache.document(k, {"feasible": False, "status": "poisoned"})))
    cache.cached("design", inputs, compute, lambda r: r["K"].shape == (1, 2))
    assert computed == [1, 1]


def test_10_every_shipped_synthesis_is_found_under_the_key_the_code_computes(tmp_path,
                                                                             monkeypatch):
    """A fresh user cache: the ch02 and ch09 designs come from the shipped files alone (any
    solve fails the test), and every shipped file is one the code asks for."""
    from obs_mujoco.chapters.ch02_wind_turbine import design as ch02
    from obs_mujoco.chapters.ch09_mars_rendezvous_fdi import design as ch09
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    asked: list[str] = []
    real = cache.key
    monkeypatch.setattr(cache, "key", lambda name, inputs: asked.append(real(name, inputs))
                        or asked[-1])
    for module, names in ((ch02, ("pdc_design", "observer_design")), (ch09, ("hinf_uio",))):
        for name in names:
            monkeypatch.setattr(module, name, lambda *a, **k: pytest.fail("solved"))
    for f in (ch02.control, ch02.eps_max, ch02.observer, ch09.bank):
        f.cache_clear()
    for design in ("slow", "nominal", "fast"):
        for loop in ("ts_v", "ts_i"):
            ch02.control(loop, design)
        ch02.observer(design)
    ch09.bank()
    shipped = {p.stem for p in cache.SHIPPED.glob("*.json")}
    assert shipped <= set(asked), sorted(shipped - set(asked))
    assert not list(tmp_path.rglob("*.json"))          # nothing stored: all came shipped
    for f in (ch02.control, ch02.eps_max, ch02.observer, ch09.bank):
        f.cache_clear()


# ------------------------------------------------------------------ 11: seeds by name
def test_11_the_monte_carlo_truth_does_not_depend_on_the_sensor_noise():
    runs = [run_scenario(Scenario.make("ch09.fault", settings={"level": 1, "seed": 3,
                                                                 "noise": noise,
                                                                 "duration": 0.2}))
            for noise in (True, False)]
    drawn = [r.meta["drawn"]["plant"] for r in runs]
    assert drawn[0] == drawn[1] and len(drawn[0]) == 18          # 17 parameters and x0
    assert drawn[0]["J"][0][0] != 3200.0                          # a drawn truth
    np.testing.assert_array_equal(runs[0]["state/w_x"][0], runs[1]["state/w_x"][0])


def test_11_the_filters_initial_draws_do_not_depend_on_the_noise():
    runs = [run_scenario(Scenario.make("ch03.t5", settings={"noise": noise, "samples": 3}))
            for noise in (True, False)]
    offsets = [r.meta["drawn"]["controller"] for r in runs]
    assert offsets[0] == offsets[1] and len(offsets[0]) == 5
    assert all(np.abs(v["initial_offset"]).max() > 0 for v in offsets[0].values())


# ------------------------------------------------------------------ 12: exit 2, up front
def test_12_out_of_range_settings_are_refused_naming_them():
    proc = cli("run", "ch01.s2d", "--set", "a=1e300", "--no-record")
    assert proc.returncode == 2 and "setting 'a' must be <= 1000" in proc.stderr
    assert proc.stdout == ""
    proc = cli("run", "ch03.t5", "--set", "init_std=1e300", "--no-record")
    assert proc.returncode == 2 and "setting 'init_std' must be <= 10" in proc.stderr
    start = time.perf_counter()
    proc = cli("run", "ch07.mujoco", "--record-hz", "nan")
    assert proc.returncode == 2 and "--record-hz must be a finite number >= 0" in proc.stderr
    assert time.perf_counter() - start < 60


def test_12_a_solver_that_raises_is_an_infeasible_synthesis_and_prints_nothing(capfd):
    import cvxpy as cp
    from obs_mujoco.synthesis.lmi import solve
    x = cp.Variable()
    problem = cp.Problem(cp.Minimize(x), [1e300 * x >= 1e-300, x <= 1e300])
    with pytest.raises(SynthesisInfeasible, match="solver status"):
        solve(problem, "huge", ("SCS",))
    out, err = capfd.readouterr()
    assert out == "" and err == ""


# ------------------------------------------------------------------ 13: dm_env actions
def test_13_dm_env_refuses_text_complex_and_non_finite_actions():
    from obs_mujoco import env
    e = env.make("ch04.s1")
    e.reset()
    for action, what in ((["a", "b"], "not numbers"), (np.array([1 + 1j, 0]), "complex"),
                         (np.array([np.nan, 0.1]), "not finite for u1")):
        with pytest.raises(ScenarioError, match=what):
            e.step(action)
    assert e.step(np.array([0.1, 0.1])).mid()


def test_13_a_huge_feed_ends_the_episode_as_a_divergence():
    from obs_mujoco import env
    from obs_mujoco.plants.ode import MAX_STIFF_EVALUATIONS
    e = env.make("ch04.s1")
    e.reset()
    step = e.step(np.array([1e300, 1e300]))
    assert step.last() and step.discount == 0.0
    assert f"more than {MAX_STIFF_EVALUATIONS} right-hand sides" in e.run().meta["divergence"]


# ------------------------------------------------------------------ 14: portable run.json
def _strict(text: str) -> dict:
    def refuse(token: str) -> None:
        raise ValueError(f"non-standard JSON token {token}")
    return json.loads(text, parse_constant=refuse)


def test_14_run_json_is_strict_json_and_names_no_user_folder(tmp_path):
    out = tmp_path / "r"
    run_to_dir(Scenario.make("ch07.mujoco", settings={"duration": 0.2}), out, record=False)
    text = (out / "run.json").read_text()
    header = _strict(text)
    assert str(Path.home()) not in text and str(tmp_path) not in text
    assert all(not Path(p).is_absolute() and len(d) == 64 for p, d in header["models"].items())
    assert list(header["models"]) == ["assets/mjcf/ch07_planar3r.xml"]
    nulls = [k for k, v in header["metrics"]["y/q1"].items() if v is None]
    assert nulls and all(f"y/q1.{k}" in header["metric_notes"] for k in nulls)
    assert np.isnan(Run.load(out).metrics["y/q1"][nulls[0]])


def test_14_the_campaign_report_names_no_absolute_path(tmp_path):
    out = tmp_path / "c"
    run_campaign(points("demo.pendulum.ode", None, [{}], range(1), {"duration": 0.2}), out,
                 workers=1)
    assert str(tmp_path) not in campaign_report(out).read_text()


def test_no_lock_file_is_left_beside_a_run_after_success_or_refusal(tmp_path, user_folder):
    run_to_dir(QUICK, tmp_path / "r", record=False)
    with pytest.raises(OutputError):
        run_to_dir(QUICK, user_folder)
    assert not [p.name for p in tmp_path.iterdir() if p.name.endswith(".lock")]


def test_solver_warnings_never_reach_the_console(capfd):
    """A solve whose answer cvxpy calls inaccurate warns from inside the solver: the warning is
    kept from the console (the certificate's check is what counts)."""
    import warnings

    import cvxpy as cp
    from obs_mujoco.synthesis import lmi
    x = cp.Variable()
    problem = cp.Problem(cp.Minimize(x), [x >= 1])
    real = problem.solve

    def inaccurate(*a, **k):  # noqa: ANN002, ANN003, ANN202
        warnings.warn("Solution may be inaccurate. Try another solver", UserWarning)
        print("solver chatter")
        return real(*a, **k)
    problem.solve = inaccurate
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        assert lmi.solve(problem, "inaccurate", ("CLARABEL",)) == ("CLARABEL", "optimal")
    assert seen == []
    assert capfd.readouterr() == ("", "")


def test_1_an_earlier_report_with_its_campaigns_is_rewritten_and_a_user_file_beside_it_is_not(
        tmp_path):
    """A report folder as chapter 9's reproduce leaves it (report.md, figures, monte-carlo/
    holding two campaign folders) may be written again; one file of the user's in it makes it
    not a report folder."""
    from obs_mujoco.folders import check_report_folder, report_title
    out = tmp_path / "ch09"
    for name in ("calibration", "faults"):
        (out / "monte-carlo" / name).mkdir(parents=True)
        (out / "monte-carlo" / name / "campaign.json").write_text("{}")
    (out / "report.md").write_text(report_title("ch09") + "\n")
    (out / "mc-closed.png").write_bytes(b"png")
    assert check_report_folder(out, "ch09") == out.resolve()
    with pytest.raises(OutputError, match="is not a report folder of ch07"):
        check_report_folder(out, "ch07")
    (out / "monte-carlo" / "notes.txt").write_text("mine")
    with pytest.raises(OutputError, match="is not a report folder of ch09"):
        check_report_folder(out, "ch09")


def test_1_compare_checks_every_run_folder_before_running_any(tmp_path):
    """The second controller's folder is a user's: nothing runs, the first folder is not made."""
    out = tmp_path / "cmp"
    (out / "pd_gravity").mkdir(parents=True)
    (out / "pd_gravity" / "mine.txt").write_text("mine")
    proc = cli("compare", "demo.pendulum.ode", "--controllers", "computed_torque,pd_gravity",
               "--duration", "0.2", "--no-record", "--out", str(out))
    assert proc.returncode == 3 and "pd_gravity is not a run folder" in proc.stderr
    assert sorted(p.name for p in out.iterdir()) == ["pd_gravity"]
