"""Polynomial constraint forms of the specular laws at one vertex.

Each law gives two scalar polynomials that vanish on an admissible path. The forms avoid two traps:

* The coplanarity of incoming direction, outgoing direction and normal is the scalar triple
  product, not one component of a vector constraint. Projecting onto a fixed axis (as the authors'
  code does with x) makes the constraint vanish identically whenever the end points share that
  coordinate.
* The reflection angle constraint compares tangential components along t = n x axis. The paper's
  choice t = n x (P1 - P0) loses every path whose start-end segment is parallel to that edge (the
  two constraints then share a factor and the resultant is identically zero). The axis is instead
  a runtime input that the solver aligns with the plane-of-incidence normal, so the constraint only
  has isolated spurious zeros, which validation rejects.
* Refraction compares sines through |d x n|^2, which needs no tangent at all.

Every form is homogeneous in the normal, so uniformly rescaled vertex normals give the same roots.
"""

from __future__ import annotations

from typing import Any

from .vectors import Vec, cross, dot


def coplanarity(d_in: Vec, d_out: Vec, n: Vec) -> Any:
    """det[d_in, d_out, n]: zero when both directions and the normal span one plane."""
    return dot(cross(d_in, d_out), n)


def reflection_angle(d_in: Vec, d_out: Vec, n: Vec, axis: Vec) -> Any:
    """Zero when the tangential components of d_in and d_out agree relative to their normal parts.

    With coplanarity, (d_in.n)(d_out x n) + (d_out.n)(d_in x n) is a multiple of the
    plane-of-incidence normal that vanishes exactly for mirror reflection (and for its sign flip,
    which validation rejects); projecting on the runtime axis keeps the degree at 4.
    """
    # axis.(d x n) = d.(n x axis): projecting before multiplying keeps the products scalar
    # (two polynomial products instead of six in the multi-vertex kernels).
    tangent = cross(n, axis)
    return dot(d_in, n) * dot(d_out, tangent) + dot(d_out, n) * dot(d_in, tangent)


def refraction_angle(d_in: Vec, d_out: Vec, n: Vec, eta: Any) -> Any:
    """Snell's law squared: sin^2(in) = eta^2 sin^2(out), eta = index(out side) / index(in side)."""
    c_in = cross(d_in, n)
    c_out = cross(d_out, n)
    return dot(c_in, c_in) * dot(d_out, d_out) - eta * eta * dot(c_out, c_out) * dot(d_in, d_in)


def constraints(
    letter: str, d_in: Vec, d_out: Vec, n: Vec, eta: Any, axis: Vec, across: Vec
) -> tuple:
    """The pair (coplanarity, angle) for the law named by a chain letter.

    Args:
        letter: R or T.
        d_in: Incoming direction (any positive multiple).
        d_out: Outgoing direction (any multiple of constant sign).
        n: Normal (any multiple).
        eta: Index on the outgoing side over index on the incoming side.
        axis: The gauge axis of the reflection constraint.
        across: Any vector equal to d_out modulo d_in (end minus the previous vertex), used in
            the coplanarity, whose value only depends on that part, at a lower degree.
    """
    cop = coplanarity(d_in, across, n)
    if letter == "R":
        return cop, reflection_angle(d_in, d_out, n, axis)
    return cop, refraction_angle(d_in, d_out, n, eta)
