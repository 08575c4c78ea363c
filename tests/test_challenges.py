"""Challenges: each does exactly what it says, is seeded by name, recorded, and refused with one
line where it cannot apply."""

import mujoco
import numpy as np
import pytest

from obs_mujoco.challenge_rig import offers
from obs_mujoco.challenges import KINDS, kind_of, parse, vocabulary_table
from obs_mujoco.errors import ScenarioError
from obs_mujoco.runner import run_scenario
from obs_mujoco.scenario import Scenario, registry

ARM = "ch07.mujoco"
SHORT = {"duration": 0.05}


def arm(**challenges):
    return run_scenario(Scenario.make(ARM, settings=SHORT, challenges=challenges))


@pytest.fixture(scope="module")
def plain():
    return arm()


# ------------------------------------------------------------------------------- vocabulary
def test_parse_values_and_schedules():
    c = parse("param.link2.mass", "1.2@ramp(2,8)")
    assert (c.kind.pattern, c.target, c.value) == ("param.<name>", "link2.mass", 1.2)
    assert c.level(0.0) == 1.0 and c.level(5.0) == pytest.approx(1.1) and c.level(9.0) == 1.2
    step = parse("delay.action", "2@step(1.5)")
    assert step.level(1.4) == 0.0 and step.level(1.5) == 2.0
    assert kind_of("noise.scale")[0].pattern == "noise.scale"
    assert kind_of("noise.q1") == (next(k for k in KINDS if k.pattern == "noise.<signal>"), "q1")


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        ("delay.action", "1.5", "counts whole"),
        ("dropout.p", "1.5", "must be >= 0, <= 1"),
        ("rate.scale", "0", "must be > 0"),
        ("stuck.q1", "1@step(2)", "takes no schedule"),
        ("delay.action", "1@ramp(3,2)", "t1 > t0"),
        ("delay.sideways", "1", "unknown challenge 'delay.sideways'"),
        ("limit.u1", "5@ramp(1,2)", "cannot ramp from no bound"),
    ],
)
def test_bad_values_are_refused(key, value, message):
    with pytest.raises(ScenarioError, match=message):
        Scenario.make(ARM, challenges={key: value})


@pytest.mark.parametrize(
    ("scenario", "key", "value", "message"),
    [
        (ARM, "stuck.q9", "1", "measures no signal 'q9'.*q1"),
        (ARM, "limit.u9", "1", "has no input 'u9'"),
        (ARM, "param.link9.mass", "1.2", "no physical parameter 'link9.mass'"),
        (ARM, "noise.scale", "2", "no sensor noise of its own"),
        (ARM, "limit.scale", "2", "no actuator bounds"),
        (ARM, "rate.scale", "1.5", "does not divide the control period"),
        (ARM, "delay.compute", "1", "1 physics substep"),
        ("ch07.book", "delay.compute", "1", "only a MuJoCo plant"),
        ("ch03.t1", "rate.scale", "2", "control period is fixed"),
        ("ch05.b1", "param.*.mass", "1.2", "it declares none"),
        ("ch10.book", "param.vehicle.mass", "1.2@step(1)", "a schedule needs a MuJoCo"),
    ],
)
def test_what_cannot_apply_is_refused_naming_it(scenario, key, value, message):
    with pytest.raises(ScenarioError, match=message):
        Scenario.make(scenario, challenges={key: value}).build()


def test_the_readme_table_is_the_vocabulary():
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    assert vocabulary_table() in readme


# ---------------------------------------------------------------------- each does what it says
def test_action_delay_shifts_the_applied_command_by_one_sample():
    run = arm(**{"delay.action": 1})
    for i in (1, 2, 3):
        u, applied = run[f"u/u{i}"], run[f"signals/u_applied.u{i}"]
        assert np.array_equal(applied[1:], u[:-1]) and applied[0] == u[0]
    assert np.all(run["signals/truth.delay.action"] == 1.0)


def test_observation_delay_shifts_the_measurement(plain):
    assert np.array_equal(plain["y/q1"], plain["state/q1"])  # exact joint sensors
    run = arm(**{"delay.observation": 2})
    assert np.array_equal(run["y/q1"][2:], run["state/q1"][:-2])
    assert np.all(run["y/q1"][:3] == run["state/q1"][0])


def test_a_stepped_delay_acts_from_its_time_only():
    run = arm(**{"delay.action": "1@step(0.02)"})
    u, applied, t = run["u/u1"], run["signals/u_applied.u1"], run.t
    before, after = t < 0.02, np.flatnonzero(t >= 0.02)
    assert np.array_equal(applied[before], u[before])
    assert np.array_equal(applied[after], u[after - 1])


def test_dropout_holds_the_last_value_received():
    run = arm(**{"dropout.p": 1.0})
    assert np.all(run["y/q1"] == run["y/q1"][0]) and np.all(run["y/q3_dot"] == 0.0)
    half = arm(**{"dropout.p": 0.5, "seed": 3})
    lost = half["signals/truth.dropout.q1"]
    assert lost[0] == 0.0 and 10 < lost.sum() < 40  # 50 draws at p = 0.5
    y, q = half["y/q1"], half["state/q1"]
    kept = lost == 0.0
    assert np.array_equal(y[kept], q[kept])
    gone = np.flatnonzero(~kept)
    assert np.array_equal(y[gone], y[gone - 1])


def test_a_stuck_sensor_freezes_from_its_time():
    run = arm(**{"stuck.q2": 0.02})
    t, y = run.t, run["y/q2"]
    assert np.all(y[t >= 0.02] == y[t >= 0.02][0])
    assert np.array_equal(y[t < 0.02], run["state/q2"][t < 0.02])
    assert np.array_equal(run["signals/truth.stuck.q2"], (t >= 0.02).astype(float))


def test_quantize_and_added_noise():
    run = arm(**{"quantize.q1": 0.01, "noise.q2": 1e-3})
    assert np.allclose(run["y/q1"] / 0.01, np.round(run["y/q1"] / 0.01), atol=1e-9)
    err = run["y/q2"] - run["state/q2"]
    assert 0.5e-3 < err.std() < 1.6e-3


def test_rate_scale_halves_the_samples_and_builds_the_controller_for_it(plain):
    setup = Scenario.make(ARM, settings=SHORT, challenges={"rate.scale": 2}).build()
    assert setup.rig.Ts == 2e-3 and setup.context.Ts == 2e-3
    assert setup.rig.plant.model.opt.timestep == 1e-3  # the physics step unchanged
    run = arm(**{"rate.scale": 2})
    assert len(run.t) == (len(plain.t) - 1) // 2 + 1 and run.meta["Ts"] == 2e-3


def test_limits_bound_the_applied_command():
    run = arm(**{"limit.u1": 5.0})
    applied = run["signals/u_applied.u1"]
    assert np.abs(applied).max() == 5.0 and np.abs(run["u/u1"]).max() > 5.0
    bounded = {"duration": 50.0, "m_max": 20.0}
    scaled = run_scenario(
        Scenario.make("ch08.s1", settings=bounded, challenges={"limit.scale": 0.5})
    )
    dipole = scaled.stack("signals", ["u_applied.M1", "u_applied.M2", "u_applied.M3"])
    commanded = scaled.stack("u", ["M1", "M2", "M3"])
    assert np.abs(dipole).max() == 10.0 and np.abs(commanded).max() > 10.0


def test_param_changes_mujoco_and_not_pinocchio():
    plain_setup = Scenario.make(ARM).build()
    setup = Scenario.make(ARM, challenges={"param.link2.mass": 1.2}).build()
    m0, m = plain_setup.rig.plant.model, setup.rig.plant.model
    b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "link2")
    assert m.body_mass[b] == pytest.approx(1.2 * m0.body_mass[b], rel=1e-15)
    q = np.array([0.3, -0.2, 0.5])
    nominal, nominal0 = setup.context.nominal, plain_setup.context.nominal
    assert np.array_equal(nominal.M(q), nominal0.M(q))

    def mass_matrix(plant):
        plant.data.qpos[:] = q
        mujoco.mj_forward(plant.model, plant.data)
        M = np.zeros((3, 3))
        mujoco.mj_fullM(plant.model, plant.data, M)
        return M

    assert not np.allclose(mass_matrix(setup.rig.plant), mass_matrix(plain_setup.rig.plant))
    assert setup.challenges["parameters"]["link2.mass"]["plant"] == pytest.approx(12.0)


def test_a_ramped_parameter_follows_its_schedule():
    run = arm(**{"param.*.mass": "1.2@ramp(0.01,0.03)"})
    level = run["signals/truth.param.link2.mass"]
    assert level[0] == 1.0 and level[-1] == 1.2 and np.all(np.diff(level) >= 0)
    assert np.array_equal(run["signals/truth.param.rotor3.mass"], level)
    assert not np.array_equal(run["state/q2"], arm()["state/q2"])


def test_ode_parameter_reaches_the_plant_only():
    setup = Scenario.make("ch10.book", challenges={"param.vehicle.mass": 1.2}).build()
    assert setup.rig.plant.rhs.__self__.p.m == pytest.approx(1800.0)
    assert setup.monitors[0].model.p.m == 1500.0  # the UIO's model is the nominal one
    assert setup.challenges["parameters"]["vehicle.mass"] == {
        "nominal": 1500.0,
        "plant": pytest.approx(1800.0),
        "unit": "kg",
    }


def test_compute_delay_holds_the_previous_command_for_its_substeps():
    fine = {"duration": 0.02, "physics_dt": 2.5e-4}
    base = run_scenario(Scenario.make(ARM, settings=fine))
    late = run_scenario(Scenario.make(ARM, settings=fine, challenges={"delay.compute": 2}))
    assert base["state/q1"][0] == late["state/q1"][0]
    assert late["state/q1"][1] != base["state/q1"][1]  # u = 0 held for 2 of the 4 substeps
    neutral = run_scenario(Scenario.make(ARM, settings=fine, challenges={"delay.compute": 0}))
    assert np.array_equal(neutral["state/q1"], base["state/q1"])
    with pytest.raises(ScenarioError, match="4 physics substeps"):
        Scenario.make(ARM, settings=fine, challenges={"delay.compute": 4}).build()


# ------------------------------------------------------------------------ seeds and neutrality
def test_neutral_challenges_are_bitwise_the_plain_run(plain):
    run = arm(**{"delay.action": 0, "delay.observation": 0, "dropout.p": 0.0})
    for path in ("state/q1", "u/u2", "y/q3_dot"):
        assert np.array_equal(run[path], plain[path])


def test_challenge_streams_are_by_name():
    one = arm(**{"noise.q2": 1e-3, "seed": 5})
    two = arm(**{"noise.q2": 1e-3, "dropout.p": 0.2, "seed": 5})
    # adding the dropout leaves the noise's draws as they were: wherever a sample was received,
    # its noise is the same (the states differ: the controller saw other samples)
    kept = two["signals/truth.dropout.q2"] == 0.0
    noise1, noise2 = (r["y/q2"] - r["state/q2"] for r in (one, two))
    assert 10 < kept.sum() < len(kept)
    assert np.allclose(noise1[kept], noise2[kept], rtol=0, atol=1e-15)
    assert not np.allclose(noise1[~kept], noise2[~kept], rtol=0, atol=1e-15)
    again = arm(**{"noise.q2": 1e-3, "seed": 5})
    assert np.array_equal(again["y/q2"], one["y/q2"])


def test_run_json_records_the_challenges(tmp_path):
    from obs_mujoco.outputs import run_to_dir

    scenario = Scenario.make(
        ARM, settings=SHORT, challenges={"delay.action": "1@step(0.01)", "param.link2.mass": 1.2}
    )
    run = run_scenario(scenario)
    assert run.meta["challenges"]["applied"] == {
        "delay.action": "1@step(0.01)",
        "param.link2.mass": "1.2",
    }
    assert run.meta["settings"]["delay.action"] == "1@step(0.01)"
    assert run.units["signals"]["truth.delay.action"] == "control periods"
    run_to_dir(scenario, tmp_path / "r", record=False)
    text = (tmp_path / "r" / "run.json").read_text()
    assert '"link2.mass"' in text and '"applied"' in text


def test_env_make_takes_challenges():
    from obs_mujoco.env import make

    env = make(ARM, challenges={"delay.action": 1}, duration=0.01)
    step = env.reset()
    while not step.last():
        step = env.step(env.controller_action())
    run = env.run()
    assert np.array_equal(run["signals/u_applied.u1"][1:], run["u/u1"][:-1])


# ------------------------------------------------------------------ every scenario, every kind
def every_challenge(name: str) -> dict[str, object]:
    """Each challenge the scenario offers at a non-trivial value, on its first name."""
    setup = Scenario(name).build()
    Ts = setup.rig.Ts
    values = {
        "noise.scale": 2.0,
        "noise.<signal>": 1e-6,
        "stuck.<signal>": Ts,
        "quantize.<signal>": 1e-9,
        "dropout.p": 0.5,
        "delay.observation": 1,
        "delay.action": 1,
        "limit.scale": 0.9,
        "limit.<input>": 1e6,
        "param.<name>": 1.05,
    }
    out: dict[str, object] = {}
    for o in offers(setup, Scenario(name).definition.parameters, setup.fixed_rate):
        if o.pattern in values:
            head = o.pattern.partition(".")[0]
            out[f"{head}.{o.names[0]}" if o.names else o.pattern] = values[o.pattern]
        elif o.pattern == "rate.scale":
            out[o.pattern] = 2
    return out


def three_samples(name: str, challenges: dict[str, object]) -> None:
    setup = Scenario.make(name, challenges=challenges).build()
    duration = 2 * setup.rig.Ts
    run = run_scenario(
        Scenario.make(name, settings={"duration": duration}, challenges=challenges)
    )
    assert len(run.t) == 3
    assert set(run.meta["challenges"]["applied"]) == set(challenges)


@pytest.mark.parametrize("name", ["ch01.ps", "ch03.t2", "ch05.m1", "ch09.fault", "ch10.book"])
def test_every_challenge_on_representative_scenarios(name):
    challenges = every_challenge(name)
    assert {"delay.action", "delay.observation", "dropout.p"} <= set(challenges)
    three_samples(name, challenges)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(registry()))
def test_every_scenario_accepts_the_whole_vocabulary(name):
    three_samples(name, every_challenge(name))


@pytest.mark.slow
@pytest.mark.parametrize(("name", "duration"), [(ARM, 0.05), ("ch10.book", 0.5)])
def test_a_challenge_campaign_runs_and_its_report_names_the_axes(name, duration, tmp_path):
    from obs_mujoco.campaign import points, run_campaign
    from obs_mujoco.campaign_report import write_report
    from obs_mujoco.variation import combinations
    from obs_mujoco.variation import parse as vary

    specs = [vary("delay.action=0,1"), vary("param.*.mass~uniform(0.8,1.2)")]
    todo = points(name, None, combinations(specs, 1, 0), range(1), {"duration": duration})
    table = run_campaign(todo, tmp_path, workers=1, varied=[s.name for s in specs])
    assert (table["status"] == "done").all() and len(table) == 2
    assert sorted(table["setting.delay.action"]) == [0.0, 1.0]
    report = write_report(tmp_path).read_text()
    assert "Challenge axes:" in report and "`param.*.mass` (x)" in report
    assert (tmp_path / "report_param._.mass.png").is_file()


def test_show_lists_the_challenges_and_the_physical_parameters_with_units():
    from typer.testing import CliRunner

    from obs_mujoco.cli import app

    res = CliRunner().invoke(app, ["show", "ch05.m1"], terminal_width=240)
    assert res.exit_code == 0, res.output
    text = " ".join(res.output.replace("│", " ").split())
    for row in (
        "delay.action control periods >= 0",
        "dropout.p probability >= 0, <= 1",
        "limit.<input> the signal's > 0 tau_R, tau_L",
        "chassis.mass kg mass of the body",
        "wheel_R.damping N*m*s/rad viscous damping of the joint",
        "deck_x.damping N*s/m",
        "tau_R.gear 1 transmission gear",
    ):
        assert row in text, row
    assert "noise.scale" not in text  # the robot has no sensor noise of its own
    ode = CliRunner().invoke(app, ["show", "ch04.s1"], terminal_width=240)
    assert "yield.k6 mmol/g" in " ".join(ode.output.replace("│", " ").split())


def test_a_challenge_that_does_not_apply_exits_2_with_one_line(tmp_path):
    from typer.testing import CliRunner

    from obs_mujoco.cli import app

    out = tmp_path / "r"
    res = CliRunner().invoke(app, ["run", ARM, "--set", "stuck.q9=1", "--out", str(out)])
    assert res.exit_code == 2 and not out.exists()
    lines = [line for line in res.output.splitlines() if line.strip()]
    assert len(lines) == 1 and "measures no signal 'q9'" in lines[0]
