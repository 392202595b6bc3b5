"""3-vector algebra over any ring whose elements support +, - and * (IR polynomials or SymPy)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

Vec = tuple[Any, Any, Any]


def add(a: Sequence, b: Sequence) -> Vec:
    """A + b."""
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a: Sequence, b: Sequence) -> Vec:
    """A - b."""
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def scale(a: Sequence, s: Any) -> Vec:
    """A * s for a ring element s."""
    return (a[0] * s, a[1] * s, a[2] * s)


def dot(a: Sequence, b: Sequence) -> Any:
    """A . b."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a: Sequence, b: Sequence) -> Vec:
    """A x b."""
    return (
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    )


def barycentric(p0: Sequence, p1: Sequence, p2: Sequence, u: Any, v: Any) -> Vec:
    """(1-u-v) p0 + u p1 + v p2, written as p0 + u (p1-p0) + v (p2-p0)."""
    return add(p0, add(scale(sub(p1, p0), u), scale(sub(p2, p0), v)))
