// Vec3 over a lane type: a per-lane choice between two vectors, for geometry written once for
// plain doubles and SIMD batches alike.
#pragma once

#include <type_traits>

#include "specpoly/simd/lanes.hpp"
#include "specpoly/vec3.hpp"

namespace specpoly {

template <typename S>
Vec3<S> select(typename simd::Lanes<S>::Mask m, const Vec3<S>& a, const Vec3<S>& b) {
  using L = simd::Lanes<S>;
  return {L::select(m, a.x, b.x), L::select(m, a.y, b.y), L::select(m, a.z, b.z)};
}

template <typename S>
S select(typename simd::Lanes<S>::Mask m, S a, S b) {
  return simd::Lanes<S>::select(m, a, b);
}

template <typename T>
struct LaneOf {
  using type = T;
};
template <typename S>
struct LaneOf<Vec3<S>> {
  using type = S;
};

// a() where m holds, b() elsewhere, evaluating only the sides some lane takes: a plain branch
// for scalars, and for batches a side skipped when no lane needs it (rare fallbacks cost
// nothing). Lane for lane the same value as select(m, a(), b()).
template <typename M, typename A, typename B>
auto choose(M m, const A& a, const B& b) -> decltype(a()) {
  using L = simd::Lanes<typename LaneOf<decltype(a())>::type>;
  if (L::all(m)) return a();
  if (!L::any(m)) return b();
  return select(m, a(), b());
}

}  // namespace specpoly
