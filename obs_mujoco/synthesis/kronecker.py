"""Kronecker-power algebra for polynomial systems (chapter 1, Section 2 and its lost appendix,
rebuilt in obs_mujoco/chapters/ch01_power_system/README.md#kronecker).

Definitions (0-based indices, ``q`` the length of the vector being powered):

* ``x^[k] = x ⊗ x^[k-1]``, ``x^[0] = 1``; ``M^{⊗k}`` the k-th Kronecker power of a matrix;
* ``U_{n×m}`` the commutation matrix: ``U_{n×m} (a ⊗ b) = b ⊗ a`` for a ∈ R^m, b ∈ R^n;
* ``vec`` stacks columns; ``mat_{(p,q)}`` is the row-major reshape, so that
  ``v^T (a ⊗ b) = a^T mat(v) b``;
* ``x~^[j]`` lists each monomial of degree j once, index tuples sorted and in lexicographic
  order (1.13); ``x^[j] = T_j x~^[j]`` (1.14);
* a degree-k vector field's coefficient matrix is the symmetric one, ``A_k = A~_k T_k^+``
  (each monomial's coefficient spread evenly over its Kronecker positions);
* ``M_{i,j}(A)`` (1.24): each row of A reshaped row-major to ``q^{i-1} × q^j``, stacked.
"""

from __future__ import annotations

from functools import cache
from itertools import combinations_with_replacement, product
from math import comb
from typing import Any

import numpy as np


def kron_power(x: np.ndarray, k: int) -> np.ndarray:
    """x^[k] (K2); for a 2-D array of row vectors, the power of each row."""
    x = np.asarray(x, dtype=float)
    if x.ndim == 1:
        out = np.ones(1)
        for _ in range(k):
            out = np.multiply.outer(x, out).ravel()
        return out
    out = np.ones((x.shape[0], 1))
    for _ in range(k):
        out = (x[:, :, None] * out[:, None, :]).reshape(x.shape[0], -1)
    return out


def matrix_power(M: np.ndarray, k: int) -> np.ndarray:
    """M^{⊗k}, with M^{⊗0} = [[1]]: (M x)^[k] = M^{⊗k} x^[k]."""
    out = np.ones((1, 1))
    for _ in range(k):
        out = np.kron(M, out)
    return out


def commutation(n: int, m: int) -> np.ndarray:
    """U_{n×m} (Brewer): the nm × nm permutation with U (a ⊗ b) = b ⊗ a, a ∈ R^m, b ∈ R^n."""
    U = np.zeros((n * m, n * m))
    for i in range(n):
        for j in range(m):
            U[i * m + j, j * n + i] = 1.0
    return U


def vec(A: np.ndarray) -> np.ndarray:
    """Column stacking: vec(A B C) = (C^T ⊗ A) vec(B)."""
    return np.asarray(A).reshape(-1, order="F")


def mat(v: np.ndarray, p: int, q: int) -> np.ndarray:
    """mat_{(p,q)}(v), row-major: mat[r, s] = v[r q + s]."""
    return np.asarray(v).reshape(p, q)


@cache
def monomials(q: int, j: int) -> tuple[tuple[int, ...], ...]:
    """The index tuples of x~^[j] (1.13): sorted, in lexicographic order; α_j = C(q+j-1, j)."""
    return tuple(combinations_with_replacement(range(q), j))


def alpha(q: int, j: int) -> int:
    """α_j (1.14): the number of distinct monomials of degree j in q variables."""
    return comb(q + j - 1, j)


def reduced_power(x: np.ndarray, j: int) -> np.ndarray:
    """x~^[j]: each monomial of degree j once (1.13)."""
    x = np.asarray(x, dtype=float)
    return np.array([np.prod(x[list(m)]) for m in monomials(len(x), j)])


@cache
def _T(q: int, j: int) -> np.ndarray:
    col = {m: c for c, m in enumerate(monomials(q, j))}
    T = np.zeros((q**j, len(col)))
    for row, idx in enumerate(product(range(q), repeat=j)):
        T[row, col[tuple(sorted(idx))]] = 1.0
    T.setflags(write=False)
    return T


def T_matrix(q: int, j: int) -> np.ndarray:
    """T_j (1.14): the 0/1 matrix q^j × α_j with x^[j] = T_j x~^[j] (full column rank)."""
    return _T(q, j)


def T_pinv(q: int, j: int) -> np.ndarray:
    """T_j^+ = (T_j^T T_j)^{-1} T_j^T; T_j^T T_j is the diagonal of multinomial counts."""
    T = _T(q, j)
    return T.T / T.sum(axis=0)[:, None]


def symmetric_coefficients(reduced: np.ndarray, q: int, k: int) -> np.ndarray:
    """The symmetric A_k = A~_k T_k^+ from the coefficients A~_k on x~^[k] (one column per
    monomial of :func:`monomials`)."""
    return np.asarray(reduced, dtype=float) @ T_pinv(q, k)


def M_op(A: np.ndarray, i: int, j: int, q: int) -> np.ndarray:
    """M_{i,j}(A) (1.24) for A of r × q^{i+j-1}: r q^{i-1} × q^j, with
    X^[i]^T (P ⊗ I_{q^{i-1}}) M_{i,j}(A) X^[j] = X^T P A X^[i+j-1] for symmetric P."""
    A = np.asarray(A)
    if A.shape[1] != q ** (i + j - 1):
        raise ValueError(f"M_{{{i},{j}}} needs {q ** (i + j - 1)} columns, got {A.shape[1]}")
    return A.reshape(A.shape[0] * q ** (i - 1), q**j)


def selectors(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Ex, Ee, Eh for Z = [X; ε]: X = Ex Z, ε = Ee Z, X̂ = X - ε = Eh Z."""
    I, O = np.eye(n), np.zeros((n, n))
    return np.hstack([I, O]), np.hstack([O, I]), np.hstack([I, -I])


def polynomial_field(A: list[np.ndarray], x: np.ndarray) -> np.ndarray:
    """Σ_k A_k x^[k] for A = [A_1, A_2, ...]; x a vector or a 2-D array of row vectors."""
    x = np.asarray(x, dtype=float)
    out: Any = 0.0
    power = np.ones(1) if x.ndim == 1 else np.ones((x.shape[0], 1))
    for Ak in A:
        if x.ndim == 1:
            power = np.multiply.outer(x, power).ravel()
            out = out + Ak @ power
        else:
            power = (x[:, :, None] * power[:, None, :]).reshape(x.shape[0], -1)
            out = out + power @ Ak.T
    return out
