"""Proof scenario: the same controller on the MJCF and the ODE double pendulum."""
import numpy as np

from obs_mujoco import Scenario, run_scenario
from obs_mujoco.claims import claims_of


def gap(a, b, names=("q1", "q2", "q1_dot", "q2_dot")):
    return max(np.max(np.abs(a[f"state/{n}"] - b[f"state/{n}"])) for n in names)


def test_mujoco_and_ode_plants_agree_without_friction():
    a = run_scenario(Scenario.make("demo.pendulum.mujoco"))
    b = run_scenario(Scenario.make("demo.pendulum.ode"))
    assert gap(a, b) < 1e-12
    assert np.max(np.abs(a["u/tau1"] - b["u/tau1"])) < 1e-10


def test_damping_is_the_same_physics_in_both_plants():
    sc = {"damping": 0.5}
    a = run_scenario(Scenario.make("demo.pendulum.mujoco", settings=sc))
    b = run_scenario(Scenario.make("demo.pendulum.ode", settings=sc))
    assert gap(a, b) < 1e-12
    undamped = run_scenario(Scenario.make("demo.pendulum.ode"))
    assert gap(a, undamped) > 1e-4  # so the comparison above is not trivial


def test_computed_torque_tracks_and_mismatch_degrades_it():
    exact = run_scenario(Scenario.make("demo.pendulum.mujoco"))
    late = exact.t >= 3.0
    assert np.max(np.abs(exact["signals/e"][late])) < 5e-3
    off = run_scenario(Scenario.make("demo.pendulum.mujoco", settings={"mass_scale": 0.8}))
    assert np.max(np.abs(off["signals/e"][late])) > 3 * np.max(np.abs(exact["signals/e"][late]))


def test_demo_claims_hold_as_measured():
    claims = {c.id: c for c in claims_of("demo")}
    runs = {key: run_scenario(sc) for key, sc in claims["D1"].runs}
    assert claims["D1"].check(runs).holds
    assert claims["D2"].check(runs).holds
