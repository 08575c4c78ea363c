"""Exact answers of the metrics on small hand-computed signals: sign-changing and vector
signals, answers at exact sample times, every field of the run metrics."""
import math

import numpy as np
import pytest

from obs_mujoco.metrics import (SETTLE_BAND, chattering_index, control_energy,
                                detection_delay, estimation_error_rms, false_alarms, iae, ise,
                                itae, max_abs, metric_notes, metrics_window, peak_input, rms,
                                run_metrics, settled, settling_time, total_variation)
from obs_mujoco.run import Run

T = np.array([0.0, 1.0, 2.0, 3.0])
E = np.array([1.0, -2.0, 0.5, -0.5])          # sign-changing


def test_integrals_by_the_trapezoid_rule_of_a_sign_changing_signal():
    assert iae(T, E) == 0.5 * (1 + 2) + 0.5 * (2 + 0.5) + 0.5 * (0.5 + 0.5)     # 3.25
    assert ise(T, E) == 0.5 * (1 + 4) + 0.5 * (4 + 0.25) + 0.5 * (0.25 + 0.25)  # 4.875
    assert itae(T, E) == 0.5 * (0 + 2) + 0.5 * (2 + 1) + 0.5 * (1 + 1.5)        # 3.75
    assert iae(T[:1], E[:1]) == 0.0 and control_energy(T[:1], E[:1]) == 0.0


def test_vector_signals_use_the_euclidean_norm_per_sample():
    e = np.array([[3.0, 4.0], [0.0, -1.0], [-6.0, 8.0]])
    t = np.array([0.0, 1.0, 3.0])
    assert max_abs(e) == 10.0
    assert rms(e) == math.sqrt((25 + 1 + 100) / 3)
    assert iae(t, e) == 0.5 * (5 + 1) + 1.0 * (1 + 10)
    assert control_energy(t, e) == 0.5 * (25 + 1) + 1.0 * (1 + 100)
    assert peak_input(e) == 8.0                          # the largest component, not the norm
    assert total_variation(e) == (3 + 5) + (6 + 9)


def test_rms_max_and_peak_of_a_sign_changing_signal():
    assert rms(E) == math.sqrt((1 + 4 + 0.25 + 0.25) / 4)
    assert max_abs(E) == 2.0 and peak_input(E) == 2.0
    assert total_variation(E) == 3 + 2.5 + 1.0
    assert estimation_error_rms(np.array([1.0, 2.0]), np.array([0.0, 4.0])) == \
        math.sqrt((1 + 4) / 2)


def test_settling_time_is_the_first_sample_after_the_last_exit():
    t = np.arange(6.0)
    e = np.array([1.0, -0.5, 0.05, -0.2, 0.05, 0.01])
    assert settling_time(t, e, 0.1) == 4.0               # last outside at t = 3 (|-0.2|)
    assert settling_time(t, e, 0.2) == 2.0               # 0.2 itself is inside the band
    assert settling_time(t, e, 2.0) == 0.0               # never outside
    assert settling_time(t, np.array([0, 0, 0, 0, 0, 1.0]), 0.5) is None   # outside at the end


def test_settled_needs_the_tail_of_the_run_inside_two_percent_of_the_peak():
    t = np.linspace(0.0, 1.0, 101)
    e = np.where(t < 0.5, 1.0, 0.01)
    assert settled(t, e) == (0.5, "")
    late = np.where(t < 0.97, 1.0, 0.0)                 # inside only over the last 3 %
    ts, why = settled(t, late)
    assert math.isnan(ts) and "never settles" in why and f"{SETTLE_BAND:.0%}" in why
    assert settled(t, np.zeros_like(t)) == (0.0, "")   # a zero error has settled at once
    inside_tail = np.where(t < 0.9, 1.0, 0.0)           # inside over the last 10 %
    assert settled(t, inside_tail) == (t[90], "")


def test_detection_delay_at_exact_sample_times_and_false_alarm_onsets():
    t = np.arange(0.0, 1.0, 0.1)
    alarm = np.array([1, 1, 0, 1, 0, 0, 0, 1, 1, 0])
    assert detection_delay(t, alarm, t[7]) == 0.0               # raised at the fault sample
    assert detection_delay(t, alarm, 0.65) == pytest.approx(t[7] - 0.65, abs=0)
    assert detection_delay(t, np.zeros(10), 0.5) is None
    assert false_alarms(t, alarm, t[7]) == 2                   # onsets at 0 and 0.3
    assert false_alarms(t, alarm, t[1]) == 1
    assert false_alarms(t, np.zeros(10), 1.0) == 0
    assert false_alarms(t, np.ones(10), 1.0) == 1              # one onset, held


def test_chattering_index_exact_cases():
    x = np.arange(10.0)                     # a ramp is its own moving average: 0
    assert chattering_index(x, 3) < 1e-15
    sq = np.array([1.0, -1.0] * 5)          # pure switching, window 2 averages it to 0: 1
    assert chattering_index(sq, 2) == 1.0
    assert chattering_index(np.ones(8), 3) == 0.0              # no variation at all
    mixed = np.arange(10.0) + np.array([0.5, -0.5] * 5)
    core = mixed[0:9]
    smooth = np.convolve(mixed, np.ones(2) / 2, mode="valid")
    expected = np.sum(np.abs(np.diff(core - smooth))) / np.sum(np.abs(np.diff(core)))
    assert chattering_index(mixed, 2) == expected
    two = np.column_stack([sq, x])                             # channels summed
    assert chattering_index(two, 2) == pytest.approx(
        (np.sum(np.abs(np.diff(sq[:9] - 0.0))) + 0.0) /
        (np.sum(np.abs(np.diff(sq[:9]))) + 8.0), rel=1e-15)
    with pytest.raises(ValueError, match="more than 10 samples"):
        chattering_index(sq, 10)


def _run(settings: dict) -> Run:
    t = np.arange(5.0)
    y = np.array([1.0, -1.0, 0.5, -0.25, 0.0])
    return Run(t, {"state": {}, "y": {"q": y}, "u": {"a": np.array([1.0, -1.0, 2.0, 0.0, 0.0]),
                                                    "b": np.zeros(5)},
                   "r": {"qd": np.zeros(5)}, "w": {}, "signals": {}}, {},
               {"tracking": [("y/q", "r/qd")], "settings": settings})


def test_metrics_window_defaults_to_the_second_half_and_is_clipped_to_the_run():
    assert metrics_window(_run({})) == (2.0, 4.0)
    assert metrics_window(_run({"metrics_from": -1.0})) == (2.0, 4.0)
    assert metrics_window(_run({"metrics_from": 1.0})) == (1.0, 4.0)
    assert metrics_window(_run({"metrics_from": 0.0})) == (0.0, 4.0)
    assert metrics_window(_run({"metrics_from": 9.0})) == (4.0, 4.0)


def test_run_metrics_every_field():
    m = run_metrics(_run({"metrics_from": 2.0}))
    q = m["y/q"]
    ew = np.array([0.5, -0.25, 0.0])                  # samples at t = 2, 3, 4
    assert q["iae"] == 0.5 * (0.5 + 0.25) + 0.5 * (0.25 + 0.0)
    assert q["ise"] == 0.5 * (0.25 + 0.0625) + 0.5 * 0.0625
    assert q["itae"] == 0.5 * (0 + 0.25) + 0.5 * (0.25 + 0)   # time from the window start
    assert q["rms"] == math.sqrt(np.mean(ew ** 2)) and q["max"] == 0.5 and q["final"] == 0.0
    assert math.isnan(q["settling_time"])             # enters 2 % of the peak at the last sample
    inp = m["input"]
    assert inp["energy"] == 0.5 * (1 + 1) + 0.5 * (1 + 4) + 0.5 * (4 + 0) + 0.0
    assert inp["peak"] == 2.0 and inp["total_variation"] == 2 + 3 + 2 + 0
    assert list(metric_notes(_run({}))) == ["y/q.settling_time"]


def test_metric_notes_name_only_the_pairs_that_never_settle():
    run = _run({})
    run.t = np.arange(50.0)
    run.arrays = {"state": {}, "u": {}, "w": {}, "signals": {},
                  "y": {"q": np.where(run.t < 10, 1.0, 0.0), "p": np.ones(50)},
                  "r": {"qd": np.zeros(50), "pd": np.zeros(50)}}
    run.meta["tracking"] = [("y/q", "r/qd"), ("y/p", "r/pd")]
    notes = metric_notes(run)
    assert list(notes) == ["y/p.settling_time"] and "never settles" in notes["y/p.settling_time"]
    m = run_metrics(run)
    assert m["y/q"]["settling_time"] == 10.0 and "input" not in m


def test_two_samples_integrate_and_integer_inputs_are_converted_to_float():
    assert iae(np.array([0.0, 2.0]), np.array([1.0, 3.0])) == 4.0
    small = np.array([20, 10], dtype=np.uint8)           # unsigned: differences must not wrap
    assert total_variation(small) == 10.0
    assert ise(np.array([0.0, 1.0]), small) == 0.5 * (400 + 100)
    assert estimation_error_rms(np.array([1], dtype=np.uint8), np.array([3], dtype=np.uint8)) \
        == 2.0
    assert chattering_index(np.array([0, 4, 0, 4, 0], dtype=np.uint8), 2) == 1.0


def test_chattering_index_centres_the_moving_average_and_keeps_small_signals():
    x = np.array([0.0, 0.0, 0.0, 3.0, 3.0, 3.0, 3.0])   # one step, window 3 (centred: lo = 1)
    smooth = np.array([0.0, 1.0, 2.0, 3.0, 3.0])
    core = x[1:6]
    expected = np.sum(np.abs(np.diff(core - smooth))) / np.sum(np.abs(np.diff(core)))
    assert chattering_index(x, 3) == expected == 4.0 / 3.0     # a step counts once more
    tiny = 0.01 * np.array([1.0, -1.0] * 5)              # total variation 0.09 < 1
    assert chattering_index(tiny, 2) == 1.0


def test_settled_at_the_tail_boundary_with_a_run_not_starting_at_zero():
    t = np.arange(10.0, 31.0)                            # 10 .. 30 s; tail = last 1 s
    peak = 10.0
    e = np.where(t < 29.0, peak, 0.0)                    # inside from 29 s = 30 - 0.05 * 20
    assert settled(t, e) == (29.0, "")
    e2 = np.where(t < 30.0, peak, 0.0)
    ts, why = settled(t, e2)
    assert math.isnan(ts) and "(0.2)" in why             # 2 % of the peak 10


def test_runs_without_tracking_or_settings_and_a_nonzero_reference():
    run = Run(np.arange(4.0), {"state": {}, "y": {"q": np.array([2.0, 2.5, 3.0, 3.0])},
                               "u": {}, "r": {"qd": np.array([1.0, 2.0, 3.0, 3.0])}, "w": {},
                               "signals": {}}, {}, {})
    assert run_metrics(run) == {} and metric_notes(run) == {}
    assert metrics_window(run) == (1.5, 3.0)
    run.meta["tracking"] = [("y/q", "r/qd")]
    m = run_metrics(run)["y/q"]
    assert m["max"] == 0.0 and m["final"] == 0.0 and m["rms"] == 0.0    # e = q - qd
    assert m["settling_time"] == 2.0 and metric_notes(run) == {}


def test_chattering_index_aligns_the_average_with_its_centre_sample():
    x = np.array([0.0, 0.0, 1.0, 0.0, 3.0, 3.0, 2.0, 3.0, 3.0])
    smooth = np.convolve(x, np.ones(3) / 3, mode="valid")
    core = x[1:8]                                         # the centre of each window of 3
    expected = np.sum(np.abs(np.diff(core - smooth))) / np.sum(np.abs(np.diff(core)))
    assert chattering_index(x, 3) == expected == pytest.approx(8 / 7, rel=1e-15)


def test_settled_band_scales_with_the_peak_and_the_tail_with_the_span():
    t = np.arange(10.0, 31.0)
    e = np.where(t < 29.0, 10.0, 0.1)                    # 0.1 is inside 2 % of the peak 10
    assert settled(t, e) == (29.0, "")
    t2 = np.array([10.0, 20.0, 29.02, 29.5, 30.0])       # uneven samples: 29.02 is in the tail
    ts, why = settled(t2, np.array([1.0, 1.0, 0.0, 0.0, 0.0]))
    assert math.isnan(ts) and why
