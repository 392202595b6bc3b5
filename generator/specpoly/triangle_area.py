"""The zero-area test of triangles, shared by the query parser and the mesh loader.

It matches the runtime's (``runtime/src/query_check.cpp``): a triangle is degenerate when twice
its area is at most ``DEGENERATE`` times its longest edge squared. Collinear corners leave only
rounding noise of about 1e-16 there.
"""

from __future__ import annotations

import numpy as np

DEGENERATE = 1e-12


def zero_area(corners: np.ndarray) -> np.ndarray:
    """Which triangles have zero area.

    Each triangle's corners are first scaled by a power of two (exactly) to a largest component
    in [0.5, 1): unscaled, the squares overflowed for triangles of size 1e100 and up and let flat
    triangles through.

    Args:
        corners: finite corner positions, shape (..., 3, 3): triangle, corner, coordinate.

    Returns:
        A boolean array of shape ``corners.shape[:-2]``, True where the area is zero.
    """
    p = np.asarray(corners, dtype=np.float64)
    largest = np.abs(p).max(axis=(-2, -1))
    _, exponent = np.frexp(largest)
    p = np.ldexp(p, -exponent[..., None, None])
    e1, e2 = p[..., 1, :] - p[..., 0, :], p[..., 2, :] - p[..., 0, :]
    e3 = e2 - e1
    longest = np.maximum(np.maximum((e1 * e1).sum(-1), (e2 * e2).sum(-1)), (e3 * e3).sum(-1))
    twice_area = np.sqrt((np.cross(e1, e2) ** 2).sum(-1))
    return ~(twice_area > DEGENERATE * longest)
