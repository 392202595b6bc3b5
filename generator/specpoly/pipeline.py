"""Chain -> derivation -> pruned system -> three straight-line kernels with their metadata.

The kernels are the phases of a solve: `coefficients` (inputs -> a, b), `bezout` (a, b -> R(v))
and `determinant` (R(v) -> det R). Terms that are identically zero for every geometry are found by
exact rational evaluation at random inputs (a Schwartz-Zippel test) and removed, so every size and
degree in the generated code is the polynomials' actual one, not a structural bound.
"""

from __future__ import annotations

import random
from dataclasses import dataclass
from fractions import Fraction

from . import layout
from .bezout import bezout_matrix
from .chain import Chain
from .derivation import derive
from .determinant import determinant
from .ir import PRIME, Builder, Kernel, evaluate_mod
from .polynomials import BiPoly, UniPoly
from .polyprogram import DenseKernel, dense_coefficient_kernel

# Independent random points (residues modulo PRIME) at which a term must vanish to count as
# identically zero; a false zero has probability below degree / PRIME per point.
ZERO_TEST_POINTS = 3
# Bézout matrices up to this size also get unrolled Bézout and determinant kernels (the `expand`
# solver); larger ones are built numerically at each v by the runtime.
EXPAND_MAX_SIZE = 6
# Coefficient kernels with more scalar operations than this are printed as dense polynomial
# operations: straight-line scalar code of that size takes minutes to compile.
DENSE_THRESHOLD = 20000


class IRRing:
    """The derivation's ring over IR polynomials: inputs become constant polynomials."""

    def __init__(self, builder: Builder) -> None:
        self.builder = builder
        self.u = BiPoly.variable(builder, "u")
        self.v = BiPoly.variable(builder, "v")

    def input(self, name: str) -> BiPoly:
        """The constant polynomial of a named kernel input."""
        return BiPoly.constant(self.builder, self.builder.input(name))


@dataclass(frozen=True)
class CompiledChain:
    """Everything the printer and the runtime need to know about one chain."""

    chain: Chain
    coefficients: Kernel
    bezout: Kernel | None
    determinant: Kernel | None
    a_terms: tuple[tuple[int, int], ...]
    b_terms: tuple[tuple[int, int], ...]
    size: int
    entry_degree: int
    det_degree: int
    dense: DenseKernel | None = None

    @property
    def kernels(self) -> tuple[Kernel, ...]:
        """The generated kernels in phase order."""
        return tuple(k for k in (self.coefficients, self.bezout, self.determinant) if k)

    def degrees(self) -> dict[str, int]:
        """Total and u-degrees of the system, the Bézout size and the determinant degree."""
        return {
            "a": max(i + j for i, j in self.a_terms),
            "b": max(i + j for i, j in self.b_terms),
            "a_u": max(i for i, _ in self.a_terms),
            "b_u": max(i for i, _ in self.b_terms),
            "bezout_size": self.size,
            "entry_degree": self.entry_degree,
            "det_degree": self.det_degree,
        }


def random_residues(rng: random.Random, length: int) -> dict[str, int]:
    """Random residues modulo PRIME for every input of a chain."""
    return {name: rng.randrange(PRIME) for name in layout.input_names(length)}


def random_inputs(rng: random.Random, length: int) -> dict[str, Fraction]:
    """Random rational values for every input of a chain."""
    return {
        name: Fraction(rng.randint(-999, 999), rng.randint(1, 97))
        for name in layout.input_names(length)
    }


def _coefficient_kernel(chain: Chain, rng: random.Random) -> tuple[Kernel, list, list]:
    builder = Builder()
    system = derive(chain, IRRing(builder))
    names = layout.input_names(len(chain))
    terms_a, terms_b = system.a.as_dict(), system.b.as_dict()
    roots = list(terms_a.values()) + list(terms_b.values())
    nonzero_a: set[int] = set()
    nonzero_b: set[int] = set()
    for _ in range(ZERO_TEST_POINTS):
        out = evaluate_mod(builder, roots, random_residues(rng, len(chain)))
        nonzero_a |= {k for k, x in enumerate(out[: len(terms_a)]) if x != 0}
        nonzero_b |= {k for k, x in enumerate(out[len(terms_a) :]) if x != 0}
    kept_a = [e for k, e in enumerate(terms_a) if k in nonzero_a]
    kept_b = [e for k, e in enumerate(terms_b) if k in nonzero_b]
    outputs = tuple(("a", k, terms_a[e]) for k, e in enumerate(kept_a)) + tuple(
        ("b", k, terms_b[e]) for k, e in enumerate(kept_b)
    )
    inputs = tuple((n, "in", i) for i, n in enumerate(names))
    kernel = Kernel("coefficients", builder, inputs, outputs, ("in",), ("a", "b"))
    return kernel, kept_a, kept_b


def _input_poly(builder: Builder, prefix: str, terms: list) -> tuple[BiPoly, list]:
    inputs = [(f"{prefix}{k}", prefix, k) for k in range(len(terms))]
    poly = BiPoly.make(builder, {e: builder.input(n) for e, (n, _, _) in zip(terms, inputs)})
    return poly, inputs


def _bezout_kernel(a_terms: list, b_terms: list) -> tuple[Kernel, int, int]:
    builder = Builder()
    a, a_inputs = _input_poly(builder, "a", a_terms)
    b, b_inputs = _input_poly(builder, "b", b_terms)
    matrix = bezout_matrix(a.in_u(), b.in_u(), UniPoly(builder, ()))
    size = len(matrix)
    degree = max(entry.degree for row in matrix for entry in row)
    # R(v) is symmetric and many of its coefficients are structurally zero: only the upper
    # triangle's other coefficients are written, which is all the determinant reads (T: 66 of
    # 288 values; the stores of the rest were three quarters of the batched Bézout stage).
    outputs = []
    for i in range(size):
        for j in range(i, size):
            for k, node in enumerate(matrix[i][j].coeffs):
                if not builder.is_zero(node):
                    outputs.append(("r", (i * size + j) * (degree + 1) + k, node))
    kernel = Kernel(
        "bezout", builder, tuple(a_inputs + b_inputs), tuple(outputs), ("a", "b"), ("r",)
    )
    return kernel, size, degree


def _determinant_kernel(bezout: Kernel, size: int, degree: int) -> Kernel:
    builder = Builder()
    written = {index for _, index, _ in bezout.outputs}
    inputs = []
    rows: list[list[UniPoly]] = [[UniPoly(builder, ())] * size for _ in range(size)]
    for i in range(size):
        for j in range(i, size):
            coeffs = []
            for k in range(degree + 1):
                index = (i * size + j) * (degree + 1) + k
                if index not in written:
                    coeffs.append(builder.const(0))
                    continue
                name = f"r{i}_{j}_{k}"
                inputs.append((name, "r", index))
                coeffs.append(builder.input(name))
            rows[i][j] = rows[j][i] = UniPoly.make(builder, coeffs)
    det = determinant(rows, UniPoly(builder, ()))
    outputs = tuple(("det", k, c) for k, c in enumerate(det.coeffs))
    return Kernel("determinant", builder, tuple(inputs), outputs, ("r",), ("det",))


def _run_mod(kernel: Kernel, arrays: dict[str, list[int]]) -> dict[str, list[int]]:
    return kernel.evaluate(arrays, PRIME)


def _trim_determinant(chain: Chain, kernels: list[Kernel], rng: random.Random) -> Kernel:
    """Drops leading determinant coefficients that vanish for every geometry."""
    coefficients, bezout, det = kernels
    names = layout.input_names(len(chain))
    top = -1
    for _ in range(ZERO_TEST_POINTS):
        values = random_residues(rng, len(chain))
        arrays = _run_mod(coefficients, {"in": [values[n] for n in names]})
        arrays.update(_run_mod(bezout, arrays))
        out = _run_mod(det, arrays)["det"]
        top = max([top] + [k for k, x in enumerate(out) if x != 0])
    outputs = tuple(o for o in det.outputs if o[1] <= top)
    return Kernel(det.name, det.builder, det.inputs, outputs, det.input_arrays, det.output_arrays)


def compile_chain(chain: Chain) -> CompiledChain:
    """Derives and lowers one chain into its kernels.

    Args:
        chain: The chain to compile.

    Returns:
        The kernels with their array layouts and degrees.
    """
    rng = random.Random(f"specpoly:{chain}")
    coefficients, a_terms, b_terms = _coefficient_kernel(chain, rng)
    size = max(max(i for i, _ in a_terms), max(i for i, _ in b_terms))
    bezout = det = None
    det_degree = _degree_bound(a_terms, b_terms)
    # Entries of R(v) have degree at most deg_v(a) + deg_v(b).
    entry_degree = max(j for _, j in a_terms) + max(j for _, j in b_terms)
    if size <= EXPAND_MAX_SIZE:
        bezout, size, entry_degree = _bezout_kernel(a_terms, b_terms)
        det = _determinant_kernel(bezout, size, entry_degree)
        det = _trim_determinant(chain, [coefficients, bezout, det], rng)
        det_degree = len(det.outputs) - 1
    dense = None
    if coefficients.op_count().total > DENSE_THRESHOLD:
        dense = dense_coefficient_kernel(chain, a_terms, b_terms)
    return CompiledChain(
        dense=dense,
        chain=chain,
        coefficients=coefficients,
        bezout=bezout,
        determinant=det,
        a_terms=tuple(a_terms),
        b_terms=tuple(b_terms),
        size=size,
        entry_degree=entry_degree,
        det_degree=det_degree,
    )


def _degree_bound(a_terms: list, b_terms: list) -> int:
    """Bézout's bound deg a * deg b on the degree of the resultant in v."""
    return max(i + j for i, j in a_terms) * max(i + j for i, j in b_terms)
