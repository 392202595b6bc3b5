"""Determinants of polynomial matrices by Laplace expansion along complementary minors.

The rows are split in half; the determinant is the signed sum over column subsets S of
minor(top rows, S) * minor(bottom rows, complement of S). Minors are memoised, so a 4x4 matrix
costs twelve 2x2 minors and six products, and a 6x6 matrix forty 3x3 minors and twenty products.
"""

from __future__ import annotations

from functools import cache
from itertools import combinations
from typing import Any


def determinant(m: list[list[Any]], zero: Any) -> Any:
    """Determinant of a square matrix whose entries support + - *.

    Args:
        m: The matrix.
        zero: The zero of the entry type.

    Returns:
        det m.
    """
    n = len(m)
    if n == 0:
        raise ValueError("determinant of an empty matrix")

    @cache
    def minor(rows: tuple[int, ...], cols: tuple[int, ...]) -> Any:
        if len(rows) == 1:
            return m[rows[0]][cols[0]]
        total = zero
        for k, c in enumerate(cols):
            term = m[rows[0]][c] * minor(rows[1:], cols[:k] + cols[k + 1 :])
            total = total + term if k % 2 == 0 else total - term
        return total

    if n <= 2:
        return minor(tuple(range(n)), tuple(range(n)))
    half = n // 2
    top, bottom = tuple(range(half)), tuple(range(half, n))
    total = zero
    for cols in combinations(range(n), half):
        rest = tuple(c for c in range(n) if c not in cols)
        term = minor(top, cols) * minor(bottom, rest)
        if (sum(top) + sum(cols)) % 2 == 0:
            total = total + term
        else:
            total = total - term
    return total
