"""Chapter 9's Monte Carlo study (README#monte-carlo) through the campaign runner: 12 fault-free
runs calibrate the GLR threshold (1.5 x their largest statistic), then 3 fault types x 12
thrusters x 2 truths with the fault time drawn uniformly in [50, 70] s; every run is a Monte
Carlo truth with IMU noise, 100 s. Each stage is a campaign folder (resumable, with its
report); the FDI table is added to the fault campaign's report.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ...campaign import run_campaign
from ...campaign_report import markdown_table, write_report
from ...scenario import Scenario
from .fdi import DETECTION_WINDOW, EFFECT_MIN

CALIBRATION_RUNS = 12
FAULT_TYPES = ("stuck_open", "stuck_closed", "loss")
REPEATS = 2
HORIZON = 100.0
FAULT_WINDOW = (50.0, 70.0)
MARGIN = 1.5
COMMON = {"level": 1, "noise": True, "duration": HORIZON}


def calibration_points() -> list[Scenario]:
    return [
        Scenario.make("ch09.fault", "pid", dict(COMMON, fault="none", seed=seed))
        for seed in range(CALIBRATION_RUNS)
    ]


def fault_points(threshold: float, seed: int = 0) -> list[Scenario]:
    """One point per (fault type, thruster, repeat), each with its own truth seed and a fault
    time drawn from ``seed``."""
    rng = np.random.default_rng(seed)
    out = []
    for i, (kind, k) in enumerate(
        (kind, k) for kind in FAULT_TYPES for k in range(1, 13) for _ in range(REPEATS)
    ):
        out.append(
            Scenario.make(
                "ch09.fault",
                "pid",
                dict(
                    COMMON,
                    fault=kind,
                    thruster=k,
                    seed=1000 + i,
                    threshold=threshold,
                    fault_time=float(rng.uniform(*FAULT_WINDOW)),
                ),
            )
        )
    return out


@dataclass(frozen=True)
class MonteCarlo:
    threshold: float
    calibration: pd.DataFrame
    faults: pd.DataFrame
    folder: Path


def fdi_table(faults: pd.DataFrame) -> pd.DataFrame:
    """Per fault type: runs, effective faults, detected (all / effective / within 10 s),
    median and max detection delay, correct isolations among the detected effective ones,
    median and max isolation time, false alarms."""
    rows = {}
    for kind in FAULT_TYPES:
        d = faults[faults["setting.fault"] == kind]
        eff = d[d["scenario.effect"] >= EFFECT_MIN]
        det = eff[eff["scenario.detected"] == 1.0]
        ok = det[det["scenario.correct"] == 1.0]
        rows[kind] = {
            "runs": len(d),
            "effective": len(eff),
            "detected": int(det.shape[0]),
            "detected_10s": int((det["scenario.delay"] <= DETECTION_WINDOW).sum()),
            "delay_median_s": float(det["scenario.delay"].median()),
            "delay_max_s": float(det["scenario.delay"].max()),
            "isolated_correctly": int(ok.shape[0]),
            "isolation_median_s": float(ok["scenario.isolation_time"].median()),
            "isolation_max_s": float(ok["scenario.isolation_time"].max()),
            "false_alarms": int((d["scenario.false_alarm"] == 1.0).sum()),
            "without_effect": int(len(d) - len(eff)),
        }
    return pd.DataFrame.from_dict(rows, orient="index")


def run_monte_carlo(folder: Path, workers: int = 2) -> MonteCarlo:
    """Both campaigns in ``folder`` (``calibration/``, ``faults/``), their reports, and the FDI
    table appended to the fault campaign's report."""
    cal = run_campaign(
        calibration_points(), folder / "calibration", workers=workers, varied=["seed"]
    )
    write_report(folder / "calibration")
    threshold = MARGIN * float(cal["scenario.glr_max"].max())
    faults = run_campaign(
        fault_points(threshold), folder / "faults", workers=workers, varied=["fault", "thruster"]
    )
    report = write_report(folder / "faults")
    table = fdi_table(faults)
    with report.open("a") as f:
        f.write(
            f"\n## Detection and isolation (threshold h = {threshold:.4g}, 1.5 x the largest "
            f"fault-free statistic of {CALIBRATION_RUNS} runs)\n\n"
        )
        f.write(markdown_table(table) + "\n")
    return MonteCarlo(threshold, cal, faults, folder)
