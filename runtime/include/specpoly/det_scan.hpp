// Every root of det R(v) on an interval, R the Bézout matrix of a(., v) and b(., v): the core of
// the bisection solver. Signs of det R on a uniform partition locate the simple roots; a sampled
// local minimum of |det R| between equal signs is searched for a close pair of roots, which a
// partition coarser than their distance cannot see. All searches advance in lockstep, so each
// step is one batch of SIMD-lane determinant evaluations.
#pragma once

#include <vector>

#include "specpoly/coefficient_rows.hpp"

namespace specpoly {

struct ScanSettings {
  int pieces = 64;      // uniform pieces of the interval
  int iterations = 16;  // most refinement steps per root
  int dent_steps = 6;   // most parabolic steps per local minimum of |det R|
};

// Appends the roots in [lo, hi] to roots; returns the number of determinant evaluations.
template <typename Scalar>
int scan_det_roots(const Rows<Scalar>& a, const Rows<Scalar>& b, int n, Scalar lo, Scalar hi,
                   const ScanSettings& settings, std::vector<Scalar>& roots);

}  // namespace specpoly
