// The seed polish in SIMD lanes against the scalar newton_polish, seed by seed: the bisection
// solver's answers are only unchanged by it if every lane rounds exactly as the scalar polish
// does, whatever its neighbours do and wherever it stops (converged, no longer converging, a
// step too long, a singular Jacobian, or out of steps), at every lane width this CPU runs.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "specpoly/bezout_lanes.hpp"
#include "specpoly/bivariate.hpp"
#include "specpoly/seed_lanes.hpp"

namespace {

using specpoly::Rows;

// A random system of total degrees da and db (the triangular layout of the generated ones, with
// rows of different widths), coefficients of both signs and a few magnitudes.
template <typename Scalar>
Rows<Scalar> random_system(std::mt19937& g, int degree) {
  std::uniform_real_distribution<double> d(-1, 1);
  std::vector<Scalar> c;
  std::vector<std::array<int, 2>> e;
  for (int i = 0; i <= degree; ++i)
    for (int j = 0; i + j <= degree; ++j) {
      c.push_back(Scalar(d(g) * std::pow(4.0, d(g))));
      e.push_back({i, j});
    }
  std::vector<int> flat(2 * e.size());
  for (size_t k = 0; k < e.size(); ++k) flat[2 * k] = e[k][0], flat[2 * k + 1] = e[k][1];
  Rows<Scalar> rows;
  rows.build(c.data(), reinterpret_cast<const int(*)[2]>(flat.data()), int(c.size()));
  return rows;
}

bool same_bits(double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; }
bool same_bits(float x, float y) { return std::memcmp(&x, &y, sizeof x) == 0; }

template <typename Scalar>
void expect_same_bits_as_one_by_one() {
  std::mt19937 g(7);
  std::uniform_real_distribution<double> unit(0, 1);
  int converged = 0, unconverged = 0, compared = 0;
  for (const auto& [da, db] : {std::pair{2, 4}, std::pair{8, 15}, std::pair{5, 11}})
    for (const int steps : {0, 1, 3, 12})
      for (const int count : {1, 7, 8, 9, 16, 17, 37}) {
        const Rows<Scalar> a = random_system<Scalar>(g, da), b = random_system<Scalar>(g, db);
        const size_t n = size_t(count);
        std::vector<Scalar> u(n), v(n);
        for (int k = 0; k < count; ++k)
          u[size_t(k)] = Scalar(unit(g)), v[size_t(k)] = Scalar(unit(g));
        for (const int bytes : {16, 32, 64}) {
          if (bytes > specpoly::native_vector_bytes()) continue;
          std::vector<Scalar> lu = u, lv = v, lf(2 * size_t(count)), ls(2 * size_t(count)),
                              lg(4 * size_t(count));
          specpoly::polish_seeds(a, b, steps, count, lu.data(), lv.data(), lf.data(), ls.data(),
                                 lg.data(), bytes);
          for (int k = 0; k < count; ++k) {
            Scalar su = u[size_t(k)], sv = v[size_t(k)], f[2], size[2], grad[4];
            specpoly::newton_polish(a, b, steps, su, sv, f, size, grad);
            const std::string where = std::to_string(bytes) + "-byte lanes, degrees " +
                                      std::to_string(da) + "/" + std::to_string(db) + ", steps " +
                                      std::to_string(steps) + ", seed " + std::to_string(k) +
                                      " of " + std::to_string(count);
            EXPECT_TRUE(same_bits(su, lu[size_t(k)]))
                << where << ": u " << su << " vs " << lu[size_t(k)];
            EXPECT_TRUE(same_bits(sv, lv[size_t(k)]))
                << where << ": v " << sv << " vs " << lv[size_t(k)];
            for (int i = 0; i < 2; ++i) {
              EXPECT_TRUE(same_bits(f[i], lf[2 * size_t(k) + i])) << where << ": f" << i;
              EXPECT_TRUE(same_bits(size[i], ls[2 * size_t(k) + i])) << where << ": size" << i;
            }
            for (int i = 0; i < 4; ++i)
              EXPECT_TRUE(same_bits(grad[i], lg[4 * size_t(k) + i])) << where << ": gradient " << i;
            const Scalar rounding = Scalar(16) * std::numeric_limits<Scalar>::epsilon();
            const bool done =
                std::abs(f[0]) <= rounding * size[0] && std::abs(f[1]) <= rounding * size[1];
            (done ? converged : unconverged) += steps == 12 && bytes == 16;
            ++compared;
          }
        }
      }
  // The comparisons cover seeds that reach a common root and seeds that stop short of one.
  EXPECT_GT(converged, 10);
  EXPECT_GT(unconverged, 10);
  EXPECT_GT(compared, 900);
}

TEST(SeedLanes, SameBitsAsNewtonPolishOneByOneInDouble) {
  expect_same_bits_as_one_by_one<double>();
}

TEST(SeedLanes, SameBitsAsNewtonPolishOneByOneInFloat) { expect_same_bits_as_one_by_one<float>(); }

}  // namespace
