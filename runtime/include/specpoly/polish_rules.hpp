// When a polished candidate counts as a solution of (a, b) = 0: shared by the scalar validation
// (Phases::add_candidate) and the batched candidate stage, which must decide alike. Constants
// only, so that the per-architecture translation units can include it.
#pragma once

namespace specpoly {

// A polished candidate must make both polynomials this small relative to their term sizes.
template <typename Scalar>
constexpr double candidate_tolerance() {
  return sizeof(Scalar) == sizeof(float) ? 5e-2 : 1e-5;
}

// A candidate left unconverged by the default steps but within this factor of its term sizes is
// near a root (a near-double one, where Newton only halves the error per step) and gets
// kMorePolishSteps more; spurious candidates sit at residuals near 1.
inline constexpr double kNearRoot = 1e-3;
inline constexpr int kMorePolishSteps = 24;

}  // namespace specpoly
