"""The flat input array every generated coefficient kernel reads, shared with the C++ runtime.

Order: start (3), end (3), then per vertex the corner positions P0, P1, P2 and normals N0, N1, N2
(18), then one refraction ratio per vertex, then the gauge axis (3). Kernels that do not need an
entry simply never read it, so the runtime packs every chain the same way.
"""

from __future__ import annotations

AXES = "xyz"


def vector_names(prefix: str) -> list[str]:
    """Names of the three components of a vector input."""
    return [f"{prefix}_{c}" for c in AXES]


def input_names(length: int) -> list[str]:
    """All input names of a chain with `length` vertices, in array order."""
    names = vector_names("start") + vector_names("end")
    for i in range(length):
        for kind in ("p", "n"):
            for corner in range(3):
                names += vector_names(f"{kind}{i}{corner}")
    names += [f"eta{i}" for i in range(length)]
    names += vector_names("axis")
    return names


def input_count(length: int) -> int:
    """Length of the input array of a chain with `length` vertices."""
    return len(input_names(length))
