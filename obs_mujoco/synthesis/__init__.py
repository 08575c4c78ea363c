"""Syntheses on cvxpy (CLARABEL first, SCS as fallback), each returning a certificate."""

from .lmi import (
    SOLVERS,
    Certificate,
    decay_rate_state_feedback,
    polytopic_observer_gains,
    solve,
    sym,
)
from .uio import UIODesign, decoupling, design_lpv_uio

__all__ = [
    "SOLVERS",
    "Certificate",
    "UIODesign",
    "decay_rate_state_feedback",
    "decoupling",
    "design_lpv_uio",
    "polytopic_observer_gains",
    "solve",
    "sym",
]
