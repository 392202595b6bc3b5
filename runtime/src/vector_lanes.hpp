// GCC/Clang vector extensions: portable element-wise arithmetic on one 64-byte register of
// values, compiled for each instruction set by the target clones of the files that use it.
#pragma once

#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>

namespace specpoly::vector_lanes {

// Scalar is float or double; I holds integers of its width (comparison results, bit patterns).
template <typename Scalar>
struct Lanes {
  using Int = std::conditional_t<sizeof(Scalar) == 8, std::int64_t, std::int32_t>;
  typedef Scalar V __attribute__((vector_size(64)));
  typedef Int I __attribute__((vector_size(64)));
  // The IEEE layout: mantissa bits, exponent bias, and the exponent field's mask (after the
  // shift by kBits).
  static constexpr int kBits = std::numeric_limits<Scalar>::digits - 1;
  static constexpr int kBias = std::numeric_limits<Scalar>::max_exponent - 1;
  static constexpr Int kExponentMask = Int((Int(1) << (8 * sizeof(Scalar) - 1 - kBits)) - 1);
  // x = |x| by clearing the sign bit: one instruction, where x < 0 ? -x : x is a compare and a
  // blend. In place: a function returning a 64-byte vector trips GCC's ABI warning outside the
  // target clones.
  static void clear_sign(V& x) {
    I bits;
    std::memcpy(&bits, &x, sizeof bits);
    bits &= std::numeric_limits<Int>::max();
    std::memcpy(&x, &bits, sizeof bits);
  }
};

}  // namespace specpoly::vector_lanes
