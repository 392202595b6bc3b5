"""From a chain to its bivariate system a(u1, v1) = b(u1, v1) = 0.

The first vertex is x1 = P0 + u1 (P1 - P0) + v1 (P2 - P0). Each later vertex is reached by the
rational coordinate mapping: the unnormalised outgoing direction, then Cramer's rule for the ray's
intersection with the next triangle's plane, u = û/κ and v = v̂/κ, kept in homogeneous form
(X, w) with x = X / w so that no denominator ever appears. The last vertex's law, with the end
point, gives a and b.

The derivation is written once against a *ring*: something that provides the variables u1, v1 and
lifts named inputs into ring elements. The code generator runs it over IR polynomials; the
verifier runs the very same formulas over exact SymPy rationals.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

from . import laws, layout
from .chain import Chain
from .vectors import Vec, add, barycentric, cross, dot, scale, sub


class Ring(Protocol):
    """What the derivation needs from an arithmetic backend."""

    u: Any
    v: Any

    def input(self, name: str) -> Any:
        """The ring element of a named input."""


class UnsupportedChain(ValueError):
    """A chain the current derivation cannot build."""


@dataclass
class System:
    """The two polynomials whose common roots in the triangle are the chain's paths."""

    chain: Chain
    a: Any
    b: Any


def check_supported(chain: Chain) -> None:
    """Rejects chains whose derivation needs a case this derivation does not build.

    Raises:
        UnsupportedChain: for a refraction at a middle vertex. Its square-root radicand there is
            scaled by the homogeneous weight of the previous mapping, so the approximant's bound
            mu would have to be rescaled per point; only the first vertex has a fixed bound.
    """
    for i, letter in enumerate(str(chain)[1:-1], start=1):
        if letter == "T":
            raise UnsupportedChain(
                f"chain {chain}: refraction at middle vertex {i} is not supported yet "
                "(only the first and the last vertex may refract)"
            )


def _vector(ring: Ring, prefix: str) -> Vec:
    return tuple(ring.input(name) for name in layout.vector_names(prefix))


def _scalar(ring: Ring, name: str, vertex: int) -> Any:
    return ring.input(layout.scalar_name(name, vertex))


def outgoing(letter: str, d: Vec, n: Vec, ring: Ring, vertex: int) -> Vec:
    """Unnormalised outgoing direction at a vertex that is not the last.

    Reflection: w = d (n.n) - 2 n (n.d). Refraction with r = inv_eta (index in / index out):
    w = r (d |n|^2 - (d.n) n) + sigma sqrt(beta) n, beta = |d|^2 |n|^2 (1 - r^2) + r^2 (d.n)^2,
    where sqrt(beta) is replaced by the bin's rational approximant
    sqrt(mu) (c0 mu + c1 beta) / (d0 mu + d1 beta) and the positive denominator is multiplied out.
    """
    dn = dot(d, n)
    nn = dot(n, n)
    if letter == "R":
        return sub(scale(d, nn), scale(n, dn * 2))
    r = _scalar(ring, "inv_eta", vertex)
    mu = _scalar(ring, "mu", vertex)
    dd = dot(d, d)
    beta = dd * nn * (1 - r * r) + r * r * dn * dn
    numerator = _scalar(ring, "c0", vertex) * mu + _scalar(ring, "c1", vertex) * beta
    denominator = _scalar(ring, "d0", vertex) * mu + _scalar(ring, "d1", vertex) * beta
    tangential = scale(sub(scale(d, nn), scale(n, dn)), r * denominator)
    sqrt_part = _scalar(ring, "sigma", vertex) * _scalar(ring, "smu", vertex) * numerator
    return add(tangential, scale(n, sqrt_part))


def derive(chain: Chain, ring: Ring) -> System:
    """Builds the bivariate system of a chain over a ring.

    Args:
        chain: The chain; its first vertex is parameterised by barycentrics (u1, v1).
        ring: The arithmetic backend.

    Returns:
        The system (a, b).

    Raises:
        UnsupportedChain: see :func:`check_supported`.
    """
    check_supported(chain)
    start = _vector(ring, "start")
    end = _vector(ring, "end")
    corners = [_vector(ring, f"p0{k}") for k in range(3)]
    normals = [_vector(ring, f"n0{k}") for k in range(3)]
    x = barycentric(*corners, ring.u, ring.v)
    n = barycentric(*normals, ring.u, ring.v)
    d_in = sub(x, start)
    # The previous vertex in homogeneous form (X, w); for the first vertex it is the start.
    previous, previous_w = start, None
    point, weight = x, None
    for i, letter in enumerate(str(chain)[:-1]):
        omega = outgoing(letter, d_in, n, ring, i)
        q = [_vector(ring, f"p{i + 1}{k}") for k in range(3)]
        m = [_vector(ring, f"n{i + 1}{k}") for k in range(3)]
        f1, f2 = sub(q[1], q[0]), sub(q[2], q[0])
        kappa = -dot(cross(f1, f2), omega)
        # Cramer's rule for point + t omega = q0 + u' f1 + v' f2, with point = X / w.
        rel = sub(point, q[0]) if weight is None else sub(point, scale(q[0], weight))
        u_hat = -dot(rel, cross(f2, omega))
        v_hat = -dot(f1, cross(rel, omega))
        w = kappa if weight is None else weight * kappa
        previous, previous_w = point, weight
        point = add(scale(q[0], w), add(scale(f1, u_hat), scale(f2, v_hat)))
        n = add(scale(m[0], w - u_hat - v_hat), add(scale(m[1], u_hat), scale(m[2], v_hat)))
        weight = w
        d_in = omega
    # end - x, up to the positive factor w; in the coplanarity only its part across d_in counts,
    # and there end - (previous vertex) has the same part at a lower degree.
    d_out = sub(end, point) if weight is None else sub(scale(end, weight), point)
    across = sub(end, previous) if previous_w is None else sub(scale(end, previous_w), previous)
    last = len(chain) - 1
    a, b = laws.constraints(
        str(chain)[-1], d_in, d_out, n, _scalar(ring, "eta", last), _vector(ring, "axis"), across
    )
    return System(chain, a, b)
