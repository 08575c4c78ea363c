"""Exact answers of the plant layer: signal specs and their errors, the sampled period check, the
discrete-time plant, the RK4 stage times and projection of the ODE plant, the stiff path, the
compiled stepper, and the MJCF validation rules one by one."""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest
from numba import njit

from obs_mujoco.errors import ModelError, SimulationDiverged
from obs_mujoco.plants import OdePlant, PlantSpec, SignalGroup
from obs_mujoco.plants.base import check_period
from obs_mujoco.plants.composition import field_mismatches, planar_model, to_text
from obs_mujoco.plants.discrete import DiscretePlant
from obs_mujoco.plants.ode import CompiledRhs
from obs_mujoco.plants.rk4 import rk4_stepper
from obs_mujoco.plants.validation import MIN_TIMESTEP, check_compiled, check_element, check_text
from obs_mujoco.signals import Zero


# ---- signal groups and periods ------------------------------------------------------------

def test_signal_group_checks_and_lookup():
    g = SignalGroup.of(["a", "b"], "m")
    assert g.names == ("a", "b") and g.units == ("m", "m") and len(g) == 2
    assert SignalGroup.of(("a", "b"), ("m", "s")).units == ("m", "s")
    assert g.index("b") == 1
    with pytest.raises(ModelError, match=r"^no signal 'c'; valid: a, b$"):
        g.index("c")
    with pytest.raises(ModelError, match=r"^signal names \('a', 'b'\) and units \('m',\) "
                                         r"differ in length$"):
        SignalGroup(("a", "b"), ("m",))
    with pytest.raises(ModelError, match=r"^duplicate signal names in \('a', 'a'\)$"):
        SignalGroup.of(("a", "a"), "m")


def test_check_period_counts_whole_substeps_only():
    assert check_period(0.01, 0.001, "step") == 10
    assert check_period(0.3, 0.1, "step") == 3                 # 3 * 0.1 != 0.3 exactly
    assert check_period(1e-3, 1e-3, "step") == 1
    with pytest.raises(ModelError, match=r"^step=0.004 does not divide the control period "
                                         r"Ts=0.01 \(Ts/step = 2.5 is not an integer\)$"):
        check_period(0.01, 0.004, "step")
    with pytest.raises(ModelError, match="does not divide"):
        check_period(0.001, 0.0015, "step")                   # fewer than one substep
    for bad in (0.0, -1.0, math.inf, math.nan):
        with pytest.raises(ModelError, match="^control period Ts must be > 0"):
            check_period(bad, 0.001, "step")
        with pytest.raises(ModelError, match=f"^physics step must be > 0, got {bad}$"):
            check_period(0.01, bad, "physics step")
    assert check_period(1000.0000001, 1.0, "step") == 1000    # within 1e-9 of Ts


# ---- discrete-time plant ------------------------------------------------------------------

def scalar_spec(n_w: int = 1) -> PlantSpec:
    return PlantSpec(SignalGroup.of(("u",), "1"), SignalGroup.of(("w",) if n_w else (), "1"),
                     SignalGroup.of(("y",), "1"), SignalGroup.of(("x",), "1"))


def test_discrete_plant_steps_once_per_sample_with_w_at_its_time():
    seen = []

    def step(k, x, u, w):
        seen.append((k, float(w[0])))
        return 0.5 * x + u + w
    plant = DiscretePlant(scalar_spec(), step, lambda k, x: np.array([10 * k + x[0]]),
                          np.array([1.0]), 0.2, truth=lambda t, X, U, W: {"n": len(t)})
    assert plant.reset().tolist() == [1.0] and plant.time == 0.0
    plant.advance(np.array([2.0]), lambda t: np.array([t]), 0.2)
    plant.advance([0.0], lambda t: np.array([t]), 0.2)
    assert seen == [(0, 0.0), (1, 0.2)]
    np.testing.assert_allclose(plant.state, [0.5 * (0.5 + 2.0) + 0.2])
    np.testing.assert_allclose(plant.measure(), [20.0 + 1.45])
    assert plant.time == pytest.approx(0.4)
    assert plant.truth(np.zeros(3), None, None, None) == {"n": 3}
    plant.reset()
    assert plant.state.tolist() == [1.0] and plant.time == 0.0
    assert DiscretePlant(scalar_spec(), step, lambda k, x: x, [0.0], 1.0).truth(
        np.zeros(2), None, None, None) == {}


def test_discrete_plant_errors_name_the_setting():
    f, h = (lambda k, x, u, w: x), (lambda k, x: x)
    with pytest.raises(ModelError, match=r"^x0 has shape \(2,\), state \('x',\) needs \(1,\)$"):
        DiscretePlant(scalar_spec(), f, h, [0.0, 1.0], 0.1)
    for bad in (0.0, -0.1, math.nan):
        with pytest.raises(ModelError, match="^sample period Ts must be > 0"):
            DiscretePlant(scalar_spec(), f, h, [0.0], bad)
    plant = DiscretePlant(scalar_spec(), f, h, [0.0], 0.1)
    with pytest.raises(ModelError, match=r"^a discrete plant of sample period 0.1 s is stepped "
                                         r"with Ts = 0.2 s$"):
        plant.advance(np.zeros(1), Zero(("w",)), 0.2)
    plant.advance(np.zeros(1), Zero(("w",)), 0.1 * (1 + 1e-13))   # rounding is not an error
    with pytest.raises(ModelError, match=r"input has shape \(2,\)"):
        plant.advance(np.zeros(2), Zero(("w",)), 0.1)


# ---- ODE plant ------------------------------------------------------------------------------

def test_rk4_stage_times_projection_and_held_input():
    times = []

    def w(t):
        times.append(round(t, 12))
        return np.array([t])
    spec = scalar_spec()
    plant = OdePlant(spec, lambda t, x, u, w: np.array([w[0] + u[0]]),
                     lambda t, x, u: np.array([x[0] + 100 * u[0]]), [0.0], 0.05,
                     project=lambda x: np.minimum(x, 0.004))
    plant.advance(np.array([0.1]), w, 0.1)
    # two RK4 steps: w at t, t + h/2 (once for both middle stages) and t + h
    assert times == [0.0, 0.025, 0.05, 0.05, 0.075, 0.1]
    # x' = t + 0.1 exactly integrated per step (RK4 is exact for a linear rate), then clipped
    assert plant.state[0] == pytest.approx(0.004)
    assert plant.measure()[0] == pytest.approx(0.004 + 10.0)      # y sees the held input
    assert plant.time == pytest.approx(0.1)
    plant.reset()
    assert plant.measure()[0] == 0.0 and plant.time == 0.0        # u back to zero


def test_ode_plant_errors_name_the_setting():
    f, h = (lambda t, x, u, w: x), (lambda t, x, u: x)
    with pytest.raises(ModelError, match=r"^x0 has shape \(0,\), state \('x',\) needs \(1,\)$"):
        OdePlant(scalar_spec(), f, h, [], 0.01)
    with pytest.raises(ModelError, match=f"^integration step must be >= {MIN_TIMESTEP:g} s, "
                                         f"got 1e-08$"):
        OdePlant(scalar_spec(), f, h, [0.0], 1e-8)
    with pytest.raises(ModelError, match="^integration step must be"):
        OdePlant(scalar_spec(), f, h, [0.0], math.nan)
    with pytest.raises(ModelError, match=r"^ODE method 'euler' is not one of rk4, LSODA, BDF, "
                                         r"Radau$"):
        OdePlant(scalar_spec(), f, h, [0.0], 0.01, method="euler")


@pytest.mark.parametrize("method", ["LSODA", "BDF", "Radau"])
def test_stiff_methods_hold_the_input_and_meet_their_tolerance(method):
    """x' = -50 (x - u): exact x(T) = u + (x0 - u) e^{-50 T} over each held period."""
    plant = OdePlant(scalar_spec(0), lambda t, x, u, w: -50.0 * (x - u), lambda t, x, u: x,
                     [1.0], 0.01, method=method, rtol=1e-10, atol=1e-12)
    x = 1.0
    for u in (0.0, 2.0, -1.0):
        plant.advance(np.array([u]), Zero(()), 0.05)
        x = u + (x - u) * math.exp(-50 * 0.05)
        assert plant.state[0] == pytest.approx(x, rel=1e-6, abs=1e-9)
    assert plant.time == pytest.approx(0.15)


def test_a_failed_stiff_solve_is_a_divergence():
    plant = OdePlant(scalar_spec(0), lambda t, x, u, w: x * x * 1e6, lambda t, x, u: x, [1.0],
                     0.01, method="BDF")
    with pytest.raises(SimulationDiverged, match="BDF failed"):
        plant.advance(np.zeros(1), Zero(()), 1.0)


#: a unit quaternion measured whole, one input
QUAT_SPEC = PlantSpec(SignalGroup.of(("u",), "1"), SignalGroup.of((), "1"),
                      SignalGroup.of(("q0", "q1", "q2", "q3"), "1"),
                      SignalGroup.of(("q0", "q1", "q2", "q3"), "1"))


@njit(cache=True)
def _spin(t, x, u, p):  # noqa: ANN001, ANN202
    """A unit quaternion turning about z at rate p[0] + u[0] (its norm drifts under RK4)."""
    w = p[0] + u[0]
    return 0.5 * np.array([-w * x[3], -w * x[2], w * x[1], w * x[0]]) + 0.0 * t


def test_compiled_rhs_matches_the_python_scheme_and_renormalises():
    params = np.array([3.0])
    spec, x0 = QUAT_SPEC, np.array([1.0, 0.0, 0.0, 0.0])
    out = lambda t, x, u: x.copy()  # noqa: E731
    compiled = OdePlant(spec, CompiledRhs(_spin, params, slice(0, 4)), out, x0, 0.01)
    python = OdePlant(spec, lambda t, x, u, w: _spin(t, x, u, params), out, x0, 0.01,
                      project=lambda x: x / np.linalg.norm(x))
    for _ in range(20):
        compiled.advance(np.array([0.5]), Zero(()), 0.1)
        python.advance(np.array([0.5]), Zero(()), 0.1)
    np.testing.assert_allclose(compiled.state, python.state, rtol=0, atol=1e-13)
    assert abs(np.linalg.norm(compiled.state) - 1.0) < 1e-14
    angle = 3.5 * 2.0                                           # rate times time
    np.testing.assert_allclose(compiled.state, [np.cos(angle / 2), 0, 0, np.sin(angle / 2)],
                               atol=1e-7)
    assert compiled.time == pytest.approx(2.0)
    np.testing.assert_array_equal(CompiledRhs(_spin, params)(0.0, x0, np.zeros(1), None),
                                  _spin(0.0, x0, np.zeros(1), params))
    steps = rk4_stepper(_spin)                                  # no renormalisation
    drift = steps(0.0, x0.copy(), np.zeros(1), np.array([50.0]), 0.05, 40)
    assert abs(np.linalg.norm(drift) - 1.0) > 1e-6


def test_a_compiled_rhs_refuses_w_channels_it_would_never_evaluate():
    spec = PlantSpec(u=QUAT_SPEC.u, w=SignalGroup.of(("gust",), "N"), y=QUAT_SPEC.y,
                     state=QUAT_SPEC.state)
    with pytest.raises(ModelError, match=r"^a compiled right-hand side takes no disturbance, "
                                         r"but the plant declares w channels gust"):
        OdePlant(spec, CompiledRhs(_spin, np.array([3.0])), lambda t, x, u: x.copy(),
                 np.array([1.0, 0.0, 0.0, 0.0]), 0.01)


# ---- MJCF validation --------------------------------------------------------------------------

def el(xml: str) -> ET.Element:
    return ET.fromstring(xml)


@pytest.mark.parametrize("xml,message", [
    ('<geom name="g" size="nan 1"/>', r"<geom name='g'> size='nan 1' is not finite"),
    ('<body pos="0 inf 0"/>', r"<body> pos='0 inf 0' is not finite"),
    ('<geom mass="-1"/>', r"<geom> mass=-1 must be >= 0"),
    ('<inertial mass="0" diaginertia="1 1 1"/>', r"<inertial> mass=0 must be > 0"),
    ('<geom density="-3"/>', r"<geom> density=-3 must be >= 0"),
    ('<inertial mass="1" diaginertia="1 1 3"/>',
     r"<inertial> diaginertia='1 1 3' must be three positive moments satisfying the triangle "
     r"inequality"),
    ('<inertial mass="1" diaginertia="1 1"/>', r"<inertial> diaginertia='1 1' must be three"),
    ('<inertial mass="1" diaginertia="0 1 1"/>', r"<inertial> diaginertia='0 1 1' must be three"),
    ('<inertial mass="1" fullinertia="1 1 1 2 0 0"/>',
     r"<inertial> fullinertia='1 1 1 2 0 0' is not a physical inertia \(principal moments"),
    ('<inertial mass="1" fullinertia="1 1 1"/>',
     r"<inertial> fullinertia='1 1 1' is not a physical inertia \(principal moments \[1\. 1\. "
     r"1\.\]\)$"),
    ('<inertial mass="1" fullinertia="1 1 0 0 0 0"/>', r"<inertial> fullinertia='1 1 0 0 0 0'"),
    ('<inertial mass="1" fullinertia="1 1 3 0.1234567891 0 0"/>',
     r"<inertial> fullinertia='1 1 3 0.1234567891 0 0' is not a physical inertia \(principal "
     r"moments \[0\.876543 1\.123457 3\.      \]\)$"),
    ('<geom size="auto" fromto="0 0 0 nan 0 0"/>', r"<geom> fromto='0 0 0 nan 0 0' is not finite"),
    ('<inertial mass="1" fullinertia="1 1 3 0 0 0"/>', r"<inertial> fullinertia='1 1 3 0 0 0'"),
    ('<option timestep="1e-8"/>', r"<option> timestep=1e-8 must be >= 1e-07 s"),
    ('<option timestep="0"/>', r"<option> timestep=0 must be >= 1e-07 s"),
])
def test_each_validation_rule_names_the_element(xml, message):
    with pytest.raises(ModelError, match="^MJCF file f.xml: " + message):
        check_element(el(xml), "MJCF file f.xml")


@pytest.mark.parametrize("xml", [
    '<geom mass="0" density="0" size="1 2"/>', '<inertial mass="1" diaginertia="1 1 2"/>',
    '<inertial mass="1" fullinertia="2 2 2 0.5 0 0"/>', '<option timestep="1e-7"/>',
    '<geom size="auto"/>', '<body name="b"/>', '<option gravity="0 0 -9.81"/>',
    '<inertial mass="1" fullinertia="0.5 0.5 0.5 0 0 0"/>', '<custom timestep="0"/>'])
def test_valid_elements_pass(xml):
    check_element(el(xml), "MJCF file f.xml")


def test_check_text_follows_includes_and_names_the_included_file(tmp_path):
    (tmp_path / "part.xml").write_text('<mujoco><worldbody><geom mass="-2"/></worldbody>'
                                       '</mujoco>')
    main = '<mujoco><include file="part.xml"/><include file="missing.xml"/></mujoco>'
    with pytest.raises(ModelError, match=f"^MJCF file {tmp_path / 'part.xml'}: <geom> mass=-2"):
        check_text(main, "MJCF file main.xml", tmp_path)
    check_text(main, "MJCF file main.xml", None)                # without a folder: not followed
    with pytest.raises(ModelError, match="^malformed MJCF file m.xml: "):
        check_text("<mujoco><body></mujoco>", "MJCF file m.xml")


def test_check_compiled_refuses_non_physical_bodies_and_steps():
    m = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><body name="b"><joint type="hinge"/>'
        '<inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/></body></worldbody></mujoco>')
    check_compiled(m, "MJCF file x.xml")
    m.body_mass[1] = -1.0
    with pytest.raises(ModelError, match=r"^MJCF file x.xml: body 'b' has mass -1 and inertia"):
        check_compiled(m, "MJCF file x.xml")
    m.body_mass[1] = 1.0
    m.body_inertia[1] = [1.0, math.nan, 1.0]
    with pytest.raises(ModelError, match="body 'b' has mass 1"):
        check_compiled(m, "MJCF file x.xml")
    m.body_inertia[1] = [1.0, -1.0, 1.0]
    with pytest.raises(ModelError, match="not physical"):
        check_compiled(m, "MJCF file x.xml")
    m.body_inertia[1] = [1.0, 1.0, 1.0]
    m.opt.timestep = 1e-7
    check_compiled(m, "MJCF file x.xml")                      # the bound itself
    static = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><body name="tag"/><body name="b"><joint type="hinge"/>'
        '<inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/></body></worldbody></mujoco>')
    assert static.body_mass[1] == 0.0
    check_compiled(static, "MJCF file s.xml")                 # a massless static body is fine
    m.opt.timestep = 1e-8
    with pytest.raises(ModelError, match=r"^MJCF file x.xml: timestep 1e-08 must be >= 1e-07 s$"):
        check_compiled(m, "MJCF file x.xml")


# ---- composition ----------------------------------------------------------------------------

def test_planar_model_defaults_and_field_comparison():
    root = planar_model("arm", 0.002, (0, -9.81, 0), "RK4")
    body = root.worldbody.add("body", name="link")
    body.add("joint", name="j")
    body.add("geom", type="capsule", fromto=[0, 0, 0, 1, 0, 0], size=[0.05], mass=1.0)
    text = to_text(root, "made by a test")
    assert text.startswith("<!-- made by a test -->\n<mujoco model=\"arm\">")
    m = mujoco.MjModel.from_xml_string(text)
    assert m.opt.timestep == 0.002 and list(m.opt.gravity) == [0, -9.81, 0]
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    assert m.jnt_type[0] == mujoco.mjtJoint.mjJNT_HINGE and list(m.jnt_axis[0]) == [0, 0, 1]
    assert m.jnt_limited[0] == 0 and m.geom_contype[0] == 0 and m.geom_conaffinity[0] == 0
    assert field_mismatches(m, mujoco.MjModel.from_xml_string(text)) == []
    heavier = mujoco.MjModel.from_xml_string(text.replace('mass="1.0"', 'mass="1.5"')
                                             .replace('mass="1"', 'mass="1.5"'))
    assert "body_mass" in field_mismatches(m, heavier)
    other = mujoco.MjModel.from_xml_string(to_text(planar_model("arm", 0.001, (0, 0, 0), "Euler")
                                                   , "x"))
    mism = field_mismatches(m, other)
    assert {"opt.timestep", "opt.gravity", "opt.integrator", "body_parentid"} <= set(mism)
    nearly = mujoco.MjModel.from_xml_string(text)
    nearly.body_mass[1] *= 1 + 1e-12
    assert field_mismatches(m, nearly) == [] and field_mismatches(m, nearly, rtol=1e-14) != []


# ---- the ODE plant's arguments, one by one --------------------------------------------------

def test_rk4_stages_are_evaluated_at_their_times():
    """x' = t^3 is integrated exactly by RK4 only with the stages at t, t + h/2 (twice), t + h:
    x(T) = T^4 / 4 for any step."""
    plant = OdePlant(scalar_spec(0), lambda t, x, u, w: np.array([t ** 3]),
                     lambda t, x, u: x, [0.0], 0.05)
    plant.advance(np.zeros(1), Zero(()), 0.2)
    assert plant.state[0] == pytest.approx(0.2 ** 4 / 4, rel=1e-12)


def test_the_output_map_gets_time_state_and_the_held_input():
    seen = []
    out = lambda t, x, u: (seen.append((t, x.copy(), u.copy())), [1, 2])[1]  # noqa: E731
    plant = OdePlant(scalar_spec(0), lambda t, x, u, w: np.zeros(1), out, [3], 0.1)
    y = plant.measure()                                          # before any advance
    assert y.dtype == np.float64 and y.tolist() == [1.0, 2.0]
    assert plant.state.dtype == np.float64                      # an integer x0 is a float state
    assert seen[0][0] == 0.0 and seen[0][2].tolist() == [0.0]
    plant.advance(np.array([0.5]), Zero(()), 0.1)
    plant.measure()
    assert seen[-1][0] == pytest.approx(0.1) and seen[-1][2].tolist() == [0.5]
    assert (plant.rtol, plant.atol) == (1e-8, 1e-10)
    OdePlant(scalar_spec(0), lambda t, x, u, w: x, out, [0.0], MIN_TIMESTEP)   # the bound itself


def test_truth_gets_the_arrays_it_is_given():
    got = {}

    def truth(t, X, U, W):
        got.update(t=t, X=X, U=U, W=W)
        return {"k": t}
    for plant in (OdePlant(scalar_spec(0), lambda t, x, u, w: x, lambda t, x, u: x, [0.0], 0.1,
                           truth=truth),
                  DiscretePlant(scalar_spec(0), lambda k, x, u, w: x, lambda k, x: x, [0.0], 0.1,
                                truth=truth)):
        args = [np.full(2, v) for v in (1.0, 2.0, 3.0, 4.0)]
        assert plant.truth(*args) == {"k": args[0]}
        assert [got[k][0] for k in "tXUW"] == [1.0, 2.0, 3.0, 4.0]


def test_the_stiff_solver_gets_its_method_tolerances_step_time_and_w(monkeypatch):
    from obs_mujoco.plants import ode
    calls = []
    real = ode.solve_ivp

    def spy(f, span, x0, **kw):
        calls.append(kw)
        return real(f, span, x0, **kw)
    monkeypatch.setattr(ode, "solve_ivp", spy)
    plant = OdePlant(scalar_spec(), lambda t, x, u, w: np.array([t + w[0] - x[0]]),
                     lambda t, x, u: x, [0.0], 0.02, method="Radau", rtol=1e-9, atol=1e-11)
    plant.advance(np.zeros(1), lambda t: np.array([2 * t]), 0.1)
    assert calls[0] == {"method": "Radau", "rtol": 1e-9, "atol": 1e-11, "max_step": 0.02}
    # x' = 3t - x, x(0) = 0: x = 3 (t - 1 + e^-t)
    assert plant.state[0] == pytest.approx(3 * (0.1 - 1 + math.exp(-0.1)), rel=1e-7)
    unbounded = OdePlant(scalar_spec(), lambda t, x, u, w: -x, lambda t, x, u: x, [1.0],
                         math.inf, method="LSODA")
    unbounded.advance(np.zeros(1), lambda t: np.zeros(1), 0.1)
    assert calls[-1]["max_step"] == math.inf
    measured = OdePlant(scalar_spec(), lambda t, x, u, w: -x, lambda t, x, u: u.copy(), [1.0],
                        0.1, method="BDF")
    measured.advance(np.array([0.7]), lambda t: np.zeros(1), 0.1)
    assert measured.measure().tolist() == [0.7]                 # the held input after a period


def test_compiled_rhs_without_renormalisation_and_its_held_input():
    params = np.array([3.0])
    x0 = np.array([1.0, 0.0, 0.0, 0.0])
    plant = OdePlant(QUAT_SPEC, CompiledRhs(_spin, params), lambda t, x, u: np.r_[x[:3], u],
                     x0, 0.05)
    plant.advance(np.array([47.0]), Zero(()), 1.0)
    assert abs(np.linalg.norm(plant.state) - 1.0) > 1e-6          # not renormalised
    assert plant.measure()[3] == 47.0
    assert plant.time == pytest.approx(1.0)


def test_error_messages_name_the_integration_step_and_the_inputs():
    plant = OdePlant(scalar_spec(0), lambda t, x, u, w: x, lambda t, x, u: x, [0.0], 0.004)
    with pytest.raises(ModelError, match=r"^integration step=0.004 does not divide the control "
                                         r"period Ts=0.01"):
        plant.advance(np.zeros(1), Zero(()), 0.01)
    two = PlantSpec(SignalGroup.of(("u1", "u2"), "1"), SignalGroup.of((), "1"),
                    SignalGroup.of(("y",), "1"), SignalGroup.of(("x",), "1"))
    p2 = OdePlant(two, lambda t, x, u, w: x, lambda t, x, u: x, [0.0], 0.01)
    with pytest.raises(ModelError, match=r"^input has shape \(1,\), plant expects \(2,\) for "
                                         r"u1, u2$"):
        p2.advance(np.zeros(1), Zero(()), 0.01)
    p2.advance([1, 2], Zero(()), 0.01)                           # an integer list is accepted
    assert p2._u.dtype == np.float64


def test_discrete_plant_values_are_floats():
    plant = DiscretePlant(scalar_spec(0), lambda k, x, u, w: [int(k) + 1],
                          lambda k, x: [int(x[0])], [2], 0.5)
    assert plant.state.dtype == np.float64 and plant.measure().dtype == np.float64
    plant.advance(np.zeros(1), Zero(()), 0.5)
    assert plant.state.dtype == np.float64 and plant.state.tolist() == [1.0]
    long = DiscretePlant(scalar_spec(0), lambda k, x, u, w: x, lambda k, x: x, [0.0], 1000.0)
    long.advance(np.zeros(1), Zero(()), 1000.0 + 1e-10)         # 1e-13 relative: rounding
    with pytest.raises(ModelError, match="is stepped with"):
        long.advance(np.zeros(1), Zero(()), 1000.0 + 1e-6)       # 1e-9 relative: refused
