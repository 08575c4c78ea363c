"""The run contract of ``obs-mujoco`` (other tools read these names)."""
import json
import re

import numpy as np
import pytest
from typer.testing import CliRunner

from obs_mujoco.cli import DEFAULT_SCENARIO, app

runner = CliRunner()


def invoke(*args):
    return runner.invoke(app, list(args), catch_exceptions=False)


def test_run_writes_npz_json_rrd_and_png(tmp_path):
    out = tmp_path / "r"
    res = invoke("run", "demo.pendulum.ode", "--set", "push=1.5", "--set", "kp=80",
                 "--duration", "1", "--out", str(out), "--json")
    assert res.exit_code == 0, res.output
    for f in ("run.npz", "run.json", "run.rrd", "run.png"):
        assert (out / f).is_file()
    meta = json.loads((out / "run.json").read_text())
    assert meta == json.loads(res.stdout[res.stdout.index("{"):])
    assert meta["scenario"] == "demo.pendulum.ode" and meta["controller"] == "computed_torque"
    assert meta["settings"]["push"] == 1.5 and meta["settings"]["kp"] == 80.0
    assert meta["settings"]["duration"] == 1.0 and meta["seed"] == 0
    assert meta["diverged_at"] is None and "mujoco" in meta["versions"]
    assert meta["metrics"]["y/q1"]["max"] > 0
    with np.load(out / "run.npz") as npz:
        keys = set(npz.files)
        assert {"t", "state/q1", "y/q1_dot", "u/tau2", "r/q1d", "r/q1d_d2", "w/tau_d1",
                "signals/e"} <= keys
        assert npz["t"].shape == (101,) and npz["signals/e"].shape == (101, 2)


def test_run_without_scenario_runs_the_default(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = invoke("run", "--no-record", "--duration", "0.2")
    assert res.exit_code == 0, res.output
    out = tmp_path / "runs" / DEFAULT_SCENARIO
    assert (out / "run.npz").is_file() and not (out / "run.rrd").exists()


def test_unknown_names_exit_2_and_suggest_the_close_ones_or_list_them_all(tmp_path):
    res = invoke("run", "demo.pendulum.odee", "--out", str(tmp_path))
    assert res.exit_code == 2 and "did you mean demo.pendulum.ode or demo.pendulum.mujoco? " \
        "(50 valid: obs-mujoco list)" in res.output.replace("\n", " ")
    res = invoke("run", "zzz", "--out", str(tmp_path))
    assert res.exit_code == 2 and "demo.pendulum.mujoco, demo.pendulum.ode" in res.output
    res = invoke("run", "demo.pendulum.ode", "--set", "gain=3", "--out", str(tmp_path))
    assert res.exit_code == 2 and "unknown setting 'gain'" in res.output
    assert "kd, kp" in res.output.replace("\n", " ")
    res = invoke("run", "demo.pendulum.ode", "--controller", "lqr", "--out", str(tmp_path))
    assert res.exit_code == 2 and "computed_torque, pd_gravity" in res.output
    res = invoke("run", "demo.pendulum.ode", "--set", "Ts=0", "--out", str(tmp_path))
    assert res.exit_code == 2 and "setting 'Ts' must be > 0.0, got 0.0" in res.output
    res = invoke("rnu")
    assert res.exit_code == 2 and "no command 'rnu'; did you mean run?" in res.output
    res = invoke("xyzzy")
    assert res.exit_code == 2 and "valid: list, run, compare, reproduce, campaign" in res.output


@pytest.mark.parametrize("args,line", [
    (["run", "--durations", "2"], "no option --durations; did you mean --duration? (see "
                                  "obs-mujoco run --help)"),
    (["run", "--set"], "Option '--set' requires an argument."),
    (["runn"], "no command 'runn'; did you mean run? (10 valid) (see obs-mujoco --help)"),
    (["campaign"], "Missing argument 'scenario'. (see obs-mujoco campaign --help)"),
    (["run", "--durations", "2", "--debug"], "no option --durations; did you mean --duration?"),
])
def test_usage_errors_are_bad_input_in_one_line(args, line):
    """Through the installed entry point (main): exit 2, one line, no traceback."""
    import subprocess
    import sys
    from pathlib import Path
    proc = subprocess.run([str(Path(sys.executable).with_name("obs-mujoco")), *args],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.strip().startswith(f"error: {line}"), proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def test_divergence_exits_1_and_saves_the_partial_run(tmp_path):
    res = invoke("run", "demo.pendulum.ode", "--controller", "pd_gravity", "--set", "kp=2000",
                 "--set", "kd=40", "--set", "state_bound=50", "--out", str(tmp_path))
    assert res.exit_code == 1 and "diverged" in res.output
    meta = json.loads((tmp_path / "run.json").read_text())
    assert 0 < meta["diverged_at"] < 5.0


def test_list_has_one_line_per_scenario():
    from obs_mujoco import registry
    res = invoke("list")
    assert res.exit_code == 0
    lines = res.output.strip().splitlines()
    assert len(lines) == len(registry())
    assert any(l.startswith("demo.pendulum.mujoco") and "pd_gravity" in l for l in lines)


def test_compare_prints_metrics_and_writes_an_overlay(tmp_path):
    res = invoke("compare", "demo.pendulum.mujoco", "--controllers", "computed_torque,pd_gravity",
                 "--duration", "1", "--no-record", "--out", str(tmp_path))
    assert res.exit_code == 0, res.output
    assert "computed_torque" in res.output and "pd_gravity" in res.output
    assert (tmp_path / "compare.png").stat().st_size > 10_000
    assert (tmp_path / "pd_gravity" / "run.npz").is_file()


def test_reproduce_writes_a_report_with_every_claim(tmp_path):
    res = invoke("reproduce", "demo", "--out", str(tmp_path))
    assert res.exit_code == 0, res.output
    report = (tmp_path / "demo" / "report.md").read_text()
    assert "| **D1**" in report and "| **D2**" in report and "reproduced" in report
    assert (tmp_path / "demo" / "D1.png").is_file()
    res = invoke("reproduce", "ch99", "--out", str(tmp_path))
    assert res.exit_code == 2 and "valid: " in res.output and "demo, all" in res.output
    res = invoke("reproduce", "demo", "--workers", "0", "--out", str(tmp_path / "w"))
    assert res.exit_code == 2 and "--workers must be >= 1, got 0" in res.output
    assert not (tmp_path / "w").exists()


def test_run_prints_a_summary_and_where_the_printed_law_is(tmp_path):
    from typer.testing import CliRunner
    from obs_mujoco.cli import app
    res = CliRunner().invoke(app, ["run", "--duration", "2", "--no-record", "--out",
                                   str(tmp_path / "r")], terminal_width=200)
    assert res.exit_code == 0, res.output
    out = " ".join(re.sub("[│┌┐└┘─┬┴├┤┼]", " ", res.output).split())
    assert "preset=P2" in out and "horizon run 2 s (2001 samples" in out
    assert "y/q1 - r/q1d RMS" in out and "for t >= 1 s" in out and "settles at" in out
    assert "peak |u/u1|" in out and "N*m" in out and "diverged no" in out
    assert "run.npz" in out and "kB" in out
    assert "--set preset=P1" in out and "does not track" in out


def test_show_lists_settings_controllers_signals_and_claims():
    from typer.testing import CliRunner
    from obs_mujoco.cli import app
    res = CliRunner().invoke(app, ["show", "ch04.s1"], terminal_width=200)
    assert res.exit_code == 0, res.output
    for text in ("observer_gains", "book | theorem2", "controller state_feedback (default)",
                 "x5 [mmol/L]", "qc [mmol/(L*day)]", "the biogas quality is enhanced",
                 "u = [u1d, 0]"):
        assert text in res.output, text
    bad = CliRunner().invoke(app, ["show", "ch99.x"])
    assert bad.exit_code == 2 and "unknown scenario 'ch99.x'" in bad.output


def test_run_view_without_a_display_says_how_to_open_the_recording(tmp_path, monkeypatch):
    from typer.testing import CliRunner
    from obs_mujoco.cli import app
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    res = CliRunner().invoke(app, ["run", "demo.pendulum.ode", "--duration", "0.2", "--view",
                                   "--out", str(tmp_path / "v")], terminal_width=200)
    assert res.exit_code == 0, res.output
    assert "no display here" in res.output and "rerun run.rrd" in res.output


def test_a_summary_leads_with_the_scenarios_own_figures_of_merit(tmp_path):
    """ch09.fault: the detection and isolation (flags as yes/no, the decision as its set, times
    in s) before the inputs, whose twelve peaks share one row in their unit."""
    res = invoke("run", "ch09.fault", "--duration", "31", "--no-record", "--out",
                 str(tmp_path / "f"))
    assert res.exit_code == 0, res.output
    lines = [" ".join(l.replace("│", " ").split()) for l in res.output.splitlines()]
    rows = {l.split(" ", 1)[0]: l for l in lines if l}
    assert rows["detected"] == "detected yes" and rows["false_alarm"] == "false_alarm no"
    assert rows["decision"] == "decision S2" and rows["correct"] == "correct yes"
    assert re.fullmatch(r"delay 0\.0\d s", rows["delay"])
    order = [l.split(" ", 1)[0] for l in lines if l]
    assert order.index("detected") < order.index("peak")
    assert re.search(r"peak \|u\| \[duty\] u1 [\d.]+, u2 .* u12 [\d.]+ diverged no",
                     " ".join(lines))


def test_readme_references_become_paths_that_open(tmp_path, monkeypatch):
    """In report.md a link relative to the report's folder, on the console a path relative to
    the working folder (absolute outside it): each names the chapter README, which exists."""
    from pathlib import Path
    from obs_mujoco.chapters import link_readmes, readme
    md = link_readmes("see README#g4 and chapters/ch05_mobile_robot/README.md#g2", "ch07",
                      tmp_path / "report", markdown=True)
    links = re.findall(r"\[[^\]]+\]\(([^)#]+)#(g\d)\)", md)
    assert [a for _, a in links] == ["g4", "g2"]
    targets = [(tmp_path / "report" / p).resolve() for p, _ in links]
    assert targets == [readme("ch07"), readme("ch05")] and all(t.is_file() for t in targets)
    monkeypatch.chdir(tmp_path)
    shown = link_readmes("(README#g4)", "ch07")
    assert shown == f"({readme('ch07')}#g4)" and Path(shown[1:-4]).is_file()


def test_a_controller_without_gains_says_so(tmp_path):
    res = invoke("run", "ch01.ps", "--controller", "open_loop", "--duration", "0.1",
                 "--no-record", "--out", str(tmp_path / "r"))
    assert res.exit_code == 0, res.output
    text = " ".join(res.output.replace("│", " ").split())
    assert "(no tunable gains)" in text and "(-)" not in text


def test_a_summary_states_the_observers_estimation_error_per_unit(tmp_path):
    res = invoke("run", "ch01.ps", "--duration", "4", "--no-record", "--out", str(tmp_path / "r"))
    assert res.exit_code == 0, res.output
    text = " ".join(res.output.replace("│", " ").split())
    found = re.search(r"RMS estimation error \[rad\] d_delta1 ([\d.e-]+), d_delta2 ([\d.e-]+) "
                      r"for t >= 2 s", text)
    assert found and all(0 < float(v) < 0.05 for v in found.groups())
    assert "RMS estimation error [pu] d_Eq1" in text


def test_show_states_the_horizons_unit_and_value_and_list_marks_the_default():
    res = invoke("show", "ch04.s1")
    assert res.exit_code == 0
    text = " ".join(res.output.replace("│", " ").split())
    assert "horizon in day (0: the scenario's own, 50 day)" in text
    res = invoke("show")
    assert res.exit_code == 0 and f"the default scenario {DEFAULT_SCENARIO}" in res.output
    res = invoke("list")
    line = next(l for l in res.output.splitlines() if l.startswith("ch07.mujoco "))
    assert "controllers: agsmc (default), " in line
