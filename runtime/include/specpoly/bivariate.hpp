// Evaluation of the generated bivariate systems from their coefficient and exponent arrays.
#pragma once

#include <cmath>
#include <limits>

#include "specpoly/chain_table.hpp"

namespace specpoly {

// MaxU and MaxV bound the exponents; the unrolled chains use small bounds so that the scratch
// rows of an evaluation stay a few cache lines instead of being sized for the longest chain.
template <typename Scalar, int MaxU = Capacity::kSize, int MaxV = Capacity::kVDegree>
struct Bivariate {
  const Scalar* c;
  const int (*e)[2];
  int terms;
  int du = 0, dv = 0;  // largest exponents of u and v

  Bivariate(const Scalar* coefficients, const int (*exponents)[2], int count)
      : c(coefficients), e(exponents), terms(count) {
    for (int k = 0; k < terms; ++k) {
      du = e[k][0] > du ? e[k][0] : du;
      dv = e[k][1] > dv ? e[k][1] : dv;
    }
  }

  int degree_u() const { return du; }

  // f, df/du, df/dv and sum |c u^i v^j| (the size rounding errors are relative to). Terms are
  // gathered into rows per power of u first, so the work per term is a few multiply-adds.
  void evaluate(Scalar u, Scalar v, Scalar& f, Scalar& fu, Scalar& fv, Scalar& scale) const {
    using std::abs;
    Scalar pv[MaxV + 1], dpv[MaxV + 1];
    // Only the rows in use are cleared: this runs at every Newton step, and the capacity is that
    // of the longest chain.
    Scalar row[MaxU + 1], row_v[MaxU + 1], row_abs[MaxU + 1];
    for (int i = 0; i <= du; ++i) row[i] = row_v[i] = row_abs[i] = Scalar(0);
    pv[0] = Scalar(1);
    dpv[0] = Scalar(0);
    for (int j = 1; j <= dv; ++j) {
      dpv[j] = Scalar(j) * pv[j - 1];
      pv[j] = pv[j - 1] * v;
    }
    for (int k = 0; k < terms; ++k) {
      const int i = e[k][0], j = e[k][1];
      row[i] += c[k] * pv[j];
      row_v[i] += c[k] * dpv[j];
      row_abs[i] += abs(c[k] * pv[j]);
    }
    const Scalar au = abs(u);
    f = row[du];
    fv = row_v[du];
    scale = row_abs[du];
    fu = Scalar(0);
    for (int i = du - 1; i >= 0; --i) {
      fu = fu * u + f;
      f = f * u + row[i];
      fv = fv * u + row_v[i];
      scale = scale * au + row_abs[i];
    }
  }

  // out[i] = coefficient of u^i at this v, for i <= degree_u().
  void in_u(Scalar v, Scalar* out) const {
    Scalar pv[MaxV + 1];
    pv[0] = Scalar(1);
    for (int i = 1; i <= dv; ++i) pv[i] = pv[i - 1] * v;
    for (int i = 0; i <= du; ++i) out[i] = Scalar(0);
    for (int k = 0; k < terms; ++k) out[e[k][0]] += c[k] * pv[e[k][1]];
  }
};

// Newton steps on a(u, v) = b(u, v) = 0 from a seed. Stops at the rounding level of both
// constraints, or when a step is long (the seed was not in this root's basin: keep it). On return
// f holds a and b at (u, v) and size their term sizes, for the caller's residual test.
// Poly is any type with evaluate(u, v, f, fu, fv, size) as Bivariate's. gradients, when given,
// receive (da/du, da/dv, db/du, db/dv) at the returned point.
template <typename Scalar, typename Poly>
void newton_polish(const Poly& fa, const Poly& fb, int steps, Scalar& u, Scalar& v, Scalar f[2],
                   Scalar size[2], Scalar* gradients = nullptr) {
  using std::abs;
  const Scalar rounding = Scalar(16) * std::numeric_limits<Scalar>::epsilon();
  Scalar au, av, bu, bv;
  fa.evaluate(u, v, f[0], au, av, size[0]);
  fb.evaluate(u, v, f[1], bu, bv, size[1]);
  Scalar last = std::numeric_limits<Scalar>::infinity();
  for (int step = 0; step < steps; ++step) {
    if (abs(f[0]) <= rounding * size[0] && abs(f[1]) <= rounding * size[1]) break;
    // Newton near a root at least halves the residual per step (a double root: halves); a seed
    // that does not is wandering, not converging.
    const Scalar residual = abs(f[0]) / size[0] + abs(f[1]) / size[1];
    if (step >= 2 && !(residual < Scalar(0.75) * last)) break;
    last = residual;
    const Scalar j = au * bv - av * bu;
    if (!(abs(j) > Scalar(0))) break;
    const Scalar du = (f[0] * bv - f[1] * av) / j, dv = (f[1] * au - f[0] * bu) / j;
    if (!(abs(du) < Scalar(0.25)) || !(abs(dv) < Scalar(0.25))) break;
    u -= du;
    v -= dv;
    fa.evaluate(u, v, f[0], au, av, size[0]);
    fb.evaluate(u, v, f[1], bu, bv, size[1]);
  }
  if (gradients) gradients[0] = au, gradients[1] = av, gradients[2] = bu, gradients[3] = bv;
}

// Whether the curves a = 0 and b = 0 cross at a grazing angle (sine below `sine`) where their
// gradients are g = (da/du, da/dv, db/du, db/dv), as newton_polish returns them; if so, (tu, tv)
// is the unit tangent of a = 0, along which a second, nearby crossing is sought. Squared norms:
// this runs for every path found, the square root only where the test passes.
template <typename Scalar>
bool grazing_tangent(const Scalar g[4], Scalar sine, Scalar& tu, Scalar& tv) {
  using std::sqrt;
  const Scalar na2 = g[0] * g[0] + g[1] * g[1], nb2 = g[2] * g[2] + g[3] * g[3];
  const Scalar cross = g[0] * g[3] - g[1] * g[2];
  if (!(na2 > 0) || !(nb2 > 0) || !(cross * cross < sine * sine * na2 * nb2)) return false;
  const Scalar na = sqrt(na2);
  tu = -g[1] / na;
  tv = g[0] / na;
  return true;
}

// The bivariate view of the unrolled (single-vertex) chains; their v-exponents are bounded by the
// total degree, which the determinant degree bounds.
template <typename Scalar>
using ExpandBivariate = Bivariate<Scalar, Capacity::kExpandSize, Capacity::kDetDegree>;

}  // namespace specpoly
