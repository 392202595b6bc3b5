// One vocabulary for "a value per lane" over plain scalars and xsimd batches, so that the batched
// stages are written once and the scalar fallback is the same template at one lane.
//
// Everything here is a template on the lane type: the per-architecture translation units compile
// these with their own instruction sets, and a template instantiated on an xsimd batch of one
// architecture never collides with another architecture's (or the scalar build's) symbols.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>
#include <xsimd/xsimd.hpp>

namespace specpoly::simd {

// The exponent bits of an IEEE float or double: v & kExponentBits is 2^floor(log2 |v|) for a
// normal v, 0 for a subnormal one.
template <typename S>
using BitsOf = std::conditional_t<sizeof(S) == 8, std::uint64_t, std::uint32_t>;
template <typename S>
inline constexpr BitsOf<S> kExponentBits = sizeof(S) == 8 ? BitsOf<S>(0x7ff0000000000000ull)
                                                          : BitsOf<S>(0x7f800000u);

// Lanes<B>: B is float, double or an xsimd::batch of them.
template <typename B, typename = void>
struct Lanes {
  using Scalar = B;
  using Mask = bool;
  static constexpr int kSize = 1;
  // U may be narrower than Scalar (float into double lanes): the load converts.
  template <typename U>
  static B load(const U* p) {
    return B(*p);
  }
  static Mask load_mask(const bool* p) { return *p; }
  static void store_mask(Mask m, bool* p) { *p = m; }
  static void store(B v, Scalar* p) { *p = v; }
  static B select(Mask m, B a, B b) { return m ? a : b; }
  static bool any(Mask m) { return m; }
  static bool all(Mask m) { return m; }
  static B abs(B v) { return std::abs(v); }
  static B sqrt(B v) { return std::sqrt(v); }
  static B min(B a, B b) { return a < b ? a : b; }
  static B max(B a, B b) { return a > b ? a : b; }
  static B fma(B a, B b, B c) { return a * b + c; }
  static B newton_step(B f, B df) { return f / df; }
  static B sign(B v) { return std::copysign(B(1), v); }
  static B pow2_floor(B v) {
    BitsOf<B> bits;
    std::memcpy(&bits, &v, sizeof v);
    bits &= kExponentBits<B>;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  static Scalar lane(B v, int) { return v; }
  static bool lane(Mask m, int) { return m; }
  static Mask none() { return false; }
  static B gather_row(const Scalar* row, int, const int* index) { return row[index[0]]; }
};

template <typename B>
struct Lanes<B, std::enable_if_t<xsimd::is_batch<B>::value>> {
  using Scalar = typename B::value_type;
  using Mask = typename B::batch_bool_type;
  static constexpr int kSize = static_cast<int>(B::size);
  template <typename U>
  static B load(const U* p) {
    return B::load_unaligned(p);
  }
  static Mask load_mask(const bool* p) { return Mask::load_unaligned(p); }
  static void store_mask(Mask m, bool* p) { m.store_unaligned(p); }
  static void store(B v, Scalar* p) { v.store_unaligned(p); }
  static B select(Mask m, B a, B b) { return xsimd::select(m, a, b); }
  static bool any(Mask m) { return xsimd::any(m); }
  static bool all(Mask m) { return xsimd::all(m); }
  static B abs(B v) { return xsimd::abs(v); }
  static B sqrt(B v) { return xsimd::sqrt(v); }
  static B min(B a, B b) { return xsimd::min(a, b); }
  static B max(B a, B b) { return xsimd::max(a, b); }
  // A fused multiply-add (the root stage's Horner steps): xsimd's on AVX2 (FMA3). xsimd 8.1 has
  // no AVX-512 kernel for it and falls back to a multiply and an add, which the per-architecture
  // units (compiled without contraction, so that the generated kernels round as the scalar path
  // does) would not fuse; the one intrinsic below fills that gap in the library.
  static B fma(B a, B b, B c) {
#if defined(__AVX512F__)
    if constexpr (std::is_same<typename B::arch_type, xsimd::avx512f>::value) {
      if constexpr (std::is_same<Scalar, double>::value) {
        return B(_mm512_fmadd_pd(a, b, c));
      } else {
        return B(_mm512_fmadd_ps(a, b, c));
      }
    }
#endif
    return xsimd::fma(a, b, c);
  }
  // f / df for a Newton step, which tolerates a relative error far above rounding: AVX-512's
  // 14-bit reciprocal estimate with one Newton-Raphson refinement (28 bits) costs a few cycles of
  // throughput where a 512-bit division costs 16. Elsewhere the estimate is a division anyway.
  static B newton_step(B f, B df) {
    if constexpr (std::is_same<typename B::arch_type, xsimd::avx512f>::value) {
      const B r = xsimd::reciprocal(df);
      return f * (r * (B(2) - df * r));
    } else {
      return f / df;
    }
  }
  // +-1 with the sign bit of v (zeros included): bit operations only.
  static B sign(B v) { return xsimd::copysign(B(1), v); }
  // 2^floor(log2 |v|) for normal v, 0 for subnormal: bit operations only.
  static B pow2_floor(B v) {
    using I = xsimd::batch<std::make_signed_t<BitsOf<Scalar>>, typename B::arch_type>;
    const I mask(static_cast<std::make_signed_t<BitsOf<Scalar>>>(kExponentBits<Scalar>));
    return xsimd::bitwise_and(v, xsimd::bitwise_cast<B>(mask));
  }
  static Scalar lane(B v, int i) {
    alignas(64) Scalar tmp[kSize];
    v.store_aligned(tmp);
    return tmp[i];
  }
  static bool lane(Mask m, int i) {
    alignas(64) bool tmp[kSize];
    m.store_aligned(tmp);
    return tmp[i];
  }
  static Mask none() { return Mask(false); }
  // row[index[i]] in lane i, for a row of `width` values (a lane block's row: width kSize, or
  // 2 kSize for double lanes reading a float block). AVX-512 loads the row and permutes it in
  // registers; filling a buffer lane by lane and loading it back, as elsewhere, waits for the
  // stores to retire (a vector load cannot be forwarded from eight scalar stores).
  static B gather_row(const Scalar* row, int width, const int* index) {
#if defined(__AVX512F__)
    if constexpr (std::is_same<typename B::arch_type, xsimd::avx512f>::value) {
      if constexpr (std::is_same<Scalar, double>::value) {
        const __m512i i =
            _mm512_cvtepi32_epi64(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(index)));
        if (width == kSize) return B(_mm512_permutexvar_pd(i, _mm512_loadu_pd(row)));
        if (width == 2 * kSize)
          return B(_mm512_permutex2var_pd(_mm512_loadu_pd(row), i, _mm512_loadu_pd(row + kSize)));
      } else {
        if (width == kSize)
          return B(_mm512_permutexvar_ps(_mm512_loadu_si512(index), _mm512_loadu_ps(row)));
      }
    }
#endif
    (void)width;  // the buffer below reads only the indexed values
    alignas(64) Scalar tmp[kSize];
    for (int i = 0; i < kSize; ++i) tmp[i] = row[index[i]];
    return B::load_aligned(tmp);
  }
};

// Coefficients of largest magnitude m > 0 brought to unit size: the scalar path and the lanes
// share this rule, so that both give the same bits. Double multiplies by the power of two
// 2^-floor(log2 m), which is exact (the largest lands in [1, 2)) and cheap: dividing by m had
// cost a division per coefficient, 34 per T tuple at 16 cycles each on AVX-512. Float still
// divides by m: the exact scaling moved float answers by rounding, and in one planted float R
// tuple two answers 5e-4 apart were then both returned (test_forward_traced's duplicate check).
template <typename B>
struct UnitScale {
  using L = Lanes<B>;
  static constexpr bool kExact = std::numeric_limits<typename L::Scalar>::digits > 24;
  explicit UnitScale(B m) {
    if constexpr (kExact) {
      // A subnormal m, which no unit-sized geometry produces, takes 1 / m.
      const B p = L::pow2_floor(m);
      factor = B(1) / L::select(p > B(0), p, m);
    } else {
      factor = m;
    }
  }
  B operator()(B c) const {
    if constexpr (kExact) {
      return c * factor;
    } else {
      return c / factor;
    }
  }
  B factor;  // double: the multiplier; float: m, the divisor
};

// Doubles in the lanes of B's architecture: the physics check runs in double whatever the
// solver's precision.
template <typename B, typename = void>
struct DoubleLanes {
  using type = double;
};
template <typename B>
struct DoubleLanes<B, std::enable_if_t<xsimd::is_batch<B>::value>> {
  using type = xsimd::batch<double, typename B::arch_type>;
};

}  // namespace specpoly::simd
