"""The stability suite: planted paths in extreme geometry, class by class.

Each class plants forward-traced paths whose geometry sits at one extreme (grazing light, tiny or
huge or sliver triangles, flat or wildly varying normals, roots on edges, near-double roots, eta
near 1, the critical angle, nearly parallel triangles) and scores the default solver on them:
recall of the planted paths, precision (returned paths passing the independent physics check)
and the largest position error relative to the triangle's size. ``specpoly bench --stability``
prints the table; ``tests/test_stability.py`` asserts the thresholds.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import runtime
from .bench import markdown_table
from .forward import PlantedCase, as_batch, plant_chain, random_triangle
from .physics import reflect, refract
from .scoring import score_answers


def _unit(x: np.ndarray) -> np.ndarray:
    return x / np.linalg.norm(x)


def _tangent_frame(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.6 else np.array([0.0, 1.0, 0.0])
    t1 = _unit(np.cross(n, helper))
    return t1, np.cross(n, t1)


@dataclass
class Geometry:
    """What a class fixes of one planted single-vertex path; None leaves it random."""

    triangle: np.ndarray  # (2, 3, 3): positions and vertex normals
    u: float
    v: float
    theta: float  # incidence angle from the shading normal, radians
    distance_in: float
    distance_out: float
    eta: float = 1.5  # index behind / in front (T only)
    back: bool = False  # T: light arrives from behind the geometric normal


def plant_single(letter: str, g: Geometry, rng: np.random.Generator) -> PlantedCase | None:
    """Traces the path a geometry describes.

    Returns None when it is not physical: total internal reflection, or a shading normal that
    puts the start on the wrong side of the surface.
    """
    p, nrm = g.triangle
    u, v = g.u, g.v
    x = (1 - u - v) * p[0] + u * p[1] + v * p[2]
    n = _unit((1 - u - v) * nrm[0] + u * nrm[1] + v * nrm[2])
    geo = _unit(np.cross(p[1] - p[0], p[2] - p[0]))
    facing = -n if (letter == "T" and g.back) else n
    t1, t2 = _tangent_frame(facing)
    phi = rng.uniform(0, 2 * np.pi)
    towards_start = np.cos(g.theta) * facing + np.sin(g.theta) * (
        np.cos(phi) * t1 + np.sin(phi) * t2
    )
    start = x + towards_start * g.distance_in
    d_in = -towards_start
    if letter == "R":
        d_out = reflect(d_in, facing)
        eta = 1.0
    else:
        eta = g.eta
        ratio = 1.0 / eta if np.dot(geo, start - x) > 0 else eta
        d_out = refract(d_in, facing, ratio)
        if d_out is None:
            return None
    end = x + d_out * g.distance_out
    if (np.dot(geo, start - x) * np.dot(geo, end - x) > 0) != (letter == "R"):
        return None
    return PlantedCase(
        chain=letter,
        start=start,
        end=end,
        triangles=g.triangle[None].copy(),
        eta=np.array([eta]),
        positions=x[None],
        uv=np.array([[u, v]]),
    )


def _uv(rng: np.random.Generator) -> tuple[float, float]:
    u, v = rng.uniform(0, 1, size=2)
    return (1 - u, 1 - v) if u + v > 1 else (u, v)


def _base(rng: np.random.Generator, letter: str, **overrides: Any) -> Geometry:
    u, v = _uv(rng)
    fields = {
        "triangle": random_triangle(rng, 0.3),
        "u": u,
        "v": v,
        "theta": rng.uniform(0.1, 1.2),
        "distance_in": rng.uniform(0.5, 4.0),
        "distance_out": rng.uniform(0.5, 4.0),
        "eta": float(rng.uniform(1.1, 2.0)),
        "back": bool(rng.random() < 0.5) if letter == "T" else False,
    }
    fields.update(overrides)
    return Geometry(**fields)


def _grazing(rng: np.random.Generator, letter: str) -> Geometry:
    return _base(
        rng, letter, triangle=random_triangle(rng, 0.05), theta=np.radians(rng.uniform(84, 89.5))
    )


def _normal_near(rng: np.random.Generator, letter: str) -> Geometry:
    # Start and end nearly coincide for a mirror (the light comes straight back).
    d = rng.uniform(0.5, 4.0)
    return _base(rng, letter, theta=np.radians(rng.uniform(0, 0.5)), distance_in=d, distance_out=d)


def _normal_far(rng: np.random.Generator, letter: str) -> Geometry:
    return _base(
        rng,
        letter,
        theta=np.radians(rng.uniform(0, 2)),
        distance_in=rng.uniform(100, 1000),
        distance_out=rng.uniform(100, 1000),
    )


def _scaled(tri: np.ndarray, scale: float, offset: np.ndarray) -> np.ndarray:
    out = tri.copy()
    centre = tri[0].mean(axis=0)
    out[0] = (tri[0] - centre) * scale + offset
    return out


def _tiny_far(rng: np.random.Generator, letter: str) -> Geometry:
    offset = _unit(rng.normal(size=3)) * 1e3
    tri = _scaled(random_triangle(rng, 0.3), 1e-4, offset)
    return _base(rng, letter, triangle=tri)


def _huge(rng: np.random.Generator, letter: str) -> Geometry:
    tri = _scaled(random_triangle(rng, 0.3), 1e3, rng.uniform(-1e3, 1e3, size=3))
    return _base(
        rng,
        letter,
        triangle=tri,
        distance_in=rng.uniform(0.5, 4.0) * 1e3,
        distance_out=rng.uniform(0.5, 4.0) * 1e3,
    )


def _sliver(rng: np.random.Generator, letter: str) -> Geometry:
    a, b = rng.uniform(-1, 1, size=(2, 3))
    geo = _unit(np.cross(b - a, rng.normal(size=3)))
    height = 1e-3 * np.linalg.norm(b - a)
    c = a + rng.uniform(0.2, 0.8) * (b - a) + height * _unit(np.cross(geo, b - a))
    p = np.stack([a, b, c])
    n = np.stack([_unit(geo + 0.3 * rng.normal(size=3)) for _ in range(3)])
    return _base(rng, letter, triangle=np.stack([p, n]))


def _flat(rng: np.random.Generator, letter: str) -> Geometry:
    tri = random_triangle(rng, 0.0)
    geo = _unit(np.cross(tri[0][1] - tri[0][0], tri[0][2] - tri[0][0]))
    tri[1] = np.stack([geo * s for s in rng.uniform(0.5, 2.0, size=3)])
    return _base(rng, letter, triangle=tri)


def _varying(rng: np.random.Generator, letter: str) -> Geometry:
    return _base(rng, letter, triangle=random_triangle(rng, 1.0))


def _edges(rng: np.random.Generator, letter: str) -> Geometry:
    corners = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)]
    t = float(rng.uniform(0, 1))
    edges = [(t, 0.0), (0.0, t), (t, 1.0 - t)]
    u, v = (corners + edges)[rng.integers(6)]
    return _base(rng, letter, u=u, v=v)


def _eta_one(rng: np.random.Generator, letter: str) -> Geometry:
    eta = 1.0 + float(rng.uniform(1e-4, 1e-2))
    return _base(rng, letter, eta=eta if rng.random() < 0.5 else 1.0 / eta)


def _critical_geometry(rng: np.random.Generator, offset: float) -> Geometry:
    # Light leaves the denser medium (index behind / in front < 1 with light from the front, so
    # the ratio in / out is above 1) at `offset` radians from the critical angle.
    ratio = float(rng.uniform(1.2, 1.8))
    g = _base(rng, "T", triangle=random_triangle(rng, 0.05), eta=1.0 / ratio)
    g.back = False
    g.theta = float(np.arcsin(1.0 / ratio)) + offset
    return g


def _critical_below(rng: np.random.Generator, letter: str) -> Geometry:
    return _critical_geometry(rng, -float(rng.uniform(1e-6, 1e-2)))


def _critical_above(letter: str, rng: np.random.Generator) -> PlantedCase | None:
    """A case just past the critical angle, where the light is totally reflected.

    The end point lies where a path just below the angle would go; it may have no path at all,
    so only precision counts.
    """
    below = _critical_geometry(rng, -1e-3)
    case = plant_single("T", below, rng)
    if case is None:
        return None
    above = _critical_geometry(rng, float(rng.uniform(1e-6, 1e-2)))
    above.triangle, above.u, above.v, above.eta = below.triangle, below.u, below.v, below.eta
    p, nrm = above.triangle
    x = case.positions[0]
    n = _unit((1 - above.u - above.v) * nrm[0] + above.u * nrm[1] + above.v * nrm[2])
    t1, t2 = _tangent_frame(n)
    phi = rng.uniform(0, 2 * np.pi)
    towards = np.cos(above.theta) * n + np.sin(above.theta) * (np.cos(phi) * t1 + np.sin(phi) * t2)
    case.start = x + towards * above.distance_in
    case.positions = np.full_like(case.positions, np.nan)  # nothing planted
    return case


def _near_double(rng: np.random.Generator, letter: str) -> Geometry:
    # The end point sits near a caustic of the light leaving the triangle: there two paths merge
    # into a double root. Moving the end along the planted path's outgoing ray towards the focal
    # distance of the outgoing ray field makes its neighbour path arbitrarily close.
    return _base(rng, letter, triangle=random_triangle(rng, 0.8))


def _focal_distance(case: PlantedCase) -> float | None:
    """The nearest focal distance along the planted outgoing ray, by finite differences."""
    p, nrm = case.triangles[0]
    u0, v0 = case.uv[0]
    start = case.start

    def outgoing(u: float, v: float) -> tuple[np.ndarray, np.ndarray]:
        x = (1 - u - v) * p[0] + u * p[1] + v * p[2]
        n = _unit((1 - u - v) * nrm[0] + u * nrm[1] + v * nrm[2])
        d_in = _unit(x - start)
        n = n if np.dot(n, d_in) < 0 else -n
        if case.chain == "R":
            return x, reflect(d_in, n)
        geo = np.cross(p[1] - p[0], p[2] - p[0])
        ratio = 1.0 / case.eta[0] if np.dot(geo, start - x) > 0 else case.eta[0]
        d = refract(d_in, n, ratio)
        return x, d if d is not None else np.full(3, np.nan)

    h = 1e-6
    x0, d0 = outgoing(u0, v0)
    columns_x, columns_d = [], []
    for du, dv in ((h, 0.0), (0.0, h)):
        xp, dp = outgoing(u0 + du, v0 + dv)
        xm, dm = outgoing(u0 - du, v0 - dv)
        columns_x.append((xp - xm) / (2 * h))
        columns_d.append((dp - dm) / (2 * h))
    t1, t2 = _tangent_frame(d0)
    basis = np.stack([t1, t2])
    a = basis @ np.stack(columns_x, axis=1)  # 2x2: transverse motion per (du, dv)
    b = basis @ np.stack(columns_d, axis=1)
    # Focus where a + t b is singular: t are the eigenvalues of -b^-1 a.
    try:
        ts = np.linalg.eigvals(-np.linalg.solve(b, a))
    except np.linalg.LinAlgError:
        return None
    ts = [float(t.real) for t in ts if abs(t.imag) < 1e-9 and t.real > 0.05]
    return min(ts) if ts else None


def _near_double_case(letter: str, rng: np.random.Generator) -> PlantedCase | None:
    case = plant_single(letter, _near_double(rng, letter), rng)
    if case is None:
        return None
    t = _focal_distance(case)
    if t is None or t > 50:
        return None
    x = case.positions[0]
    d = _unit(case.end - x)
    case.end = x + d * t * (1 + float(rng.choice([-1, 1])) * float(rng.uniform(1e-4, 1e-2)))
    return case


def _parallel_chain(chain: str, rng: np.random.Generator) -> PlantedCase | None:
    """RR facing mirrors or a TT slab whose second triangle is within 1e-3 rad of parallel."""
    case = plant_chain(rng, chain)
    p0 = case.triangles[0][0]
    g0 = _unit(np.cross(p0[1] - p0[0], p0[2] - p0[0]))
    p1, n1 = case.triangles[1]
    g1 = _unit(np.cross(p1[1] - p1[0], p1[2] - p1[0]))
    target = g0 if np.dot(g0, g1) > 0 else -g0
    tilt = _unit(target + 1e-3 * _unit(np.cross(target, rng.normal(size=3))))
    # Rotate the second triangle (positions about the planted vertex, and its normals) so that
    # its geometric normal is `tilt`; the planted path is re-traced from there.
    axis = np.cross(g1, tilt)
    s, c = np.linalg.norm(axis), float(np.dot(g1, tilt))
    if s < 1e-12:
        return case
    k = axis / s
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    rot = np.eye(3) + s * kx + (1 - c) * kx @ kx
    x1 = case.positions[1]
    tri = case.triangles.copy()
    tri[1][0] = (p1 - x1) @ rot.T + x1
    tri[1][1] = n1 @ rot.T
    # Re-trace the last vertex's law about the rotated shading normal.
    u, v = case.uv[1]
    n = _unit((1 - u - v) * tri[1][1][0] + u * tri[1][1][1] + v * tri[1][1][2])
    d_in = _unit(x1 - case.positions[0])
    n = n if np.dot(n, d_in) < 0 else -n
    geo = np.cross(tri[1][0][1] - tri[1][0][0], tri[1][0][2] - tri[1][0][0])
    if chain[1] == "R":
        d_out = reflect(d_in, n)
    else:
        ratio = 1.0 / case.eta[1] if np.dot(geo, case.positions[0] - x1) > 0 else case.eta[1]
        d_out = refract(d_in, n, ratio)
        if d_out is None:
            return None
    end = x1 + d_out * float(np.linalg.norm(case.end - x1))
    if (np.dot(geo, case.positions[0] - x1) * np.dot(geo, end - x1) > 0) != (chain[1] == "R"):
        return None
    case.triangles = tri
    case.end = end
    return case


# class name -> (chains, planter(letter or chain, rng) -> case or None)
Planter = Callable[[str, np.random.Generator], PlantedCase | None]


def _single(make: Callable[[np.random.Generator, str], Geometry]) -> Planter:
    return lambda letter, rng: plant_single(letter, make(rng, letter), rng)


CLASSES: dict[str, tuple[tuple[str, ...], Planter]] = {
    "grazing 84-89.5°": (("R", "T"), _single(_grazing)),
    "near-normal, end at start": (("R",), _single(_normal_near)),
    "near-normal, far away": (("R", "T"), _single(_normal_far)),
    "tiny (1e-4) far out (1e3)": (("R", "T"), _single(_tiny_far)),
    "huge (1e3)": (("R", "T"), _single(_huge)),
    "sliver (aspect 1e-3)": (("R", "T"), _single(_sliver)),
    "flat normals": (("R", "T"), _single(_flat)),
    "strongly varying normals": (("R", "T"), _single(_varying)),
    "roots on edges and vertices": (("R", "T"), _single(_edges)),
    "near-double roots": (("R", "T"), _near_double_case),
    "eta near 1": (("T",), _single(_eta_one)),
    "critical angle, just below": (("T",), _single(_critical_below)),
    "critical angle, just above (no path)": (("T",), _critical_above),
    "nearly parallel triangles": (("RR", "TT"), _parallel_chain),
}


def plant_class(name: str, chain: str, count: int, seed: int) -> list[PlantedCase]:
    """`count` planted cases of one class and chain."""
    _, planter = CLASSES[name]
    rng = np.random.default_rng(seed)
    cases: list[PlantedCase] = []
    while len(cases) < count:
        case = planter(chain, rng)
        if case is not None:
            cases.append(case)
    return cases


def score_class(cases: list[PlantedCase], precision: str) -> dict[str, Any]:
    """Recall, precision and the largest relative position error of the default solver."""
    rt = runtime.load()
    answers = rt.solve_batch(cases[0].chain, *as_batch(cases), precision=precision)
    scores = score_answers(cases, answers, precision, relative=True)
    planted = not np.isnan(cases[0].positions).any()
    return {
        "cases": len(cases),
        "recall": scores["recall"] if planted else None,
        "precision": scores["precision"],
        "returned": scores["returned"],
        "invalid_paths": scores["invalid_paths"],
        "max_error": scores["max_error"] or 0.0,
    }


def run_suite(count: int = 100, seed: int = 5, progress: Any = None) -> list[dict[str, Any]]:
    """Every class, chain and precision, scored.

    Rows hold class, chain, scalar (float or double) and the scores; precision there is the
    share of returned paths that pass the physics check.
    """
    rows = []
    for name, (chains, _) in CLASSES.items():
        for chain in chains:
            cases = plant_class(name, chain, count, seed)
            for precision in ("double", "float"):
                if progress:
                    progress(f"{name} {chain} {precision}")
                rows.append(
                    {
                        "class": name,
                        "chain": chain,
                        "scalar": precision,
                        **score_class(cases, precision),
                    }
                )
    return rows


def stability_rows(rows: list[dict[str, Any]]) -> tuple[list[str], list[list[str]]]:
    """The suite as header and string rows."""
    header = ["class", "chain", "precision", "cases", "recall", "returned", "invalid"]
    header += ["max error"]
    out = []
    for r in rows:
        out.append(
            [
                r["class"],
                r["chain"],
                r["scalar"],
                str(r["cases"]),
                f"{r['recall']:.3f}" if r["recall"] is not None else "no path planted",
                str(r["returned"]),
                str(r["invalid_paths"]),
                f"{r['max_error']:.1e}",
            ]
        )
    return header, out


def overall_recall(rows: list[dict[str, Any]], scalar: str) -> float:
    """Planted paths found over every class with one, in one precision."""
    planted = [r for r in rows if r["scalar"] == scalar and r["recall"] is not None]
    return sum(r["recall"] * r["cases"] for r in planted) / sum(r["cases"] for r in planted)


def stability_markdown(rows: list[dict[str, Any]], command: str) -> str:
    """docs/stability.md: the table exactly as the command printed it."""
    header, body = stability_rows(rows)
    lines = [
        "# Stability at the extremes",
        "",
        f"Written by `specpoly {command}` (run by `make stability`); do not edit by hand.",
        "",
        "Default settings. `recall` is the share of planted paths found (a vertex within 1e-6, "
        "float 1e-3, of the planted one, relative to the triangle's size); `invalid` counts "
        "returned paths that fail the independent physics check; `max error` is the largest "
        "relative vertex error of a found planted path. Overall recall: "
        f"double {overall_recall(rows, 'double'):.4f}, float {overall_recall(rows, 'float'):.4f}.",
        "",
        *markdown_table(header, body),
        "",
    ]
    return "\n".join(lines)
