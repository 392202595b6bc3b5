"""Polynomial-level straight-line programs, for systems too large to print term by term.

Each value is a whole bivariate polynomial of known total degree, stored densely (triangular
layout) in a scratch array; degree-0 values are plain scalars. The program is the sequence of
polynomial operations the derivation performs, value-numbered and constant-folded like the
scalar IR, and printed as calls to the dense helpers in `specpoly/dense_bipoly.hpp`. A degree-46
system then compiles in seconds instead of hours, at the price of keeping structural zeros
inside each dense array.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction

from . import layout
from .chain import Chain
from .derivation import derive


def dense_size(degree: int) -> int:
    """Coefficients of a dense bivariate polynomial of this total degree."""
    return (degree + 1) * (degree + 2) // 2


def dense_index(i: int, j: int, degree: int) -> int:
    """Position of the u^i v^j coefficient in the triangular layout used by dense_bipoly.hpp."""
    return i * (degree + 1) - i * (i - 1) // 2 + j


@dataclass
class Program:
    """Nodes: ("const", Fraction) | ("input", name) | ("u",) | ("v",) | (op, a, b) | ("neg", a)."""

    nodes: list[tuple] = field(default_factory=list)
    degrees: list[int] = field(default_factory=list)
    _index: dict[tuple, int] = field(default_factory=dict)

    def node(self, key: tuple, degree: int) -> int:
        """Interns a node (value numbering)."""
        found = self._index.get(key)
        if found is not None:
            return found
        self.nodes.append(key)
        self.degrees.append(degree)
        self._index[key] = len(self.nodes) - 1
        return len(self.nodes) - 1

    def const_of(self, x: int) -> Fraction | None:
        """The constant a node folds to, or None."""
        node = self.nodes[x]
        return node[1] if node[0] == "const" else None


class Poly:
    """A ring element of the derivation: one program node."""

    def __init__(self, program: Program, index: int) -> None:
        self.p = program
        self.i = index

    def _lift(self, other: Poly | int) -> Poly:
        if isinstance(other, Poly):
            return other
        return Poly(self.p, self.p.node(("const", Fraction(other)), 0))

    def _binary(self, op: str, other: Poly | int) -> Poly:
        p = self.p
        rhs = self._lift(other)
        x, y = self.i, rhs.i
        cx, cy = p.const_of(x), p.const_of(y)
        if cx is not None and cy is not None:
            value = {"add": cx + cy, "sub": cx - cy, "mul": cx * cy}[op]
            return Poly(p, p.node(("const", value), 0))
        if op == "mul":
            if cx == 0 or cy == 0:
                return Poly(p, p.node(("const", Fraction(0)), 0))
            if cx == 1:
                return rhs
            if cy == 1:
                return self
            degree = p.degrees[x] + p.degrees[y]
        else:
            if cy == 0:
                return self
            if cx == 0:
                return rhs if op == "add" else -rhs
            if op == "sub" and x == y:
                return Poly(p, p.node(("const", Fraction(0)), 0))
            degree = max(p.degrees[x], p.degrees[y])
        if op in ("add", "mul") and x > y:
            x, y = y, x
        return Poly(p, p.node((op, x, y), degree))

    def __add__(self, other: Poly | int) -> Poly:
        return self._binary("add", other)

    def __radd__(self, other: int) -> Poly:
        return self._lift(other)._binary("add", self)

    def __sub__(self, other: Poly | int) -> Poly:
        return self._binary("sub", other)

    def __rsub__(self, other: int) -> Poly:
        return self._lift(other)._binary("sub", self)

    def __mul__(self, other: Poly | int) -> Poly:
        return self._binary("mul", other)

    def __rmul__(self, other: int) -> Poly:
        return self._lift(other)._binary("mul", self)

    def __neg__(self) -> Poly:
        c = self.p.const_of(self.i)
        if c is not None:
            return Poly(self.p, self.p.node(("const", -c), 0))
        node = self.p.nodes[self.i]
        if node[0] == "neg":
            return Poly(self.p, node[1])
        return Poly(self.p, self.p.node(("neg", self.i), self.p.degrees[self.i]))


class ProgramRing:
    """The derivation's ring over program nodes."""

    def __init__(self, program: Program) -> None:
        self.program = program
        self.u = Poly(program, program.node(("u",), 1))
        self.v = Poly(program, program.node(("v",), 1))

    def input(self, name: str) -> Poly:
        """The scalar node of a named input."""
        return Poly(self.program, self.program.node(("input", name), 0))


@dataclass(frozen=True)
class DenseKernel:
    """The printed coefficients kernel of a large system."""

    statements: tuple[str, ...]
    scratch: int
    flops: int
    op_count: str


def _operands(node: tuple) -> tuple[int, ...]:
    """The nodes an operation reads (none for constants, inputs and the variables)."""
    if node[0] in ("add", "sub", "mul"):
        return node[1:3]
    return node[1:2] if node[0] == "neg" else ()


def _live(program: Program, roots: list[int]) -> list[int]:
    live: set[int] = set()
    stack = list(roots)
    while stack:
        x = stack.pop()
        if x in live:
            continue
        live.add(x)
        stack.extend(_operands(program.nodes[x]))
    return sorted(live)


def dense_coefficient_kernel(
    chain: Chain, a_terms: list[tuple[int, int]], b_terms: list[tuple[int, int]]
) -> DenseKernel:
    """Prints the coefficients kernel of a chain as dense polynomial operations.

    Args:
        chain: The chain.
        a_terms: Exponents of a's terms that are not identically zero, in output order.
        b_terms: Same for b.

    Returns:
        The statements (the body of `coefficients(in, a, b, t)`), scratch size and op count.
    """
    program = Program()
    system = derive(chain, ProgramRing(program))
    roots = [system.a.i, system.b.i]
    names = {n: k for k, n in enumerate(layout.input_names(len(chain)))}
    offsets: dict[int, int] = {}
    scratch = 0
    statements: list[str] = []
    muls = adds = 0
    order = _live(program, roots)
    # Temporaries are reused once their last reader has run: a value's block goes back to a free
    # list of its size (last in, first out, so the layout is deterministic). Without reuse TT
    # needs 18k scratch values per system, more than a core's L2 cache in SIMD lanes.
    last_use: dict[int, int] = {}
    for position, x in enumerate(order):
        for operand in _operands(program.nodes[x]):
            last_use[operand] = position
    for root in roots:
        last_use[root] = len(order)
    free: dict[int, list[int]] = {}

    def allocate(size: int) -> int:
        nonlocal scratch
        if free.get(size):
            return free[size].pop()
        scratch += size
        return scratch - size

    def release(position: int, x: int) -> None:
        for operand in dict.fromkeys(_operands(program.nodes[x])):
            if operand in offsets and last_use.get(operand) == position:
                size = dense_size(program.degrees[operand])
                free.setdefault(size, []).append(offsets[operand])

    def ref(x: int) -> str:
        node = program.nodes[x]
        if node[0] == "const":
            c = node[1]
            return (
                f"Scalar({c.numerator})"
                if c.denominator == 1
                else (f"(Scalar({c.numerator}) / Scalar({c.denominator}))")
            )
        if node[0] == "input":
            return f"in[{names[node[1]]}]"
        return f"s{x}" if program.degrees[x] == 0 else f"(t + {offsets[x]})"

    for position, x in enumerate(order):
        node = program.nodes[x]
        kind, degree = node[0], program.degrees[x]
        if kind in ("const", "input"):
            continue
        if kind in ("u", "v"):
            offsets[x] = allocate(dense_size(1))
            statements.append(f"dense::variable_{kind}(t + {offsets[x]});")
            continue
        if degree == 0:
            if kind == "neg":
                statements.append(f"const Scalar s{x} = -{ref(node[1])};")
            else:
                symbol = {"add": "+", "sub": "-", "mul": "*"}[kind]
                statements.append(f"const Scalar s{x} = {ref(node[1])} {symbol} {ref(node[2])};")
            muls += kind == "mul"
            adds += kind != "mul"
            release(position, x)
            continue
        # The output's block is taken while the operands still hold theirs: out never aliases
        # an operand, which the dense operations assume (__restrict).
        offsets[x] = allocate(dense_size(degree))
        out = f"t + {offsets[x]}"
        release(position, x)
        if kind == "neg":
            statements.append(f"dense::negate<{degree}>({ref(node[1])}, {out});")
            adds += dense_size(degree)
            continue
        x1, x2 = node[1], node[2]
        d1, d2 = program.degrees[x1], program.degrees[x2]
        if kind == "mul":
            if d1 == 0 or d2 == 0:
                scalar, poly, dp = (x1, x2, d2) if d1 == 0 else (x2, x1, d1)
                statements.append(f"dense::scale<{dp}>({ref(scalar)}, {ref(poly)}, {out});")
                muls += dense_size(dp)
            else:
                statements.append(f"dense::multiply<{d1}, {d2}>({ref(x1)}, {ref(x2)}, {out});")
                muls += dense_size(d1) * dense_size(d2)
                adds += dense_size(d1) * dense_size(d2)
            continue
        sign = "1" if kind == "add" else "-1"
        if d1 == 0 or d2 == 0:
            # A scalar plus a polynomial only touches the constant term.
            scalar, poly, dp = (x1, x2, d2) if d1 == 0 else (x2, x1, d1)
            first_is_poly = d1 != 0
            statements.append(
                f"dense::add_scalar<{dp}>({ref(poly)}, {ref(scalar)}, "
                f"Scalar({1 if first_is_poly else sign}), Scalar({sign if first_is_poly else 1}), "
                f"{out});"
            )
            adds += 1
        else:
            statements.append(
                f"dense::add<{d1}, {d2}>({ref(x1)}, {ref(x2)}, Scalar({sign}), {out});"
            )
            adds += dense_size(max(d1, d2))
    for name, root, terms in (("a", roots[0], a_terms), ("b", roots[1], b_terms)):
        degree = program.degrees[root]
        for k, (i, j) in enumerate(terms):
            statements.append(f"{name}[{k}] = {ref(root)}[{dense_index(i, j, degree)}];")
    return DenseKernel(
        tuple(statements), scratch, muls + adds, f"{muls} mul, {adds} add/sub (dense)"
    )
