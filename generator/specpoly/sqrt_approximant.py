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
