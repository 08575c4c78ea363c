"""Chapter 5 acceptance checks of ``ch05-mobile-robot.md``: transformation (A1, A2), the book
benchmark B1 (oracle and filter mode) and the f = 0 variant B0.

The testbed's controller is sampled at the RK4 step (the spec's prototype integrated it inside
the right-hand side). At h = 1e-4 this leaves a sampled-data residual of sigma3 that grows with
the unstable zero dynamics: 6.4e-3 at 2.4 s but 1.26e-2 at 2.5 s; it halves with h (5.3e-3 at
h = 5e-5). B1-d is therefore checked on [1.4, 2.4] s at 1e-4 and on the spec's [1.4, 2.5] s at
5e-5 (slow)."""
from functools import lru_cache

import numpy as np
import pytest

from obs_mujoco import Run, Scenario, simulate
from obs_mujoco.claims import evaluate
from obs_mujoco.models.ch05_chained import printed_chained, to_chained
from obs_mujoco.scenarios.ch05 import at, window_max, zero_dynamics_gain


@lru_cache(maxsize=None)
def _run(name: str, items: tuple) -> Run:
    return simulate(Scenario.make(name, settings=dict(items)), raise_on_divergence=False)


def run(name: str, **s) -> Run:
    return _run(name, tuple(sorted(s.items())))


def unicycle_test(transform, v_lat: float = 0.0) -> float:
    """Worst mismatch of finite-difference chained derivatives along random unicycle motion."""
    rng = np.random.default_rng(0)
    worst, h = 0.0, 1e-6
    for _ in range(50):
        x, y, th = rng.uniform(-2, 2, 3)
        w1, w2 = rng.uniform(-1, 1, 2)
        move = lambda s: (x + s * (w1 * np.cos(th) - v_lat * np.sin(th)),
                          y + s * (w1 * np.sin(th) + v_lat * np.cos(th)), th + s * w2)
        c0 = transform(*move(0.0), w1, w2)
        dc = (transform(*move(h), w1, w2)[:3] - transform(*move(-h), w1, w2)[:3]) / (2 * h)
        expected = np.array([c0[3], c0[4], c0[1] * c0[3] - v_lat])
        worst = max(worst, float(np.max(np.abs(dc - expected))))
    return worst


def test_A1_corrected_transformation_and_lateral_drift():
    assert unicycle_test(to_chained) < 1e-6
    assert unicycle_test(to_chained, v_lat=0.3) < 1e-6   # a lateral drift enters x3' only


def test_A2_printed_transformation_fails_for_heading_from_x():
    assert unicycle_test(printed_chained) > 0.1


def test_B1_a_initial_values():
    r = run("ch05.b1", duration=0.01)
    assert at(r, "sigma1", 0) == pytest.approx(-1.0) and at(r, "s", 0) == pytest.approx(1.5)
    assert at(r, "sigma2", 0) == pytest.approx(-2.0, abs=0.1)
    assert -10 < at(r, "sigma3", 0) < -2.5


def test_B1_b_to_e_book_benchmark():
    r = run("ch05.b1")
    t, S = r.t, r.arrays["signals"]
    k = int(np.argmax(S["x1e"]))
    assert S["x1e"][k] > 1.0 and t[k] < 0.2                                          # b
    assert window_max(r, "x1e", 1.2, 3.8) < 1e-3
    k = int(np.argmin(r["y/u1"]))
    assert -2 < r["y/u1"][k] < -1 and 0.3 < t[k] < 0.5
    late = t >= 1.2
    assert np.max(np.abs(r["y/u1"][late] - S["u1d"][late])) < 1e-3
    assert window_max(r, "s", 0.3, 2.5) < 1e-2                                        # c
    assert window_max(r, "sigma3", 1.4, 2.4) < 1e-2                                   # d
    assert window_max(r, "sigma2", 1.8, 2.5) < 1e-2
    assert window_max(r, "sigma1", 1.7, 2.5) < 1e-3
    inside = (t >= 1.7) & (t <= 2.5)                                                  # e
    assert np.max(np.abs(S["x2e"][inside] + S["x3e"][inside])) < 1e-3
    assert np.min(S["x3e"][(t >= 1.5) & (t <= 2.5)]) > 0.9
    assert at(r, "x3e", 3.0) > 10
    assert r.diverged_at is not None and r.diverged_at < 4.0
    assert all(np.all(np.isfinite(a)) for g in r.arrays.values() for a in g.values())
    assert "bound 1e+06" in r.meta["divergence"]


def test_B1_e_zero_dynamics_change_sign_at_2_07_s():
    t = np.linspace(0, 4, 40001)
    c = zero_dynamics_gain(t)
    assert t[np.argmax(c < 0)] == pytest.approx(2.07, abs=0.01)
    assert np.trapezoid(c[t >= 2], t[t >= 2]) == pytest.approx(-12, abs=1.5)


@pytest.mark.slow
def test_B1_d_f_at_half_the_step():
    fine, coarse = run("ch05.b1", h=5e-5, duration=2.6), run("ch05.b1", duration=2.6)
    assert window_max(fine, "sigma3", 1.4, 2.5) < 1e-2                                # d
    assert abs(at(fine, "x3e", 2.0) - at(coarse, "x3e", 2.0)) < 1e-3                 # f


def test_B1_g_plotted_signals_inside_the_book_axes():
    r = run("ch05.b1")
    early = r.t <= 2.0
    axes = {"x1e": (-1, 2), "sigma1": (-1, 2), "sigma2": (-5, 10), "sigma3": (-100, 200)}
    for name, (lo, hi) in axes.items():
        x = r[f"signals/{name}"][early]
        assert lo <= x.min() and x.max() <= hi, name
    assert -4 <= r["y/u1"][early].min() and r["y/u1"][early].max() <= 2
    assert -2 <= r["y/u2"][early].min() and r["y/u2"][early].max() <= 2
    s = r["signals/s"][(r.t > 0.1) & early]
    assert -2 <= s.min() and s.max() <= 1


def test_B1F_filter_mode():
    r = run("ch05.b1", mode="filter", obs="sat")
    inside = (r.t >= 0.5) & (r.t <= 2.5)
    assert np.max(np.abs(r["signals/d_F"] - r["signals/truth.d"])[inside]) < 0.15    # a
    assert window_max(r, "sigma1", 1.5, 2.5) < 0.05                                   # b
    assert at(r, "x3e", 3.0) > 10


def test_B0_f_zero_is_bounded_but_not_zero():
    r = run("ch05.b0")
    assert r.diverged_at is None                                                       # a
    assert window_max(r, "x1e", 1.2, 4.0) < 1e-3
    assert window_max(r, "sigma3", 1.5, 4.0) < 1e-2
    assert window_max(r, "sigma1", 2.5, 4.0) < 1e-3
    assert abs(at(r, "x2e", 4.0) + at(r, "x3e", 4.0)) < 1e-3                          # b
    assert 0 < at(r, "x3e", 4.0) < 1
    assert window_max(r, "s", 0.2, 4.0) < 0.06                                        # c
    assert window_max(r, "s", 0.2, 4.0) > 1e-3


def test_exact_form_runs_and_keeps_the_defect():
    r = run("ch05.b1", form="exact", duration=3.2)
    assert window_max(r, "x1e", 1.2, 3.2) < 1e-3 and at(r, "x3e", 3.0) > 10


def test_claims_ledger(tmp_path):
    status = {r.claim.id: r.status for r in evaluate("ch05", tmp_path)}
    assert status == {"5.2-A": "reproduced", "5.2-BC": "not reproduced", "5.3": "reproduced",
                      "5.4-A": "reproduced", "5.4-B": "not reproduced", "B0": "reconstructed",
                      "DOB": "reconstructed"}
    assert (tmp_path / "5.2-BC.png").is_file()
