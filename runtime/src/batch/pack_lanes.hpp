// The pack stage in SIMD lanes: each lane group's geometry (LaneBlock::geometry, doubles) to the
// kernels' inputs (LaneBlock::in, in the solver's precision), by the template the scalar
// Phases::pack runs, in double lanes of this architecture.
#pragma once

#include <type_traits>

#include "batch/lane_block.hpp"
#include "specpoly/pack_geometry.hpp"
#include "specpoly/simd/lanes.hpp"

namespace specpoly::batch {

template <typename B, typename K>
struct PackLanes {
  using S = typename simd::Lanes<B>::Scalar;
  using D = typename simd::DoubleLanes<B>::type;
  using LD = simd::Lanes<D>;
  static constexpr int kWD = LD::kSize;
  static_assert(K::kLength == 1, "the geometry block holds one triangle");

  static void pack(LaneBlock<S>& blk) {
    const int lanes = blk.lanes;
    for (int base = 0; base < lanes; base += kWD) {
      auto value = [&](int g) { return LD::load(blk.geometry + g * lanes + base); };
      auto vec = [&](int g) { return Vec3<D>{value(g), value(g + 1), value(g + 2)}; };
      const Vec3<D> p[3] = {vec(kGeoP0), vec(kGeoP1), vec(kGeoP2)};
      const Vec3<D> n[3] = {vec(kGeoN0), vec(kGeoN1), vec(kGeoN2)};
      const D eta = value(kGeoEta);
      D in[K::kInputCount], eta_side[1];
      pack_geometry(PackInput<D>{vec(kGeoStart), vec(kGeoEnd), p, n, &eta, 1}, in, eta_side);
      for (int k = 0; k < K::kInputCount; ++k) {
        if constexpr (std::is_same_v<S, double>) {
          LD::store(in[k], blk.in + k * lanes + base);
        } else {
          alignas(64) double tmp[kWD];
          LD::store(in[k], tmp);
          for (int i = 0; i < kWD; ++i) blk.in[k * lanes + base + i] = S(tmp[i]);
        }
      }
    }
  }
};

}  // namespace specpoly::batch
