"""The flat input array every generated coefficient kernel reads, shared with the C++ runtime.

Order: start (3), end (3), then per vertex the corner positions P0, P1, P2 and normals N0, N1, N2
(18) followed by its scalars (see VERTEX_SCALARS), then the gauge axis (3). Kernels that do not
need an entry never read it, so the runtime packs every chain the same way.
"""

from __future__ import annotations

AXES = "xyz"

# Per-vertex scalars: eta = index on the outgoing side / index on the incoming side; inv_eta its
# reciprocal; sigma = sign(d_in . n); mu an upper bound of the refraction radicand beta and smu
# its square root; c0, c1, d0, d1 the coefficients of the square-root approximant's bin.
VERTEX_SCALARS = ("eta", "inv_eta", "sigma", "mu", "smu", "c0", "c1", "d0", "d1")
VERTEX_STRIDE = 18 + len(VERTEX_SCALARS)


def vector_names(prefix: str) -> list[str]:
    """Names of the three components of a vector input."""
    return [f"{prefix}_{c}" for c in AXES]


def scalar_name(name: str, vertex: int) -> str:
    """Name of a per-vertex scalar input."""
    return f"{name}{vertex}"


def input_names(length: int) -> list[str]:
    """All input names of a chain with `length` vertices, in array order."""
    names = vector_names("start") + vector_names("end")
    for i in range(length):
        for kind in ("p", "n"):
            for corner in range(3):
                names += vector_names(f"{kind}{i}{corner}")
        names += [scalar_name(s, i) for s in VERTEX_SCALARS]
    names += vector_names("axis")
    return names


def input_count(length: int) -> int:
    """Length of the input array of a chain with `length` vertices."""
    return len(input_names(length))
