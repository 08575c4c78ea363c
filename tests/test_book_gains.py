"""The controllers' default gains are the book's printed values (a changed default fails here,
whatever the ledger tolerances absorb). Each table cites where the book prints them."""
from dataclasses import fields

import pytest

from controllers.adaptive_global_smc import AdaptiveGlobalSMCGains
from controllers.magnetic_smc import MagneticSMCGains
from controllers.ndo_smc_backstepping import CompositeGains
from controllers.recursive_tsmc import TSMCGains

BOOK = [
    # chapter 5, Section 4: "k = 10, β = 2, ..., ε = 3, ..., ρ1 = 3, ρ2 = 2, δ = 5, and μ = 1.5"
    (TSMCGains, {"k": 10.0, "beta": 2.0, "eps_obs": 3.0, "rho1": 3.0, "rho2": 2.0,
                 "delta": 5.0, "mu": 1.5}),
    # chapter 6, Section 5: k = n = diag(10, 10), ρ = [10, 10]^T, R1b = R2b = 10 I
    (CompositeGains, {"k": 10.0, "n_obs": 10.0, "rho": 10.0, "R1": 10.0, "R2": 10.0}),
    # chapter 7, Section 4: "κ = 3, λ = 3, β = 1.5, k = 2.5, ..., G = [1.5 0.9 1.2]"
    (AdaptiveGlobalSMCGains, {"kappa": 3.0, "lam": 3.0, "beta": 1.5, "k": 2.5,
                              "G": (1.5, 0.9, 1.2)}),
    # chapter 8, Table 8.1: kq 3.5e-3 1/s, kintq 0.75, ks 1e-1 N m s, ke 2.7 1/s, τ(t0) 1e-3 T
    (MagneticSMCGains, {"kq": 3.5e-3, "kintq": 0.75, "ks": 0.1, "ke": 2.7, "tau0_T": 1e-3}),
]


@pytest.mark.parametrize("gains, printed", BOOK, ids=[g.__name__ for g, _ in BOOK])
def test_default_gains_are_the_printed_values(gains, printed):
    defaults = {f.name: f.default for f in fields(gains)}
    assert {k: defaults[k] for k in printed} == printed


def test_the_lmi_regions_are_table_2_1():
    """Table 2.1: r = 0.8 / 1 / 1.2 (slow / nominal / fast), D = 0.7, alpha = 0 for TS-I and TS-v,
    0.5 / 0.7 / 0.8 for TS-obs."""
    from obs_mujoco.chapters.ch02_wind_turbine import design
    assert design.RADIUS == {"slow": 0.8, "nominal": 1.0, "fast": 1.2}
    assert design.DAMPING == 0.7
    assert design.ALPHA_OBS == {"slow": 0.5, "nominal": 0.7, "fast": 0.8}


def test_chapter_4_gains_are_the_printed_matrices():
    """Section 5.1 / 5.2.1 print K0 (K1 = 0) and the parallel-design L0, L1 to four decimals
    ("-0.0000" read as 0); Section 5.2.2 prints the simultaneous K0. The default scenario's
    controller and observer use them."""
    from obs_mujoco import Scenario, registry
    from obs_mujoco.chapters.ch04_anaerobic_digestion import model
    K0 = [[0.0007, 0.0020, 0.0002, 0.0722, 0.0, -0.0001],
          [-0.0008, -0.0021, -0.0008, -0.0209, 0.0, 0.0]]
    K0_sim = [[0.0019, 0.0061, 0.0007, 0.1989, 0.0, -0.0004],
              [-0.0005, -0.0017, -0.0002, -0.0571, 0.0, 0.0004]]
    L0 = [[77.0743, -29.9151, 0.0], [-1.9248, 0.7410, 0.0], [-36.2480, 429.9256, 0.0],
          [-0.7587, -1.4631, 0.0], [-318.3944, -408.7394, 0.0], [0.0, 0.0, 0.9954]]
    L1 = [[120.7145, 26.3467, 0.0], [-3.0766, -0.6662, 0.0], [133.0371, 90.6119, 0.0],
          [-2.0359, -0.7101, 0.0], [-751.4685, -243.3368, 0.0], [0.0, 0.0, -0.8690]]
    assert model.K0_BOOK.tolist() == K0 and model.K0_BOOK_SIM.tolist() == K0_sim
    assert model.L0_BOOK.tolist() == L0 and model.L1_BOOK.tolist() == L1
    checked = 0
    for name in sorted(n for n in registry() if n.startswith("ch04.")):
        sc = Scenario.make(name)
        ctrl = sc.build().controller
        # a TrackingFeedback, or an observer-based controller whose law is one's method
        feedback = ctrl.law.__self__ if hasattr(ctrl, "observer") else ctrl
        if not hasattr(feedback, "K"):
            continue                                   # the open-loop scenario
        if sc.settings()["gains"] == "book":
            assert feedback.K.tolist() == K0, name
            checked += 1
        if hasattr(ctrl, "observer") and sc.settings()["observer_gains"] == "book":
            assert ctrl.observer.L0.tolist() == L0 and ctrl.observer.L1.tolist() == L1, name
            checked += 1
    assert checked >= 2
