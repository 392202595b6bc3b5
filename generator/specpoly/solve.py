"""Solving validated queries through the C++ runtime and shaping the JSON answer."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from . import runtime
from .query import Query
from .sqrt_approximant import runtime_table


def resolve_solver(query: Query) -> str:
    """The solver `auto` stands for.

    The expanded determinant for single-vertex chains, whose Bézout matrices are small enough to
    unroll; bisection for longer ones.
    """
    if query.solver != "auto":
        return query.solver
    return "expand" if len(query.chain) == 1 else "bisection"


def _batch_key(query: Query) -> tuple:
    """Queries that one batch call can solve together: the same chain and settings."""
    return (
        query.chain,
        query.precision,
        query.newton_steps,
        query.solver,
        query.pieces,
        query.iterations,
        query.dent_steps,
        query.truncation,
        query.sqrt_bins,
    )


def _answer(query: Query, result: dict[str, Any], seconds: float) -> dict[str, Any]:
    stats = dict(result["stats"])
    stats.update(
        solver=resolve_solver(query),
        precision=query.precision,
        paths=len(result["paths"]),
        seconds=seconds,
    )
    paths = [
        {
            "vertices": [
                {"position": list(v["position"]), "uv": list(v["uv"])} for v in p["vertices"]
            ],
            "residual": p["residual"],
        }
        for p in result["paths"]
    ]
    return {"chain": query.chain, "paths": paths, "stats": stats}


def solve_many(queries: list[Query]) -> list[dict[str, Any]]:
    """Every admissible path of each query, in query order.

    Queries of one chain and the same settings go to the runtime's batch API together (SIMD
    lanes, all cores); a query's `seconds` is its group's wall time divided by its size.
    """
    rt = runtime.load()
    groups: dict[tuple, list[int]] = {}
    for i, q in enumerate(queries):
        groups.setdefault(_batch_key(q), []).append(i)
    answers: list[dict[str, Any] | None] = [None] * len(queries)
    for indices in groups.values():
        first = queries[indices[0]]
        begin = time.perf_counter()
        results = rt.solve_batch(
            first.chain,
            np.stack([queries[i].start for i in indices]),
            np.stack([queries[i].end for i in indices]),
            np.stack([queries[i].triangles for i in indices]),
            np.stack([queries[i].eta for i in indices]),
            precision=first.precision,
            newton_steps=first.newton_steps,
            solver=first.solver,
            pieces=first.pieces,
            iterations=first.iterations,
            dent_steps=first.dent_steps,
            truncation=first.truncation,
            sqrt_table=runtime_table(first.sqrt_bins),
        )
        seconds = (time.perf_counter() - begin) / len(indices)
        for i, result in zip(indices, results):
            answers[i] = _answer(queries[i], result, seconds)
    return [a for a in answers if a is not None]


def solve(query: Query) -> dict[str, Any]:
    """Every admissible path of one query.

    Returns:
        The answer object of the `specpoly solve` contract.
    """
    return solve_many([query])[0]
