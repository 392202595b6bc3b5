// Dense bivariate polynomial operations for generated kernels of large systems. A polynomial of
// total degree D stores the u^i v^j coefficient (i + j <= D) at index(i, j, D), row by row in i,
// so each row is contiguous in j and the inner loops vectorise.
#pragma once

namespace specpoly::dense {

constexpr int size(int degree) { return (degree + 1) * (degree + 2) / 2; }
constexpr int index(int i, int j, int degree) { return i * (degree + 1) - i * (i - 1) / 2 + j; }

template <typename Scalar>
inline void variable_u(Scalar* out) {
  out[0] = Scalar(0), out[1] = Scalar(0), out[2] = Scalar(1);  // index(1, 0, 1) == 2
}

template <typename Scalar>
inline void variable_v(Scalar* out) {
  out[0] = Scalar(0), out[1] = Scalar(1), out[2] = Scalar(0);
}

template <int D, typename Scalar>
inline void negate(const Scalar* a, Scalar* out) {
  for (int k = 0; k < size(D); ++k) out[k] = -a[k];
}

template <int D, typename Scalar>
inline void scale(Scalar s, const Scalar* a, Scalar* out) {
  for (int k = 0; k < size(D); ++k) out[k] = s * a[k];
}

// out = poly_sign * a + scalar_sign * s
template <int D, typename Scalar>
inline void add_scalar(const Scalar* a, Scalar s, Scalar poly_sign, Scalar scalar_sign,
                       Scalar* out) {
  for (int k = 0; k < size(D); ++k) out[k] = poly_sign * a[k];
  out[0] += scalar_sign * s;
}

// out = a + sign * b, of degree max(DA, DB)
template <int DA, int DB, typename Scalar>
inline void add(const Scalar* __restrict a, const Scalar* __restrict b, Scalar sign,
                Scalar* __restrict out) {
  constexpr int D = DA > DB ? DA : DB;
  for (int k = 0; k < size(D); ++k) out[k] = Scalar(0);
  for (int i = 0; i <= DA; ++i)
    for (int j = 0; i + j <= DA; ++j) out[index(i, j, D)] += a[index(i, j, DA)];
  for (int i = 0; i <= DB; ++i)
    for (int j = 0; i + j <= DB; ++j) out[index(i, j, D)] += sign * b[index(i, j, DB)];
}

// out = a * b, of degree DA + DB. The generated programs write every result to a fresh temporary,
// so out never aliases an operand; saying so lets the row updates vectorise.
template <int DA, int DB, typename Scalar>
inline void multiply(const Scalar* __restrict a, const Scalar* __restrict b,
                     Scalar* __restrict out) {
  constexpr int D = DA + DB;
  for (int k = 0; k < size(D); ++k) out[k] = Scalar(0);
  for (int i1 = 0; i1 <= DA; ++i1)
    for (int j1 = 0; i1 + j1 <= DA; ++j1) {
      const Scalar x = a[index(i1, j1, DA)];
      for (int i2 = 0; i2 <= DB; ++i2) {
        Scalar* row = out + index(i1 + i2, j1, D);
        const Scalar* brow = b + index(i2, 0, DB);
        for (int j2 = 0; i2 + j2 <= DB; ++j2) row[j2] += x * brow[j2];
      }
    }
}

}  // namespace specpoly::dense
