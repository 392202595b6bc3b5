// The SIMD-lane Bézout determinants against an independent route: the same Chionh-Zhang-Goldman
// matrix assembled entry by entry from its closed form and factorised by Eigen's LU in long
// double, one v at a time. Lanes pick pivots independently, so the v values are spread to make
// them disagree; the same holds with a preferred row order (threshold pivoting). Random Bézout
// matrices are often ill-conditioned, so each comparison allows the error its condition number
// implies (from an SVD) and skips signs it cannot determine.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "specpoly/bezout_lanes.hpp"

namespace {

template <typename Scalar>
specpoly::Rows<Scalar> random_rows(std::mt19937& g, int du, int dv) {
  std::uniform_real_distribution<double> d(-1, 1);
  std::vector<Scalar> c(size_t(du + 1) * size_t(dv + 1));
  for (auto& x : c) x = Scalar(d(g));
  return specpoly::Rows<Scalar>::dense(du, dv, std::move(c));
}

struct Reference {
  int sign = 0;
  double log2 = 0;
  double condition = 0;
};

// B[i][j] = sum over k <= min(i, n - 1 - j) of a_(i-k) b_(j+1+k) - b_(i-k) a_(j+1+k), i <= j.
Reference reference(const specpoly::Rows<double>& a, const specpoly::Rows<double>& b, int n,
                    double v) {
  using Long = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  std::vector<long double> av(size_t(n) + 2, 0), bv(size_t(n) + 2, 0);
  long double pv = 1;
  for (int j = 0; j <= std::max(a.dv, b.dv); ++j, pv *= v)
    for (int i = 0; i <= n; ++i) {
      if (i <= a.du && j <= a.dv) av[i] += a.c[size_t(i) * (a.dv + 1) + j] * pv;
      if (i <= b.du && j <= b.dv) bv[i] += b.c[size_t(i) * (b.dv + 1) + j] * pv;
    }
  Long m(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) {
      long double s = 0;
      for (int k = 0; k <= std::min(i, n - 1 - j); ++k)
        s += av[i - k] * bv[j + 1 + k] - bv[i - k] * av[j + 1 + k];
      m(i, j) = m(j, i) = s;
    }
  const Eigen::PartialPivLU<Long> lu(m);
  Reference r;
  r.sign = int(lu.permutationP().determinant());
  for (int i = 0; i < n; ++i) {
    const long double d = lu.matrixLU()(i, i);
    if (d < 0) r.sign = -r.sign;
    r.log2 += double(std::log2(std::abs(d)));
  }
  const Eigen::JacobiSVD<Long> svd(m);
  const auto& sv = svd.singularValues();
  r.condition = double(sv(0) / sv(n - 1));
  return r;
}

// How a test hands the elimination its row order: none (partial pivoting), a fresh hint (the
// first values pivot, the rest prefer their order), or a hint of the reversed rows, which no
// value's pivoting follows, so nearly every step falls back on the search.
enum class Hint { kNone, kLearned, kReversed };

specpoly::PivotHint make_hint(Hint kind, int n) {
  specpoly::PivotHint h;
  if (kind == Hint::kReversed) {
    for (int i = n - 1; i >= 0; --i) h.rows.push_back(i);
    h.sign = (n / 2) % 2 == 0 ? 1 : -1;  // n / 2 transpositions
  }
  return h;
}

void expect_matches_long_double_lu(Hint kind) {
  std::mt19937 g(7);
  int checked_signs = 0;
  for (int n : {1, 2, 5, 8, 15, 22, 31, 46}) {
    const auto a = random_rows<double>(g, n / 2, 6), b = random_rows<double>(g, n, 9);
    std::vector<double> vs;
    for (int i = 0; i < 37; ++i) vs.push_back(-0.5 + 2.0 * i / 36.0);
    std::vector<specpoly::SignedLog<double>> out(vs.size());
    specpoly::PivotHint hint = make_hint(kind, n);
    specpoly::bezout_determinants(a, b, n, vs.data(), int(vs.size()), out.data(), 0,
                                  kind == Hint::kNone ? nullptr : &hint);
    for (size_t i = 0; i < vs.size(); ++i) {
      const Reference ref = reference(a, b, n, vs[i]);
      // Backward-stable elimination: relative error of det about n * condition * epsilon.
      const double relative = 4.0 * n * ref.condition * 1.1e-16;
      if (relative > 0.1) continue;
      ++checked_signs;
      EXPECT_EQ(out[i].sign, ref.sign) << "n " << n << " v " << vs[i];
      EXPECT_NEAR(out[i].log2, ref.log2, 2 * relative + 1e-12 * std::abs(ref.log2))
          << "n " << n << " v " << vs[i] << " condition " << ref.condition;
    }
  }
  EXPECT_GT(checked_signs, 100);  // the conditioning filter must leave most cases in
}

TEST(BezoutLanes, MatchesLongDoubleLuForEverySizeAndLane) {
  expect_matches_long_double_lu(Hint::kNone);
}

TEST(BezoutLanes, PreferredRowOrderMatchesLongDoubleLu) {
  expect_matches_long_double_lu(Hint::kLearned);
}

TEST(BezoutLanes, RowOrderThatNoValueFollowsStillMatchesLongDoubleLu) {
  expect_matches_long_double_lu(Hint::kReversed);
}

// A fresh hint learns the order in which one of the first values pivoted: a permutation of the
// rows, with its parity; a hint of another size is learned again.
TEST(BezoutLanes, HintLearnsAPermutationAndItsParity) {
  std::mt19937 g(13);
  for (int n : {3, 15, 22}) {
    const auto a = random_rows<double>(g, n / 2, 6), b = random_rows<double>(g, n, 9);
    std::vector<double> vs;
    for (int i = 0; i < 20; ++i) vs.push_back(-0.5 + 2.0 * i / 19.0);
    std::vector<specpoly::SignedLog<double>> out(vs.size());
    specpoly::PivotHint hint;
    hint.rows = {0, 1};  // another size's order
    specpoly::bezout_determinants(a, b, n, vs.data(), int(vs.size()), out.data(), 0, &hint);
    ASSERT_EQ(int(hint.rows.size()), n);
    std::vector<int> sorted = hint.rows;
    std::sort(sorted.begin(), sorted.end());
    for (int i = 0; i < n; ++i) EXPECT_EQ(sorted[size_t(i)], i) << "n " << n;
    // Parity by sorting a copy with transpositions.
    std::vector<int> p = hint.rows;
    int sign = 1;
    for (int i = 0; i < n; ++i)
      while (p[size_t(i)] != i) {
        std::swap(p[size_t(i)], p[size_t(p[size_t(i)])]);
        sign = -sign;
      }
    EXPECT_EQ(hint.sign, sign) << "n " << n;
  }
}

// The scan's answers may not depend on the CPU: every lane width it can run gives every lane the
// same sign and log2, bit for bit, whether the lanes' pivots agree (rows swapped by pointer) or
// not (rows swapped by selects).
template <typename Scalar>
void expect_same_bits_at_every_width(Hint kind) {
  std::mt19937 g(11);
  int compared = 0;
  for (int n : {2, 5, 15, 22}) {
    const auto a = random_rows<Scalar>(g, n / 2, 6), b = random_rows<Scalar>(g, n, 9);
    std::vector<Scalar> vs;
    for (int i = 0; i < 37; ++i) vs.push_back(Scalar(-0.5 + 2.0 * i / 36.0));
    // Each width starts from the same hint; a second call follows the order the first learned.
    auto run = [&](int bytes, std::vector<specpoly::SignedLog<Scalar>>& out) {
      out.resize(2 * vs.size());
      specpoly::PivotHint hint = make_hint(kind, n);
      specpoly::PivotHint* h = kind == Hint::kNone ? nullptr : &hint;
      specpoly::bezout_determinants(a, b, n, vs.data(), int(vs.size()), out.data(), bytes, h);
      specpoly::bezout_determinants(a, b, n, vs.data(), int(vs.size()), out.data() + vs.size(),
                                    bytes, h);
    };
    std::vector<specpoly::SignedLog<Scalar>> widest;
    run(0, widest);
    for (const int bytes : {16, 32, 64}) {
      if (bytes > specpoly::native_vector_bytes()) continue;
      std::vector<specpoly::SignedLog<Scalar>> out;
      run(bytes, out);
      for (size_t i = 0; i < out.size(); ++i) {
        const Scalar v = vs[i % vs.size()];
        EXPECT_EQ(out[i].sign, widest[i].sign) << bytes << " bytes, n " << n << " v " << v;
        EXPECT_EQ(std::memcmp(&out[i].log2, &widest[i].log2, sizeof(Scalar)), 0)
            << bytes << " bytes, n " << n << " v " << v << ": " << out[i].log2 << " vs "
            << widest[i].log2;
        ++compared;
      }
    }
  }
  EXPECT_GE(compared, 4 * 37);
}

TEST(BezoutLanes, EveryLaneWidthGivesTheSameBitsInDouble) {
  expect_same_bits_at_every_width<double>(Hint::kNone);
}

TEST(BezoutLanes, EveryLaneWidthGivesTheSameBitsInFloat) {
  expect_same_bits_at_every_width<float>(Hint::kNone);
}

// With a preferred order some lanes of a step keep their row and others search: each lane's
// bits must still not depend on which lanes share its register.
TEST(BezoutLanes, EveryLaneWidthGivesTheSameBitsWithAPreferredOrder) {
  expect_same_bits_at_every_width<double>(Hint::kLearned);
  expect_same_bits_at_every_width<double>(Hint::kReversed);
  expect_same_bits_at_every_width<float>(Hint::kLearned);
}

TEST(BezoutLanes, UnsupportedLaneWidthIsRefusedByName) {
  std::mt19937 g(5);
  const auto a = random_rows<double>(g, 2, 3), b = random_rows<double>(g, 4, 3);
  const double v = 0.5;
  specpoly::SignedLog<double> out;
  for (const int bytes : {8, 24, 128, 2 * specpoly::native_vector_bytes()}) {
    try {
      specpoly::bezout_determinants(a, b, 4, &v, 1, &out, bytes);
      ADD_FAILURE() << bytes << " bytes accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("vector_bytes"), std::string::npos) << e.what();
    }
  }
}

TEST(BezoutLanes, FloatAgreesWithDoubleWhereWellConditioned) {
  std::mt19937 g(3);
  const int n = 8;
  const auto ad = random_rows<double>(g, 4, 4), bd = random_rows<double>(g, n, 4);
  const auto af = specpoly::Rows<float>::dense(ad.du, ad.dv, {ad.c.begin(), ad.c.end()});
  const auto bf = specpoly::Rows<float>::dense(bd.du, bd.dv, {bd.c.begin(), bd.c.end()});
  std::vector<double> vd;
  std::vector<float> vf;
  for (int i = 0; i < 40; ++i) vd.push_back(i / 39.0), vf.push_back(float(i / 39.0));
  std::vector<specpoly::SignedLog<double>> od(vd.size());
  std::vector<specpoly::SignedLog<float>> of(vf.size());
  specpoly::bezout_determinants(ad, bd, n, vd.data(), int(vd.size()), od.data());
  specpoly::bezout_determinants(af, bf, n, vf.data(), int(vf.size()), of.data());
  for (size_t i = 0; i < vd.size(); ++i) {
    const Reference ref = reference(ad, bd, n, vd[i]);
    // Float: relative error about n * condition * 6e-8.
    const double relative = 4.0 * n * ref.condition * 6e-8;
    if (relative > 0.1) continue;
    EXPECT_EQ(of[i].sign, ref.sign) << "v " << vd[i];
    EXPECT_NEAR(double(of[i].log2), ref.log2, 2 * relative + 1e-6 * std::abs(ref.log2));
  }
}

TEST(BezoutLanes, SingularMatrixIsZeroOrRoundingSized) {
  // a = b: the Bézout matrix of a polynomial with itself vanishes; with fused multiply-adds its
  // entries are rounding residues, so the determinant is zero or some 50 bits per row below the
  // same polynomials' generic one.
  std::mt19937 g(5);
  const auto a = random_rows<double>(g, 6, 3), b = random_rows<double>(g, 6, 3);
  std::vector<double> vs = {0.25, 0.5};
  std::vector<specpoly::SignedLog<double>> same(vs.size()), generic(vs.size());
  specpoly::bezout_determinants(a, a, 6, vs.data(), int(vs.size()), same.data());
  specpoly::bezout_determinants(a, b, 6, vs.data(), int(vs.size()), generic.data());
  for (size_t i = 0; i < vs.size(); ++i) {
    ASSERT_NE(generic[i].sign, 0);
    if (same[i].sign != 0) {
      EXPECT_LT(same[i].log2, generic[i].log2 - 40 * 6);
    }
  }
}

}  // namespace
