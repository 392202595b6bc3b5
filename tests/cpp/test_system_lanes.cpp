// The bisection solver's systems in SIMD lanes (a lane per square-root bin and index ratio of one
// tuple, or per tuple in the batch API) against the scalar kernels they replace: the kernels bit
// for bit, in every architecture this processor runs, float and double; and the answers with the
// lanes on and off.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "batch/lane_stages.hpp"
#include "specpoly/batch_solver.hpp"
#include "specpoly/chain_table.hpp"
#include "specpoly/solver.hpp"
#include "specpoly/validate.hpp"

using namespace specpoly;

namespace {

std::vector<std::string> archs() {
  std::vector<std::string> out = {"scalar"};
  for (const char* a : {"avx2", "avx512"}) {
    try {
      batch::select_stages<double>(a);
      out.push_back(a);
    } catch (const QueryError&) {
    }
  }
  return out;
}

template <typename Scalar>
class SystemLanes : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(SystemLanes, Scalars);

TYPED_TEST(SystemLanes, KernelsMatchTheScalarKernelsBitForBit) {
  using Scalar = TypeParam;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> sym(-1, 1);
  int compared = 0;
  for (const std::string& arch : archs()) {
    const batch::LaneStages<Scalar> stages = batch::select_stages<Scalar>(arch);
    for (const std::string chain : {"RR", "RT", "TR", "TT", "RRR"}) {
      const ChainKernels<Scalar>& k = *find_chain<Scalar>(chain);
      // Every count a call can take, so that partly filled lane groups are covered.
      for (int count = 1; count <= stages.lanes; count += std::max(1, stages.lanes / 3)) {
        std::vector<Scalar> in(size_t(count * k.input_count));
        for (auto& x : in) x = Scalar(sym(rng));
        std::vector<Scalar> a(size_t(count * k.terms_a)), b(size_t(count * k.terms_b));
        ASSERT_TRUE(stages.systems(chain_index(chain), count, in.data(), a.data(), b.data()));
        std::vector<Scalar> sa(size_t(k.terms_a)), sb(size_t(k.terms_b)),
            scratch(size_t(k.scratch) + 1);
        for (int i = 0; i < count; ++i) {
          k.coefficients(in.data() + i * k.input_count, sa.data(), sb.data(), scratch.data());
          for (int t = 0; t < k.terms_a; ++t)
            ASSERT_EQ(a[size_t(i * k.terms_a + t)], sa[size_t(t)])
                << chain << " " << arch << " system " << i << " a term " << t;
          for (int t = 0; t < k.terms_b; ++t)
            ASSERT_EQ(b[size_t(i * k.terms_b + t)], sb[size_t(t)])
                << chain << " " << arch << " system " << i << " b term " << t;
          ++compared;
        }
      }
    }
  }
  EXPECT_GT(compared, 8);
}

TEST(SystemLanesChains, OnlyMultiVertexChainsHaveThem) {
  const batch::LaneStages<double> stages = batch::select_stages<double>("auto");
  std::vector<double> in(Capacity::kInputs), a(Capacity::kTerms), b(Capacity::kTerms);
  for (const std::string chain : {"R", "T"})
    EXPECT_FALSE(stages.systems(chain_index(chain), 1, in.data(), a.data(), b.data())) << chain;
}

// A glass slab (TT: through both faces) or a glass sheet over a mirror (TR), with perturbed
// vertex normals; the end is on the far side of the last surface.
Query layered(const std::string& chain, std::mt19937& rng) {
  std::uniform_real_distribution<double> sym(-1, 1);
  auto triangle = [&](double y, double tilt) {
    Triangle t;
    t.p = {Vec3<double>{-1.5, y, -1.5}, Vec3<double>{1.5, y, -1.5}, Vec3<double>{0, y, 1.5}};
    for (auto& n : t.n) n = normalize(Vec3<double>{tilt * sym(rng), 1, tilt * sym(rng)});
    return t;
  };
  Query q;
  q.chain = chain;
  q.triangles = {triangle(0, 0.2), triangle(-0.4, 0.2)};
  q.eta = {1.5, chain == "TT" ? 1 / 1.5 : 1.0};
  q.start = {0.3 * sym(rng), 1.5, 0.3 * sym(rng)};
  q.end = {0.3 * sym(rng), chain == "TT" ? -1.5 : 1.2, 0.3 * sym(rng)};
  return q;
}

TYPED_TEST(SystemLanes, SolverAnswersAreTheSameWithAndWithoutLanes) {
  using Scalar = TypeParam;
  std::mt19937 rng(5);
  int paths = 0;
  for (const std::string chain : {"TR", "TT"})
    for (int i = 0; i < 4; ++i) {
      const Query q = layered(chain, rng);
      Options off;
      off.system_lanes = false;
      const Result with = solve<Scalar>(q), without = solve<Scalar>(q, off);
      ASSERT_EQ(with.paths.size(), without.paths.size()) << chain << " " << i;
      for (size_t p = 0; p < with.paths.size(); ++p)
        for (size_t v = 0; v < with.paths[p].vertices.size(); ++v) {
          EXPECT_EQ(with.paths[p].vertices[v].u, without.paths[p].vertices[v].u);
          EXPECT_EQ(with.paths[p].vertices[v].v, without.paths[p].vertices[v].v);
        }
      EXPECT_EQ(with.stats.systems, without.stats.systems);
      EXPECT_EQ(with.stats.v_roots, without.stats.v_roots);
      EXPECT_EQ(with.stats.det_evaluations, without.stats.det_evaluations);
      paths += int(with.paths.size());
    }
  EXPECT_GT(paths, 4);
}

// Two facing mirrors (RR), or a mirror facing a glass sheet (RT), with perturbed vertex normals;
// start and end between them (RR) or start between and end beyond the glass (RT).
Query facing(const std::string& chain, std::mt19937& rng) {
  std::uniform_real_distribution<double> sym(-1, 1);
  auto triangle = [&](double y, double facing_y) {
    Triangle t;
    t.p = {Vec3<double>{-1.5, y, -1.5}, Vec3<double>{1.5, y, -1.5}, Vec3<double>{0, y, 1.5}};
    for (auto& n : t.n) n = normalize(Vec3<double>{0.2 * sym(rng), facing_y, 0.2 * sym(rng)});
    return t;
  };
  Query q;
  q.chain = chain;
  q.triangles = {triangle(0, -1), triangle(-1, 1)};
  q.eta = {1.0, chain == "RT" ? 1.5 : 1.0};
  q.start = {0.4 * sym(rng), -0.5, 0.4 * sym(rng)};
  q.end = {0.4 * sym(rng), chain == "RT" ? -2.0 : -0.5, 0.4 * sym(rng)};
  return q;
}

// The batch API puts the coefficient kernels of several multi-vertex tuples side by side in
// lanes: its answers must be solve()'s bits, in every architecture and lane group filling.
TYPED_TEST(SystemLanes, BatchApiAnswersAreSolveAnswers) {
  using Scalar = TypeParam;
  const Precision precision =
      sizeof(Scalar) == sizeof(float) ? Precision::kFloat : Precision::kDouble;
  std::mt19937 rng(9);
  int paths = 0;
  for (const std::string chain : {"RR", "RT"}) {
    std::vector<Query> queries;
    for (int i = 0; i < 21; ++i) queries.push_back(facing(chain, rng));
    for (const std::string& arch : archs()) {
      BatchOptions batch;
      batch.arch = arch;
      batch.batch = 7;  // lane groups cut short at every task's end
      const std::vector<Result> batched = solve_batch(queries, precision, Options{}, batch);
      ASSERT_EQ(batched.size(), queries.size());
      for (size_t i = 0; i < queries.size(); ++i) {
        const Result single = solve<Scalar>(queries[i]);
        ASSERT_EQ(batched[i].paths.size(), single.paths.size()) << chain << " " << arch << " " << i;
        for (size_t p = 0; p < single.paths.size(); ++p)
          for (size_t v = 0; v < single.paths[p].vertices.size(); ++v) {
            EXPECT_EQ(batched[i].paths[p].vertices[v].u, single.paths[p].vertices[v].u);
            EXPECT_EQ(batched[i].paths[p].vertices[v].v, single.paths[p].vertices[v].v);
          }
        EXPECT_EQ(batched[i].stats.v_roots, single.stats.v_roots);
        EXPECT_EQ(batched[i].stats.det_evaluations, single.stats.det_evaluations);
        paths += int(single.paths.size());
      }
    }
  }
  EXPECT_GT(paths, 20);
}

}  // namespace
