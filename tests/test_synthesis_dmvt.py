"""Chapter 4's DMVT syntheses on a small LPV model with one sector-bounded nonlinearity, each
certificate checked independently of the solver (poles at frozen vertices and inside the box,
the decay rate, the L2 gain by a frequency sweep), and every rejection path reached."""
from __future__ import annotations

from itertools import product

import numpy as np
import pytest

from obs_mujoco.errors import SynthesisInfeasible
from shared import after_solve, zero_if
from obs_mujoco.synthesis import dmvt
from obs_mujoco.synthesis.dmvt import DMVTModel, observer, simultaneous, state_feedback

MODEL = DMVTModel(A0=np.array([[-1.0, 1.0], [0.0, 0.5]]), A1=np.array([[0.0, 0.0], [0.0, 1.0]]),
                  B=np.array([[0.0], [1.0]]), G=np.array([[0.0], [1.0]]),
                  h=np.array([[1.0, 0.0]]), owner=(0,), C=np.array([[1.0, 0.0]]),
                  scale=np.array([2.0, 0.5]))
RHOS = (0.0, 1.0)
LO, HI = np.array([0.0]), np.array([0.5])


def frozen(n: int = 12):
    """(rho, phi) at the vertices and at points inside the box."""
    rng = np.random.default_rng(3)
    pts = [(r, np.array(p)) for r, p in product(RHOS, product(*zip(LO, HI)))]
    pts += [(rng.uniform(*RHOS), rng.uniform(LO, HI)) for _ in range(n)]
    return pts


def test_model_matrix_and_scaling():
    phi = np.array([0.3])
    np.testing.assert_allclose(MODEL.A(0.5, phi), MODEL.A0 + 0.5 * MODEL.A1
                               + 0.3 * np.outer(MODEL.G[:, 0], MODEL.h[0]))
    s = MODEL.scaled()
    T = np.diag(MODEL.scale)
    np.testing.assert_allclose(s.A(0.5, phi), np.linalg.inv(T) @ MODEL.A(0.5, phi) @ T)
    np.testing.assert_allclose(s.B, np.linalg.inv(T) @ MODEL.B)
    np.testing.assert_allclose(s.C, MODEL.C @ T)
    np.testing.assert_array_equal(s.scale, [1.0, 1.0])
    assert s.scale.shape == (2,) and s.scale.dtype == float
    assert s.owner == (0,)


def l2_gain(A: np.ndarray) -> float:
    w = np.concatenate([[0.0], np.logspace(-3, 3, 1500)])
    return max(np.linalg.svd(np.linalg.inv(1j * x * np.eye(len(A)) - A), compute_uv=False)[0]
               for x in w)


def test_theorem1_state_feedback_bounds_the_gain_at_every_frozen_point():
    mu = 4.0
    K, cert = state_feedback(MODEL, LO, HI, RHOS, mu)
    T, Ti = np.diag(MODEL.scale), np.diag(1 / MODEL.scale)
    assert K.shape == (1, 2) and cert.extra["mu"] == mu and cert.margin >= -dmvt.TOL
    assert (cert.solver, cert.status) == ("CLARABEL", "optimal")
    worst = 0.0
    for rho, phi in frozen():
        Acl = MODEL.A(rho, phi) - MODEL.B @ K
        assert np.linalg.eigvals(Acl).real.max() < 0
        # dV/dt + |x|^2 - mu |w|^2 <= 0 for x' = Acl x + w (scaled state): gain <= sqrt(mu)
        worst = max(worst, l2_gain(Ti @ Acl @ T))
    assert worst <= np.sqrt(mu) * (1 + 1e-6)
    assert cert.eigenvalues.shape == (4, 2) and cert.eigenvalues.real.max() < 0
    assert cert.extra["nu"] > 0


def test_theorem2_observer_decays_at_half_beta():
    beta = 0.8
    (L0, L1), cert = observer(MODEL, HI, RHOS, beta)
    for rho, phi in frozen():
        F = MODEL.A(rho, phi) - (L0 + rho * L1) @ MODEL.C
        assert np.linalg.eigvals(F).real.max() <= -beta / 2 + 1e-6
    assert cert.extra["beta"] == beta and cert.eigenvalues.real.max() < 0
    assert cert.margin >= -dmvt.TOL and (cert.solver, cert.status) == ("CLARABEL", "optimal")
    (_, _), scs = observer(MODEL, HI, RHOS, beta, solvers=("SCS",))
    assert scs.solver == "SCS"


def test_theorem3_simultaneous_design_stabilises_the_augmented_system():
    (K, L0, L1), cert = simultaneous(MODEL, LO, HI, HI, RHOS, mu=25.0, eps=2.0)
    n = 2
    for rho, phi in frozen(6):
        for _, phi_o in frozen(2):
            BK = MODEL.B @ K
            Aug = np.block([[MODEL.A(rho, phi) - BK, BK],
                            [np.zeros((n, n)), MODEL.A(rho, phi_o) - (L0 + rho * L1) @ MODEL.C]])
            assert np.linalg.eigvals(Aug).real.max() < 0
    assert (cert.extra["mu"], cert.extra["eps"]) == (25.0, 2.0) and cert.margin >= -dmvt.TOL
    assert (cert.solver, cert.status) == ("CLARABEL", "optimal")
    assert cert.eigenvalues.shape == (2 * 2 * 2, 4)


def test_an_unreachable_level_is_infeasible_with_the_name():
    with pytest.raises(SynthesisInfeasible, match="'tight' infeasible"):
        state_feedback(MODEL, LO, HI, RHOS, 1e-3, name="tight")
    with pytest.raises(SynthesisInfeasible, match="^synthesis 'Theorem 1 state feedback' "
                                                  "infeasible"):
        state_feedback(MODEL, LO, HI, RHOS, 1e-3)
    with pytest.raises(SynthesisInfeasible, match="^synthesis 'Theorem 2 observer' infeasible"):
        observer(MODEL, HI, RHOS, 1e3)
    with pytest.raises(SynthesisInfeasible, match="^synthesis 'Theorem 3 simultaneous' "
                                                  "infeasible"):
        simultaneous(MODEL, LO, HI, HI, RHOS, 1e-3, 2.0)


@pytest.mark.parametrize("design", ["state_feedback", "observer", "simultaneous"])
def test_a_point_violating_its_lmis_is_rejected(monkeypatch, design):
    """The solver's numbers replaced by zeros: the vertex LMIs fail the check."""
    after_solve(monkeypatch, dmvt, zero_if(lambda v: False))
    call = {"state_feedback": lambda: state_feedback(MODEL, LO, HI, RHOS, 4.0),
            "observer": lambda: observer(MODEL, HI, RHOS, 0.8),
            "simultaneous": lambda: simultaneous(MODEL, LO, HI, HI, RHOS, 25.0, 2.0)}[design]
    with pytest.raises(SynthesisInfeasible, match="LMI is violated at the returned point"):
        call()


# --- the certificate's Lyapunov matrices: the theorem's LMI written out again at the returned
# gains (scaled coordinates x̃ = T⁻¹ x, so K̃ = K T and L̃ = T⁻¹ L)

SKEW_LO = np.array([-0.2])      # a sector that does not start at zero: δ = φ̄ - φ̲ ≠ φ̄


def theorem1_lmi(K, P, z, lo, hi, mu, rho):
    s, T = MODEL.scaled(), np.diag(MODEL.scale)
    n, Y, I, Z = 2, K @ T @ P, np.eye(2), np.zeros((2, 2))
    Ab = s.A(rho, lo)
    Acal = Ab @ P + P @ Ab.T - s.B @ Y - Y.T @ s.B.T
    N = (P @ s.h[0] + s.G[:, 0] * z[0]).reshape(n, 1)
    d = np.full((1, 1), -2 * z[0] / (hi - lo)[0])
    return np.block([[Acal, I, P, N], [I, -mu * I, Z, 0 * N], [P, Z, -I, 0 * N],
                     [N.T, 0 * N.T, 0 * N.T, d]])


def observer_lmi(L0, L1, Q, sv, beta, rho):
    s, Ti = MODEL.scaled(), np.diag(1 / MODEL.scale)
    A = s.A0 + rho * s.A1
    X = (Q @ Ti @ (L0 + rho * L1)).T
    Ao = A.T @ Q + Q @ A - s.C.T @ X - X.T @ s.C + beta * Q
    M = (Q @ s.G[:, 0] + s.h[0] * sv[0]).reshape(2, 1)
    return np.block([[Ao, M], [M.T, np.full((1, 1), -2 * sv[0] / HI[0])]])


def top(M):
    return np.linalg.eigvalsh((M + M.T) / 2).max()


def rel_top(M):
    """The largest eigenvalue relative to the largest entry (when above 1), as verify takes it."""
    return top(M) / max(1.0, np.abs(M).max())


#: the least |Y|_F (Theorem 1) and |X0|_F + |X1|_F (Theorem 2) or |Y0|_F + |X0|_F (Theorem 3)
#: over the LMIs for this model: a property of the convex programme, whatever solves it
LEAST_NORM = {"T1": {0.0: 0.1583001, -0.2: 0.2274780}, "T2": 12.57166,
              "T3": {0.0: 45.57788, -0.2: 59.32424}}


def test_theorem1_lmi_holds_at_the_returned_gain_and_lyapunov_matrix():
    T = np.diag(MODEL.scale)
    for lo in (LO, SKEW_LO):
        K, cert = state_feedback(MODEL, lo, HI, RHOS, 4.0)
        P, z = cert.extra["P"], cert.extra["z"]
        assert rel_top(1e-4 * np.eye(2) - P) <= dmvt.TOL and z.min() > 0
        assert max(rel_top(theorem1_lmi(K, P, z, lo, HI, 4.0, rho)) for rho in RHOS) \
            <= 10 * dmvt.TOL
        assert cert.margin == pytest.approx(-max(
            max(rel_top(theorem1_lmi(K, P, z, lo, HI, 4.0, rho)) for rho in RHOS),
            rel_top(1e-4 * np.eye(2) - P)), rel=1e-6)
        assert np.linalg.norm(K @ T @ P) == pytest.approx(LEAST_NORM["T1"][lo[0]], rel=1e-5)
        # nu is the largest eigenvalue of P^-1 (the bound on V's weight)
        assert cert.extra["nu"] == pytest.approx(1 / np.linalg.eigvalsh(P).min())
        expected = [np.linalg.eigvals(MODEL.A(rho, np.array(phi)) - MODEL.B @ K)
                    for rho in RHOS for phi in [(lo[0],), (HI[0],)]]
        np.testing.assert_allclose(np.sort_complex(cert.eigenvalues.ravel()),
                                   np.sort_complex(np.concatenate(expected)), rtol=1e-12)


def test_theorem2_lmi_holds_at_the_returned_gains_and_lyapunov_matrix():
    (L0, L1), cert = observer(MODEL, HI, RHOS, 0.8)
    Q, sv = cert.extra["Q"], cert.extra["s"]
    assert rel_top(np.eye(2) - Q) <= dmvt.TOL and sv.min() > 0
    assert max(rel_top(observer_lmi(L0, L1, Q, sv, 0.8, rho)) for rho in RHOS) <= 10 * dmvt.TOL
    expected = [np.linalg.eigvals(MODEL.A(rho, np.array(phi)) - (L0 + rho * L1) @ MODEL.C)
                for rho in RHOS for phi in [(0.0,), (HI[0],)]]
    np.testing.assert_allclose(np.sort_complex(cert.eigenvalues.ravel()),
                               np.sort_complex(np.concatenate(expected)), rtol=1e-12)
    assert cert.margin == pytest.approx(-max(
        max(rel_top(observer_lmi(L0, L1, Q, sv, 0.8, rho)) for rho in RHOS),
        rel_top(np.eye(2) - Q)), rel=1e-6)
    Ti = np.diag(1 / MODEL.scale)
    assert sum(np.linalg.norm(Q @ Ti @ L) for L in (L0, L1)) == pytest.approx(LEAST_NORM["T2"],
                                                                             rel=1e-5)


def theorem3_lmi(K, L0, L1, P, Q, sc, so, lo, mu, eps, rho):
    s, T, Ti = MODEL.scaled(), np.diag(MODEL.scale), np.diag(1 / MODEL.scale)
    I, Z, z = np.eye(2), np.zeros((2, 2)), np.zeros((2, 1))
    Y0 = K @ T @ P
    X = (Q @ Ti @ (L0 + rho * L1)).T
    Ab, A = s.A(rho, lo), s.A0 + rho * s.A1
    Bc = Ab @ P + P @ Ab.T - s.B @ Y0 - Y0.T @ s.B.T
    Ao = A.T @ Q + Q @ A - s.C.T @ X - X.T @ s.C + I
    BY = s.B @ Y0
    theta = np.block([[Bc, Z, I, P, BY], [Z, Ao, Z, Z, eps * I], [I, Z, -mu * I, Z, Z],
                      [P, Z, Z, -I, Z], [BY.T, eps * I, Z, Z, -2 * eps * P]])
    Nc = np.vstack([(P @ s.h[0] + s.G[:, 0] * sc[0]).reshape(2, 1), z, z, z, z])
    No = np.vstack([z, (Q @ s.G[:, 0] + s.h[0] * so[0]).reshape(2, 1), z, z, z])
    D = np.diag([-2 * sc[0] / (HI - lo)[0], -2 * so[0] / HI[0]])
    side = np.hstack([Nc, No])
    return np.block([[theta, side], [side.T, D]])


def test_theorem3_lmi_holds_at_the_returned_gains_and_lyapunov_matrices():
    for lo in (LO, SKEW_LO):
        (K, L0, L1), cert = simultaneous(MODEL, lo, HI, HI, RHOS, mu=25.0, eps=2.0)
        e = cert.extra
        bounds = max(rel_top(1e-4 * np.eye(2) - e[k]) for k in ("P", "Q"))
        assert bounds <= dmvt.TOL
        worst = max(rel_top(theorem3_lmi(K, L0, L1, e["P"], e["Q"], e["s_c"], e["s_o"], lo,
                                         25.0, 2.0, rho)) for rho in RHOS)
        assert worst <= 10 * dmvt.TOL
        assert cert.margin == pytest.approx(-max(worst, bounds), rel=1e-6)
        T, Ti = np.diag(MODEL.scale), np.diag(1 / MODEL.scale)
        assert np.linalg.norm(K @ T @ e["P"]) + np.linalg.norm(e["Q"] @ Ti @ L0) \
            == pytest.approx(LEAST_NORM["T3"][lo[0]], rel=1e-5)


@pytest.mark.parametrize("design,name", [("state_feedback", "Theorem 1 state feedback"),
                                         ("observer", "Theorem 2 observer"),
                                         ("simultaneous", "Theorem 3 simultaneous")])
def test_a_rejection_names_the_design_the_status_and_the_solver(monkeypatch, design, name):
    """The solvers asked for reach the solve (which uses the default ones here: faster), and
    the rejection names the design, the status and the solver."""
    asked = []

    def solve_then_zero(problem, name_, solvers=None):  # noqa: ANN001, ANN202
        asked.append(solvers)
        result = lmi_solve(problem, name_)
        zero_if(lambda v: False)(problem.variables())
        return result
    from obs_mujoco.synthesis.lmi import solve as lmi_solve
    monkeypatch.setattr(dmvt, "solve", solve_then_zero)
    call = {"state_feedback": lambda: state_feedback(MODEL, LO, HI, RHOS, 4.0, solvers=("SCS",)),
            "observer": lambda: observer(MODEL, HI, RHOS, 0.8, solvers=("SCS",)),
            "simultaneous": lambda: simultaneous(MODEL, LO, HI, HI, RHOS, 25.0, 2.0,
                                                 solvers=("SCS",))}[design]
    with pytest.raises(SynthesisInfeasible, match=f"^synthesis '{name}' infeasible: solver status "
                                                  r"optimal but the LMI is violated .* "
                                                  r"\(CLARABEL\)$"):
        call()
    assert asked == [("SCS",)]


#: open loop unstable at a vertex with every real part below 1: [[-1, 1], [φ, 0.2]], φ ≤ 0.5
MILD = DMVTModel(A0=np.array([[-1.0, 1.0], [0.0, 0.2]]), A1=np.zeros((2, 2)),
                 B=np.array([[0.0], [1.0]]), G=np.array([[0.0], [1.0]]),
                 h=np.array([[1.0, 0.0]]), owner=(0,), C=np.array([[1.0, 0.0]]),
                 scale=np.array([1.0, 1.0]))


#: an open loop whose largest real part is exactly 0.0 at every vertex (upper triangular, and
#: the nonlinearity enters through h = 0)
MARGINAL = DMVTModel(A0=np.array([[-1.0, 1.0], [0.0, 0.0]]), A1=np.zeros((2, 2)),
                     B=np.array([[0.0], [1.0]]), G=np.array([[0.0], [1.0]]),
                     h=np.array([[0.0, 0.0]]), owner=(0,), C=np.array([[1.0, 0.0]]),
                     scale=np.array([1.0, 1.0]))


@pytest.mark.parametrize("model,shown", [(MODEL, "1.69"), (MILD, "0.527"), (MARGINAL, "0")])
@pytest.mark.parametrize("design,name,message", [
    ("state_feedback", "Theorem 1 state feedback", "a vertex closed loop is unstable"),
    ("observer", "Theorem 2 observer", "a vertex error system is unstable"),
    ("simultaneous", "Theorem 3 simultaneous", "a vertex of the augmented system is unstable")])
def test_verified_numbers_whose_vertex_system_is_unstable_are_rejected(monkeypatch, design, name,
                                                                       message, model, shown):
    """The independent vertex check stands behind the LMI check: with the gains zeroed after a
    check that is told to pass, the open loop's instability is caught, whether its largest real
    part is 1.69, (-0.8 + sqrt(3.44)) / 2 = 0.527 (between 0 and 1), or exactly 0."""
    after_solve(monkeypatch, dmvt,
                zero_if(lambda v: v.attributes["symmetric"] or v.attributes["nonneg"]))
    monkeypatch.setattr(dmvt, "verify", lambda *a, **kw: 0.0)
    call = {"state_feedback": lambda: state_feedback(model, LO, HI, RHOS, 25.0),
            "observer": lambda: observer(model, HI, RHOS, 0.1),
            "simultaneous": lambda: simultaneous(model, LO, HI, HI, RHOS, 100.0, 2.0)}[design]
    with pytest.raises(SynthesisInfeasible, match=f"^synthesis '{name}' infeasible: solver "
                                                  f"status optimal(_inaccurate)? and verified, "
                                                  f"but {message} "
                                                  rf"\(max Re {shown}\) \(CLARABEL\)$"):
        call()


def test_the_lyapunov_lower_bounds_are_among_the_verified_matrices(monkeypatch):
    seen = []
    real = dmvt.verify
    monkeypatch.setattr(dmvt, "verify", lambda name, solver, status, matrices, tol, relative:
                        seen.append(matrices) or real(name, solver, status, matrices, tol,
                                                      relative))
    _, c1 = state_feedback(MODEL, LO, HI, RHOS, 4.0)
    _, c2 = observer(MODEL, HI, RHOS, 0.8)
    _, c3 = simultaneous(MODEL, LO, HI, HI, RHOS, 25.0, 2.0)
    np.testing.assert_array_equal(seen[0][-1], 1e-4 * np.eye(2) - c1.extra["P"])
    np.testing.assert_array_equal(seen[1][-1], np.eye(2) - c2.extra["Q"])
    np.testing.assert_array_equal(seen[2][-2], 1e-4 * np.eye(2) - c3.extra["P"])
    np.testing.assert_array_equal(seen[2][-1], 1e-4 * np.eye(2) - c3.extra["Q"])



#: two inputs and two outputs: Y, X0 and X1 have several rows, so their Frobenius norm is not
#: their spectral norm
TWO = DMVTModel(A0=MODEL.A0, A1=MODEL.A1, B=np.array([[0.3, 0.0], [1.0, 1.0]]), G=MODEL.G,
                h=MODEL.h, owner=(0,), C=np.array([[1.0, 0.0], [0.5, 1.0]]), scale=MODEL.scale)


def test_least_frobenius_norms_with_two_inputs_and_two_outputs():
    T, Ti = np.diag(TWO.scale), np.diag(1 / TWO.scale)
    K, c = state_feedback(TWO, LO, HI, RHOS, 4.0)
    assert np.linalg.norm(K @ T @ c.extra["P"]) == pytest.approx(0.10649333, rel=2e-5)
    (L0, L1), c = observer(TWO, HI, RHOS, 0.8)
    assert sum(np.linalg.norm(c.extra["Q"] @ Ti @ L) for L in (L0, L1)) \
        == pytest.approx(3.38504100, rel=2e-5)
    (K, L0, L1), c = simultaneous(TWO, LO, HI, HI, RHOS, 25.0, 2.0)
    assert np.linalg.norm(K @ T @ c.extra["P"]) + np.linalg.norm(c.extra["Q"] @ Ti @ L0) \
        == pytest.approx(5.67466984, rel=2e-5)
