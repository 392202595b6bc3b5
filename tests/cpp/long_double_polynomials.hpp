// Polynomials in long double for the root-finder tests: built from their roots, evaluated with
// their term sizes, and the root error that rounding them to T allows.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace long_double_polynomials {

using LD = long double;

inline LD eval(const std::vector<LD>& c, LD x) {
  LD p = 0;
  for (int i = static_cast<int>(c.size()) - 1; i >= 0; --i) p = p * x + c[i];
  return p;
}

inline LD eval_deriv(const std::vector<LD>& c, LD x) {
  LD p = 0;
  for (int i = static_cast<int>(c.size()) - 1; i >= 1; --i) p = p * x + i * c[i];
  return p;
}

// sum |c_i| |x|^i: the size of the terms that cancel in p(x).
inline LD scale(const std::vector<LD>& c, LD x) {
  LD p = 0;
  for (int i = static_cast<int>(c.size()) - 1; i >= 0; --i) p = p * std::fabs(x) + std::fabs(c[i]);
  return p;
}

// The same for p', which bounds how much an absolute root error shows in |p|.
inline LD deriv_scale(const std::vector<LD>& c, LD x) {
  LD p = 0;
  for (int i = static_cast<int>(c.size()) - 1; i >= 1; --i) {
    p = p * std::fabs(x) + i * std::fabs(c[i]);
  }
  return p;
}

// Multiplies by x - r.
inline std::vector<LD> times_root(const std::vector<LD>& c, LD r) {
  std::vector<LD> next(c.size() + 1, 0);
  for (size_t i = 0; i < c.size(); ++i) {
    next[i + 1] += c[i];
    next[i] -= r * c[i];
  }
  return next;
}

inline std::vector<LD> from_roots(const std::vector<LD>& roots, LD lead) {
  std::vector<LD> c{lead};
  for (LD r : roots) c = times_root(c, r);
  return c;
}

// Multiplies by x^2 - 2 re x + re^2 + im^2, a pair of complex roots.
inline std::vector<LD> times_pair(const std::vector<LD>& c, LD re, LD im) {
  const LD q[3] = {re * re + im * im, -2 * re, 1};
  std::vector<LD> next(c.size() + 2, 0);
  for (size_t i = 0; i < c.size(); ++i) {
    for (int j = 0; j < 3; ++j) next[i + j] += c[i] * q[j];
  }
  return next;
}

// How far rounding can move the simple root r of the polynomial with coefficients c (already
// rounded to T): coefficient rounding and evaluation error each amount to a few eps * scale in
// p, which moves the root by that over |p'|.
template <typename T>
LD root_tolerance(const std::vector<LD>& c, LD r) {
  const LD eps = std::numeric_limits<T>::epsilon();
  const int n = static_cast<int>(c.size()) - 1;
  return 16 * (n + 1) * eps * scale(c, r) / std::fabs(eval_deriv(c, r)) +
         8 * eps * std::max<LD>(1, std::fabs(r));
}

}  // namespace long_double_polynomials
