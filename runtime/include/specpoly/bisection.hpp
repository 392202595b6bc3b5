// The bisection solver: for any chain, the sign of det R(v) from an LU factorisation of the
// Bézout matrix built numerically at v, on a uniform partition of [0, 1] refined by halving.
#pragma once

#include "specpoly/phases.hpp"

namespace specpoly {

// first_a, first_b, when given: the raw coefficient kernel's output for the packed state's own
// system (the batch API computes them in SIMD lanes across tuples); chains that start with T
// have several systems and compute their own.
template <typename Scalar>
void solve_by_bisection(const Query& query, const Options& options, const Phases<Scalar>& phases,
                        TupleState<Scalar>& state, const Scalar* first_a = nullptr,
                        const Scalar* first_b = nullptr);

}  // namespace specpoly
