"""Solving validated queries through the C++ runtime and shaping the JSON answer."""

from __future__ import annotations

import time
from typing import Any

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


def solve(query: Query) -> dict[str, Any]:
    """Every admissible path of one query.

    Returns:
        The answer object of the `specpoly solve` contract.
    """
    rt = runtime.load()
    begin = time.perf_counter()
    (result,) = rt.solve_batch(
        query.chain,
        query.start[None],
        query.end[None],
        query.triangles[None],
        query.eta[None],
        precision=query.precision,
        newton_steps=query.newton_steps,
        solver=query.solver,
        pieces=query.pieces,
        iterations=query.iterations,
        dent_steps=query.dent_steps,
        truncation=query.truncation,
        sqrt_table=runtime_table(query.sqrt_bins),
    )
    seconds = time.perf_counter() - begin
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
