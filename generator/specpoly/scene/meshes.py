"""Triangle meshes from files: OBJ (through the C++ binding's tinyobjloader) and PLY (plyfile).

Every mesh goes through ``prepare``: coordinates must be finite and indices in range; zero-area
triangles are dropped and counted; vertex normals given by the file are kept (normalised), a
zero one is an error; without normals, area-weighted vertex normals are computed; triangles
whose winding disagrees with their vertex normals are rewound; unused vertices are dropped.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..triangle_area import zero_area
from .errors import SceneError
from .model import Mesh


@dataclass
class Loaded:
    """A prepared mesh and what preparing it changed.

    Attributes:
        mesh: the mesh (material not yet set).
        skipped: zero-area triangles dropped.
        warnings: one line each, naming the file.
    """

    mesh: Mesh
    skipped: int = 0
    warnings: list[str] = field(default_factory=list)


def load(path: Path, label: str) -> Loaded:
    """Loads an OBJ or PLY file by its extension.

    Args:
        path: the file.
        label: how to name the file in messages (as the scene wrote it).

    Raises:
        SceneError: for a missing or malformed file, naming it.
    """
    if not path.is_file():
        raise SceneError(f"{label}: no such file")
    suffix = path.suffix.lower()
    if suffix == ".obj":
        return load_obj(path, label)
    if suffix == ".ply":
        return load_ply(path, label)
    raise SceneError(f"{label}: unknown mesh format '{path.suffix}' (expected .obj or .ply)")


def load_obj(path: Path, label: str) -> Loaded:
    """Loads a Wavefront OBJ file (polygons are split into fans)."""
    from .. import runtime

    try:
        data = runtime.load().load_obj(str(path))
    except ValueError as error:
        # The binding names the path it was given; the scene's label reads better.
        raise SceneError(str(error).replace(str(path), label, 1)) from None
    return prepare(data["positions"], data["normals"], data["triangles"], label)


def load_ply(path: Path, label: str) -> Loaded:
    """Loads a PLY file (ASCII or binary) with x, y, z, optional nx, ny, nz, and faces."""
    import plyfile

    try:
        ply = plyfile.PlyData.read(str(path))
    except Exception as error:  # plyfile raises several unrelated types for bad files
        message = str(error).splitlines()[0] if str(error) else type(error).__name__
        raise SceneError(f"{label}: {message}") from None
    names = [e.name for e in ply.elements]
    if "vertex" not in names or "face" not in names:
        raise SceneError(f"{label}: a PLY mesh needs 'vertex' and 'face' elements")
    vertex, face = ply["vertex"], ply["face"]
    props = {p.name for p in vertex.properties}
    if not {"x", "y", "z"} <= props:
        raise SceneError(f"{label}: the vertex element needs x, y and z")
    positions = np.stack([np.asarray(vertex[c], dtype=np.float64) for c in "xyz"], 1)
    normals = None
    if {"nx", "ny", "nz"} <= props:
        normals = np.stack([np.asarray(vertex[c], dtype=np.float64) for c in ("nx", "ny", "nz")], 1)
    face_props = [p.name for p in face.properties]
    key = next((k for k in ("vertex_indices", "vertex_index") if k in face_props), None)
    if key is None:
        raise SceneError(f"{label}: the face element needs a vertex_indices list")
    triangles: list[list[int]] = []
    for f, polygon in enumerate(face[key]):
        if len(polygon) < 3:
            raise SceneError(f"{label}: face {f}: a face needs at least three vertices")
        triangles += [[polygon[0], polygon[i], polygon[i + 1]] for i in range(1, len(polygon) - 1)]
    return prepare(positions, normals, np.asarray(triangles, dtype=np.int64).reshape(-1, 3), label)


def prepare(
    positions: np.ndarray, normals: np.ndarray | None, triangles: np.ndarray, label: str
) -> Loaded:
    """Validates and cleans a raw triangle mesh (see the module docstring).

    Args:
        positions: (V, 3).
        normals: (V, 3) or None when the file has none.
        triangles: (F, 3) vertex indices.
        label: the file name for messages.

    Raises:
        SceneError: non-finite values, indices out of range, zero given normals, no triangles.
    """
    positions = np.asarray(positions, dtype=np.float64)
    triangles = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    bad = np.flatnonzero(~np.all(np.isfinite(positions), axis=1))
    if len(bad):
        raise SceneError(f"{label}: vertex {bad[0]}: position is not finite")
    if len(triangles) == 0:
        raise SceneError(f"{label}: the mesh has no faces")
    out_of_range = np.flatnonzero(np.any((triangles < 0) | (triangles >= len(positions)), axis=1))
    if len(out_of_range):
        f = out_of_range[0]
        raise SceneError(
            f"{label}: face {f}: vertex index out of range (the mesh has {len(positions)} vertices)"
        )
    if normals is not None:
        normals = np.asarray(normals, dtype=np.float64)
        bad = np.flatnonzero(~np.all(np.isfinite(normals), axis=1))
        if len(bad):
            raise SceneError(f"{label}: vertex {bad[0]}: normal is not finite")
        zero = np.flatnonzero(~np.any(normals, axis=1))
        if len(zero):
            raise SceneError(f"{label}: vertex {zero[0]}: zero vertex normal")

    p = positions[triangles]
    cross = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    keep = ~zero_area(p)
    skipped = int((~keep).sum())
    triangles, cross = triangles[keep], cross[keep]
    if len(triangles) == 0:
        raise SceneError(f"{label}: every face has zero area")
    warnings = []
    if skipped:
        warnings.append(f"{label}: {skipped} zero-area triangles skipped")

    if normals is None:
        # Unnormalised cross products weight each face by its area.
        summed = np.zeros_like(positions)
        for corner in range(3):
            np.add.at(summed, triangles[:, corner], cross)
        used = np.unique(triangles)
        zero = used[~np.any(summed[used], axis=1)]
        if len(zero):
            raise SceneError(
                f"{label}: vertex {zero[0]}: the faces around it cancel, no normal can be computed"
            )
        normals = summed
    else:
        facing = (normals[triangles].sum(1) * cross).sum(1)
        wrong = facing < 0
        if np.any(wrong):
            triangles = triangles.copy()
            triangles[wrong] = triangles[wrong][:, ::-1]
            warnings.append(
                f"{label}: {int(wrong.sum())} triangles rewound to agree with their vertex normals"
            )

    used = np.unique(triangles)
    remap = np.full(len(positions), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    normals = normals[used]
    normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    mesh = Mesh(positions[used], normals, remap[triangles].astype(np.int32))
    return Loaded(mesh, skipped, warnings)


def flat_shaded(mesh: Mesh) -> Mesh:
    """The mesh with face normals: three vertices of its own per triangle."""
    p = mesh.positions[mesh.triangles]
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    triangles = np.arange(3 * len(p), dtype=np.int32).reshape(-1, 3)
    return Mesh(p.reshape(-1, 3), np.repeat(n, 3, axis=0), triangles, mesh.material)
