// Solving many tuples of one chain in one call: SIMD lanes across tuples, threads across batches.
#pragma once

#include <string>
#include <vector>

#include "specpoly/query.hpp"

namespace specpoly {

struct BatchOptions {
  int threads = 0;  // 0: all cores
  int batch = 256;  // tuples per task handed to a thread
  // SIMD lanes: auto, avx512, avx2, scalar (the batched stages at one lane), or none (the
  // scalar solver, tuple by tuple)
  std::string arch = "auto";
};

// Seconds spent in each stage, summed over threads (filled only when asked for: the clock reads
// are per chunk of tuples, a few nanoseconds per tuple).
struct BatchTimes {
  double pack = 0, coefficients = 0, bezout = 0, determinant = 0, roots = 0, validation = 0;
  // Tuples of the batched stages, and those that took a scalar path for part of the solve: the
  // roots of det R(v) (find_roots), the whole solve after a drop of the u-degree, or validation.
  long tuples = 0, roots_scalar = 0, reduced = 0, validation_scalar = 0;
};

// A batch's answers in flat arrays, filled without an allocation per tuple or path: tuple i's
// paths are p in [offsets[i], offsets[i + 1]), path p's vertices
// vertices[p * length .. (p + 1) * length).
struct BatchPaths {
  int length = 0;            // vertices per path: the chain's
  std::vector<int> offsets;  // one more than the tuples
  std::vector<PathVertex> vertices;
  std::vector<double> residuals;  // per path
  std::vector<SolveStats> stats;  // per tuple
  size_t size() const { return stats.size(); }
  Result result(size_t tuple) const;  // tuple's answer as solve() gives it
};

// The batch API: answers in query order, the same paths as solve() up to rounding. Every query must
// name the same chain. Chains with unrolled kernels (one vertex) run the batched stages;
// multi-vertex chains that start with R run their coefficient kernels a lane per tuple, then the
// bisection solver per tuple; others, and the QZ solver, solve tuple by tuple, spread over the
// threads alike.
BatchPaths solve_batch_paths(const std::vector<Query>& queries, Precision precision,
                             const Options& options = {}, const BatchOptions& batch = {},
                             BatchTimes* times = nullptr);
// The first `count` of an array of queries (a caller's reused buffer).
BatchPaths solve_batch_paths(const Query* queries, size_t count, Precision precision,
                             const Options& options = {}, const BatchOptions& batch = {},
                             BatchTimes* times = nullptr);

// The same as one Result per query.
std::vector<Result> solve_batch(const std::vector<Query>& queries, Precision precision,
                                const Options& options = {}, const BatchOptions& batch = {},
                                BatchTimes* times = nullptr);

// The SIMD architecture that arch "auto" stands for on this processor, and its lanes.
std::string batch_arch(const std::string& arch = "auto");
int batch_lanes(Precision precision, const std::string& arch = "auto");

// Threads that a `threads` option means: itself, or all cores for 0.
int thread_count(int threads);

}  // namespace specpoly
