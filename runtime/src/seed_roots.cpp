#include "specpoly/seed_roots.hpp"

#include <limits>

#include "specpoly/chain_table.hpp"
#include "specpoly/roots.hpp"
#include "specpoly/simd/lane_roots.hpp"

namespace specpoly {
namespace {

// Pieces of the seed window (about 1 wide) down to 2^-7: finer ones separate closer roots, so
// fewer polynomials fall back to find_roots.
constexpr int kDepth = 7;

// Degree-N subdivision of a polynomial of lower or equal degree (its top coefficients zero: the
// degree-N Bernstein form of a lower-degree polynomial is exact); false where it hands back.
template <int N, typename Scalar>
bool subdivide(const Scalar* c, int degree, Scalar lo, Scalar hi, Scalar* roots, int& count) {
  double padded[N + 1] = {};
  for (int i = 0; i <= degree; ++i) padded[i] = double(c[i]);
  simd::LaneRootsOut<double, N> out;
  simd::lane_roots<N, kDepth>(padded, double(lo), double(hi), out,
                              64.0 * double(std::numeric_limits<Scalar>::epsilon()));
  // More roots than the degree would be rounding (and more than the caller has room for).
  if (out.fallback[0] || out.count[0] > degree) return false;
  count = out.count[0];
  for (int r = 0; r < count; ++r) roots[r] = Scalar(out.roots[0][r]);
  return true;
}

}  // namespace

template <typename Scalar>
int seed_roots(const Scalar* c, int degree, Scalar lo, Scalar hi, Scalar* roots) {
  int count = 0;
  // find_roots answers an empty or NaN window, and degree 0, itself.
  const bool settled = degree >= 1 && lo <= hi &&
                       (degree <= 8    ? subdivide<8>(c, degree, lo, hi, roots, count)
                        : degree <= 16 ? subdivide<16>(c, degree, lo, hi, roots, count)
                        : degree <= 24 ? subdivide<24>(c, degree, lo, hi, roots, count)
                        : degree <= kSubdivisionSeedDegree
                            ? subdivide<kSubdivisionSeedDegree>(c, degree, lo, hi, roots, count)
                            : false);
  if (settled) return count;
  return find_roots<Capacity::kSize>(c, degree, lo, hi, roots);
}

template int seed_roots<float>(const float*, int, float, float, float*);
template int seed_roots<double>(const double*, int, double, double, double*);

}  // namespace specpoly
