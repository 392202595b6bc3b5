"""Bézout resultant matrix by the Chionh–Zhang–Goldman fast construction.

Both polynomials are read as polynomials in u whose coefficients are polynomials in v. The matrix
size is the larger actual u-degree: a nominal degree above the actual one gives a determinant that
vanishes for every v.
"""

from __future__ import annotations

from typing import Any, TypeVar

P = TypeVar("P")


def bezout_matrix(a: list[P], b: list[P], zero: P) -> list[list[P]]:
    """Builds R(v) from the u-coefficient lists of a and b.

    Args:
        a: a[i] is the coefficient of u^i (a polynomial in v, any type with + - *).
        b: Same for the second polynomial.
        zero: The zero of the coefficient type.

    Returns:
        The symmetric n x n Bézout matrix, n = max(len(a), len(b)) - 1.
    """
    n = max(len(a), len(b)) - 1
    a = list(a) + [zero] * (n + 1 - len(a))
    b = list(b) + [zero] * (n + 1 - len(b))
    r: list[list[Any]] = [[zero] * n for _ in range(n)]
    for i in range(n):
        for j in range(i, n):
            r[i][j] = a[i] * b[j + 1] - b[i] * a[j + 1]
    # The supplement's pseudo-code accumulates into `b`; the accumulation belongs in r.
    for i in range(1, n - 1):
        for j in range(i, n - 1):
            r[i][j] = r[i][j] + r[i - 1][j + 1]
    for i in range(n):
        for j in range(i):
            r[i][j] = r[j][i]
    return r
