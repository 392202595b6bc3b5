#include "specpoly/bezout_lanes.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

#include "vector_lanes.hpp"

namespace specpoly {
namespace {

using vector_lanes::Lanes;

template <typename Scalar>
void determinants(const Rows<Scalar>& a, const Rows<Scalar>& b, int n, const Scalar* vs, int count,
                  SignedLog<Scalar>* out, Scalar* matrices) {
  using L = Lanes<Scalar>;
  using V = typename L::V;
  using I = typename L::I;
  using Int = std::remove_reference_t<decltype(I{}[0])>;
  constexpr int kWidth = int(sizeof(V) / sizeof(Scalar));
  // Byte storage aligned by hand: the vector types' 64-byte alignment is more than the default
  // allocator promises for every standard library.
  thread_local std::vector<unsigned char> storage;
  const size_t vectors =
      size_t(n) * size_t(n) + 2 * size_t(n + 2) + size_t(std::max(a.dv, b.dv) + 1);
  storage.resize((vectors + 1) * sizeof(V));
  const auto address = reinterpret_cast<std::uintptr_t>(storage.data());
  V* m = reinterpret_cast<V*>((address + sizeof(V) - 1) / sizeof(V) * sizeof(V));
  V* av = m + size_t(n) * n;
  V* bv = av + (n + 2);
  V* pv = bv + (n + 2);
  for (int start = 0; start < count; start += kWidth) {
    V v;
    for (int l = 0; l < kWidth; ++l) v[l] = vs[std::min(start + l, count - 1)];
    const int dv = std::max(a.dv, b.dv);
    pv[0] = V{} + Scalar(1);
    for (int j = 1; j <= dv; ++j) pv[j] = pv[j - 1] * v;
    // Four partial sums per row: one running sum would chain every multiply-add on the last.
    auto at = [&](const Rows<Scalar>& r, V* o) {
      for (int i = 0; i <= n; ++i) {
        V acc[4] = {V{}, V{}, V{}, V{}};
        if (i <= r.du) {
          const Scalar* row = r.c.data() + size_t(i) * (r.dv + 1);
          const int width = r.width[size_t(i)];
          int j = 0;
          for (; j + 4 <= width; j += 4)
            for (int q = 0; q < 4; ++q) acc[q] += row[j + q] * pv[j + q];
          for (; j < width; ++j) acc[0] += row[j] * pv[j];
        }
        o[i] = (acc[0] + acc[1]) + (acc[2] + acc[3]);
      }
    };
    at(a, av);
    at(b, bv);
    for (int i = 0; i < n; ++i)
      for (int j = i; j < n; ++j) m[i * n + j] = av[i] * bv[j + 1] - bv[i] * av[j + 1];
    for (int i = 1; i < n - 1; ++i)
      for (int j = i; j < n - 1; ++j) m[i * n + j] += m[(i - 1) * n + j + 1];
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < i; ++j) m[i * n + j] = m[j * n + i];
    if (matrices)
      for (int l = 0; l < kWidth && start + l < count; ++l)
        for (int e = 0; e < n * n; ++e) matrices[size_t(start + l) * n * n + e] = m[e][l];

    // Gaussian elimination with partial pivoting in every lane. Rows are reached through
    // pointers: when every lane picks the same pivot row (neighbouring v mostly do), the
    // exchange is a pointer swap; otherwise rows are exchanged per lane by selects.
    V* row[kMaxOrder];
    for (int i = 0; i < n; ++i) row[i] = m + size_t(i) * n;
    I sign = I{} + 1, dead = I{}, exponent = I{};
    V mantissa = V{} + Scalar(1);
    for (int k = 0; k < n; ++k) {
      V best = row[k][k] < 0 ? -row[k][k] : row[k][k];
      I p = I{} + Int(k);
      for (int i = k + 1; i < n; ++i) {
        const V x = row[i][k] < 0 ? -row[i][k] : row[i][k];
        const I up = x > best;
        best = up ? x : best;
        p = up ? I{} + Int(i) : p;
      }
      dead |= best == 0;
      sign = p != Int(k) ? -sign : sign;
      bool uniform = true;
      for (int l = 1; l < kWidth; ++l) uniform &= p[l] == p[0];
      if (uniform) {
        std::swap(row[k], row[p[0]]);
      } else {
        // Only the rows some lane picked take part: at most one per lane, found from the lanes'
        // pivot indices rather than by testing every row below k against every lane.
        for (int l = 0; l < kWidth; ++l) {
          const int i = int(p[l]);
          bool first = i != k;
          for (int q = 0; q < l && first; ++q) first = int(p[q]) != i;
          if (!first) continue;
          const I hit = p == Int(i);
          V* top = row[k];
          V* other = row[i];
          for (int j = k; j < n; ++j) {
            const V t = top[j];
            top[j] = hit ? other[j] : t;
            other[j] = hit ? t : other[j];
          }
        }
      }
      const V pivot = dead ? V{} + Scalar(1) : row[k][k];
      sign = pivot < 0 ? -sign : sign;
      mantissa *= pivot < 0 ? -pivot : pivot;
      // Renormalise the running product to [1, 2) every pivot: its exponent moves to an integer.
      I bits;
      std::memcpy(&bits, &mantissa, sizeof bits);
      exponent += ((bits >> L::kBits) & L::kExponentMask) - L::kBias;
      bits = (bits & ~(I{} + (L::kExponentMask << L::kBits))) | (I{} + (Int(L::kBias) << L::kBits));
      std::memcpy(&mantissa, &bits, sizeof bits);
      // Read in place: each entry is loaded once per pass below anyway, and a copy of the row
      // became a `rep movs` whose start-up cost 5% of the elimination.
      const V* pivot_row = row[k];
      const V inverse = Scalar(1) / pivot;
      // Four rows per pass over the pivot row: its loads and the loop's overhead are shared, and
      // every entry is updated by the same operation as one row at a time.
      int i = k + 1;
      for (; i + 4 <= n; i += 4) {
        V* r0 = row[i];
        V* r1 = row[i + 1];
        V* r2 = row[i + 2];
        V* r3 = row[i + 3];
        const V f0 = r0[k] * inverse, f1 = r1[k] * inverse, f2 = r2[k] * inverse,
                f3 = r3[k] * inverse;
        for (int j = k + 1; j < n; ++j) {
          const V p = pivot_row[j];
          r0[j] -= f0 * p;
          r1[j] -= f1 * p;
          r2[j] -= f2 * p;
          r3[j] -= f3 * p;
        }
      }
      for (; i < n; ++i) {
        V* r = row[i];
        const V f = r[k] * inverse;
        for (int j = k + 1; j < n; ++j) r[j] -= f * pivot_row[j];
      }
    }
    for (int l = 0; l < kWidth && start + l < count; ++l) {
      if (dead[l]) {
        out[start + l] = {};
      } else {
        out[start + l] = {int(sign[l]), std::log2(mantissa[l]) + Scalar(exponent[l])};
      }
    }
  }
}

}  // namespace

#define SPECPOLY_CLONES __attribute__((flatten, target_clones("avx512f", "avx2", "default")))

SPECPOLY_CLONES void bezout_determinants(const Rows<double>& a, const Rows<double>& b, int n,
                                         const double* v, int count, SignedLog<double>* out) {
  determinants(a, b, n, v, count, out, static_cast<double*>(nullptr));
}
SPECPOLY_CLONES void bezout_determinants(const Rows<float>& a, const Rows<float>& b, int n,
                                         const float* v, int count, SignedLog<float>* out) {
  determinants(a, b, n, v, count, out, static_cast<float*>(nullptr));
}

template <typename Scalar>
void bezout_matrices(const Rows<Scalar>& a, const Rows<Scalar>& b, int n, const Scalar* v,
                     int count, Scalar* out) {
  std::vector<SignedLog<Scalar>> unused(static_cast<size_t>(count));
  determinants(a, b, n, v, count, unused.data(), out);
}
template void bezout_matrices<float>(const Rows<float>&, const Rows<float>&, int, const float*, int,
                                     float*);
template void bezout_matrices<double>(const Rows<double>&, const Rows<double>&, int, const double*,
                                      int, double*);

}  // namespace specpoly
