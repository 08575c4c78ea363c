"""Detection and isolation from a finished run (README#fdi): the GLR alarm against a threshold
calibrated on fault-free runs, the isolation decision among the six fine sets, and whether the
fault had any effect.

    alarm: the first t_k > 20 s with g_k > h
    b_j = mean of e_y,j over [t_a - 10 s, t_a - 1 s],   J_j(t) = RMS over [t_a, t] of ||e_y,j - b_j||
    decision = argmin over {S2, S3, S4, S5, S14, S23} of J_j(t_a + 5 s); isolation time: from the
    fault to the last change of the running argmin on [t_a, t_a + 5 s]
    effective: mean |u_applied,k - u_cmd,k| over the 5 s after t_f >= 0.005
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...run import Run
from .model import FINE_SETS, SETS

T_ARMED = 20.0  # s: the detector is armed after the transient
WINDOW = 5.0  # s: isolation window after the alarm
BIAS = (10.0, 1.0)  # s before the alarm: the bias window
EFFECT_MIN = 0.005  # mean ON-time change that makes a fault effective
DETECTION_WINDOW = 10.0  # s: a fault detected within it counts as detected (Monte Carlo, atlas)


def alarm_time(run: Run, threshold: float) -> float | None:
    g = run["signals/detector.glr"]
    hit = np.nonzero((run.t > T_ARMED) & (g > threshold))[0]
    return float(run.t[hit[0]]) if len(hit) else None


def max_glr(run: Run) -> float:
    """The largest statistic once armed (what the threshold is calibrated on)."""
    armed = run["signals/detector.glr"][run.t > T_ARMED]
    return float(armed.max()) if len(armed) else float("nan")


@dataclass(frozen=True)
class Isolation:
    decision: str
    time: float  # s, from the fault (NaN without a fault)
    J: dict[str, float]  # J_j(t_a + 5 s), every set
    s1_consistent: bool


def isolate(run: Run, t_alarm: float, t_fault: float | None) -> Isolation:
    t = run.t
    bias = (t >= t_alarm - BIAS[0]) & (t <= t_alarm - BIAS[1])
    after = (t >= t_alarm) & (t <= t_alarm + WINDOW)
    running = {}
    for name in SETS:
        e = run[f"signals/uio.e_{name}"]
        b = e[bias].mean(axis=0) if bias.any() else np.zeros(3)
        sq = np.sum((e[after] - b) ** 2, axis=1)
        running[name] = np.sqrt(np.cumsum(sq) / np.arange(1, len(sq) + 1))
    fine = np.array([running[n] for n in FINE_SETS])
    best = np.argmin(fine, axis=0)
    changes = np.nonzero(best[1:] != best[:-1])[0]
    settled = t[after][changes[-1] + 1] if len(changes) else t[after][0]
    J = {n: float(v[-1]) for n, v in running.items()}
    pairs = [J[n] for n in ("S2", "S3", "S4", "S5")]
    return Isolation(
        FINE_SETS[int(best[-1])],
        float(settled - t_fault) if t_fault is not None else float("nan"),
        J,
        J["S1"] < float(np.median(pairs)),
    )


def fault_effect(run: Run, thruster: int, t_fault: float) -> float:
    """Mean |u_applied - u_cmd| of the faulty thruster over the 5 s after the fault."""
    name = f"u{thruster}"
    window = (run.t >= t_fault) & (run.t < t_fault + WINDOW)
    applied = run.arrays["signals"].get(f"u_applied.{name}")
    if applied is None or not window.any():
        return 0.0
    return float(np.mean(np.abs(applied[window] - run[f"u/{name}"][window])))


def correct_sets(thruster: int) -> tuple[str, ...]:
    """The fine set(s) a fault on ``thruster`` belongs to."""
    return tuple(n for n in FINE_SETS if thruster in SETS[n])


def diagnosis(run: Run) -> dict[str, float]:
    """The scenario's figures of merit (run.json and campaign rows): max GLR, alarm, detection
    delay, false alarm, isolation decision (index into S2, S3, S4, S5, S14, S23) and its
    correctness and time, fault effect."""
    s = run.meta["settings"]
    threshold, fault = float(s["threshold"]), str(s["fault"])
    t_f = float(s["fault_time"]) if fault != "none" else None
    t_a = alarm_time(run, threshold)
    out = {
        "glr_max": max_glr(run),
        "alarm": np.nan if t_a is None else t_a,
        "false_alarm": float(t_a is not None and (t_f is None or t_a < t_f)),
        "detected": float(t_a is not None and t_f is not None and t_a >= t_f),
        "delay": np.nan,
        "decision": np.nan,
        "correct": np.nan,
        "isolation_time": np.nan,
        "effect": np.nan,
        "s1_consistent": np.nan,
    }
    if t_f is not None:
        k = int(s["thruster"])
        out["effect"] = fault_effect(run, k, t_f)
        if out["detected"] and t_a is not None:
            iso = isolate(run, t_a, t_f)
            out.update(
                delay=t_a - t_f,
                decision=float(FINE_SETS.index(iso.decision)),
                correct=float(iso.decision in correct_sets(k)),
                isolation_time=iso.time,
                s1_consistent=float(iso.s1_consistent),
            )
    return out
