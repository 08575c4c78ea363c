"""Truncated multivariate polynomials: the Taylor model of an analytic vector field to a fixed
total degree (chapter 1's "polynomial model", (1.2)), and their Kronecker coefficients.

A polynomial is a dict {exponent tuple -> coefficient}; products drop every term of degree
above ``degree``. ``sin(c + ξ)`` and ``cos(c + ξ)`` of a polynomial ξ without constant term are
expanded to the same degree.
"""

from __future__ import annotations

from math import cos, factorial, sin

import numpy as np

from .kronecker import monomials, symmetric_coefficients


class Truncated:
    """A polynomial in ``n`` variables truncated at total degree ``degree``."""

    def __init__(
        self, n: int, degree: int, terms: dict[tuple[int, ...], float] | None = None
    ) -> None:
        self.n, self.degree = n, degree
        self.terms = {e: c for e, c in (terms or {}).items() if c != 0.0}

    @classmethod
    def constant(cls, n: int, degree: int, c: float) -> Truncated:
        return cls(n, degree, {(0,) * n: float(c)})

    @classmethod
    def variable(cls, n: int, degree: int, i: int) -> Truncated:
        e = [0] * n
        e[i] = 1
        return cls(n, degree, {tuple(e): 1.0})

    def _lift(self, other: Truncated | float) -> Truncated:
        return (
            other
            if isinstance(other, Truncated)
            else Truncated.constant(self.n, self.degree, other)
        )

    def __add__(self, other: Truncated | float) -> Truncated:
        out = dict(self.terms)
        for e, c in self._lift(other).terms.items():
            out[e] = out.get(e, 0.0) + c
        return Truncated(self.n, self.degree, out)

    __radd__ = __add__

    def __neg__(self) -> Truncated:
        return Truncated(self.n, self.degree, {e: -c for e, c in self.terms.items()})

    def __sub__(self, other: Truncated | float) -> Truncated:
        return self + (-self._lift(other))

    def __rsub__(self, other: float) -> Truncated:
        return self._lift(other) - self

    def __mul__(self, other: Truncated | float) -> Truncated:
        other = self._lift(other)
        out: dict[tuple[int, ...], float] = {}
        for e1, c1 in self.terms.items():
            for e2, c2 in other.terms.items():
                e = tuple(a + b for a, b in zip(e1, e2))
                if sum(e) <= self.degree:
                    out[e] = out.get(e, 0.0) + c1 * c2
        return Truncated(self.n, self.degree, out)

    __rmul__ = __mul__

    def power(self, k: int) -> Truncated:
        out = Truncated.constant(self.n, self.degree, 1.0)
        for _ in range(k):
            out = out * self
        return out

    def shifted(self, derivatives: tuple[float, ...]) -> Truncated:
        """g(c + self) = Σ_k g^(k)(c) self^k / k! for a polynomial without constant term, given
        the derivatives g(c), g'(c), g''(c) and g‴(c) (period 4, as for sin and cos)."""
        if self.terms.get((0,) * self.n, 0.0) != 0.0:
            raise ValueError("the expansion needs a polynomial without constant term")
        out = Truncated.constant(self.n, self.degree, 0.0)
        for k in range(self.degree + 1):
            out = out + (derivatives[k % 4] / factorial(k)) * self.power(k)
        return out

    def sin_at(self, c: float) -> Truncated:
        """sin(c + ξ) = sin c + cos c ξ - sin c ξ²/2 - cos c ξ³/6 + ..."""
        return self.shifted((sin(c), cos(c), -sin(c), -cos(c)))

    def cos_at(self, c: float) -> Truncated:
        """cos(c + ξ) = cos c - sin c ξ - cos c ξ²/2 + sin c ξ³/6 + ..."""
        return self.shifted((cos(c), -sin(c), -cos(c), sin(c)))

    def coefficient(self, indices: tuple[int, ...]) -> float:
        """The coefficient of the monomial x_{i1} ... x_{ik} (indices, any order)."""
        e = [0] * self.n
        for i in indices:
            e[i] += 1
        return self.terms.get(tuple(e), 0.0)


def kronecker_coefficients(rows: list[Truncated], degree: int) -> np.ndarray:
    """The symmetric A_k (rows × n^k) of the degree-k part of a vector field (1.2)."""
    n = rows[0].n
    reduced = np.array([[r.coefficient(m) for m in monomials(n, degree)] for r in rows])
    return symmetric_coefficients(reduced, n, degree)
