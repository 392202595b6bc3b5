#include "specpoly/reduced_resultant.hpp"

#include <algorithm>

namespace specpoly {
namespace {

template <typename Scalar>
using Poly = std::vector<Scalar>;

template <typename Scalar>
Poly<Scalar> mul(const Poly<Scalar>& x, const Poly<Scalar>& y) {
  if (x.empty() || y.empty()) return {};
  Poly<Scalar> out(x.size() + y.size() - 1, Scalar(0));
  for (size_t i = 0; i < x.size(); ++i)
    for (size_t j = 0; j < y.size(); ++j) out[i + j] += x[i] * y[j];
  return out;
}

template <typename Scalar>
Poly<Scalar> axpy(const Poly<Scalar>& x, Scalar s, const Poly<Scalar>& y) {
  Poly<Scalar> out(std::max(x.size(), y.size()), Scalar(0));
  for (size_t i = 0; i < x.size(); ++i) out[i] += x[i];
  for (size_t i = 0; i < y.size(); ++i) out[i] += s * y[i];
  return out;
}

}  // namespace

template <typename Scalar>
std::vector<std::vector<std::vector<Scalar>>> bezout_polynomials(
    const std::vector<std::vector<Scalar>>& a_in, const std::vector<std::vector<Scalar>>& b_in,
    int n) {
  std::vector<Poly<Scalar>> a(a_in), b(b_in);
  a.resize(n + 1);
  b.resize(n + 1);
  // Chionh-Zhang-Goldman, as in the generator.
  std::vector<std::vector<Poly<Scalar>>> r(n, std::vector<Poly<Scalar>>(n));
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j)
      r[i][j] = axpy(mul(a[i], b[j + 1]), Scalar(-1), mul(b[i], a[j + 1]));
  for (int i = 1; i < n - 1; ++i)
    for (int j = i; j < n - 1; ++j) r[i][j] = axpy(r[i][j], Scalar(1), r[i - 1][j + 1]);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < i; ++j) r[i][j] = r[j][i];
  return r;
}

template <typename Scalar>
void reduced_determinant(const std::vector<std::vector<Scalar>>& a,
                         const std::vector<std::vector<Scalar>>& b, int n,
                         std::vector<Scalar>& det) {
  const auto r = bezout_polynomials(a, b, n);
  // Expansion along rows with minors memoised by their column set: O(n 2^n) products.
  const unsigned full = (1u << n) - 1;
  std::vector<Poly<Scalar>> minor(full + 1);
  minor[0] = Poly<Scalar>{Scalar(1)};
  for (unsigned mask = 1; mask <= full; ++mask) {
    const int row = n - __builtin_popcount(mask);
    Poly<Scalar> total;
    int position = 0;
    for (int c = 0; c < n; ++c) {
      if (!(mask & (1u << c))) continue;
      const Scalar sign = (position++ % 2 == 0) ? Scalar(1) : Scalar(-1);
      total = axpy(total, sign, mul(r[row][c], minor[mask & ~(1u << c)]));
    }
    minor[mask] = total;
  }
  det = minor[full];
  if (det.empty()) det.push_back(Scalar(0));
}

template std::vector<std::vector<std::vector<float>>> bezout_polynomials<float>(
    const std::vector<std::vector<float>>&, const std::vector<std::vector<float>>&, int);
template std::vector<std::vector<std::vector<double>>> bezout_polynomials<double>(
    const std::vector<std::vector<double>>&, const std::vector<std::vector<double>>&, int);
template void reduced_determinant<float>(const std::vector<std::vector<float>>&,
                                         const std::vector<std::vector<float>>&, int,
                                         std::vector<float>&);
template void reduced_determinant<double>(const std::vector<std::vector<double>>&,
                                          const std::vector<std::vector<double>>&, int,
                                          std::vector<double>&);

}  // namespace specpoly
