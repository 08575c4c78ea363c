"""Chapter 9: geometry and model (checks 1-3), the UIO bank (4-5), the nominal FDI patterns
(6-7), the detector and isolation logic, and the Monte Carlo study (8-11, slow)."""
import numpy as np
import pytest
from scipy.optimize import linprog

from obs_mujoco import Scenario
from obs_mujoco.chapters.ch09_mars_rendezvous_fdi import claims, design, fdi
from obs_mujoco.chapters.ch09_mars_rendezvous_fdi.model import (DT, SETS, Chaser, chaser_rhs,
                                                                linear_model)
from obs_mujoco.errors import ScenarioError
from obs_mujoco.plants.rk4 import rk4_stepper
from obs_mujoco.run import Run
from obs_mujoco.synthesis.uio import hinf_uio
from tests.shared import shared_run

P = Chaser()


def test_geometry_1() -> None:
    g = claims.geometry()
    for key in ("MT1+MT4", "MT2+MT3", "S1 forces") + tuple(f"S{i} force sum" for i in range(2, 6)):
        assert g[key] < 1e-12, key
    for name, angle in (("S2", 6.03), ("S3", 6.03), ("S4", 9.73), ("S5", 9.73)):
        assert abs(g[f"{name} moment angle"] - angle) < 0.05
    M = P.thrust_matrix()
    for axis in np.vstack([np.eye(6), -np.eye(6)]):   # M u = ±e_i with 0 <= u
        res = linprog(np.zeros(12), A_eq=M, b_eq=axis, bounds=[(0, None)] * 12)
        assert res.status == 0, axis


def test_linear_model_2() -> None:
    A, B, C = linear_model(P)
    eig = np.linalg.eigvals(A)
    zero = np.abs(eig) < 1e-9
    assert zero.sum() == 3 and np.all(eig[~zero].real < -1e-3)
    assert np.allclose(P.J_eq, [[8788, -40, 327], [-40, 2722.5, 30], [327, 30, 7805]])
    assert P.m_eq == 2620 and C.shape == (3, 31) and B.shape == (31, 6)


def test_open_loop_truth_3() -> None:
    steps = rk4_stepper(chaser_rhs)
    x = np.zeros(34)
    x[:3] = 1e-3
    params, u = P.parameters(), np.zeros(12)
    norms, worst = [], 0.0
    for k in range(200):               # 200 s in 1 s chunks of 100 RK4 steps
        x = steps(k * 1.0, x, u, params, DT, 100)
        norms.append(np.linalg.norm(x[:3]))
        worst = max(worst, np.abs(x[3:31]).max())
    assert 1.7e-3 <= min(norms) and max(norms) <= 1.8e-3
    assert worst < 1e-4


#: an independent implementation of the same construction: E_d, E_w columns and beta per set
INDEPENDENT = {"S1": (2, 3, 3.1971), "S2": (1, 4, 0.7704), "S3": (1, 4, 0.7704),
               "S4": (1, 4, 0.5501), "S5": (1, 4, 0.5501), "S14": (1, 4, 2.2607),
               "S23": (1, 4, 2.2607)}


def test_the_signature_grid_moves_B_and_M_with_the_com_and_agrees_with_an_independent_build():
    """Each CoM point's columns are B(c) M(c)[:, S] (the tanks' lever arms move with c too): the
    grid spans five directions, E_w has 3 columns for S1 and 4 for the pairs, and the betas
    agree with the independent implementation to 0.5 %."""
    from dataclasses import replace
    from obs_mujoco.chapters.ch09_mars_rendezvous_fdi.model import linear_model
    G = design.signature_grid(P, "S2")
    shifted = replace(P, com=P.com + np.array([0.0, design.COM_GRID, 0.0]))
    expected = linear_model(shifted)[1] @ shifted.thrust_matrix()[:, [4, 11]]
    np.testing.assert_allclose(G[:, 6:8], expected, rtol=0, atol=1e-15)   # the +y point
    members = {m.name: m.design for m in design.bank()}
    for name, (n_d, n_w, beta) in INDEPENDENT.items():
        E_d, E_w = design.set_directions(P, name)
        assert (E_d.shape[1], E_w.shape[1]) == (n_d, n_w), name
        assert np.linalg.matrix_rank(design.signature_grid(P, name), tol=1e-12) == 5, name
        assert abs(members[name].beta - beta) <= 5e-3 * beta, name


def test_uio_bank_4() -> None:
    members = {m.name: m.design for m in design.bank()}
    assert set(members) == set(SETS)
    for name, u in members.items():
        E_d, _ = design.set_directions(P, name)
        assert u.certificate.status == "optimal"
        assert np.abs(u.P @ E_d).max() < 1e-10            # checked here, not by the solver
        ev = np.linalg.eigvals(u.N).real
        assert ev.min() >= -20 and ev.max() <= -1e-3
        assert 0 < u.beta < 10
    beta = {k: v.beta for k, v in members.items()}
    for a, b in (("S2", "S3"), ("S4", "S5"), ("S14", "S23")):
        assert abs(beta[a] - beta[b]) < 1e-3 * beta[a]
    assert max(beta, key=beta.get) == "S1"


def test_uio_error_dynamics_decouple_the_set() -> None:
    """P A - N P - L1 C = 0 and P E_d = 0: the error ε = P x - z obeys ε' = N ε + P E_w w."""
    A, _, C = linear_model(P)
    u = {m.name: m.design for m in design.bank()}["S4"]
    assert np.abs(u.P @ A - u.N @ u.P - u.L1 @ C).max() < 1e-8 * np.abs(A).max()


@pytest.mark.slow
def test_one_set_recomputed_from_scratch_matches_the_cache() -> None:
    A, _, C = linear_model(P)
    E_d, E_w = design.set_directions(P, "S4")
    fresh = hinf_uio(A, C, E_d, E_w, design.ALPHA, design.ALPHA_MAX)
    cached = {m.name: m.design for m in design.bank()}["S4"]
    assert abs(fresh.beta - cached.beta) < 1e-3 * cached.beta


@pytest.mark.slow
def test_pade_augmented_is_infeasible_5() -> None:
    """With this project's speed limit and without one (the book's Theorem 2 has none)."""
    assert claims.pade_attempt() in ("infeasible", "infeasible_inaccurate")
    assert claims.pade_attempt(None) in ("infeasible", "infeasible_inaccurate")


def test_theorem2_printed_condition_is_not_reproduced() -> None:
    from obs_mujoco.claims import claims_of
    c = {c.id: c for c in claims_of("ch09")}["thm2"]
    assert c.status(c.check({})) == "not reproduced"


def test_fault_free_residuals_6() -> None:
    run = shared_run(claims.NOMINAL)
    late = run.t > 10
    for n in SETS:
        assert run[f"signals/uio.norm_{n}"][late].max() < 1e-5, n
    assert run.meta["metrics"]["scenario"]["false_alarm"] == 0.0


def test_nominal_isolation_patterns_7() -> None:
    runs = {f"{k} {kind}": shared_run(sc) for (k, kind), sc in claims.FAULTS.items()}
    r = claims.pattern(runs)
    for key, bound in claims.PATTERN_BOUNDS.items():
        assert r[key] < bound, key
    assert r["5 open: S2 / min other"] < 2e-3      # three orders, as the grid's five directions give
    for key, run in runs.items():      # and every nominal fault is isolated to its set
        m = run.meta["metrics"]["scenario"]
        assert m["detected"] == 1.0 and m["correct"] == 1.0, key
        assert 0.06 - 1e-9 <= m["isolation_time"] <= 0.35 + 1e-9, key   # README: 0.06-0.35 s


def _fake_run(t: np.ndarray, glr: np.ndarray, norms: dict[str, np.ndarray]) -> Run:
    signals = {"detector.glr": glr}
    for n, e in norms.items():
        signals[f"uio.e_{n}"] = np.column_stack([e, np.zeros_like(e), np.zeros_like(e)])
    return Run(t, {"signals": signals}, {}, {})


def test_alarm_and_isolation_logic() -> None:
    t = np.arange(0, 60, 0.01)
    glr = np.where(t >= 40.0, 100.0, 1.0)
    glr[t < 20] = 1e9                     # not armed before 20 s
    norms = {n: np.where(t >= 40, 1e-2, 1e-6) for n in SETS}
    norms["S4"] = np.where(t >= 40, 1e-4, 1e-6)
    run = _fake_run(t, glr, norms)
    assert fdi.alarm_time(run, 50.0) == pytest.approx(40.0)
    assert fdi.alarm_time(run, 200.0) is None
    iso = fdi.isolate(run, 40.0, 39.9)
    assert iso.decision == "S4" and iso.time == pytest.approx(0.1)
    assert iso.J["S4"] < 0.02 * iso.J["S2"]
    assert fdi.correct_sets(7) == ("S4",) and fdi.correct_sets(1) == ("S14",)


def test_thruster_setting_is_checked() -> None:
    with pytest.raises(ScenarioError, match="1-12"):
        Scenario.make("ch09.fault", settings={"thruster": 13}).build()


@pytest.mark.slow
def test_monte_carlo_8_to_11(tmp_path) -> None:
    from obs_mujoco.chapters.ch09_mars_rendezvous_fdi.monte_carlo import fdi_table, run_monte_carlo
    mc = run_monte_carlo(tmp_path)
    assert mc.threshold == pytest.approx(1.5 * mc.calibration["scenario.glr_max"].max())
    t = fdi_table(mc.faults)
    assert t["false_alarms"].sum() == 0                                     # 8
    o = t.loc["stuck_open"]                                                 # 9
    assert o["detected"] == o["runs"] == o["isolated_correctly"] == 24
    assert o["delay_median_s"] < 0.5 and o["isolation_median_s"] < 1 and o["isolation_max_s"] < 3
    c = t.loc["stuck_closed"]                                               # 10
    assert c["effective"] > 0 and c["detected_10s"] >= 0.6 * c["effective"]
    assert c["delay_median_s"] < 5 and c["isolated_correctly"] >= 0.5 * c["detected"]
    assert t.loc["loss", "runs"] == 24                                      # 11, reported
    assert "## Detection and isolation" in (tmp_path / "faults" / "report.md").read_text()


def test_property1_pairs_on_the_attitude_model_without_the_pade_states():
    """The Padé filter multiplies every channel by the same scalar (2/τ0 - s)/(2/τ0 + s), so the
    rank of two fault signatures is that of C (sI - A)⁻¹ [B M_i, B M_j] of (9.32): S14, S23 rank
    1, the S2-S5 pairs rank 2 (isolable in principle), as the ledger's Padé-model ratios say."""
    p = Chaser()
    A, B, C = linear_model(p)
    BM = B @ p.thrust_matrix()
    w = claims.FREQUENCIES[10]
    ratios = claims.signature_ratios()
    for i, j in claims.NOT_ISOLABLE:
        G = C @ np.linalg.solve(1j * w * np.eye(A.shape[0]) - A, BM[:, [i - 1, j - 1]])
        sv = np.linalg.svd(G, compute_uv=False)
        assert sv[1] / sv[0] == pytest.approx(ratios[(i, j)][10], rel=1e-6, abs=1e-14)
        assert (sv[1] / sv[0] < 1e-12) == ((i, j) in ((1, 4), (2, 3)))
    assert not claims.check_property1({}).holds
