"""IR kernels -> C++ statements -> Jinja2 templates -> files in generated/.

Rendering is deterministic: statements come in a fixed depth-first order from the outputs, names
derive from node indices, and no timestamps or host details are written.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import jinja2
import sympy

from . import layout
from .ir import Kernel
from .pipeline import CompiledChain
from .polyprogram import DenseKernel
from .printer import ScalarCxxPrinter
from .sqrt_approximant import DEFAULT_BINS, table

TEMPLATES = Path(__file__).resolve().parents[2] / "templates"
REGENERATE = "make generate  (or: .venv/bin/specpoly generate --chains <CHAINS> --out generated)"


@dataclass(frozen=True)
class KernelText:
    """A kernel printed as C++ statements, with its header metadata.

    `scratch` is the size of the caller-provided temporary array `t` (zero when the kernel keeps
    its temporaries in locals).
    """

    name: str
    input_arrays: tuple[str, ...]
    output_arrays: tuple[str, ...]
    statements: tuple[str, ...]
    scratch: int
    op_count: str
    flops: int


def emission_order(kernel: Kernel) -> list[int]:
    """Live nodes in depth-first post-order from the outputs, in output order.

    Each value is computed just before its first use. In creation order, the determinants
    computed many products long before the sums that read them: more temporaries were live than
    there are registers, and the compiled kernels spilled (T's determinant took 740 ns per AVX-512
    batch, 635 ns in this order; Sethi-Ullman ordering of the operands took 810). Operands precede
    their uses in any such order, and each statement is unchanged, so the kernels compute the
    same values bit for bit.
    """
    nodes = kernel.builder.nodes
    order: list[int] = []
    seen: set[int] = set()
    for _, _, root in kernel.outputs:
        stack = [(root, False)]
        while stack:
            x, expanded = stack.pop()
            if expanded:
                order.append(x)
                continue
            if x in seen:
                continue
            seen.add(x)
            stack.append((x, True))
            node = nodes[x]
            if node[0] in ("add", "mul"):
                stack.extend([(node[2], False), (node[1], False)])
            elif node[0] == "neg":
                stack.append((node[1], False))
    return order


def _print_kernel(kernel: Kernel, printer: ScalarCxxPrinter) -> KernelText:
    nodes = kernel.builder.nodes
    live = emission_order(kernel)
    symbols: dict[int, sympy.Expr] = {}
    statements: list[str] = []
    inputs = {name: (array, index) for name, array, index in kernel.inputs}
    for x in live:
        node = nodes[x]
        kind = node[0]
        if kind == "const":
            symbols[x] = sympy.Rational(node[1].numerator, node[1].denominator)
            continue
        if kind == "input":
            array, index = inputs[node[1]]
            symbols[x] = sympy.Symbol(f"{array}[{index}]")
            continue
        if kind == "neg":
            # Negations fold into the sums and products that use them.
            symbols[x] = -symbols[node[1]]
            continue
        lhs, rhs = symbols[node[1]], symbols[node[2]]
        expr = lhs + rhs if kind == "add" else lhs * rhs
        name = sympy.Symbol(f"t{x}")
        statements.append(f"const Scalar {name} = {printer.doprint(expr)};")
        symbols[x] = name
    for array, index, node in kernel.outputs:
        statements.append(f"{array}[{index}] = {printer.doprint(symbols[node])};")
    count = kernel.op_count()
    return KernelText(
        kernel.name,
        kernel.input_arrays,
        kernel.output_arrays,
        tuple(statements),
        0,
        str(count),
        count.total,
    )


def _dense_text(dense: DenseKernel) -> KernelText:
    return KernelText(
        "coefficients",
        ("in",),
        ("a", "b"),
        dense.statements,
        dense.scratch,
        dense.op_count,
        dense.flops,
    )


def environment() -> jinja2.Environment:
    """The template environment; undefined names are errors, not empty strings."""
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(TEMPLATES)),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        trim_blocks=True,
        lstrip_blocks=True,
    )


def render_chain(compiled: CompiledChain, env: jinja2.Environment) -> str:
    """The header of one chain's kernels."""
    printer = ScalarCxxPrinter()
    kernels = [
        _dense_text(compiled.dense)
        if compiled.dense and k is compiled.coefficients
        else _print_kernel(k, printer)
        for k in compiled.kernels
    ]
    return env.get_template("chain_kernels.hpp.j2").render(
        expand=compiled.bezout is not None,
        dense=compiled.dense is not None,
        scratch=max(k.scratch for k in kernels),
        chain=str(compiled.chain),
        length=len(compiled.chain),
        degrees=compiled.degrees(),
        a_terms=compiled.a_terms,
        b_terms=compiled.b_terms,
        size=compiled.size,
        entry_degree=compiled.entry_degree,
        det_degree=compiled.det_degree,
        input_count=len(compiled.coefficients.inputs),
        kernels=kernels,
        total_flops=sum(k.flops for k in kernels),
        regenerate=REGENERATE,
    )


def render_registry(chains: list[CompiledChain], env: jinja2.Environment) -> str:
    """The header that lists every generated chain for the runtime's dispatch table."""
    return env.get_template("registry.hpp.j2").render(
        chains=[str(c.chain) for c in chains],
        regenerate=REGENERATE,
        vertex_stride=layout.VERTEX_STRIDE,
        vertex_scalars=layout.VERTEX_SCALARS,
        sqrt_bins=table(DEFAULT_BINS),
    )


def chain_filename(chain: str) -> str:
    """File name of a chain's kernel header."""
    return f"chain_{chain}.hpp"


def write_all(chains: list[CompiledChain], out: Path) -> list[Path]:
    """Renders every chain plus the registry into `out`, replacing stale chain headers.

    Returns:
        The paths written.
    """
    env = environment()
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for compiled in chains:
        path = out / chain_filename(str(compiled.chain))
        path.write_text(render_chain(compiled, env))
        written.append(path)
    path = out / "registry.hpp"
    path.write_text(render_registry(chains, env))
    written.append(path)
    for stale in out.glob("chain_*.hpp"):
        if stale not in written:
            stale.unlink()
    return written
