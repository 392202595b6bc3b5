"""Forward-traced ground truth: planted paths must be found, and every answer must be physical.

Recall thresholds are per precision. Double must find every planted path. Float loses a few
percent of paths because the determinant's coefficients cancel badly in single precision (see
docs/accuracy.md); the thresholds sit just under the measured figures, so a regression fails.
"""

import numpy as np
import pytest

from conftest import physical
from specpoly.forward import PlantedCase, as_batch, plant, plant_many

TOLERANCES = {
    # match distance of the planted vertex, law, plane and barycentric slack of the physics check
    "double": {"match": 1e-6, "law": 1e-5, "plane": 1e-7, "inside": 1e-6},
    "float": {"match": 1e-3, "law": 3e-3, "plane": 1e-4, "inside": 1e-4},
}
MIN_RECALL = {
    ("R", "double"): 1.0,
    ("T", "double"): 1.0,
    ("R", "float"): 0.985,
    ("T", "float"): 0.955,
}


def _score(rt, cases: list[PlantedCase], chain: str, precision: str):
    tol = TOLERANCES[precision]
    answers = rt.solve_batch(chain, *as_batch(cases), precision=precision)
    found, invalid, total = 0, [], 0
    for case, answer in zip(cases, answers):
        positions = [np.array(p["vertices"][0]["position"]) for p in answer["paths"]]
        total += len(positions)
        found += any(np.linalg.norm(p - case.positions[0]) <= tol["match"] for p in positions)
        for p in positions:
            ok, why = physical(case, [p], tol["law"], tol["plane"], tol["inside"])
            if not ok:
                invalid.append(why)
        uvs = np.array([p["vertices"][0]["uv"] for p in answer["paths"]]).reshape(-1, 2)
        for i in range(len(uvs)):
            for j in range(i):
                assert np.abs(uvs[i] - uvs[j]).max() > tol["match"], "the same path twice"
    return found / len(cases), invalid, total


@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize("chain", ["R", "T"])
def test_planted_paths_are_found(rt, chain, precision):
    cases = plant_many(2024, chain, 3000)
    recall, invalid, total = _score(rt, cases, chain, precision)
    assert not invalid, f"{len(invalid)} unphysical paths, e.g. {invalid[:3]}"
    assert recall >= MIN_RECALL[(chain, precision)], f"recall {recall:.4f}"
    assert total >= len(cases)


def _flatten_normals(case: PlantedCase) -> PlantedCase:
    """Same geometry with every vertex normal equal to the normal at the planted point."""
    p, n = case.triangles[0]
    u, v = case.uv[0]
    shading = (1 - u - v) * n[0] + u * n[1] + v * n[2]
    tri = np.stack([p, np.stack([shading] * 3)])[None]
    return PlantedCase(case.chain, case.start, case.end, tri, case.eta, case.positions, case.uv)


@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize("chain", ["R", "T"])
def test_flat_normals_drop_the_degree_and_still_solve(rt, chain, precision):
    cases = [_flatten_normals(c) for c in plant_many(77, chain, 300)]
    answers = rt.solve_batch(chain, *as_batch(cases), precision=precision)
    assert all(a["stats"]["reduced_degree"] for a in answers)
    recall, invalid, _ = _score(rt, cases, chain, precision)
    assert not invalid
    assert recall >= MIN_RECALL[(chain, precision)]


def test_sphere_normals_where_normal_variation_is_parallel_to_edges(rt):
    """Normals of a tessellated sphere, N = (P - C) / r: a common case whose u-degree drops."""
    rng = np.random.default_rng(5)
    cases = []
    while len(cases) < 300:
        case = plant(rng, "R")
        p = case.triangles[0][0]
        centre = p.mean(axis=0) - 2.0 * np.cross(p[1] - p[0], p[2] - p[0])
        normals = (p - centre) / np.linalg.norm(p[0] - centre)
        tri = np.stack([p, normals])
        u, v = case.uv[0]
        x = case.positions[0]
        n = (1 - u - v) * normals[0] + u * normals[1] + v * normals[2]
        n /= np.linalg.norm(n)
        d_in = (x - case.start) / np.linalg.norm(x - case.start)
        d_out = d_in - 2 * np.dot(d_in, n) * n
        end = x + 1.5 * d_out
        if (
            np.dot(np.cross(p[1] - p[0], p[2] - p[0]), end - x)
            * np.dot(np.cross(p[1] - p[0], p[2] - p[0]), case.start - x)
            <= 0
        ):
            continue
        cases.append(
            PlantedCase("R", case.start, end, tri[None], case.eta, case.positions, case.uv)
        )
    recall, invalid, _ = _score(rt, cases, "R", "double")
    assert not invalid
    assert recall == 1.0


def test_end_points_sharing_a_coordinate_and_parallel_to_an_edge(rt):
    """The two geometries on which a fixed-axis constraint (x, or the edge P1-P0) degenerates."""
    rng = np.random.default_rng(8)
    shared_x, along_edge = [], []
    while len(shared_x) < 200 or len(along_edge) < 200:
        case = plant(rng, "R")
        x = case.positions[0]
        d_out = (case.end - x) / np.linalg.norm(case.end - x)
        if abs(d_out[0]) > 0.05 and len(shared_x) < 200:
            t = (case.start[0] - x[0]) / d_out[0]
            if t > 0.2:
                end = x + t * d_out
                end[0] = case.start[0]
                shared_x.append(
                    PlantedCase(
                        "R", case.start, end, case.triangles, case.eta, case.positions, case.uv
                    )
                )
        # Rotate the triangle about the planted point so that start-end is parallel to P1-P0.
        p, n = case.triangles[0]
        s = case.end - case.start
        e = p[1] - p[0]
        axis = np.cross(e, s)
        if np.linalg.norm(axis) < 1e-9 or len(along_edge) >= 200:
            continue
        angle = np.arctan2(np.linalg.norm(axis), np.dot(e, s))
        k = axis / np.linalg.norm(axis)
        kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        rot = np.eye(3) + np.sin(angle) * kx + (1 - np.cos(angle)) * kx @ kx
        # The planted point and its normal must stay put: rotate corners about it, and rotate
        # the normals too, then re-plant the end point from the rotated shading normal.
        q = (p - x) @ rot.T + x
        m = n @ rot.T
        u, v = case.uv[0]
        shading = (1 - u - v) * m[0] + u * m[1] + v * m[2]
        shading /= np.linalg.norm(shading)
        d_in = (x - case.start) / np.linalg.norm(x - case.start)
        out = d_in - 2 * np.dot(d_in, shading) * shading
        end = x + np.linalg.norm(s) * out
        g = np.cross(q[1] - q[0], q[2] - q[0])
        if np.dot(g, case.start - x) * np.dot(g, end - x) <= 0:
            continue
        along_edge.append(
            PlantedCase(
                "R", case.start, end, np.stack([q, m])[None], case.eta, case.positions, case.uv
            )
        )
    for cases in (shared_x, along_edge):
        recall, invalid, _ = _score(rt, cases, "R", "double")
        assert not invalid
        assert recall == 1.0
