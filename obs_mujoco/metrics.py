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


def run_metrics(run: Run, settle_fraction: float = 0.02) -> dict[str, Any]:
    """Tracking metrics for each (measured, reference) pair the scenario declares, and input
    metrics over all inputs. Settling band: ``settle_fraction`` times the peak error."""
    t = run.t
    out: dict[str, Any] = {}
    for measured, ref in run.meta.get("tracking", []):
        e = run[measured] - run[ref]
        out[measured] = {
            "iae": iae(t, e), "ise": ise(t, e), "itae": itae(t, e), "rms": rms(e),
            "max": max_abs(e), "final": float(abs(e[-1])),
            "settling_time": settling_time(t, e, settle_fraction * max_abs(e)),
        }
    if run.arrays["u"]:
        u = run.stack("u", list(run.arrays["u"]))
        out["input"] = {"energy": control_energy(t, u), "peak": peak_input(u),
                        "total_variation": total_variation(u)}
    return out
