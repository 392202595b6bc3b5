"""`specpoly verify`: generated kernels through the runtime against exact SymPy evaluation."""

import pytest

from conftest import run_cli
from specpoly.chain import Chain
from specpoly.verify import THRESHOLDS, verify_chain


@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize("chain", ["R", "T"])
def test_kernels_match_exact_sympy(chain, precision):
    report = verify_chain(Chain.parse(chain), samples=25, precision=precision, seed=5)
    limits = THRESHOLDS[precision]
    assert not report.degree_mismatches
    for stage, error in report.errors.items():
        assert error <= limits[stage], f"{stage}: {error:.3g} > {limits[stage]:.3g}"
    assert report.exact_roots >= 25, "the sample must exercise roots in [0, 1]"
    assert report.recall >= limits["recall"]
    assert report.root_precision >= limits["precision"]


def test_verify_cli_prints_table_and_passes():
    result = run_cli("verify", "--chain", "R,T", "--samples", "5")
    assert result.returncode == 0, result.stdout + result.stderr
    for word in ("recall", "bezout", "det"):
        assert word in result.stdout


@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize("chain", ["RR", "RT", "TR", "TT"])
def test_bisection_kernels_and_bezout_match_exact_sympy(chain, precision):
    """Coefficients of the bisection chains' kernels against exact SymPy polynomials, and the
    runtime's R(v) (the SIMD-lane assembly the solver factorises) against the exact Cayley
    matrix at rational v, each within its precision's threshold."""
    report = verify_chain(Chain.parse(chain), samples=2, precision=precision, seed=9)
    limits = THRESHOLDS[precision]
    assert not report.degree_mismatches
    assert set(report.errors) == {"a", "b", "bezout"}
    for stage, error in report.errors.items():
        assert error <= limits[stage], f"{stage}: {error:.3g} > {limits[stage]:.3g}"
