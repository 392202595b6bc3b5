// The solve of one tuple split into the phases that the benchmark times separately:
// pack -> coefficients -> Bézout -> determinant -> roots -> validation.
#pragma once

#include <utility>
#include <vector>

#include "specpoly/bivariate.hpp"
#include "specpoly/chain_table.hpp"
#include "specpoly/query.hpp"
#include "specpoly/root_rules.hpp"
#include "specpoly/validate.hpp"

namespace specpoly {

template <typename Scalar>
struct TupleState {
  const ChainKernels<Scalar>* kernels = nullptr;
  // Geometry is translated to the first triangle's centroid and scaled to unit size, and vertex
  // normals share one scale, so coefficients stay within range in float.
  Vec3<double> center;
  double scale = 1;
  Scalar in[Capacity::kInputs];
  std::vector<Scalar> scratch;  // the coefficient kernel's temporaries, sized at pack
  Scalar a[Capacity::kTerms], b[Capacity::kTerms];
  Scalar r[Capacity::kExpandSize * Capacity::kExpandSize * (Capacity::kEntryDegree + 1)];
  Scalar det[Capacity::kReducedDetDegree + 1];
  int det_degree = -1;
  bool full_degree = true;
  Scalar v_roots[Capacity::kReducedDetDegree];
  int v_count = 0;
  double eta[8];
  // The expand solver's paths as validation finds them; validate() copies them to result.paths,
  // the batch API reads them directly (no allocation per path).
  std::vector<FoundVertex> found;
  Result result;
};

template <typename Scalar>
class Phases {
 public:
  Phases(const Query& query, const Options& options);
  // With the chain's kernels already looked up (the batch API: one lookup per batch, not per
  // tuple); they must be query.chain's.
  Phases(const Query& query, const Options& options, const ChainKernels<Scalar>* kernels);
  // Clears the answers and statistics of a state about to take this query.
  void reset(TupleState<Scalar>& s) const;
  void pack(TupleState<Scalar>& s) const;
  void coefficients(TupleState<Scalar>& s) const;
  // The part of coefficients() after the kernel, for coefficients computed elsewhere (the
  // bisection solver's systems in SIMD lanes): a and b scaled to unit size, degeneracy flagged.
  void normalise(TupleState<Scalar>& s) const;
  void bezout(TupleState<Scalar>& s) const;
  void determinant(TupleState<Scalar>& s) const;
  void roots(TupleState<Scalar>& s) const;
  void validate(TupleState<Scalar>& s) const;
  // A valid path at (u, v), surface point x: into the found list (once), and where the curves
  // a = 0 and b = 0 graze (gradients g), seeds for its close neighbour into siblings.
  void record_path(TupleState<Scalar>& s, Scalar u, Scalar v, const Vec3<double>& x,
                   double residual, const Scalar g[4],
                   std::vector<std::pair<Scalar, Scalar>>* siblings) const;
  double inside_tolerance() const { return inside_tolerance_; }
  // u-seeds at a v-root are sought on [-w, 1 - v + w] for this w, in the scalar validation and
  // the lanes alike (kSeedWindowMargin).
  double seed_window() const { return inside_tolerance_ + kSeedWindowMargin; }
  double law_tolerance() const { return law_tolerance_; }
  int newton_steps() const { return newton_steps_; }

 private:
  // Polishes (u, v) on (a, b) and validates it; a valid path whose curves a = 0 and b = 0 cross
  // at a grazing angle appends seeds for its close neighbour to siblings (when given).
  void add_candidate(TupleState<Scalar>& s, const ExpandBivariate<Scalar>& fa,
                     const ExpandBivariate<Scalar>& fb, Scalar u, Scalar v,
                     std::vector<std::pair<Scalar, Scalar>>* siblings) const;
  // The rest of add_candidate for a candidate polished to convergence: the physics check, then
  // record_path. g holds (da/du, da/dv, db/du, db/dv) at (u, v).
  void accept_candidate(TupleState<Scalar>& s, Scalar u, Scalar v, const Scalar g[4],
                        std::vector<std::pair<Scalar, Scalar>>* siblings) const;
  const Query& query_;
  const ChainKernels<Scalar>* kernels_;
  int newton_steps_;
  double inside_tolerance_, law_tolerance_;
};

// solve() of a query whose geometry the caller has checked (check_query_geometry): the batch API
// checks a whole batch before its threads start, and then solves tuple by tuple.
template <typename Scalar>
Result solve_checked(const Query& query, const Options& options);

}  // namespace specpoly
