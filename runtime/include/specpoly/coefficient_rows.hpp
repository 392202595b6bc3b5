// A bivariate polynomial regrouped by powers of u, for evaluation as a polynomial in u at given v.
#pragma once

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "specpoly/chain_table.hpp"

namespace specpoly {

// rows[i * (dv + 1) + j] is the u^i v^j coefficient; du is the actual degree in u (powers whose
// coefficients all vanish are dropped, so degree drops at runtime shrink the Bézout matrix).
template <typename Scalar>
struct Rows {
  int du = -1, dv = 0;
  std::vector<Scalar> c;
  // width[i]: the entries of row i up to its last nonzero one. The systems are triangular (total
  // degree bounds i + j), so this halves the work of every evaluation.
  std::vector<int> width;

  void build(const Scalar* coeffs, const int (*e)[2], int terms) {
    du = -1;
    dv = 0;
    for (int k = 0; k < terms; ++k) {
      if (std::abs(coeffs[k]) > Scalar(0)) du = std::max(du, e[k][0]);
    }
    for (int k = 0; k < terms; ++k)
      if (e[k][0] <= du) dv = std::max(dv, e[k][1]);
    c.assign(size_t(std::max(du, 0) + 1) * size_t(dv + 1), Scalar(0));
    width.assign(size_t(std::max(du, 0) + 1), 0);
    for (int k = 0; k < terms; ++k)
      if (e[k][0] <= du && std::abs(coeffs[k]) > Scalar(0)) {
        c[size_t(e[k][0]) * (dv + 1) + e[k][1]] = coeffs[k];
        width[size_t(e[k][0])] = std::max(width[size_t(e[k][0])], e[k][1] + 1);
      }
  }

  // Rows from a dense (du + 1) x (dv + 1) table of coefficients.
  static Rows dense(int du, int dv, std::vector<Scalar> values) {
    Rows out;
    out.du = du;
    out.dv = dv;
    out.c = std::move(values);
    out.width.assign(size_t(std::max(du, 0) + 1), 0);
    for (int i = 0; i <= du; ++i)
      for (int j = 0; j <= dv; ++j)
        if (std::abs(out.c[size_t(i) * (dv + 1) + j]) > Scalar(0)) out.width[size_t(i)] = j + 1;
    return out;
  }

  // Truncation drops the powers of u whose coefficients are all below the cutoff, and the Bézout
  // matrix is built at the degree that remains; a power that stays keeps all its terms, since
  // dropping single small terms of the leading power can leave a leading coefficient that changes
  // sign on [0, 1], and the determinant then changes sign with it. This is that degree.
  int kept_degree(Scalar cutoff) const {
    for (int i = du; i >= 0; --i)
      for (int j = 0; j <= dv; ++j)
        if (std::abs(c[size_t(i) * (dv + 1) + j]) > cutoff) return i;
    return -1;
  }

  // These rows truncated at the cutoff: the powers of u above kept_degree dropped, the layout
  // otherwise the same.
  Rows truncated(Scalar cutoff) const {
    Rows out;
    out.du = kept_degree(cutoff);
    out.dv = dv;
    out.c.assign(size_t(std::max(out.du, 0) + 1) * size_t(dv + 1), Scalar(0));
    std::copy(c.begin(), c.begin() + std::ptrdiff_t(out.du + 1) * (dv + 1), out.c.begin());
    out.width.assign(width.begin(), width.begin() + std::max(out.du, 0) + 1);
    return out;
  }

  // f, df/du, df/dv and sum |c u^i v^j| at (u, v), as Bivariate::evaluate; the dense rows make
  // each power of u three contiguous dot products, which is what the Newton polish of every
  // candidate spends its time on.
  void evaluate(Scalar u, Scalar v, Scalar& f, Scalar& fu, Scalar& fv, Scalar& size) const {
    evaluate_at(
        u, v, f, fu, fv, size, [](Scalar x) { return x; },
        [](Scalar x) {
          using std::abs;
          return abs(x);
        });
  }

  // evaluate() at points of any type T: Scalar, or a vector of points (seed_lanes.cpp polishes
  // one seed per SIMD lane), with its broadcast of a Scalar and its magnitude. The operations
  // and their order are the same for every T, so each lane has the scalar evaluation's bits.
  template <typename T, typename Splat, typename Abs>
  void evaluate_at(T u, T v, T& f, T& fu, T& fv, T& size, Splat splat, Abs abs) const {
    T pv[Capacity::kVDegree + 1], dpv[Capacity::kVDegree + 1], apv[Capacity::kVDegree + 1];
    pv[0] = apv[0] = splat(Scalar(1));
    dpv[0] = splat(Scalar(0));
    for (int j = 1; j <= dv; ++j) {
      dpv[j] = splat(Scalar(j)) * pv[j - 1];
      pv[j] = pv[j - 1] * v;
      apv[j] = abs(pv[j]);
    }
    const T au = abs(u);
    f = fu = fv = size = splat(Scalar(0));
    for (int i = du; i >= 0; --i) {
      const Scalar* row = c.data() + size_t(i) * (dv + 1);
      T r = splat(Scalar(0)), rv = r, ra = r;
      for (int j = 0; j < width[size_t(i)]; ++j) {
        r += splat(row[j]) * pv[j];
        rv += splat(row[j]) * dpv[j];
        ra += splat(std::abs(row[j])) * apv[j];
      }
      fu = fu * u + f;
      f = f * u + r;
      fv = fv * u + rv;
      size = size * au + ra;
    }
  }

  // |f(u, v)| / sum |c u^i v^j| at (us[k], v) into out[k], k < n: how nearly each is a root,
  // without derivatives (seed ranking). The rows' values at v are the same for every u, so they
  // are evaluated once (a u-root of RRR's a is ranked on b's 57 rows of up to 57 terms each:
  // that Horner pass per root had been 6% of an RRR tuple); each u then costs two Horner chains
  // of du steps, with the bits of one evaluation per point.
  void relative_values(const Scalar* us, int n, Scalar v, Scalar* out) const {
    using std::abs;
    if (n <= 0) return;
    Scalar r[Capacity::kSize + 1], ra[Capacity::kSize + 1];
    const Scalar av = abs(v);
    for (int i = du; i >= 0; --i) {
      const Scalar* row = c.data() + size_t(i) * (dv + 1);
      Scalar value = Scalar(0), size = Scalar(0);
      for (int j = width[size_t(i)] - 1; j >= 0; --j) {
        value = value * v + row[j];
        size = size * av + abs(row[j]);
      }
      r[i] = value;
      ra[i] = size;
    }
    for (int k = 0; k < n; ++k) {
      const Scalar u = us[k], au = abs(u);
      Scalar f = Scalar(0), size = Scalar(0);
      for (int i = du; i >= 0; --i) {
        f = f * u + r[i];
        size = size * au + ra[i];
      }
      out[k] = size > Scalar(0) ? abs(f) / size : Scalar(0);
    }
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
        for (int j = 0; j < width[size_t(i)]; ++j) acc += row[j] * pv[j];
      }
      out[i] = acc;
    }
  }
};

}  // namespace specpoly
