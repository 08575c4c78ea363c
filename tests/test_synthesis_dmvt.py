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
    assert cert.extra == {"beta": beta} and cert.eigenvalues.real.max() < 0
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
    assert cert.extra == {"mu": 25.0, "eps": 2.0} and cert.margin >= -dmvt.TOL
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


@pytest.mark.parametrize("design,message", [
    ("state_feedback", "a vertex closed loop is unstable"),
    ("observer", "a vertex error system is unstable"),
    ("simultaneous", "a vertex of the augmented system is unstable")])
def test_verified_numbers_whose_vertex_system_is_unstable_are_rejected(monkeypatch, design,
                                                                       message):
    """The independent vertex check stands behind the LMI check: with the gains zeroed after
    a check that is told to pass, the open-loop instability is caught."""
    after_solve(monkeypatch, dmvt,
                zero_if(lambda v: v.attributes["symmetric"] or v.attributes["nonneg"]))
    monkeypatch.setattr(dmvt, "verify", lambda *a: 0.0)
    call = {"state_feedback": lambda: state_feedback(MODEL, LO, HI, RHOS, 4.0),
            "observer": lambda: observer(MODEL, HI, RHOS, 0.8),
            "simultaneous": lambda: simultaneous(MODEL, LO, HI, HI, RHOS, 25.0, 2.0)}[design]
    with pytest.raises(SynthesisInfeasible, match=f"optimal and verified, but {message} "
                                                  r"\(max Re [0-9.]+\) \(CLARABEL\)$"):
        call()
