// The Bézout path for systems whose numerical u-degree is below the generated one (flat normals,
// truncated terms). The generated matrix would then be singular for every v, so the matrix is
// rebuilt here at the actual degree and its determinant expanded by memoised minors.
#pragma once

#include <vector>

namespace specpoly {

// coefficient of u^i v^j in row-major rows[i][j]; returns det R(v) coefficients in det (resized).
// n is the actual u-degree (matrix size), dv the largest v-degree of any coefficient row.
template <typename Scalar>
void reduced_determinant(const std::vector<std::vector<Scalar>>& a,
                         const std::vector<std::vector<Scalar>>& b, int n,
                         std::vector<Scalar>& det);

}  // namespace specpoly
