// The real roots of one constraint in u at a root v of det R(v), on the seed window: the bisection
// solver's u-seeds.
#pragma once

namespace specpoly {

// Degrees up to this are isolated by Bernstein subdivision; higher ones by find_roots.
inline constexpr int kSubdivisionSeedDegree = 32;

// The real roots of c[0] + ... + c[degree] u^degree on [lo, hi], ascending, into roots (room for
// degree of them); returns their count. find_roots' answer, found faster where the degree allows:
// the subdivision of simd/lane_roots.hpp at one lane, in double, with this precision's tangency
// band, settles a polynomial whose every piece is clear-cut (its roots then agree with
// find_roots' to about 1e-9), and hands the rest (close pairs, tangencies, rounding noise) to
// find_roots.
template <typename Scalar>
int seed_roots(const Scalar* c, int degree, Scalar lo, Scalar hi, Scalar* roots);

}  // namespace specpoly
