"""Chapter 1: Theorem 1 as printed (A8-A10), the two-step design and its certificate (A11-A12),
the rebuilt power system (A13-A17) and its simulations (A18-A21)."""
from itertools import product

import numpy as np
import pytest

from obs_mujoco import Scenario
from obs_mujoco.chapters.ch01_power_system import claims, design
from obs_mujoco.chapters.ch01_power_system.model import (STATE_NAMES, ThreeMachine, power_rhs,
                                                         random_deviations,
                                                         taylor_relative_error,
                                                         two_state_system)
from obs_mujoco.errors import SynthesisInfeasible
from obs_mujoco.metrics import settling_time
from obs_mujoco.synthesis import polynomial as pl
from obs_mujoco.synthesis.kronecker import kron_power
from obs_mujoco.synthesis.taylor import Truncated
from tests.shared import shared_run

POWER = ThreeMachine()


# ------------------------------------------------------------------ Theorem 1 (1.43)
def test_scalar_plant_A8() -> None:
    m = claims.margins("scalar")
    assert m[(False, "free")].margin > 0.1
    assert m[(True, "free")].margin <= -0.99


def test_stable_example_gains_irrelevant_A9() -> None:
    m = claims.margins("stable")
    for slack in (False, True):
        assert abs(m[(slack, "free")].margin - m[(slack, "zero")].margin) < 1e-4
    assert m[(False, "free")].margin > 0.3
    assert m[(True, "free")].margin < 0
    assert claims.largest_gain(m[(True, "free")]) < 1e-6


def test_unstable_example_infeasible_A10() -> None:
    m = claims.margins("unstable")
    assert min(r.margin for r in m.values()) > 1


def test_theorem1_controller_raises_with_the_margin_when_infeasible() -> None:
    with pytest.raises(SynthesisInfeasible, match="margin t"):
        Scenario("ch01.s2d", "theorem1_slack").build()


def test_theorem1_controller_on_the_stable_example_is_the_open_loop() -> None:
    a = shared_run(Scenario.make("ch01.s2d", "theorem1_slack", {"a": -1.0}))
    b = shared_run(Scenario.make("ch01.s2d", "open_loop", {"a": -1.0}))
    assert np.array_equal(a.arrays["state"]["x1"], b.arrays["state"]["x1"])
    nx = np.linalg.norm(a.stack("state", ["x1", "x2"]), axis=1)
    assert 3.5 <= settling_time(a.t, nx, 1e-2) <= 4.5


# ------------------------------------------------------------------ (1.11), (1.32): the signs
def _two_state_loop() -> tuple[pl.PolySystem, pl.PolyGains]:
    return two_state_system(1.5), design.two_state(1.5)[0]


def _field(v: np.ndarray, M: tuple[np.ndarray, ...]) -> np.ndarray:
    return sum(Mk @ kron_power(v, k) for k, Mk in enumerate(M, start=1))


def test_signs_of_1_7_1_9_1_10_build_the_closed_loop_G2_G3() -> None:
    sys, gains = _two_state_loop()
    built = claims.augmented_from(claims.exact_pattern, sys, gains)
    for Bk, Ak in zip(built, pl.augmented(sys, gains)):
        assert np.abs(Bk - Ak).max() < 1e-12
    # the closed loop itself: X' = A(X) - B K(X̂), ε' = A(X) - A(X̂) - L (C X)^[k] + L (C X̂)^[k]
    rng = np.random.default_rng(0)
    for Z in rng.normal(size=(5, 2 * sys.n)):
        X, eps = Z[: sys.n], Z[sys.n:]
        Xh = X - eps
        u = -_field(Xh, gains.K)
        Xdot = _field(X, sys.A) + sys.B @ u
        Xhdot = (_field(Xh, sys.A) + sys.B @ u + _field(sys.C @ X, gains.L) - _field(sys.C @ Xh, gains.L))
        rate = pl.augmented_rate(built, Z)
        assert np.abs(rate - np.concatenate([Xdot, Xdot - Xhdot])).max() < 1e-9


def test_printed_1_11_is_the_loop_with_u_plus_k_G2() -> None:
    sys, gains = _two_state_loop()
    flipped = pl.PolyGains(tuple(-K for K in gains.K), gains.L)
    printed = claims.augmented_from(claims.printed_1_11, sys, gains)
    for Bk, Ak in list(zip(printed, pl.augmented(sys, flipped)))[:claims.READABLE_1_11]:
        assert np.abs(Bk - Ak).max() < 1e-12
    assert claims.printed_rates()["(1.11) eig"][0] > 0 > claims.printed_rates()["exact eig"][0]
    assert not claims.check_sign_1_11({}).holds


def test_printed_1_32_differs_only_on_two_epsilon_columns_G3() -> None:
    sys, gains = _two_state_loop()
    printed = claims.augmented_from(claims.printed_1_32, sys, gains)
    exact = pl.augmented(sys, gains)
    assert np.abs(printed[0] - exact[0]).max() < 1e-12
    x, e = (np.eye(2 * sys.n)[: sys.n].sum(0), np.eye(2 * sys.n)[sys.n:].sum(0))
    for k in (2, 3):
        for c in product((x, e), repeat=k):
            z = c[0]
            for factor in c[1:]:
                z = np.kron(z, factor)
            n_eps = sum(f is e for f in c)
            gap = np.abs((printed[k - 1] - exact[k - 1]) @ z).max()
            assert (gap > 1e-6) == (n_eps == 2), (k, n_eps, gap)
    assert claims.printed_rates()["(1.32)"][1:].min() > 0.1


# ------------------------------------------------------------------ two-step design
def test_two_step_gains_and_certificate_A11() -> None:
    gains, record = design.two_state(1.5)
    A1, B, C = (two_state_system(1.5).A[0], two_state_system(1.5).B, two_state_system(1.5).C)
    assert np.linalg.eigvals(A1 - B @ gains.K[0]).real.max() <= -design.ALPHA_2D + 1e-6
    assert np.linalg.eigvals(A1 - gains.L[0] @ C).real.max() <= -design.BETA_2D + 1e-6
    c = claims.certificates()
    assert c["half+slack"] <= -0.5 and c["half"] > 0 and c["book split+slack"] > 0
    r, ratio = claims.sampled_rate()
    assert r.min() < 1.1e-2 and r.max() > 0.9e2 and ratio.max() < 0


def test_certificate_P_is_independently_positive_and_decreasing() -> None:
    """The certificate's P checked without the solver: P > 0 and V' < 0 along the run."""
    gains, _ = design.two_state(1.5)
    AA = pl.augmented(two_state_system(1.5), gains)
    P = pl.analysis(AA).values["P"]
    assert np.linalg.eigvalsh(P).min() >= 1 - 1e-6
    run = shared_run(Scenario("ch01.s2d", "two_step"))
    V = run["signals/V"]
    assert V[0] > 1 and V[-1] < 1e-12 * V[0]


def test_two_state_closed_loop_A12() -> None:
    run = shared_run(Scenario("ch01.s2d", "two_step"))
    nx = np.linalg.norm(run.stack("state", ["x1", "x2"]), axis=1)
    assert settling_time(run.t, nx, 1e-2) <= 3.5
    assert nx[-1] < 1e-6
    assert np.interp(5.0, run.t, run["signals/eps_norm"]) < 1e-6
    ol = shared_run(claims.S2D_OPEN)
    end = ol.stack("state", ["x1", "x2"])[-1]
    assert np.abs(end - claims.EQUILIBRIUM).max() < 1e-3


# ------------------------------------------------------------------ power-system model
def test_network_operating_point_A13() -> None:
    B = POWER.susceptance
    for (i, j), v in {(0, 0): -1.4188, (0, 1): 0.3296, (0, 2): 1.0892, (1, 1): -1.3040,
                      (1, 2): 0.9744}.items():
        assert abs(B[i, j] - v) < 1e-3 and B[i, j] == B[j, i]
    op = POWER.operating_point
    assert np.allclose(np.degrees(op["delta0"]), [48.6, 48.4], atol=0.05)
    assert np.allclose(op["Ef0"], [1.87, 1.97], atol=5e-3)
    assert np.abs(power_rhs(0.0, np.zeros(6), np.zeros(2), POWER.parameters())).max() < 1e-12
    Iq, _ = POWER.currents(op["delta0"], op["Eq0"])
    assert np.allclose(op["Eq0"] * Iq, op["Pm"], atol=1e-12)


def test_linearisation_A14() -> None:
    eig = np.linalg.eigvals(POWER.polynomial.A[0])
    assert len(eig) == 6 and eig.real.min() >= -0.5 and eig.real.max() <= -0.15
    pairs = eig[eig.imag > 1e-9]
    assert len(pairs) == 2 and np.sum(np.abs(eig.imag) < 1e-9) == 2
    assert np.all(-pairs.real / np.abs(pairs) < 0.07)
    assert np.allclose(sorted(pairs.imag / 2 / np.pi), [0.8, 1.2], atol=0.05)


def test_polynomial_model_A15() -> None:
    A1, A2, A3 = POWER.polynomial.A
    rows = POWER.taylor_rows
    for d in (0, 3):   # the angle rows are exactly linear
        assert np.abs(A2[d]).max() == 0 and np.abs(A3[d]).max() == 0
    assert abs(rows[1].coefficient((0, 0)) - 17.671) < 0.01
    assert abs(rows[1].coefficient((0, 0, 0)) - 7.797) < 0.01
    assert abs(A1[1, 0] + 46.781) < 0.01
    # Δω never appears in a nonlinear term
    for Ak, k in ((A2, 2), (A3, 3)):
        for mono, col in zip(product(range(6), repeat=k), Ak.T):
            if 1 in mono or 4 in mono:
                assert np.all(col == 0)
    assert np.median(taylor_relative_error(POWER, random_deviations(2000))) < 1e-4


def test_truncated_polynomial_expansions() -> None:
    """sin/cos expansions to degree 3 of a two-variable argument against numpy."""
    x, y = Truncated.variable(2, 3, 0), Truncated.variable(2, 3, 1)
    xi = 0.7 * x - 0.3 * y
    s, c = xi.sin_at(0.9), xi.cos_at(0.9)
    for v in ([0.01, -0.02], [0.003, 0.004]):
        arg = 0.9 + 0.7 * v[0] - 0.3 * v[1]
        val = lambda p: sum(cf * v[0] ** e[0] * v[1] ** e[1] for e, cf in p.terms.items())
        assert abs(val(s) - np.sin(arg)) < 1e-8 and abs(val(c) - np.cos(arg)) < 1e-8
    assert (x * x * x * x).terms == {}


def test_structural_infeasibility_A16() -> None:
    d = claims.gram_draws(n=3, seed=2)
    assert np.all(d[:, list(claims.ZERO_SQUARES)] == 0.0)
    assert np.all(np.abs(d[:, 1]) > 1e-6)    # Δω1 of X: generally nonzero
    assert np.all(np.abs(d[:, 6]) > 1e-6)    # ε_Δδ1


def test_decentralised_design_A17() -> None:
    local, _ = design.power_local(POWER)
    G = design.globalise(local)
    assert np.all(G.K[0][0, 3:] == 0) and np.all(G.K[0][1, :3] == 0)
    assert np.all(G.L[0][3:, 0] == 0) and np.all(G.L[0][:3, 1] == 0)
    s = claims.power_spectra()
    assert s["A1 - B K1"].real.max() <= -0.5
    assert s["A1^D - L1 C"].real.max() <= -2 + 1e-4
    assert s["augmented linear part"].real.max() < -0.5
    # the polynomial gains cancel machine i's matched terms of its ΔE' row
    Aii = POWER.isolated_model(0)
    B = POWER.polynomial.B
    assert np.allclose(B[2, 0] * local[0].K[1], Aii[1][2:3])


# ------------------------------------------------------------------ simulations
def _settle(run) -> list:  # noqa: ANN001
    return [settling_time(run.t, run[f"state/d_delta{i}"], 0.01) for i in (1, 2)]


def test_open_loop_A18() -> None:
    run = shared_run(claims.PS["open_loop"])
    late = run.t >= 10
    assert np.abs(run["state/d_delta1"][late]).max() > 0.01
    assert 2.5 <= np.abs(run["state/d_omega1"]).max() <= 2.8


@pytest.mark.parametrize("controller", ["obs_lin", "obs_poly"])
def test_observer_based_A19(controller: str) -> None:
    run = shared_run(claims.PS[controller])
    assert all(t is not None and t <= 5 for t in _settle(run))
    assert settling_time(run.t, run["signals/eps_norm"], 0.02) <= 6
    peak = max(np.abs(run["u/u1"]).max(), np.abs(run["u/u2"]).max())
    assert 3.85 <= peak <= 4.05          # README: max |u| 3.9-4.0 pu
    assert np.abs(run.stack("state", list(STATE_NAMES))[-1]).max() < 1e-3


def test_state_feedback_A20() -> None:
    run = shared_run(claims.PS["sf_poly"])
    assert all(t is not None and t <= 3.5 for t in _settle(run))
    peak = max(np.abs(run["u/u1"]).max(), np.abs(run["u/u2"]).max())
    assert 9.75 <= peak <= 9.85          # README: max |u| 9.8 pu


def test_local_observers_read_only_their_machine() -> None:
    ctrl = Scenario("ch01.ps", "obs_poly").build().controller
    parts = ctrl.observer.parts
    assert [p.reads for p in parts] == [("d_delta1",), ("d_delta2",)]
    assert [p.reads_u for p in parts] == [("u1",), ("u2",)]
    assert ctrl.reads == ("d_delta1", "d_delta2")


@pytest.mark.slow
def test_large_kicks_A21() -> None:
    f = {k: claims._final(shared_run(sc)) for k, sc in claims.LARGE.items()}
    assert f[(0.8, "obs_lin")] < 1e-3 and f[(0.8, "obs_poly")] < 1e-3
    assert f[(0.8, "sf_lin")] > 1
    assert f[(1.0, "obs_lin")] < 1e-3 and f[(1.0, "obs_poly")] > 1


def test_ledger_statuses() -> None:
    """Theorem 1's rows are not reproduced; the reconstruction's rows hold."""
    from obs_mujoco.claims import claims_of
    by_id = {c.id: c for c in claims_of("ch01")}
    for cid in ("1.43-scalar", "1.43-gains", "1.43-unstable", "1.43-power"):
        c = by_id[cid]
        assert c.status(c.check({})) == "not reproduced"
    for cid in ("ps-model", "ps-design"):
        c = by_id[cid]
        assert c.status(c.check({})) == "reconstructed"


def test_duplicate_figures_are_found(tmp_path) -> None:
    from obs_mujoco.claims import ClaimResult, Outcome, claims_of, duplicate_figures
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    a.write_bytes(b"same")
    b.write_bytes(b"same")
    c1, c2 = claims_of("ch01")[:2]
    out = Outcome("x", True)
    assert duplicate_figures([ClaimResult(c1, out, "reproduced", a),
                              ClaimResult(c2, out, "reproduced", b)]) == [[c1.id, c2.id]]
