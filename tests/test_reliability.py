"""Outputs never lie: one test per finding of the reliability review (atomic run folders,
divergence reports, verified models, clear errors for bad input, campaigns)."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from obs_mujoco import Run, Scenario, run_scenario
from obs_mujoco.campaign import grid, points, run_campaign
from obs_mujoco.errors import ModelError, OutputError, ScenarioError
from obs_mujoco.folders import RUN_FILES
from obs_mujoco.nominal import NominalModel
from obs_mujoco.nominal.cross_check import consistency
from obs_mujoco.outputs import run_to_dir
from obs_mujoco.plants import load_model
from obs_mujoco.plants.mujoco_plant import sha256

CLI = [sys.executable, "-m", "obs_mujoco.cli"]
QUICK = Scenario.make("demo.pendulum.ode", settings={"duration": 0.2})


def cli(*args, cwd=None, **kw):  # noqa: ANN001, ANN201
    return subprocess.run(CLI + list(args), capture_output=True, text=True, cwd=cwd, **kw)


def siblings(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.parent.iterdir() if p.name.startswith(f".{folder.name}."))


# ------------------------------------------------------------------ 1, 2: whole run folders
def test_1_a_second_writer_of_the_same_folder_fails_at_once(tmp_path):
    """The first writer is another process; this process is the second one."""
    out = tmp_path / "run"
    first = subprocess.Popen(CLI + ["run", "ch06.s3", "--duration", "3", "--out", str(out)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while not (tmp_path / ".run.lock").exists() and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(0.3)   # it holds the lock while it simulates (about 2 s)
    with pytest.raises(OutputError, match=f"another run is writing {out}"):
        run_to_dir(QUICK, out)
    assert first.wait(timeout=300) == 0
    run = Run.load(out)
    assert run.meta["scenario"] == "ch06.s3" and run.t[-1] == pytest.approx(3.0)
    names = {p.name for p in out.iterdir()}
    assert {"run.npz", "run.json", "run.rrd", "run.png"} <= names <= RUN_FILES
    assert [s for s in siblings(out) if "partial" in s or "old" in s] == []


def test_2_no_record_into_an_older_run_leaves_no_file_of_it(tmp_path):
    out = tmp_path / "run"
    run_to_dir(QUICK, out)
    assert (out / "run.rrd").exists()
    run_to_dir(QUICK.with_settings(duration=0.3), out, record=False)
    assert {p.name for p in out.iterdir()} == {"run.npz", "run.json", "run.png"}
    assert Run.load(out).t[-1] == pytest.approx(0.3)


def test_2_an_interrupt_during_the_recording_keeps_the_old_run(tmp_path, monkeypatch):
    out = tmp_path / "run"
    run_to_dir(QUICK, out)
    before = (out / "run.npz").read_bytes()
    import obs_mujoco.recording as recording

    def interrupted(*a, **k):  # noqa: ANN002, ANN003, ANN202
        raise KeyboardInterrupt
    monkeypatch.setattr(recording, "write_rrd", interrupted)
    with pytest.raises(KeyboardInterrupt):
        run_to_dir(QUICK.with_settings(duration=0.4), out)
    assert (out / "run.npz").read_bytes() == before and (out / "run.rrd").exists()
    assert [s for s in siblings(out) if "partial" in s] == []


def test_2_a_killed_writer_leaves_the_old_run_and_the_next_run_cleans_up(tmp_path):
    out = tmp_path / "run"
    run_to_dir(QUICK, out)
    before = (out / "run.npz").read_bytes()
    code = ("import os, signal, obs_mujoco.outputs as o, obs_mujoco.recording as rec;"
            "from obs_mujoco import Scenario;"
            "rec.write_rrd = lambda *a, **k: os.kill(os.getpid(), signal.SIGKILL);"
            f"o.run_to_dir(Scenario.make('demo.pendulum.ode', settings={{'duration': 0.4}}), "
            f"{str(out)!r})")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True)
    assert proc.returncode == -signal.SIGKILL
    assert (out / "run.npz").read_bytes() == before
    assert any("partial" in s for s in siblings(out))     # the killed writer's folder
    run_to_dir(QUICK.with_settings(duration=0.3), out)
    assert Run.load(out).t[-1] == pytest.approx(0.3)
    assert [s for s in siblings(out) if "partial" in s or "old" in s] == []


def test_2_a_full_disk_fails_with_the_path_and_keeps_the_old_run(tmp_path, monkeypatch):
    out = tmp_path / "run"
    run_to_dir(QUICK, out)
    before = (out / "run.npz").read_bytes()

    def full(self, folder, max_points=None):  # noqa: ANN001, ANN202
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(Run, "save", full)
    with pytest.raises(OutputError, match=f"writing {out}: No space left on device"):
        run_to_dir(QUICK.with_settings(duration=0.4), out)
    assert (out / "run.npz").read_bytes() == before


# ------------------------------------------------------------------ 3: divergence reports
def test_3_divergence_is_reported_where_it_happened_not_after_a_reset(tmp_path):
    sc = Scenario.make("demo.pendulum.mujoco", settings={"push": 1e12, "duration": 1.5})
    run = run_scenario(sc, raise_on_divergence=False)
    assert 1.0 <= run.diverged_at <= 1.01 + 1e-9         # the push starts at 1 s
    assert run.t[-1] < run.diverged_at and run.t[-1] >= 0.99
    assert "BADQACC" in run.meta["divergence"] and "Time = 1.00" in run.meta["divergence"]
    proc = cli("run", "demo.pendulum.mujoco", "--set", "push=1e12", "--duration", "1.5",
               "--out", str(tmp_path / "d"), cwd=tmp_path)
    assert proc.returncode == 1
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
    assert json.loads((tmp_path / "d" / "run.json").read_text())["diverged_at"] <= 1.01 + 1e-9


# ------------------------------------------------------------------ 4: verified model files
def test_4_an_edited_cached_model_is_regenerated_and_run_json_names_it(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    sc = Scenario.make("ch06.s3", settings={"payload": 0.2, "duration": 0.05})
    first = run_scenario(sc)
    (name, digest), = first.meta["models"].items()
    assert name.startswith("cache/tlfm_lumped_N")              # no user's folder in run.json
    path = tmp_path / "cache" / "obs_mujoco" / "mjcf" / name.removeprefix("cache/")
    assert sha256(path.read_bytes()) == digest
    text = Path(path).read_text()
    Path(path).write_text(text.replace('mass="0.2"', 'mass="2.0"'))
    second = run_scenario(sc)
    assert second.meta["models"] == first.meta["models"]
    assert np.array_equal(second["u/tau1"], first["u/tau1"])
    assert Path(path).read_text() == text


# ------------------------------------------------------------------ 5: physical validation
BODY = """<mujoco><option timestep="{dt}"/><worldbody><body name="link">
<joint name="q" type="hinge"/><inertial pos="0 0 0" mass="{mass}" diaginertia="{inertia}"/>
</body></worldbody></mujoco>"""


@pytest.mark.parametrize("dt, mass, inertia, message", [
    ("0.001", "-12", "1 1 1", "<inertial> mass=-12 must be > 0"),
    ("0", "1", "1 1 1", "<option> timestep=0 must be >= 1e-07 s"),
    ("0.001", "1", "nan 1 1", "diaginertia='nan 1 1' is not finite"),
    ("0.001", "1", "1 1 3", "triangle inequality"),
])
def test_5_unphysical_models_are_refused_naming_file_and_element(tmp_path, dt, mass, inertia,
                                                                  message):
    f = tmp_path / "bad.xml"
    f.write_text(BODY.format(dt=dt, mass=mass, inertia=inertia))
    with pytest.raises(ModelError, match=rf"MJCF file {f}: .*{message}".replace("(", r"\(")):
        load_model(f)
    with pytest.raises(ModelError, match=str(f)):
        NominalModel.from_mjcf(f)


FREE_AND_BALL = """<mujoco><option gravity="0 0 -9.81"/><worldbody>
<body name="base" pos="0.1 0.2 1"><freejoint name="root"/>
  <inertial pos="0.01 0 0" mass="2" diaginertia="0.1 0.2 0.25"/>
  <body name="arm" pos="0.3 0 0"><joint name="shoulder" type="ball"/>
    <inertial pos="0.1 0.02 0" mass="1" diaginertia="0.01 0.02 0.025"/>
    <body name="hand" pos="0.2 0 0"><joint name="wrist" type="hinge" axis="0 1 0"/>
      <inertial pos="0.05 0 0" mass="0.5" diaginertia="0.001 0.002 0.0025"/></body>
  </body></body></worldbody></mujoco>"""


def test_5_pinocchio_is_checked_against_mujoco_for_free_and_ball_joints(tmp_path):
    f = tmp_path / "free_ball.xml"
    f.write_text(FREE_AND_BALL)
    nominal = NominalModel.from_mjcf(f)                # runs the check
    worst = consistency(load_model(f), nominal, states=10)
    assert worst < 1e-10 and nominal.nv == 10
    wrong = NominalModel.from_mjcf(f)
    arm = wrong.model.inertias[2]
    arm.mass = 1.1                                            # a 10 % heavier arm
    wrong.model.inertias[2] = arm
    with pytest.raises(ModelError, match="moving mass"):
        consistency(load_model(f), wrong)


# ------------------------------------------------------------------ 6: bad input, I/O errors
def test_6_bad_output_paths_exit_3_naming_the_path(tmp_path):
    a_file = tmp_path / "afile"
    a_file.write_text("x")
    proc = cli("run", "demo.pendulum.ode", "--out", str(a_file))
    assert proc.returncode == 3 and f"--out {a_file} is a file" in proc.stderr
    assert "Traceback" not in proc.stderr
    with pytest.raises(OutputError, match=str(a_file)):
        run_to_dir(QUICK, a_file / "sub")


def test_6_an_unwritable_folder_is_refused_before_simulating(tmp_path, monkeypatch):
    import obs_mujoco.outputs as outputs
    monkeypatch.setattr(outputs.os, "access", lambda path, mode: False)
    with pytest.raises(OutputError, match=f"cannot write into {tmp_path}"):
        run_to_dir(QUICK, tmp_path / "run")


def test_6_preflight_refuses_huge_runs_and_tiny_steps():
    proc = cli("run", "demo.pendulum.ode", "--duration", "1e9")
    assert proc.returncode == 2 and "GiB of arrays" in proc.stderr
    with pytest.raises(ModelError, match="must be >= 1e-07 s, got 1e-300"):
        run_scenario(Scenario.make("demo.pendulum.ode", settings={"physics_dt": 1e-300}))
    with pytest.raises(ModelError, match="physics_dt must be >= 1e-07 s"):
        Scenario.make("ch07.mujoco", settings={"physics_dt": 1e-9}).build()


def test_6_a_damaged_run_file_is_named(tmp_path):
    out = tmp_path / "run"
    run_to_dir(QUICK, out, record=False)
    (out / "run.npz").write_bytes(b"PK\x03\x04 not a zip")
    with pytest.raises(OutputError, match=f"{out / 'run.npz'}: damaged run file"):
        Run.load(out)


# ------------------------------------------------------------------ 7: campaigns
def test_7_a_campaign_folder_is_bound_to_its_specification(tmp_path):
    todo = points("demo.pendulum.ode", None, grid(Ts=[0.01]), range(1), {"duration": 0.2})
    run_campaign(todo, tmp_path, workers=1)
    other = points("demo.pendulum.ode", None, grid(Ts=[0.02]), range(1), {"duration": 0.2})
    with pytest.raises(ScenarioError, match="holds another campaign"):
        run_campaign(other, tmp_path)


def test_7_failed_and_diverged_points_are_rows_and_damaged_parts_are_redone(tmp_path):
    varied = grid(Ts=[0.01, 0.0015], push=[0.0, 1e12])   # 0.0015 s: not a multiple of 1 ms
    todo = points("demo.pendulum.mujoco", None, varied, range(1), {"duration": 1.2})
    table = run_campaign(todo, tmp_path, workers=1)
    assert sorted(table["status"]) == ["diverged", "done", "error", "error"]
    assert table.loc[table.status == "error", "message"].str.contains("does not divide").all()
    whole = pd.read_parquet(tmp_path / "results")
    assert len(whole) == 4 and whole["diverged_at"].dtype == float
    parts = sorted((tmp_path / "results").glob("*.parquet"))
    parts[0].write_bytes(b"")                                # damaged part
    again = run_campaign(todo, tmp_path, workers=1)
    assert len(again) == 4 and parts[0].stat().st_size > 0


def test_7_campaign_arguments_are_checked(tmp_path, monkeypatch):
    from typer.testing import CliRunner
    from obs_mujoco.cli import app
    res = CliRunner().invoke(app, ["campaign", "demo.pendulum.ode", "--seeds", "0", "--out",
                                   str(tmp_path / "c")])
    assert res.exit_code == 2 and "--seeds must be >= 1" in res.output
    res = CliRunner().invoke(app, ["campaign", "demo.pendulum.ode", "--workers", "0", "--out",
                                   str(tmp_path / "w")])
    assert res.exit_code == 2 and "--workers must be >= 1, got 0" in res.output
    assert not (tmp_path / "w").exists()
    import obs_mujoco.campaign as campaign
    monkeypatch.setattr(campaign, "SCHEDULER_TIMEOUT", 1.0)
    start = time.time()
    with pytest.raises(ScenarioError, match="no Dask scheduler answers at tcp://127.0.0.1:9"):
        run_campaign(points("demo.pendulum.ode", None, [], range(1), {}), tmp_path / "d",
                     scheduler="tcp://127.0.0.1:9")
    assert time.time() - start < 10
    res = CliRunner().invoke(app, ["campaign", "demo.pendulum.ode", "--duration", "0.2",
                                   "--workers", "1", "--out", str(tmp_path / "e")])
    assert res.exit_code == 0, res.output
    assert pd.read_parquet(tmp_path / "e" / "results")["setting.duration"].tolist() == [0.2]
    assert (tmp_path / "e" / "report.md").is_file() and "first 1 of 1 points" in res.output
    res = CliRunner().invoke(app, ["campaign", "demo.pendulum.ode", "--vary", "mass_scale=1:2",
                                   "--out", str(tmp_path / "f")])
    assert res.exit_code == 2 and "start:stop:num" in res.output
    assert not (tmp_path / "f").exists()
    res = CliRunner().invoke(app, ["campaign-report", str(tmp_path / "nothing")])
    assert res.exit_code == 3 and "not a campaign folder" in res.output
