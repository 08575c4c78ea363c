import numpy as np
import pytest

from obs_mujoco.errors import SynthesisInfeasible
from obs_mujoco.synthesis import decay_rate_state_feedback, lmi


def test_decay_rate_lmi_places_the_closed_loop_left_of_minus_alpha():
    A = np.array([[0.0, 1.0], [2.0, -1.0]])   # unstable
    B = np.array([[0.0], [1.0]])
    for alpha in (0.5, 2.0, 5.0):
        K, cert = decay_rate_state_feedback(A, B, alpha)
        eig = np.linalg.eigvals(A + B @ K)
        assert np.max(eig.real) < -alpha
        np.testing.assert_allclose(np.sort_complex(eig), np.sort_complex(cert.eigenvalues))
        assert cert.solver == "CLARABEL" and cert.status == "optimal" and cert.margin > 0


def test_impossible_decay_rate_raises_with_the_solver_status():
    A = np.diag([-1.0, 0.0])   # the first mode is uncontrollable and decays at rate 1 only
    B = np.array([[0.0], [1.0]])
    with pytest.raises(SynthesisInfeasible, match="decay rate 3.0.*infeasible: solver status "
                                                  "infeasible") as e:
        decay_rate_state_feedback(A, B, 3.0)
    assert e.value.status == "infeasible"


def test_scs_is_the_fallback(monkeypatch):
    monkeypatch.setattr(lmi, "SOLVERS", ("NO_SUCH_SOLVER", "SCS"))
    K, cert = decay_rate_state_feedback(np.array([[1.0]]), np.array([[1.0]]), 1.0)
    assert cert.solver == "SCS" and 1.0 + K[0, 0] < -1.0


def test_ts_pdc_with_a_decay_rate_and_a_measurable_premise_observer():
    """The TS builders beyond Table 2.1: a PDC design whose region has a decay rate alpha > 0
    keeps every pole left of -alpha; a measurable-premise observer with the attenuation (2.38)
    returns its gamma and poles in its region (checked independently of the solver)."""
    from obs_mujoco.synthesis.ts_lmi import Region, neighbour_pairs, observer_design, pdc_design
    A = [np.array([[0.0, 1.0], [-1.0, -0.2]]), np.array([[0.0, 1.0], [-2.0, -0.1]])]
    B = [np.array([[0.0], [1.0]])] * 2
    D = [np.array([[0.0], [1.0]])] * 2
    region = Region(0.5, 3.0, 0.7)
    d = pdc_design(A, B, D, region, neighbour_pairs(2, None), [])
    poles = np.concatenate([np.linalg.eigvals(A[i] - B[i] @ d.gains[j]) for i in range(2)
                            for j in range(2)])
    assert poles.real.max() <= -0.5 + 1e-6 and d.gamma > 0
    C = np.array([[1.0, 0.0]])
    o = observer_design(A, C, region, None, D=D)
    err = np.concatenate([np.linalg.eigvals(A[i] - o.gains[i] @ C) for i in range(2)])
    assert region.contains(err) and o.gamma is not None and o.gamma > 0
