#include "specpoly/bench.hpp"

#include <algorithm>
#include <chrono>
#include <memory>

#include "specpoly/phases.hpp"

namespace specpoly {
namespace {

double median(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  const size_t n = x.size();
  return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

// Runs the first `depth` phases of every tuple; phase costs are differences of these prefixes,
// which keeps clock reads out of the sub-microsecond phases themselves.
template <typename Scalar>
double run_prefix(const std::vector<Phases<Scalar>>& phases, TupleState<Scalar>& state, int depth,
                  long& paths) {
  const auto begin = std::chrono::steady_clock::now();
  for (const auto& p : phases) {
    p.pack(state);
    if (depth > 1) p.coefficients(state);
    if (depth > 2) p.bezout(state);
    if (depth > 3) p.determinant(state);
    if (depth > 4) p.roots(state);
    if (depth > 5) p.validate(state);
    paths += static_cast<long>(state.result.paths.size());
  }
  const auto end = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::micro>(end - begin).count() /
         static_cast<double>(phases.size());
}

template <typename Scalar>
BenchResult bench_typed(const std::vector<Query>& queries, const Options& options, int repeats) {
  std::vector<Phases<Scalar>> phases;
  phases.reserve(queries.size());
  for (const Query& q : queries) phases.emplace_back(q, options);
  auto state = std::make_unique<TupleState<Scalar>>();
  static const char* names[] = {"pack",        "coefficients", "bezout",
                                "determinant", "roots",        "validation"};
  constexpr int kPhases = 6;
  std::vector<std::vector<double>> prefix(kPhases);
  BenchResult result;
  long warm = 0;
  run_prefix(phases, *state, kPhases, warm);
  for (int r = 0; r < repeats; ++r) {
    for (int depth = 1; depth <= kPhases; ++depth) {
      long paths = 0;
      prefix[depth - 1].push_back(run_prefix(phases, *state, depth, paths));
      if (depth == kPhases) result.paths = paths;
    }
  }
  double previous = 0;
  for (int d = 0; d < kPhases; ++d) {
    const double m = median(prefix[d]);
    result.phases.emplace_back(names[d], std::max(0.0, m - previous));
    previous = m;
  }
  result.us_per_tuple = median(prefix[kPhases - 1]);
  result.tuples = static_cast<int>(queries.size());
  result.repeats = repeats;
  return result;
}

}  // namespace

BenchResult bench(const std::vector<Query>& queries, Precision precision, const Options& options,
                  int repeats) {
  return precision == Precision::kFloat ? bench_typed<float>(queries, options, repeats)
                                        : bench_typed<double>(queries, options, repeats);
}

}  // namespace specpoly
