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

// How a call eliminates: with kPredicted, by threshold pivoting in the preferred `order` (of
// parity order_sign); otherwise by partial pivoting, and then `recorded`, if set, receives the
// order in which value `record` was eliminated.
struct Plan {
  const int* order = nullptr;
  int order_sign = 1;
  int record = -1;
  int* recorded = nullptr;
};

template <typename Scalar, int kBytes, bool kPredicted>
void determinants(const Rows<Scalar>& a, const Rows<Scalar>& b, int n, const Scalar* vs, int count,
                  SignedLog<Scalar>* out, Scalar* matrices, const Plan& plan) {
  using L = Lanes<Scalar, kBytes>;
  using V = typename L::V;
  using I = typename L::I;
  using Int = std::remove_reference_t<decltype(I{}[0])>;
  constexpr int kWidth = L::kWidth;
  // Byte storage aligned by hand: the vector types' alignment (up to 64 bytes) is more than the
  // default allocator promises for every standard library.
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
    // The recurrence m[i][j] = d[i][j] + m[i - 1][j + 1], d[i][j] = a_i b_(j+1) - b_i a_(j+1),
    // along each anti-diagonal i + j = s from its first entry on or above the diagonal, with
    // the running sum in a register, and each entry stored once on either side of the diagonal
    // (R is symmetric): a pass for d, one for the sums and one for the mirror stored every entry
    // three times. The same additions in the same order.
    for (int s = 0; s <= 2 * (n - 1); ++s) {
      int i = std::max(0, s - (n - 1));
      V sum = av[i] * bv[s - i + 1] - bv[i] * av[s - i + 1];
      for (;;) {
        const int j = s - i;
        m[i * n + j] = sum;
        m[j * n + i] = sum;
        if (2 * ++i > s) break;
        const V d = av[i] * bv[s - i + 1] - bv[i] * av[s - i + 1];
        sum = d + sum;
      }
    }
    if (matrices)
      for (int l = 0; l < kWidth && start + l < count; ++l)
        for (int e = 0; e < n * n; ++e) matrices[size_t(start + l) * n * n + e] = m[e][l];

    // Gaussian elimination with partial pivoting in every lane (or threshold pivoting in a
    // preferred order, kPredicted: see PivotHint). Rows are reached through
    // pointers: when every lane picks the same pivot row (neighbouring v mostly do), the
    // exchange is a pointer swap; otherwise rows are exchanged per lane by selects.
    V* row[kMaxOrder];
    for (int i = 0; i < n; ++i) row[i] = m + size_t(kPredicted ? plan.order[i] : i) * n;
    I sign = I{} + Int(kPredicted ? plan.order_sign : 1), dead = I{}, exponent = I{};
    // The lane whose exchanges are recorded in this pass, if any.
    const int record_lane =
        !kPredicted && plan.recorded && plan.record >= start && plan.record < start + kWidth
            ? plan.record - start
            : -1;
    if (record_lane >= 0)
      for (int i = 0; i < n; ++i) plan.recorded[i] = i;
    V mantissa = V{} + Scalar(1);
    // Renormalises the running product to [1, 2) every pivot: its exponent moves to an integer.
    auto normalise = [&] {
      I bits;
      std::memcpy(&bits, &mantissa, sizeof bits);
      exponent += ((bits >> L::kBits) & L::kExponentMask) - L::kBias;
      bits = (bits & ~(I{} + (L::kExponentMask << L::kBits))) | (I{} + (Int(L::kBias) << L::kBits));
      std::memcpy(&mantissa, &bits, sizeof bits);
    };
    // Pivot search on column k among rows k.., the exchange of columns `from`.. of the rows, and
    // the pivot's factor in the determinant; sets `inverse` to 1 / pivot (a pivot of 1 in a lane
    // already singular). Not a returned vector: a lambda's vector return trips GCC's ABI warning.
    auto pivot_on = [&](int k, int from, V& inverse) {
      // With a preferred order, row k stays the pivot row in every lane where its entry is at
      // least kPivotThreshold of the largest below it; only a step where some lane's is not
      // searches, and only those lanes take the row the search finds.
      I weak = I{};
      if constexpr (kPredicted) {
        V size = row[k][k];
        L::clear_sign(size);
        // The largest entry below row k's, in two running maxima (one chain would wait on every
        // compare). A zero or NaN pivot fails the test, and the search deals with it.
        V m0 = V{}, m1 = V{};
        int i = k + 1;
        for (; i + 1 < n; i += 2) {
          V x = row[i][k], y = row[i + 1][k];
          L::clear_sign(x);
          L::clear_sign(y);
          m0 = x > m0 ? x : m0;
          m1 = y > m1 ? y : m1;
        }
        if (i < n) {
          V x = row[i][k];
          L::clear_sign(x);
          m0 = x > m0 ? x : m0;
        }
        m0 = m1 > m0 ? m1 : m0;
        weak = !(size > Scalar(0) && size >= Scalar(kPivotThreshold) * m0);
        alignas(64) Int weak_lanes[kWidth];
        std::memcpy(weak_lanes, &weak, sizeof weak);
        Int any = 0;
        for (int l = 0; l < kWidth; ++l) any |= weak_lanes[l];
        if (any == 0) {
          const V pivot = row[k][k];
          sign = pivot < 0 ? -sign : sign;
          mantissa *= size;
          normalise();
          inverse = Scalar(1) / pivot;
          return;
        }
      }
      // Four running maxima over consecutive blocks of the rows: one over all of them made each
      // row's compare wait for the last, and was a third of the elimination. Each block keeps
      // its first largest entry, and a later block replaces an earlier one only when strictly
      // larger: the row a single scan picks. Blocks after the first start below any magnitude,
      // so a NaN is never picked unless in row k, as in a single scan.
      const int q = (n - k + 3) / 4;
      V b0 = row[k][k], b1 = V{} - Scalar(1), b2 = b1, b3 = b1;
      L::clear_sign(b0);
      I a0 = I{} + Int(k), a1 = a0, a2 = a0, a3 = a0;
      auto scan = [&](int i, V& best, I& at) {
        V x = row[i][k];
        L::clear_sign(x);
        const I up = x > best;
        best = up ? x : best;
        at = up ? I{} + Int(i) : at;
      };
      for (int t = 1; t < q; ++t) scan(k + t, b0, a0);
      for (int t = 0; t < q; ++t) {
        if (k + q + t < n) scan(k + q + t, b1, a1);
        if (k + 2 * q + t < n) scan(k + 2 * q + t, b2, a2);
        if (k + 3 * q + t < n) scan(k + 3 * q + t, b3, a3);
      }
      auto merge = [](V& best, I& at, const V& later, const I& later_at) {
        const I up = later > best;
        best = up ? later : best;
        at = up ? later_at : at;
      };
      merge(b2, a2, b3, a3);
      merge(b1, a1, b2, a2);
      merge(b0, a0, b1, a1);
      const I p = kPredicted ? (weak ? a0 : I{} + Int(k)) : a0;
      dead |= b0 == 0;
      sign = p != Int(k) ? -sign : sign;
      // The lanes' pivot rows as integers, stored once: reading lanes of the vector in the loops
      // below extracted each one again (a sixth of the elimination).
      alignas(64) Int pivot_row[kWidth];
      std::memcpy(pivot_row, &p, sizeof p);
      if (record_lane >= 0) std::swap(plan.recorded[k], plan.recorded[pivot_row[record_lane]]);
      bool uniform = true;
      for (int l = 1; l < kWidth; ++l) uniform &= pivot_row[l] == pivot_row[0];
      if (uniform) {
        std::swap(row[k], row[pivot_row[0]]);
      } else {
        // Only the rows some lane picked take part, at most one per lane: a set of row bits
        // built from the lanes' pivot rows without a branch, then walked (a search for each
        // lane's row among the earlier lanes' mispredicted its branches).
        std::uint64_t picked[kMaxOrder / 64] = {};
        for (int l = 0; l < kWidth; ++l)
          picked[pivot_row[l] >> 6] |= std::uint64_t(1) << (pivot_row[l] & 63);
        picked[k >> 6] &= ~(std::uint64_t(1) << (k & 63));
        for (int w = k >> 6; w <= (n - 1) >> 6; ++w)
          for (std::uint64_t bits = picked[w]; bits != 0; bits &= bits - 1) {
            const int i = w * 64 + __builtin_ctzll(bits);
            const I hit = p == Int(i);
            V* top = row[k];
            V* other = row[i];
            for (int j = from; j < n; ++j) {
              const V t = top[j];
              top[j] = hit ? other[j] : t;
              other[j] = hit ? t : other[j];
            }
          }
      }
      const V pivot = dead ? V{} + Scalar(1) : row[k][k];
      sign = pivot < 0 ? -sign : sign;
      mantissa *= pivot < 0 ? -pivot : pivot;
      normalise();
      inverse = Scalar(1) / pivot;
    };
    // Two elimination steps per pass over the trailing rows: each entry is loaded and stored
    // once for both (RR 2.5% faster than one step per pass), and is updated by the same two
    // operations, in the same order, as by two single steps. Step k's multipliers are kept in
    // column k, which step k + 1's exchange carries along with the rows.
    for (int k = 0; k < n; k += 2) {
      V inverse, inverse1;
      pivot_on(k, k, inverse);
      if (k + 1 == n) break;
      const V* pk = row[k];
      for (int i = k + 1; i < n; ++i) {
        V* r = row[i];
        const V f = r[k] * inverse;
        r[k] = f;
        r[k + 1] -= f * pk[k + 1];
      }
      pivot_on(k + 1, k, inverse1);
      V* pk1 = row[k + 1];
      {
        const V f = pk1[k];
        for (int j = k + 2; j < n; ++j) pk1[j] -= f * pk[j];
      }
      // Four rows per pass over the pivot rows: their loads and the loop's overhead are shared.
      int i = k + 2;
      for (; i + 4 <= n; i += 4) {
        V* r0 = row[i];
        V* r1 = row[i + 1];
        V* r2 = row[i + 2];
        V* r3 = row[i + 3];
        const V f0 = r0[k], f1 = r1[k], f2 = r2[k], f3 = r3[k];
        const V g0 = r0[k + 1] * inverse1, g1 = r1[k + 1] * inverse1, g2 = r2[k + 1] * inverse1,
                g3 = r3[k + 1] * inverse1;
        for (int j = k + 2; j < n; ++j) {
          const V p = pk[j], q = pk1[j];
          V t0 = r0[j], t1 = r1[j], t2 = r2[j], t3 = r3[j];
          t0 -= f0 * p;
          t1 -= f1 * p;
          t2 -= f2 * p;
          t3 -= f3 * p;
          r0[j] = t0 - g0 * q;
          r1[j] = t1 - g1 * q;
          r2[j] = t2 - g2 * q;
          r3[j] = t3 - g3 * q;
        }
      }
      for (; i < n; ++i) {
        V* r = row[i];
        const V f = r[k], g = r[k + 1] * inverse1;
        for (int j = k + 2; j < n; ++j) {
          const V t = r[j] - f * pk[j];
          r[j] = t - g * pk1[j];
        }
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

// The parity of a row order: +1 or -1.
int parity(const std::vector<int>& order) {
  std::vector<char> seen(order.size(), 0);
  int cycles = 0;
  for (size_t i = 0; i < order.size(); ++i) {
    if (seen[i]) continue;
    ++cycles;
    for (size_t j = i; !seen[j]; j = size_t(order[j])) seen[j] = 1;
  }
  return (int(order.size()) - cycles) % 2 == 0 ? 1 : -1;
}

template <typename Scalar>
struct Determinants {
  template <int kBytes>
  static void run(const Rows<Scalar>* a, const Rows<Scalar>* b, int n, const Scalar* v, int count,
                  SignedLog<Scalar>* out, Scalar* matrices, PivotHint* hint) {
    if (!hint || matrices) {
      determinants<Scalar, kBytes, false>(*a, *b, n, v, count, out, matrices, Plan{});
      return;
    }
    // No order yet: the first batch's worth of values pivots partially, and the last of them
    // gives the hint its order.
    if (hint->rows.size() != size_t(n)) {
      const int first = std::min(count, bezout_lane_count<Scalar>());
      hint->rows.resize(size_t(n));
      Plan learn;
      learn.record = first - 1;
      learn.recorded = hint->rows.data();
      determinants<Scalar, kBytes, false>(*a, *b, n, v, first, out, nullptr, learn);
      hint->sign = parity(hint->rows);
      v += first;
      out += first;
      count -= first;
    }
    if (count == 0) return;
    Plan plan;
    plan.order = hint->rows.data();
    plan.order_sign = hint->sign;
    determinants<Scalar, kBytes, true>(*a, *b, n, v, count, out, nullptr, plan);
  }
};

}  // namespace

int native_vector_bytes() { return vector_lanes::native_bytes(); }

// A call of up to bezout_lane_count values is one pass at 64-byte lanes and two or four at
// narrower ones; the values per call stay fixed, so the scan's steps (and answers) do not depend
// on the CPU.
void bezout_determinants(const Rows<double>& a, const Rows<double>& b, int n, const double* v,
                         int count, SignedLog<double>* out, int vector_bytes, PivotHint* hint) {
  vector_lanes::dispatch<Determinants<double>>(vector_bytes, &a, &b, n, v, count, out,
                                               static_cast<double*>(nullptr), hint);
}
void bezout_determinants(const Rows<float>& a, const Rows<float>& b, int n, const float* v,
                         int count, SignedLog<float>* out, int vector_bytes, PivotHint* hint) {
  vector_lanes::dispatch<Determinants<float>>(vector_bytes, &a, &b, n, v, count, out,
                                              static_cast<float*>(nullptr), hint);
}

template <typename Scalar>
void bezout_matrices(const Rows<Scalar>& a, const Rows<Scalar>& b, int n, const Scalar* v,
                     int count, Scalar* out) {
  std::vector<SignedLog<Scalar>> unused(static_cast<size_t>(count));
  vector_lanes::run_baseline<Determinants<Scalar>>(&a, &b, n, v, count, unused.data(), out,
                                                   static_cast<PivotHint*>(nullptr));
}
template void bezout_matrices<float>(const Rows<float>&, const Rows<float>&, int, const float*, int,
                                     float*);
template void bezout_matrices<double>(const Rows<double>&, const Rows<double>&, int, const double*,
                                      int, double*);

}  // namespace specpoly
