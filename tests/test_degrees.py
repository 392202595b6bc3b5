"""Degrees of the generated systems, stated and checked against exact SymPy evaluation."""

import random

import pytest

from specpoly.chain import Chain
from specpoly.exact import U, exact_system
from specpoly.pipeline import compile_chain, random_inputs

# (a total, b total, a in u, b in u, Bézout size, det degree): R matches the paper's 4x4 matrix
# and T its 6x6 one.
EXPECTED = {"R": (2, 4, 2, 4, 4, 8), "T": (2, 6, 2, 6, 6, 12)}


@pytest.mark.parametrize("chain", sorted(EXPECTED))
def test_compiled_degrees(chain):
    d = compile_chain(Chain.parse(chain)).degrees()
    got = (d["a"], d["b"], d["a_u"], d["b_u"], d["bezout_size"], d["det_degree"])
    assert got == EXPECTED[chain]


@pytest.mark.parametrize("chain", sorted(EXPECTED))
def test_degrees_match_sympy(chain):
    rng = random.Random(99)
    for _ in range(3):
        exact = exact_system(Chain.parse(chain), random_inputs(rng, 1))
        a, b, au, bu, size, det = EXPECTED[chain]
        assert exact.a.total_degree() == a and exact.b.total_degree() == b
        assert exact.a.degree(U) == au and exact.b.degree(U) == bu
        assert exact.bezout.shape == (size, size)
        assert exact.det.degree() == det


@pytest.mark.parametrize("chain", sorted(EXPECTED))
def test_runtime_reports_generated_degrees(rt, chain):
    info = rt.chain_info(chain)
    assert (info["size"], info["det_degree"]) == EXPECTED[chain][4:]
