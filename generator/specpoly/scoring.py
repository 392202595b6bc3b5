"""Scores of a solver's answers against planted paths: recall, precision and position errors.

One scorer for the benchmark, the speed/accuracy sweep and the stability suite, so that "found"
and "valid" mean the same everywhere: a found path has every vertex within MATCH of the planted
one, and a valid path passes the independent physics check (physics.py) at PHYSICS.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .forward import PlantedCase
from .physics import check_case

# Matching distance and (law, plane, inside) physics tolerances per precision, as the tests use.
MATCH = {"double": 1e-6, "float": 1e-3}
PHYSICS = {"double": (1e-5, 1e-7, 1e-6), "float": (5e-3, 1e-4, 1e-3)}


def _size(case: PlantedCase, vertex: int) -> float:
    p = case.triangles[vertex][0]
    return max(np.linalg.norm(p[1] - p[0]), np.linalg.norm(p[2] - p[0]))


def score_answers(
    cases: list[PlantedCase], answers: list[dict], precision: str, relative: bool = False
) -> dict[str, Any]:
    """Recall, precision and position errors of answers to planted cases.

    Args:
        cases: The planted cases.
        answers: The runtime's answers, one per case.
        precision: "double" or "float" (picks the tolerances).
        relative: Measure vertex distances relative to their triangle's size (for geometry far
            from unit scale) instead of absolutely.

    Returns:
        recall (planted paths found), precision (returned paths passing the physics check, 1.0
        when nothing was returned), returned, invalid_paths, and the max and median over found
        planted paths of the largest vertex distance to the planted one (None if none found).
    """
    law, plane, inside = PHYSICS[precision]
    found = returned = invalid = 0
    errors: list[float] = []
    for case, answer in zip(cases, answers):
        best = np.inf
        for path in answer["paths"]:
            positions = [np.array(v["position"]) for v in path["vertices"]]
            ok, _ = check_case(case, positions, law, plane, inside)
            returned += 1
            invalid += not ok
            error = max(
                np.linalg.norm(p - q) / (_size(case, i) if relative else 1.0)
                for i, (p, q) in enumerate(zip(positions, case.positions))
            )
            best = min(best, error)
        if best < MATCH[precision]:
            found += 1
            errors.append(float(best))
    return {
        "recall": found / len(cases),
        "precision": 1.0 - invalid / returned if returned else 1.0,
        "returned": returned,
        "invalid_paths": invalid,
        "max_error": max(errors) if errors else None,
        "median_error": float(np.median(errors)) if errors else None,
    }
