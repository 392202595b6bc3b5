"""`make demo` until scenes exist: built-in example queries solved and printed."""

from __future__ import annotations

from rich.console import Console
from rich.table import Table

from . import runtime
from .query import parse_query
from .solve import solve

EXAMPLES = [
    (
        "two curved mirrors: a two-bounce path, found by bisection on a 15x15 Bezout matrix",
        {
            "chain": "RR",
            "start": [-1.37, -1.77, 1.66],
            "end": [-2.1, 0.94, -0.84],
            "triangles": [
                {
                    "p": [[-0.48, -0.4, 0.63], [-0.82, 0.2, 0.46], [-0.62, -0.89, -0.45]],
                    "n": [[-1.02, -0.27, 0.27], [-0.64, -0.36, 0.26], [-0.93, -0.34, 0.22]],
                },
                {
                    "p": [[-1.65, 0.02, 0.54], [-1.99, -0.18, -0.2], [-2.15, 0.8, -0.25]],
                    "n": [[-0.95, -0.55, 0.84], [-0.85, -0.13, 0.71], [-1.3, -0.59, 0.82]],
                },
            ],
        },
    ),
    (
        "flat mirror: one path, mirror image of the start",
        {
            "chain": "R",
            "start": [-0.3, 1.0, 0.0],
            "end": [0.4, 0.5, 0.1],
            "triangles": [
                {"p": [[-1, 0, -1], [1, 0, -1], [0, 0, 1]], "n": [[0, 1, 0], [0, 1, 0], [0, 1, 0]]}
            ],
        },
    ),
    (
        "concave mirror: converging vertex normals give three paths",
        {
            "chain": "R",
            "start": [-0.02, 0.1, -0.43],
            "end": [0.45, 1.22, -0.32],
            "triangles": [
                {
                    "p": [[-1, 0, -1], [1, 0, -1], [0, 0, 1]],
                    "n": [[2.5, 1, 1.25], [-2.5, 1, 1.25], [0, 1, -2.5]],
                }
            ],
        },
    ),
    (
        "glass surface, eta 1.5: light enters from the front",
        {
            "chain": "T",
            "start": [0.2, 1.0, 0.3],
            "end": [-0.5, -1.0, -0.2],
            "eta": [1.5],
            "triangles": [
                {
                    "p": [[-1, 0, -1], [0, 0, 1], [1, 0, -1]],
                    "n": [[0.1, -1, 0], [0, -1, 0.1], [-0.1, -1, 0]],
                }
            ],
        },
    ),
    (
        "water ripple, eta 1.33, seen from below (light leaves the denser side)",
        {
            "chain": "T",
            "start": [0.1, -1.0, 0.0],
            "end": [0.3, 1.5, 0.4],
            "eta": [1.33],
            "triangles": [
                {
                    "p": [[-1, 0, -1], [1, 0, -1], [0, 0, 1]],
                    "n": [[0.2, 1, 0.1], [-0.2, 1, 0.1], [0, 1, -0.2]],
                }
            ],
        },
    ),
]


def run_demo(console: Console) -> None:
    """Solves and prints every example."""
    available = runtime.load().generated_chains()
    for title, data in EXAMPLES:
        answer = solve(parse_query(data, available))
        stats = answer["stats"]
        table = Table(title=f"{data['chain']}: {title}", title_justify="left")
        for column in ("path", "position", "uv", "residual"):
            table.add_column(column)
        for i, path in enumerate(answer["paths"]):
            for k, vertex in enumerate(path["vertices"]):
                table.add_row(
                    str(i) if k == 0 else "",
                    "(" + ", ".join(f"{x:+.6f}" for x in vertex["position"]) + ")",
                    "(" + ", ".join(f"{x:.6f}" for x in vertex["uv"]) + ")",
                    f"{path['residual']:.1e}" if k == 0 else "",
                )
        console.print(table)
        console.print(
            f"  {len(answer['paths'])} path(s); solver {stats['solver']}, "
            f"Bézout {stats['bezout_size']}x{stats['bezout_size']}"
            f"{' (reduced degree)' if stats['reduced_degree'] else ''}, "
            f"{stats['v_roots']} root(s) of det R(v), {stats['candidates']} candidate(s), "
            f"{stats['seconds'] * 1e6:.0f} µs including Python\n"
        )
