import numpy as np
import pytest

from obs_mujoco import metrics as M

t = np.linspace(0.0, 10.0, 100001)


def test_integral_metrics_of_an_exponential():
    e = np.exp(-t)
    assert M.iae(t, e) == pytest.approx(1 - np.exp(-10), rel=1e-8)
    assert M.ise(t, e) == pytest.approx((1 - np.exp(-20)) / 2, rel=1e-8)
    assert M.itae(t, e) == pytest.approx(1 - 11 * np.exp(-10), rel=1e-8)
    assert M.max_abs(-e) == 1.0


def test_settling_time_and_rms():
    e = np.exp(-t)
    assert M.settling_time(t, e, 0.02) == pytest.approx(np.log(50), abs=2e-4)
    assert M.settling_time(t, np.sin(t), 0.5) is None
    assert M.rms(np.sin(2 * np.pi * t[:-1] / 10)) == pytest.approx(np.sqrt(0.5), rel=1e-6)


def test_input_metrics():
    u = np.column_stack([np.where(np.arange(len(t)) % 2, 1.0, -1.0), np.full(len(t), 2.0)])
    assert M.total_variation(u) == pytest.approx(2.0 * (len(t) - 1))
    assert M.peak_input(u) == 2.0
    assert M.control_energy(t, u) == pytest.approx(5.0 * 10, rel=1e-9)


def test_detection_delay_and_false_alarms():
    alarm = ((t > 2.0) & (t < 2.5)) | ((t > 3.0) & (t < 3.1)) | (t >= 6.25)
    assert M.detection_delay(t, alarm, 6.0) == pytest.approx(0.25, abs=1e-4)
    assert M.false_alarms(t, alarm, 6.0) == 2
    assert M.detection_delay(t, np.zeros_like(t), 6.0) is None


def test_estimation_error_rms():
    assert M.estimation_error_rms(np.full(4, 3.0), np.full(4, 1.0)) == 2.0


def _run_with(t: np.ndarray, e: np.ndarray, metrics_from: float = -1.0):
    from obs_mujoco import Run
    return Run(t, {"y": {"x": e}, "r": {"xr": np.zeros_like(e)}, "u": {"u": -e}},
               {}, {"tracking": [("y/x", "r/xr")], "settings": {"metrics_from": metrics_from}})


def test_tracking_metrics_are_over_the_stated_window():
    t = np.arange(0, 10.0001, 0.01)
    e = np.where(t < 1, -0.5, 0.01 * np.sin(7 * t))          # sign-changing, a transient
    m = M.run_metrics(_run_with(t, e))["y/x"]
    late = t >= 5.0
    assert m["max"] == pytest.approx(np.abs(e[late]).max(), rel=0, abs=0)
    assert m["rms"] == pytest.approx(np.sqrt(np.mean(e[late] ** 2)), rel=1e-15)
    m2 = M.run_metrics(_run_with(t, e, metrics_from=0.0))["y/x"]
    assert m2["max"] == 0.5                                  # the transient is in the window
    assert M.metrics_window(_run_with(t, e, 2.5)) == (2.5, 10.0)


def test_settling_time_is_nan_with_a_reason_when_it_never_settles():
    t = np.arange(0, 100.0001, 0.1)
    decaying = np.exp(-t)
    ts, why = M.settled(t, decaying)
    assert ts == pytest.approx(t[np.nonzero(decaying > 0.02)[0][-1] + 1]) and why == ""
    late_kick = np.where(t > 97, 1.0, np.exp(-t))            # leaves its band in the last 5 %
    ts, why = M.settled(t, late_kick)
    assert np.isnan(ts) and "never settles" in why
    notes = M.metric_notes(_run_with(t, late_kick))
    assert "y/x.settling_time" in notes
