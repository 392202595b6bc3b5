"""`specpoly generate`: compile chains and write their kernels, with timing and code size."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from rich.console import Console
from rich.progress import Progress

from .chain import Chain
from .emit import write_all
from .pipeline import CompiledChain, compile_chain

DEFAULT_CHAINS = ("R", "T", "RR", "RT", "TR", "TT", "RRR")


@dataclass
class GenerateReport:
    """What one chain cost to generate and how large its code is."""

    chain: str
    seconds: float
    flops: int
    bytes: int


def generate(
    chains: list[Chain], out: Path, console: Console | None = None
) -> list[GenerateReport]:
    """Compiles chains and writes kernels plus the registry into `out`.

    Args:
        chains: Chains to generate; the registry lists exactly these.
        out: Output folder (normally generated/).
        console: Where progress goes; None for silence.

    Returns:
        One report per chain.
    """
    compiled: list[CompiledChain] = []
    seconds: list[float] = []
    with Progress(console=console, disable=console is None, transient=True) as progress:
        task = progress.add_task("deriving", total=len(chains))
        for chain in chains:
            progress.update(task, description=f"deriving {chain}")
            begin = time.perf_counter()
            compiled.append(compile_chain(chain))
            seconds.append(time.perf_counter() - begin)
            progress.advance(task)
    paths = write_all(compiled, out)
    reports = []
    for c, s, path in zip(compiled, seconds, paths):
        flops = sum(k.op_count().total for k in c.kernels)
        reports.append(GenerateReport(str(c.chain), s, flops, path.stat().st_size))
    return reports
