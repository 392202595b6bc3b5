// The coefficient kernels of a multi-vertex chain, one system per SIMD lane: the systems of one
// tuple that starts with a refraction (a bin of the square-root approximant each, and both index
// ratios where the side of arrival is unknown: they differ only in a few inputs, and TT's kernel
// is 627k flops per system), or the first systems of several tuples (the batch API). Included by
// the per-architecture translation units only (through expand_lanes.hpp).
#pragma once

#include <vector>

#include "batch/lane_block.hpp"
#include "specpoly/simd/lanes.hpp"

namespace specpoly::batch {

template <typename B, typename K>
struct SystemLanes {
  using L = simd::Lanes<B>;
  using S = typename L::Scalar;

  // Systems i < count: inputs in[i * K::kInputCount ..], coefficients to a[i * K::kTermsA ..] and
  // b[i * K::kTermsB ..], exactly as the scalar kernel computes them (no contraction into FMA).
  static void coefficients(int count, const S* in, S* a, S* b) {
    constexpr int kW = L::kSize;
    // Per thread, kept across calls: TT's temporaries are over half a megabyte at eight lanes.
    thread_local std::vector<B> scratch;
    scratch.resize(size_t(K::kScratch) + 1);
    B x[K::kInputCount], ya[K::kTermsA], yb[K::kTermsB];
    alignas(64) S lane[kW];
    // Lanes past the last system repeat it: valid inputs whose answers are dropped.
    auto system = [&](int i) { return i < count ? i : count - 1; };
    for (int k = 0; k < K::kInputCount; ++k) {
      for (int i = 0; i < kW; ++i) lane[i] = in[system(i) * K::kInputCount + k];
      x[k] = L::load(lane);
    }
    K::template coefficients<B>(x, ya, yb, scratch.data());
    for (int t = 0; t < K::kTermsA; ++t) {
      L::store(ya[t], lane);
      for (int i = 0; i < count; ++i) a[i * K::kTermsA + t] = lane[i];
    }
    for (int t = 0; t < K::kTermsB; ++t) {
      L::store(yb[t], lane);
      for (int i = 0; i < count; ++i) b[i * K::kTermsB + t] = lane[i];
    }
  }
};

}  // namespace specpoly::batch
