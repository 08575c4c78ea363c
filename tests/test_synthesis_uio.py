"""The unknown input observer syntheses, checked independently of the solver: the decoupling
conditions, the common Lyapunov matrix of the LPV design, the pole box and the H-infinity bound
of the full-order UIO (a frequency sweep), and the rejection of an "optimal" that fails."""
from __future__ import annotations

import numpy as np
import pytest

from obs_mujoco.errors import ModelError, SynthesisInfeasible
from shared import after_solve, zero_if
from obs_mujoco.synthesis.uio import decoupling, design_lpv_uio, hinf_uio

A3 = np.array([[-1.0, 0.5, 0.0], [0.2, -2.0, 1.0], [0.0, 0.3, -0.5]])
E3 = np.array([[1.0], [0.0], [0.5]])
C3 = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


def test_decoupling_cancels_the_unknown_input():
    H, T = decoupling(E3, C3)
    np.testing.assert_allclose(H @ C3 @ E3, E3, atol=1e-14)     # (HC - I) E = 0
    np.testing.assert_allclose(T, np.eye(3) - H @ C3, atol=0)
    np.testing.assert_allclose(T @ E3, 0.0, atol=1e-14)
    np.testing.assert_allclose(H, E3 @ np.linalg.pinv(C3 @ E3), atol=1e-15)


def test_decoupling_needs_the_unknown_input_in_the_output():
    with pytest.raises(ModelError, match=r"^no unknown input observer: rank\(C E\) = 0 != "
                                         r"rank\(E\) = 1$"):
        decoupling(np.array([[0.0], [1.0], [0.0]]), C3)
    # two unknown inputs, one of them unseen: rank(E) = 2 is compared, not 1
    with pytest.raises(ModelError, match=r"rank\(C E\) = 1 != rank\(E\) = 2$"):
        decoupling(np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]), C3)


def test_lpv_uio_design_meets_the_uio_conditions_at_every_vertex():
    As = [A3, A3 + np.diag([0.0, 0.8, 0.0])]
    alpha = 0.5
    d = design_lpv_uio(As, E3, C3, alpha)
    P = d.certificate.extra["P"]
    np.testing.assert_allclose(d.T @ E3, 0.0, atol=1e-12)
    for A, K1, F, K in zip(As, d.K1, d.F, d.K):
        np.testing.assert_allclose(F, d.T @ A - K1 @ C3, atol=1e-12)
        np.testing.assert_allclose(K, K1 + F @ d.H, atol=1e-12)
        assert np.linalg.eigvalsh(F.T @ P + P @ F + 2 * alpha * P).max() < 0
        assert np.linalg.eigvals(F).real.max() < -alpha
        # the estimation error of x̂ = ζ + H y obeys e' = F e whatever the unknown input:
        # F T + K C = T A  (so that T A x - F ζ - K C x = F (T x - ζ))
        np.testing.assert_allclose(F @ d.T + K @ C3, d.T @ A, atol=1e-10)
    assert "LPV UIO, decay rate 0.5" not in str(d)          # the name belongs to errors only


def test_lpv_uio_infeasible_decay_rate_names_the_design():
    with pytest.raises(SynthesisInfeasible, match="'LPV UIO, decay rate 50.0' infeasible"):
        design_lpv_uio([np.diag([-1.0, -2.0, 30.0])], E3, C3, 50.0)


def hinf_norm(N: np.ndarray, B: np.ndarray) -> float:
    """sup over a dense frequency grid of the largest singular value of (jw I - N)^-1 B."""
    w = np.concatenate([[0.0], np.logspace(-3, 3, 2000)])
    n = N.shape[0]
    return max(np.linalg.svd(np.linalg.solve(1j * wk * np.eye(n) - N, B), compute_uv=False)[0]
               for wk in w)


A4 = np.array([[-0.5, 1.0, 0.0, 0.0], [0.0, -0.2, 1.0, 0.0], [0.0, 0.0, -1.0, 0.5],
               [0.3, 0.0, 0.0, -0.8]])
C4 = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
ED = np.array([[0.0], [1.0], [0.0], [0.0]])
C2 = C4[:2]                 # two outputs: the disturbance w cannot be decoupled as well
EW = np.array([[0.1, 0.0], [0.0, 0.0], [0.2, 0.3], [0.1, -0.2]])


@pytest.mark.parametrize("theorem", [1, 2])
def test_hinf_uio_decouples_places_the_poles_and_bounds_the_gain(theorem):
    alpha, alpha_max = 0.3, 20.0
    C = C2 if theorem == 1 else C4
    d = hinf_uio(A4, C, ED, EW if theorem == 1 else None, alpha, alpha_max)
    np.testing.assert_allclose(d.P, np.eye(4) + d.L2 @ C, atol=1e-12)
    assert np.abs(d.P @ ED).max() <= 1e-10
    eig = np.linalg.eigvals(d.N)
    assert -alpha_max - 1e-4 <= eig.real.min() and eig.real.max() <= -alpha + 1e-4
    np.testing.assert_allclose(np.sort_complex(eig), np.sort_complex(d.certificate.eigenvalues))
    assert d.certificate.margin == pytest.approx(-eig.real.max())
    assert (d.certificate.solver, d.certificate.status) == ("CLARABEL", "optimal")
    assert d.certificate.extra["decoupling"] == pytest.approx(np.abs(d.P @ ED).max())
    # z' = N z + H u + L1 y with x̂ = z - L2 y: ε = P x - z obeys ε' = N ε + P E_w w when
    # N P + L1 C = P A (the observer's structural condition)
    np.testing.assert_allclose(d.N @ d.P + d.L1 @ C, d.P @ A4, atol=1e-8)
    # the LMIs at the certificate's X, Y, K, and the gains recovered from them
    X, Y, K = (d.certificate.extra[k] for k in ("X", "Y", "K"))
    CE = C @ ED
    U, V = -ED @ np.linalg.pinv(CE), np.eye(len(C)) - CE @ np.linalg.pinv(CE)
    Phi = X @ (np.eye(4) + U @ C) @ A4 + Y @ V @ C @ A4 - K @ C
    S = Phi + Phi.T
    assert np.linalg.eigvalsh(X).min() >= 1 - 1e-6
    # within the solver's accuracy, relative to the matrices' size (|S| reaches 7e4 for Theorem 2)
    slack = 1e-6 + 1e-8 * np.abs(S).max()
    assert np.linalg.eigvalsh(S + 2 * alpha * X).max() <= -1e-7 + slack
    assert np.linalg.eigvalsh(S + 2 * alpha_max * X).min() >= 1e-7 - slack
    np.testing.assert_allclose(d.L2, U + np.linalg.solve(X, Y) @ V, atol=1e-9)
    np.testing.assert_allclose(d.L1 + d.N @ d.L2, np.linalg.solve(X, K), atol=1e-8)
    if theorem == 1:
        XE = X @ (np.eye(4) + U @ C) @ EW + Y @ V @ C @ EW
        block = np.block([[S + np.eye(4), XE], [XE.T, -d.beta ** 2 * np.eye(2)]])
        assert np.linalg.eigvalsh(block).max() <= 1e-6
        assert d.beta == pytest.approx(0.308172, rel=1e-4)     # the least sqrt(g) of the LMIs
    else:
        # the least |K| + |Y| is approached as X grows (|S| ~ 7e4): solvers stop a little apart
        # (0.303865 and 0.303801 on two machines)
        assert np.linalg.norm(K) + np.linalg.norm(Y) == pytest.approx(0.30383, rel=1e-3)
    if theorem == 1:
        gain = hinf_norm(d.N, d.P @ EW)
        assert 0.1 < gain <= d.beta * (1 + 1e-6)       # 0.305 under the bound 0.308
        assert d.beta < 1.1 * gain                     # a tight bound, not a vacuous one
    else:
        assert np.isnan(d.beta)


def test_hinf_uio_rejects_an_optimal_whose_gains_fail(monkeypatch):
    import obs_mujoco.synthesis.uio as uio
    after_solve(monkeypatch, uio, zero_if(lambda v: v.shape != (4, 3)))      # K = 0
    with pytest.raises(SynthesisInfeasible, match=r"'my UIO'.*optimal but the gains fail "
                                                  r"verification \(\|P E_d\| .*Re eig\(N\) in"
                                                  r".*\(CLARABEL\)$"):
        hinf_uio(A4, C4, ED, None, 0.3, 20.0, name="my UIO")


def test_hinf_uio_needs_a_decouplable_input_and_a_feasible_box():
    with pytest.raises(ModelError, match="no unknown input observer"):
        hinf_uio(A4, C4, np.array([[0.0], [0.0], [1.0], [0.0]]), None, 0.3, 20.0)
    with pytest.raises(SynthesisInfeasible, match="'box' infeasible"):
        hinf_uio(A4, C4, ED, None, 5.0, 4.0, name="box")      # alpha above alpha_max
    with pytest.raises(SynthesisInfeasible, match="^synthesis 'H-infinity UIO' infeasible"):
        hinf_uio(A4, C4, ED, None, 5.0, 4.0)


def test_hinf_uio_without_a_speed_limit_places_no_lower_bound():
    """alpha_max=None drops the speed-limit LMI: the design is verified by its decay rate and
    decoupling only, and is free to place a mode faster than a limit would allow."""
    alpha = 0.3
    free = hinf_uio(A4, C4, ED, None, alpha, None)
    eig = np.linalg.eigvals(free.N)
    assert eig.real.max() <= -alpha + 1e-6 and np.abs(free.P @ ED).max() <= 1e-10
    np.testing.assert_allclose(free.P, np.eye(4) + free.L2 @ C4, atol=1e-12)
    np.testing.assert_allclose(free.N @ free.P + free.L1 @ C4, free.P @ A4, atol=1e-8)
