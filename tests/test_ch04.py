"""Chapter 4 acceptance checks 1-14 (obs_mujoco/chapters/ch04_anaerobic_digestion/README.md#checks)
and the stiff ODE plant option they run on."""
from functools import lru_cache
from itertools import product

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from obs_mujoco import Scenario, run_scenario
from obs_mujoco.chapters.ch04_anaerobic_digestion.model import (AM2, BOX_OBS, BOX_SF, C_OUT,
                                                                 L0_BOOK, L1_BOOK, RHO_MAX,
                                                                 RHO_MIN, UD, X0, XD)
from obs_mujoco.chapters.ch04_anaerobic_digestion.scenarios import dmvt_model, theorem1, theorem2
from obs_mujoco.errors import ModelError, SynthesisInfeasible
from obs_mujoco.plants import OdePlant, PlantSpec, SignalGroup
from obs_mujoco.synthesis import dmvt

P = AM2()
STATES = [f"x{i}" for i in range(1, 7)]


@lru_cache(maxsize=None)
def run(name: str) -> object:
    return run_scenario(Scenario(name))


def X(r):  # noqa: ANN001, ANN201
    return r.stack("state", STATES)


def rel_tracking(r):  # noqa: ANN001, ANN201
    return np.max(np.abs(X(r) - XD) / XD, axis=1)


def at(r, t):  # noqa: ANN001, ANN201
    return int(np.argmin(np.abs(r.t - t)))


def test_the_stiff_option_integrates_between_samples_with_the_input_held():
    spec = PlantSpec(u=SignalGroup.of(("u",), "1"), w=SignalGroup.of((), ""),
                     y=SignalGroup.of(("x",), "1"), state=SignalGroup.of(("x",), "1"))
    plant = OdePlant(spec, lambda t, x, u, w: -50 * x + u, lambda t, x, u: x.copy(),
                     np.array([1.0]), np.inf, method="LSODA")
    plant.advance(np.array([5.0]), lambda t: np.zeros(0), 0.1)
    exact = 0.1 + 0.9 * np.exp(-5.0)          # x' = -50 x + 5 from 1 over 0.1 s
    assert plant.state[0] == pytest.approx(exact, rel=1e-7)
    with pytest.raises(ModelError, match="method 'euler' is not one of rk4, LSODA"):
        OdePlant(spec, lambda *a: 0, lambda *a: 0, np.zeros(1), 0.1, method="euler")


def test_1_3_model():
    assert np.max(np.abs(P.rhs(0, XD, UD, None))) <= 0.01
    assert P.gas(XD)[2] == pytest.approx(0.205, abs=0.002)
    for mu in (P.mu1(XD[0]), P.mu2(XD[2])):
        assert mu == pytest.approx(P.alpha * UD.sum(), abs=1e-4)
    for u, check in ((np.array([UD[0], 0.0]), "uncontrolled"), (UD, "ud")):
        end = solve_ivp(lambda t, x: P.rhs(t, x, u, None), (0, 400), X0, method="LSODA",
                        rtol=1e-9, atol=1e-11).y[:, -1]
        if check == "uncontrolled":
            assert end[5] == pytest.approx(200.0, rel=1e-6)
            assert P.gas(end)[2] == pytest.approx(0.300, abs=0.003)
        else:
            assert np.max(np.abs(end - XD) / XD) < 0.0015


def test_4_6_state_feedback_with_the_book_gain():
    r = run("ch04.s1")
    u1, u2 = r["u/u1"], r["u/u2"]
    assert u1[0] == pytest.approx(0.527, abs=0.002) and u2[0] == pytest.approx(0.034, abs=0.002)
    assert 0.496 <= u1.min() and u1.max() <= 0.528 and 0.033 <= u2.min() and u2.max() <= 0.0437
    x = X(r)
    assert 2.9 <= x[:, 0].max() <= 3.05 and 0.8 <= r.t[x[:, 0].argmax()] <= 1.6
    assert 16 <= x[:, 2].max() <= 18
    assert 70 <= x[r.t < 0.5, 4].min() <= 80
    rel = rel_tracking(r)
    assert rel[r.t >= 25].max() <= 0.01 and rel[-1] <= 0.002
    assert r["signals/truth.quality"][-1] == pytest.approx(0.205, abs=0.002)
    assert run("ch04.s1u")["signals/truth.quality"][-1] == pytest.approx(0.300, abs=0.003)


def test_7_9_parallel_observer_based_design():
    r = run("ch04.s2")
    assert r["u/u1"][0] == pytest.approx(0.5555, abs=0.002)
    assert r["u/u2"][0] == pytest.approx(0.0260, abs=0.002)
    assert r["u/u1"].max() <= 0.56 and r["u/u2"].min() >= 0.025
    err = np.abs(X(r) - r["signals/obs.x_hat"])
    assert err[at(r, 10)].max() <= 0.5 and err[at(r, 20)].max() <= 0.01
    assert np.max(err[r.t >= 15] / np.abs(X(r)[r.t >= 15])) < 0.01
    assert rel_tracking(r)[r.t >= 25].max() <= 0.01
    # 9: the error system linearised at xd with rho frozen at 0.1
    phi = P.phi(*XD[:4])
    A = RHO_MIN * P.A1 - (L0_BOOK + RHO_MIN * L1_BOOK) @ C_OUT
    for k, (i, j) in enumerate(((0, 0), (0, 1), (1, 2), (1, 3))):
        A += phi[k] * np.outer(P.G[:, i], np.eye(6)[j])
    assert np.linalg.eigvals(A).real.max() <= -0.06


def test_10_simultaneous_gain_needs_more_effort():
    s2, s3 = run("ch04.s2"), run("ch04.s3")
    assert s3["u/u1"][0] == pytest.approx(0.635, abs=0.003)
    assert s3["u/u2"][0] == pytest.approx(0.057, abs=0.003)
    assert 3.4 <= X(s3)[:, 0].max() <= 3.7 and 23 <= X(s3)[:, 2].max() <= 26
    assert X(s3)[:, 0].max() > X(s2)[:, 0].max() and X(s3)[:, 2].max() > X(s2)[:, 2].max()


def test_11_theorem1():
    K, cert = theorem1(P)
    assert cert.status == "optimal" and cert.margin >= -1e-7
    assert 0.03 <= K[0, 3] <= 0.1 and np.all(np.abs(np.delete(K[0], 3)) < 0.01)
    assert cert.eigenvalues.real.max() < 0            # every (rho, phi) vertex closed loop
    rel = rel_tracking(run("ch04.s1s"))
    r = run("ch04.s1s")
    assert rel[r.t >= 25].max() <= 0.01 and rel[-1] <= 0.002


def test_12_observer_lmi():
    (L0, L1), cert = theorem2(P)
    assert cert.eigenvalues.shape == (32, 6)          # 2 rho x 16 phi vertices
    assert cert.eigenvalues.real.max() <= -0.03
    r = run("ch04.s2s")
    err = np.abs(X(r) - r["signals/obs.x_hat"])
    assert err[at(r, 10)].max() <= 0.5 and err[at(r, 20)].max() <= 0.02
    assert np.max(err[r.t >= 18] / np.abs(X(r)[r.t >= 18])) < 0.01
    assert rel_tracking(r)[r.t >= 25].max() <= 0.01


def test_13_observer_lmi_beyond_the_attainable_decay_is_infeasible():
    with pytest.raises(SynthesisInfeasible, match="infeasible"):
        dmvt.observer(dmvt_model(P), P.phi_bounds(BOX_OBS)[1], (RHO_MIN, RHO_MAX), 0.19)


def test_14_theorem3_runs_verifies_and_reports():
    lo, hi = P.phi_bounds(BOX_SF)
    (K, L0, L1), cert = dmvt.simultaneous(dmvt_model(P), lo, hi, P.phi_bounds(BOX_OBS)[1],
                                          (RHO_MIN, RHO_MAX), 1e6, 10.0)
    assert cert.margin >= -1e-7 and cert.eigenvalues.real.max() < 0
    assert np.abs(L0).max() < 1e-3 and np.abs(L1).max() > 100


def test_a_solvers_optimal_that_violates_the_lmi_is_rejected():
    """Unscaled, SCS reports success for a point that violates Theorem 1's LMI."""
    unscaled = dmvt.DMVTModel(*[getattr(dmvt_model(P), f) for f in
                                ("A0", "A1", "B", "G", "h", "owner", "C")], np.ones(6))
    lo, hi = P.phi_bounds(BOX_SF)
    with pytest.raises(SynthesisInfeasible, match="optimal.* but the LMI is violated"):
        dmvt.state_feedback(unscaled, lo, hi, (RHO_MIN, RHO_MAX), 1e6, solvers=("SCS",))


def test_the_book_levels_of_theorem1_are_not_attainable():
    lo, hi = P.phi_bounds(BOX_SF)
    with pytest.raises(SynthesisInfeasible):
        dmvt.state_feedback(dmvt_model(P), lo, hi, (RHO_MIN, RHO_MAX), 0.5)


def test_theorem3_at_the_printed_level_is_infeasible_and_each_level_is_tried_on_its_theorem():
    from obs_mujoco.chapters.ch04_anaerobic_digestion import claims
    lo, hi = P.phi_bounds(BOX_SF)
    with pytest.raises(SynthesisInfeasible):
        dmvt.simultaneous(dmvt_model(P), lo, hi, P.phi_bounds(BOX_OBS)[1], (RHO_MIN, RHO_MAX),
                          0.48, 10.0)
    tried = claims.mu_attempts()
    assert {mu for (t, mu) in tried if t.startswith("Theorem 3")} == {0.48}
    assert tried[("Theorem 1 (4.28)", 1e6)] == "verified"


def test_the_printed_parallel_gains_satisfy_theorem2_and_zero_gains_do_not():
    phi_hi = P.phi_bounds(BOX_OBS)[1]
    (L0, L1), cert = dmvt.observer(dmvt_model(P), phi_hi, (RHO_MIN, RHO_MAX), 0.06,
                                   gains=(L0_BOOK, L1_BOOK))
    assert np.abs(L0 - L0_BOOK).max() < 1e-9 * np.abs(L0_BOOK).max()
    # independently: every (rho, phi) vertex error system decays at least at beta / 2
    worst = max(np.linalg.eigvals(dmvt_model(P).A(rho, np.array(phi))
                                  - (L0_BOOK + rho * L1_BOOK) @ C_OUT).real.max()
                for rho in (RHO_MIN, RHO_MAX) for phi in product(*zip(0 * phi_hi, phi_hi)))
    assert worst <= -0.03 and cert.eigenvalues.real.max() == pytest.approx(worst)
    zero = np.zeros_like(L0_BOOK)
    with pytest.raises(SynthesisInfeasible):
        dmvt.observer(dmvt_model(P), phi_hi, (RHO_MIN, RHO_MAX), 0.06, gains=(zero, zero))


def test_observer_reads_only_the_measured_outputs():
    setup = Scenario("ch04.s2").build()
    assert setup.controller.reads == ("x1", "x3", "x6", "qc")
    assert setup.rig.plant.method == "LSODA"
