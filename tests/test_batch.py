"""The batch API against the scalar solver on the benchmark's planted tuples, and its CLI."""

import json

import numpy as np
import pytest

from conftest import run_cli
from specpoly import bench, runtime
from specpoly.chain import Chain
from specpoly.forward import as_batch, plant_chain, plant_many
from specpoly.scoring import score_answers

# uv of the first vertex: both paths polish to rounding in double. In float the polish stops near
# float's own accuracy, which on ill-conditioned T tuples is a few 1e-4: there the two float
# answers differ by up to 2e-4 while each lies within 2e-4 of the double one.
UV_TOLERANCE = {"double": 1e-9, "float": 5e-4}


def _lanes():
    rt = runtime.load()
    out = ["scalar"]
    for lanes in ("avx2", "avx512"):
        try:
            rt.batch_lanes("double", lanes)
            out.append(lanes)
        except ValueError:
            pass
    return out


@pytest.mark.parametrize("chain", ["R", "T"])
@pytest.mark.parametrize("precision", ["double", "float"])
def test_batched_paths_equal_scalar(chain, precision):
    rt = runtime.load()
    cases = plant_many(3, chain, 1500)
    arrays = as_batch(cases)
    scalar = rt.solve_batch(chain, *arrays, precision=precision, threads=1, lanes="none")
    for lanes in _lanes():
        batched = rt.solve_batch(chain, *arrays, precision=precision, threads=2, lanes=lanes)
        for a, b in zip(scalar, batched):
            assert len(a["paths"]) == len(b["paths"]), lanes
            for p, q in zip(a["paths"], b["paths"]):
                uv_a = np.array(p["vertices"][0]["uv"])
                uv_b = np.array(q["vertices"][0]["uv"])
                assert np.abs(uv_a - uv_b).max() <= UV_TOLERANCE[precision], lanes
        scores = score_answers(cases, batched, precision)
        assert scores["recall"] == score_answers(cases, scalar, precision)["recall"]
        assert scores["invalid_paths"] == 0


@pytest.mark.parametrize("chain", ["R", "T"])
@pytest.mark.parametrize("precision", ["double", "float"])
def test_a_tuple_s_answer_does_not_depend_on_its_batch(chain, precision):
    # Partitions of a query file (specpoly solve --dask) must answer as one batch does: the same
    # bits whatever shares a tuple's SIMD lanes, its position in them, or the thread count.
    rt = runtime.load()
    cases = plant_many(8, chain, 240)
    arrays = as_batch(cases)
    whole = rt.solve_batch(chain, *arrays, precision=precision, threads=2)
    order = np.random.default_rng(1).permutation(len(cases))
    shuffled = rt.solve_batch(
        chain, *(a[order] for a in arrays), precision=precision, threads=1, batch=7
    )
    alone = [
        rt.solve_batch(chain, *(a[i : i + 1] for a in arrays), precision=precision)[0]
        for i in range(0, len(cases), 12)
    ]

    def positions(answer):
        return [v["position"] for p in answer["paths"] for v in p["vertices"]]

    for k, i in enumerate(order):
        assert positions(shuffled[k]) == positions(whole[i])
    for k, i in enumerate(range(0, len(cases), 12)):
        assert positions(alone[k]) == positions(whole[i])
    assert sum(len(a["paths"]) for a in whole) > 0


def test_bisection_chains_batch_tuple_by_tuple():
    rt = runtime.load()
    from specpoly.forward import plant_chain

    rng = np.random.default_rng(5)
    cases = [plant_chain(rng, "RR") for _ in range(20)]
    arrays = as_batch(cases)
    one = rt.solve_batch("RR", *arrays, threads=1, lanes="none")
    two = rt.solve_batch("RR", *arrays, threads=2)
    assert [len(a["paths"]) for a in one] == [len(b["paths"]) for b in two]


def test_small_batches_split_into_several_tasks_per_thread_answer_alike():
    """20 RR tuples on two threads run as 7 tasks of 3 (load balance); the same bits as one."""
    rng = np.random.default_rng(9)
    arrays = as_batch([plant_chain(rng, "RR") for _ in range(20)])
    rt = runtime.load()
    one = rt.solve_batch("RR", *arrays, threads=1, arrays=True)
    two = rt.solve_batch("RR", *arrays, threads=2, arrays=True)
    assert one["offsets"][-1] >= 20
    for key in ("offsets", "positions", "uv", "residual", "v_roots", "candidates"):
        np.testing.assert_array_equal(one[key], two[key], err_msg=key)


@pytest.mark.parametrize("chain", ["R", "T", "RR"])
def test_numpy_answers_hold_the_same_paths_as_the_list(chain):
    # arrays=True is the flat output a renderer takes (no object per path); it must be the same
    # answers as the list, tuple by tuple, including tuples without paths.
    rt = runtime.load()
    if chain == "RR":
        from specpoly.forward import plant_chain

        rng = np.random.default_rng(2)
        cases = [plant_chain(rng, chain) for _ in range(12)]
    else:
        cases = plant_many(4, chain, 300)
    arrays = as_batch(cases)
    listed = rt.solve_batch(chain, *arrays, threads=2)
    flat = rt.solve_batch(chain, *arrays, threads=2, arrays=True)
    offsets = flat["offsets"]
    assert offsets.shape == (len(cases) + 1,) and offsets[0] == 0
    assert flat["positions"].shape == (offsets[-1], len(chain), 3)
    assert flat["uv"].shape == (offsets[-1], len(chain), 2)
    for i, answer in enumerate(listed):
        rows = range(offsets[i], offsets[i + 1])
        assert len(rows) == len(answer["paths"])
        for row, path in zip(rows, answer["paths"]):
            assert flat["residual"][row] == path["residual"]
            for k, vertex in enumerate(path["vertices"]):
                assert tuple(flat["positions"][row, k]) == tuple(vertex["position"])
                assert tuple(flat["uv"][row, k]) == tuple(vertex["uv"])
        for key in ("v_roots", "candidates", "rejected", "degenerate"):
            assert flat[key][i] == answer["stats"][key]
    assert offsets[-1] > 0


def test_bench_batch_json_contract():
    result = run_cli(
        "bench",
        *("--chain", "R", "--tuples", "300", "--repeats", "2", "--sympy-tuples", "0"),
        *("--threads", "2", "--batch", "64", "--json"),
    )
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["us_per_tuple"] > 0
    assert report["tuples_per_second"] == pytest.approx(1e6 / report["us_per_tuple"])
    assert 0 < report["percent_of_peak"] < 100
    # The peak is the FMA probe's on two threads, and the share is the kernels' flops against it.
    flops = runtime.load().chain_info("R")["flops"]
    assert report["peak_flops_per_second"] > 0
    assert report["percent_of_peak"] == pytest.approx(
        100 * flops * report["tuples_per_second"] / report["peak_flops_per_second"]
    )
    assert report["threads"] == 2 and report["batch"] == 64
    assert report["recall"] == 1.0


def test_side_by_side_comparison_and_its_report():
    """`--batched`: every row of a chain, interleaved, and the report's figures from those rows."""
    rows = bench.compare_paths(Chain.parse("R"), repeats=2, tuples=120, min_seconds=0)
    configs = {(r["path"], r["precision"], r["threads"]) for r in rows}
    assert configs == {
        (path, precision, threads)
        for path in ("scalar", "batched")
        for precision in ("double", "float")
        for threads in (1, 2)
    }
    for r in rows:
        assert r["repeats"] == 2 and r["us_per_tuple"] > 0, r
        assert r["invalid_paths"] == 0, r
        assert r["recall"] >= (1.0 if r["precision"] == "double" else 0.98), r
    batched = next(r for r in rows if r["path"] == "batched" and r["threads"] == 1)
    assert {"pack", "roots", "validation"} <= set(batched["phases"])
    text = "\n".join(bench.compare_markdown({"R": rows}))
    # The profiling paragraph quotes the shares of this run's batched double row.
    phases = batched["phases"]
    total = sum(phases.values())
    assert f"roots {100 * phases['roots'] / total:.0f}%" in text
    assert "float over double (one thread; target ≥ 1.7x): R scalar" in text
    assert "(2–2 rounds here)" in text


def test_side_by_side_rounds_continue_for_their_time():
    """Rows keep taking turns until their chain's time has passed, and report the count."""
    rows = bench.compare_paths(Chain.parse("R"), repeats=2, tuples=40, min_seconds=0.3)
    rounds = {r["repeats"] for r in rows}
    assert len(rounds) == 1 and rounds.pop() > 2
    # Multi-vertex chains go by their own time (one-vertex chains' does not apply), and run at
    # least min(repeats, 3) rounds.
    rr = Chain.parse("RR")
    rows = bench.compare_paths(rr, repeats=5, tuples=4, min_seconds=0, multi_seconds=0)
    assert {r["repeats"] for r in rows} == {3}
    rows = bench.compare_paths(rr, repeats=1, tuples=4, min_seconds=0, multi_seconds=0.3)
    rounds = {r["repeats"] for r in rows}
    assert len(rounds) == 1 and rounds.pop() > 3


def test_bad_lanes_and_threads_are_one_line_errors():
    result = run_cli("bench", "--chain", "R", "--lanes", "neon")
    assert result.returncode == 2 and "--lanes" in result.stderr
    result = run_cli("bench", "--chain", "R", "--threads", "-1")
    assert result.returncode == 2 and "--threads" in result.stderr


def _arrays(chain: str) -> list[np.ndarray]:
    """Eight planted tuples of the chain as writable batch arrays."""
    rng = np.random.default_rng(5)
    cases = (
        plant_many(5, chain, 8) if len(chain) == 1 else [plant_chain(rng, chain) for _ in range(8)]
    )
    arrays = [np.array(a, copy=True) for a in as_batch(cases)]
    assert arrays[2].shape[1] == len(chain)
    return arrays


@pytest.mark.parametrize(
    ("array", "where", "value", "message"),
    [
        (0, (3, 1), np.nan, r"starts\[3\]: values must be finite"),
        (1, (2, 0), np.inf, r"ends\[2\]: values must be finite"),
        (2, (5, 0, 0, 2, 1), np.nan, r"triangles\[5, 0\]: values must be finite"),
        (2, (5, 0, 1, 2), 0.0, r"triangles\[5, 0\]: zero normal at corner 2"),
        (3, (4, 0), -1.0, r"eta\[4, 0\]: must be finite and > 0"),
        (3, (4, 0), np.nan, r"eta\[4, 0\]: must be finite and > 0"),
    ],
)
@pytest.mark.parametrize("chain", ["R", "RR"])
def test_bad_array_rows_are_named_not_solved(chain, array, where, value, message):
    """A NaN, a zero normal or a bad index ratio in the numpy batch is an error naming its row."""
    rt = runtime.load()
    arrays = _arrays(chain)
    arrays[array][where] = value
    with pytest.raises(ValueError, match=message):
        rt.solve_batch(chain, *arrays, precision="double")


@pytest.mark.parametrize("chain", ["R", "RR"])
def test_degenerate_triangle_in_the_batch_is_named(chain):
    rt = runtime.load()
    arrays = _arrays(chain)
    arrays[2][6, 0, 0, 2] = arrays[2][6, 0, 0, 1]  # two equal corners
    with pytest.raises(ValueError, match=r"triangles\[6, 0\]: zero-area \(degenerate\) triangle"):
        rt.solve_batch(chain, *arrays, precision="double")
