// The runtime's own Bézout construction (used when the u-degree drops) on the supplement's
// running example: a = u^3 + v^3 + uv - 1, b = u^2 + v^2 - 2.
#include <gtest/gtest.h>

#include <vector>

#include "specpoly/reduced_resultant.hpp"

namespace {

template <typename Scalar>
class ReducedResultant : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(ReducedResultant, Scalars);

TYPED_TEST(ReducedResultant, RunningExampleDeterminant) {
  using S = TypeParam;
  // rows[i][j]: coefficient of u^i v^j.
  const std::vector<std::vector<S>> a = {{-1, 0, 0, 1}, {0, 1}, {}, {1}};
  const std::vector<std::vector<S>> b = {{-2, 0, 1}, {}, {1}};
  std::vector<S> det;
  specpoly::reduced_determinant(a, b, 3, det);
  const std::vector<double> expected = {-7, -8, 10, 6, -5, -2, 2};
  ASSERT_GE(det.size(), expected.size());
  for (size_t i = 0; i < det.size(); ++i) {
    EXPECT_NEAR(double(det[i]), i < expected.size() ? expected[i] : 0.0, 1e-5) << "v^" << i;
  }
}

}  // namespace
