"""Chapter 2's Takagi-Sugeno syntheses checked independently of the solver: every pole in its
LMI region, the attenuation level against a frequency sweep, the second (gain-optimising) step
and its fallback, and the rejection of gains that fail the a-posteriori check."""
from __future__ import annotations

import numpy as np
import pytest

from obs_mujoco.errors import SynthesisInfeasible
from obs_mujoco.synthesis import ts_lmi
from obs_mujoco.synthesis.ts_lmi import Region, neighbour_pairs, observer_design, pdc_design

A = [np.array([[0.0, 1.0], [-1.0, -0.2]]), np.array([[0.0, 1.0], [-2.0, 0.1]]),
     np.array([[0.0, 1.0], [-3.0, -0.1]])]
B = [np.array([[0.0], [1.0]])] * 3
D = [np.array([[0.0], [0.5]])] * 3
C = np.array([[1.0, 0.0]])
REGION = Region(0.5, 8.0, 0.6)


def test_region_boundaries():
    r = Region(1.0, 5.0, np.cos(np.pi / 4))
    assert r.theta == pytest.approx(np.pi / 4)
    assert r.contains(np.array([-1.0, -2.0 + 1.9j, -4.9]))
    assert not r.contains(np.array([-0.99]), tol=0.0)          # right of -alpha
    assert r.contains(np.array([-1.0]), tol=0.0)                # on the line
    assert not r.contains(np.array([-5.01]), tol=0.0)           # outside the disk
    assert r.contains(np.array([-5.0]), tol=0.0)
    assert not r.contains(np.array([-2.0 + 2.1j]), tol=0.0)     # outside the cone
    assert r.contains(np.array([-2.0 + 2.0j]), tol=1e-12)
    assert r.contains(np.array([-2.0 + 1j * (2.0 * np.tan(r.theta))]), tol=0.0)   # exactly on it
    assert r.contains(np.array([-0.99]), tol=0.02)              # the tolerance widens all three
    assert r.contains(np.array([-5.01]), tol=0.02) and r.contains(np.array([-2 + 2.01j]), 0.02)
    assert not r.contains(np.array([-2.0, -0.5]))              # every pole must be inside


def test_neighbour_pairs():
    assert neighbour_pairs(3, None) == [(i, j) for i in range(3) for j in range(3)]
    assert neighbour_pairs(4, 0) == [(0, 0), (1, 1), (2, 2), (3, 3)]
    assert neighbour_pairs(4, 1) == [(0, 0), (0, 1), (1, 0), (1, 1), (1, 2), (2, 1), (2, 2),
                                     (2, 3), (3, 2), (3, 3)]


def hinf(Acl: np.ndarray, Bd: np.ndarray) -> float:
    w = np.concatenate([[0.0], np.logspace(-2, 3, 1500)])
    return max(np.linalg.svd(np.linalg.solve(1j * x * np.eye(len(Acl)) - Acl, Bd),
                             compute_uv=False)[0] for x in w)


def test_pdc_design_places_poles_and_bounds_the_attenuation():
    pairs, stable = neighbour_pairs(3, 1), [(0, 2), (2, 0)]
    d = pdc_design(A, B, D, REGION, pairs, stable)
    assert d.solver == "CLARABEL" and d.status == "optimal" and d.optimised
    for i, j in pairs:
        Acl = A[i] - B[i] @ d.gains[j]
        assert REGION.contains(np.linalg.eigvals(Acl))
        # (2.30): |x|_2 <= gamma |d|_2 for the first gains; the second step keeps Gamma within
        # 1 % of gamma^2
        assert hinf(A[i] - B[i] @ d.first[j], D[i]) <= d.gamma * (1 + 1e-5)
        assert hinf(Acl, D[i]) <= 1.01 * d.gamma * (1 + 1e-5)
    for i, j in stable:
        assert np.linalg.eigvals(A[i] - B[i] @ d.gains[j]).real.max() < 0
    np.testing.assert_allclose(np.sort_complex(d.poles), np.sort_complex(np.concatenate(
        [np.linalg.eigvals(A[i] - B[i] @ d.gains[j]) for i, j in pairs])))
    assert len(d.first_poles) == 2 * len(pairs)
    assert max(hinf(A[i] - B[i] @ d.gains[j], D[i]) for i, j in pairs) > 0.5 * d.gamma


@pytest.fixture
def second_step_fails(monkeypatch):
    """The gain-optimising second solve reports infeasible; the first solves as usual."""
    real = ts_lmi.solve

    def failing_second(problem, name, solvers=None):
        if name.endswith("step 2"):
            raise SynthesisInfeasible(name, "infeasible", "CLARABEL")
        return real(problem, name, solvers)
    monkeypatch.setattr(ts_lmi, "solve", failing_second)


def test_pdc_keeps_the_first_gains_when_the_second_step_fails(second_step_fails):
    d = pdc_design(A, B, D, REGION, neighbour_pairs(3, 0), [])
    assert d.optimised is False
    for k, k1 in zip(d.gains, d.first):
        np.testing.assert_array_equal(k, k1)
    np.testing.assert_array_equal(d.poles, d.first_poles)


def test_pdc_rejects_first_gains_outside_the_region(monkeypatch):
    monkeypatch.setattr(ts_lmi, "_control_poles", lambda *a: np.array([1.0]))
    with pytest.raises(SynthesisInfeasible, match="'my PDC' infeasible: solver status optimal "
                                                  r"but the gains fail verification \(CLARABEL\)$"):
        pdc_design(A, B, D, REGION, neighbour_pairs(3, 0), [], name="my PDC")


def test_pdc_rejects_first_gains_that_fail_the_stability_pairs(monkeypatch):
    """Every non-empty list of pairs fails: the first gains are checked on the pairs given."""
    monkeypatch.setattr(ts_lmi, "_stable", lambda A_, B_, K, pairs: not pairs)
    with pytest.raises(SynthesisInfeasible, match="fail verification"):
        pdc_design(A, B, D, REGION, neighbour_pairs(3, 0), [(0, 1)])


def test_pdc_second_gains_must_also_pass_the_stability_pairs(monkeypatch):
    """The first check passes, the second fails on the pairs: the first gains are kept."""
    calls = []

    def first_only(A_, B_, K, pairs):  # noqa: ANN001, ANN202
        calls.append(pairs)
        return len(calls) == 1 or not pairs
    monkeypatch.setattr(ts_lmi, "_stable", first_only)
    d = pdc_design(A, B, D, REGION, neighbour_pairs(3, 0), [(0, 1)])
    assert calls == [[(0, 1)], [(0, 1)]] and d.optimised is False
    for k, k1 in zip(d.gains, d.first):
        np.testing.assert_array_equal(k, k1)


def test_stability_check_of_pairs():
    marginal = [np.array([[0.0, 1.0], [0.0, 0.0]])]                # eigenvalues exactly 0
    assert ts_lmi._stable(marginal, B[:1], [np.zeros((1, 2))], [(0, 0)]) is False
    monkey_K = [np.array([[0.0, 0.0]])] * 3
    assert ts_lmi._stable(A, B, monkey_K, []) is True
    assert ts_lmi._stable(A, B, monkey_K, [(0, 0)]) is True        # -0.1 +/- j
    assert ts_lmi._stable(A, B, monkey_K, [(0, 0), (1, 1)]) is False


def test_measurable_premise_observer_with_attenuation():
    o = observer_design(A, C, REGION, None, D=D)
    assert o.gamma is not None and o.gamma > 0 and o.optimised
    worst = 0.0
    for i in range(3):
        F = A[i] - o.gains[i] @ C
        assert REGION.contains(np.linalg.eigvals(F))
        worst = max(worst, hinf(F, D[i]))                          # (2.38) on e
    # the second step keeps Gamma within 1 %: gamma within 0.5 %
    assert worst <= 1.005 * o.gamma and worst > 0.5 * o.gamma
    assert len(o.poles) == 6
    assert (o.solver, o.status) == ("CLARABEL", "optimal")
    first = np.concatenate([np.linalg.eigvals(A[i] - o.first[i] @ C) for i in range(3)])
    np.testing.assert_allclose(np.sort_complex(o.first_poles), np.sort_complex(first))


def test_unmeasurable_premise_observer_meets_its_region_per_rule():
    Q = np.diag([2.0, 1.0])
    o = observer_design(A, C, Region(0.3, 20.0, 0.5), eps=0.5, Q=Q)
    assert o.gamma is None
    for i in range(3):
        assert Region(0.3, 20.0, 0.5).contains(np.linalg.eigvals(A[i] - o.gains[i] @ C))
    same = observer_design(A, C, Region(0.3, 20.0, 0.5), eps=0.5, Q=10 * Q)
    for a, b in zip(o.gains, same.gains):                          # homogeneous in Q
        np.testing.assert_allclose(a, b, rtol=1e-3, atol=1e-6)


def test_observer_first_gains_outside_the_region_are_rejected():
    tiny = Region(0.5, 0.6, 0.99)                                  # a region the poles miss
    with pytest.raises(SynthesisInfeasible, match="'narrow' infeasible"):
        observer_design(A, C, tiny, None, name="narrow")


def test_observer_keeps_the_first_gains_when_the_second_step_fails(second_step_fails):
    o = observer_design(A, C, REGION, None, D=D, name="obs")
    assert o.optimised is False
    for L, L1 in zip(o.gains, o.first):
        np.testing.assert_array_equal(L, L1)


def test_default_names(monkeypatch):
    """The name each design gives its solve (a solver that reports infeasible at once)."""
    def infeasible(problem, name, solvers=None):  # noqa: ANN001, ANN202
        raise SynthesisInfeasible(name, "infeasible", "CLARABEL")
    monkeypatch.setattr(ts_lmi, "solve", infeasible)
    with pytest.raises(SynthesisInfeasible, match="^synthesis 'TS observer' infeasible"):
        observer_design(A, C, REGION, None)
    with pytest.raises(SynthesisInfeasible, match="^synthesis 'PDC design' infeasible"):
        pdc_design(A, B, D, REGION, neighbour_pairs(3, 0), [])


def test_the_solvers_asked_for_reach_both_steps(monkeypatch):
    """Each solve of the observer design is given the solvers asked for (solved here with the
    default ones, which are faster)."""
    real, asked = ts_lmi.solve, []

    def spy(problem, name, solvers=None):  # noqa: ANN001, ANN202
        asked.append((name, solvers))
        return real(problem, name)
    monkeypatch.setattr(ts_lmi, "solve", spy)
    o = observer_design(A, C, REGION, None, D=D, solvers=("SCS",))
    assert o.optimised and asked == [("TS observer", ("SCS",)), ("TS observer, step 2", ("SCS",))]


def test_the_decay_lmi_is_imposed_when_alpha_is_positive():
    """A PDC design for a region with alpha = 2: every pole left of -2 (without the decay LMI
    only the disk and the cone would hold)."""
    fast = Region(2.0, 20.0, 0.5)
    d = pdc_design(A, B, D, fast, neighbour_pairs(3, 0), [])
    assert d.poles.real.max() <= -2.0 + 1e-6
    at_one = Region(1.0, 20.0, 0.5)             # without the decay LMI: -0.99995
    d = pdc_design(A, B, D, at_one, neighbour_pairs(3, 0), [])
    assert d.poles.real.max() <= -1.0 + 1e-6
    slow_obs = observer_design(A, C, Region(1.5, 20.0, 0.5), None)
    assert slow_obs.poles.real.max() <= -1.5 + 1e-6


def test_neg_def_is_the_symmetric_part_below_minus_eps():
    """max x with (F + Fᵀ)/2 ⪯ -EPS I for F = EPS (x I + S), S skew: x = -1 exactly."""
    import cvxpy as cp
    x = cp.Variable()
    F = ts_lmi.EPS * (x * np.eye(2) + np.array([[0.0, 5.0], [-5.0, 0.0]]))
    cp.Problem(cp.Maximize(x), [ts_lmi.neg_def(F), x >= -10]).solve(solver="CLARABEL")
    assert x.value == pytest.approx(-1.0, abs=1e-3)


@pytest.mark.parametrize("a,b,inside", [(-1.2, 0.0, True), (-0.8, 0.0, False),
                                        (-1.2, 1.1, True), (-1.2, 1.3, False),
                                        (-5.0, 4.0, False), (-4.0, 2.0, True)])
def test_region_lmis_hold_at_w_identity_exactly_for_a_normal_matrix(a, b, inside):
    """With W = I and G = [[a, b], [-b, a]] (eigenvalues a ± jb) the decay, disk and cone LMIs
    hold iff a < -α, |a ± jb| < r and |b| < -a tan θ (region α = 1, r = 5, θ = 45°)."""
    import cvxpy as cp
    region = Region(1.0, 5.0, np.cos(np.pi / 4))
    G = cp.Constant(np.array([[a, b], [-b, a]]))
    cons = ts_lmi.region_lmis(G, cp.Constant(np.eye(2)), region, decay=True)
    assert all(c.value() for c in cons) is inside
