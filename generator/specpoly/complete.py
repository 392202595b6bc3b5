"""Complete path sets of single-vertex tuples from exact SymPy resultants.

Ground truth for recall that counts every path, not only the planted one: the exact system at
the tuple's own (float, hence rational) inputs, the exact real roots of its resultant in v, the
common root u of a(., v) and b(., v) to 50 digits (mpmath), and the independent physics check
on the resulting point. Nothing of the runtime is used.
"""

from __future__ import annotations

import mpmath
import numpy as np
import sympy

from .chain import Chain
from .exact import U, V, exact_roots, exact_system
from .forward import PlantedCase
from .physics import check_case
from .verify import case_inputs

# Digits of the mpmath root polish; a path is exact to far below the tolerances it is used at.
DIGITS = 50
# The triangle's u, v range is widened by this much to keep roots on edges; the physics check
# (inside tolerance) then decides.
EDGE = 1e-9


def _polish(a: sympy.Poly, b: sympy.Poly, u: mpmath.mpf, v: mpmath.mpf) -> tuple:
    """Newton on (a, b) at DIGITS digits from (u, v); returns (u, v, residual)."""
    fa = sympy.lambdify((U, V), a.as_expr(), "mpmath")
    fb = sympy.lambdify((U, V), b.as_expr(), "mpmath")
    ja = [sympy.lambdify((U, V), sympy.diff(a.as_expr(), x), "mpmath") for x in (U, V)]
    jb = [sympy.lambdify((U, V), sympy.diff(b.as_expr(), x), "mpmath") for x in (U, V)]
    for _ in range(60):
        f = mpmath.matrix([fa(u, v), fb(u, v)])
        j = mpmath.matrix([[ja[0](u, v), ja[1](u, v)], [jb[0](u, v), jb[1](u, v)]])
        try:
            step = mpmath.lu_solve(j, f)
        except ZeroDivisionError:
            break
        u, v = u - step[0], v - step[1]
        if abs(step[0]) + abs(step[1]) < mpmath.mpf(10) ** (-DIGITS + 5):
            break
    return u, v, abs(fa(u, v)) + abs(fb(u, v))


def _mp(coefficients: list) -> list:
    return [mpmath.mpf(int(c.p)) / int(c.q) for c in coefficients]


def complete_paths(case: PlantedCase) -> list[list[np.ndarray]]:
    """Every valid path of a single-vertex planted case, each as its list of vertex positions."""
    chain = Chain(case.chain)
    assert len(chain) == 1, "complete path sets are for single-vertex chains"
    values = case_inputs(case, exact=False)
    system = exact_system(chain, values)
    paths: list[list[np.ndarray]] = []
    with mpmath.workdps(DIGITS):
        for root in exact_roots(system.det, 0, 1, sympy.Rational(1, 10**30)):
            v = sympy.Rational(root.numerator, root.denominator)
            au = sympy.Poly(system.a.as_expr().subs(V, v), U)
            bu = sympy.Poly(system.b.as_expr().subs(V, v), U)
            if au.is_zero or au.degree() < 1:
                continue
            # The common root: a's real roots ranked by |b| there, the best polished on (a, b).
            ca, cb = _mp(au.all_coeffs()), _mp(bu.all_coeffs())
            candidates = [
                mpmath.re(r)
                for r in mpmath.polyroots(ca, maxsteps=200, extraprec=200)
                if abs(mpmath.im(r)) < 1e-20
            ]
            if not candidates:
                continue
            best = min(candidates, key=lambda r: abs(mpmath.polyval(cb, r)))
            u, w, _ = _polish(system.a, system.b, best, mpmath.mpf(v.p) / v.q)
            uf, wf = float(u), float(w)
            if not (uf > -EDGE and wf > -EDGE and uf + wf < 1 + EDGE):
                continue
            p = case.triangles[0][0]
            x = (1 - uf - wf) * p[0] + uf * p[1] + wf * p[2]
            ok, _ = check_case(case, [x], 1e-9, 1e-12, 1e-9)
            if ok and not any(matches([x], q, 1e-9) for q in paths):
                paths.append([x])
    return paths


def matches(got: list[np.ndarray], want: list[np.ndarray], tolerance: float) -> bool:
    """Whether two paths have the same vertices to within tolerance."""
    return len(got) == len(want) and all(
        np.linalg.norm(np.asarray(g) - np.asarray(w)) < tolerance for g, w in zip(got, want)
    )
