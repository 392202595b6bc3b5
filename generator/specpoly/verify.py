"""`specpoly verify`: generated kernels, through the runtime, against exact SymPy evaluation.

For random planted geometry rounded to dyadic rationals (exact in float and double alike), it
compares the coefficients of a and b, the Bézout entries and the determinant coefficients with
the exact values, the system degrees with the generated ones, and the runtime's roots of det R(v)
on [0, 1] with exact real-root isolation.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
import sympy

from . import layout, runtime
from .chain import Chain
from .exact import U, V, exact_bezout_at, exact_polynomials, exact_roots, exact_system
from .forward import PlantedCase, plant_chain, plant_many
from .sqrt_approximant import BINS

# Pass criteria per precision. Coefficient errors are relative to the largest exact coefficient;
# the determinant is a cancelling sum of minor products, so its bound is wider. A runtime root
# matches an exact root r within base + 10 * e * cond(r), where e is that sample's measured
# determinant error and cond(r) = max|c| * sum |r|^i / |p'(r)|: the first-order forward error
# of a root under coefficient perturbations of size e * max|c|.
THRESHOLDS = {
    "double": {
        "a": 1e-13,
        "b": 1e-13,
        "bezout": 1e-13,
        "det": 1e-9,
        "root_base": 1e-9,
        "recall": 1.0,
        "precision": 1.0,
    },
    "float": {
        "a": 1e-5,
        "b": 1e-5,
        "bezout": 1e-5,
        "det": 1e-1,
        "root_base": 1e-5,
        "recall": 0.9,
        "precision": 0.9,
    },
}
DYADIC = 2**10


@dataclass
class VerifyReport:
    """Errors and root statistics of one chain in one precision."""

    chain: str
    precision: str
    samples: int
    errors: dict[str, float] = field(default_factory=dict)
    exact_roots: int = 0
    found_roots: int = 0
    matched_exact: int = 0
    matched_found: int = 0
    degree_mismatches: list[str] = field(default_factory=list)

    @property
    def recall(self) -> float:
        """Exact roots the runtime found."""
        return self.matched_exact / self.exact_roots if self.exact_roots else 1.0

    @property
    def root_precision(self) -> float:
        """Runtime roots that are exact roots."""
        return self.matched_found / self.found_roots if self.found_roots else 1.0

    def passed(self) -> bool:
        """True when every figure meets the precision's threshold."""
        limits = THRESHOLDS[self.precision]
        return (
            not self.degree_mismatches
            and all(e <= limits[name] for name, e in self.errors.items())
            and self.recall >= limits["recall"]
            and self.root_precision >= limits["precision"]
        )


def _dyadic(x: float) -> Fraction:
    return Fraction(round(x * DYADIC), DYADIC)


def case_inputs(case: PlantedCase, exact: bool = True) -> dict[str, Fraction]:
    """The kernel inputs of a planted case, rounded to dyadic rationals when `exact`.

    Rounding moves the planted path off the system's roots; diagnostics that look for the planted
    path pass exact=False to keep the floats (as Fractions, which convert back exactly). The
    square-root approximant's inputs take the middle bin's coefficients and the bound mu as
    the runtime computes it; kernels that have no such refraction never read them.
    """
    values = dict(zip(layout.vector_names("start"), case.start))
    values.update(zip(layout.vector_names("end"), case.end))
    axis = np.cross(case.triangles[-1][1].sum(axis=0), case.end - case.start)
    values.update(zip(layout.vector_names("axis"), axis / np.linalg.norm(axis)))
    points = [case.start, *case.positions]
    _, _, c0, c1, d0, d1 = BINS[3]
    for i, (p, n) in enumerate(case.triangles):
        for corner in range(3):
            values.update(zip(layout.vector_names(f"p{i}{corner}"), p[corner]))
            values.update(zip(layout.vector_names(f"n{i}{corner}"), n[corner]))
        g = np.cross(p[1] - p[0], p[2] - p[0])
        front = np.dot(g, points[i] - p[0]) >= 0
        ratio = case.eta[i] if front else 1.0 / case.eta[i]
        mu = max(np.dot(q - case.start, q - case.start) for q in p) * max(np.dot(m, m) for m in n)
        scalars = {
            "eta": ratio,
            "inv_eta": 1 / ratio,
            "sigma": -1.0 if front else 1.0,
            "mu": mu,
            "smu": np.sqrt(mu),
            "c0": c0,
            "c1": c1,
            "d0": d0,
            "d1": d1,
        }
        for name in layout.VERTEX_SCALARS:
            values[layout.scalar_name(name, i)] = scalars[name]
    if not exact:
        return {name: Fraction(float(x)) for name, x in values.items()}
    return {name: _dyadic(x) for name, x in values.items()}


def sample_inputs(chain: Chain, seed: int, count: int) -> list[dict[str, Fraction]]:
    """Kernel inputs from planted cases of a chain, rounded to dyadic rationals."""
    if len(chain) == 1:
        cases = plant_many(seed, str(chain), count)
    else:
        rng = np.random.default_rng(seed)
        cases = [plant_chain(rng, str(chain)) for _ in range(count)]
    return [case_inputs(case) for case in cases]


def _relative(generated: np.ndarray, exact: np.ndarray) -> float:
    scale = float(np.max(np.abs(exact))) if exact.size else 0.0
    if scale == 0:
        return float(np.max(np.abs(generated))) if generated.size else 0.0
    return float(np.max(np.abs(generated - exact)) / scale)


# Where the Bézout matrix of chains solved by bisection is checked: R(v) is assembled by the
# runtime at each v, so it is compared with the exact Cayley matrix at these rational v.
BEZOUT_POINTS = (Fraction(1, 7), Fraction(1, 2), Fraction(6, 7))


def _bezout_term_sizes(a: sympy.Poly, b: sympy.Poly, v: Fraction, n: int) -> np.ndarray:
    """Sizes of the R(v) entries: the CZG sums on |coefficients| at v, |p|_i = sum_j |p_ij| v^j."""

    def sizes(poly: sympy.Poly) -> np.ndarray:
        out = np.zeros(n + 2)
        for (i, j), c in poly.terms():
            out[i] += abs(float(c)) * float(v) ** j
        return out

    sa, sb = sizes(a), sizes(b)
    size = np.zeros((n, n))
    for i in range(n):
        for j in range(n):
            lo, hi = min(i, j), max(i, j)
            size[i, j] = sum(
                sa[lo - k] * sb[hi + 1 + k] + sb[lo - k] * sa[hi + 1 + k]
                for k in range(min(lo, n - 1 - hi) + 1)
            )
    return size


def _verify_coefficients(
    chain: Chain,
    points: list[dict[str, Fraction]],
    rows: np.ndarray,
    out: dict,
    info: dict,
    report: VerifyReport,
) -> VerifyReport:
    """Coefficients, degrees and R(v) at rational v, for chains solved by bisection."""
    rt = runtime.load()
    errors: dict[str, list[float]] = {"a": [], "b": [], "bezout": []}
    for k, values in enumerate(points):
        a, b = exact_polynomials(chain, values)
        generated = rt.bezout_at(
            str(chain), rows[k : k + 1], [float(v) for v in BEZOUT_POINTS], report.precision
        )
        for p, v in enumerate(BEZOUT_POINTS):
            truth = np.array(exact_bezout_at(a, b, v).tolist(), dtype=float)
            if truth.shape != generated["matrices"][0, p].shape:
                report.degree_mismatches.append(f"sample {k}: Bezout size {truth.shape}")
                continue
            # Entries cancel (a_i b_j - b_i a_j summed), so the largest exact entry understates
            # the scale of their rounding: errors are relative to the largest product size,
            # the same construction on |coefficients| (as a and b are relative to their largest
            # coefficient).
            size = _bezout_term_sizes(a, b, v, truth.shape[0])
            errors["bezout"].append(
                float(np.max(np.abs(generated["matrices"][0, p] - truth)) / np.max(size))
            )
        for name, poly, terms in (("a", a, info["a_terms"]), ("b", b, info["b_terms"])):
            truth = np.array([float(poly.coeff_monomial(U**i * V**j)) for i, j in terms])
            errors[name].append(_relative(out[name][k], truth))
            if poly.total_degree() != max(i + j for i, j in terms):
                report.degree_mismatches.append(f"sample {k}: {name} degree")
            if len(terms) != len(poly.terms()):
                report.degree_mismatches.append(f"sample {k}: {name} has terms not generated")
    report.errors = {name: max(values) for name, values in errors.items()}
    return report


def _condition(c: np.ndarray, r: float) -> float:
    """max|c| sum |r|^i / |p'(r)|: how far a root moves per unit relative coefficient error."""
    powers = np.abs(r) ** np.arange(len(c))
    slope = abs(float(np.sum(np.arange(1, len(c)) * c[1:] * r ** np.arange(len(c) - 1))))
    size = float(np.max(np.abs(c))) * float(np.sum(powers))
    return size / slope if slope > 0 else float("inf")


def verify_chain(chain: Chain, samples: int, precision: str, seed: int = 7) -> VerifyReport:
    """Checks one chain's kernels and root finding in one precision.

    Args:
        chain: The chain (must have generated kernels).
        samples: Number of random input points.
        precision: "double" or "float".
        seed: Seed of the planted geometry.

    Returns:
        The report.
    """
    rt = runtime.load()
    info = rt.chain_info(str(chain))
    names = layout.input_names(len(chain))
    points = sample_inputs(chain, seed, samples)
    rows = np.array([[float(p[n]) for n in names] for p in points])
    out = rt.evaluate_kernels(str(chain), rows, precision)
    limits = THRESHOLDS[precision]
    report = VerifyReport(str(chain), precision, samples)
    size, entry = info["size"], info["entry_degree"]
    errors: dict[str, list[float]] = {"a": [], "b": [], "bezout": [], "det": []}
    base = limits["root_base"]
    if not rt.has_expand(str(chain)):
        return _verify_coefficients(chain, points, rows, out, info, report)
    for k, values in enumerate(points):
        exact = exact_system(chain, values)
        degrees = {
            "a": exact.a.total_degree(),
            "b": exact.b.total_degree(),
            "a_u": exact.a.degree(U),
            "b_u": exact.b.degree(U),
        }
        generated = {
            "a": max(i + j for i, j in info["a_terms"]),
            "b": max(i + j for i, j in info["b_terms"]),
            "a_u": max(i for i, _ in info["a_terms"]),
            "b_u": max(i for i, _ in info["b_terms"]),
        }
        for key, value in degrees.items():
            if value != generated[key]:
                report.degree_mismatches.append(f"sample {k}: {key} {generated[key]} != {value}")
        for name, poly, terms in (("a", exact.a, info["a_terms"]), ("b", exact.b, info["b_terms"])):
            truth = np.array([float(poly.coeff_monomial(U**i * V**j)) for i, j in terms])
            errors[name].append(_relative(out[name][k], truth))
            if len(terms) != len(poly.terms()):
                report.degree_mismatches.append(f"sample {k}: {name} has terms not generated")
        truth_r = np.zeros(size * size * (entry + 1))
        for i in range(size):
            for j in range(size):
                for (d,), c in exact.bezout[i, j].as_poly(V).terms() if exact.bezout[i, j] else []:
                    truth_r[(i * size + j) * (entry + 1) + d] = float(c)
        errors["bezout"].append(_relative(out["r"][k], truth_r))
        truth_det = np.zeros(max(len(out["det"][k]), exact.det.degree() + 1))
        for (d,), c in exact.det.terms():
            truth_det[d] = float(c)
        gen_det = np.zeros_like(truth_det)
        gen_det[: len(out["det"][k])] = out["det"][k]
        errors["det"].append(_relative(gen_det, truth_det))
        # Roots within the tolerance of an end of [0, 1] may legitimately fall either side.
        nearby = [
            float(r) for r in exact_roots(exact.det, Fraction(-1), Fraction(2), Fraction(1, 10**14))
        ]
        tolerance = {r: base + 10 * errors["det"][-1] * _condition(truth_det, r) for r in nearby}
        # Roots within their tolerance of an end of [0, 1] may legitimately fall either side.
        exact_in = [r for r in nearby if tolerance[r] < r < 1 - tolerance[r]]
        found = rt.find_roots(list(out["det"][k]), 0.0, 1.0, precision)
        report.exact_roots += len(exact_in)
        report.matched_exact += sum(
            any(abs(r - f) <= tolerance[r] for f in found) for r in exact_in
        )
        for f in found:
            near_end = any(abs(r - f) <= tolerance[r] and not (0 < r < 1) for r in nearby)
            if near_end:
                continue
            report.found_roots += 1
            report.matched_found += any(abs(r - f) <= tolerance[r] for r in nearby)
    report.errors = {name: max(values) for name, values in errors.items()}
    return report
