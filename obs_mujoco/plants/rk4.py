"""Compiled classical RK4 for ODE plants whose right-hand side is a numba function
``f(t, x, u, p) -> x'`` (``p``: the plant's parameter array). The stage scheme is that of
:meth:`OdePlant.advance`: u held, stages at t, t + h/2, t + h/2, t + h; the slice
``norm_lo:norm_hi`` of the state (a quaternion) is renormalised after each step if
``norm_lo >= 0``.

:func:`rk4_steps` is inlined into its caller, so a model that defines its stepper at module
level, calling ``rk4_steps(rhs, ...)`` with its own ``rhs`` under ``@njit(cache=True)``, gets
machine code that numba's cache keeps between processes. :func:`rk4_stepper` builds a stepper
for any compiled ``f`` at run time instead (a closure: numba cannot cache it, so it is compiled
in every process, a few seconds).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache

import numpy as np
from numba import njit

#: a compiled right-hand side f(t, x, u, p), and n RK4 steps of it, steps(t0, x, u, p, h, n)
Rhs = Callable[[float, np.ndarray, np.ndarray, np.ndarray], np.ndarray]
Steps = Callable[[float, np.ndarray, np.ndarray, np.ndarray, float, int], np.ndarray]


@njit(inline="always")
def rk4_steps(
    f: Rhs,
    t0: float,
    x: np.ndarray,
    u: np.ndarray,
    p: np.ndarray,
    h: float,
    n: int,
    norm_lo: int,
    norm_hi: int,
) -> np.ndarray:
    """``n`` RK4 steps of x' = f(t, x, u, p) from ``t0`` with step ``h``."""
    for i in range(n):
        t = t0 + i * h
        k1 = f(t, x, u, p)
        k2 = f(t + 0.5 * h, x + (0.5 * h) * k1, u, p)
        k3 = f(t + 0.5 * h, x + (0.5 * h) * k2, u, p)
        k4 = f(t + h, x + h * k3, u, p)
        x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if norm_lo >= 0:
            x[norm_lo:norm_hi] = x[norm_lo:norm_hi] / np.sqrt(np.sum(x[norm_lo:norm_hi] ** 2))
    return x


@cache
def rk4_stepper(f: Rhs, norm_lo: int = -1, norm_hi: int = -1) -> Steps:
    """``steps(t0, x, u, p, h, n)`` for the compiled ``f`` (compiled once per process)."""

    @njit
    def steps(
        t0: float, x: np.ndarray, u: np.ndarray, p: np.ndarray, h: float, n: int
    ) -> np.ndarray:
        return rk4_steps(f, t0, x, u, p, h, n, norm_lo, norm_hi)

    return steps
