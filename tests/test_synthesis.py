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
