"""LMI synthesis on cvxpy: solve with CLARABEL first and SCS as the fallback, and return gains
with a certificate or raise :class:`SynthesisInfeasible` naming the solver status."""

from __future__ import annotations

import contextlib
import ctypes
import io
import os
import sys
import tempfile
import warnings
from collections.abc import Iterator
from contextlib import contextmanager, redirect_stderr, redirect_stdout
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ModelError, SynthesisInfeasible
from ..lazy import lazy_import

if TYPE_CHECKING:
    import cvxpy as cp
else:
    cp = lazy_import("cvxpy")  # loaded at the first synthesis

SOLVERS = ("CLARABEL", "SCS")
#: SCS, a first-order method, stops at 1e-4 by default, far outside verify's tolerance; asked for
#: 1e-9 it meets it or gives up after 20000 iterations (an unscaled model: 5 s)
SOLVER_OPTIONS = {"SCS": {"eps_abs": 1e-9, "eps_rel": 1e-9, "max_iters": 20_000}}
_OK = ("optimal", "optimal_inaccurate")  # cvxpy.OPTIMAL, cvxpy.OPTIMAL_INACCURATE


@contextmanager
def quiet() -> Iterator[None]:
    """Keep a solver's own output off the user's console: what it writes to the standard output
    and error (from C, or through Python's ``sys.stdout``) and cvxpy's warnings (an
    "inaccurate" solution is judged by the certificate the caller checks, not by the solver's
    word)."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(fd) for fd in (1, 2)]
    try:
        with (
            tempfile.TemporaryFile() as sink,
            warnings.catch_warnings(),
            redirect_stdout(io.StringIO()),
            redirect_stderr(io.StringIO()),
        ):
            warnings.simplefilter("ignore")
            for fd in (1, 2):
                os.dup2(sink.fileno(), fd)
            yield
    finally:
        _flush_c_streams()  # what the C library still buffers goes to the sink too
        for fd, old in zip((1, 2), saved):
            os.dup2(old, fd)
            os.close(old)


def _flush_c_streams() -> None:
    """fflush(NULL): the C library's buffered output written out now."""
    with contextlib.suppress(OSError, AttributeError):  # no C library to ask on this platform
        ctypes.CDLL(None).fflush(None)


@dataclass(frozen=True)
class Certificate:
    """Evidence that a synthesis is valid: solver and status, the smallest margin of the
    constraints checked on the returned numbers, and the closed-loop eigenvalues."""

    solver: str
    status: str
    margin: float
    eigenvalues: np.ndarray
    extra: dict[str, Any] = field(default_factory=dict)


def solve(
    problem: cp.Problem, name: str, solvers: tuple[str, ...] | None = None
) -> tuple[str, str]:
    """Solve with each of ``solvers`` (default :data:`SOLVERS`) until one returns an optimal
    status. Returns (solver, status); raises :class:`SynthesisInfeasible` with the last status."""
    status, used = "not solved", None
    for solver in solvers or SOLVERS:
        used = solver
        try:
            with quiet():
                problem.solve(solver=solver, **SOLVER_OPTIONS.get(solver, {}))
        except (cp.error.SolverError, ValueError, ArithmeticError) as exc:
            status = f"solver error: {' '.join(str(exc).split()) or type(exc).__name__}"
            continue
        status = str(problem.status)
        if status in _OK:
            return solver, status
        if status in (cp.INFEASIBLE, cp.UNBOUNDED):
            break  # a clean infeasibility certificate: another solver will not change it
    raise SynthesisInfeasible(name, status, used)


def verify(
    name: str,
    solver: str,
    status: str,
    matrices: list[np.ndarray],
    tol: float,
    relative: bool = False,
) -> float:
    """The largest eigenvalue of the constraint matrices ``M ⪯ 0`` evaluated at the solver's
    numbers; a solver's "optimal" whose point violates them by more than ``tol`` is rejected
    (:class:`SynthesisInfeasible` naming the status and the violation). With ``relative`` each
    eigenvalue is taken relative to its matrix's largest entry (when above 1), as a solver's
    accuracy is relative to the size of the numbers it returns."""

    def top(M: np.ndarray) -> float:
        value = float(np.linalg.eigvalsh((M + M.T) / 2).max())
        return value / max(1.0, float(np.abs(M).max())) if relative else value

    worst = max(top(M) for M in matrices)
    if not worst <= tol:
        what = "max eigenvalue relative to the largest entry" if relative else "max eigenvalue"
        # one significant digit: the size of a violation, whose further digits are the
        # solver's noise (they differ between machines)
        raise SynthesisInfeasible(
            name,
            f"{status} but the LMI is violated at the returned point "
            f"({what} {worst:.1g} > {tol:g})",
            solver,
        )
    return worst


def sym(X: cp.Expression) -> cp.Expression:
    """The symmetric part of an expression: (X + X^T) / 2 (so cvxpy accepts it as an LMI)."""
    return (X + X.T) / 2


def _check_pair(A: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    A, B = np.atleast_2d(np.asarray(A, float)), np.asarray(B, float)
    B = B.reshape(A.shape[0], -1) if B.ndim < 2 else B
    if A.shape[0] != A.shape[1] or B.shape[0] != A.shape[0]:
        raise ModelError(f"A must be square and B have as many rows: A {A.shape}, B {B.shape}")
    return A, B


def decay_rate_state_feedback(
    A: np.ndarray, B: np.ndarray, alpha: float, eps: float = 1e-6
) -> tuple[np.ndarray, Certificate]:
    """Gain K with every eigenvalue of A + B K left of -alpha.

    LMI (variables P = P^T, Y):  P >= eps I,  A P + P A^T + B Y + Y^T B^T + 2 alpha P <= -eps I;
    then K = Y P^{-1}.
    """
    A, B = _check_pair(A, B)
    n, m = B.shape
    P = cp.Variable((n, n), symmetric=True)
    Y = cp.Variable((m, n))
    lyap = 2 * sym(A @ P + B @ Y) + 2 * alpha * P
    problem = cp.Problem(cp.Minimize(0), [P >> eps * np.eye(n), lyap << -eps * np.eye(n)])
    solver, status = solve(problem, f"decay rate {alpha} state feedback")
    Pv, Yv = P.value, Y.value
    K = Yv @ np.linalg.inv(Pv)
    Acl = A + B @ K
    lmi = Acl @ Pv + Pv @ Acl.T + 2 * alpha * Pv
    margin = min(np.linalg.eigvalsh(Pv).min(), -np.linalg.eigvalsh((lmi + lmi.T) / 2).max())
    eig = np.linalg.eigvals(Acl)
    if margin <= 0 or np.max(eig.real) >= -alpha + 1e-9 * max(1.0, abs(alpha)):
        raise SynthesisInfeasible(
            f"decay rate {alpha} state feedback",
            f"{status} but the returned gain fails verification "
            f"(margin {margin:.3g}, max Re(eig) {np.max(eig.real):.6g})",
            solver,
        )
    return K, Certificate(solver, status, float(margin), eig, {"P": Pv})


def polytopic_observer_gains(
    As: list[np.ndarray],
    C: np.ndarray,
    alpha: float,
    name: str = "polytopic observer",
    eps: float = 1e-6,
) -> tuple[list[np.ndarray], Certificate]:
    """Vertex gains L_i with a common Lyapunov matrix P for e' = (A_i - L_i C) e.

    LMIs (variables P = P^T, W_i, tau):  P >= I;
        A_i^T P + P A_i - C^T W_i^T - W_i C + 2 alpha P <= -eps I  (each vertex);
        [[tau I, W_i], [W_i^T, tau I]] >= 0  (gain bound);  minimise tau.
    Then L_i = P^{-1} W_i, and V = e^T P e decays at rate 2 alpha for any convex combination of
    the vertices, however fast it varies.
    """
    n, p = As[0].shape[0], C.shape[0]
    P = cp.Variable((n, n), symmetric=True)
    tau = cp.Variable()
    Ws = [cp.Variable((n, p)) for _ in As]
    cons = [P >> np.eye(n)]
    for Ai, Wi in zip(As, Ws):
        cons.append(2 * sym(Ai.T @ P - Wi @ C) + 2 * alpha * P << -eps * np.eye(n))
        cons.append(cp.bmat([[tau * np.eye(n), Wi], [Wi.T, tau * np.eye(p)]]) >> 0)
    problem = cp.Problem(cp.Minimize(tau), cons)
    solver, status = solve(problem, name)
    Pv = P.value
    Ls = [np.linalg.solve(Pv, Wi.value) for Wi in Ws]
    margin, eigs = np.inf, []
    for Ai, Li in zip(As, Ls):
        F = Ai - Li @ C
        lmi = F.T @ Pv + Pv @ F + 2 * alpha * Pv
        margin = min(margin, -np.linalg.eigvalsh((lmi + lmi.T) / 2).max())
        eigs.append(np.linalg.eigvals(F))
    margin = min(margin, np.linalg.eigvalsh(Pv).min())
    if margin <= 0:
        raise SynthesisInfeasible(
            name, f"{status} but the gains fail verification (margin {margin:.3g})", solver
        )
    return Ls, Certificate(
        solver, status, float(margin), np.array(eigs), {"P": Pv, "tau": float(tau.value)}
    )
