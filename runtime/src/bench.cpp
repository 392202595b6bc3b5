#include "specpoly/bench.hpp"

#include <algorithm>
#include <chrono>
#include <memory>

#include "specpoly/bisection.hpp"
#include "specpoly/phases.hpp"
#include "specpoly/query_check.hpp"

namespace specpoly {
namespace {

// Tuples run in blocks small enough for their states to stay in cache; within a block each
// phase runs over every tuple between two clock reads, so a clock read costs a fraction of a
// nanosecond per tuple and phases are timed directly, not by difference.
constexpr size_t kBlock = 32;
constexpr int kPhases = 6;
const char* const kNames[kPhases] = {"pack",        "coefficients", "bezout",
                                     "determinant", "roots",        "validation"};

template <typename Scalar>
void run_phase(const Phases<Scalar>& p, TupleState<Scalar>& s, int phase) {
  switch (phase) {
    case 0:
      p.pack(s);
      break;
    case 1:
      p.coefficients(s);
      break;
    case 2:
      p.bezout(s);
      break;
    case 3:
      p.determinant(s);
      break;
    case 4:
      p.roots(s);
      break;
    default:
      p.validate(s);
      break;
  }
}

// Chains without unrolled kernels run the bisection solver. Its phases (coefficient kernels per
// system, the root scan of det R(v), candidate polish and validation) are timed inside it; the
// whole solve is timed here, and the median total is what the benchmark reports.
template <typename Scalar>
BenchResult bench_bisection(const std::vector<Query>& queries, const Options& options,
                            int repeats) {
  std::vector<Phases<Scalar>> phases;
  phases.reserve(queries.size());
  for (const Query& q : queries) phases.emplace_back(q, options);
  auto state = std::make_unique<TupleState<Scalar>>();
  constexpr int kParts = 4;
  const char* const names[kParts] = {"pack", "coefficients", "roots", "validation"};
  std::vector<std::vector<double>> parts(kParts);
  std::vector<double> totals;
  BenchResult result;
  for (int r = 0; r <= repeats; ++r) {
    double seconds[kParts] = {}, total = 0;
    long paths = 0, evaluations = 0, systems = 0;
    for (size_t i = 0; i < phases.size(); ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      phases[i].pack(*state);
      const auto t1 = std::chrono::steady_clock::now();
      solve_by_bisection(queries[i], options, phases[i], *state);
      const auto t2 = std::chrono::steady_clock::now();
      const SolveStats& st = state->result.stats;
      seconds[0] += std::chrono::duration<double>(t1 - t0).count();
      seconds[1] += st.seconds_coefficients;
      seconds[2] += st.seconds_roots;
      seconds[3] += st.seconds_validation;
      total += std::chrono::duration<double>(t2 - t0).count();
      paths += long(state->result.paths.size());
      evaluations += st.det_evaluations;
      systems += st.systems;
    }
    if (r == 0) continue;
    const double per = 1e6 / double(phases.size());
    for (int k = 0; k < kParts; ++k) parts[k].push_back(seconds[k] * per);
    totals.push_back(total * per);
    result.paths = paths;
    result.det_evaluations = double(evaluations) / double(phases.size());
    result.systems = double(systems) / double(phases.size());
  }
  for (int k = 0; k < kParts; ++k) result.phases.emplace_back(names[k], median(parts[k]));
  result.us_per_tuple = median(totals);
  result.tuples = static_cast<int>(queries.size());
  result.repeats = repeats;
  return result;
}

template <typename Scalar>
BenchResult bench_typed(const std::vector<Query>& queries, const Options& options, int repeats) {
  for (size_t i = 0; i < queries.size(); ++i) check_query_geometry(queries[i], long(i));
  const ChainKernels<Scalar>* kernels = find_chain<Scalar>(queries.at(0).chain);
  if (kernels && (!kernels->determinant || options.solver == Solver::kBisection ||
                  options.solver == Solver::kQz))
    return bench_bisection<Scalar>(queries, options, repeats);
  std::vector<Phases<Scalar>> phases;
  phases.reserve(queries.size());
  for (const Query& q : queries) phases.emplace_back(q, options);
  auto states = std::make_unique<TupleState<Scalar>[]>(kBlock);
  std::vector<std::vector<double>> per_phase(kPhases);
  BenchResult result;
  for (int r = 0; r <= repeats; ++r) {  // repeat 0 warms caches and is not counted
    double seconds[kPhases] = {};
    long paths = 0;
    for (size_t begin = 0; begin < phases.size(); begin += kBlock) {
      const size_t end = std::min(phases.size(), begin + kBlock);
      for (int phase = 0; phase < kPhases; ++phase) {
        const auto t0 = std::chrono::steady_clock::now();
        for (size_t i = begin; i < end; ++i) run_phase(phases[i], states[i - begin], phase);
        const auto t1 = std::chrono::steady_clock::now();
        seconds[phase] += std::chrono::duration<double>(t1 - t0).count();
      }
      for (size_t i = begin; i < end; ++i) paths += long(states[i - begin].result.paths.size());
    }
    if (r == 0) continue;
    for (int phase = 0; phase < kPhases; ++phase)
      per_phase[phase].push_back(seconds[phase] * 1e6 / double(phases.size()));
    result.paths = paths;
  }
  std::vector<double> totals(static_cast<size_t>(repeats), 0.0);
  for (int phase = 0; phase < kPhases; ++phase) {
    result.phases.emplace_back(kNames[phase], median(per_phase[phase]));
    for (int r = 0; r < repeats; ++r) totals[r] += per_phase[phase][r];
  }
  result.us_per_tuple = median(totals);
  result.tuples = static_cast<int>(queries.size());
  result.repeats = repeats;
  return result;
}

}  // namespace

double median(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  const size_t n = x.size();
  return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

BenchResult bench(const std::vector<Query>& queries, Precision precision, const Options& options,
                  int repeats) {
  return precision == Precision::kFloat ? bench_typed<float>(queries, options, repeats)
                                        : bench_typed<double>(queries, options, repeats);
}

}  // namespace specpoly
