"""IR kernels -> C++ statements -> Jinja2 templates -> files in generated/.

Rendering is deterministic: statement order is node-creation order, names derive from node
indices, and no timestamps or host details are written.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import jinja2
import sympy

from . import layout
from .ir import Kernel
from .pipeline import CompiledChain
from .printer import ScalarCxxPrinter

TEMPLATES = Path(__file__).resolve().parents[2] / "templates"
REGENERATE = "make generate  (or: .venv/bin/specpoly generate --chains <CHAINS> --out generated)"


# Kernels above this many statements keep their temporaries in a caller-provided scratch array and
# are split into parts: compile time then grows linearly instead of with the size of one function.
SPLIT_THRESHOLD = 20000
PART_SIZE = 4000


@dataclass(frozen=True)
class KernelText:
    """A kernel printed as C++ statements, with its header metadata.

    `parts` is empty for a kernel printed as one function with local temporaries; otherwise it
    holds the statement lists of the part functions, which the main function calls in order.
    """

    name: str
    input_arrays: tuple[str, ...]
    output_arrays: tuple[str, ...]
    statements: tuple[str, ...]
    parts: tuple[tuple[str, ...], ...]
    scratch: int
    op_count: str
    flops: int


def _print_kernel(kernel: Kernel, printer: ScalarCxxPrinter) -> KernelText:
    nodes = kernel.builder.nodes
    live = kernel.live_nodes()
    split = len(live) > SPLIT_THRESHOLD
    symbols: dict[int, sympy.Expr] = {}
    statements: list[str] = []
    inputs = {name: (array, index) for name, array, index in kernel.inputs}
    scratch = 0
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
        if split:
            name = sympy.Symbol(f"t[{scratch}]")
            statements.append(f"{name} = {printer.doprint(expr)};")
            scratch += 1
        else:
            name = sympy.Symbol(f"t{x}")
            statements.append(f"const Scalar {name} = {printer.doprint(expr)};")
        symbols[x] = name
    for array, index, node in kernel.outputs:
        statements.append(f"{array}[{index}] = {printer.doprint(symbols[node])};")
    parts: tuple[tuple[str, ...], ...] = ()
    if split:
        parts = tuple(
            tuple(statements[i : i + PART_SIZE]) for i in range(0, len(statements), PART_SIZE)
        )
        statements = []
    count = kernel.op_count()
    return KernelText(
        kernel.name,
        kernel.input_arrays,
        kernel.output_arrays,
        tuple(statements),
        parts,
        scratch,
        str(count),
        count.total,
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
    kernels = [_print_kernel(k, printer) for k in compiled.kernels]
    return env.get_template("chain_kernels.hpp.j2").render(
        expand=compiled.bezout is not None,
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
