// Timing of the batch API: wall time of whole solve_batch_paths calls (the flat answers, as a
// renderer would take them), and its stage clocks.
#include <algorithm>
#include <chrono>

#include "specpoly/bench.hpp"

namespace specpoly {

BenchResult bench_batch(const std::vector<Query>& queries, Precision precision,
                        const Options& options, const BatchOptions& batch, int repeats) {
  const char* const names[6] = {"pack",        "coefficients", "bezout",
                                "determinant", "roots",        "validation"};
  std::vector<std::vector<double>> phases(6);
  std::vector<double> totals;
  BenchResult result;
  const double per = 1e6 / double(std::max<size_t>(1, queries.size()));
  for (int r = 0; r <= repeats; ++r) {  // repeat 0 warms caches and threads, and is not counted
    BatchTimes times;
    const auto t0 = std::chrono::steady_clock::now();
    BatchPaths results = solve_batch_paths(queries, precision, options, batch, &times);
    const auto t1 = std::chrono::steady_clock::now();
    const long paths = long(results.residuals.size());
    results = BatchPaths{};  // freed outside the timed call
    if (r == 0) continue;
    totals.push_back(std::chrono::duration<double>(t1 - t0).count() * per);
    const double seconds[6] = {times.pack,        times.coefficients, times.bezout,
                               times.determinant, times.roots,        times.validation};
    for (int k = 0; k < 6; ++k) phases[k].push_back(seconds[k] * per);
    result.paths = paths;
    if (times.tuples > 0) {
      result.roots_scalar = double(times.roots_scalar) / double(times.tuples);
      result.reduced = double(times.reduced) / double(times.tuples);
      result.validation_scalar = double(times.validation_scalar) / double(times.tuples);
    }
  }
  // Tuple-by-tuple solves (bisection chains) have no stage clocks.
  for (int k = 0; k < 6; ++k)
    if (median(phases[k]) > 0) result.phases.emplace_back(names[k], median(phases[k]));
  result.us_per_tuple = median(totals);
  result.tuples = static_cast<int>(queries.size());
  result.repeats = repeats;
  return result;
}

}  // namespace specpoly
