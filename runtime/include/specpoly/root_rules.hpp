// How the roots of det R(v) are isolated: shared by the scalar root phase (Phases::roots) and the
// batched root stage, which must decide alike. Constants only, so that the per-architecture
// translation units can include it.
#pragma once

#include <limits>

namespace specpoly {

// det R(v) is isolated in double whatever the solver's precision. Float's coefficients are exact
// in double, and float arithmetic alone blurred the sign of det R over so wide a band around its
// roots that 10% (R) to 25% (T) of float tuples fell back from the lanes to find_roots.
//
// A tangential root (an extremum that rounding lifted off zero, two paths about to merge) is
// found within the band of the precision that computed the coefficients: float's is 2^29 times
// double's, and dropping it to double's lost planted T paths in float.
template <typename Scalar>
constexpr double det_touch_tolerance() {
  return 64.0 * double(std::numeric_limits<Scalar>::epsilon());
}

// Depth of the batched isolation's subdivision (simd/lane_roots.hpp): a lane it leaves unsettled
// runs find_roots. In double those lanes hold close root pairs, which finer pieces separate: 2^7
// pieces leave 0.9% of the R and T tuples to find_roots where 2^5 left 3.1%, and R ran 6% faster
// and T 11% (0.441 -> 0.415 and 0.778 -> 0.696 us). Float's are mostly pieces inside its wide
// tangency band, where depth does not help (T: 13.1% at 2^5, 11.8% at 2^7), and the deeper pieces
// made float T 27% slower.
template <typename Scalar>
constexpr int det_lane_depth() {
  return std::numeric_limits<Scalar>::digits > 24 ? 7 : 5;
}

// u-seeds at a v-root are sought this far beyond the triangle's edges, on top of the inside
// tolerance: a v-root is only as accurate as det R's conditioning lets it be, and the u-root it
// gives can then sit just outside the window for a path on an edge or at a corner. The polish
// moves the seed onto the path, and the inside test judges it. (A T path at the corner (0, 1)
// of the stability suite had its u-root between 1e-7 and 1e-6 outside, and was lost at the
// 1e-7 inside tolerance; the bisection solver's seeds already had a margin of 0.01.)
inline constexpr double kSeedWindowMargin = 1e-4;

}  // namespace specpoly
