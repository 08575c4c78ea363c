"""Quantities of chapter 8 computed from runs: the attitude error angle, the true lumped
disturbance T*_d (8.29), (8.31), effort, reaching control and chattering over windows of orbits,
the reaching-condition envelope (8.55), and the figures of merit ``compare`` shows."""

from __future__ import annotations

from math import sqrt

import numpy as np

from controllers.magnetic_smc import MagneticSMCGains

from ...metrics import rms
from ...run import Run
from .environment import error_angle
from .model import DISTURBANCES, Inertia

PERIOD = 5939.0  # orbital period T (s)
#: the book's gains of the magnetic SMC (the envelope (8.55) is stated for them)
BOOK_GAINS = MagneticSMCGains()


def window(run: Run, t0_T: float, t1_T: float) -> np.ndarray:
    return (run.t >= t0_T * PERIOD) & (run.t <= t1_T * PERIOD)


def attitude_error_deg(run: Run) -> np.ndarray:
    return np.degrees(error_angle(run["state/q4"]))


def mean_dipole(run: Run, mask: np.ndarray) -> float:
    return float(np.mean(np.linalg.norm(run.stack("u", ["M1", "M2", "M3"])[mask], axis=1)))


def rms_reach(run: Run, mask: np.ndarray) -> float:
    """RMS of |u_reach| over the window (metrics.rms)."""
    return rms(run["signals/u_reach"][mask])


def chattering(run: Run, mask: np.ndarray) -> float:
    """RMS of |ω(t_{k+1}) - ω(t_k)| over the window (metrics.rms)."""
    w = run.stack("state", ["w1", "w2", "w3"])
    return rms(np.diff(w, axis=0)[mask[1:]])


def true_lumped_disturbance(run: Run, ideal_inertia: bool = False) -> np.ndarray:
    """T*_d = T_d + T*_unc (8.29), (8.31) with the run's u_eq and the true inertia."""
    inertia = Inertia()
    J = inertia.Jn if ideal_inertia else inertia.J_true()
    dJ, Jinv = J - inertia.Jn, np.linalg.inv(J)
    w = run.stack("state", ["w1", "w2", "w3"])
    B = run.stack("y", ["B1", "B2", "B3"])
    Td = sum(run[f"signals/truth.{n}"] for n in DISTURBANCES)
    ueq = run["signals/u_eq"]
    CBu = ueq - B * (np.sum(B * ueq, axis=1) / np.sum(B * B, axis=1))[:, None]
    inner = -np.cross(w, w @ J.T) + Td + CBu
    return Td - np.cross(w, w @ dJ.T) - inner @ (dJ @ Jinv).T


def envelope(run: Run, S: float, gains: MagneticSMCGains = BOOK_GAINS) -> np.ndarray:
    """Right-hand side of (8.55) at every sample."""
    inertia, n = Inertia(), 2 * np.pi / PERIOD
    L1, L2, Jmax = inertia.L1, inertia.L2, inertia.Jmax
    w = np.linalg.norm(run.stack("state", ["w1", "w2", "w3"]), axis=1)
    q = np.linalg.norm(run.stack("state", ["q1", "q2", "q3"]), axis=1)
    s = np.linalg.norm(run["signals/s"], axis=1)
    return (L2 / L1) * (
        (L1 + (2 + inertia.dJ1_bar) * Jmax) * w**2
        + Jmax * gains.kq / 2 * w
        + sqrt(3) * run["signals/kss"]
        + gains.ks * s
        + n * Jmax * gains.kq * gains.kintq * q
        + sqrt(3) * S
    )


def comparison(base: Run, dob: Run, t0_T: float, t1_T: float) -> dict[str, float]:
    mb, md = window(base, t0_T, t1_T), window(dob, t0_T, t1_T)
    est = np.abs(dob["signals/T_star_d"] - dob["signals/T_hat"])[md]
    return {
        "effort_ratio": mean_dipole(base, mb) / mean_dipole(dob, md),
        "reach_ratio": rms_reach(base, mb) / rms_reach(dob, md),
        "chatter_ratio": chattering(base, mb) / chattering(dob, md),
        "q_gap": float(
            np.max(
                np.abs(
                    base.stack("state", ["q1", "q2", "q3", "q4"])
                    - dob.stack("state", ["q1", "q2", "q3", "q4"])
                )
            )
        ),
        "s_dob": float(np.max(np.abs(dob["signals/s"][md]))),
        "estimation_error": float(np.max(est)),
        "T_star_max": float(np.max(np.abs(dob["signals/T_star_d"][md]))),
    }


#: the units of :func:`figures_of_merit` (the window starts in orbital periods T)
MERIT_UNITS = (
    ("window_start_T", "T"),
    ("mean_|M_c|_Am2", "A*m^2"),
    ("rms_|u_reach|_Nm", "N*m"),
    ("rms_|dω|_rad_s", "rad/s"),
    ("final_error_deg", "deg"),
)


def figures_of_merit(run: Run) -> dict[str, float]:
    """Effort, reaching control and chattering from 1 T on (from 0.5 T on shorter runs)."""
    start = 1.0 if run.t[-1] >= 1.5 * PERIOD else min(0.5, 0.5 * run.t[-1] / PERIOD)
    m = window(run, start, run.t[-1] / PERIOD)
    return {
        "window_start_T": start,
        "mean_|M_c|_Am2": mean_dipole(run, m),
        "rms_|u_reach|_Nm": rms_reach(run, m),
        "rms_|dω|_rad_s": chattering(run, m),
        "final_error_deg": float(attitude_error_deg(run)[-1]),
    }
