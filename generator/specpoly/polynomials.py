"""Polynomials with IR-value coefficients, so polynomial arithmetic becomes straight-line code.

A :class:`BiPoly` in (u, v) is a sparse map from exponent pairs to IR nodes; a :class:`UniPoly` in v
is a dense coefficient list. Only structurally non-zero coefficients are stored, which is how
structural zeros disappear from generated code.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from .ir import Builder


@dataclass(frozen=True)
class UniPoly:
    """Univariate polynomial c[0] + c[1] v + ..., coefficients are IR nodes."""

    builder: Builder
    coeffs: tuple[int, ...]

    @staticmethod
    def make(builder: Builder, coeffs: list[int]) -> UniPoly:
        """Builds a polynomial, trimming structurally zero leading terms."""
        coeffs = list(coeffs)
        while coeffs and builder.is_zero(coeffs[-1]):
            coeffs.pop()
        return UniPoly(builder, tuple(coeffs))

    @property
    def degree(self) -> int:
        """Structural degree; -1 for the zero polynomial."""
        return len(self.coeffs) - 1

    def is_zero(self) -> bool:
        """True for the structural zero polynomial."""
        return not self.coeffs

    def __add__(self, other: UniPoly) -> UniPoly:
        b = self.builder
        n = max(len(self.coeffs), len(other.coeffs))
        zero = b.const(0)
        lhs = self.coeffs + (zero,) * (n - len(self.coeffs))
        rhs = other.coeffs + (zero,) * (n - len(other.coeffs))
        return UniPoly.make(b, [b.add(x, y) for x, y in zip(lhs, rhs)])

    def __neg__(self) -> UniPoly:
        return UniPoly(self.builder, tuple(self.builder.neg(c) for c in self.coeffs))

    def __sub__(self, other: UniPoly) -> UniPoly:
        return self + (-other)

    def __mul__(self, other: UniPoly) -> UniPoly:
        b = self.builder
        if self.is_zero() or other.is_zero():
            return UniPoly(b, ())
        terms: list[list[int]] = [[] for _ in range(self.degree + other.degree + 1)]
        for i, x in enumerate(self.coeffs):
            if b.is_zero(x):
                continue
            for j, y in enumerate(other.coeffs):
                if not b.is_zero(y):
                    terms[i + j].append(b.mul(x, y))
        return UniPoly.make(b, [b.sum(t) for t in terms])


@dataclass(frozen=True)
class BiPoly:
    """Bivariate polynomial in (u, v), a sparse map {(i, j): node} for the term u^i v^j."""

    builder: Builder
    terms: tuple[tuple[tuple[int, int], int], ...]

    @staticmethod
    def make(builder: Builder, terms: dict[tuple[int, int], int]) -> BiPoly:
        """Builds a polynomial in canonical (sorted) order without structural zeros."""
        kept = sorted((e, c) for e, c in terms.items() if not builder.is_zero(c))
        return BiPoly(builder, tuple(kept))

    @staticmethod
    def constant(builder: Builder, node: int) -> BiPoly:
        """The constant polynomial whose value is an IR node."""
        return BiPoly.make(builder, {(0, 0): node})

    @staticmethod
    def variable(builder: Builder, which: str) -> BiPoly:
        """The polynomial u or v."""
        exponent = (1, 0) if which == "u" else (0, 1)
        return BiPoly.make(builder, {exponent: builder.const(1)})

    def as_dict(self) -> dict[tuple[int, int], int]:
        """Exponent pair to coefficient node."""
        return dict(self.terms)

    def _lift(self, other: BiPoly | int) -> BiPoly:
        if isinstance(other, BiPoly):
            return other
        return BiPoly.constant(self.builder, self.builder.const(other))

    def _combine(self, other: BiPoly | int, op: Callable[[int, int], int]) -> BiPoly:
        lhs, rhs = self.as_dict(), self._lift(other).as_dict()
        zero = self.builder.const(0)
        exponents = sorted(lhs.keys() | rhs.keys())
        return BiPoly.make(
            self.builder, {e: op(lhs.get(e, zero), rhs.get(e, zero)) for e in exponents}
        )

    def __add__(self, other: BiPoly | int) -> BiPoly:
        return self._combine(other, self.builder.add)

    __radd__ = __add__

    def __sub__(self, other: BiPoly | int) -> BiPoly:
        return self._combine(other, self.builder.sub)

    def __rsub__(self, other: BiPoly | int) -> BiPoly:
        return self._lift(other) - self

    def __neg__(self) -> BiPoly:
        return BiPoly(self.builder, tuple((e, self.builder.neg(c)) for e, c in self.terms))

    def __mul__(self, other: BiPoly | int) -> BiPoly:
        other = self._lift(other)
        b = self.builder
        sums: dict[tuple[int, int], list[int]] = {}
        for (i, j), x in self.terms:
            for (k, m), y in other.terms:
                sums.setdefault((i + k, j + m), []).append(b.mul(x, y))
        return BiPoly.make(b, {e: b.sum(t) for e, t in sums.items()})

    __rmul__ = __mul__

    def degree(self) -> int:
        """Total structural degree; -1 for zero."""
        return max((i + j for (i, j), _ in self.terms), default=-1)

    def degree_u(self) -> int:
        """Structural degree in u; -1 for zero."""
        return max((i for (i, _), _ in self.terms), default=-1)

    def in_u(self) -> list[UniPoly]:
        """Coefficients of u^0 .. u^deg as polynomials in v."""
        rows: list[dict[int, int]] = [{} for _ in range(self.degree_u() + 1)]
        for (i, j), c in self.terms:
            rows[i][j] = c
        zero = self.builder.const(0)
        return [
            UniPoly.make(self.builder, [r.get(j, zero) for j in range(max(r, default=-1) + 1)])
            for r in rows
        ]

    def drop(self, exponents: set[tuple[int, int]]) -> BiPoly:
        """The polynomial without the given terms (terms proven identically zero)."""
        return BiPoly(self.builder, tuple((e, c) for e, c in self.terms if e not in exponents))
