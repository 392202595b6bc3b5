"""Analytic shapes tessellated into meshes with exact vertex normals.

All shapes live in their own local frame (place them with a transform); every triangle is
wound so that (P1 - P0) x (P2 - P0) points to the side of its vertex normals:

* rectangle: [-1, 1]^2 in z = 0, normal +z;
* disk: unit radius in z = 0, normal +z;
* sphere: unit radius about the origin, normals outward (equal to the positions);
* cylinder: radius 1 about the z axis, z from 0 to 1, open ends, normals outward;
* heightfield: z = h(x, y) over [-1, 1]^2, normals (-h_x, -h_y, 1) normalised (upward), with h
  a sum of sine waves and seeded Gaussian bumps.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .errors import SceneError
from .model import Mesh
from .transform import frame


def _grid(nu: int, nv: int, wrap_u: bool = False) -> np.ndarray:
    """Triangles of an nu x nv grid of cells over vertices indexed j * columns + i.

    Cell (i, j) has corners a = (i, j), b = (i+1, j), c = (i+1, j+1), d = (i, j+1) and is split
    into (a, b, c) and (a, c, d): counter-clockwise when u runs along x and v along y.
    """
    columns = nu if wrap_u else nu + 1
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="xy")
    i, j = i.ravel(), j.ravel()
    i1 = (i + 1) % columns if wrap_u else i + 1
    a, b = j * columns + i, j * columns + i1
    c, d = (j + 1) * columns + i1, (j + 1) * columns + i
    return np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)]).astype(np.int32)


def _at_least(value: int, low: int, name: str) -> int:
    if int(value) != value or value < low:
        raise ValueError(f"{name} must be an integer >= {low}, got {value}")
    return int(value)


def rectangle(resolution: int = 1) -> Mesh:
    """[-1, 1]^2 in z = 0, ``resolution`` cells per side, normal +z."""
    n = _at_least(resolution, 1, "resolution")
    s = np.linspace(-1.0, 1.0, n + 1)
    x, y = np.meshgrid(s, s, indexing="xy")
    positions = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], 1)
    normals = np.tile([0.0, 0.0, 1.0], (len(positions), 1))
    return Mesh(positions, normals, _grid(n, n))


def disk(segments: int = 64, rings: int = 1) -> Mesh:
    """Unit disk in z = 0 as a fan around the centre plus ``rings - 1`` annuli; normal +z."""
    n = _at_least(segments, 3, "segments")
    r = _at_least(rings, 1, "rings")
    phi = 2 * np.pi * np.arange(n) / n
    radii = np.arange(1, r + 1) / r
    ring = np.stack([np.outer(radii, np.cos(phi)).ravel(), np.outer(radii, np.sin(phi)).ravel()], 1)
    positions = np.concatenate([[[0.0, 0.0]], ring])
    positions = np.column_stack([positions, np.zeros(len(positions))])
    i = np.arange(n)
    fan = np.stack([np.zeros(n, int), 1 + i, 1 + (i + 1) % n], 1)
    bands = [fan]
    for k in range(r - 1):
        a, d = 1 + k * n + i, 1 + k * n + (i + 1) % n
        b, c = a + n, d + n
        bands += [np.stack([a, b, c], 1), np.stack([a, c, d], 1)]
    normals = np.tile([0.0, 0.0, 1.0], (len(positions), 1))
    return Mesh(positions, normals, np.concatenate(bands).astype(np.int32))


def sphere(segments: int = 64, rings: int = 32) -> Mesh:
    """Unit sphere: ``segments`` around, ``rings`` from pole to pole; normals = positions."""
    n = _at_least(segments, 3, "segments")
    r = _at_least(rings, 2, "rings")
    theta = np.pi * np.arange(1, r) / r  # latitude rows between the poles
    phi = 2 * np.pi * np.arange(n) / n
    st, ct = np.sin(theta)[:, None], np.cos(theta)[:, None]
    rows = np.stack([st * np.cos(phi), st * np.sin(phi), np.broadcast_to(ct, (r - 1, n))], 2)
    positions = np.concatenate([[[0.0, 0.0, 1.0]], rows.reshape(-1, 3), [[0.0, 0.0, -1.0]]])
    south = len(positions) - 1
    i = np.arange(n)
    parts = [np.stack([np.zeros(n, int), 1 + i, 1 + (i + 1) % n], 1)]
    for k in range(r - 2):
        a, d = 1 + k * n + i, 1 + k * n + (i + 1) % n
        b, c = a + n, d + n
        parts += [np.stack([a, b, c], 1), np.stack([a, c, d], 1)]
    last = 1 + (r - 2) * n
    parts.append(np.stack([last + i, np.full(n, south), last + (i + 1) % n], 1))
    return Mesh(positions, positions.copy(), np.concatenate(parts).astype(np.int32))


def cylinder(segments: int = 64, rows: int = 1) -> Mesh:
    """Open cylinder of radius 1 about z, from z = 0 to z = 1, normals outward."""
    n = _at_least(segments, 3, "segments")
    m = _at_least(rows, 1, "rows")
    phi = 2 * np.pi * np.arange(n) / n
    z = np.linspace(0.0, 1.0, m + 1)
    c, s = np.cos(phi), np.sin(phi)
    positions = np.stack([np.tile(c, m + 1), np.tile(s, m + 1), np.repeat(z, n)], 1)
    normals = np.stack([np.tile(c, m + 1), np.tile(s, m + 1), np.zeros(n * (m + 1))], 1)
    return Mesh(positions, normals, _grid(n, m, wrap_u=True))


@dataclass(frozen=True)
class Wave:
    """h = amplitude * sin(2 pi (d . (x, y)) / wavelength + phase), d the unit direction."""

    amplitude: float
    wavelength: float
    direction: tuple[float, float] = (1.0, 0.0)
    phase: float = 0.0  # radians

    def evaluate(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Height and its x and y derivatives at the points."""
        d = np.asarray(self.direction, dtype=np.float64)
        d = d / np.linalg.norm(d)
        k = 2 * np.pi / self.wavelength
        arg = k * (d[0] * x + d[1] * y) + self.phase
        slope = self.amplitude * k * np.cos(arg)
        return self.amplitude * np.sin(arg), slope * d[0], slope * d[1]


@dataclass(frozen=True)
class Bumps:
    """Seeded Gaussian bumps.

    ``count`` centres uniform over the grid and a margin of two radii around it, heights uniform
    in [-amplitude, amplitude], standard deviation ``radius``.
    """

    count: int
    amplitude: float
    radius: float
    seed: int = 0

    def evaluate(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Height and its x and y derivatives at the points."""
        rng = np.random.default_rng(self.seed)
        reach = 1 + 2 * self.radius
        centres = rng.uniform(-reach, reach, (self.count, 2))
        heights = rng.uniform(-self.amplitude, self.amplitude, self.count)
        h, hx, hy = np.zeros_like(x), np.zeros_like(x), np.zeros_like(x)
        # Each bump only touches the points within 5 radii (where it is above 4e-6 of its
        # height): found through the points sorted by x.
        cutoff = 5 * self.radius
        order = np.argsort(x, kind="stable")
        sorted_x = x[order]
        for (cx, cy), a in zip(centres, heights):
            lo, hi = np.searchsorted(sorted_x, [cx - cutoff, cx + cutoff])
            near = order[lo:hi]
            near = near[np.abs(y[near] - cy) < cutoff]
            dx, dy = x[near] - cx, y[near] - cy
            g = a * np.exp(-(dx * dx + dy * dy) / (2 * self.radius**2))
            h[near] += g
            hx[near] -= g * dx / self.radius**2
            hy[near] -= g * dy / self.radius**2
        return h, hx, hy


def heightfield(
    resolution: int = 64, waves: Sequence[Wave] = (), bumps: Sequence[Bumps] = ()
) -> Mesh:
    """The surface z = h(x, y) over [-1, 1]^2, ``resolution`` cells per side, analytic normals.

    ``resolution`` cells give (resolution + 1)^2 vertices and 2 resolution^2 triangles.
    """
    n = _at_least(resolution, 1, "resolution")
    s = np.linspace(-1.0, 1.0, n + 1)
    gx, gy = np.meshgrid(s, s, indexing="xy")
    x, y = gx.ravel(), gy.ravel()
    h, hx, hy = np.zeros_like(x), np.zeros_like(x), np.zeros_like(x)
    for part in (*waves, *bumps):
        dh, dx, dy = part.evaluate(x, y)
        h, hx, hy = h + dh, hx + dx, hy + dy
    normals = np.stack([-hx, -hy, np.ones_like(x)], 1)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return Mesh(np.stack([x, y, h], 1), normals, _grid(n, n))


def cylinder_between(
    p0: Sequence[float], p1: Sequence[float], radius: float, where: str = "cylinder"
) -> np.ndarray:
    """The 4x4 transform taking the unit cylinder to one from p0 to p1 of the given radius.

    Raises:
        SceneError: for p0 == p1 or a non-positive radius, naming ``where``.
    """
    a, b = np.asarray(p0, dtype=np.float64), np.asarray(p1, dtype=np.float64)
    axis = b - a
    length = float(np.linalg.norm(axis))
    if length == 0:
        raise SceneError(f"{where}: p0 and p1 are the same point")
    if not radius > 0:
        raise SceneError(f"{where}: radius must be positive, got {radius:g}")
    m = np.eye(4)
    m[:3, :3] = frame(axis) @ np.diag([radius, radius, length])
    m[:3, 3] = a
    return m


def sphere_at(center: Sequence[float], radius: float, where: str = "sphere") -> np.ndarray:
    """The 4x4 transform taking the unit sphere to one of the given centre and radius.

    Raises:
        SceneError: for a non-positive radius, naming ``where``.
    """
    if not radius > 0:
        raise SceneError(f"{where}: radius must be positive, got {radius:g}")
    m = np.diag([radius, radius, radius, 1.0])
    m[:3, 3] = center
    return m
