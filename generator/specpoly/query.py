"""Parsing and validation of `specpoly solve` queries.

Every problem is reported as one :class:`QueryError` whose message names the offending field, so
the CLI can print one line and exit non-zero instead of crashing or answering nothing.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .chain import Chain, ChainError
from .sqrt_approximant import DEFAULT_BINS
from .triangle_area import zero_area

SOLVERS = ("auto", "expand", "bisection", "qz")
PRECISIONS = ("double", "float")
# Larger magnitudes overflow the squared lengths and polynomial coefficients in double.
MAX_MAGNITUDE = 1e100
FIELDS = {
    "chain",
    "start",
    "end",
    "triangles",
    "eta",
    "solver",
    "precision",
    "newton_steps",
    "pieces",
    "iterations",
    "dent_steps",
    "truncation",
    "sqrt_bins",
}

# The runtime's Options defaults (runtime/include/specpoly/query.hpp); a test checks they agree.
DEFAULT_PIECES = 0  # 0: the solver picks (69 up to 16x16, else 133; 37 with the approximant)
DEFAULT_ITERATIONS = 3
DEFAULT_DENT_STEPS = 3
DEFAULT_TRUNCATION = 1e-9
# Bins of the square-root approximant (sqrt_approximant.table); the generated default is twelve.
DEFAULT_SQRT_BINS = DEFAULT_BINS


SQRT_BIN_CHOICES = (3, 6, 12)


class QueryError(ValueError):
    """A query that cannot be solved, with a message naming the field."""


@dataclass
class Query:
    """A validated query."""

    chain: str
    start: np.ndarray
    end: np.ndarray
    triangles: np.ndarray  # (k, 2, 3, 3): [positions | normals][corner][xyz]
    eta: np.ndarray
    solver: str = "auto"
    precision: str = "double"
    newton_steps: int = -1
    pieces: int = DEFAULT_PIECES
    iterations: int = DEFAULT_ITERATIONS
    dent_steps: int = DEFAULT_DENT_STEPS
    truncation: float = DEFAULT_TRUNCATION
    sqrt_bins: int = DEFAULT_SQRT_BINS
    extra: dict[str, Any] = field(default_factory=dict)


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise QueryError(f"{where}: expected a number, got {json.dumps(value)[:40]}")
    if not math.isfinite(value):
        raise QueryError(f"{where}: must be finite, got {value}")
    if abs(value) > MAX_MAGNITUDE:
        raise QueryError(f"{where}: magnitude {abs(value):.3g} is above {MAX_MAGNITUDE:g}")
    return float(value)


def _vector(value: Any, where: str) -> np.ndarray:
    if not isinstance(value, list) or len(value) != 3:
        raise QueryError(f"{where}: expected a list of 3 numbers")
    return np.array([_number(x, f"{where}[{i}]") for i, x in enumerate(value)])


def _triangle(value: Any, where: str) -> np.ndarray:
    if not isinstance(value, dict):
        raise QueryError(f"{where}: expected an object with 'p' and 'n'")
    for key in value:
        if key not in ("p", "n"):
            raise QueryError(f"{where}: unknown field '{key}'")
    rows = []
    for key in ("p", "n"):
        if key not in value:
            raise QueryError(f"{where}.{key}: missing")
        corners = value[key]
        if not isinstance(corners, list) or len(corners) != 3:
            raise QueryError(f"{where}.{key}: expected 3 vectors of 3 numbers")
        rows.append(np.stack([_vector(c, f"{where}.{key}[{i}]") for i, c in enumerate(corners)]))
    p, n = rows
    if zero_area(p):
        raise QueryError(f"{where}.p: zero-area (degenerate) triangle")
    for i in range(3):
        if not np.any(n[i]):
            raise QueryError(f"{where}.n[{i}]: zero normal")
    return np.stack([p, n])


def parse_query(data: Any, available: list[str], where: str = "query") -> Query:
    """Validates one query object.

    Args:
        data: The decoded JSON object.
        available: Chains that have generated kernels.
        where: Prefix for error messages (e.g. ``query[3]``).

    Returns:
        The validated query.

    Raises:
        QueryError: naming the first offending field.
    """
    if not isinstance(data, dict):
        raise QueryError(f"{where}: expected a JSON object")
    for key in data:
        if key not in FIELDS:
            raise QueryError(f"{where}.{key}: unknown field")
    if "chain" not in data:
        raise QueryError(f"{where}.chain: missing")
    try:
        chain = Chain.parse(data["chain"])
    except ChainError as error:
        raise QueryError(f"{where}.{error}") from None
    if str(chain) not in available:
        raise QueryError(
            f"{where}.chain: '{chain}' has no generated kernel; "
            f"generate it with: specpoly generate --chains {chain}"
        )
    for key in ("start", "end", "triangles"):
        if key not in data:
            raise QueryError(f"{where}.{key}: missing")
    start = _vector(data["start"], f"{where}.start")
    end = _vector(data["end"], f"{where}.end")
    if np.array_equal(start, end):
        raise QueryError(f"{where}.end: equals start")
    triangles = data["triangles"]
    if not isinstance(triangles, list):
        raise QueryError(f"{where}.triangles: expected a list")
    if len(triangles) != len(chain):
        raise QueryError(
            f"{where}.triangles: chain {chain} needs {len(chain)} triangle(s), got {len(triangles)}"
        )
    tris = np.stack([_triangle(t, f"{where}.triangles[{i}]") for i, t in enumerate(triangles)])
    needs_eta = "T" in str(chain)
    if "eta" not in data:
        if needs_eta:
            raise QueryError(f"{where}.eta: missing (one index ratio per chain letter)")
        eta_values = [1.0] * len(chain)
    else:
        eta_values = data["eta"]
        if not isinstance(eta_values, list) or len(eta_values) != len(chain):
            raise QueryError(f"{where}.eta: expected a list of {len(chain)} number(s)")
        eta_values = [_number(x, f"{where}.eta[{i}]") for i, x in enumerate(eta_values)]
        for i, x in enumerate(eta_values):
            if x <= 0:
                raise QueryError(f"{where}.eta[{i}]: must be > 0, got {x}")
    solver = data.get("solver", "auto")
    if solver not in SOLVERS:
        raise QueryError(f"{where}.solver: unknown solver {solver!r} (expected one of {SOLVERS})")
    precision = data.get("precision", "double")
    if precision not in PRECISIONS:
        raise QueryError(
            f"{where}.precision: unknown precision {precision!r} (expected float or double)"
        )
    steps = _integer(data.get("newton_steps", -1), f"{where}.newton_steps", -1, 50)
    pieces = _integer(data.get("pieces", DEFAULT_PIECES), f"{where}.pieces", 0, 100000)
    iterations = _integer(data.get("iterations", DEFAULT_ITERATIONS), f"{where}.iterations", 0, 60)
    dent_steps = _integer(data.get("dent_steps", DEFAULT_DENT_STEPS), f"{where}.dent_steps", 0, 60)
    truncation = _number(data.get("truncation", DEFAULT_TRUNCATION), f"{where}.truncation")
    if not 0 <= truncation < 1:
        raise QueryError(f"{where}.truncation: expected a value in [0, 1), got {truncation}")
    sqrt_bins = data.get("sqrt_bins", DEFAULT_SQRT_BINS)
    if sqrt_bins not in SQRT_BIN_CHOICES or isinstance(sqrt_bins, bool):
        raise QueryError(
            f"{where}.sqrt_bins: expected one of {SQRT_BIN_CHOICES}, got {sqrt_bins!r}"
        )
    return Query(
        str(chain),
        start,
        end,
        tris,
        np.array(eta_values),
        solver,
        precision,
        steps,
        pieces,
        iterations,
        dent_steps,
        truncation,
        sqrt_bins,
    )


def _integer(value: Any, where: str, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise QueryError(f"{where}: expected an integer in [{max(lo, 0)}, {hi}]")
    return value


def load_queries(text: str, source: str, available: list[str]) -> tuple[list[Query], bool]:
    """Decodes a query file: one object, or a non-empty list of objects.

    Returns:
        The queries and whether the input was a list.
    """
    try:
        data = json.loads(text)
    except json.JSONDecodeError as error:
        raise QueryError(
            f"{source}: malformed JSON at line {error.lineno} column {error.colno}: {error.msg}"
        ) from None
    if isinstance(data, list):
        if not data:
            raise QueryError(f"{source}: empty list of queries")
        return [parse_query(q, available, f"query[{i}]") for i, q in enumerate(data)], True
    return [parse_query(data, available)], False


def load_jsonl(text: str, source: str, available: list[str]) -> tuple[list[Query], list[str]]:
    """Decodes a JSONL query file: one query object per line; blank lines are skipped.

    Returns:
        The queries, and where each one came from (``FILE:LINE``) for later messages.

    Raises:
        QueryError: naming the file and line, e.g. ``q.jsonl:3: query.start: missing``.
    """
    queries, labels = [], []
    for number, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        label = f"{source}:{number}"
        try:
            data = json.loads(line)
        except json.JSONDecodeError as error:
            raise QueryError(
                f"{label}: malformed JSON at column {error.colno}: {error.msg}"
            ) from None
        queries.append(parse_query(data, available, f"{label}: query"))
        labels.append(label)
    if not queries:
        raise QueryError(f"{source}: no queries (expected one JSON object per line)")
    return queries, labels
