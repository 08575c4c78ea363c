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
