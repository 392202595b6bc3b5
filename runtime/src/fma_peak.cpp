// Peak FMA throughput: per thread, kChains independent accumulators updated by a * m + c in GCC
// vector registers, each width compiled for its instruction set with contraction on (this file
// alone: -ffp-contract=fast), so that a * m + c is one fused instruction. Enough chains to cover
// the FMA latency on both pipes (4 cycles x 2 pipes on Zen 3 and Skylake-SP, 8 in flight).
#include "specpoly/fma_peak.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "specpoly/batch_solver.hpp"
#include "vector_lanes.hpp"

namespace specpoly {
namespace {

constexpr int kChains = 12;

template <typename Scalar, int kBytes>
struct FmaLoop {
  using V = typename vector_lanes::Lanes<Scalar, kBytes>::V;
  static constexpr int kWidth = vector_lanes::Lanes<Scalar, kBytes>::kWidth;
  // `iterations` rounds of kChains FMAs; the sum keeps the compiler from dropping them.
  static Scalar run(long iterations) {
    V acc[kChains];
    const V m = V{} + Scalar(0.999999), c = V{} + Scalar(1e-6);
    for (int j = 0; j < kChains; ++j)
      for (int k = 0; k < kWidth; ++k) acc[j][k] = Scalar(1 + j + k);
    for (long i = 0; i < iterations; ++i)
      for (int j = 0; j < kChains; ++j) acc[j] = acc[j] * m + c;
    Scalar sum(0);
    for (int j = 0; j < kChains; ++j)
      for (int k = 0; k < kWidth; ++k) sum += acc[j][k];
    return sum;
  }
};

template <typename Scalar>
__attribute__((flatten, target("avx512f,fma"))) Scalar run_avx512(long n) {
  return FmaLoop<Scalar, 64>::run(n);
}
template <typename Scalar>
__attribute__((flatten, target("avx2,fma"))) Scalar run_avx2(long n) {
  return FmaLoop<Scalar, 32>::run(n);
}
template <typename Scalar>
__attribute__((flatten)) Scalar run_baseline(long n) {
  return FmaLoop<Scalar, 16>::run(n);
}

template <typename Scalar>
Scalar run_loop(int bytes, long n) {
  return bytes == 64   ? run_avx512<Scalar>(n)
         : bytes == 32 ? run_avx2<Scalar>(n)
                       : run_baseline<Scalar>(n);
}

// Seconds for `threads` threads to run the loop `n` times each, started together.
template <typename Scalar>
double timed(int bytes, int threads, long n) {
  std::atomic<int> ready{0};
  std::atomic<bool> go{false};
  std::vector<Scalar> sums(size_t(threads), Scalar(0));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t)
    pool.emplace_back([&, t] {
      ++ready;
      while (!go.load()) {
      }
      sums[size_t(t)] = run_loop<Scalar>(bytes, n);
    });
  while (ready.load() < threads - 1) {
  }
  const auto begin = std::chrono::steady_clock::now();
  go = true;
  sums[0] = run_loop<Scalar>(bytes, n);
  for (auto& w : pool) w.join();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  volatile Scalar keep = sums[0];
  (void)keep;
  return seconds;
}

template <typename Scalar>
FmaPeak measure(int threads, double seconds, int rounds) {
  FmaPeak peak;
  peak.threads = threads;
  peak.vector_bytes = vector_lanes::native_bytes();
  peak.fused = peak.vector_bytes > 16 && __builtin_cpu_supports("fma");
  const int lanes = peak.vector_bytes / int(sizeof(Scalar));
  // Calibrate the count on one thread to about `seconds`, then time all threads.
  long n = 1 << 14;
  while (timed<Scalar>(peak.vector_bytes, 1, n) < seconds / 8) n *= 2;
  n = long(double(n) * seconds / std::max(1e-9, timed<Scalar>(peak.vector_bytes, 1, n)));
  n = std::max(n, 1L << 14);
  double best = 1e300;
  for (int r = 0; r < rounds; ++r)
    best = std::min(best, timed<Scalar>(peak.vector_bytes, threads, n));
  peak.flops_per_second = double(threads) * double(n) * kChains * lanes * 2 / best;
  return peak;
}

}  // namespace

FmaPeak measure_fma_peak(Precision precision, int threads, double seconds, int rounds) {
  if (threads < 0)
    throw std::invalid_argument("threads: must be >= 0, got " + std::to_string(threads));
  if (!(seconds > 0)) throw std::invalid_argument("seconds: must be > 0");
  if (rounds < 1)
    throw std::invalid_argument("rounds: must be >= 1, got " + std::to_string(rounds));
  threads = thread_count(threads);
  return precision == Precision::kFloat ? measure<float>(threads, seconds, rounds)
                                        : measure<double>(threads, seconds, rounds);
}

}  // namespace specpoly
