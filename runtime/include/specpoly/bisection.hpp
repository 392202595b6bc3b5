// The bisection solver: for any chain, the sign of det R(v) from an LU factorisation of the
// Bézout matrix built numerically at v, on a uniform partition of [0, 1] refined by halving.
#pragma once

#include "specpoly/phases.hpp"

namespace specpoly {

template <typename Scalar>
void solve_by_bisection(const Query& query, const Options& options, const Phases<Scalar>& phases,
                        TupleState<Scalar>& state);

}  // namespace specpoly
