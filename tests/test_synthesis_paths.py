"""Every path of the LMI front end and the synthesis cache: a solver's "optimal" whose numbers
fail the check is rejected, solver errors fall through to the next solver, a clean
infeasibility stops the search, and cached results are verified before use."""
from __future__ import annotations

import json
from typing import Callable

import cvxpy as cp
import numpy as np
import pytest

from obs_mujoco.errors import ModelError, SynthesisInfeasible
from obs_mujoco.synthesis import cache, lmi
from obs_mujoco.synthesis.lmi import (decay_rate_state_feedback, polytopic_observer_gains, solve,
                                      sym, verify)
from shared import after_solve, zero_if

A_UNSTABLE = np.array([[0.0, 1.0], [2.0, -1.0]])
B_INPUT = np.array([[0.0], [1.0]])


def test_state_feedback_rejects_an_optimal_whose_gain_fails(monkeypatch):
    """Y zeroed after the solve: the solver said optimal but K = 0 leaves A unstable."""
    after_solve(monkeypatch, lmi, zero_if(lambda v: v.attributes["symmetric"]))
    with pytest.raises(SynthesisInfeasible, match=r"decay rate 1.0 state feedback.*optimal but "
                       r"the returned gain fails verification \(margin .*max Re\(eig\) 1\b"
                       r".*\(CLARABEL\)") as e:
        decay_rate_state_feedback(A_UNSTABLE, B_INPUT, 1.0)
    assert e.value.solver == "CLARABEL" and e.value.status.startswith("optimal but")


def test_state_feedback_rejects_a_gain_short_of_the_decay_rate(monkeypatch):
    """Y replaced by -P after the solve: K = -1 puts the pole at -1, short of alpha = 2."""
    A, B = np.array([[0.0]]), np.array([[1.0]])

    def half_gain(variables):
        P = next(v for v in variables if v.attributes["symmetric"])
        Y = next(v for v in variables if not v.attributes["symmetric"])
        Y.value = -P.value
    after_solve(monkeypatch, lmi, half_gain)
    with pytest.raises(SynthesisInfeasible, match=r"fails verification .*max Re\(eig\) -1\)"):
        decay_rate_state_feedback(A, B, 2.0)


def test_state_feedback_certificate_is_checked_independently():
    K, cert = decay_rate_state_feedback(A_UNSTABLE, B_INPUT, 1.5)
    P = cert.extra["P"]
    Acl = A_UNSTABLE + B_INPUT @ K
    assert np.linalg.eigvalsh(P).min() > 0
    lyap = Acl @ P + P @ Acl.T + 3.0 * P
    assert cert.margin == pytest.approx(min(np.linalg.eigvalsh(P).min(),
                                            -np.linalg.eigvalsh(lyap).max()), rel=1e-9)
    assert np.linalg.eigvals(Acl).real.max() < -1.5
    assert K.shape == (1, 2)


def test_state_feedback_rejects_a_lyapunov_matrix_that_does_not_certify_the_rate(monkeypatch):
    """P = I and K with poles at -3 (left of alpha = 2) but a large off-diagonal term: the
    inequality Acl P + P Acl^T + 2 alpha P < 0 fails at this P (max eigenvalue 7)."""
    Acl = np.array([[-3.0, 9.0], [0.0, -3.0]])

    def poles_left_of_the_rate_but_no_certificate(variables):
        P = next(v for v in variables if v.attributes["symmetric"])
        Y = next(v for v in variables if not v.attributes["symmetric"])
        P.value, Y.value = np.eye(2), Acl
    after_solve(monkeypatch, lmi, poles_left_of_the_rate_but_no_certificate)
    with pytest.raises(SynthesisInfeasible, match=r"fails verification \(margin -7,"):
        decay_rate_state_feedback(np.zeros((2, 2)), np.eye(2), 2.0)


def test_state_feedback_checks_its_matrices():
    with pytest.raises(ModelError, match=r"A must be square.*A \(2, 3\)"):
        decay_rate_state_feedback(np.zeros((2, 3)), np.zeros((2, 1)), 1.0)
    with pytest.raises(ModelError, match=r"B \(3, 1\)"):
        decay_rate_state_feedback(np.eye(2), np.zeros((3, 1)), 1.0)
    K, _ = decay_rate_state_feedback(np.array([[1.0]]), np.array([1.0]), 1.0)   # B a vector
    assert K.shape == (1, 1) and 1.0 + K[0, 0] < -1.0
    K, _ = decay_rate_state_feedback(2.0, 1.0, 0.5)                             # scalars
    assert 2.0 + K[0, 0] < -0.5


# ---- polytopic observer ---------------------------------------------------------------------

AS = [np.array([[0.0, 1.0], [-1.0, -0.2]]), np.array([[0.0, 1.0], [-3.0, 0.4]])]
C_OUT = np.array([[1.0, 0.0]])


def test_polytopic_observer_common_lyapunov_matrix_checked_independently():
    alpha = 0.8
    Ls, cert = polytopic_observer_gains(AS, C_OUT, alpha, name="two vertices")
    P = cert.extra["P"]
    assert np.linalg.eigvalsh(P).min() >= 1 - 1e-6
    for Ai, Li in zip(AS, Ls):
        F = Ai - Li @ C_OUT
        assert np.linalg.eigvalsh(F.T @ P + P @ F + 2 * alpha * P).max() < 0
        assert np.linalg.eigvals(F).real.max() < -alpha
    # any convex combination of the vertices decays at the same rate
    for lam in (0.25, 0.5, 0.9):
        F = lam * (AS[0] - Ls[0] @ C_OUT) + (1 - lam) * (AS[1] - Ls[1] @ C_OUT)
        assert np.linalg.eigvalsh(F.T @ P + P @ F + 2 * alpha * P).max() < 0
    assert cert.eigenvalues.shape == (2, 2) and cert.margin > 0
    tau = cert.extra["tau"]
    assert max(np.linalg.norm(P @ L, 2) for L in Ls) <= tau * (1 + 1e-6)


def test_polytopic_observer_rejects_an_optimal_whose_gains_fail(monkeypatch):
    after_solve(monkeypatch, lmi, zero_if(lambda v: v.shape != (2, 1)))
    with pytest.raises(SynthesisInfeasible, match=r"'vertices'.*optimal but the gains fail "
                                                  r"verification \(margin -.*\(CLARABEL\)$"):
        polytopic_observer_gains(AS, C_OUT, 0.8, name="vertices")


def test_polytopic_observer_on_a_scalar_plant_is_the_least_gain():
    """x' = a x, y = x: 2(aP - W) + 2 alpha P <= -1e-6, P >= 1, tau >= |W|, min tau: P = 1 and
    L = W = a + alpha + 5e-7."""
    a, alpha = -0.3, 0.6                     # W = 0.3 < 1: tau = |W|, not 1 + |W - 1|
    Ls, cert = polytopic_observer_gains([np.array([[a]])], np.array([[1.0]]), alpha)
    assert Ls[0][0, 0] == pytest.approx(a + alpha + 5e-7, abs=2e-7)
    assert cert.extra["tau"] == pytest.approx(a + alpha + 5e-7, abs=2e-7)
    # margin: min(P, -(2 F P + 2 alpha P)) with F = a - L = -alpha - 5e-7, P = 1: 1e-6
    assert cert.margin == pytest.approx(1e-6, rel=0.2)
    assert (cert.solver, cert.status) == ("CLARABEL", "optimal")
    with pytest.raises(SynthesisInfeasible, match="^synthesis 'polytopic observer' infeasible"):
        polytopic_observer_gains([np.diag([-1.0, 0.0])], np.array([[0.0, 1.0]]), 2.0)


def test_polytopic_observer_rejects_a_gain_short_of_the_rate(monkeypatch):
    """x' = 0 with L = 0.5 at P = 1: the error decays at 0.5, short of alpha = 1."""
    def half(variables):
        for v in variables:
            v.value = np.full(v.shape, 1.0 if v.attributes["symmetric"] else 0.5)
    after_solve(monkeypatch, lmi, half)
    with pytest.raises(SynthesisInfeasible, match=r"gains fail verification \(margin -1\)"):
        polytopic_observer_gains([np.zeros((1, 1))], np.array([[1.0]]), 1.0)


def test_polytopic_observer_infeasible_rate_names_the_problem():
    As = [np.diag([-1.0, 0.0])]       # the first state is unobservable and decays at rate 1
    with pytest.raises(SynthesisInfeasible, match="'slow mode' infeasible: solver status "
                                                  "infeasible"):
        polytopic_observer_gains(As, np.array([[0.0, 1.0]]), 2.0, name="slow mode")


# ---- verify and solve ---------------------------------------------------------------------

def test_verify_accepts_a_violation_equal_to_the_tolerance():
    assert verify("x", "CLARABEL", "optimal", [1e-7 * np.eye(2)], 1e-7) == 1e-7


def test_verify_returns_the_worst_eigenvalue_and_rejects_beyond_the_tolerance():
    ok = [np.diag([-1.0, -2.0]), np.array([[-1.0, 0.5], [0.5, -1.0]])]
    assert verify("p", "CLARABEL", "optimal", ok, 1e-9) == pytest.approx(-0.5)
    # only the symmetric part counts: a skew part changes nothing
    skew = np.array([[-1.0, 3.0], [-3.0, -1.0]])
    assert verify("p", "SCS", "optimal", [skew], 0.0) == pytest.approx(-1.0)
    assert verify("p", "SCS", "optimal", [np.diag([1e-7, -1.0])], 1e-6) == pytest.approx(1e-7)
    with pytest.raises(SynthesisInfeasible, match=r"synthesis 'p' infeasible: solver status "
                       r"optimal_inaccurate but the LMI is violated at the returned point "
                       r"\(max eigenvalue 0.002 > 1e-06\) \(SCS\)"):
        verify("p", "SCS", "optimal_inaccurate", [ok[0], np.diag([2e-3, -1.0])], 1e-6)
    with pytest.raises(SynthesisInfeasible):
        verify("p", "SCS", "optimal", [np.full((2, 2), np.nan)], 1.0)   # NaN never passes


def feasible_problem():
    x = cp.Variable()
    return cp.Problem(cp.Minimize(x), [x >= 1]), x


def test_solve_returns_the_first_solver_that_is_optimal():
    problem, x = feasible_problem()
    assert solve(problem, "p") == ("CLARABEL", "optimal")
    assert x.value == pytest.approx(1.0, abs=1e-6)
    problem, _ = feasible_problem()
    assert solve(problem, "p", ("SCS",)) == ("SCS", "optimal")


def test_solve_falls_through_solver_errors_and_reports_the_last():
    problem, _ = feasible_problem()
    assert solve(problem, "p", ("NO_SUCH", "CLARABEL")) == ("CLARABEL", "optimal")
    with pytest.raises(SynthesisInfeasible, match=r"'p' infeasible: solver status solver "
                       r"error: The solver ALSO_MISSING is not installed. \(ALSO_MISSING\)"
                       ) as e:
        solve(feasible_problem()[0], "p", ("NO_SUCH", "ALSO_MISSING"))
    assert e.value.solver == "ALSO_MISSING"


def test_solve_stops_at_a_clean_infeasibility_or_unboundedness(monkeypatch):
    x = cp.Variable()
    calls = []
    real = cp.Problem.solve

    def counting(self, *a, **kw):
        calls.append(kw.get("solver"))
        return real(self, *a, **kw)
    monkeypatch.setattr(cp.Problem, "solve", counting)
    with pytest.raises(SynthesisInfeasible, match="status infeasible \\(CLARABEL\\)"):
        solve(cp.Problem(cp.Minimize(x), [x >= 1, x <= 0]), "p")
    assert calls == ["CLARABEL"]                      # SCS is not asked again
    calls.clear()
    with pytest.raises(SynthesisInfeasible, match="status unbounded"):
        solve(cp.Problem(cp.Minimize(x)), "p")
    assert calls == ["CLARABEL"]


def test_solve_tries_the_fallback_after_an_inaccurate_or_unknown_status(monkeypatch):
    statuses = iter(["user_limit", "optimal_inaccurate"])

    def fake_solve(self, solver=None, **options):
        self._status = next(statuses)
    monkeypatch.setattr(cp.Problem, "solve", fake_solve)
    monkeypatch.setattr(cp.Problem, "status", property(lambda self: self._status))
    assert solve(feasible_problem()[0], "p") == ("SCS", "optimal_inaccurate")


def test_sym_is_the_symmetric_part():
    X = cp.Parameter((2, 2), value=np.array([[1.0, 4.0], [0.0, 3.0]]))
    np.testing.assert_array_equal(sym(X).value, [[1.0, 2.0], [2.0, 3.0]])


# ---- the synthesis cache ------------------------------------------------------------------

def test_cache_round_trip_verifies_before_use_and_recomputes_a_damaged_file(tmp_path,
                                                                          monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setattr(cache, "SHIPPED", tmp_path / "shipped")
    inputs = {"A": np.eye(2), "alpha": 0.5}
    result = {"K": np.array([[1.0, 2.0]]), "poles": np.array([-1 + 2j, -1 - 2j]),
              "n": np.int64(3), "ok": np.bool_(True), "list": [np.float32(0.5), (1, 2)]}
    computed = []

    def compute():
        computed.append(1)
        return result
    first = cache.cached("design", inputs, compute, lambda r: True)
    assert computed == [1] and first is result
    path = cache.cache_dir() / f"{cache.key('design', inputs)}.json"
    assert path.is_file() and path.parent == tmp_path / "obs_mujoco" / "synthesis"
    assert not list(path.parent.glob(".*partial"))
    again = cache.cached("design", inputs, compute, lambda r: True)
    assert computed == [1]
    np.testing.assert_array_equal(again["K"], result["K"])
    assert again["K"].dtype == np.float64
    np.testing.assert_array_equal(again["poles"], result["poles"])
    assert again["n"] == 3 and again["ok"] is True and again["list"] == [0.5, [1, 2]]
    # a result that fails its check is recomputed, and so is a damaged file
    cache.cached("design", inputs, compute, lambda r: False)
    assert computed == [1, 1]
    path.write_text("{not json")
    cache.cached("design", inputs, compute, lambda r: True)
    assert computed == [1, 1, 1]
    stored = json.loads(path.read_text())
    assert stored["result"]["K"] == {"array": [[1.0, 2.0]], "dtype": "float64"}
    assert stored["key"] == path.stem and stored["sha256"] == cache.content_hash(stored["result"])


def test_cache_key_depends_on_name_and_every_input(tmp_path, monkeypatch):
    k = cache.key("d", {"A": np.eye(2), "b": 1})
    assert k.startswith("d_") and len(k) == 2 + 20
    assert k == cache.key("d", {"b": 1, "A": np.eye(2)})          # order does not matter
    assert k != cache.key("e", {"A": np.eye(2), "b": 1})
    assert k != cache.key("d", {"A": 2 * np.eye(2), "b": 1})
    assert k != cache.key("d", {"A": np.eye(2, dtype=np.float32), "b": 1})


def test_a_shipped_result_seeds_an_empty_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "user"))
    monkeypatch.setattr(cache, "SHIPPED", tmp_path / "shipped")
    inputs = {"x": 1}
    (tmp_path / "shipped").mkdir()
    k = cache.key('s', inputs)
    (tmp_path / "shipped" / f"{k}.json").write_text(
        json.dumps(cache.document(k, {"g": np.array([1.0])})))
    got = cache.cached("s", inputs, lambda: pytest.fail("computed"), lambda r: True)
    np.testing.assert_array_equal(got["g"], [1.0])
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert cache.cache_dir() == tmp_path / "home" / ".cache" / "obs_mujoco" / "synthesis"


def test_cache_restores_each_dtype(tmp_path, monkeypatch):
    """float32, int32 and bool arrays come back with their dtype; complex ones as complex."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    value = {"f": np.array([1.5, 2.0], dtype=np.float32), "i": np.array([3, 4], dtype=np.int32),
             "b": np.array([True, False]), "c": np.array([1 + 2j, -1j])}
    cache.cached("dtypes", {"x": 1}, lambda: value, lambda r: True)
    back = cache.cached("dtypes", {"x": 1}, lambda: pytest.fail("recomputed"), lambda r: True)
    for k, v in value.items():
        assert back[k].dtype == v.dtype and np.array_equal(back[k], v), k


def test_a_damaged_user_file_falls_back_to_the_shipped_one(tmp_path, monkeypatch):
    """The user's copy is unreadable: the shipped seed is read (not recomputed), and the result
    read is what ``verify`` is given."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "user"))
    shipped = tmp_path / "shipped"
    shipped.mkdir()
    monkeypatch.setattr(cache, "SHIPPED", shipped)
    k = cache.key("seeded", {"x": 2})
    (shipped / f"{k}.json").write_text(json.dumps(cache.document(k, {"gain": 7.0})))
    cache.cache_dir().mkdir(parents=True)
    (cache.cache_dir() / f"{k}.json").write_text("{not json")
    seen = []
    result = cache.cached("seeded", {"x": 2}, lambda: pytest.fail("recomputed"),
                          lambda r: seen.append(r) or r["gain"] == 7.0)
    assert result == {"gain": 7.0} and seen == [{"gain": 7.0}]


def fixed_point(values: dict) -> Callable[[list], None]:
    """A ``change`` for :func:`after_solve`: every variable set to the value for its shape
    (symmetric ones under the key "sym")."""
    def change(variables):
        for v in variables:
            v.value = np.full(v.shape, values["sym" if v.attributes["symmetric"] else v.shape])
    return change


def test_a_margin_of_exactly_zero_is_rejected(monkeypatch):
    """P = 1 and a gain that puts the pole exactly at -alpha: the Lyapunov inequality holds with
    equality (margin -0.0), which is no certificate."""
    after_solve(monkeypatch, lmi, fixed_point({"sym": 1.0, (1, 1): -1.0}))
    with pytest.raises(SynthesisInfeasible, match=r"fails verification \(margin -0,"):
        decay_rate_state_feedback(np.zeros((1, 1)), np.ones((1, 1)), 1.0)
    monkeypatch.undo()
    after_solve(monkeypatch, lmi, fixed_point({"sym": 1.0, (1, 1): 1.0, (): 1.0}))
    with pytest.raises(SynthesisInfeasible, match=r"gains fail verification \(margin -0\)"):
        polytopic_observer_gains([np.zeros((1, 1))], np.array([[1.0]]), 1.0)


def test_a_relative_verification_scales_by_the_largest_entry():
    """λmax = 1e-4 of a matrix with entries of 1e4: relative 1e-8, inside 1e-7; absolutely not;
    below an entry of 1 the absolute value counts."""
    M = np.array([[-1e4, 0.0], [0.0, 1e-4]])
    assert verify("d", "S", "optimal", [M], 1e-7, relative=True) == pytest.approx(1e-8)
    with pytest.raises(SynthesisInfeasible, match=r"\(max eigenvalue 0\.0001 > 1e-07\) \(S\)$"):
        verify("d", "S", "optimal", [M], 1e-7)
    small = np.diag([-0.5, 2e-7])
    with pytest.raises(SynthesisInfeasible, match=r"relative to the largest entry 2e-07 > 1e-07"):
        verify("d", "S", "optimal", [small], 1e-7, relative=True)
