"""Syntheses on cvxpy (CLARABEL first, SCS as fallback), each returning a certificate."""
from .lmi import SOLVERS, Certificate, decay_rate_state_feedback, solve, sym

__all__ = ["SOLVERS", "Certificate", "decay_rate_state_feedback", "solve", "sym"]
