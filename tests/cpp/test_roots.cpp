#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "long_double_polynomials.hpp"
#include "specpoly/roots.hpp"

namespace {

using namespace long_double_polynomials;
constexpr int kMaxDegree = 12;

// Per-precision test parameters. Float resolves far less: coefficient rounding alone moves a
// root by about eps * scale / |p'|, so its inputs are chosen better conditioned.
template <typename T>
struct Traits;

template <>
struct Traits<double> {
  static constexpr int kMaxInside = 12;    // roots placed in [0, 1] by the linear-factor test
  static constexpr double kMinSep = 1e-3;  // their minimum separation
  static constexpr double kOutside = 1e-6;
  static constexpr double kCluster = 1e-4;
  static constexpr double kTangent = 1e-7;  // a double root is defined to about sqrt(eps)
  static constexpr int kWilkinsonResolved = 10;
  static constexpr int kMaxPackedDegree = 12;  // random polynomials with all roots near [0, 1]
  static constexpr double kMaxSkipped = 0.01;  // fraction of sign changes T cannot locate
};

template <>
struct Traits<float> {
  static constexpr int kMaxInside = 5;
  static constexpr double kMinSep = 0.05;
  static constexpr double kOutside = 1e-2;
  static constexpr double kCluster = 4e-2;
  static constexpr double kTangent = 2e-3;
  static constexpr int kWilkinsonResolved = 2;
  static constexpr int kMaxPackedDegree = 6;
  static constexpr double kMaxSkipped = 0.15;
};

template <typename T>
constexpr LD eps() {
  return std::numeric_limits<T>::epsilon();
}

template <typename T>
std::vector<T> rounded(const std::vector<LD>& c) {
  return std::vector<T>(c.begin(), c.end());
}

template <typename T>
std::vector<LD> widened(const std::vector<T>& c) {
  return std::vector<LD>(c.begin(), c.end());
}

// Runs the solver and checks what holds for every input: ascending, inside [lo, hi], and no
// more roots than the degree.
template <typename T>
std::vector<T> solve(const std::vector<T>& c, T lo, T hi, T xtol = T(0), T touch_tol = T(-1)) {
  const int degree = static_cast<int>(c.size()) - 1;
  std::vector<T> out(std::max(degree, 1) + 4, T(-12345));
  const int n =
      specpoly::find_roots<kMaxDegree, T>(c.data(), degree, lo, hi, out.data(), xtol, touch_tol);
  EXPECT_GE(n, 0);
  EXPECT_LE(n, std::max(degree, 0));
  for (size_t i = n; i < out.size(); ++i) EXPECT_EQ(out[i], T(-12345)) << "wrote past the count";
  out.resize(std::max(n, 0));
  for (int i = 0; i < n; ++i) {
    EXPECT_GE(out[i], lo);
    EXPECT_LE(out[i], hi);
    if (i > 0) {
      EXPECT_LT(out[i - 1], out[i]);
    }
  }
  return out;
}

// Whether rounding leaves each of the ascending roots `in` of c (rounded to T) apart from its
// neighbors and from the ends 0 and 1 by 8 times its tolerance, so that a comparison with the
// roots from construction is meaningful.
template <typename T>
bool resolvable(const std::vector<LD>& c, const std::vector<LD>& in) {
  for (size_t i = 0; i < in.size(); ++i) {
    LD room = std::min(in[i], 1 - in[i]);
    if (i > 0) room = std::min(room, (in[i] - in[i - 1]) / 2);
    if (i + 1 < in.size()) room = std::min(room, (in[i + 1] - in[i]) / 2);
    if (!(root_tolerance<T>(c, in[i]) < room / 4)) return false;
  }
  return true;
}

// Ascending roots in [lo, hi], at least min_sep apart.
std::vector<LD> separated_roots(std::mt19937& rng, int count, LD lo, LD hi, LD min_sep) {
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<LD> r;
  while (static_cast<int>(r.size()) < count) {
    const LD x = lo + (hi - lo) * u(rng);
    bool ok = true;
    for (LD q : r) ok = ok && std::fabs(q - x) >= min_sep;
    if (ok) r.push_back(x);
  }
  std::sort(r.begin(), r.end());
  return r;
}

template <typename T>
class RootsTest : public ::testing::Test {};

using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(RootsTest, Scalars);

TYPED_TEST(RootsTest, EvaluatesByHorner) {
  using T = TypeParam;
  const std::vector<T> c{T(1), T(-3), T(0), T(2)};  // 1 - 3x + 2x^3
  EXPECT_EQ(specpoly::eval_poly(c.data(), 3, T(2)), T(11));
  T p, dp;
  specpoly::eval_poly_deriv(c.data(), 3, T(2), p, dp);
  EXPECT_EQ(p, T(11));
  EXPECT_EQ(dp, T(21));  // -3 + 6x^2
}

// The runtime-degree levels evaluate by four interleaved chains. Exact where every step is
// (integers at x = 2), and otherwise within the evaluation noise find_roots assumes,
// 2 (degree + 2) eps sum |c_i| |x|^i, against long double, at every degree up to 56.
TYPED_TEST(RootsTest, FourChainEvaluationIsExactAndWithinHornerNoise) {
  using T = TypeParam;
  for (int degree = 0; degree <= 12; ++degree) {
    std::vector<T> c(size_t(degree) + 1);
    for (int i = 0; i <= degree; ++i) c[size_t(i)] = T((i * 7) % 5 - 2);
    EXPECT_EQ(specpoly::eval_poly_4way(c.data(), degree, T(2)),
              specpoly::eval_poly(c.data(), degree, T(2)))
        << "degree " << degree;
  }
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> coefficient(-1, 1), point(-1.25, 1.25);
  for (int degree = 0; degree <= 56; ++degree) {
    for (int draw = 0; draw < 200; ++draw) {
      std::vector<T> c(size_t(degree) + 1);
      for (T& ci : c) ci = T(coefficient(rng));
      const T x = T(point(rng));
      const std::vector<LD> cl = widened(c);
      LD scale = 0;
      for (int i = degree; i >= 0; --i) scale = scale * std::fabs(LD(x)) + std::fabs(cl[size_t(i)]);
      const LD error = std::fabs(LD(specpoly::eval_poly_4way(c.data(), degree, x)) - eval(cl, x));
      ASSERT_LE(error, 2 * (degree + 2) * eps<T>() * scale) << "degree " << degree << " x " << x;
    }
  }
}

// Random roots in [0, 1] (as many as the precision resolves, the rest outside), truth from
// construction. Draws whose roots the rounded coefficients cannot pin down to well within their
// separation are redrawn, so that the comparison is meaningful.
TYPED_TEST(RootsTest, ProductsOfLinearFactors) {
  using T = TypeParam;
  std::mt19937 rng(1234);
  std::uniform_real_distribution<double> u(0, 1);
  for (int degree = 1; degree <= kMaxDegree; ++degree) {
    int accepted = 0;
    for (int attempt = 0; attempt < 20000 && accepted < 200; ++attempt) {
      const int inside = std::min(degree, Traits<T>::kMaxInside);
      const std::vector<LD> in = separated_roots(rng, inside, 0, 1, Traits<T>::kMinSep);
      std::vector<LD> all = in;
      for (int i = inside; i < degree; ++i) {
        all.push_back(u(rng) < 0.5 ? -0.1 - 1.9 * u(rng) : 1.1 + 1.9 * u(rng));
      }
      const LD lead = (u(rng) < 0.5 ? -1 : 1) * (0.5 + 1.5 * u(rng));
      const std::vector<T> c = rounded<T>(from_roots(all, lead));
      const std::vector<LD> cl = widened(c);
      if (!resolvable<T>(cl, in)) continue;
      ++accepted;
      const std::vector<T> got = solve(c, T(0), T(1));
      ASSERT_EQ(static_cast<int>(got.size()), inside) << "degree " << degree;
      for (int i = 0; i < inside; ++i) {
        EXPECT_NEAR(got[i], in[i], root_tolerance<T>(cl, in[i])) << "degree " << degree;
      }
    }
    EXPECT_GE(accepted, 50) << "too few resolvable draws at degree " << degree;
  }
}

// Roots exactly at the interval ends count, through p(lo) == 0 or p(hi) == 0 as the caller
// evaluates p (Horner, the caller's coefficients).
TYPED_TEST(RootsTest, RootsAtBothEnds) {
  using T = TypeParam;
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> u(0.1, 0.9);
  for (int degree = 2; degree <= kMaxDegree; ++degree) {
    for (int trial = 0; trial < 50; ++trial) {
      std::vector<LD> roots{0, 1};
      const int inside = std::min(degree, Traits<T>::kMaxInside) - 2;
      for (int i = 0; i < inside; ++i) roots.push_back(u(rng));
      for (int i = inside + 2; i < degree; ++i) roots.push_back(-0.5 - u(rng));
      std::vector<T> c = rounded<T>(from_roots(roots, 1));
      // c[0] is exactly 0 (root at 0); choose c[1] so that Horner's p(1) is exactly 0 too.
      ASSERT_EQ(c[0], T(0));
      T partial = c[degree];
      for (int i = degree - 1; i >= 2; --i) partial = partial + c[i];
      c[1] = -partial;
      ASSERT_EQ(specpoly::eval_poly(c.data(), degree, T(1)), T(0));
      const std::vector<T> got = solve(c, T(0), T(1));
      ASSERT_GE(got.size(), 2u);
      EXPECT_EQ(got.front(), T(0));
      EXPECT_EQ(got.back(), T(1));
    }
  }
  // A single root at an end, linear and quadratic (closed-form paths).
  EXPECT_EQ(solve(std::vector<T>{T(0), T(1)}, T(0), T(1)), std::vector<T>{T(0)});
  EXPECT_EQ(solve(std::vector<T>{T(-1), T(1)}, T(0), T(1)), std::vector<T>{T(1)});
  EXPECT_EQ(solve(std::vector<T>{T(0), T(-0.5), T(1)}, T(0), T(1)), (std::vector<T>{T(0), T(0.5)}));
}

TYPED_TEST(RootsTest, RootsJustOutsideAreNotReported) {
  using T = TypeParam;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  const LD d = Traits<T>::kOutside;
  for (int degree = 2; degree <= kMaxDegree; ++degree) {
    int accepted = 0;
    for (int attempt = 0; attempt < 5000 && accepted < 50; ++attempt) {
      const int inside = std::min(degree - 2, Traits<T>::kMaxInside - 2);
      const std::vector<LD> in = separated_roots(rng, inside, 0.2, 0.8, Traits<T>::kMinSep);
      std::vector<LD> roots = in;
      roots.push_back(-d);
      roots.push_back(1 + d);
      for (int i = inside + 2; i < degree; ++i) roots.push_back(-1 - u(rng));
      const std::vector<T> c = rounded<T>(from_roots(roots, 1));
      const std::vector<LD> cl = widened(c);
      // Only meaningful where rounding cannot move the outside roots across the ends.
      if (root_tolerance<T>(cl, -d) > d / 4 || root_tolerance<T>(cl, 1 + d) > d / 4) continue;
      if (!resolvable<T>(cl, in)) continue;
      ++accepted;
      const std::vector<T> got = solve(c, T(0), T(1));
      ASSERT_EQ(static_cast<int>(got.size()), inside) << "degree " << degree;
      for (int i = 0; i < inside; ++i) EXPECT_NEAR(got[i], in[i], root_tolerance<T>(cl, in[i]));
    }
    EXPECT_GE(accepted, 20) << "too few resolvable draws at degree " << degree;
  }
}

// A double root has no sign change; it must be reported once, at the tangency.
TYPED_TEST(RootsTest, DoubleRootIsReportedOnce) {
  using T = TypeParam;
  struct Case {
    std::vector<LD> simple;
    LD lead;
  };
  const Case cases[] = {
      {{0.7}, 1},             // (x - 0.3)^2 (x - 0.7)
      {{0.7}, -2},            // the same flipped: a maximum touching zero
      {{}, 1},                // (x - 0.3)^2 alone, the closed-form quadratic
      {{0.7, -0.4, 1.6}, 1},  // higher degree
      {{0.05, 0.7, 0.95, -1.5, 2.5}, 0.5},
  };
  for (const Case& k : cases) {
    std::vector<LD> roots = k.simple;
    roots.push_back(0.3);
    roots.push_back(0.3);
    const std::vector<T> c = rounded<T>(from_roots(roots, k.lead));
    const std::vector<LD> cl = widened(c);
    const std::vector<T> got = solve(c, T(0), T(1));
    std::vector<LD> expect{0.3};
    for (LD r : k.simple) {
      if (r >= 0 && r <= 1) expect.push_back(r);
    }
    std::sort(expect.begin(), expect.end());
    ASSERT_EQ(got.size(), expect.size()) << "degree " << roots.size();
    for (size_t i = 0; i < expect.size(); ++i) {
      const LD tol =
          expect[i] == LD(0.3) ? LD(Traits<T>::kTangent) : root_tolerance<T>(cl, expect[i]);
      EXPECT_NEAR(got[i], expect[i], tol) << "degree " << roots.size();
    }
  }
}

TYPED_TEST(RootsTest, ClusteredRootsAreSeparated) {
  using T = TypeParam;
  const LD d = Traits<T>::kCluster;
  for (const std::vector<LD>& extra :
       {std::vector<LD>{}, std::vector<LD>{0.2, 0.8}, std::vector<LD>{0.1, 0.8, -0.7}}) {
    std::vector<LD> roots = extra;
    roots.push_back(0.5);
    roots.push_back(0.5 + d);
    const std::vector<T> c = rounded<T>(from_roots(roots, 1));
    const std::vector<LD> cl = widened(c);
    std::vector<LD> expect;
    for (LD r : roots) {
      if (r >= 0 && r <= 1) expect.push_back(r);
    }
    std::sort(expect.begin(), expect.end());
    const std::vector<T> got = solve(c, T(0), T(1));
    ASSERT_EQ(got.size(), expect.size()) << "degree " << roots.size();
    for (size_t i = 0; i < expect.size(); ++i) {
      const LD tol = root_tolerance<T>(cl, expect[i]);
      ASSERT_LT(tol, d / 4) << "test input not resolvable";
      EXPECT_NEAR(got[i], expect[i], tol);
    }
  }
}

TYPED_TEST(RootsTest, NoRootsInRange) {
  using T = TypeParam;
  EXPECT_TRUE(solve(std::vector<T>{T(1), T(0), T(1)}, T(-10), T(10)).empty());  // x^2 + 1
  EXPECT_TRUE(solve(rounded<T>(from_roots({2, -1, 3, -0.5}, 1)), T(0), T(1)).empty());
  // A clear minimum above zero.
  EXPECT_TRUE(solve(rounded<T>(times_pair({1}, 0.5, 0.1)), T(0), T(1)).empty());
  EXPECT_TRUE(
      solve(rounded<T>(times_pair(from_roots({1.5, -0.3, 2}, 1), 0.4, 0.2)), T(0), T(1)).empty());
  EXPECT_TRUE(solve(std::vector<T>{T(3)}, T(0), T(1)).empty());  // nonzero constant
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 500; ++trial) {
    const int degree = 1 + trial % kMaxDegree;
    std::vector<LD> roots;
    for (int i = 0; i < degree; ++i) {
      roots.push_back(u(rng) < 0.5 ? -0.05 - 2 * u(rng) : 1.05 + 2 * u(rng));
    }
    EXPECT_TRUE(solve(rounded<T>(from_roots(roots, 1)), T(0), T(1)).empty()) << "degree " << degree;
  }
}

TYPED_TEST(RootsTest, ZeroPolynomialHasNoRoots) {
  using T = TypeParam;
  EXPECT_TRUE(solve(std::vector<T>(6, T(0)), T(0), T(1)).empty());
  EXPECT_TRUE(solve(std::vector<T>{T(0)}, T(0), T(1)).empty());
}

TYPED_TEST(RootsTest, TinyLeadingCoefficientsAreTrimmed) {
  using T = TypeParam;
  const T tiny = std::numeric_limits<T>::epsilon();  // below 8 eps max|c|
  const std::vector<T> linear = solve(std::vector<T>{T(-0.5), T(1), tiny}, T(0), T(1));
  ASSERT_EQ(linear.size(), 1u);
  EXPECT_NEAR(linear[0], T(0.5), 4 * tiny);
  std::vector<T> quad = rounded<T>(from_roots({0.25, 0.75}, 1));
  quad.push_back(T(0));
  quad.push_back(tiny);
  quad.push_back(-tiny);
  const std::vector<T> got = solve(quad, T(0), T(1));
  ASSERT_EQ(got.size(), 2u);
  EXPECT_NEAR(got[0], T(0.25), 8 * tiny);
  EXPECT_NEAR(got[1], T(0.75), 8 * tiny);
  // Just above the threshold the coefficient is kept: its root near 1/(16 eps) is out of range,
  // and the ones in range are unchanged.
  std::vector<T> kept = rounded<T>(from_roots({0.25, 0.75}, 1));
  kept.push_back(16 * tiny);
  EXPECT_EQ(solve(kept, T(0), T(1)).size(), 2u);
}

TYPED_TEST(RootsTest, NonFiniteInputReturnsZero) {
  using T = TypeParam;
  const T nan = std::numeric_limits<T>::quiet_NaN();
  const T inf = std::numeric_limits<T>::infinity();
  T out[8];
  const T with_nan[] = {T(-0.5), nan, T(1)};
  EXPECT_EQ((specpoly::find_roots<kMaxDegree, T>(with_nan, 2, T(0), T(1), out)), 0);
  const T with_inf[] = {T(-0.5), T(1), -inf};
  EXPECT_EQ((specpoly::find_roots<kMaxDegree, T>(with_inf, 2, T(0), T(1), out)), 0);
  const T fine[] = {T(-0.5), T(1)};
  EXPECT_EQ((specpoly::find_roots<kMaxDegree, T>(fine, 1, nan, T(1), out)), 0);
  EXPECT_EQ((specpoly::find_roots<kMaxDegree, T>(fine, 1, T(0), nan, out)), 0);
  EXPECT_EQ((specpoly::find_roots<kMaxDegree, T>(fine, 1, T(1), T(0), out)), 0);  // lo > hi
  EXPECT_EQ((specpoly::find_roots<kMaxDegree, T>(fine, 1, T(0), T(1), out, nan, nan)), 1);
  const T high[] = {T(1), T(2), T(3), T(4)};
  EXPECT_EQ((specpoly::find_roots<2, T>(high, 3, T(-10), T(10), out)), 0);  // above MaxDegree
}

TYPED_TEST(RootsTest, InfiniteIntervalFindsAllRealRoots) {
  using T = TypeParam;
  const T inf = std::numeric_limits<T>::infinity();
  const std::vector<LD> roots{-3, 0.5, 2, 7};
  const std::vector<T> c = rounded<T>(times_pair(from_roots(roots, 1), 1, 1));
  const std::vector<T> got = solve(c, -inf, inf);
  ASSERT_EQ(got.size(), roots.size());
  for (size_t i = 0; i < roots.size(); ++i) {
    EXPECT_NEAR(got[i], roots[i], root_tolerance<T>(widened(c), roots[i]) * 10);
  }
}

TYPED_TEST(RootsTest, ExplicitTolerances) {
  using T = TypeParam;
  const LD d = Traits<T>::kCluster;
  const std::vector<T> c = rounded<T>(from_roots({0.2, 0.5, 0.5 + d}, 1));
  EXPECT_EQ(solve(c, T(0), T(1)).size(), 3u);
  EXPECT_EQ(solve(c, T(0), T(1), T(4 * d)).size(), 2u);  // xtol merges the close pair
  // A minimum just above zero: tangential by the default tolerance, not with touch_tol = 0.
  std::vector<LD> near_touch = from_roots({0.3, 0.3, 0.7}, -1);
  near_touch[0] += 16 * eps<T>() * scale(near_touch, 0.3);
  const std::vector<T> t = rounded<T>(near_touch);
  EXPECT_EQ(solve(t, T(0), T(1)).size(), 2u);
  EXPECT_EQ(solve(t, T(0), T(1), T(0), T(0)).size(), 1u);
}

// Above degree 16 the solver switches to derivative rows divided by factorials and to
// evaluation at runtime degree; both must give the same answers.
TYPED_TEST(RootsTest, HighDegreeRuntimePath) {
  using T = TypeParam;
  constexpr int kBig = 64;
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(0, 1);
  for (const int degree : {17, 24, 40, 64}) {
    int accepted = 0;
    for (int attempt = 0; attempt < 2000 && accepted < 20; ++attempt) {
      const int inside = std::min(4, Traits<T>::kMaxInside);
      const std::vector<LD> in = separated_roots(rng, inside, 0.05, 0.95, 0.1);
      std::vector<LD> roots = in;
      for (int i = inside; i < degree; ++i) roots.push_back(-0.3 - 1.5 * u(rng));
      const std::vector<T> c = rounded<T>(from_roots(roots, 1));
      const std::vector<LD> cl = widened(c);
      if (!resolvable<T>(cl, in)) continue;
      ++accepted;
      std::vector<T> out(degree);
      const int n = specpoly::find_roots<kBig, T>(c.data(), degree, T(0), T(1), out.data());
      ASSERT_EQ(n, inside) << "degree " << degree;
      for (int i = 0; i < inside; ++i) {
        EXPECT_NEAR(out[i], in[i], root_tolerance<T>(cl, in[i])) << "degree " << degree;
      }
    }
    EXPECT_GE(accepted, 10) << "too few resolvable draws at degree " << degree;
  }
}

// Roots 0.1, 0.2, ..., 1.0. In float most of them are far too ill-conditioned to resolve; the
// ones that the rounded coefficients determine must be found, and whatever is reported must be a
// root to within rounding.
TYPED_TEST(RootsTest, WilkinsonLike) {
  using T = TypeParam;
  std::vector<LD> roots;
  for (int k = 1; k <= 10; ++k) roots.push_back(k / LD(10));
  const std::vector<T> c = rounded<T>(from_roots(roots, 1));
  const std::vector<LD> cl = widened(c);
  // The interval leaves room around 1.0, which rounding may move across an end at 1.
  const std::vector<T> got = solve(c, T(0.05), T(1.05));
  int resolved = 0;
  for (LD r : roots) {
    const LD tol = root_tolerance<T>(cl, r);
    if (tol > 0.025) continue;
    ++resolved;
    const bool found =
        std::any_of(got.begin(), got.end(), [&](T x) { return std::fabs(x - r) <= tol; });
    EXPECT_TRUE(found) << "root " << static_cast<double>(r);
  }
  EXPECT_GE(resolved, Traits<T>::kWilkinsonResolved);
  if (resolved == 10) {
    EXPECT_EQ(got.size(), 10u);
  }
  for (T x : got) {
    EXPECT_LE(std::fabs(eval(cl, x)), 256 * eps<T>() * (scale(cl, x) + deriv_scale(cl, x)));
  }
}

// Random polynomials checked against sign changes on a fine grid, evaluated in long double from
// the rounded coefficients: every sign change needs a reported root within one grid cell, and
// every reported root needs a small residual. Around a sign change where |p| stays below the
// rounding error of evaluating it in T (4 (n + 1) eps scale), the sign that T computes is not
// reliable; "within one cell" then means one cell beyond that region, widened by the distance
// 4 sqrt(eps) over which a tangency may absorb the sign change. Regions wider than 0.02 are not
// roots that T can locate, and are skipped; in float, degrees above 6 with all roots packed near
// [0, 1] are mostly such regions, so those families stop at 6 there.
TYPED_TEST(RootsTest, RandomPolynomialsAgainstSignChanges) {
  using T = TypeParam;
  constexpr int kGrid = 2000;
  constexpr LD kUnresolved = 0.02;
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(0, 1);
  int sign_changes = 0, skipped = 0;
  std::vector<LD> val(kGrid);
  std::vector<char> noisy(kGrid);
  const LD slack = 4 * std::sqrt(eps<T>());
  for (int trial = 0; trial < 10000; ++trial) {
    const int family = trial % 3;
    const int degree =
        1 + static_cast<int>(rng() % (family == 0 ? kMaxDegree : Traits<T>::kMaxPackedDegree));
    std::vector<LD> cl;
    if (family == 0) {
      for (int i = 0; i <= degree; ++i) cl.push_back(2 * u(rng) - 1);
    } else {
      // Real roots and complex pairs around [0, 1]; the pairs of family 2 nearly touch the axis.
      cl = {0.5 + 4 * u(rng)};
      for (int left = degree; left > 0;) {
        if (left >= 2 && u(rng) < 0.4) {
          cl = times_pair(cl, -0.2 + 1.4 * u(rng), (family == 2 ? 1e-3 : 0.3) * u(rng));
          left -= 2;
        } else {
          cl = times_root(cl, -0.2 + 1.4 * u(rng));
          left -= 1;
        }
      }
    }
    const std::vector<T> c = rounded<T>(cl);
    cl = widened(c);
    const std::vector<T> got = solve(c, T(0), T(1));
    for (T r : got) {
      ASSERT_LE(std::fabs(eval(cl, r)), 256 * eps<T>() * (scale(cl, r) + deriv_scale(cl, r)))
          << "trial " << trial << " root " << r;
    }
    const LD h = LD(1) / (kGrid - 1);
    for (int g = 0; g < kGrid; ++g) {
      val[g] = eval(cl, g * h);
      noisy[g] = std::fabs(val[g]) <= 4 * (degree + 1) * eps<T>() * scale(cl, g * h);
    }
    int last = 0;  // last grid point with p != 0
    for (int g = 1; g < kGrid; ++g) {
      if ((val[last] < 0 && val[g] > 0) || (val[last] > 0 && val[g] < 0)) {
        ++sign_changes;
        int l = last, r = g;
        while (l > 0 && noisy[l]) --l;
        while (r < kGrid - 1 && noisy[r]) ++r;
        if ((r - l) * h > kUnresolved) {
          ++skipped;
        } else {
          const LD lo = (l - 1) * h - slack, hi = (r + 1) * h + slack;
          const bool found =
              std::any_of(got.begin(), got.end(), [&](T x) { return x >= lo && x <= hi; });
          ASSERT_TRUE(found) << "trial " << trial << " degree " << degree << ": sign change in ["
                             << last * h << ", " << g * h << "]";
        }
      }
      if (val[g] != 0) last = g;
    }
  }
  EXPECT_GT(sign_changes, 10000);
  EXPECT_LE(skipped, Traits<T>::kMaxSkipped * sign_changes);
  this->RecordProperty("grid_sign_changes", sign_changes);
  this->RecordProperty("unlocatable_sign_changes", skipped);
}

}  // namespace
