"""The stability suite's thresholds: extreme geometry, default settings, every class.

Ground truth is the planted forward-traced path of each case; every returned path must pass the
independent physics check in both precisions. docs/stability.md has the measured table.
"""

import numpy as np
import pytest

from specpoly import runtime
from specpoly.forward import as_batch
from specpoly.scoring import score_answers
from specpoly.stability import CLASSES, overall_recall, plant_class, run_suite


@pytest.fixture(scope="module")
def rows():
    return run_suite(100, seed=5)


def test_every_class_has_its_cases(rows):
    assert {(r["class"], r["chain"]) for r in rows} == {
        (name, chain) for name, (chains, _) in CLASSES.items() for chain in chains
    }
    assert all(r["cases"] == 100 for r in rows)


def test_double_recall_per_class_and_overall(rows):
    for r in rows:
        if r["scalar"] != "double" or r["recall"] is None:
            continue
        assert r["recall"] >= 0.99, f"{r['class']} {r['chain']}: recall {r['recall']:.3f}"
    assert overall_recall(rows, "double") >= 0.999


def test_no_returned_path_fails_the_physics_check(rows):
    for r in rows:
        assert r["invalid_paths"] == 0, f"{r['class']} {r['chain']} {r['scalar']}"
        assert r["precision"] == 1.0


def test_classes_are_what_they_say():
    """The planted geometry of a few classes, measured independently of the planter's intent."""
    for case in plant_class("grazing 84-89.5°", "R", 20, 1):
        x, (p, n) = case.positions[0], case.triangles[0]
        u, v = case.uv[0]
        shading = (1 - u - v) * n[0] + u * n[1] + v * n[2]
        d = (case.start - x) / np.linalg.norm(case.start - x)
        angle = np.degrees(np.arccos(abs(d @ shading) / np.linalg.norm(shading)))
        assert 84 - 1e-9 <= angle <= 89.5 + 1e-9
    for case in plant_class("tiny (1e-4) far out (1e3)", "T", 20, 1):
        p = case.triangles[0][0]
        assert np.linalg.norm(p[1] - p[0]) < 1e-3 and np.linalg.norm(p.mean(axis=0)) > 900
    for case in plant_class("flat normals", "R", 20, 1):
        n = case.triangles[0][1]
        assert np.linalg.norm(np.cross(n[0], n[1])) < 1e-12 * np.linalg.norm(n[0]) * np.linalg.norm(
            n[1]
        )


@pytest.mark.parametrize("chain", ["R", "T"])
@pytest.mark.parametrize("lanes", ["auto", "none"])
def test_paths_on_edges_and_at_corners_are_all_found_in_double(chain, lanes):
    """Every planted edge and corner path, batched and scalar. A v-root is only as accurate as the
    determinant's conditioning, so the u-root of a corner path can sit just outside the triangle:
    without the seed window's margin, a T path at the corner (0, 1) of this set was lost."""
    cases = plant_class("roots on edges and vertices", chain, 100, 5)
    answers = runtime.load().solve_batch(
        chain, *as_batch(cases), precision="double", threads=1, lanes=lanes
    )
    lost = [
        (i, cases[i].uv[0].tolist())
        for i, (case, answer) in enumerate(zip(cases, answers))
        if score_answers([case], [answer], "double", relative=True)["recall"] < 1
    ]
    assert lost == []
