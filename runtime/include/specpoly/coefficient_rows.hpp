// A bivariate polynomial regrouped by powers of u, for evaluation as a polynomial in u at given v.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "specpoly/chain_table.hpp"

namespace specpoly {

// rows[i * (dv + 1) + j] is the u^i v^j coefficient. Truncation drops the powers of u whose
// coefficients are all below the cutoff, so du is the degree that remains and the Bézout matrix
// is built at it; a power that stays keeps all its terms, since dropping single small terms of
// the leading power can leave a leading coefficient that changes sign on [0, 1], and the
// determinant then changes sign with it.
template <typename Scalar>
struct Rows {
  int du = -1, dv = 0;
  std::vector<Scalar> c;

  void build(const Scalar* coeffs, const int (*e)[2], int terms, Scalar cutoff) {
    du = -1;
    dv = 0;
    for (int k = 0; k < terms; ++k) {
      if (std::abs(coeffs[k]) > cutoff) du = std::max(du, e[k][0]);
    }
    for (int k = 0; k < terms; ++k)
      if (e[k][0] <= du) dv = std::max(dv, e[k][1]);
    c.assign(size_t(std::max(du, 0) + 1) * size_t(dv + 1), Scalar(0));
    for (int k = 0; k < terms; ++k)
      if (e[k][0] <= du) c[size_t(e[k][0]) * (dv + 1) + e[k][1]] = coeffs[k];
  }

  // out[i] = coefficient of u^i at v, for i = 0 .. n (zero beyond du). Powers of v first, so the
  // rows are independent dot products instead of one long Horner dependency chain each.
  void at(Scalar v, Scalar* out, int n) const {
    Scalar pv[Capacity::kVDegree + 1];
    pv[0] = Scalar(1);
    for (int j = 1; j <= dv; ++j) pv[j] = pv[j - 1] * v;
    for (int i = 0; i <= n; ++i) {
      Scalar acc = Scalar(0);
      if (i <= du) {
        const Scalar* row = c.data() + size_t(i) * (dv + 1);
        for (int j = 0; j <= dv; ++j) acc += row[j] * pv[j];
      }
      out[i] = acc;
    }
  }
};

}  // namespace specpoly
