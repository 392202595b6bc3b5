"""The supplement's running example through the project's own Bézout and determinant code."""

from fractions import Fraction

import sympy

from specpoly.bezout import bezout_matrix
from specpoly.determinant import determinant
from specpoly.ir import Builder
from specpoly.polynomials import BiPoly, UniPoly

u, v = sympy.symbols("u v")
A = u**3 + v**3 + u * v - 1
B = u**2 + v**2 - 2
EXPECTED_R = sympy.Matrix(
    [[-(v**3) + 2 * v, v**3 - 1, 2 - v**2], [v**3 - 1, -(v**2) + v + 2, 0], [2 - v**2, 0, -1]]
)
EXPECTED_DET = 2 * v**6 - 2 * v**5 - 5 * v**4 + 6 * v**3 + 10 * v**2 - 8 * v - 7


def _rows(poly):
    p = sympy.Poly(poly, u)
    return [p.coeff_monomial(u**i) for i in range(p.degree() + 1)]


def test_bezout_of_running_example_is_exact():
    r = bezout_matrix(_rows(A), _rows(B), sympy.S.Zero)
    assert (sympy.Matrix(r).applyfunc(sympy.expand) - EXPECTED_R).is_zero_matrix


def test_determinant_of_running_example():
    r = bezout_matrix(_rows(A), _rows(B), sympy.S.Zero)
    det = sympy.expand(determinant(r, sympy.S.Zero))
    assert sympy.expand(det - EXPECTED_DET) == 0


def test_ir_pipeline_reproduces_running_example():
    """The same construction lowered to IR nodes, evaluated exactly, gives the same matrix."""
    b = Builder()

    def lift(expr) -> BiPoly:
        terms = {}
        for (i, j), c in sympy.Poly(expr, u, v).terms():
            terms[(i, j)] = b.const(Fraction(int(c.p), int(c.q)))
        return BiPoly.make(b, terms)

    r = bezout_matrix(lift(A).in_u(), lift(B).in_u(), UniPoly(b, ()))
    det = determinant(r, UniPoly(b, ()))
    got = sum(b.value_of(c) * v**k for k, c in enumerate(det.coeffs))
    assert sympy.expand(got - EXPECTED_DET) == 0
    for i in range(3):
        for j in range(3):
            entry = sum(b.value_of(c) * v**k for k, c in enumerate(r[i][j].coeffs))
            assert sympy.expand(entry - EXPECTED_R[i, j]) == 0
