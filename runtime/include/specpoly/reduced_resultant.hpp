// The Bézout path for systems whose numerical u-degree is below the generated one (flat normals,
// truncated terms). The generated matrix would then be singular for every v, so the matrix is
// rebuilt here at the actual degree and its determinant expanded by memoised minors.
#pragma once

#include <vector>

namespace specpoly {

// The Chionh-Zhang-Goldman Bézout matrix with polynomial entries: a[i][j] (and b) is the
// coefficient of u^i v^j, n the matrix size (the actual u-degree); entry [i][j][k] is the v^k
// coefficient of R(v)[i][j], the matrix full (symmetric).
template <typename Scalar>
std::vector<std::vector<std::vector<Scalar>>> bezout_polynomials(
    const std::vector<std::vector<Scalar>>& a, const std::vector<std::vector<Scalar>>& b, int n);

// coefficient of u^i v^j in row-major rows[i][j]; returns det R(v) coefficients in det (resized).
// n is the actual u-degree (matrix size), dv the largest v-degree of any coefficient row.
template <typename Scalar>
void reduced_determinant(const std::vector<std::vector<Scalar>>& a,
                         const std::vector<std::vector<Scalar>>& b, int n,
                         std::vector<Scalar>& det);

}  // namespace specpoly
