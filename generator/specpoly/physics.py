"""Independent physical check of returned paths, in numpy, sharing no code with the solver.

A path passes when each vertex lies on its triangle and the outgoing direction is the mirror or
Snell direction of the incoming one about the interpolated, normalised shading normal.
"""

from __future__ import annotations

from typing import Any

import numpy as np


def reflect(d: np.ndarray, n: np.ndarray) -> np.ndarray:
    """Mirror direction of unit d about unit n."""
    return d - 2.0 * np.dot(d, n) * n


def refract(d: np.ndarray, n: np.ndarray, eta_in_over_out: float) -> np.ndarray | None:
    """Snell direction of unit d through unit n (n facing d's origin); None on total reflection."""
    cos_i = -np.dot(d, n)
    sin2_t = eta_in_over_out**2 * max(0.0, 1.0 - cos_i**2)
    if sin2_t > 1.0:
        return None
    return eta_in_over_out * d + (eta_in_over_out * cos_i - np.sqrt(1.0 - sin2_t)) * n


def _unit(x: np.ndarray) -> np.ndarray:
    return x / np.linalg.norm(x)


def check_path(
    chain: str,
    start: np.ndarray,
    end: np.ndarray,
    triangles: list[tuple[np.ndarray, np.ndarray]],
    eta: list[float],
    positions: list[np.ndarray],
    law_tolerance: float,
    plane_tolerance: float,
    inside_tolerance: float,
) -> tuple[bool, str]:
    """Checks one path vertex by vertex.

    Args:
        chain: Law letters.
        start: Start point.
        end: End point.
        triangles: (positions 3x3, normals 3x3) per vertex.
        eta: Index behind / index in front, per vertex.
        positions: The path's vertex positions.
        law_tolerance: Allowed |outgoing - ideal| of unit directions.
        plane_tolerance: Allowed distance from the triangle plane, relative to the triangle size.
        inside_tolerance: Allowed barycentric slack outside the triangle.

    Returns:
        (passed, reason when not).
    """
    points = [np.asarray(start, float)] + [np.asarray(p, float) for p in positions]
    points.append(np.asarray(end, float))
    for i, letter in enumerate(chain):
        p, nrm = (np.asarray(a, float) for a in triangles[i])
        x = points[i + 1]
        e1, e2 = p[1] - p[0], p[2] - p[0]
        g = np.cross(e1, e2)
        size = max(np.linalg.norm(e1), np.linalg.norm(e2))
        if abs(np.dot(_unit(g), x - p[0])) > plane_tolerance * size:
            return False, f"vertex {i} is off its triangle's plane"
        # Barycentrics by least squares in the triangle's plane.
        uv, *_ = np.linalg.lstsq(np.stack([e1, e2], axis=1), x - p[0], rcond=None)
        u, v = uv
        if u < -inside_tolerance or v < -inside_tolerance or u + v > 1 + inside_tolerance:
            return False, f"vertex {i} is outside its triangle (u={u:.3g}, v={v:.3g})"
        n = _unit((1 - u - v) * nrm[0] + u * nrm[1] + v * nrm[2])
        d_in = _unit(x - points[i])
        d_out = _unit(points[i + 2] - x)
        side_in = np.dot(g, points[i] - x)
        side_out = np.dot(g, points[i + 2] - x)
        if np.dot(n, d_in) > 0:
            n = -n
        if letter == "R":
            if side_in * side_out <= 0:
                return False, f"vertex {i}: reflection changes sides"
            ideal = reflect(d_in, n)
        else:
            if side_in * side_out >= 0:
                return False, f"vertex {i}: refraction does not cross the surface"
            ratio = 1.0 / eta[i] if side_in > 0 else eta[i]
            ideal = refract(d_in, n, ratio)
            if ideal is None:
                return False, f"vertex {i}: total internal reflection"
        error = np.linalg.norm(d_out - ideal)
        if error > law_tolerance:
            return False, f"vertex {i}: law violated by {error:.3g}"
    return True, ""


def check_case(
    case: Any, positions: list[np.ndarray], law: float, plane: float, inside: float
) -> tuple[bool, str]:
    """check_path for the query of a planted case (forward.PlantedCase)."""
    return check_path(
        case.chain,
        case.start,
        case.end,
        list(case.triangles),
        list(case.eta),
        positions,
        law,
        plane,
        inside,
    )
