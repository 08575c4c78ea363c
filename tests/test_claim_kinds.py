"""The declared kinds of ledger row (obs_mujoco/claim_kinds.py): one declaration gives the
criterion text, the check and the figure, with the threshold and the window written once."""
import numpy as np
import pytest

from obs_mujoco import Scenario
from obs_mujoco.claim_kinds import Also, Signal, Window, bound, largest, printed
from obs_mujoco.claims import NOT_REPRODUCED, REPRODUCED
from obs_mujoco.run import Run

T = np.linspace(0.0, 10.0, 101)
SC = Scenario("demo.pendulum.ode")


def decaying(rate: float) -> Run:
    """|e| = exp(-rate t) on two components (the second half as large), q = 0.3."""
    e = np.exp(-rate * T)
    return Run(T, {"signals": {"e": np.column_stack([e, -0.5 * e])},
                   "y": {"q": np.full(len(T), 0.3)}}, meta={"time_unit": "s"})


E = Signal("e", "rad", lambda run: run["signals/e"])


def test_a_bound_row_checks_the_largest_value_on_its_window_and_its_further_conditions():
    row = bound(id="B", text="converges", book_value=None, where="Fig 1", run=("r", SC),
                signal=E, limit=1e-2, window=Window(4.0), title="t",
                measured="max |e| on {window} s = {value:.2e} rad",
                also=(Also("max |q| = {value:.1f} rad", lambda r: float(r["y/q"].max()),
                           lambda q: q <= 0.5, "max |q| <= 0.5 rad"),))
    assert row.criterion == "max |e| on [4, the run's end] < 0.01 rad and max |q| <= 0.5 rad"
    fast, slow = decaying(2.0), decaying(0.5)
    assert largest(fast, E, Window(4.0)) == pytest.approx(np.exp(-8.0))
    out = row.check({"r": fast})
    assert out.holds and out.measured == f"max |e| on [4, 10] s = {np.exp(-8.0):.2e} rad; " \
                                         f"max |q| = 0.3 rad"
    assert row.status(out) == REPRODUCED
    assert row.status(row.check({"r": slow})) == NOT_REPRODUCED        # exp(-2) > 1e-2
    tight = bound(id="B2", text="", book_value=None, where="", run=("r", SC), signal=E,
                  limit=1.0, window=Window(0.0, 1.0), title="t", measured="{value}",
                  also=(Also("{value}", lambda r: 0.9, lambda q: q <= 0.5),))
    assert not tight.check({"r": fast}).holds                          # the Also fails it


def test_a_printed_row_compares_the_value_at_its_time_with_the_book_number(tmp_path):
    gain = Signal("G", "1", lambda run: 2.0 * (1 - np.exp(-run.t)))
    row = printed(id="P", text="final gain", book_value="“G = 2.1”", where="Fig 2",
                  run=("r", SC), signal=gain, book=2.1, at=10.0, title="t",
                  measured="G(10) = {value:.3f} ({percent:+.1f} % of {book})")
    out = row.check({"r": decaying(1.0)})
    value = 2.0 * (1 - np.exp(-10.0))
    assert out.measured == f"G(10) = {value:.3f} ({100 * (value / 2.1 - 1):+.1f} % of 2.1)"
    assert out.holds and row.criterion == "G(10) within 10% of 2.1"
    strict = printed(id="P2", text="", book_value=None, where="", run=("r", SC), signal=gain,
                     book=2.1, at=10.0, title="t", measured="{value}", tolerance=0.01)
    assert not strict.check({"r": decaying(1.0)}).holds                # 4.8 % off
    assert row.figure({"r": decaying(1.0)}, tmp_path / "p.png").stat().st_size > 1000


def test_the_bound_figure_draws_the_limit_and_the_window(tmp_path):
    row = bound(id="B", text="", book_value=None, where="", run=("r", SC), signal=E,
                limit=1e-2, window=Window(4.0), title="ch test", measured="{value}",
                shown=(("y/q", "y/q"),))
    path = row.figure({"r": decaying(2.0)}, tmp_path / "b.png")
    assert path.stat().st_size > 1000


def test_a_gap_signal_is_the_difference_of_its_two_arrays_and_draws_them():
    run = Run(T, {"y": {"u": 2.0 * T}, "signals": {"ud": T}}, meta={"time_unit": "s"})
    gap = Signal.gap("u - ud", "1", "y/u", "signals/ud")
    assert np.array_equal(gap.of(run), T) and gap.pair == ("y/u", "signals/ud")
    row = bound(id="G", text="", book_value=None, where="", run=("r", SC), signal=gap,
                limit=11.0, window=Window(0.0), title="t", measured="{value:g}")
    assert row.check({"r": run}).measured == "10"
