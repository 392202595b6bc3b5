"""Forward-traced ground truth: random geometry with a planted specular path.

A point is picked on a random triangle with random smooth vertex normals, a start point is
placed, the physical reflection or refraction is traced, and the end point is put on the
outgoing ray. The solver must then find the planted path.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .physics import reflect, refract


@dataclass
class PlantedCase:
    """One query with its known path."""

    chain: str
    start: np.ndarray
    end: np.ndarray
    triangles: np.ndarray  # (k, 2, 3, 3): [positions | normals][corner][xyz]
    eta: np.ndarray  # (k,)
    positions: np.ndarray  # (k, 3): the planted vertices
    uv: np.ndarray  # (k, 2)


def _unit(x: np.ndarray) -> np.ndarray:
    return x / np.linalg.norm(x)


def random_triangle(rng: np.random.Generator, normal_spread: float) -> np.ndarray:
    """A random well-shaped triangle with vertex normals tilted around its geometric normal."""
    while True:
        p = rng.uniform(-1.0, 1.0, size=(3, 3))
        g = np.cross(p[1] - p[0], p[2] - p[0])
        edges = [np.linalg.norm(p[(i + 1) % 3] - p[i]) for i in range(3)]
        if np.linalg.norm(g) > 0.2 * max(edges) ** 2:
            break
    g = _unit(g)
    n = np.stack([_unit(g + normal_spread * rng.normal(size=3)) for _ in range(3)])
    # Vertex normals of random length: the solver must not assume they are normalised.
    n *= rng.uniform(0.5, 2.0, size=(3, 1))
    return np.stack([p, n])


def plant(rng: np.random.Generator, letter: str, normal_spread: float = 0.3) -> PlantedCase:
    """One random single-vertex case with a planted path."""
    while True:
        tri = random_triangle(rng, normal_spread)
        p, nrm = tri
        u, v = rng.uniform(0, 1, size=2)
        if u + v > 1:
            u, v = 1 - u, 1 - v
        x = (1 - u - v) * p[0] + u * p[1] + v * p[2]
        n = _unit((1 - u - v) * nrm[0] + u * nrm[1] + v * nrm[2])
        g = _unit(np.cross(p[1] - p[0], p[2] - p[0]))
        side = rng.choice([-1.0, 1.0]) if letter == "T" else 1.0
        # The start lies in a cone around the (oriented) normal so incidence is not grazing.
        direction = _unit(side * g + 0.8 * rng.normal(size=3))
        if np.dot(direction, side * g) < 0.15:
            continue
        start = x + direction * rng.uniform(0.5, 4.0)
        d_in = _unit(x - start)
        n_facing = n if np.dot(n, d_in) < 0 else -n
        eta = 1.0
        if letter == "R":
            d_out = reflect(d_in, n_facing)
        else:
            eta = float(rng.uniform(1.1, 2.0))
            if rng.random() < 0.3:
                eta = 1.0 / eta
            ratio = 1.0 / eta if np.dot(g, start - x) > 0 else eta
            d_out = refract(d_in, n_facing, ratio)
            if d_out is None:
                continue
        end = x + d_out * rng.uniform(0.5, 4.0)
        # The planted path must be physical with respect to the geometric surface too.
        if (np.dot(g, start - x) * np.dot(g, end - x) > 0) != (letter == "R"):
            continue
        return PlantedCase(
            chain=letter,
            start=start,
            end=end,
            triangles=tri[None],
            eta=np.array([eta]),
            positions=x[None],
            uv=np.array([[u, v]]),
        )


def plant_many(seed: int, letter: str, count: int, normal_spread: float = 0.3) -> list[PlantedCase]:
    """`count` planted cases from a seeded generator."""
    rng = np.random.default_rng(seed)
    return [plant(rng, letter, normal_spread) for _ in range(count)]


def as_batch(cases: list[PlantedCase]) -> tuple[np.ndarray, ...]:
    """Stacks cases into the binding's batch arrays (starts, ends, triangles, eta)."""
    return (
        np.stack([c.start for c in cases]),
        np.stack([c.end for c in cases]),
        np.stack([c.triangles for c in cases]),
        np.stack([c.eta for c in cases]),
    )


def _triangle_around(
    rng: np.random.Generator, x: np.ndarray, facing: np.ndarray, spread: float
) -> tuple[np.ndarray, float, float]:
    """A random triangle containing x, roughly facing `facing`, and its barycentrics of x."""
    while True:
        tri = random_triangle(rng, spread)
        p, n = tri
        g = np.cross(p[1] - p[0], p[2] - p[0])
        if np.dot(g, facing) < 0:
            p = p[[0, 2, 1]]
            n = n[[0, 2, 1]]
            g = -g
        # Tilt towards the incoming light so incidence is not grazing.
        if np.dot(_unit(g), _unit(facing)) < 0.3:
            continue
        u, v = rng.uniform(0.05, 0.9, size=2)
        if u + v > 0.95:
            continue
        offset = x - ((1 - u - v) * p[0] + u * p[1] + v * p[2])
        return np.stack([p + offset, n]), u, v


def plant_chain(rng: np.random.Generator, chain: str, normal_spread: float = 0.2) -> PlantedCase:
    """A random case of any chain with a planted path, traced vertex by vertex.

    Each later triangle is built around a point on the outgoing ray, so the traced path is
    admissible by construction; every law uses the interpolated shading normal.
    """
    while True:
        first = plant(rng, "R", normal_spread)
        tris = [first.triangles[0]]
        uvs = [first.uv[0]]
        points = [first.start, first.positions[0]]
        etas = []
        ok = True
        for i, letter in enumerate(chain):
            p, nrm = tris[i]
            u, v = uvs[i]
            x = points[-1]
            n = _unit((1 - u - v) * nrm[0] + u * nrm[1] + v * nrm[2])
            d_in = _unit(x - points[-2])
            n_facing = n if np.dot(n, d_in) < 0 else -n
            g = np.cross(p[1] - p[0], p[2] - p[0])
            eta = 1.0
            if letter == "R":
                d_out = reflect(d_in, n_facing)
            else:
                eta = float(rng.uniform(1.2, 1.8))
                ratio = 1.0 / eta if np.dot(g, points[-2] - x) > 0 else eta
                d_out = refract(d_in, n_facing, ratio)
                if d_out is None:
                    ok = False
                    break
            etas.append(eta)
            side_in = np.dot(g, points[-2] - x)
            if (side_in * np.dot(g, d_out) > 0) != (letter == "R"):
                ok = False
                break
            nxt = x + d_out * rng.uniform(1.0, 3.0)
            if i + 1 < len(chain):
                tri, u2, v2 = _triangle_around(rng, nxt, -d_out, normal_spread)
                tris.append(tri)
                uvs.append(np.array([u2, v2]))
            points.append(nxt)
        if ok:
            return PlantedCase(
                chain=chain,
                start=points[0],
                end=points[-1],
                triangles=np.stack(tris),
                eta=np.array(etas),
                positions=np.stack(points[1:-1]),
                uv=np.stack(uvs),
            )
