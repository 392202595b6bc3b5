// Per-phase timing of the solver over a set of tuples, on the calling thread.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "specpoly/batch_solver.hpp"
#include "specpoly/query.hpp"

namespace specpoly {

struct BenchResult {
  double us_per_tuple = 0;                             // median over repeats of the whole solve
  std::vector<std::pair<std::string, double>> phases;  // median µs per tuple, in phase order
  int tuples = 0;
  int repeats = 0;
  long paths = 0;
  double det_evaluations = 0;  // bisection: per tuple (LU factorisations of R(v))
  double systems = 0;          // bisection: polynomial systems solved per tuple
  // Batch API: fractions of the tuples that took a scalar path (BatchTimes' counts).
  double roots_scalar = 0, reduced = 0, validation_scalar = 0;
};

// The median of repeated timings (the mean of the middle two for an even count).
double median(std::vector<double> x);

BenchResult bench(const std::vector<Query>& queries, Precision precision, const Options& options,
                  int repeats);

// The batch API on the same tuples: us_per_tuple is wall time over all threads per tuple; the
// phases are thread-seconds per tuple (their sum exceeds the wall time with several threads).
BenchResult bench_batch(const std::vector<Query>& queries, Precision precision,
                        const Options& options, const BatchOptions& batch, int repeats);

}  // namespace specpoly
