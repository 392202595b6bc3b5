// seed_roots, the bisection solver's u-seeds: the roots that polynomials were built from, and
// find_roots' answer on the cases the subdivision hands to it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "long_double_polynomials.hpp"
#include "specpoly/roots.hpp"
#include "specpoly/seed_roots.hpp"

namespace {

using namespace long_double_polynomials;

template <typename T>
std::vector<T> roots_of(const std::vector<T>& c, T lo, T hi) {
  const int degree = static_cast<int>(c.size()) - 1;
  std::vector<T> out(size_t(std::max(degree, 1)) + 2, T(-7));
  const int n = specpoly::seed_roots(c.data(), degree, lo, hi, out.data());
  EXPECT_GE(n, 0);
  EXPECT_LE(n, std::max(degree, 0));
  out.resize(size_t(std::max(n, 0)));
  for (size_t i = 1; i < out.size(); ++i) EXPECT_LT(out[i - 1], out[i]) << "not ascending";
  return out;
}

template <typename T>
std::vector<T> find_roots_of(const std::vector<T>& c, T lo, T hi) {
  const int degree = static_cast<int>(c.size()) - 1;
  std::vector<T> out(size_t(std::max(degree, 1)) + 2);
  const int n = specpoly::find_roots<56>(c.data(), degree, lo, hi, out.data());
  out.resize(size_t(std::max(n, 0)));
  return out;
}

template <typename T>
class SeedRoots : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(SeedRoots, Scalars);

// Real roots at least 0.02 apart on the seed window, others outside it, and complex pairs at
// least 0.05 off the axis, at every degree of the subdivision's range and past it (find_roots):
// exactly the real roots inside, each to within what rounding the coefficients allows.
TYPED_TEST(SeedRoots, FindsTheRootsAPolynomialWasBuiltFrom) {
  using T = TypeParam;
  const bool single = std::numeric_limits<T>::digits <= 24;
  // Float's coefficients carry 1e-7 relative rounding; its test polynomials stay short and
  // well conditioned, as its systems are.
  const int max_degree = single ? 8 : 40;
  const LD tolerance = single ? 2e-3 : 1e-8;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0, 1);
  const T lo = T(-0.01), hi = T(0.83);
  int checked = 0, roots_found = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const int degree = 1 + trial % max_degree;
    std::vector<LD> c{LD(0.5 + u(rng))}, inside;
    while (int(c.size()) - 1 < degree) {
      const double pick = u(rng);
      if (pick < 0.3 && int(c.size()) + 1 <= degree) {
        c = times_pair(c, LD(-0.5 + 2 * u(rng)), LD(0.05 + 0.5 * u(rng)));
      } else if (pick < 0.6) {
        const LD r = LD(lo) + (LD(hi) - LD(lo)) * LD(0.05 + 0.9 * u(rng));
        const bool apart = std::all_of(inside.begin(), inside.end(),
                                       [&](LD q) { return std::fabs(q - r) > 0.02; });
        if (!apart || int(inside.size()) >= (single ? 3 : 6)) continue;
        inside.push_back(r);
        c = times_root(c, r);
      } else {
        // Outside the window by at least 0.05 on either side.
        const LD r = u(rng) < 0.5 ? LD(lo) - LD(0.05 + u(rng)) : LD(hi) + LD(0.05 + u(rng));
        c = times_root(c, r);
      }
    }
    std::sort(inside.begin(), inside.end());
    // Only where rounding leaves each root well inside its room (0.01 apart, and from the
    // window's ends) is the comparison with the construction meaningful; the rest, high
    // degrees with clustered outside roots, are the next test's.
    const std::vector<T> coefficients(c.begin(), c.end());
    const std::vector<LD> rounded(coefficients.begin(), coefficients.end());
    bool resolvable = true;
    for (const LD r : inside) resolvable &= root_tolerance<T>(rounded, r) < 1e-3L;
    // No root the rounding could pull in: p clear of zero at the window's ends.
    for (const LD end : {LD(lo), LD(hi)})
      resolvable &= std::fabs(eval(rounded, end)) >
                    1e3L * std::numeric_limits<T>::epsilon() * scale(rounded, end);
    if (!resolvable) continue;
    const std::vector<T> got = roots_of(coefficients, lo, hi);
    ASSERT_EQ(got.size(), inside.size()) << "trial " << trial << " degree " << degree;
    for (size_t i = 0; i < got.size(); ++i)
      EXPECT_NEAR(double(got[i]), double(inside[i]),
                  double(std::max(tolerance, 4 * root_tolerance<T>(rounded, inside[i]))))
          << "trial " << trial << " degree " << degree;
    ++checked;
    roots_found += int(got.size());
  }
  EXPECT_GT(checked, 2000);
  EXPECT_GT(roots_found, 2000);
}

// What the subdivision cannot settle goes to find_roots whole, so on the hard cases (a double
// root, a close pair, a complex pair touching the axis, a root at an end of the window, rounding
// noise, non-finite and zero input) the answer is find_roots' own, count for count.
TYPED_TEST(SeedRoots, HardCasesGetFindRootsAnswer) {
  using T = TypeParam;
  const T lo = T(0), hi = T(1);
  std::vector<std::vector<LD>> cases;
  for (const int extra : {0, 5, 13, 28}) {
    std::vector<LD> base{1};
    for (int k = 0; k < extra; ++k) base = times_pair(base, LD(-1 - k), LD(0.5));
    cases.push_back(times_root(times_root(base, 0.4L), 0.4L));          // double root
    cases.push_back(times_root(times_root(base, 0.3L), 0.3L + 1e-9L));  // close pair
    cases.push_back(times_pair(base, 0.6L, 1e-9L));                     // touching pair
    cases.push_back(times_root(times_root(base, 0.0L), 0.7L));          // root at lo
    cases.push_back(times_root(times_root(base, 1.0L), 0.2L));          // root at hi
    cases.push_back(times_root(times_pair(base, 0.5L, 1e-5L), 0.9L));   // near-tangency
  }
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 200; ++k) {
    // Noise: random coefficients of 1e-17 relative size on a constant.
    std::vector<LD> noise(size_t(1 + k % 30));
    for (LD& x : noise) x = LD(u(rng)) * 1e-17L;
    noise[0] += 1;
    cases.push_back(noise);
  }
  for (size_t k = 0; k < cases.size(); ++k) {
    const std::vector<T> c(cases[k].begin(), cases[k].end());
    const std::vector<T> got = roots_of(c, lo, hi), want = find_roots_of(c, lo, hi);
    ASSERT_EQ(got.size(), want.size()) << "case " << k;
    for (size_t i = 0; i < got.size(); ++i)
      EXPECT_NEAR(double(got[i]), double(want[i]), 1e-6) << "case " << k;
  }
  const T nan = std::numeric_limits<T>::quiet_NaN(), inf = std::numeric_limits<T>::infinity();
  for (const std::vector<T>& c :
       {std::vector<T>{T(-0.5), nan, T(1)}, std::vector<T>{T(-0.5), T(1), inf},
        std::vector<T>{0, 0, 0}, std::vector<T>{T(3)}})
    EXPECT_TRUE(roots_of(c, lo, hi).empty());
  // An empty or NaN window has no roots.
  const std::vector<T> line{T(-0.5), T(1)};
  EXPECT_TRUE(roots_of(line, T(1), T(0)).empty());
  EXPECT_TRUE(roots_of(line, nan, T(1)).empty());
  EXPECT_EQ(roots_of(line, T(0), T(1)).size(), 1u);
}

// Random polynomials of every degree up to 40: the same roots as find_roots, count for count
// and to 1e-8 (1e-3 in float), whichever of the two answered.
TYPED_TEST(SeedRoots, AgreesWithFindRootsOnRandomPolynomials) {
  using T = TypeParam;
  const bool single = std::numeric_limits<T>::digits <= 24;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  int roots = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const int degree = 1 + trial % (single ? 12 : 40);
    std::vector<T> c(size_t(degree) + 1);
    for (T& x : c) x = T(u(rng));
    const T lo = T(-0.01), hi = T(0.5 + 0.5 * (u(rng) + 1) / 2);
    const std::vector<T> got = roots_of(c, lo, hi), want = find_roots_of(c, lo, hi);
    ASSERT_EQ(got.size(), want.size()) << "trial " << trial << " degree " << degree;
    for (size_t i = 0; i < got.size(); ++i)
      EXPECT_NEAR(double(got[i]), double(want[i]), single ? 1e-3 : 1e-8) << "trial " << trial;
    roots += int(got.size());
  }
  EXPECT_GT(roots, 1000);
}

}  // namespace
