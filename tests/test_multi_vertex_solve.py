"""Multi-vertex chains end to end: generated dense kernels, bisection, exact polish, validation.

Ground truth is forward tracing (plant_chain); every returned path must pass the independent
numpy physics check at every vertex. The kernels themselves are checked against the derivation
evaluated over plain floats at random (u, v), a path that shares nothing with the dense printer.
"""

import numpy as np
import pytest

from conftest import FloatRing, physical
from specpoly import layout
from specpoly.chain import Chain
from specpoly.derivation import derive
from specpoly.forward import as_batch, plant_chain

# chain: (cases, minimum recall) at the default settings (pieces picked by the solver, 3 refinement
# steps, 3 dent steps, 12 square-root bins). RR, RT, TR and TT are held to the target recall,
# 99.9% (TT, at 500 cases, to one miss; measured on this seed: 1.0 of 2000, 1000, 1000 and
# 500). RRR measured 0.987 (150); its
# bound sits a case under the measurement, since lane-parallel arithmetic may round differently
# on another instruction set. docs/benchmarks.md records the figures on another seed. RRR's
# 33x33-and-up Bézout matrices are ill-conditioned enough that det R(v) is noisy on parts of
# [0, 1] (docs/design.md).
CASES = {
    "RR": (2000, 0.999),
    "RT": (1000, 0.999),
    "TR": (1000, 0.999),
    "TT": (500, 0.998),
    "RRR": (150, 0.98),
}


@pytest.mark.parametrize("chain", sorted(CASES))
def test_planted_multi_vertex_paths(rt, chain):
    count, minimum = CASES[chain]
    rng = np.random.default_rng(11)
    cases = [plant_chain(rng, chain) for _ in range(count)]
    answers = rt.solve_batch(chain, *as_batch(cases))
    found = 0
    for case, answer in zip(cases, answers):
        hit = False
        for path in answer["paths"]:
            positions = [np.array(v["position"]) for v in path["vertices"]]
            assert len(positions) == len(chain)
            ok, why = physical(case, positions, 1e-5, 1e-7, 1e-6)
            assert ok, why
            hit |= all(np.linalg.norm(p - q) < 1e-6 for p, q in zip(positions, case.positions))
        found += hit
    assert found / count >= minimum, f"recall {found / count:.3f}"


@pytest.mark.parametrize("chain", ["RR", "RT", "TR", "TT", "RRR"])
def test_dense_kernels_match_the_derivation(rt, chain):
    info = rt.chain_info(chain)
    rng = np.random.default_rng(3)
    names = layout.input_names(len(chain))
    for _ in range(3):
        row = rng.uniform(-1, 1, size=len(names))
        values = dict(zip(names, row))
        out = rt.evaluate_kernels(chain, row[None], "double")
        for _ in range(4):
            u, v = rng.uniform(0, 1, size=2)
            exact = derive(Chain.parse(chain), FloatRing(values, u, v))
            for name, terms, truth in (
                ("a", info["a_terms"], exact.a),
                ("b", info["b_terms"], exact.b),
            ):
                c = out[name][0]
                value = sum(c[k] * u**i * v**j for k, (i, j) in enumerate(terms))
                size = sum(abs(c[k] * u**i * v**j) for k, (i, j) in enumerate(terms))
                assert abs(value - truth) <= 1e-12 * size, (name, value, truth)


@pytest.mark.parametrize("chain,count,minimum", [("R", 60, 60), ("T", 60, 60), ("RR", 6, 6)])
def test_qz_solver_finds_planted_paths(rt, chain, count, minimum):
    """The eigenvalue solver as an independent route to the same paths (a slow cross-check).

    It once missed 2 to 3 of these T cases, depending on what ran before: Eigen's QZ failed to
    converge where its exceptional shifts, drawn from std::rand, were unlucky. Pencils with an
    invertible R(s) now go through a real Schur form instead.
    """
    rng = np.random.default_rng(21)
    cases = [plant_chain(rng, chain) for _ in range(count)]
    answers = rt.solve_batch(chain, *as_batch(cases), solver="qz")
    found = 0
    missed = []
    for index, (case, answer) in enumerate(zip(cases, answers)):
        hit = False
        for path in answer["paths"]:
            positions = [np.array(v["position"]) for v in path["vertices"]]
            ok, why = physical(case, positions, 1e-5, 1e-7, 1e-6)
            assert ok, why
            hit |= all(np.linalg.norm(p - q) < 1e-6 for p, q in zip(positions, case.positions))
        found += hit
        if not hit:
            missed.append(index)
    assert found >= minimum, f"missed cases {missed}"


def test_query_defaults_are_the_runtime_defaults(rt):
    """The CLI's query defaults mirror the runtime's Options; a drift would change answers."""
    from specpoly import query

    defaults = rt.default_options()
    assert defaults["pieces"] == query.DEFAULT_PIECES
    assert defaults["iterations"] == query.DEFAULT_ITERATIONS
    assert defaults["dent_steps"] == query.DEFAULT_DENT_STEPS
    assert defaults["truncation"] == query.DEFAULT_TRUNCATION


def test_sqrt_table_option_changes_the_systems_and_is_checked(rt):
    from specpoly.sqrt_approximant import runtime_table

    rng = np.random.default_rng(17)
    cases = [plant_chain(rng, "TR") for _ in range(40)]
    batch = as_batch(cases)
    twelve = rt.solve_batch("TR", *batch)  # the generated default
    six = rt.solve_batch("TR", *batch, sqrt_table=runtime_table(6))  # the supplement's table
    # More bins, more systems per tuple (fewer are pruned than added); every path still planted.
    assert sum(a["stats"]["systems"] for a in twelve) > sum(a["stats"]["systems"] for a in six)
    for answers in (six, twelve):
        for case, answer in zip(cases, answers):
            assert any(
                all(
                    np.linalg.norm(np.array(v["position"]) - q) < 1e-6
                    for v, q in zip(p["vertices"], case.positions)
                )
                for p in answer["paths"]
            )
    with pytest.raises(ValueError, match="sqrt_table: the last bin must end at 1"):
        rt.solve_batch("TR", *batch, sqrt_table=[[0.0, 0.5, 0.1, 1.0, 1.0, 1.0]])
    gap = [[0.0, 0.4, 0.1, 1.0, 1.0, 1.0], [0.5, 1.0, 0.1, 1.0, 1.0, 1.0]]
    with pytest.raises(ValueError, match=r"sqrt_table\[1\]: bins must cover \[0, 1\] in order"):
        rt.solve_batch("TR", *batch, sqrt_table=gap)
    with pytest.raises(ValueError, match=r"sqrt_table\[0\]: values must be finite"):
        rt.solve_batch("TR", *batch, sqrt_table=[[0.0, 1.0, float("nan"), 1.0, 1.0, 1.0]])


@pytest.mark.parametrize("chain,count", [("T", 60), ("RR", 4)])
def test_qz_answers_do_not_depend_on_what_ran_before(rt, chain, count):
    rng = np.random.default_rng(21)
    cases = [plant_chain(rng, chain) for _ in range(count)]
    arrays = as_batch(cases)

    def positions(answer):
        return [v["position"] for p in answer["paths"] for v in p["vertices"]]

    together = [positions(a) for a in rt.solve_batch(chain, *arrays, solver="qz", threads=2)]
    for i in reversed(range(count)):
        alone = rt.solve_batch(chain, *(a[i : i + 1] for a in arrays), solver="qz", threads=1)
        assert positions(alone[0]) == together[i], i
