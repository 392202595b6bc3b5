"""`specpoly bench`: median µs per tuple by phase on one thread, against a pure-SymPy solve."""

from __future__ import annotations

import os
import platform
import time
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

from . import runtime
from .chain import Chain
from .exact import exact_roots, exact_system
from .forward import as_batch, plant_chain, plant_many
from .verify import sample_inputs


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


def bench_chain(
    chain: Chain,
    precision: str = "double",
    tuples: int = 4000,
    repeats: int = 7,
    sympy_tuples: int = 3,
    seed: int = 3,
    multi_tuples: int = 60,
) -> dict[str, Any]:
    """Benchmarks one chain on planted tuples.

    Multi-vertex chains cost milliseconds per tuple, so they run on `multi_tuples` tuples and at
    most three repeats.

    Returns:
        chain, precision, us_per_tuple, phases (µs per tuple each), recall on the planted set,
        the SymPy baseline and the machine.
    """
    rt = runtime.load()
    if len(chain) > 1:
        tuples, repeats = min(tuples, multi_tuples), min(repeats, 3)
    if len(chain) == 1:
        cases = plant_many(seed, str(chain), tuples)
    else:
        rng = np.random.default_rng(seed)
        cases = [plant_chain(rng, str(chain)) for _ in range(tuples)]
    batch = as_batch(cases)
    result = rt.bench(str(chain), *batch, precision=precision, repeats=repeats)
    answers = rt.solve_batch(str(chain), *batch, precision=precision)
    tolerance = 1e-6 if precision == "double" else 1e-3
    found = sum(
        any(
            all(
                np.linalg.norm(np.array(v["position"]) - q) < tolerance
                for v, q in zip(p["vertices"], c.positions)
            )
            for p in a["paths"]
        )
        for c, a in zip(cases, answers)
    )
    # The SymPy baseline (exact Cayley determinant) is only practical for single vertices.
    sympy_us = (
        sympy_seconds_per_tuple(chain, sympy_tuples) * 1e6
        if sympy_tuples and len(chain) == 1
        else None
    )
    return {
        "chain": str(chain),
        "precision": precision,
        "us_per_tuple": result["us_per_tuple"],
        "phases": result["phases"],
        "tuples": result["tuples"],
        "repeats": result["repeats"],
        "recall": found / len(cases),
        "paths_per_tuple": result["paths"] / len(cases),
        "flops_per_tuple": rt.chain_info(str(chain))["flops"],
        "sympy_us_per_tuple": sympy_us,
        "speedup_over_sympy": sympy_us / result["us_per_tuple"] if sympy_us else None,
        "machine": machine(),
    }


def bench_rows(results: list[dict[str, Any]]) -> tuple[list[str], list[list[str]]]:
    """The benchmark table as header and string rows, shared by the terminal and markdown."""
    phases: list[str] = []
    for r in results:
        phases += [p for p in r["phases"] if p not in phases]
    header = ["chain", "precision", "total µs", *phases, "recall", "flops", "SymPy µs", "speed-up"]
    rows = []
    for r in results:
        sympy_us = r["sympy_us_per_tuple"]
        rows.append(
            [
                r["chain"],
                r["precision"],
                f"{r['us_per_tuple']:.3f}",
                *(f"{r['phases'][p]:.3f}" if p in r["phases"] else "-" for p in phases),
                f"{r['recall']:.4f}",
                str(r["flops_per_tuple"]),
                f"{sympy_us:.0f}" if sympy_us else "-",
                f"{r['speedup_over_sympy']:.0f}x" if sympy_us else "-",
            ]
        )
    return header, rows


def markdown_report(results: list[dict[str, Any]], command: str) -> str:
    """docs/benchmarks.md: exactly what the benchmark printed, with the machine."""
    header, rows = bench_rows(results)
    lines = [
        "# Benchmarks",
        "",
        f"Written by `specpoly {command}` (run by `make bench`); do not edit by hand.",
        "",
        f"Machine: {results[0]['machine']}. One thread, median of "
        f"{results[0]['repeats']} repeats over {results[0]['tuples']} forward-traced tuples "
        "per chain. Phases are µs per tuple; `recall` is the fraction of planted paths found; "
        "`SymPy µs` is a pure-SymPy solve (exact system, Cayley Bézout, exact real roots) of "
        "the same kind of tuple. `flops` is the generated kernels' operation count per tuple.",
        "",
        "Targets (double, one core): R ≤ 1 µs and T ≤ 2 µs per tuple with 100% recall. For "
        "scale, the authors' code on this machine: hand-vectorised AVX R 0.7–0.9 µs, T 1.7 µs; "
        "scalar R 10 µs, T 122 µs (and it loses paths whose end points share an x coordinate). "
        "Float is not faster yet: the kernels run one tuple at a time, so single precision "
        "buys no extra lanes; batched SIMD evaluation is where it will pay.",
        "",
        "Multi-vertex chains run the bisection solver (128 pieces, 16 halvings, six square-root "
        "bins when the first vertex refracts) on fewer tuples, timed as one phase. Their "
        "targets (RR ≤ 50 µs, RT ≤ 300 µs, TR ≤ 2 ms, TT ≤ 5 ms with recall ≥ 99.9%) are not "
        "met yet; the authors' RR bisection costs 0.6–1.0 ms at 98.4% recall on this machine.",
        "",
        "| " + " | ".join(header) + " |",
        "|" + "|".join("---:" for _ in header) + "|",
    ]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines) + "\n"
