"""From a chain to its bivariate system a(u1, v1) = b(u1, v1) = 0.

The derivation is written once against a *ring*: something that provides the variables u1, v1 and
lifts named inputs into ring elements. The code generator runs it over IR polynomials; the
verifier runs the very same formulas over exact SymPy rationals.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

from . import laws, layout
from .chain import Chain
from .vectors import barycentric, sub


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


def _vector(ring: Ring, prefix: str) -> tuple:
    return tuple(ring.input(name) for name in layout.vector_names(prefix))


def derive(chain: Chain, ring: Ring) -> System:
    """Builds the bivariate system of a chain over a ring.

    Args:
        chain: The chain; its first vertex is parameterised by barycentrics (u1, v1).
        ring: The arithmetic backend.

    Returns:
        The system (a, b).

    Raises:
        UnsupportedChain: for chains with more than one vertex, which need the rational
            vertex-to-vertex mapping that this derivation does not have yet.
    """
    if len(chain) != 1:
        raise UnsupportedChain(
            f"chain {chain}: only single-vertex chains (R, T) can be derived so far"
        )
    start = _vector(ring, "start")
    end = _vector(ring, "end")
    corners = [_vector(ring, f"p0{k}") for k in range(3)]
    normals = [_vector(ring, f"n0{k}") for k in range(3)]
    x = barycentric(*corners, ring.u, ring.v)
    n = barycentric(*normals, ring.u, ring.v)
    a, b = laws.constraints(
        chain.letters[-1],
        sub(x, start),
        sub(end, x),
        n,
        ring.input("eta0"),
        _vector(ring, "axis"),
    )
    return System(chain, a, b)
