"""The zero-area test of the query parser and the mesh loader, against exact rationals."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from specpoly.query import QueryError, parse_query
from specpoly.triangle_area import DEGENERATE, zero_area


def exact_zero_area(corners: np.ndarray) -> bool:
    """The definition in rationals: (twice the area)^2 <= (DEGENERATE * longest edge^2)^2."""
    p = [[Fraction(float(x)) for x in corner] for corner in corners]
    e1 = [p[1][i] - p[0][i] for i in range(3)]
    e2 = [p[2][i] - p[0][i] for i in range(3)]
    e3 = [e2[i] - e1[i] for i in range(3)]
    cross = [
        e1[1] * e2[2] - e1[2] * e2[1],
        e1[2] * e2[0] - e1[0] * e2[2],
        e1[0] * e2[1] - e1[1] * e2[0],
    ]
    longest = max(sum(x * x for x in e) for e in (e1, e2, e3))
    return sum(x * x for x in cross) <= (Fraction(DEGENERATE) * longest) ** 2


def thin_triangles(scale: float, offset: float) -> tuple[np.ndarray, np.ndarray]:
    """Triangles whose height over their longest edge straddles the bound, and the exact answers.

    Relative steps of 3e-2 and 3e-3 either side of it, in a random direction and position (the
    cross product's cancellation leaves about 1e-4 of the area uncertain at the bound); the exact
    answer is taken on the corners as rounded to double.
    """
    rng = np.random.default_rng(int(abs(np.log10(scale))) + 7)
    out = []
    for step in (3e-2, 3e-3):
        for k in range(-5, 6):
            if k == 0:
                continue
            h = DEGENERATE * (1 + step * k)
            frame, _ = np.linalg.qr(rng.normal(size=(3, 3)))
            local = np.array([[0.0, 0, 0], [1, 0, 0], [0.3, h, 0]])
            out.append(scale * (local @ frame.T) + offset * scale * rng.normal(size=3))
    corners = np.array(out)
    return corners, np.array([exact_zero_area(c) for c in corners])


@pytest.mark.parametrize("scale", [1e-150, 1e-75, 1e-3, 1.0, 1e3, 1e100, 1e150, 1e300])
def test_zero_area_matches_exact_rationals_at_every_scale(scale: float) -> None:
    corners, exact = thin_triangles(scale, 0.0)
    assert exact.any() and not exact.all()
    np.testing.assert_array_equal(zero_area(corners), exact)
    for c, flat in zip(corners, exact):
        assert bool(zero_area(c)) == flat


def test_zero_area_away_from_the_origin_and_of_coincident_corners() -> None:
    corners, exact = thin_triangles(1.0, 4.0)
    np.testing.assert_array_equal(zero_area(corners), exact)
    assert zero_area(np.zeros((3, 3)))
    assert zero_area(np.full((3, 3), 2.5e200))


def test_query_parser_names_a_flat_triangle_of_any_size() -> None:
    for scale in (1e-90, 1.0, 4e99):
        flat = [[0, 0, 0], [scale, 0, 0], [2 * scale, 1e-13 * scale, 0]]
        normals = [[0, 1, 0]] * 3
        query = {
            "chain": "R",
            "start": [0, 1, 0],
            "end": [1, 1, 0],
            "triangles": [{"p": flat, "n": normals}],
            "eta": [1.0],
        }
        with pytest.raises(QueryError, match=r"triangles\[0\]\.p: zero-area"):
            parse_query(query, ["R"])
