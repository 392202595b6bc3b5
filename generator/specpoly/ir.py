"""Straight-line intermediate representation between the derivation and the C++ printer.

Values are integers indexing a node table. Every node is created through a :class:`Builder`, which
folds constants, removes structural zeros and numbers values (hash-consing), so identical
subexpressions share one node: that is the common-subexpression elimination of this toolchain, and
it keeps the derivation of long chains linear in the size of the coefficient arrays instead of
expanding them symbolically.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction

Node = tuple  # ("const", Fraction) | ("input", name) | ("add"|"mul", a, b) | ("neg", a)


@dataclass
class OpCount:
    """Arithmetic operations of a kernel, as printed in the generated file's header."""

    add: int = 0
    mul: int = 0
    neg: int = 0

    @property
    def total(self) -> int:
        """All floating-point operations."""
        return self.add + self.mul + self.neg

    def __str__(self) -> str:
        return f"{self.mul} mul, {self.add} add/sub, {self.neg} neg ({self.total} flops)"


@dataclass
class Builder:
    """Creates IR nodes with constant folding and value numbering."""

    nodes: list[Node] = field(default_factory=list)
    _index: dict[Node, int] = field(default_factory=dict)

    def _intern(self, node: Node) -> int:
        found = self._index.get(node)
        if found is not None:
            return found
        self.nodes.append(node)
        self._index[node] = len(self.nodes) - 1
        return len(self.nodes) - 1

    def const(self, value: int | Fraction) -> int:
        """Returns the node of an exact rational constant."""
        return self._intern(("const", Fraction(value)))

    def input(self, name: str) -> int:
        """Returns the node of a named kernel input."""
        return self._intern(("input", name))

    def value_of(self, x: int) -> Fraction | None:
        """The constant a node folds to, or None when it is not constant."""
        node = self.nodes[x]
        return node[1] if node[0] == "const" else None

    def is_zero(self, x: int) -> bool:
        """True when the node is the structural constant zero."""
        return self.value_of(x) == 0

    def add(self, x: int, y: int) -> int:
        """X + y."""
        cx, cy = self.value_of(x), self.value_of(y)
        if cx is not None and cy is not None:
            return self.const(cx + cy)
        if cx == 0:
            return y
        if cy == 0:
            return x
        if self.nodes[y][0] == "neg" and self.nodes[y][1] == x:
            return self.const(0)
        if self.nodes[x][0] == "neg" and self.nodes[x][1] == y:
            return self.const(0)
        return self._intern(("add", min(x, y), max(x, y)))

    def neg(self, x: int) -> int:
        """-x."""
        cx = self.value_of(x)
        if cx is not None:
            return self.const(-cx)
        node = self.nodes[x]
        if node[0] == "neg":
            return node[1]
        return self._intern(("neg", x))

    def sub(self, x: int, y: int) -> int:
        """X - y."""
        if x == y:
            return self.const(0)
        return self.add(x, self.neg(y))

    def mul(self, x: int, y: int) -> int:
        """X * y, with signs pulled out so that a*(-b) and -(a*b) share one node."""
        cx, cy = self.value_of(x), self.value_of(y)
        if cx is not None and cy is not None:
            return self.const(cx * cy)
        if cx == 0 or cy == 0:
            return self.const(0)
        if cx == 1:
            return y
        if cy == 1:
            return x
        if cx == -1:
            return self.neg(y)
        if cy == -1:
            return self.neg(x)
        sign = False
        if self.nodes[x][0] == "neg":
            x, sign = self.nodes[x][1], not sign
        if self.nodes[y][0] == "neg":
            y, sign = self.nodes[y][1], not sign
        product = self._intern(("mul", min(x, y), max(x, y)))
        return self.neg(product) if sign else product

    def sum(self, values: Iterable[int]) -> int:
        """Sum of many values; zero when empty."""
        total = self.const(0)
        for v in values:
            total = self.add(total, v)
        return total


@dataclass(frozen=True)
class Kernel:
    """A straight-line function from input arrays to output arrays.

    Attributes:
        name: The C++ function name.
        builder: Owner of the nodes.
        inputs: (input node name, array, index) for every input the kernel may read.
        outputs: (array, index, node) in the order they are written.
        input_arrays: Parameter names of the read-only arrays, in signature order.
        output_arrays: Parameter names of the written arrays, in signature order.
    """

    name: str
    builder: Builder
    inputs: tuple[tuple[str, str, int], ...]
    outputs: tuple[tuple[str, int, int], ...]
    input_arrays: tuple[str, ...]
    output_arrays: tuple[str, ...]

    def live_nodes(self) -> list[int]:
        """Node indices the outputs depend on, in creation (topological) order."""
        return live_nodes(self.builder, [node for _, _, node in self.outputs])

    def op_count(self) -> OpCount:
        """Operations left after dead-code elimination."""
        count = OpCount()
        for x in self.live_nodes():
            kind = self.builder.nodes[x][0]
            if kind == "add":
                count.add += 1
            elif kind == "mul":
                count.mul += 1
            elif kind == "neg":
                count.neg += 1
        return count

    def evaluate(self, arrays: Mapping[str, Sequence], modulus: int = 0) -> dict[str, list]:
        """Runs the kernel on concrete arrays (exact rationals or floats, or residues)."""
        values = {name: arrays[array][index] for name, array, index in self.inputs}
        results = evaluate(self.builder, [node for _, _, node in self.outputs], values, modulus)
        out: dict[str, list] = {}
        for (array, index, _), value in zip(self.outputs, results):
            column = out.setdefault(array, [])
            column.extend([0] * (index + 1 - len(column)))
            column[index] = value
        return out


def live_nodes(builder: Builder, roots: Sequence[int]) -> list[int]:
    """Nodes reachable from roots, in creation (topological) order."""
    live: set[int] = set()
    stack = list(roots)
    nodes = builder.nodes
    while stack:
        x = stack.pop()
        if x in live:
            continue
        live.add(x)
        node = nodes[x]
        if node[0] in ("add", "mul"):
            stack.extend(node[1:3])
        elif node[0] == "neg":
            stack.append(node[1])
    return sorted(live)


# A Mersenne prime: evaluation modulo it tests identical vanishing (Schwartz-Zippel) without the
# coefficient growth of exact rationals.
PRIME = 2**61 - 1


def evaluate(
    builder: Builder, outputs: Sequence[int], values: Mapping[str, object], modulus: int = 0
) -> list:
    """Evaluates nodes in the inputs' number type, or modulo `modulus` when it is non-zero.

    Exact rationals give ground truth; residues modulo a prime give a fast identically-zero test.
    """
    needed = live_nodes(builder, outputs)
    result: dict[int, object] = {}
    nodes = builder.nodes
    for x in needed:
        node = nodes[x]
        kind = node[0]
        if kind == "const":
            c = node[1]
            result[x] = (
                c.numerator % modulus * pow(c.denominator, -1, modulus) % modulus if modulus else c
            )
        elif kind == "input":
            result[x] = values[node[1]]
        elif kind == "add":
            result[x] = result[node[1]] + result[node[2]]
        elif kind == "mul":
            result[x] = result[node[1]] * result[node[2]]
        else:
            result[x] = -result[node[1]]
        if modulus and kind in ("add", "mul", "neg"):
            result[x] %= modulus
    return [result[x] for x in outputs]


def evaluate_mod(builder: Builder, outputs: Sequence[int], values: Mapping[str, int]) -> list[int]:
    """Evaluates nodes modulo PRIME; inputs are residues."""
    return evaluate(builder, outputs, values, PRIME)
