// The C++ library used without Python: analytic single-vertex cases in float and double.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <type_traits>
#include <vector>

#include "specpoly/solver.hpp"
#include "specpoly/validate.hpp"

namespace {

using specpoly::Query;
using specpoly::Triangle;
using specpoly::Vec3;

// A triangle in the plane y = 0 whose front side (geometric normal) is +y.
Triangle flat_triangle() {
  Triangle t;
  t.p = {Vec3<double>{-1, 0, -1}, Vec3<double>{0, 0, 1}, Vec3<double>{1, 0, -1}};
  t.n = {Vec3<double>{0, 1, 0}, Vec3<double>{0, 1, 0}, Vec3<double>{0, 1, 0}};
  return t;
}

template <typename Scalar>
class Solver : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(Solver, Scalars);

double tolerance_of(float) { return 1e-4; }
double tolerance_of(double) { return 1e-10; }

TYPED_TEST(Solver, PlanarMirrorGivesTheMirrorImage) {
  Query q;
  q.chain = "R";
  q.start = {-0.3, 1.0, 0.0};
  q.end = {0.4, 0.5, 0.1};
  q.triangles = {flat_triangle()};
  q.eta = {1.0};
  const auto result = specpoly::solve<TypeParam>(q);
  ASSERT_EQ(result.paths.size(), 1u);
  const auto& x = result.paths[0].vertices[0].position;
  // The image of the start is (-0.3, -1, 0); the line from it to the end meets y = 0 at t = 2/3.
  const double tol = tolerance_of(TypeParam{});
  EXPECT_NEAR(x.x, 1.0 / 6.0, tol);
  EXPECT_NEAR(x.y, 0.0, tol);
  EXPECT_NEAR(x.z, 1.0 / 15.0, tol);
  EXPECT_TRUE(result.stats.reduced_degree);
}

TYPED_TEST(Solver, FlatInterfaceObeysSnell) {
  Query q;
  q.chain = "T";
  q.start = {0.0, 1.0, 0.0};
  q.triangles = {flat_triangle()};
  q.eta = {1.5};
  // Plant x = (0.2, 0, -0.1): from the front (index 1) into the back (index 1.5),
  // sin(in) = 1.5 sin(out).
  const Vec3<double> x{0.2, 0, -0.1};
  const Vec3<double> d = specpoly::normalize(x - q.start);
  const double sin_in = std::sqrt(d.x * d.x + d.z * d.z), sin_out = sin_in / 1.5;
  const double cos_out = std::sqrt(1 - sin_out * sin_out);
  const Vec3<double> tangent = specpoly::normalize(Vec3<double>{d.x, 0, d.z});
  q.end = x + (tangent * sin_out + Vec3<double>{0, -cos_out, 0}) * 2.0;
  const auto result = specpoly::solve<TypeParam>(q);
  ASSERT_EQ(result.paths.size(), 1u);
  const double tol = 10 * tolerance_of(TypeParam{});
  EXPECT_NEAR(result.paths[0].vertices[0].position.x, x.x, tol);
  EXPECT_NEAR(result.paths[0].vertices[0].position.z, x.z, tol);
}

TYPED_TEST(Solver, TotalInternalReflectionHasNoRefractedPath) {
  Query q;
  q.chain = "T";
  // From inside glass (behind the surface) at a grazing 80 degrees: beyond the critical angle.
  q.start = {-std::tan(80 * M_PI / 180), -1.0, 0.0};
  q.end = {2.0, 1.0, 0.0};
  q.triangles = {flat_triangle()};
  q.eta = {1.5};
  const auto result = specpoly::solve<TypeParam>(q);
  EXPECT_TRUE(result.paths.empty());
}

TEST(SolverErrors, UnknownChainAndCounts) {
  Query q;
  q.chain = "RRRRRRRRR";
  q.start = {0, 1, 0};
  q.end = {1, 1, 0};
  q.triangles = {flat_triangle()};
  q.eta = {1.0};
  EXPECT_THROW(specpoly::solve<double>(q), specpoly::QueryError);
  q.chain = "R";
  q.triangles = {flat_triangle(), flat_triangle()};
  EXPECT_THROW(specpoly::solve<double>(q), specpoly::QueryError);
}

// add_path keeps one answer per path: after any sequence of answers no two kept ones lie within
// the merge distance, and each kept one has the lowest residual of the answers merged into it.
template <typename P>
P answer(double u, double v, double residual) {
  specpoly::PathVertex x;
  x.u = u;
  x.v = v;
  P p;
  if constexpr (std::is_same<P, specpoly::Path>::value) {
    p.vertices = {x};
  } else {
    p.vertex = x;
  }
  p.residual = residual;
  return p;
}

template <typename P>
void expect_one_answer_per_path() {
  using specpoly::first_vertex;
  const double same = 1e-3;
  // A and B just over `same` apart; C between them, better than both: one path.
  std::vector<P> paths;
  specpoly::add_path(paths, answer<P>(0.5, 0.25, 3e-7), same);
  specpoly::add_path(paths, answer<P>(0.5012, 0.25, 2e-7), same);
  ASSERT_EQ(paths.size(), 2u);
  specpoly::add_path(paths, answer<P>(0.5006, 0.25, 1e-7), same);
  ASSERT_EQ(paths.size(), 1u);
  EXPECT_EQ(first_vertex(paths[0]).u, 0.5006);
  EXPECT_EQ(paths[0].residual, 1e-7);
  // A worse answer between them changes nothing; an answer already there wins a tie.
  specpoly::add_path(paths, answer<P>(0.5001, 0.2501, 5e-7), same);
  specpoly::add_path(paths, answer<P>(0.5003, 0.2503, 1e-7), same);
  ASSERT_EQ(paths.size(), 1u);
  EXPECT_EQ(first_vertex(paths[0]).u, 0.5006);
  // Random clusters: the invariant after every insertion.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0, 1), jitter(-1.5e-3, 1.5e-3);
  for (int trial = 0; trial < 200; ++trial) {
    paths.clear();
    double lowest = 1;
    for (int k = 0; k < 12; ++k) {
      const double residual = unit(rng);
      lowest = std::min(lowest, residual);
      specpoly::add_path(paths, answer<P>(0.5 + jitter(rng), 0.25 + jitter(rng), residual), same);
      for (size_t i = 0; i < paths.size(); ++i)
        for (size_t j = i + 1; j < paths.size(); ++j) {
          const auto &a = first_vertex(paths[i]), &b = first_vertex(paths[j]);
          ASSERT_FALSE(std::abs(a.u - b.u) < same && std::abs(a.v - b.v) < same)
              << "trial " << trial << ": one path kept twice";
        }
    }
    double kept_lowest = 1;
    for (const P& p : paths) kept_lowest = std::min(kept_lowest, p.residual);
    EXPECT_EQ(kept_lowest, lowest) << "trial " << trial;
  }
}

TEST(AddPath, KeepsOneAnswerPerPath) {
  expect_one_answer_per_path<specpoly::Path>();
  expect_one_answer_per_path<specpoly::FoundVertex>();
}

}  // namespace
