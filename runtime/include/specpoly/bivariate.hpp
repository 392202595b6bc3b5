// Evaluation of the generated bivariate systems from their coefficient and exponent arrays.
#pragma once

#include <cmath>

#include "specpoly/chain_table.hpp"

namespace specpoly {

template <typename Scalar>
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

  // f, df/du, df/dv and sum |c u^i v^j| (the size rounding errors are relative to).
  void evaluate(Scalar u, Scalar v, Scalar& f, Scalar& fu, Scalar& fv, Scalar& scale) const {
    using std::abs;
    Scalar pu[Capacity::kSize + 1], pv[Capacity::kVDegree + 1];
    pu[0] = pv[0] = Scalar(1);
    for (int i = 1; i <= du; ++i) pu[i] = pu[i - 1] * u;
    for (int i = 1; i <= dv; ++i) pv[i] = pv[i - 1] * v;
    f = fu = fv = scale = Scalar(0);
    for (int k = 0; k < terms; ++k) {
      const int i = e[k][0], j = e[k][1];
      const Scalar term = c[k] * pu[i] * pv[j];
      f += term;
      scale += abs(term);
      if (i > 0) fu += Scalar(i) * c[k] * pu[i - 1] * pv[j];
      if (j > 0) fv += Scalar(j) * c[k] * pu[i] * pv[j - 1];
    }
  }

  // out[i] = coefficient of u^i at this v, for i <= degree_u().
  void in_u(Scalar v, Scalar* out) const {
    Scalar pv[Capacity::kVDegree + 1];
    pv[0] = Scalar(1);
    for (int i = 1; i <= dv; ++i) pv[i] = pv[i - 1] * v;
    for (int i = 0; i <= du; ++i) out[i] = Scalar(0);
    for (int k = 0; k < terms; ++k) out[e[k][0]] += c[k] * pv[e[k][1]];
  }
};

}  // namespace specpoly
