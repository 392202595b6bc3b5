"""C++ printer for kernel statements: SymPy's C++11 printer, specialised for `Scalar` templates.

Numbers become `Scalar(...)` so that float, double and SIMD batch types all work, integer powers
become products, and math functions are printed unqualified so that argument-dependent lookup can
pick a SIMD library's overloads.
"""

from __future__ import annotations

import sympy
from sympy.printing.cxx import CXX11CodePrinter


class ScalarCxxPrinter(CXX11CodePrinter):
    """Prints expressions for kernels templated on `Scalar`."""

    def __init__(self) -> None:
        super().__init__({"strict": False})

    def _print_Integer(self, expr: sympy.Integer) -> str:
        return f"Scalar({int(expr)})"

    def _print_Rational(self, expr: sympy.Rational) -> str:
        return f"(Scalar({int(expr.p)}) / Scalar({int(expr.q)}))"

    def _print_Pow(self, expr: sympy.Pow) -> str:
        base, exponent = expr.as_base_exp()
        if exponent.is_Integer and int(exponent) > 0:
            factor = self.parenthesize(base, sympy.printing.precedence.PRECEDENCE["Mul"])
            return " * ".join([factor] * int(exponent))
        if exponent == sympy.Rational(1, 2):
            return f"sqrt({self._print(base)})"
        return super()._print_Pow(expr)

    def _print_Function(self, expr: sympy.Function) -> str:
        args = ", ".join(self._print(a) for a in expr.args)
        return f"{expr.func.__name__}({args})"
