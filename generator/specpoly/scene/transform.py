"""Affine 4x4 transforms: construction, composition and application to points and normals.

Every constructor takes ``where``, the location prefix of the input it came from (for example
``scene.json:14: shapes[2].transform[0].rotate``), and raises SceneError there for non-finite
or degenerate arguments.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .errors import SceneError

Matrix = np.ndarray  # (4, 4) float64, column vectors: p' = M @ [p, 1]


def _finite(values: Sequence[float] | np.ndarray, where: str, what: str) -> np.ndarray:
    array = np.asarray(values, dtype=np.float64)
    if not np.all(np.isfinite(array)):
        raise SceneError(f"{where}: {what} must be finite")
    return array


def identity() -> Matrix:
    """The identity transform."""
    return np.eye(4)


def translate(offset: Sequence[float], where: str = "translate") -> Matrix:
    """Translation by a 3-vector."""
    m = np.eye(4)
    m[:3, 3] = _finite(offset, where, "the offset")
    return m


def scale(factor: float | Sequence[float], where: str = "scale") -> Matrix:
    """Scaling by one factor or by one factor per axis; a zero factor is singular."""
    f = _finite(factor, where, "the scale")
    f = np.broadcast_to(f, (3,)) if f.ndim == 0 else f
    if np.any(f == 0):
        raise SceneError(f"{where}: a zero scale factor flattens the shape")
    return np.diag([*f, 1.0])


def rotate(axis: Sequence[float], angle: float, where: str = "rotate") -> Matrix:
    """Right-handed rotation by ``angle`` degrees about ``axis`` through the origin."""
    a = _finite(axis, where, "the axis")
    _finite([angle], where, "the angle")
    length = float(np.linalg.norm(a))
    if length == 0:
        raise SceneError(f"{where}: the rotation axis is zero")
    x, y, z = a / length
    t = math.radians(angle)
    c, s = math.cos(t), math.sin(t)
    # Rodrigues' formula written out, so that quarter turns about a coordinate axis come out
    # with exact zeros once sin and cos are snapped below.
    if abs(c) < 1e-15:
        c = 0.0
    if abs(s) < 1e-15:
        s = 0.0
    m = np.eye(4)
    m[:3, :3] = [
        [c + x * x * (1 - c), x * y * (1 - c) - z * s, x * z * (1 - c) + y * s],
        [y * x * (1 - c) + z * s, c + y * y * (1 - c), y * z * (1 - c) - x * s],
        [z * x * (1 - c) - y * s, z * y * (1 - c) + x * s, c + z * z * (1 - c)],
    ]
    return m


def from_rows(values: Sequence[float], where: str = "matrix") -> Matrix:
    """A matrix from 16 numbers in row-major order; it must be affine and invertible."""
    v = _finite(values, where, "the matrix")
    if v.shape != (16,):
        raise SceneError(f"{where}: expected 16 numbers (row-major 4x4), got {v.size}")
    m = v.reshape(4, 4).copy()
    if not np.array_equal(m[3], [0.0, 0.0, 0.0, 1.0]):
        raise SceneError(f"{where}: the last row must be 0 0 0 1 (projective maps are not allowed)")
    check(m, where)
    return m


def frame(direction: np.ndarray) -> np.ndarray:
    """A right-handed orthonormal 3x3 basis whose third column is the unit ``direction``."""
    d = direction / np.linalg.norm(direction)
    # Any perpendicular works; the axis least aligned with d keeps the cross product well sized.
    helper = np.eye(3)[int(np.argmin(np.abs(d)))]
    x = np.cross(helper, d)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(d, x), d])


def lookat(
    origin: Sequence[float], target: Sequence[float], up: Sequence[float], where: str = "lookat"
) -> Matrix:
    """Mitsuba's look-at: local +z toward the target, +y toward ``up``, +x to the left.

    Columns are (left, up', direction, origin) with left = up x direction, so a shape's +z
    normal faces the target and a camera built from it looks along +z.
    """
    o = _finite(origin, where, "origin")
    t = _finite(target, where, "target")
    u = _finite(up, where, "up")
    d = t - o
    if not np.any(d):
        raise SceneError(f"{where}: origin and target are the same point")
    d = d / np.linalg.norm(d)
    left = np.cross(u, d)
    if np.linalg.norm(left) <= 1e-9 * max(float(np.linalg.norm(u)), 1e-300):
        raise SceneError(f"{where}: up is parallel to the viewing direction (or zero)")
    left /= np.linalg.norm(left)
    m = np.eye(4)
    m[:3, :3] = np.column_stack([left, np.cross(d, left), d])
    m[:3, 3] = o
    return m


def compose(matrices: Sequence[Matrix]) -> Matrix:
    """The transform that applies ``matrices[0]`` first, then ``matrices[1]``, and so on.

    This is the order of Mitsuba's ``<transform>`` children and of the JSON ``transform`` list.
    """
    out = np.eye(4)
    for m in matrices:
        out = m @ out
    return out


def check(m: Matrix, where: str = "transform") -> None:
    """Rejects non-finite and singular transforms.

    Raises:
        SceneError: naming ``where``.
    """
    if not np.all(np.isfinite(m)):
        raise SceneError(f"{where}: the transform is not finite")
    linear = m[:3, :3]
    size = float(np.abs(linear).max())
    if size == 0 or abs(np.linalg.det(linear / size)) < 1e-12:
        raise SceneError(f"{where}: the transform is singular")


def apply_points(m: Matrix, points: np.ndarray) -> np.ndarray:
    """Transforms (N, 3) points."""
    return points @ m[:3, :3].T + m[:3, 3]


def apply_vectors(m: Matrix, vectors: np.ndarray) -> np.ndarray:
    """Transforms (N, 3) directions (no translation, no renormalisation)."""
    return vectors @ m[:3, :3].T


def apply_normals(m: Matrix, normals: np.ndarray) -> np.ndarray:
    """Transforms (N, 3) normals by the inverse transpose and renormalises them to unit length.

    Unit length keeps the interpolated shading normal the same as for an untransformed mesh
    (the solver interpolates vertex normals without renormalising them).
    """
    out = normals @ np.linalg.inv(m[:3, :3])
    return out / np.linalg.norm(out, axis=1, keepdims=True)


def is_mirroring(m: Matrix) -> bool:
    """Whether the transform reverses orientation (then triangle windings must be reversed)."""
    return bool(np.linalg.det(m[:3, :3]) < 0)
