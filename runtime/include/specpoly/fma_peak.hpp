// The machine's floating-point peak, measured rather than assumed: independent vector FMAs on
// `threads` threads at once, in the widest registers the batched stages use here.
#pragma once

#include "specpoly/query.hpp"

namespace specpoly {

struct FmaPeak {
  double flops_per_second = 0;  // all threads together; an FMA counts as two operations
  int threads = 0;
  int vector_bytes = 0;  // 64 (AVX-512), 32 (AVX2) or 16 (SSE2: multiply and add, not fused)
  bool fused = false;    // whether the loop ran fused multiply-adds
};

// Best of `rounds` timings of `seconds` each (about) of the loop on `threads` threads (0: all
// cores); throws std::invalid_argument for threads < 0, seconds <= 0 or rounds < 1.
FmaPeak measure_fma_peak(Precision precision, int threads, double seconds = 0.05, int rounds = 3);

}  // namespace specpoly
