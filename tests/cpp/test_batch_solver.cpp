// The batch API against the scalar solver: the same paths (count identical, positions equal to
// a stated tolerance) on planted and random tuples, in every SIMD architecture this processor
// runs, in double and float, on one thread and two.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "specpoly/batch_solver.hpp"
#include "specpoly/query_check.hpp"
#include "specpoly/root_rules.hpp"
#include "specpoly/roots.hpp"
#include "specpoly/simd/lane_roots.hpp"
#include "specpoly/solver.hpp"
#include "specpoly/validate.hpp"

using namespace specpoly;

namespace {

Vec3<double> random_unit(std::mt19937& rng) {
  std::normal_distribution<double> g;
  return normalize(Vec3<double>{g(rng), g(rng), g(rng)});
}

// A triangle near the origin with perturbed vertex normals, a start above it, and an end placed
// on the ideal outgoing ray through a random interior point (planted) or anywhere (random).
std::vector<Query> tuples(const std::string& chain, int count, bool planted, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0, 1), sym(-1, 1);
  std::vector<Query> out;
  while (static_cast<int>(out.size()) < count) {
    Query q;
    q.chain = chain;
    Triangle t;
    t.p = {Vec3<double>{-1 + 0.3 * sym(rng), 0.1 * sym(rng), -1 + 0.3 * sym(rng)},
           Vec3<double>{1 + 0.3 * sym(rng), 0.1 * sym(rng), -1 + 0.3 * sym(rng)},
           Vec3<double>{0.3 * sym(rng), 0.1 * sym(rng), 1 + 0.3 * sym(rng)}};
    const Vec3<double> up = normalize(cross(t.p[2] - t.p[0], t.p[1] - t.p[0]));
    for (auto& n : t.n) n = normalize(up + random_unit(rng) * 0.3) * (0.5 + unit(rng));
    q.triangles = {t};
    q.eta = {chain == "T" ? 1.5 : 1.0};
    q.start = Vec3<double>{2 * sym(rng), 1 + 2 * unit(rng), 2 * sym(rng)};
    if (dot(q.start - t.p[0], cross(t.p[1] - t.p[0], t.p[2] - t.p[0])) < 0) q.start.y = -q.start.y;
    if (planted) {
      double u = unit(rng), v = unit(rng);
      if (u + v > 1) u = 1 - u, v = 1 - v;
      const Vec3<double> x = surface_point(t, u, v);
      const Vec3<double> d_in = normalize(x - q.start);
      const double ratio = index_ratio(t, q.start, x, q.eta[0]);
      Vec3<double> d_out;
      if (!specular_direction(chain[0], d_in, normalize(surface_normal(t, u, v)), ratio, d_out))
        continue;
      q.end = x + d_out * (0.5 + 3 * unit(rng));
      // A planted path is one the physics check accepts (a perturbed normal can send the ray
      // through the triangle's own plane).
      if (!check_vertex(chain[0], q.start, x, q.end, t, u, v, q.eta[0], 1e-9).valid) continue;
    } else {
      q.end = Vec3<double>{3 * sym(rng), 3 * sym(rng), 3 * sym(rng)};
    }
    out.push_back(q);
  }
  return out;
}

// Positions agree to this, relative to the unit-sized geometry: double answers are polished to
// rounding on both paths; float's polish stops near float's own accuracy, which on
// ill-conditioned T tuples is a few 1e-4 (tests/test_batch.py says more).
template <typename Scalar>
double position_tolerance() {
  return sizeof(Scalar) == sizeof(float) ? 5e-4 : 1e-9;
}

template <typename Scalar>
void expect_same(const std::vector<Query>& queries, const BatchOptions& batch,
                 bool planted = false) {
  const Precision precision =
      sizeof(Scalar) == sizeof(float) ? Precision::kFloat : Precision::kDouble;
  const std::vector<Result> batched = solve_batch(queries, precision, Options{}, batch);
  ASSERT_EQ(batched.size(), queries.size());
  long paths = 0;
  for (size_t i = 0; i < queries.size(); ++i) {
    const Result scalar = solve<Scalar>(queries[i]);
    ASSERT_EQ(batched[i].paths.size(), scalar.paths.size())
        << queries[i].chain << " tuple " << i << " " << batch.arch << " v roots "
        << batched[i].stats.v_roots << " vs " << scalar.stats.v_roots << ", candidates "
        << batched[i].stats.candidates << " vs " << scalar.stats.candidates;
    for (size_t k = 0; k < scalar.paths.size(); ++k) {
      const PathVertex& a = scalar.paths[k].vertices[0];
      const PathVertex& b = batched[i].paths[k].vertices[0];
      EXPECT_NEAR(a.u, b.u, position_tolerance<Scalar>()) << "tuple " << i;
      EXPECT_NEAR(a.v, b.v, position_tolerance<Scalar>()) << "tuple " << i;
    }
    EXPECT_EQ(batched[i].stats.degenerate, scalar.stats.degenerate);
    // Double finds every planted path (float misses a few ill-conditioned T ones).
    if (planted && sizeof(Scalar) == sizeof(double)) {
      EXPECT_GE(batched[i].paths.size(), 1u) << queries[i].chain << " tuple " << i;
    }
    EXPECT_EQ(batched[i].stats.bezout_size, scalar.stats.bezout_size);
    paths += long(scalar.paths.size());
  }
  EXPECT_GT(paths, 0);
}

std::vector<std::string> archs() {
  std::vector<std::string> out = {"scalar"};
  for (const char* a : {"avx2", "avx512"}) {
    try {
      batch_lanes(Precision::kDouble, a);
      out.push_back(a);
    } catch (const QueryError&) {
    }
  }
  return out;
}

template <typename Scalar>
class BatchSolver : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(BatchSolver, Scalars);

TYPED_TEST(BatchSolver, SameAnswersAsScalarOnPlantedTuples) {
  for (const std::string chain : {"R", "T"}) {
    const auto queries = tuples(chain, 600, true, 7);
    for (const std::string& arch : archs()) {
      BatchOptions b;
      b.arch = arch;
      b.threads = 1;
      expect_same<TypeParam>(queries, b, true);
    }
  }
}

TYPED_TEST(BatchSolver, SameAnswersAsScalarOnRandomTuples) {
  for (const std::string chain : {"R", "T"}) {
    const auto queries = tuples(chain, 600, false, 11);
    for (const std::string& arch : archs()) {
      BatchOptions b;
      b.arch = arch;
      b.threads = 1;
      expect_same<TypeParam>(queries, b);
    }
  }
}

TYPED_TEST(BatchSolver, ThreadsAndOddBatchSizesChangeNothing) {
  const auto queries = tuples("R", 301, true, 5);
  BatchOptions b;
  b.threads = 2;
  b.batch = 37;  // chunks end mid lane group
  expect_same<TypeParam>(queries, b);
}

// The lanes carry the solve: on planted tuples only the rare special cases take a scalar path
// (the counts the benchmark reports), and the flat answers are the list's.
TYPED_TEST(BatchSolver, LanesCarryTheSolveAndFlatAnswersMatch) {
  const Precision precision =
      sizeof(TypeParam) == sizeof(float) ? Precision::kFloat : Precision::kDouble;
  for (const std::string chain : {"R", "T"}) {
    const auto queries = tuples(chain, 800, true, 13);
    BatchTimes times;
    const BatchPaths flat =
        solve_batch_paths(queries, precision, Options{}, BatchOptions{}, &times);
    ASSERT_EQ(times.tuples, long(queries.size()));
    EXPECT_LT(times.validation_scalar, long(queries.size()) / 50) << chain;
    EXPECT_LT(times.reduced, long(queries.size()) / 50) << chain;
    // Float determinants are isolated in double lanes, but with float's wider tangency band
    // (root_rules.hpp): more lanes need find_roots (T: one in eight; one in four when the
    // isolation was in float).
    EXPECT_LT(times.roots_scalar, long(queries.size()) / (precision == Precision::kFloat ? 5 : 8))
        << chain << " " << times.roots_scalar;
    const auto listed = solve_batch(queries, precision);
    ASSERT_EQ(flat.size(), listed.size());
    ASSERT_EQ(flat.offsets.size(), listed.size() + 1);
    for (size_t i = 0; i < listed.size(); ++i) {
      const Result r = flat.result(i);
      ASSERT_EQ(r.paths.size(), listed[i].paths.size());
      for (size_t p = 0; p < r.paths.size(); ++p) {
        EXPECT_EQ(r.paths[p].vertices[0].u, listed[i].paths[p].vertices[0].u);
        EXPECT_EQ(r.paths[p].vertices[0].v, listed[i].paths[p].vertices[0].v);
      }
      EXPECT_EQ(r.stats.candidates, listed[i].stats.candidates);
    }
  }
}

TEST(BatchSolverChains, MultiVertexChainsSolveTupleByTuple) {
  Query q;
  q.chain = "RR";
  Triangle a, c;
  a.p = {Vec3<double>{-1, 0, -1}, Vec3<double>{1, 0, -1}, Vec3<double>{0, 0, 1}};
  a.n = {Vec3<double>{0, 1, 0}, Vec3<double>{0, 1, 0}, Vec3<double>{0, 1, 0}};
  c.p = {Vec3<double>{-1, 2, 1}, Vec3<double>{1, 2, 1}, Vec3<double>{0, 2, -1}};
  c.n = {Vec3<double>{0, -1, 0}, Vec3<double>{0, -1, 0}, Vec3<double>{0, -1, 0}};
  q.triangles = {a, c};
  q.eta = {1, 1};
  q.start = {-0.2, 1, 0};
  q.end = {0.3, 1.2, 0.1};
  const std::vector<Query> queries(5, q);
  const auto batched = solve_batch(queries, Precision::kDouble);
  const Result scalar = solve<double>(q);
  for (const Result& r : batched) EXPECT_EQ(r.paths.size(), scalar.paths.size());
}

TEST(BatchSolverChains, MixedChainsAndUnknownArchAreErrors) {
  auto queries = tuples("R", 2, true, 1);
  queries[1].chain = "T";
  EXPECT_THROW(solve_batch(queries, Precision::kDouble), QueryError);
  BatchOptions b;
  b.arch = "neon";
  EXPECT_THROW(solve_batch(tuples("R", 2, true, 1), Precision::kDouble, Options{}, b), QueryError);
}

// The lockstep root finder alone against find_roots, on polynomials with planted roots in [0, 1]
// (some close pairs) and random ones: the same roots, each lane its own polynomial. At the
// subdivision depth of the runtime's double and float isolation (root_rules.hpp).
// *handed: the lanes handed to find_roots.
template <int Depth>
void expect_matches_find_roots(int* handed) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(0, 1), sym(-1, 1);
  constexpr int N = 8;
  using B = xsimd::batch<double, xsimd::default_arch>;
  constexpr int W = simd::Lanes<B>::kSize;
  int compared = 0, fallbacks = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    double c[W][N + 1];
    for (int l = 0; l < W; ++l) {
      // prod (x - r_i) for planted roots, or random coefficients
      if ((trial + l) % 2 == 0) {
        double p[N + 1] = {1};
        double last = 0;
        for (int i = 0; i < N; ++i) {
          // Every fifth trial has pairs of roots 1e-3 apart.
          const double r = (i % 3 == 2 && trial % 5 == 0) ? last + 1e-3 : 2.4 * unit(rng) - 0.7;
          last = r;
          for (int k = i + 1; k >= 1; --k) p[k] = p[k - 1] - r * p[k];
          p[0] = -r * p[0];
        }
        for (int k = 0; k <= N; ++k) c[l][k] = p[k];
      } else {
        for (int k = 0; k <= N; ++k) c[l][k] = sym(rng);
      }
    }
    B cb[N + 1];
    for (int k = 0; k <= N; ++k) {
      alignas(64) double tmp[W];
      for (int l = 0; l < W; ++l) tmp[l] = c[l][k];
      cb[k] = B::load_aligned(tmp);
    }
    simd::LaneRootsOut<B, N> out;
    simd::lane_roots<N, Depth>(cb, B(0.0), B(1.0), out);
    for (int l = 0; l < W; ++l) {
      double expected[N];
      const int n = find_roots<N>(c[l], N, 0.0, 1.0, expected);
      if (out.fallback[l]) {  // the runtime hands these lanes to find_roots
        ++fallbacks;
        continue;
      }
      ASSERT_EQ(out.count[l], n) << "trial " << trial << " lane " << l;
      // Both are exact to the root's condition: rounding noise 64 eps sum |c_i| x^i, over |p'|.
      for (int i = 0; i < n; ++i) {
        const double x = expected[i];
        double p, dp, size = 0;
        eval_poly_deriv(c[l], N, x, p, dp);
        for (int k = N; k >= 0; --k) size = size * std::abs(x) + std::abs(c[l][k]);
        const double condition = 64 * std::numeric_limits<double>::epsilon() * size / std::abs(dp);
        EXPECT_NEAR(out.roots[l][i], x, 1e-12 + condition) << "trial " << trial << " lane " << l;
      }
      compared += n;
    }
  }
  // Fallbacks are close pairs (every fifth trial plants some) and roots near piece ends: about
  // one lane in six on these polynomials of eight roots each (one in twenty-five for det R(v)).
  EXPECT_LT(fallbacks, 3000 * W / 4) << fallbacks << " of " << 3000 * W;
  EXPECT_GT(compared, 1000);
  *handed = fallbacks;
}

// Double's deeper pieces separate close pairs that float's depth hands to find_roots.
TEST(LaneRoots, MatchesFindRootsPerLaneAtEachDepth) {
  static_assert(det_lane_depth<double>() > det_lane_depth<float>(), "double splits deeper");
  int deep = 0, shallow = 0;
  expect_matches_find_roots<det_lane_depth<double>()>(&deep);
  expect_matches_find_roots<det_lane_depth<float>()>(&shallow);
  EXPECT_LT(deep, shallow);
  std::printf("fallback lanes: %d at depth %d, %d at depth %d\n", deep, det_lane_depth<double>(),
              shallow, det_lane_depth<float>());
}

// A lane's roots, count and fallback flag are a function of its own polynomial: the same bits
// whichever lane it sits in and whatever its neighbours need (more brackets, deeper pieces, more
// Newton steps, find_roots). (Float lanes: test_batch.py's batch-independence test.)
template <typename S, int Depth>
void expect_lanes_independent() {
  constexpr int N = 8;
  using B = xsimd::batch<S, xsimd::default_arch>;
  constexpr int W = simd::Lanes<B>::kSize;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(0, 1), sym(-1, 1);
  auto solve = [](const S(*c)[N + 1], simd::LaneRootsOut<B, N>& out) {
    B cb[N + 1];
    for (int k = 0; k <= N; ++k) {
      alignas(64) S tmp[W];
      for (int l = 0; l < W; ++l) tmp[l] = c[l][k];
      cb[k] = B::load_aligned(tmp);
    }
    simd::lane_roots<N, Depth>(cb, B(S(-0.01)), B(S(1.01)), out);
  };
  for (int trial = 0; trial < 500; ++trial) {
    S c[W][N + 1];
    for (int l = 0; l < W; ++l) {
      // Planted roots (some close pairs) or random coefficients: lanes of different needs.
      double p[N + 1] = {1};
      for (int i = 0; i < N; ++i) {
        const double r = (l + trial) % 3 == 0 ? 0.5 + 1e-3 * i : 2.4 * unit(rng) - 0.7;
        for (int k = i + 1; k >= 1; --k) p[k] = p[k - 1] - r * p[k];
        p[0] = -r * p[0];
      }
      for (int k = 0; k <= N; ++k) c[l][k] = S((l + trial) % 2 ? sym(rng) : p[k]);
    }
    simd::LaneRootsOut<B, N> together;
    solve(c, together);
    for (int l = 0; l < W; ++l) {
      // Lane l's polynomial at lane (l + 1) % W, next to copies of a fixed neighbour.
      S moved[W][N + 1];
      for (int m = 0; m < W; ++m)
        for (int k = 0; k <= N; ++k) moved[m][k] = k == m % (N + 1) ? S(1) : S(0.25);
      const int at = (l + 1) % W;
      for (int k = 0; k <= N; ++k) moved[at][k] = c[l][k];
      simd::LaneRootsOut<B, N> alone;
      solve(moved, alone);
      ASSERT_EQ(alone.fallback[at], together.fallback[l]) << "trial " << trial << " lane " << l;
      if (together.fallback[l]) continue;
      ASSERT_EQ(alone.count[at], together.count[l]) << "trial " << trial << " lane " << l;
      for (int i = 0; i < together.count[l]; ++i)
        EXPECT_EQ(alone.roots[at][i], together.roots[l][i]) << "trial " << trial << " lane " << l;
    }
  }
}

TEST(LaneRoots, LaneAnswersDoNotDependOnTheBatch) {
  expect_lanes_independent<double, det_lane_depth<double>()>();
  expect_lanes_independent<double, det_lane_depth<float>()>();
}

}  // namespace

// The threads test their own tuples' geometry, and the error names the batch's first bad tuple
// whichever task meets a bad one first: in the lanes (R), the multi-vertex lanes (RR) and the
// scalar solver (arch none), on one thread and on two.
TEST(BatchSolverChains, FirstBadTupleIsNamedOnEveryThreadCount) {
  for (const std::string chain : {"R", "RR"})
    for (const std::string arch : {"auto", "none"})
      for (const int threads : {1, 2}) {
        auto queries = tuples("R", 40, true, 3);
        if (chain == "RR")
          for (Query& q : queries) {
            Triangle second = q.triangles[0];
            for (auto& p : second.p) p.y += 3;
            for (auto& n : second.n) n = n * -1.0;
            q.chain = chain;
            q.triangles.push_back(second);
            q.eta.push_back(1.0);
          }
        queries[37].eta[0] = -1;
        queries[22].end.y = std::nan("");
        queries[21].start.x = std::nan("");
        BatchOptions b;
        b.threads = threads;
        b.batch = 4;
        b.arch = arch;
        try {
          solve_batch(queries, Precision::kDouble, Options{}, b);
          ADD_FAILURE() << "no error for " << chain << " " << arch << " " << threads;
        } catch (const QueryError& e) {
          EXPECT_STREQ(e.what(), "starts[21]: values must be finite")
              << chain << " " << arch << " " << threads;
        }
      }
}

// The zero-area bound (twice the area against 1e-12 of the longest edge squared) holds at every
// scale: thin triangles straddle it by 1e-7 and by 3e-2 relative, from where the squares leave
// the normal range (1e-75) to where they overflow (1e100 and up; a flat triangle passed there
// before the edges were scaled). The batch threads' test (query_geometry_ok) and the throwing
// check agree on each, and on non-finite values in every field.
TEST(BatchSolverChains, ZeroAreaBoundHoldsAtEveryScale) {
  auto passes_check = [](const Query& q) {
    try {
      check_query_geometry(q);
      return true;
    } catch (const QueryError&) {
      return false;
    }
  };
  Query q = tuples("R", 1, true, 5)[0];
  // 2^-100 and 2^100 bound the range the check takes unscaled; just outside it scales.
  for (const double s : {3e-76, 1e-75, 3e-75, 1e-70, 1e-60, 0x1.fp-101, 0x1p-100, 1e-3, 1.0, 1e3,
                         0x1p100, 0x1.01p100, 1e100, 1e150})
    for (const double step : {1e-7, 0.03})
      for (int k = -20; k <= 20; ++k) {
        // Twice the area over the longest edge squared is h: p2 sits h above the middle of p0 p1.
        const double h = 1e-12 * (1 + step * k);
        q.triangles[0].p = {Vec3<double>{0, 0, 0}, Vec3<double>{s, 0, 0},
                            Vec3<double>{0.5 * s, h * s, 0}};
        const bool ok = query_geometry_ok(q);
        EXPECT_EQ(ok, passes_check(q)) << "scale " << s << " step " << step << " k " << k;
        if (k != 0) {
          EXPECT_EQ(ok, k > 0) << "scale " << s << " step " << step << " k " << k;
        }
      }
  q = tuples("R", 1, true, 5)[0];
  EXPECT_TRUE(query_geometry_ok(q));
  for (int field = 0; field < 5; ++field)
    for (const double bad : {std::nan(""), double(INFINITY), -double(INFINITY)}) {
      Query b = q;
      if (field == 0) b.start.z = bad;
      if (field == 1) b.end.x = bad;
      if (field == 2) b.triangles[0].p[2].y = bad;
      if (field == 3) b.triangles[0].n[1].z = bad;
      if (field == 4) b.eta[0] = bad;
      EXPECT_FALSE(query_geometry_ok(b)) << field << " " << bad;
      EXPECT_FALSE(passes_check(b)) << field << " " << bad;
    }
}

// Bad geometry is an error naming its field, in a single solve and in a batch (where the field
// is named as the Python batch arrays are), not a silently empty "degenerate" answer.
TEST(BatchSolverChains, BadGeometryIsNamedNotSolved) {
  const auto good = tuples("R", 6, true, 2);
  auto expect_error = [](const std::vector<Query>& queries, const std::string& message) {
    try {
      solve_batch(queries, Precision::kDouble);
      ADD_FAILURE() << "no error for " << message;
    } catch (const QueryError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(message, 0), 0u) << e.what();
    }
  };
  auto bad = good;
  bad[3].start.y = std::nan("");
  expect_error(bad, "starts[3]: values must be finite");
  bad = good;
  bad[4].end.x = INFINITY;
  expect_error(bad, "ends[4]: values must be finite");
  bad = good;
  bad[2].triangles[0].n[1] = Vec3<double>{0, 0, 0};
  expect_error(bad, "triangles[2, 0]: zero normal at corner 1");
  bad = good;
  bad[5].triangles[0].p[2] = bad[5].triangles[0].p[0];
  expect_error(bad, "triangles[5, 0]: zero-area (degenerate) triangle");
  bad = good;
  bad[1].eta[0] = 0;
  expect_error(bad, "eta[1, 0]: must be finite and > 0");
  Query one = good[0];
  one.triangles[0].p[0].z = std::nan("");
  try {
    solve<double>(one);
    ADD_FAILURE() << "no error for a NaN corner";
  } catch (const QueryError& e) {
    EXPECT_STREQ(e.what(), "triangles[0]: values must be finite");
  }
  // The good tuples still solve, as one by one.
  const auto answers = solve_batch(good, Precision::kDouble);
  size_t paths = 0;
  for (size_t i = 0; i < good.size(); ++i) {
    EXPECT_EQ(answers[i].paths.size(), solve<double>(good[i]).paths.size());
    paths += answers[i].paths.size();
  }
  EXPECT_GT(paths, 0u);
}
