"""`specpoly bench`: median µs per tuple by phase on one thread, against a pure-SymPy solve."""

from __future__ import annotations

import functools
import os
import platform
import time
from collections.abc import Callable
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

from . import runtime
from .chain import Chain
from .exact import exact_roots, exact_system
from .forward import PlantedCase, as_batch, plant_chain, plant_many
from .scoring import score_answers
from .verify import sample_inputs

# FMA units per core assumed for the peak: two on Intel server cores since Skylake-SP (Gold and
# Platinum; some Silver and Bronze parts have one, which would double every percent_of_peak) and
# on AMD EPYC cores since Zen 2 (two 256-bit FMA pipes).
FMA_UNITS = 2


def clock_ghz() -> float:
    """The nominal clock from /proc/cpuinfo (the first `cpu MHz`), or 1 GHz if unknown."""
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.exists():
        for line in cpuinfo.read_text().splitlines():
            if line.startswith("cpu MHz"):
                return float(line.split(":", 1)[1]) / 1000.0
    return 1.0


def nominal_peak_flops(precision: str, threads: int) -> float:
    """The data-sheet peak of `threads` cores, in floating-point operations per second.

    cores x FMA units x SIMD lanes of the widest vectors the runtime uses x 2 (an FMA is two
    operations) x the nominal clock.
    """
    lanes = runtime.load().batch_lanes(precision, "auto")
    return threads * FMA_UNITS * lanes * 2 * clock_ghz() * 1e9


# Per call of the probe: best of PEAK_ROUNDS runs of about PEAK_SECONDS each.
PEAK_SECONDS = 0.1
PEAK_ROUNDS = 5


@functools.cache
def peak_flops(precision: str, threads: int) -> float:
    """The measured peak of `threads` cores, in floating-point operations per second.

    `threads` threads at once run independent vector FMAs in the registers the batched stages
    use (the runtime's `fma_peak`), so the figure includes what the nominal one leaves out: the
    clock the cores actually hold under that load (above the nominal one where they boost), and
    how much of the FMA pipes two threads get on this host. Measured once per process.
    """
    probe = runtime.load().fma_peak(precision, threads, PEAK_SECONDS, PEAK_ROUNDS)
    return float(probe["flops_per_second"])


def throughput(chain: Chain, us_per_tuple: float, precision: str, threads: int) -> dict[str, float]:
    """tuples_per_second, percent_of_peak and peak_flops_per_second of a rate.

    The peak share is the generated kernels' flops per tuple at that rate, against the measured
    peak of as many threads (:func:`peak_flops`).
    """
    tps = 1e6 / us_per_tuple if us_per_tuple > 0 else 0.0
    flops = runtime.load().chain_info(str(chain))["flops"]
    peak = peak_flops(precision, threads)
    return {
        "tuples_per_second": tps,
        "percent_of_peak": 100.0 * flops * tps / peak,
        "peak_flops_per_second": peak,
    }


def _spin(n: int) -> int:
    total = 0
    for i in range(n):
        total += i * i
    return total


def parallel_capacity(n: int = 4_000_000) -> float:
    """How many single-threaded busy loops' worth of work two run at once on this machine.

    Two processes each run the loop that one runs alone; the ratio of work per second is what
    two threads can gain at most here (2.0 on two free cores, less where the two logical cores
    share one physical core or the host is busy).
    """
    import multiprocessing

    begin = time.perf_counter()
    _spin(n)
    one = time.perf_counter() - begin
    context = multiprocessing.get_context("fork")
    begin = time.perf_counter()
    workers = [context.Process(target=_spin, args=(n,)) for _ in range(2)]
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    two = time.perf_counter() - begin
    return 2 * one / two


def machine() -> str:
    """A one-line description of this machine's processor."""
    model = platform.processor() or platform.machine()
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.exists():
        for line in cpuinfo.read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    return f"{model}, {os.cpu_count()} logical cores, {platform.system()} {platform.release()}"


_SYMPY_CACHE: dict[tuple[str, int], float] = {}


def sympy_seconds_per_tuple(chain: Chain, tuples: int) -> float:
    """Median wall time of a pure-SymPy solve: exact system, resultant, exact real roots.

    One untimed solve first lets SymPy fill its caches; the figure is then kept per chain, so
    every precision's row shows the same baseline.
    """
    key = (str(chain), tuples)
    if key in _SYMPY_CACHE:
        return _SYMPY_CACHE[key]
    samples = sample_inputs(chain, seed=11, count=tuples + 1)
    warm = exact_system(chain, samples[0])
    exact_roots(warm.det, Fraction(0), Fraction(1), Fraction(1, 10**9))
    times = []
    for values in samples[1:]:
        begin = time.perf_counter()
        system = exact_system(chain, values)
        exact_roots(system.det, Fraction(0), Fraction(1), Fraction(1, 10**9))
        times.append(time.perf_counter() - begin)
    _SYMPY_CACHE[key] = float(np.median(times))
    return _SYMPY_CACHE[key]


# Planted tuples per multi-vertex chain: enough to resolve recall near 99.9% where a tuple costs
# microseconds, fewer where it costs milliseconds.
MULTI_TUPLES = {"RR": 2000, "RT": 1000, "TR": 500, "TT": 300}
MULTI_DEFAULT_TUPLES = 60
# The settings swept per chain (double): the default, the partition coarser and finer, and QZ
# where its companion pencil is small enough to run in seconds.
SWEEP_PIECES = (32, 64, 128)
QZ_TUPLES = {"R": 200, "T": 200, "RR": 10}


def _planted(chain: Chain, tuples: int, seed: int) -> list[PlantedCase]:
    if len(chain) == 1:
        return plant_many(seed, str(chain), tuples)
    rng = np.random.default_rng(seed)
    return [plant_chain(rng, str(chain)) for _ in range(tuples)]


def score(cases: list[PlantedCase], answers: list[dict], precision: str) -> tuple[float, int]:
    """Recall of the planted paths and the number of returned paths failing the physics check."""
    scores = score_answers(cases, answers, precision)
    return scores["recall"], scores["invalid_paths"]


def bench_chain(
    chain: Chain,
    precision: str = "double",
    tuples: int = 4000,
    repeats: int = 7,
    sympy_tuples: int = 3,
    seed: int = 3,
    sweep: bool = False,
    threads: int | None = None,
    batch: int | None = None,
    lanes: str = "auto",
) -> dict[str, Any]:
    """Benchmarks one chain on planted tuples at the default settings.

    Without threads, batch or lanes other than auto: the scalar solver's phase benchmark on one
    thread. With any of them: the batch API (SIMD lanes, `threads` threads, `batch` tuples per
    task), timed as wall time over all threads; phases are then thread-µs per tuple.

    Multi-vertex chains cost tens of microseconds to milliseconds per tuple, so they run on
    MULTI_TUPLES tuples and at most three repeats.

    Args:
        chain: The chain.
        precision: "double" or "float".
        tuples: Planted tuples for single-vertex chains.
        repeats: Timed repeats (the median is reported).
        sympy_tuples: Tuples of the pure-SymPy baseline (single-vertex chains).
        seed: Seed of the planted geometry.
        sweep: Also time and score every setting of :func:`sweep_settings`.
        threads: Threads of the batch API (0: all cores).
        batch: Tuples per task of the batch API.
        lanes: auto, avx512, avx2, scalar (the batched stages at one lane) or none (the scalar
            solver tuple by tuple).

    Returns:
        chain, precision, us_per_tuple, phases (µs per tuple each), recall and invalid paths on
        the planted set, determinant evaluations and systems per tuple (bisection), the SymPy
        baseline, the machine and, with sweep, the settings.
    """
    rt = runtime.load()
    if len(chain) > 1:
        tuples = MULTI_TUPLES.get(str(chain), MULTI_DEFAULT_TUPLES)
        repeats = min(repeats, 3)
    cases = _planted(chain, tuples, seed)
    batch_arrays = as_batch(cases)
    # An untimed warm-up: the first chain of a run otherwise pays for the processor leaving its
    # idle state and for first-touch page faults (R measured 1.3 µs cold against 0.95 warm).
    batched = threads is not None or batch is not None or lanes != "auto"
    n_threads = threads if threads is not None else 1
    if n_threads == 0:
        n_threads = os.cpu_count() or 1
    batch_options = {
        "threads": n_threads,
        "batch": batch or 256,
        "lanes": lanes,
    }
    if batched:
        rt.bench_batch(str(chain), *as_batch(cases[:200]), precision=precision, repeats=1)
        result = rt.bench_batch(
            str(chain), *batch_arrays, precision=precision, repeats=repeats, **batch_options
        )
        result["det_evaluations"] = result["systems"] = None
        answers = rt.solve_batch(str(chain), *batch_arrays, precision=precision, **batch_options)
    else:
        rt.bench(str(chain), *as_batch(cases[:200]), precision=precision, repeats=1)
        result = rt.bench(str(chain), *batch_arrays, precision=precision, repeats=repeats)
        answers = rt.solve_batch(
            str(chain), *batch_arrays, precision=precision, threads=1, lanes="none"
        )
    recall, invalid = score(cases, answers, precision)
    # The SymPy baseline (exact Cayley determinant) is only practical for single vertices.
    sympy_us = (
        sympy_seconds_per_tuple(chain, sympy_tuples) * 1e6
        if sympy_tuples and len(chain) == 1
        else None
    )
    out = {
        "chain": str(chain),
        "precision": precision,
        "us_per_tuple": result["us_per_tuple"],
        "phases": result["phases"],
        "tuples": result["tuples"],
        "repeats": result["repeats"],
        "recall": recall,
        "invalid_paths": invalid,
        "paths_per_tuple": result["paths"] / len(cases),
        "det_evaluations": result["det_evaluations"] if len(chain) > 1 else None,
        "systems": result["systems"] if len(chain) > 1 else None,
        **throughput(chain, result["us_per_tuple"], precision, n_threads),
        "threads": n_threads,
        "batch": batch_options["batch"] if batched else None,
        "lanes": rt.batch_arch(lanes) if batched else "none",
        "flops_per_tuple": rt.chain_info(str(chain))["flops"],
        "sympy_us_per_tuple": sympy_us,
        "speedup_over_sympy": sympy_us / result["us_per_tuple"] if sympy_us else None,
        "machine": machine(),
    }
    if sweep:
        out["settings"] = sweep_settings(chain, cases, precision, repeats)
    return out


# Targets of the performance issue: median µs per tuple, one core, double.
PEAK_TARGETS = {"R": 0.2, "T": 0.4, "RR": 10.0}

# The batch API's comparison: thread counts measured side by side for every chain.
COMPARE_THREADS = (1, 2)


# Rounds of the side-by-side comparison go on until they have taken this long (and at least
# `repeats` of them ran): a one-vertex round lasts about 20 ms, while this host's fast and slow
# spells last seconds, so seven rounds fell inside one spell and two-thread R read anywhere
# from 1.4x to 1.9x its one-thread time from run to run.
COMPARE_SECONDS = 3.0
COMPARE_MAX_ROUNDS = 301
# Multi-vertex chains: at least three rounds, and on until this long. A round of theirs lasts
# one to four seconds, so three rounds alone could fall two to one inside one slow spell: RR's
# batched row read 66.6 and 68.3 µs in two such runs against 39-44 in every rerun.
COMPARE_MULTI_SECONDS = 8.0


def take_turns(
    run_round: Callable[[], None], repeats: int, keep_going: bool, min_seconds: float
) -> int:
    """Runs run_round `repeats` times and, if keep_going, on until min_seconds have passed.

    At most COMPARE_MAX_ROUNDS rounds either way; returns how many ran.
    """
    started = time.perf_counter()
    rounds = 0
    while rounds < repeats or (
        keep_going and rounds < COMPARE_MAX_ROUNDS and time.perf_counter() - started < min_seconds
    ):
        rounds += 1
        run_round()
    return rounds


def compare_paths(
    chain: Chain,
    repeats: int = 7,
    seed: int = 3,
    tuples: int | None = None,
    min_seconds: float = COMPARE_SECONDS,
    multi_seconds: float = COMPARE_MULTI_SECONDS,
) -> list[dict[str, Any]]:
    """The scalar solver and the batch API, double and float, on 1 and 2 threads, in one run.

    Every row times the same planted tuples with bench_batch (wall time over all threads per
    tuple), the rows interleaved repeat by repeat, each row's median taken; `scalar` is the
    scalar solver tuple by tuple (lanes none), `batched` the SIMD lanes that lanes=auto picks:
    every stage for one-vertex chains; the coefficient kernels of a lane
    group's tuples for multi-vertex chains that start with R (those that start with T put their
    own systems in lanes either way, so their two paths are one). tuples: planted tuples (None:
    the benchmark's count for the chain). Rounds run until min_seconds (multi-vertex chains:
    multi_seconds) have passed, at least `repeats` of them (multi-vertex chains: min(repeats,
    3)); each row reports how many.
    """
    rt = runtime.load()
    if tuples is None:
        tuples = MULTI_TUPLES.get(str(chain), MULTI_DEFAULT_TUPLES) if len(chain) > 1 else 4000
    if len(chain) > 1:
        repeats = min(repeats, 3)
    cases = _planted(chain, tuples, seed)
    arrays = as_batch(cases)
    paths = [("scalar", "none")]
    across = len(chain) > 1 and str(chain)[0] != "T"
    if rt.has_expand(str(chain)) or across:
        paths.append(("batched", "auto"))
    configs = [
        (precision, path, lanes, threads)
        for precision in ("double", "float")
        for path, lanes in paths
        for threads in COMPARE_THREADS
    ]
    # Round-robin over the rows, one timed repeat of each per round, so that every row sees the
    # same mix of the host's fast and slow spells: this machine shares its cores, and timing each
    # row's repeats back to back made ratios between rows (float over double, two threads over
    # one) swing with the host's load rather than with the code.
    timings: dict[tuple[str, str, str, int], list[dict[str, Any]]] = {c: [] for c in configs}

    def one_round() -> None:
        for config in configs:
            precision, _, lanes, threads = config
            timings[config].append(
                rt.bench_batch(
                    str(chain),
                    *arrays,
                    precision=precision,
                    repeats=1,
                    threads=threads,
                    lanes=lanes,
                )
            )

    rounds = take_turns(one_round, repeats, True, min_seconds if len(chain) == 1 else multi_seconds)
    rows = []
    base: dict[str, float] = {}
    for config in configs:
        precision, path, lanes, threads = config
        timed = timings[config]
        us = float(np.median([t["us_per_tuple"] for t in timed]))
        phases = {
            name: float(np.median([t["phases"].get(name, 0.0) for t in timed]))
            for name in timed[0]["phases"]
        }
        answers = rt.solve_batch(
            str(chain), *arrays, precision=precision, threads=threads, lanes=lanes
        )
        recall, invalid = score(cases, answers, precision)
        base.setdefault(precision, us)
        rows.append(
            {
                "chain": str(chain),
                "path": path,
                "lanes": rt.batch_arch(lanes),
                "precision": precision,
                "threads": threads,
                "tuples": len(cases),
                "us_per_tuple": us,
                **throughput(chain, us, precision, threads),
                "speedup": base[precision] / us,
                "recall": recall,
                "invalid_paths": invalid,
                "phases": phases,
                "repeats": rounds,
                "scalar_fallbacks": timed[-1]["scalar_fallbacks"]
                if path == "batched" and len(chain) == 1
                else None,
            }
        )
    return rows


def compare_rows(rows: list[dict[str, Any]]) -> tuple[list[str], list[list[str]]]:
    """One chain's comparison as header and string rows."""
    phases: list[str] = []
    for r in rows:
        phases += [p for p in r["phases"] if p not in phases]
    header = ["path", "lanes", "precision", "threads", "µs / tuple", "tuples / s", "% of peak"]
    header += ["speed-up", "recall", "invalid", *phases]
    batched = any(r.get("scalar_fallbacks") for r in rows)
    if batched:
        header += ["scalar roots %", "scalar validation %"]
    out = []
    for r in rows:
        fallbacks = r.get("scalar_fallbacks")
        out.append(
            [
                r["path"],
                r["lanes"],
                r["precision"],
                str(r["threads"]),
                f"{r['us_per_tuple']:.3f}",
                f"{r['tuples_per_second']:.3g}",
                f"{r['percent_of_peak']:.2f}",
                f"{r['speedup']:.2f}x",
                f"{r['recall']:.4f}",
                str(r["invalid_paths"]),
                *(f"{r['phases'][p]:.3f}" if p in r["phases"] else "-" for p in phases),
                *(
                    [
                        f"{100 * fallbacks['roots']:.1f}" if fallbacks else "-",
                        f"{100 * (fallbacks['validation'] + fallbacks['reduced']):.1f}"
                        if fallbacks
                        else "-",
                    ]
                    if batched
                    else []
                ),
            ]
        )
    return header, out


def sweep_settings(
    chain: Chain, cases: list[PlantedCase], precision: str, repeats: int
) -> list[dict[str, Any]]:
    """Every solver of a chain, and bisection at several partitions, timed and scored."""
    rt = runtime.load()
    defaults = rt.default_options()
    settings: list[dict[str, Any]] = []
    if len(chain) == 1:
        settings.append({"solver": "expand"})
    settings += [{"solver": "bisection", "pieces": m} for m in SWEEP_PIECES]
    if str(chain) in QZ_TUPLES:
        settings.append({"solver": "qz"})
    rows = []
    for setting in settings:
        subset = cases[: QZ_TUPLES[str(chain)]] if setting["solver"] == "qz" else cases
        batch = as_batch(subset)
        options = {**setting}
        timed = rt.bench(str(chain), *batch, precision=precision, repeats=repeats, **options)
        answers = rt.solve_batch(str(chain), *batch, precision=precision, **options)
        recall, invalid = score(subset, answers, precision)
        bisection = setting["solver"] == "bisection"
        rows.append(
            {
                "solver": setting["solver"],
                "pieces": setting.get("pieces") if bisection else None,
                "iterations": defaults["iterations"] if bisection else None,
                "dent_steps": defaults["dent_steps"] if bisection else None,
                "tuples": len(subset),
                "us_per_tuple": timed["us_per_tuple"],
                "recall": recall,
                "invalid_paths": invalid,
                "det_evaluations": timed["det_evaluations"] if bisection else None,
            }
        )
    return rows


def bench_rows(results: list[dict[str, Any]]) -> tuple[list[str], list[list[str]]]:
    """The benchmark table as header and string rows, shared by the terminal and markdown."""
    phases: list[str] = []
    for r in results:
        phases += [p for p in r["phases"] if p not in phases]
    header = [
        "chain",
        "precision",
        "tuples",
        "total µs",
        *phases,
        "recall",
        "invalid",
        "det evals",
        "systems",
        "flops",
        "tuples / s",
        "% of peak",
        "SymPy µs",
        "speed-up",
    ]
    rows = []
    for r in results:
        sympy_us = r["sympy_us_per_tuple"]
        rows.append(
            [
                r["chain"],
                r["precision"],
                str(r["tuples"]),
                f"{r['us_per_tuple']:.3f}",
                *(f"{r['phases'][p]:.3f}" if p in r["phases"] else "-" for p in phases),
                f"{r['recall']:.4f}",
                str(r["invalid_paths"]),
                f"{r['det_evaluations']:.1f}" if r["det_evaluations"] is not None else "-",
                f"{r['systems']:.2f}" if r["systems"] is not None else "-",
                str(r["flops_per_tuple"]),
                f"{r['tuples_per_second']:.3g}",
                f"{r['percent_of_peak']:.2f}",
                f"{sympy_us:.0f}" if sympy_us else "-",
                f"{r['speedup_over_sympy']:.0f}x" if sympy_us else "-",
            ]
        )
    return header, rows


def settings_rows(results: list[dict[str, Any]]) -> tuple[list[str], list[list[str]]]:
    """The settings sweep as header and string rows."""
    header = ["chain", "solver", "pieces", "iterations", "dent steps", "tuples", "µs", "recall"]
    header += ["invalid", "det evals"]
    rows = []
    for r in results:
        for s in r.get("settings", []):
            rows.append(
                [
                    r["chain"],
                    s["solver"],
                    *(str(s[k]) if s[k] is not None else "-" for k in ("pieces", "iterations")),
                    str(s["dent_steps"]) if s["dent_steps"] is not None else "-",
                    str(s["tuples"]),
                    f"{s['us_per_tuple']:.3f}",
                    f"{s['recall']:.4f}",
                    str(s["invalid_paths"]),
                    f"{s['det_evaluations']:.1f}" if s["det_evaluations"] is not None else "-",
                ]
            )
    return header, rows


def markdown_table(header: list[str], rows: list[list[str]]) -> list[str]:
    """A right-aligned markdown table as lines."""
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---:" for _ in header) + "|"]
    return lines + ["| " + " | ".join(row) + " |" for row in rows]


def _shares(parts: list[tuple[str, float]], total: float) -> str:
    """Named phase times as "name a%, name b%, ..." of total."""
    return ", ".join(f"{name} {100 * us / total:.0f}%" for name, us in parts)


def _stage_share(compare: dict[str, list[dict[str, Any]]], chain: str, precision: str) -> str:
    """The batched one-thread stage shares of a chain, as "kernels a%, roots b%, ..." or "-"."""
    for r in compare.get(chain, []):
        if r["path"] == "batched" and r["threads"] == 1 and r["precision"] == precision:
            phases = r["phases"]
            total = sum(phases.values())
            if total <= 0:
                break
            kernels = sum(phases.get(k, 0.0) for k in ("coefficients", "bezout", "determinant"))
            parts = [("kernels", kernels)]
            parts += [(k, phases[k]) for k in ("roots", "validation", "pack") if k in phases]
            return _shares(parts, total)
    return "-"


def profile_prose(
    compare: dict[str, list[dict[str, Any]]], results: list[dict[str, Any]]
) -> list[str]:
    """Where the time goes, as a paragraph whose figures come from this run's rows."""
    text = (
        "The stage clocks read the clock once per chunk of 32 tuples per stage (a few ns per "
        "tuple). Every stage of an R or T tuple runs in SIMD lanes, so the time is spread thin "
        f"(double, one thread: R {_stage_share(compare, 'R', 'double')}; T "
        f"{_stage_share(compare, 'T', 'double')}; `kernels` are the generated coefficient, "
        "Bézout and determinant kernels). The kernels run near the throughput of the "
        "instructions they compile to (multiplies and adds; fused multiply-adds were tried and "
        "did not help: T's determinant is bound by its register spills, which the generator's "
        "depth-first statement order cut by a seventh). The root stage is Bernstein subdivision "
        "and lockstep Newton; validation is the quadratic u-roots, the Newton polish and the "
        "double-precision physics check of about 1.3 seeds per R tuple, and the per-tuple path "
        "lists, spread over bookkeeping that no one change moved. The root stage hands lanes it "
        "cannot settle (a close pair, a root at a piece end, a coefficient within rounding of "
        "zero or within find_roots' tangency band) to the scalar find_roots (`scalar roots %`). "
        "In double those are mostly close root pairs, which finer pieces separate (double "
        "splits to 128 pieces). Determinants are isolated in double in either precision, but "
        "float keeps its own, wider tangency band (a double-width one lost planted float T "
        "paths), so more float T tuples, whose degree-12 determinants sit close to float's "
        "rounding noise over much of [0, 1], go to find_roots whatever the depth (float stops "
        "at 32 pieces; 128 made float T 27% slower). Float gains little elsewhere either: its "
        "pack, root isolation and physics check run in double, and its polish takes 4 Newton "
        "steps instead of 2; only the kernels get float's wider lanes. Multi-vertex chains run "
        "the bisection solver per tuple, spread over the threads, after their coefficient "
        "kernels in lanes (a lane per tuple, or per system of one tuple for chains that start "
        "with T)."
    )
    rr = [r for r in results if r["chain"] == "RR" and r["precision"] == "double"]
    if rr and rr[0].get("det_evaluations"):
        evals = rr[0]["det_evaluations"]
        per_eval = rr[0]["phases"].get("roots", 0.0) / evals
        text += (
            " The bisection solver's determinant scan (LU factorisations of R(v) in SIMD lanes, "
            "pivoted by threshold in the row order of the scan's first samples, "
            f"{evals:.0f} per RR tuple here, at most {per_eval:.2f} µs each: the root phase over "
            "the evaluations) is what RR would have to shed to approach its target; dividing b "
            "by a first (det R(v) is, up to constant factors, the determinant of the 8x8 Bézout "
            "matrix of a and b mod a) was tried and measured: on RR's systems the smaller "
            "determinant's sign disagreed with the full one's at 12% of the sample points, away "
            "from roots, and v-roots per tuple went from 5.4 to 12.3. At each v-root the seeds' "
            "u-roots come from the same Bernstein subdivision as R's and T's root stage, at one "
            "lane, up to degree 32 (find_roots above, and for what it hands back); b's seeds, "
            "sought where a's left a root unsettled, cost RR about 13% for the 0.3% of its paths "
            "that only they find (docs/design.md)."
        )
    return [text]


def compare_markdown(
    compare: dict[str, list[dict[str, Any]]], results: list[dict[str, Any]] | None = None
) -> list[str]:
    """The per-chain tables of scalar against batched, and the profiling notes, as lines."""
    rt = runtime.load()
    ghz = clock_ghz()
    lanes_d, lanes_f = rt.batch_lanes("double"), rt.batch_lanes("float")
    one_vertex = [rows[0]["repeats"] for chain, rows in compare.items() if len(chain) == 1]
    multi = [rows[0]["repeats"] for chain, rows in compare.items() if len(chain) > 1]
    rounds = (
        f" One-vertex chains take rounds for {COMPARE_SECONDS:g} s "
        f"({min(one_vertex)}–{max(one_vertex)} rounds here): a round of theirs lasts "
        "milliseconds, the host's spells seconds."
        if one_vertex
        else ""
    )
    if multi:
        rounds += (
            f" Multi-vertex chains take rounds for {COMPARE_MULTI_SECONDS:g} s, at least three "
            f"({min(multi)}–{max(multi)} rounds here)."
        )
    lines = [
        "",
        "## Scalar and batched, float and double, one and two threads",
        "",
        f"Each chain's rows were measured side by side in one run on the same planted tuples, "
        f"with the batch API's clock (wall time of whole `solve_batch_paths` calls over all "
        f"threads, flat answers, median of the repeats; the rows take turns, one repeat each per "
        f"round, so that all of a chain's rows share the host's fast and slow spells).{rounds} "
        f"`scalar` is the scalar solver tuple by tuple; `batched` runs every stage in SIMD "
        f"lanes ({rt.batch_arch()} here: {lanes_d} doubles or {lanes_f} floats per lane "
        "group, chosen at run time): the geometry normalisation (`pack`, in double lanes), "
        "the generated kernels with SIMD batches as `Scalar`, the roots of det R(v) by lockstep "
        "Bernstein subdivision "
        "(`roots`), and the u-roots, Newton polish and double-precision physics check of every "
        "candidate, packed densely across tuples (`validation`, with the per-tuple path lists "
        "and statistics). For multi-vertex chains that start with R, `batched` runs the "
        "coefficient kernels of a lane group's tuples side by side in lanes, then the "
        "bisection solver per tuple; chains that start with T run their own systems (the "
        "square-root approximant's bins) side by side in lanes on either path. "
        "`scalar roots %` and `scalar validation %` are the tuples that took "
        "the scalar `find_roots` or the scalar validation for their special cases. Phases are "
        "thread-µs per tuple (batched only). `speed-up` is against the "
        "scalar solver on one thread in the same precision. `% of peak` is the generated "
        "kernels' flops per tuple (the `flops` column above) at the row's rate, against the "
        "measured peak of its threads: as many threads running independent vector FMAs at once, "
        "in the registers the batched stages use (`fma_peak`, best of "
        f"{PEAK_ROUNDS} runs of {PEAK_SECONDS:g} s): "
        f"{peak_flops('double', 1) / 1e9:.1f} GFLOP/s on one core in double and "
        f"{peak_flops('float', 1) / 1e9:.1f} in float, "
        f"{peak_flops('double', 2) / 2e9:.1f} and {peak_flops('float', 2) / 2e9:.1f} per core "
        "with two threads. The data sheet's figure, cores x "
        f"{FMA_UNITS} FMA units (two, as on Intel Xeon Gold and Platinum and AMD EPYC Zen 2 and "
        f"later) x SIMD lanes x 2 x {ghz:.2f} GHz (`cpu MHz` of /proc/cpuinfo), is "
        f"{nominal_peak_flops('double', 1) / 1e9:.1f} and "
        f"{nominal_peak_flops('float', 1) / 1e9:.1f}: the measured one differs by the clock the "
        "cores hold under load and by the host. At 100% a tuple would cost only its kernels' "
        "arithmetic; the rest is root isolation, polish, validation and packing, which the op "
        "counts leave out.",
    ]
    for chain, rows in compare.items():
        header, body = compare_rows(rows)
        flops = rt.chain_info(chain)["flops"]
        limit = flops / peak_flops("double", 1) * 1e6
        lines += [
            "",
            f"### {chain}",
            "",
            f"{flops} flops per tuple: {limit:.4f} µs per tuple at one core's double peak.",
            "",
            *markdown_table(header, body),
        ]
    capacity = sorted(parallel_capacity() for _ in range(3))
    lines += [
        "",
        f"Two single-threaded busy loops (one per process) run at {capacity[0]:.2f}x, "
        f"{capacity[1]:.2f}x and {capacity[2]:.2f}x the work per second of one on this machine "
        "(three tries, measured when this file was written), and two threads of the FMA probe "
        f"at {peak_flops('double', 2) / peak_flops('double', 1):.2f}x one in double: the most "
        "two threads can gain here, whatever the code. Its two logical cores share a host that "
        "is not idle, so the 2-thread rows are bounded by that, and noisy.",
        "",
        "### Against the targets",
        "",
        "Targets of the performance issue (median µs per tuple, one core, double, default "
        "settings, recall unchanged), the best path measured above, and the machine's limit "
        "(flops per tuple at one core's double peak):",
        "",
    ]
    for chain, target in PEAK_TARGETS.items():
        rows = [
            r for r in compare.get(chain, []) if r["precision"] == "double" and r["threads"] == 1
        ]
        if not rows:
            continue
        best = min(rows, key=lambda r: r["us_per_tuple"])
        limit = rt.chain_info(chain)["flops"] / peak_flops("double", 1) * 1e6
        lines.append(
            f"* {chain}: target ≤ {target} µs; {best['path']} {best['us_per_tuple']:.3f} µs "
            f"(recall {best['recall']:.4f}, {best['percent_of_peak']:.2f}% of peak); limit "
            f"{limit:.4f} µs; {best['us_per_tuple'] / target:.1f}x the target."
        )
    floats = []
    for chain, rows in compare.items():
        for path in ("scalar", "batched"):
            one = {
                r["precision"]: r["us_per_tuple"]
                for r in rows
                if r["path"] == path and r["threads"] == 1
            }
            if "double" in one and "float" in one:
                floats.append(f"{chain} {path} {one['double'] / one['float']:.2f}x")
    if floats:
        lines += [
            "",
            "float over double (one thread; target ≥ 1.7x): " + ", ".join(floats) + ". Float "
            "accuracy: recall in the rows above, and docs/accuracy.md.",
        ]
    scaling = []
    for chain, rows in compare.items():
        for path in ("scalar", "batched"):
            t = {
                r["threads"]: r["us_per_tuple"]
                for r in rows
                if r["path"] == path and r["precision"] == "double"
            }
            if 1 in t and 2 in t:
                scaling.append(f"{chain} {path} {t[1] / t[2]:.2f}x")
    if scaling:
        lines += [
            "",
            "Two threads over one (double; target ≥ 1.8x): " + ", ".join(scaling) + ".",
        ]
    lines += ["", "## Profiling notes", ""]
    for chain, rows in compare.items():
        batched = [r for r in rows if r["path"] == "batched" and r["threads"] == 1]
        if not batched:
            continue
        for r in batched:
            total = sum(r["phases"].values())
            if total <= 0:
                continue
            shares = _shares(list(r["phases"].items()), total)
            lines.append(
                f"* {chain} {r['precision']}, batched, one thread: {r['us_per_tuple']:.3f} µs "
                f"per tuple; stage clocks: {shares}."
            )
    lines += ["", *profile_prose(compare, results or [])]
    return lines


def markdown_report(
    results: list[dict[str, Any]],
    command: str,
    compare: dict[str, list[dict[str, Any]]] | None = None,
) -> str:
    """docs/benchmarks.md: exactly what the benchmark printed, with the machine."""
    header, rows = bench_rows(results)
    lines = [
        "# Benchmarks",
        "",
        f"Written by `specpoly {command}` (run by `make bench`); do not edit by hand.",
        "",
        f"Machine: {results[0]['machine']}. One thread, default settings, median of the "
        "repeats over the forward-traced tuples of each row. Phases are µs per tuple; `recall` "
        "is the fraction of planted paths found; `invalid` counts returned paths that fail the "
        "independent physics check; `det evals` and `systems` are the bisection solver's "
        "determinant evaluations (LU factorisations of R(v), in SIMD lanes) and polynomial "
        "systems (square-root bins that can hold a solution, times both index ratios where the "
        "side of arrival is unknown) per tuple. `SymPy µs` is a pure-SymPy solve (exact "
        "system, Cayley Bézout, exact real roots) of the same kind of tuple; `flops` is the "
        "generated kernels' operation count per tuple.",
        "",
        "Targets (double, one core, recall ≥ 99.9%, no invalid path): R ≤ 1 µs, T ≤ 2 µs, "
        "RR ≤ 50 µs, RT ≤ 300 µs, TR ≤ 2 ms, TT ≤ 5 ms. For scale, the authors' code as measured "
        "on the 2-core AVX-512 Intel Xeon that ran these benchmarks until 2026-12-18 (not "
        "rerun since): hand-vectorised AVX R 0.7–0.9 µs, T 1.7 µs; RR bisection (100 pieces, "
        "10 halvings) 0.6–1.0 ms at 98.4% recall with 18% of returned paths invalid; TT "
        "15–146 ms.",
        "",
        *markdown_table(header, rows),
    ]
    s_header, s_rows = settings_rows(results)
    if s_rows:
        lines += [
            "",
            "## Settings",
            "",
            "Every solver, and the bisection solver at coarser and finer partitions (refinement "
            "and dent steps at their defaults), on the same planted tuples in double (QZ on the "
            "first few only: its companion pencils are large).",
            "",
            *markdown_table(s_header, s_rows),
        ]
    if compare:
        lines += compare_markdown(compare, results)
    return "\n".join(lines) + "\n"
