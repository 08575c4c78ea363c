"""Performance metrics of a run (time axis first in every array)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .run import Run


def _trapz(t: np.ndarray, f: np.ndarray) -> float:
    return float(np.trapezoid(f, t)) if len(t) > 1 else 0.0


def _abs(e: np.ndarray) -> np.ndarray:
    """|e| per sample (Euclidean norm across the components of a vector signal)."""
    e = np.asarray(e, dtype=float)
    return np.abs(e) if e.ndim == 1 else np.linalg.norm(e.reshape(len(e), -1), axis=1)


def iae(t: np.ndarray, e: np.ndarray) -> float:
    """Integral of |e| dt."""
    return _trapz(t, _abs(e))


def ise(t: np.ndarray, e: np.ndarray) -> float:
    """Integral of |e|^2 dt."""
    return _trapz(t, _abs(e) ** 2)


def itae(t: np.ndarray, e: np.ndarray) -> float:
    """Integral of t |e| dt."""
    return _trapz(t, t * _abs(e))


def rms(e: np.ndarray) -> float:
    return float(np.sqrt(np.mean(_abs(e) ** 2)))


def max_abs(e: np.ndarray) -> float:
    return float(np.max(_abs(e)))


def settling_time(t: np.ndarray, e: np.ndarray, band: float) -> float | None:
    """First time after which |e| stays within ``band``; None if it never settles."""
    outside = np.nonzero(_abs(e) > band)[0]
    if len(outside) == 0:
        return float(t[0])
    last = outside[-1]
    return None if last == len(t) - 1 else float(t[last + 1])


def control_energy(t: np.ndarray, u: np.ndarray) -> float:
    """Integral of |u|^2 dt."""
    return _trapz(t, _abs(u) ** 2)


def peak_input(u: np.ndarray) -> float:
    return float(np.max(np.abs(u)))


def total_variation(u: np.ndarray) -> float:
    """Sum over samples and channels of |u_{k+1} - u_k| (a chattering measure)."""
    u = np.asarray(u, dtype=float)
    return float(np.sum(np.abs(np.diff(u, axis=0))))


def chattering_index(u: np.ndarray, window: int) -> float:
    """The share of a signal's total variation that is high-frequency: TV(u - ū) / TV(u), ū the
    centred moving average over ``window`` samples (0: smooth; near 1: switching). Channels of a
    2-D ``u`` are summed."""
    u = np.asarray(u, dtype=float).reshape(len(u), -1)
    if len(u) <= window:
        raise ValueError(f"chattering_index needs more than {window} samples, got {len(u)}")
    kernel = np.ones(window) / window
    smooth = np.column_stack([np.convolve(c, kernel, mode="valid") for c in u.T])
    lo = (window - 1) // 2
    core = u[lo : lo + len(smooth)]
    tv = total_variation(core)
    return total_variation(core - smooth) / tv if tv > 0 else 0.0


def estimation_error_rms(estimate: np.ndarray, truth: np.ndarray) -> float:
    return rms(np.asarray(estimate, float) - np.asarray(truth, float))


def detection_delay(t: np.ndarray, alarm: np.ndarray, t_fault: float) -> float | None:
    """Time from the fault to the first alarm at or after it; None if it is never detected."""
    hits = np.nonzero((np.asarray(alarm) > 0) & (t >= t_fault))[0]
    return None if len(hits) == 0 else float(t[hits[0]] - t_fault)


def false_alarms(t: np.ndarray, alarm: np.ndarray, t_fault: float) -> int:
    """Number of alarm onsets (rising edges) before the fault."""
    a = (np.asarray(alarm) > 0) & (t < t_fault)
    onsets = a & ~np.concatenate([[False], a[:-1]])
    return int(np.sum(onsets))


#: the settling band as a fraction of the peak error, and the final part of the run a
#: settled error must spend inside it
SETTLE_BAND, SETTLE_TAIL = 0.02, 0.05


def metrics_window(run: Run) -> tuple[float, float]:
    """[t0, t_end] of the tracking metrics: from the run's ``metrics_from`` setting (in its
    time unit), or over the second half of the run when it is -1 (the default)."""
    t = run.t
    start = float(run.meta.get("settings", {}).get("metrics_from", -1.0))
    t0 = t[-1] / 2 if start < 0 else start
    return float(min(t0, t[-1])), float(t[-1])


def settled(t: np.ndarray, e: np.ndarray) -> tuple[float, str]:
    """The time after which |e| stays within ``SETTLE_BAND`` x its peak, or NaN and the reason
    when it does not stay there over at least the last ``SETTLE_TAIL`` of the run."""
    peak = max_abs(e)
    ts = settling_time(t, e, SETTLE_BAND * peak) if peak > 0 else float(t[0])
    if ts is None or ts > t[-1] - SETTLE_TAIL * (t[-1] - t[0]):
        return float("nan"), (
            f"never settles: |e| leaves ±{SETTLE_BAND:.0%} of its peak "
            f"({SETTLE_BAND * peak:.3g}) within the last "
            f"{SETTLE_TAIL:.0%} of the run"
        )
    return float(ts), ""


def run_metrics(run: Run) -> dict[str, Any]:
    """Tracking metrics for each (measured, reference) pair the scenario declares, over the
    window of :func:`metrics_window` (IAE, ISE, ITAE from its start, RMS, max, final), with the
    settling time of the whole run (:func:`settled`); input metrics (energy, peak, total
    variation) over the whole run, once for all inputs."""
    t = run.t
    t0, _ = metrics_window(run)
    win = t >= t0
    out: dict[str, Any] = {}
    for measured, ref in run.meta.get("tracking", []):
        e = run[measured] - run[ref]
        tw, ew = t[win] - t0, e[win]
        ts, _ = settled(t, e)
        out[measured] = {
            "iae": iae(tw, ew),
            "ise": ise(tw, ew),
            "itae": itae(tw, ew),
            "rms": rms(ew),
            "max": max_abs(ew),
            "final": float(abs(e[-1])),
            "settling_time": ts,
        }
    if run.arrays["u"]:
        u = run.stack("u", list(run.arrays["u"]))
        out["input"] = {
            "energy": control_energy(t, u),
            "peak": peak_input(u),
            "total_variation": total_variation(u),
        }
    return out


def metric_notes(run: Run) -> dict[str, str]:
    """Why a tracking metric is NaN (a settling time that does not exist), per pair."""
    notes = {}
    for measured, ref in run.meta.get("tracking", []):
        _, why = settled(run.t, run[measured] - run[ref])
        if why:
            notes[f"{measured}.settling_time"] = why
    return notes
