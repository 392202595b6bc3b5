// The stages of the expand solver (coefficients, Bézout, determinant, roots of det R(v)) on a
// LaneBlock, with the lane type B as the generated kernels' Scalar: an xsimd batch in the
// per-architecture translation units, float or double in the scalar fallback. Included by exactly
// those translation units, each of which calls SPECPOLY_DEFINE_LANE_STAGES once.
#pragma once

#include <limits>
#include <new>

#include "batch/candidate_lanes.hpp"
#include "batch/lane_block.hpp"
#include "batch/pack_lanes.hpp"
#include "batch/system_lanes.hpp"
#include "registry.hpp"
#include "specpoly/root_rules.hpp"
#include "specpoly/simd/lane_roots.hpp"
#include "specpoly/simd/lanes.hpp"

namespace specpoly::batch {

template <typename B>
struct Block {
  using L = simd::Lanes<B>;
  using S = typename L::Scalar;
  static B load(const S* base, int k) { return L::load(base + k * L::kSize); }
  static void store(B v, S* base, int k) { L::store(v, base + k * L::kSize); }
};

// Scales c[0..n) to unit size per lane (simd::UnitScale), as the scalar path does (each
// polynomial may be scaled freely, and unit size keeps float away from overflow); returns the
// lanes where c is not identically zero.
template <typename B>
typename simd::Lanes<B>::Mask normalise(B* c, int n) {
  using L = simd::Lanes<B>;
  B m(0);
  for (int k = 0; k < n; ++k) m = L::max(m, L::abs(c[k]));
  const typename L::Mask nonzero = m > B(0);
  const simd::UnitScale<B> scale(L::select(nonzero, m, B(1)));
  for (int k = 0; k < n; ++k) c[k] = scale(c[k]);
  return nonzero;
}

template <typename B, typename K>
struct ExpandLanes {
  using L = simd::Lanes<B>;
  using S = typename L::Scalar;
  using M = typename L::Mask;
  using Io = Block<B>;

  static void set_flags(LaneBlock<S>& blk, M mask, unsigned char flag) {
    for (int i = 0; i < L::kSize; ++i)
      if (L::lane(mask, i)) blk.flags[i] |= flag;
  }

  static void coefficients(LaneBlock<S>& blk) {
    B in[K::kInputCount], a[K::kTermsA], b[K::kTermsB], scratch[K::kScratch + 1];
    for (int k = 0; k < K::kInputCount; ++k) in[k] = Io::load(blk.in, k);
    K::template coefficients<B>(in, a, b, scratch);
    const M a_ok = normalise(a, K::kTermsA), b_ok = normalise(b, K::kTermsB);
    // The numerical u-degree: terms at rounding-noise level do not count. Full degree needs one
    // term of the top u-power above noise; other lanes are rebuilt by the scalar path.
    const B noise(S(64) * std::numeric_limits<S>::epsilon());
    M full = L::none();
    for (int t = 0; t < K::kTermsA; ++t)
      if (K::kExpA[t][0] == K::kSize) full = full || L::abs(a[t]) > noise;
    for (int t = 0; t < K::kTermsB; ++t)
      if (K::kExpB[t][0] == K::kSize) full = full || L::abs(b[t]) > noise;
    for (int i = 0; i < L::kSize; ++i) blk.flags[i] = kLaneOk;
    const M degenerate = !(a_ok && b_ok);
    set_flags(blk, degenerate, kLaneDegenerate);
    set_flags(blk, !degenerate && !full, kLaneReduced);
    for (int t = 0; t < K::kTermsA; ++t) Io::store(a[t], blk.a, t);
    for (int t = 0; t < K::kTermsB; ++t) Io::store(b[t], blk.b, t);
  }

  static_assert(K::kInputCount <= Capacity::kExpandInputs && K::kTermsA <= Capacity::kExpandTerms &&
                    K::kTermsB <= Capacity::kExpandTerms,
                "the lane block holds the chain's inputs and terms");
  static constexpr int kEntries = K::kSize * K::kSize * (K::kEntryDegree + 1);

  static_assert(sizeof(B) * kEntries <= sizeof(LaneBlock<S>::r), "R(v) fits its storage");

  static void bezout(LaneBlock<S>& blk) {
    B a[K::kTermsA], b[K::kTermsB], scratch[K::kScratch + 1];
    for (int t = 0; t < K::kTermsA; ++t) a[t] = Io::load(blk.a, t);
    for (int t = 0; t < K::kTermsB; ++t) b[t] = Io::load(blk.b, t);
    // Default-initialised batches: their construction is no code.
    B* r = reinterpret_cast<B*>(blk.r);
    for (int k = 0; k < kEntries; ++k) ::new (static_cast<void*>(r + k)) B;
    K::template bezout<B>(a, b, r, scratch);
  }

  static void determinant(LaneBlock<S>& blk) {
    B det[K::kDetDegree + 1], scratch[K::kScratch + 1];
    const B* r = std::launder(reinterpret_cast<const B*>(blk.r));
    K::template determinant<B>(r, det, scratch);
    const M nonzero = normalise(det, K::kDetDegree + 1);
    set_flags(blk, !nonzero, kLaneDetZero);
    for (int k = 0; k <= K::kDetDegree; ++k) Io::store(det[k], blk.det, k);
  }

  // det R(v)'s roots are isolated in double lanes (this architecture's, B itself in double) with
  // this precision's tangency band, as Phases::roots isolates them, and its subdivision depth
  // (root_rules.hpp).
  static void roots(LaneBlock<S>& blk) {
    using D = typename simd::DoubleLanes<B>::type;
    using LD = simd::Lanes<D>;
    for (int base = 0; base < L::kSize; base += LD::kSize) {
      D det[K::kDetDegree + 1];
      for (int k = 0; k <= K::kDetDegree; ++k) det[k] = LD::load(blk.det + k * blk.lanes + base);
      const D slack = D(double(blk.slack));
      simd::LaneRootsOut<D, K::kDetDegree> out;
      simd::lane_roots<K::kDetDegree, det_lane_depth<S>()>(det, -slack, D(1.0) + slack, out,
                                                           det_touch_tolerance<S>());
      for (int i = 0; i < LD::kSize; ++i) {
        const int lane = base + i;
        const int count = out.count[i];
        blk.root_count[lane] = count;
        // A fixed trip count with the test inside: the loop to count became a call of memcpy for
        // a few bytes (1.3% of an R tuple).
        for (int r = 0; r < K::kDetDegree; ++r)
          if (r < count) blk.roots[lane][r] = S(out.roots[i][r]);
        if (out.fallback[i]) blk.flags[lane] |= kLaneRootsScalar;
      }
    }
  }
};

// The generated namespace of one chain as a type, for ExpandLanes.
#define SPECPOLY_LANE_CHAIN(C)                                                     \
  struct LaneChain_##C {                                                           \
    static constexpr int kInputCount = generated::chain_##C::kInputCount;          \
    static constexpr int kLength = generated::chain_##C::kLength;                  \
    static constexpr int kTermsA = generated::chain_##C::kTermsA;                  \
    static constexpr int kTermsB = generated::chain_##C::kTermsB;                  \
    static constexpr const int (&kExpA)[kTermsA][2] = generated::chain_##C::kExpA; \
    static constexpr const int (&kExpB)[kTermsB][2] = generated::chain_##C::kExpB; \
    static constexpr int kSize = generated::chain_##C::kSize;                      \
    static constexpr int kEntryDegree = generated::chain_##C::kEntryDegree;        \
    static constexpr int kDetDegree = generated::chain_##C::kDetDegree;            \
    static constexpr int kScratch = generated::chain_##C::kScratch;                \
    static constexpr bool kExpand = generated::chain_##C::kExpand;                 \
    static constexpr bool kRefract = generated::chain_##C::kName[0] == 'T';        \
    template <typename T>                                                          \
    static void coefficients(const T* in, T* a, T* b, T* t) {                      \
      generated::chain_##C::coefficients<T>(in, a, b, t);                          \
    }                                                                              \
    template <typename T>                                                          \
    static void bezout(const T* a, const T* b, T* r, T* t) {                       \
      if constexpr (kExpand) generated::chain_##C::kBezout<T>(a, b, r, t);         \
    }                                                                              \
    template <typename T>                                                          \
    static void determinant(const T* r, T* det, T* t) {                            \
      if constexpr (kExpand) generated::chain_##C::kDeterminant<T>(r, det, t);     \
    }                                                                              \
  };

SPECPOLY_FOR_EACH_CHAIN(SPECPOLY_LANE_CHAIN)

enum Stage { kPack, kCoefficients, kBezout, kDeterminant, kRoots };

// One dispatch case per chain with unrolled kernels; the others never reach the batched stages.
#define SPECPOLY_LANE_CASE(C)                         \
  if (chain == index) {                               \
    if constexpr (LaneChain_##C::kExpand) {           \
      using E = ExpandLanes<B, LaneChain_##C>;        \
      if constexpr (kStage == kPack) {                \
        PackLanes<B, LaneChain_##C>::pack(blk);       \
      } else if constexpr (kStage == kCoefficients) { \
        E::coefficients(blk);                         \
      } else if constexpr (kStage == kBezout) {       \
        E::bezout(blk);                               \
      } else if constexpr (kStage == kDeterminant) {  \
        E::determinant(blk);                          \
      } else {                                        \
        E::roots(blk);                                \
      }                                               \
    }                                                 \
    return;                                           \
  }                                                   \
  ++index;

template <typename B, int kStage>
void run_stage(int chain, LaneBlock<typename simd::Lanes<B>::Scalar>& blk) {
  int index = 0;
  SPECPOLY_FOR_EACH_CHAIN(SPECPOLY_LANE_CASE)
}

#define SPECPOLY_CANDIDATE_CASE(C)                                 \
  if (chain == index) {                                            \
    if constexpr (LaneChain_##C::kExpand)                          \
      CandidateLanes<B, LaneChain_##C>::candidates(groups, count); \
    return;                                                        \
  }                                                                \
  ++index;

template <typename B>
void run_candidates(int chain, LaneBlock<typename simd::Lanes<B>::Scalar>* const* groups,
                    int count) {
  int index = 0;
  SPECPOLY_FOR_EACH_CHAIN(SPECPOLY_CANDIDATE_CASE)
}

// Multi-vertex chains: the bisection solver's systems.
#define SPECPOLY_SYSTEM_CASE(C)                                     \
  if (chain == index) {                                             \
    if constexpr (LaneChain_##C::kLength > 1) {                     \
      SystemLanes<B, LaneChain_##C>::coefficients(count, in, a, b); \
      return true;                                                  \
    }                                                               \
    return false;                                                   \
  }                                                                 \
  ++index;

template <typename B>
bool run_systems(int chain, int count, const typename simd::Lanes<B>::Scalar* in,
                 typename simd::Lanes<B>::Scalar* a, typename simd::Lanes<B>::Scalar* b) {
  int index = 0;
  SPECPOLY_FOR_EACH_CHAIN(SPECPOLY_SYSTEM_CASE)
  return false;
}

template <typename B>
LaneStages<typename simd::Lanes<B>::Scalar> make_stages(const char* arch) {
  return {arch,
          simd::Lanes<B>::kSize,
          &run_stage<B, kPack>,
          &run_stage<B, kCoefficients>,
          &run_stage<B, kBezout>,
          &run_stage<B, kDeterminant>,
          &run_stage<B, kRoots>,
          &run_candidates<B>,
          &run_systems<B>};
}

}  // namespace specpoly::batch
