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
