#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "specpoly/batch_solver.hpp"
#include "specpoly/fma_peak.hpp"

namespace {

using specpoly::Precision;

// The probe runs in the registers the batched stages use, fused where the CPU has FMA.
TEST(FmaPeak, RunsInTheBatchedStagesRegisters) {
  for (const Precision p : {Precision::kDouble, Precision::kFloat}) {
    const specpoly::FmaPeak peak = specpoly::measure_fma_peak(p, 1, 0.005, 1);
    EXPECT_TRUE(std::isfinite(peak.flops_per_second) && peak.flops_per_second > 0);
    EXPECT_EQ(peak.threads, 1);
    const int scalar_bytes = p == Precision::kFloat ? 4 : 8;
    EXPECT_EQ(peak.vector_bytes, specpoly::batch_lanes(p) * scalar_bytes);
    EXPECT_EQ(peak.fused, peak.vector_bytes > 16 && __builtin_cpu_supports("fma"));
  }
  EXPECT_GE(specpoly::measure_fma_peak(Precision::kDouble, 0, 0.005, 1).threads, 1);
}

TEST(FmaPeak, BadArgumentsNameTheirField) {
  auto message = [](int threads, double seconds, int rounds) {
    try {
      specpoly::measure_fma_peak(Precision::kDouble, threads, seconds, rounds);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message(-1, 0.01, 1).rfind("threads:", 0), 0u);
  EXPECT_EQ(message(1, 0.0, 1).rfind("seconds:", 0), 0u);
  EXPECT_EQ(message(1, std::nan(""), 1).rfind("seconds:", 0), 0u);
  EXPECT_EQ(message(1, 0.01, 0).rfind("rounds:", 0), 0u);
}

}  // namespace
