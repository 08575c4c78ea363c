"""Chapter 2's syntheses (book Table 2.1): the TS-v and TS-I PDC gains and the TS-obs gains for
the slow, nominal and fast designs, each cached by a hash of its inputs and verified again on
every load (poles inside their regions)."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ...errors import SynthesisInfeasible
from ...synthesis.cache import cached
from ...synthesis.ts_lmi import Region, neighbour_pairs, observer_design, pdc_design
from .model import TAU_WIND, ts_model

DESIGNS = ("slow", "nominal", "fast")
RADIUS = {"slow": 0.8, "nominal": 1.0, "fast": 1.2}
ALPHA_OBS = {"slow": 0.5, "nominal": 0.7, "fast": 0.8}
DAMPING = 0.7
#: the book's attained attenuation of Table 2.1
BOOK_GAMMA = {
    "ts_i": {"slow": 0.1405, "nominal": 0.0907, "fast": 0.0651},
    "ts_v": {"slow": 0.0505, "nominal": 0.0403, "fast": 0.0335},
}
BOOK_EPS = 42.0
#: the bounds the book derives BOOK_EPS from (Section 4.3): x_max = [ω, v], e_max (rad/s, m/s)
X_MAX = np.array([1.5, 35.0])
E_MAX = np.array([0.5, 0.5])
Q_BOOK = 1e-4 * np.eye(2)
C_OBS = np.array([[1.0, 0.0]])
HALVINGS = 10


def _matrices(loop: str, torque: str) -> tuple[list, list, list]:
    m = ts_model(torque)
    return m.ts_v() if loop == "ts_v" else m.ts_i()


@lru_cache(maxsize=16)
def control(loop: str, design: str, torque: str = "constant_torque") -> dict:
    """(2.31) on the (2.59) pairs and (2.26) with α = 0 on the (2.60) pairs, then the gain
    optimisation: {"K": [K_j], "gamma", "poles", "first_poles", "optimised", ...}."""
    A, B, D = _matrices(loop, torque)
    region = Region(0.0, RADIUS[design], DAMPING)
    pairs = (neighbour_pairs(len(A), 2), neighbour_pairs(len(A), 6))

    def compute() -> dict:
        d = pdc_design(A, B, D, region, *pairs, name=f"{loop} {design}")
        return {
            "K": d.gains,
            "gamma": d.gamma,
            "poles": d.poles,
            "first_poles": d.first_poles,
            "optimised": d.optimised,
            "solver": d.solver,
            "status": d.status,
        }

    def verify(res: dict) -> bool:
        poles = np.concatenate([np.linalg.eigvals(A[i] - B[i] @ res["K"][j]) for i, j in pairs[0]])
        stable = (
            max(np.linalg.eigvals(A[i] - B[i] @ res["K"][j]).real.max() for i, j in pairs[1]) < 0
        )
        return region.contains(poles) and stable

    return cached(
        f"ch02_{loop}_{design}",
        {"A": A, "B": B, "D": D, "r": region.r, "D_ratio": DAMPING, "pairs": pairs},
        compute,
        verify,
    )


def _observer(design: str, eps: float, solvers: tuple[str, ...] | None = None) -> dict:
    A = ts_model().ts_obs(TAU_WIND)
    region = Region(ALPHA_OBS[design], RADIUS[design], DAMPING)

    def compute() -> dict:
        try:
            d = observer_design(
                A, C_OBS, region, eps, Q_BOOK, name=f"ts_obs {design}", solvers=solvers
            )
        except SynthesisInfeasible as exc:
            return {"feasible": False, "status": exc.status}
        return {
            "feasible": True,
            "L": d.gains,
            "poles": d.poles,
            "first_poles": d.first_poles,
            "optimised": d.optimised,
            "solver": d.solver,
            "status": d.status,
        }

    def verify(res: dict) -> bool:
        if not res["feasible"]:
            return True
        poles = np.concatenate(
            [np.linalg.eigvals(A[i] - res["L"][i] @ C_OBS) for i in range(len(A))]
        )
        return region.contains(poles)

    return cached(
        f"ch02_ts_obs_{design}",
        {"A": A, "alpha": region.alpha, "r": region.r, "eps": eps, "Q": Q_BOOK, "solvers": solvers},
        compute,
        verify,
    )


@lru_cache(maxsize=4)
def eps_max(design: str) -> float:
    """The largest ISS margin ε with (2.43) and (2.37) feasible: bisection on [0, 0.5], each
    probe solved by CLARABEL alone (a status other than optimal counts as infeasible: SCS runs
    for minutes near the boundary)."""
    lo, hi = 0.0, 0.5
    for _ in range(HALVINGS):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _observer(design, mid, ("CLARABEL",))["feasible"] else (lo, mid)
    return lo


@lru_cache(maxsize=4)
def observer(design: str) -> dict:
    """TS-obs at ε = 0.9 ε_max (README#g5), with ε recorded."""
    eps = 0.9 * eps_max(design)
    return {**_observer(design, eps), "eps": eps}


def book_eps(design: str) -> dict:
    """TS-obs at the book's ε = 42."""
    return _observer(design, BOOK_EPS)
