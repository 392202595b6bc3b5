// GCC/Clang vector extensions: portable element-wise arithmetic on one register of values, its
// width that of the instruction set each kernel is compiled for (`dispatch`).
#pragma once

#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace specpoly::vector_lanes {

// Scalar is float or double; I holds integers of its width (comparison results, bit patterns);
// kBytes is the register's size.
template <typename Scalar, int kBytes>
struct Lanes {
  using Int = std::conditional_t<sizeof(Scalar) == 8, std::int64_t, std::int32_t>;
  typedef Scalar V __attribute__((vector_size(kBytes)));
  typedef Int I __attribute__((vector_size(kBytes)));
  static constexpr int kWidth = kBytes / int(sizeof(Scalar));
  // The IEEE layout: mantissa bits, exponent bias, and the exponent field's mask (after the
  // shift by kBits).
  static constexpr int kBits = std::numeric_limits<Scalar>::digits - 1;
  static constexpr int kBias = std::numeric_limits<Scalar>::max_exponent - 1;
  static constexpr Int kExponentMask = Int((Int(1) << (8 * sizeof(Scalar) - 1 - kBits)) - 1);
  // x = |x| by clearing the sign bit: one instruction, where x < 0 ? -x : x is a compare and a
  // blend. In place: a function returning a wide vector trips GCC's ABI warning outside the
  // functions compiled for its instruction set.
  static void clear_sign(V& x) {
    I bits;
    std::memcpy(&bits, &x, sizeof bits);
    bits &= std::numeric_limits<Int>::max();
    std::memcpy(&x, &bits, sizeof bits);
  }
};

// The register width in bytes of the widest instruction set this CPU has among those the kernels
// are compiled for. Each width is its own code: GCC does not compile a 64-byte vector on AVX2 as
// two 32-byte halves but moves much of it through the stack a lane at a time (RR 315 -> 58-62 us
// per tuple on an AVX2-only AMD EPYC with 32-byte vectors, the same bits).
inline int native_bytes() {
  static const int bytes = __builtin_cpu_supports("avx512f") ? 64
                           : __builtin_cpu_supports("avx2")  ? 32
                                                             : 16;
  return bytes;
}

// Calls Kernel::template run<kBytes>(args...) compiled for the CPU's widest instruction set:
// flatten inlines the whole kernel into the function carrying that set's target. The targets
// name no FMA, so nothing is contracted: each lane rounds as the scalar code does.
template <typename Kernel, typename... Args>
__attribute__((flatten, target("avx512f"))) void run_avx512(Args... args) {
  Kernel::template run<64>(args...);
}
template <typename Kernel, typename... Args>
__attribute__((flatten, target("avx2"))) void run_avx2(Args... args) {
  Kernel::template run<32>(args...);
}
template <typename Kernel, typename... Args>
__attribute__((flatten)) void run_baseline(Args... args) {
  Kernel::template run<16>(args...);
}
// bytes: 64, 32 or 16, at most native_bytes(); 0 for native_bytes(). Any width gives each lane
// the same bits: the lanes share no arithmetic.
template <typename Kernel, typename... Args>
void dispatch(int bytes, Args... args) {
  if (bytes == 0) bytes = native_bytes();
  if ((bytes != 64 && bytes != 32 && bytes != 16) || bytes > native_bytes())
    throw std::invalid_argument("vector_bytes: " + std::to_string(bytes) +
                                " is not 16, 32 or 64 bytes up to this CPU's " +
                                std::to_string(native_bytes()));
  switch (bytes) {
    case 64:
      run_avx512<Kernel>(args...);
      break;
    case 32:
      run_avx2<Kernel>(args...);
      break;
    default:
      run_baseline<Kernel>(args...);
  }
}

}  // namespace specpoly::vector_lanes
