// The batch API: tuples of one chain in SIMD lanes (structure of arrays), chunks of tuples over
// TBB threads.
//
// A chunk of up to kChunk tuples goes through each stage before the next one starts, like the
// scalar benchmark's blocks: states stay in cache and a stage is timed with two clock reads per
// chunk. Within a chunk, tuples fill lane groups of the architecture's width. Packing (geometry
// normalisation) and the final polish and physics check stay per tuple and reuse the scalar
// phases, so a lane's answer differs from solve()'s only by the rounding of the batched stages.
#include "specpoly/batch_solver.hpp"

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <thread>

#include "batch/lane_stages.hpp"
#include "specpoly/bisection.hpp"
#include "specpoly/chain_table.hpp"
#include "specpoly/phases.hpp"
#include "specpoly/polish_rules.hpp"
#include "specpoly/query_check.hpp"
#include "specpoly/solver.hpp"

namespace specpoly {
namespace {

using batch::LaneBlock;
using batch::LaneStages;

constexpr int kChunk = batch::kChunkTuples;

using Clock = std::chrono::steady_clock;

// Per thread: a chunk's tuple states and lane groups (a few hundred kB), allocated once per
// thread and lane width and kept across calls: building them per call cost 5% of an R tuple.
template <typename Scalar>
struct Work {
  explicit Work(int width) : lanes(width), groups((kChunk + width - 1) / width) {
    for (auto& g : groups) g = std::make_unique<LaneBlock<Scalar>>();
  }
  int lanes;
  std::vector<std::unique_ptr<LaneBlock<Scalar>>> groups;
  TupleState<Scalar> states[kChunk];
  std::optional<Phases<Scalar>> phases[kChunk];
  std::vector<std::pair<Scalar, Scalar>> siblings;  // finish()'s seeds near grazing paths
  BatchTimes times;
};

template <typename Scalar>
Work<Scalar>& thread_work(int lanes) {
  thread_local std::unique_ptr<Work<Scalar>> work;
  if (!work || work->lanes != lanes) work = std::make_unique<Work<Scalar>>(lanes);
  return *work;
}

template <typename Scalar>
class ChunkSolver {
 public:
  ChunkSolver(const LaneStages<Scalar>& stages, int chain, const ChainKernels<Scalar>* kernels,
              const Options& options)
      : stages_(stages), chain_(chain), kernels_(kernels), options_(options) {}

  void solve(const Query* queries, int count, BatchPaths& out, Work<Scalar>& w, bool timed) const {
    const int lanes = stages_.lanes;
    const int groups = (count + lanes - 1) / lanes;
    auto t = Clock::now();
    auto lap = [&](double& seconds) {
      if (!timed) return;
      const auto now = Clock::now();
      seconds += std::chrono::duration<double>(now - t).count();
      t = now;
    };
    for (int i = 0; i < count; ++i) {
      w.phases[i].emplace(queries[i], options_, kernels_);
      w.phases[i]->reset(w.states[i]);
    }
    // All groups are transposed before any is packed: the pack stage loads each geometry row
    // as a vector, which waits until the eight scalar stores that wrote it have retired.
    for (int g = 0; g < groups; ++g) transpose_in(queries, w, g, count);
    for (int g = 0; g < groups; ++g) stages_.pack(chain_, *w.groups[g]);
    lap(w.times.pack);
    for (int g = 0; g < groups; ++g) stages_.coefficients(chain_, *w.groups[g]);
    lap(w.times.coefficients);
    for (int g = 0; g < groups; ++g) stages_.bezout(chain_, *w.groups[g]);
    lap(w.times.bezout);
    for (int g = 0; g < groups; ++g) stages_.determinant(chain_, *w.groups[g]);
    lap(w.times.determinant);
    for (int g = 0; g < groups; ++g) stages_.roots(chain_, *w.groups[g]);
    // Lanes whose roots the subdivision could not isolate run find_roots (this file is compiled
    // for the baseline processor, like the scalar path).
    for (int i = 0; i < count; ++i) {
      LaneBlock<Scalar>& blk = *w.groups[i / lanes];
      const int lane = i % lanes;
      if ((blk.flags[lane] & (batch::kLaneRootsScalar | batch::kLaneReduced |
                              batch::kLaneDegenerate)) != batch::kLaneRootsScalar)
        continue;
      TupleState<Scalar>& s = w.states[i];
      const int degree = s.kernels->det_degree;
      for (int k = 0; k <= degree; ++k) s.det[k] = blk.det[k * lanes + lane];
      s.det_degree = degree;
      w.phases[i]->roots(s);
      ++w.times.roots_scalar;
      blk.root_count[lane] = s.v_count;
      for (int r = 0; r < s.v_count; ++r) blk.roots[lane][r] = s.v_roots[r];
    }
    lap(w.times.roots);
    LaneBlock<Scalar>* chunk[kChunk];
    for (int g = 0; g < groups; ++g) chunk[g] = w.groups[g].get();
    stages_.candidates(chain_, chunk, groups);
    for (int i = 0; i < count; ++i) {
      TupleState<Scalar>& s = w.states[i];
      const Route taken = finish(*w.phases[i], s, *w.groups[i / lanes], i % lanes, w.siblings);
      ++w.times.tuples;
      w.times.reduced += taken == Route::kReduced;
      w.times.validation_scalar += taken == Route::kScalarValidation;
      for (const FoundVertex& p : s.found) {
        out.vertices.push_back(p.vertex);
        out.residuals.push_back(p.residual);
      }
      out.offsets.push_back(static_cast<int>(out.residuals.size()));
      out.stats.push_back(s.result.stats);
    }
    lap(w.times.validation);
  }

 private:
  // Lane i of group g takes tuple g * lanes + i; lanes past the last tuple repeat it, so that
  // they compute on valid data (their answers are dropped).
  void transpose_in(const Query* queries, Work<Scalar>& w, int g, int count) const {
    const int lanes = stages_.lanes;
    LaneBlock<Scalar>& blk = *w.groups[g];
    blk.lanes = lanes;
    blk.slack = Scalar(w.phases[0]->inside_tolerance());
    blk.seed_window = Scalar(w.phases[0]->seed_window());
    blk.newton_steps = w.phases[0]->newton_steps();
    blk.candidate_tolerance = Scalar(candidate_tolerance<Scalar>());
    blk.inside_tolerance = w.phases[0]->inside_tolerance();
    blk.law_tolerance = w.phases[0]->law_tolerance();
    for (int i = 0; i < lanes; ++i) {
      const int tuple = std::min(g * lanes + i, count - 1);
      const Query& q = queries[tuple];
      const Triangle& t = q.triangles[0];
      double* geo = blk.geometry + i;
      auto put = [&](int row, const Vec3<double>& p) {
        for (int c = 0; c < 3; ++c) geo[(row + c) * lanes] = p[c];
      };
      put(batch::kGeoStart, q.start);
      put(batch::kGeoEnd, q.end);
      for (int c = 0; c < 3; ++c) {
        put(batch::kGeoP0 + 3 * c, t.p[size_t(c)]);
        put(batch::kGeoN0 + 3 * c, t.n[size_t(c)]);
      }
      geo[batch::kGeoEta * lanes] = q.eta[0];
    }
  }

  // How a tuple's solve ended: all in lanes, or partly by the scalar phases.
  enum class Route { kLanes, kReduced, kScalarValidation };

  // The rest of a lane's solve on the scalar state: a lane whose u-degree dropped goes the
  // scalar way from its coefficients; the others take the batched determinant, roots and
  // candidates, and the scalar validation only for their special cases.
  Route finish(const Phases<Scalar>& ph, TupleState<Scalar>& s, const LaneBlock<Scalar>& blk,
               int lane, std::vector<std::pair<Scalar, Scalar>>& siblings) const {
    const int lanes = blk.lanes;
    const unsigned char flags = blk.flags[lane];
    if (flags & batch::kLaneReduced) {
      ph.pack(s);
      ph.coefficients(s);
      ph.bezout(s);
      ph.determinant(s);
      ph.roots(s);
      ph.validate(s);
      return Route::kReduced;
    }
    const ChainKernels<Scalar>& k = *s.kernels;
    SolveStats& stats = s.result.stats;
    s.found.clear();
    if (flags & batch::kLaneDegenerate) {
      stats.degenerate = true;
      return Route::kLanes;
    }
    stats.bezout_size = k.size;
    stats.degenerate = (flags & batch::kLaneDetZero) != 0;
    stats.v_roots = blk.root_count[lane];
    int degree = k.det_degree;
    while (degree > 0 && blk.det[degree * lanes + lane] == Scalar(0)) --degree;
    stats.det_degree = degree;
    // The scalar validation's inputs, for the tuples that need it.
    auto scalar_validation = [&] {
      for (int t = 0; t < k.terms_a; ++t) s.a[t] = blk.a[t * lanes + lane];
      for (int t = 0; t < k.terms_b; ++t) s.b[t] = blk.b[t * lanes + lane];
      s.full_degree = true;
      s.det_degree = k.det_degree;
      for (int i = 0; i <= k.det_degree; ++i) s.det[i] = blk.det[i * lanes + lane];
      s.v_count = blk.root_count[lane];
      for (int r = 0; r < s.v_count; ++r) s.v_roots[r] = blk.roots[lane][r];
      stats.candidates = stats.rejected = 0;
      ph.validate(s);
    };
    if (flags & batch::kLaneValidateScalar) {
      scalar_validation();
      return Route::kScalarValidation;
    }
    // The lanes polished the candidates; a path whose curves graze seeds its neighbour, which
    // only the scalar validation searches: then it redoes the tuple.
    siblings.clear();
    for (int c = 0; c < blk.cand_count[lane]; ++c) {
      if (!blk.cand_ok[lane][c]) continue;
      ++stats.candidates;
      if (!blk.cand_valid[lane][c]) {
        ++stats.rejected;
        continue;
      }
      // The position by reference where the lanes left it: a copy built here just before the
      // call was reloaded in wider pieces than it was stored in, and stalled store forwarding.
      ph.record_path(s, blk.cand_u[lane][c], blk.cand_v[lane][c], blk.cand_x[lane][c],
                     blk.cand_residual[lane][c], blk.cand_g[lane][c], &siblings);
    }
    if (siblings.empty()) return Route::kLanes;
    scalar_validation();
    return Route::kScalarValidation;
  }

  const LaneStages<Scalar>& stages_;
  int chain_;
  const ChainKernels<Scalar>* kernels_;
  const Options& options_;
};

void add_times(BatchTimes& into, const BatchTimes& t) {
  into.pack += t.pack;
  into.coefficients += t.coefficients;
  into.bezout += t.bezout;
  into.determinant += t.determinant;
  into.roots += t.roots;
  into.validation += t.validation;
  into.tuples += t.tuples;
  into.roots_scalar += t.roots_scalar;
  into.reduced += t.reduced;
  into.validation_scalar += t.validation_scalar;
}

// The threads' times summed into *times, when asked for.
void collect_times(tbb::combinable<BatchTimes>& spent, BatchTimes* times) {
  if (!times) return;
  *times = BatchTimes{};
  spent.combine_each([&](const BatchTimes& t) { add_times(*times, t); });
}

// Tasks per thread at least, where `grain` would give fewer: tuples differ in cost (an RRR
// tuple's v-roots range over tens), and with one task per thread the slowest one sets the wall
// time, while the threads take tasks as they finish.
constexpr size_t kTasksPerThread = 4;

// Tuples per task: `grain`, or fewer where a batch on several threads would have fewer than
// kTasksPerThread tasks per thread (60 RRR tuples would otherwise be one task of 256).
size_t task_grain(size_t n, int grain, int threads) {
  const size_t c = size_t(thread_count(threads));
  const size_t tasks = c > 1 ? c * kTasksPerThread : 1;
  return std::max<size_t>(1, std::min(size_t(std::max(1, grain)), (n + tasks - 1) / tasks));
}

// The arena of `threads` threads for this calling thread's batches, kept from call to call: one
// built per call had the workers join a fresh arena every call (two threads: R 0.3177 -> 0.2971
// and T 0.5251 -> 0.5066 us per tuple, best of 8 interleaved rounds). One per calling thread, so
// that concurrent callers keep arenas of their own, as before.
tbb::task_arena& arena_for(int threads) {
  thread_local std::map<int, std::unique_ptr<tbb::task_arena>> arenas;
  auto& arena = arenas[threads];
  if (!arena) arena = std::make_unique<tbb::task_arena>(threads);
  return *arena;
}

// Runs body(task, begin, end) for the tasks of `grain` tuples that tile [0, n), on `threads`
// threads (0: all cores).
template <typename Body>
void parallel_tasks(size_t n, size_t grain, int threads, const Body& body) {
  const size_t tasks = (n + grain - 1) / grain;
  auto run = [&](size_t t) { body(t, t * grain, std::min(n, (t + 1) * grain)); };
  if (thread_count(threads) == 1 || tasks <= 1) {
    for (size_t t = 0; t < tasks; ++t) run(t);
    return;
  }
  arena_for(thread_count(threads)).execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, tasks, 1),
        [&](const tbb::blocked_range<size_t>& r) {
          for (size_t t = r.begin(); t < r.end(); ++t) run(t);
        },
        tbb::simple_partitioner());
  });
}

void append_result(BatchPaths& out, const Result& r) {
  for (const Path& p : r.paths) {
    out.vertices.insert(out.vertices.end(), p.vertices.begin(), p.vertices.end());
    out.residuals.push_back(p.residual);
  }
  out.offsets.push_back(static_cast<int>(out.residuals.size()));
  out.stats.push_back(r.stats);
}

// Runs body(task, begin, end) as parallel_tasks does, each task first testing its own tuples'
// geometry: checked serially before the threads started, the check held R on two threads to
// 1.75x. A task with a bad tuple solves nothing, and the throwing check then reports the batch's
// first bad tuple, as the serial check did.
template <typename Body>
void checked_tasks(const Query* queries, size_t n, size_t grain, int threads, const Body& body) {
  std::atomic<bool> bad{false};
  parallel_tasks(n, grain, threads, [&](size_t task, size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i)
      if (!query_geometry_ok(queries[i])) {
        bad = true;
        return;
      }
    body(task, begin, end);
  });
  if (bad)
    for (size_t i = 0; i < n; ++i) check_query_geometry(queries[i], long(i));
}

// The tasks' pieces, in order, as one batch, each piece copied by the thread pool into its
// place (a serial copy was 1.5% of an R batch).
BatchPaths join(std::vector<BatchPaths>& pieces, int length, int threads) {
  BatchPaths all;
  all.length = length;
  std::vector<size_t> tuples(pieces.size() + 1, 0), paths(pieces.size() + 1, 0);
  for (size_t k = 0; k < pieces.size(); ++k) {
    tuples[k + 1] = tuples[k] + pieces[k].stats.size();
    paths[k + 1] = paths[k] + pieces[k].residuals.size();
  }
  all.offsets.resize(tuples.back() + 1);
  all.stats.resize(tuples.back());
  all.residuals.resize(paths.back());
  all.vertices.resize(paths.back() * size_t(length));
  all.offsets[0] = 0;
  parallel_tasks(pieces.size(), 1, threads, [&](size_t k, size_t, size_t) {
    BatchPaths& p = pieces[k];
    const int base = static_cast<int>(paths[k]);
    for (size_t i = 1; i < p.offsets.size(); ++i) all.offsets[tuples[k] + i] = base + p.offsets[i];
    std::copy(p.stats.begin(), p.stats.end(), all.stats.begin() + std::ptrdiff_t(tuples[k]));
    std::copy(p.residuals.begin(), p.residuals.end(),
              all.residuals.begin() + std::ptrdiff_t(paths[k]));
    std::copy(p.vertices.begin(), p.vertices.end(),
              all.vertices.begin() + std::ptrdiff_t(paths[k] * size_t(length)));
    p = BatchPaths{};
  });
  return all;
}

template <typename Scalar>
BatchPaths solve_typed(const Query* queries, size_t n, const Options& options,
                       const BatchOptions& batch, BatchTimes* times) {
  if (n == 0) {
    BatchPaths none;
    none.offsets.push_back(0);
    return none;
  }
  const std::string& chain = queries[0].chain;
  for (size_t i = 1; i < n; ++i)
    if (queries[i].chain != chain) throw QueryError("chain: a batch holds one chain type");
  const ChainKernels<Scalar>* kernels = find_chain<Scalar>(chain);
  const int length = static_cast<int>(chain.size());
  // arch "none": the scalar solver tuple by tuple (over threads), the baseline of the lanes.
  const bool expand = kernels && kernels->determinant && batch.arch != "none" &&
                      (options.solver == Solver::kAuto || options.solver == Solver::kExpand);
  const size_t grain = task_grain(n, batch.batch, batch.threads);
  // One piece per task, each sized for its tuples, joined in order at the end.
  std::vector<BatchPaths> pieces((n + grain - 1) / grain);
  auto piece = [&](size_t task, size_t begin, size_t end) -> BatchPaths& {
    BatchPaths& p = pieces[task];
    p.offsets.reserve(end - begin + 1);
    p.stats.reserve(end - begin);
    // About one path per tuple (planted R and T: 1.03-1.08); room for two avoids regrowth.
    p.residuals.reserve(2 * (end - begin));
    p.vertices.reserve(2 * (end - begin) * size_t(length));
    p.offsets.push_back(0);
    return p;
  };
  // Multi-vertex chains with one system per tuple (those that start with T have several, and
  // put them in lanes themselves): the coefficient kernels of a lane group's tuples side by
  // side, then the bisection solver per tuple.
  const bool across = !expand && kernels && length > 1 && chain[0] != 'T' && batch.arch != "none" &&
                      options.solver != Solver::kExpand;
  if (!expand && !across) {
    // Tuple by tuple (bisection, QZ, or a chain without unrolled kernels), still over threads.
    checked_tasks(queries, n, grain, batch.threads, [&](size_t task, size_t begin, size_t end) {
      BatchPaths& out = piece(task, begin, end);
      for (size_t i = begin; i < end; ++i)
        append_result(out, solve_checked<Scalar>(queries[i], options));
    });
    return join(pieces, length, batch.threads);
  }
  const LaneStages<Scalar> stages = batch::select_stages<Scalar>(batch.arch);
  if (across) {
    const int index = chain_index(chain);
    tbb::combinable<BatchTimes> spent;
    checked_tasks(queries, n, grain, batch.threads, [&](size_t task, size_t begin, size_t end) {
      BatchPaths& out = piece(task, begin, end);
      BatchTimes& t = spent.local();
      thread_local std::vector<TupleState<Scalar>> states;
      thread_local std::vector<Scalar> in, a, b;
      const size_t lanes = size_t(stages.lanes);
      states.resize(std::max(states.size(), lanes));
      in.resize(lanes * size_t(kernels->input_count));
      a.resize(lanes * size_t(kernels->terms_a));
      b.resize(lanes * size_t(kernels->terms_b));
      std::vector<Phases<Scalar>> phases;
      phases.reserve(lanes);
      for (size_t i = begin; i < end; i += lanes) {
        const size_t count = std::min(end - i, lanes);
        const auto t0 = Clock::now();
        phases.clear();
        for (size_t j = 0; j < count; ++j) {
          phases.emplace_back(queries[i + j], options, kernels);
          phases[j].reset(states[j]);
          phases[j].pack(states[j]);
          std::copy_n(states[j].in, kernels->input_count,
                      in.data() + j * size_t(kernels->input_count));
        }
        const auto t1 = Clock::now();
        stages.systems(index, int(count), in.data(), a.data(), b.data());
        const auto t2 = Clock::now();
        t.pack += std::chrono::duration<double>(t1 - t0).count();
        t.coefficients += std::chrono::duration<double>(t2 - t1).count();
        for (size_t j = 0; j < count; ++j) {
          solve_by_bisection(queries[i + j], options, phases[j], states[j],
                             a.data() + j * size_t(kernels->terms_a),
                             b.data() + j * size_t(kernels->terms_b));
          const SolveStats& st = states[j].result.stats;
          t.coefficients += st.seconds_coefficients;
          t.roots += st.seconds_roots;
          t.validation += st.seconds_validation;
          append_result(out, states[j].result);
        }
        t.tuples += long(count);
      }
    });
    collect_times(spent, times);
    return join(pieces, length, batch.threads);
  }
  Phases<Scalar> check(queries[0], options);  // the query errors of solve(), before any thread
  (void)check;
  const ChunkSolver<Scalar> solver(stages, chain_index(chain), kernels, options);
  tbb::combinable<BatchTimes> spent;
  checked_tasks(queries, n, grain, batch.threads, [&](size_t task, size_t begin, size_t end) {
    BatchPaths& out = piece(task, begin, end);
    Work<Scalar>& w = thread_work<Scalar>(stages.lanes);
    w.times = BatchTimes{};
    for (size_t i = begin; i < end; i += kChunk) {
      const int count = static_cast<int>(std::min(end - i, size_t(kChunk)));
      solver.solve(queries + i, count, out, w, times != nullptr);
    }
    add_times(spent.local(), w.times);
  });
  collect_times(spent, times);
  return join(pieces, length, batch.threads);
}

}  // namespace

Result BatchPaths::result(size_t tuple) const {
  Result r;
  r.stats = stats[tuple];
  for (int p = offsets[tuple]; p < offsets[tuple + 1]; ++p) {
    const auto first = vertices.begin() + std::ptrdiff_t(p) * length;
    r.paths.push_back(Path{std::vector<PathVertex>(first, first + length), residuals[size_t(p)]});
  }
  return r;
}

BatchPaths solve_batch_paths(const Query* queries, size_t count, Precision precision,
                             const Options& options, const BatchOptions& batch, BatchTimes* times) {
  return precision == Precision::kFloat
             ? solve_typed<float>(queries, count, options, batch, times)
             : solve_typed<double>(queries, count, options, batch, times);
}

BatchPaths solve_batch_paths(const std::vector<Query>& queries, Precision precision,
                             const Options& options, const BatchOptions& batch, BatchTimes* times) {
  return solve_batch_paths(queries.data(), queries.size(), precision, options, batch, times);
}

std::vector<Result> solve_batch(const std::vector<Query>& queries, Precision precision,
                                const Options& options, const BatchOptions& batch,
                                BatchTimes* times) {
  const BatchPaths flat = solve_batch_paths(queries, precision, options, batch, times);
  std::vector<Result> results;
  results.reserve(flat.size());
  for (size_t i = 0; i < flat.size(); ++i) results.push_back(flat.result(i));
  return results;
}

std::string batch_arch(const std::string& arch) {
  if (arch == "none") return arch;
  return arch == "auto" ? batch::best_arch() : batch::select_stages<double>(arch).arch;
}

int thread_count(int threads) {
  return threads > 0 ? threads
                     : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

int batch_lanes(Precision precision, const std::string& arch) {
  if (arch == "none") return 1;
  return precision == Precision::kFloat ? batch::select_stages<float>(arch).lanes
                                        : batch::select_stages<double>(arch).lanes;
}

}  // namespace specpoly
