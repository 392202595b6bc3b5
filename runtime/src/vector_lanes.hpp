// GCC/Clang vector extensions: portable element-wise arithmetic on one 64-byte register of
// values, compiled for each instruction set by the target clones of the files that use it.
#pragma once

#include <cstdint>

namespace specpoly::vector_lanes {

template <typename Scalar>
struct Lanes;
template <>
struct Lanes<double> {
  typedef double V __attribute__((vector_size(64)));
  typedef std::int64_t I __attribute__((vector_size(64)));
  static constexpr int kBits = 52, kBias = 1023;
  static constexpr std::int64_t kExponentMask = 0x7ff;
};
template <>
struct Lanes<float> {
  typedef float V __attribute__((vector_size(64)));
  typedef std::int32_t I __attribute__((vector_size(64)));
  static constexpr int kBits = 23, kBias = 127;
  static constexpr std::int32_t kExponentMask = 0xff;
};

}  // namespace specpoly::vector_lanes
