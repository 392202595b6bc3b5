"""The rational vertex-to-vertex mapping: the derived system vanishes on forward-traced paths.

The derivation runs over plain floats here (the third ring it supports), at the planted path's
(u1, v1). For refractions before the last vertex the approximant's bin coefficients are chosen to
be exact at that point (c0 = sqrt(beta/mu), c1 = 0, d0 = 1, d1 = 0), so a and b must vanish to
rounding: this checks the mapping, the refraction formula and its sign conventions.
"""

import numpy as np
import pytest

from conftest import FloatRing
from specpoly import layout
from specpoly.chain import Chain
from specpoly.derivation import UnsupportedChain, derive
from specpoly.forward import plant_chain
from specpoly.pipeline import compile_chain


def _inputs(case):
    values = dict(zip(layout.vector_names("start"), case.start))
    values.update(zip(layout.vector_names("end"), case.end))
    values.update(zip(layout.vector_names("axis"), [0.3, -0.5, 0.8]))
    points = [case.start, *case.positions, case.end]
    for i, (p, n) in enumerate(case.triangles):
        for corner in range(3):
            values.update(zip(layout.vector_names(f"p{i}{corner}"), p[corner]))
            values.update(zip(layout.vector_names(f"n{i}{corner}"), n[corner]))
        g = np.cross(p[1] - p[0], p[2] - p[0])
        front = np.dot(g, points[i] - points[i + 1]) > 0
        ratio = case.eta[i] if front else 1 / case.eta[i]
        u, v = case.uv[i]
        normal = (1 - u - v) * n[0] + u * n[1] + v * n[2]
        d = points[i + 1] - points[i]
        r = 1 / ratio
        beta = d @ d * (normal @ normal) * (1 - r * r) + r * r * (d @ normal) ** 2
        mu = 4 * beta + 1.0
        scalars = {
            "eta": ratio,
            "inv_eta": r,
            "sigma": float(np.sign(d @ normal)),
            "mu": mu,
            "smu": np.sqrt(mu),
            "c0": np.sqrt(beta / mu),
            "c1": 0.0,
            "d0": 1.0,
            "d1": 0.0,
        }
        for name in layout.VERTEX_SCALARS:
            values[layout.scalar_name(name, i)] = scalars[name]
    return values


@pytest.mark.parametrize("chain", ["RR", "RT", "TR", "TT", "RRR", "TRT", "TRR"])
def test_system_vanishes_on_planted_paths(chain):
    rng = np.random.default_rng(31)
    worst = 0.0
    for _ in range(40):
        case = plant_chain(rng, chain)
        u, v = case.uv[0]
        values = _inputs(case)
        system = derive(Chain.parse(chain), FloatRing(values, u, v))
        # Scale: the same constraints with |.| on every term would need the polynomial; use
        # the size of the system at a nearby off-path point instead.
        off = derive(Chain.parse(chain), FloatRing(values, u + 0.05, v - 0.03))
        worst = max(worst, abs(system.a) / abs(off.a), abs(system.b) / abs(off.b))
    assert worst < 1e-8


def test_off_path_points_do_not_vanish():
    rng = np.random.default_rng(32)
    case = plant_chain(rng, "RR")
    values = _inputs(case)
    u, v = case.uv[0]
    near = derive(Chain.parse("RR"), FloatRing(values, u + 1e-3, v))
    assert abs(near.a) > 0 and abs(near.b) > 0


def test_refraction_at_a_middle_vertex_is_rejected_clearly():
    with pytest.raises(UnsupportedChain, match="middle vertex 1"):
        compile_chain(Chain.parse("RTR"))


@pytest.mark.parametrize(
    "chain,expected", [("RR", (8, 15)), ("RT", (8, 22)), ("TR", (16, 31)), ("TT", (16, 46))]
)
def test_multi_vertex_degrees(chain, expected):
    """Actual degrees, within the paper's bounds 16, 24, 32, 48 (the authors' RR: 15 and 9)."""
    d = compile_chain(Chain.parse(chain)).degrees()
    assert (d["a"], d["b"]) == expected
    assert d["bezout_size"] == expected[1]
