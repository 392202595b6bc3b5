"""Exact SymPy evaluation of a chain's derivation: the ground truth the kernels are checked against.

The derivation's formulas run over SymPy expressions with rational inputs; the Bézout matrix
comes from the Cayley quotient (a(u)b(w) - a(w)b(u)) / (u - w), not from the Chionh-Zhang-Goldman
recurrence the generator uses, and the determinant from exact interpolation of rational
determinants, not from the Laplace expansion, so each stage is checked by an independent route.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import sympy

from .chain import Chain
from .derivation import derive

U, V, W = sympy.symbols("u v w")


class SympyRing:
    """The derivation's ring over exact SymPy polynomials in (u, v) with rational coefficients."""

    def __init__(self, values: dict[str, Fraction]) -> None:
        self.values = values
        self.u = sympy.Poly(U, U, V, domain="QQ")
        self.v = sympy.Poly(V, U, V, domain="QQ")

    def input(self, name: str) -> sympy.Poly:
        """The rational value of an input, as a constant polynomial."""
        x = self.values[name]
        return sympy.Poly(sympy.Rational(x.numerator, x.denominator), U, V, domain="QQ")


def exact_polynomials(chain: Chain, values: dict[str, Fraction]) -> tuple[sympy.Poly, sympy.Poly]:
    """The polynomials a and b of any chain, exactly, at rational inputs."""
    system = derive(chain, SympyRing(values))
    return system.a, system.b


@dataclass
class ExactSystem:
    """Exact polynomials, Bézout matrix and determinant of one input point."""

    a: sympy.Poly
    b: sympy.Poly
    bezout: sympy.Matrix
    det: sympy.Poly


def cayley_bezout(a: sympy.Expr, b: sympy.Expr, n: int) -> sympy.Matrix:
    """The n x n Bézout matrix of a and b in u from the Cayley quotient, in the CZG convention.

    a and b are expressions in u and possibly v; entries are polynomials in v (or rationals).
    """
    aw, bw = a.subs(U, W), b.subs(U, W)
    numerator = sympy.Poly(sympy.expand(a * bw - aw * b), U, W, V, domain="QQ")
    quotient, remainder = sympy.div(numerator, sympy.Poly(U - W, U, W, V, domain="QQ"))
    assert remainder.is_zero, "Cayley numerator must be divisible by u - w"
    # The CZG recurrence yields the negated Cayley matrix; match its sign convention.
    entries = [[sympy.S.Zero] * n for _ in range(n)]
    for (i, j, k), c in quotient.terms():
        entries[i][j] += -c * V**k
    return sympy.Matrix(entries)


def exact_bezout_at(a: sympy.Poly, b: sympy.Poly, v: Fraction) -> sympy.Matrix:
    """The rational Bézout matrix R(v) of a(., v) and b(., v), by the Cayley quotient."""
    value = sympy.Rational(v.numerator, v.denominator)
    av = sympy.Poly(a.as_expr().subs(V, value), U, domain="QQ")
    bv = sympy.Poly(b.as_expr().subs(V, value), U, domain="QQ")
    n = max(a.degree(U), b.degree(U))
    return cayley_bezout(av.as_expr(), bv.as_expr(), n)


def exact_system(chain: Chain, values: dict[str, Fraction]) -> ExactSystem:
    """Evaluates the derivation exactly at rational inputs.

    Args:
        chain: The chain.
        values: Rational value of every input name.

    Returns:
        a, b as polynomials in (u, v); R(v) and det R(v) by independent constructions.
    """
    a, b = exact_polynomials(chain, values)
    bezout = cayley_bezout(a.as_expr(), b.as_expr(), max(a.degree(U), b.degree(U)))
    degree = sum(max(sympy.degree(e, V) for e in bezout.row(i)) for i in range(bezout.rows))
    points = [sympy.Rational(k, max(degree, 1)) for k in range(degree + 1)]
    samples = [bezout.subs(V, p).det(method="bareiss") for p in points]
    det = sympy.Poly(sympy.interpolate(list(zip(points, samples)), V), V, domain="QQ")
    return ExactSystem(a, b, bezout, det)


def exact_roots(det: sympy.Poly, lo: Fraction, hi: Fraction, eps: Fraction) -> list[Fraction]:
    """Real roots of det in [lo, hi] by exact isolation, refined to width eps."""
    if det.is_zero:
        return []
    roots = []
    for (left, right), _ in det.intervals(eps=sympy.Rational(eps.numerator, eps.denominator)):
        mid = (Fraction(int(left.p), int(left.q)) + Fraction(int(right.p), int(right.q))) / 2
        if lo <= mid <= hi:
            roots.append(mid)
    return roots
