"""The piecewise rational approximant of sqrt(x) on [0, 1] (the supplement's Table 1).

sqrt(x) ~ (c0 + c1 x) / (d0 + d1 x) on each of six bins. It replaces the square root of a
refraction before the last vertex, with x = beta / mu; each bin gives its own polynomial system.
"""

from __future__ import annotations

import math

# (left edge, right edge, c0, c1, d0, d1)
BINS: tuple[tuple[float, float, float, float, float, float], ...] = (
    (0.000, 0.005, 1.06939e-1, 1.24883e2, 6.44864, 7.79412e2),
    (0.005, 0.020, 1.05021e-1, 3.12337e1, 3.20289, 9.78683e1),
    (0.020, 0.080, 1.30984e-1, 9.75997, 2.00015, 1.52961e1),
    (0.080, 0.200, 3.76068e-1, 8.89489, 3.19627, 8.11322),
    (0.200, 0.500, 4.56906e-1, 4.32322, 2.45619, 2.49402),
    (0.500, 1.000, 9.38873e-1, 4.10143, 3.41291, 1.62996),
)


def approximate(x: float) -> float:
    """The approximant at x in [0, 1]."""
    for lo, hi, c0, c1, d0, d1 in BINS:
        if lo <= x <= hi:
            return (c0 + c1 * x) / (d0 + d1 * x)
    raise ValueError(f"x = {x} is outside [0, 1]")


def max_error(bin_index: int, samples: int = 20001) -> float:
    """Largest |approximant - sqrt| over one bin, sampled densely including both edges."""
    lo, hi, c0, c1, d0, d1 = BINS[bin_index]
    worst = 0.0
    for k in range(samples):
        x = lo + (hi - lo) * k / (samples - 1)
        worst = max(worst, abs((c0 + c1 * x) / (d0 + d1 * x) - math.sqrt(x)))
    return worst


def fit_bin(lo: float, hi: float) -> tuple[float, float, float, float, float, float]:
    """(lo, hi, c0, c1, d0, d1) of a rational (c0 + c1 x) / (d0 + d1 x) for sqrt on [lo, hi].

    It interpolates sqrt at the three Chebyshev nodes of the bin (d0 = 1), which is close to the
    minimax fit for a function this smooth inside the bin.
    """
    nodes = [
        0.5 * (lo + hi) + 0.5 * (hi - lo) * math.cos((2 * k + 1) * math.pi / 6) for k in range(3)
    ]
    # c0 + c1 x - d1 x sqrt(x) = sqrt(x) at each node.
    rows = [[1.0, x, -x * math.sqrt(x)] for x in nodes]
    rhs = [math.sqrt(x) for x in nodes]
    c0, c1, d1 = _solve3(rows, rhs)
    return (lo, hi, c0, c1, 1.0, d1)


def _solve3(a: list[list[float]], b: list[float]) -> list[float]:
    """Gaussian elimination with partial pivoting for one 3x3 system."""
    m = [row[:] + [rhs] for row, rhs in zip(a, b)]
    for k in range(3):
        p = max(range(k, 3), key=lambda i: abs(m[i][k]))
        m[k], m[p] = m[p], m[k]
        for i in range(k + 1, 3):
            f = m[i][k] / m[k][k]
            m[i] = [x - f * y for x, y in zip(m[i], m[k])]
    x = [0.0, 0.0, 0.0]
    for i in (2, 1, 0):
        x[i] = (m[i][3] - sum(m[i][j] * x[j] for j in range(i + 1, 3))) / m[i][i]
    return x


# Bin partitions offered besides the supplement's six: coarser and finer, each edge a factor of
# about 4 (3 bins: 16) above the last, since sqrt's curvature grows towards 0.
EDGES = {
    3: (0.0, 0.02, 0.2, 1.0),
    12: (0.0, 0.0003, 0.001, 0.003, 0.008, 0.02, 0.045, 0.08, 0.14, 0.25, 0.4, 0.65, 1.0),
}


# The solver's default: twelve bins. The supplement's six lose about 3 TR paths in 1000 where the
# approximant's 1e-3 error lifts two nearby paths apart; twelve (errors near 1e-4) lose 2 in
# 3000, for 1.6x the time of TR (docs/accuracy.md, docs/tradeoff.md).
DEFAULT_BINS = 12


def table(bins: int) -> tuple[tuple[float, float, float, float, float, float], ...]:
    """The approximant table with this many bins: the supplement's for 6, fitted otherwise."""
    if bins == len(BINS):
        return BINS
    if bins not in EDGES:
        raise ValueError(f"sqrt_bins: {bins} is not one of {sorted([len(BINS), *EDGES])}")
    edges = EDGES[bins]
    return tuple(fit_bin(lo, hi) for lo, hi in zip(edges, edges[1:]))


def table_max_error(rows: tuple, samples: int = 4001) -> list[float]:
    """Largest |approximant - sqrt| per bin of a table, sampled densely including the edges."""
    out = []
    for lo, hi, c0, c1, d0, d1 in rows:
        worst = 0.0
        for k in range(samples):
            x = lo + (hi - lo) * k / (samples - 1)
            worst = max(worst, abs((c0 + c1 * x) / (d0 + d1 * x) - math.sqrt(x)))
        out.append(worst)
    return out


def runtime_table(bins: int) -> list[list[float]]:
    """The table the runtime takes as its sqrt_table option: empty for its generated default."""
    return [] if bins == DEFAULT_BINS else [list(row) for row in table(bins)]
