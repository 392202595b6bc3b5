#include "specpoly/render/path_search.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "specpoly/batch_solver.hpp"
#include "specpoly/chain_table.hpp"
#include "specpoly/solver.hpp"

namespace specpoly::render {

namespace {

std::unique_ptr<ConeTree> build_tree(const Scene& scene, bool conductors, bool dielectrics,
                                     double min_segment) {
  std::vector<ConeTriangle> triangles;
  for (size_t t = 0; t < scene.triangles.size(); ++t) {
    const Material& m = scene.materials[scene.material_of[t]];
    const bool take = (conductors && m.kind == MaterialKind::kConductor) ||
                      (dielectrics && m.kind == MaterialKind::kDielectric);
    if (!take) continue;
    ConeTriangle c;
    for (int i = 0; i < 3; ++i) {
      c.p[i] = scene.positions[scene.triangles[t][i]];
      c.n[i] = scene.normals[scene.triangles[t][i]];
    }
    c.eta = m.kind == MaterialKind::kDielectric ? m.int_ior / m.ext_ior : 1.0;
    c.id = static_cast<int>(t);
    triangles.push_back(c);
  }
  if (triangles.empty()) return nullptr;
  ConeTreeOptions options;
  options.min_segment = min_segment;
  return std::make_unique<ConeTree>(std::move(triangles), options);
}

// Tests of pieces per tuple, in proportion to the chain's kernel flops as a proxy for its solve.
// The scale was picked on two scenes: on the ring, RR (15k flops) did best at 64 tests (256 cost
// more pruning time than the solves they saved); on the slab, TT (627k flops) kept ~5 pairs per
// point at 2450 tests against ~160 at 64.
int refine_budget(const std::string& letters) {
  const ChainKernels<double>* kernels = find_chain<double>(letters);
  const int flops = kernels ? kernels->flops : 0;
  return std::clamp(flops / 256, 64, 4096);
}

bool has_short_segment(const SpecularPath& p, double min_segment) {
  for (size_t i = 0; i + 1 < p.vertices.size(); ++i)
    if (length(p.vertices[i + 1] - p.vertices[i]) < min_segment) return true;
  return false;
}

bool same_path(const SpecularPath& a, const SpecularPath& b, double tolerance) {
  for (size_t i = 0; i < a.vertices.size(); ++i)
    if (length(a.vertices[i] - b.vertices[i]) > tolerance) return false;
  return true;
}

}  // namespace

SpecularSet::SpecularSet(const Scene& scene, bool dielectric_reflection, bool prune,
                         double min_segment)
    : reflecting_(build_tree(scene, true, dielectric_reflection, min_segment)),
      refracting_(build_tree(scene, false, true, min_segment)),
      prune_(prune),
      min_segment_(min_segment) {}

void SpecularSet::enumerate(const std::string& letters, const Vec& a, const Vec& b,
                            const std::function<void(const int* ids)>& visit,
                            TraversalStats* stats) const {
  std::vector<const ConeTree*> trees;
  for (char letter : letters) trees.push_back(tree(letter));
  if (prune_) {
    tuples(trees, letters, a, b, visit, stats, refine_budget(letters));
    return;
  }
  // Every tuple, odometer order; consecutive vertices on one flat triangle are impossible.
  const int k = static_cast<int>(letters.size());
  std::vector<size_t> index(k, 0);
  std::vector<int> ids(k);
  while (true) {
    bool repeats = false;
    for (int i = 0; i < k; ++i) {
      ids[i] = trees[i]->triangle(index[i]).id;
      repeats |= i > 0 && ids[i] == ids[i - 1];
    }
    ++stats->tuples_tested;
    if (!repeats) visit(ids.data());
    int i = k - 1;
    while (i >= 0 && ++index[i] == trees[i]->size()) index[i--] = 0;
    if (i < 0) return;
  }
}

const ConeTree* SpecularSet::tree(char letter) const {
  return letter == 'R' ? reflecting_.get() : refracting_.get();
}

long long SpecularSet::tuple_count(const std::string& letters) const {
  long long count = 1;
  for (char letter : letters) {
    const ConeTree* t = tree(letter);
    count *= t ? static_cast<long long>(t->size()) : 0;
  }
  return count;
}

std::vector<FoundPath> find_paths(const Scene& scene, const EmbreeScene& rays,
                                  const SpecularSet& set, const std::string& letters,
                                  const Vec& light, const Vec& end, int end_triangle,
                                  ChainCounts* counts, SearchTimers* timers) {
  std::vector<FoundPath> found;
  const long long all = set.tuple_count(letters);
  if (all == 0) return found;  // a letter that no triangle of the scene holds
  counts->tuples_all += all;
  const int k = static_cast<int>(letters.size());
  double solving = 0, validation = 0;
  const double start = seconds_now();
  // One path of tuple `ids`: kept when it has no short segment, is new, carries light and is
  // visible along every segment.
  auto keep = [&](const int* ids, const PathVertex* vertices) {
    FoundPath f;
    f.path.letters = letters;
    f.path.triangles.assign(ids, ids + k);
    for (int i = 0; i < k; ++i) {
      f.path.vertices.push_back(vertices[i].position);
      f.path.u.push_back(vertices[i].u);
      f.path.v.push_back(vertices[i].v);
    }
    if (has_short_segment(f.path, set.min_segment())) return;
    for (const FoundPath& g : found)
      if (same_path(g.path, f.path, rays.epsilon())) return;
    if (!path_throughput(scene, light, f.path, end, &f.throughput)) return;
    bool visible = rays.visible(light, f.path.vertices[0], -1, ids[0]);
    for (int i = 0; visible && i + 1 < k; ++i)
      visible = rays.visible(f.path.vertices[i], f.path.vertices[i + 1], ids[i], ids[i + 1]);
    if (visible) visible = rays.visible(f.path.vertices[k - 1], end, ids[k - 1], end_triangle);
    if (visible) found.push_back(std::move(f));
  };
  auto fill = [&](Query& query, const int* ids) {
    query.chain = letters;
    query.start = light;
    query.end = end;
    query.triangles.resize(size_t(k));
    query.eta.assign(size_t(k), 1.0);
    for (int i = 0; i < k; ++i) {
      for (int c = 0; c < 3; ++c) {
        query.triangles[i].p[c] = scene.positions[scene.triangles[ids[i]][c]];
        query.triangles[i].n[c] = scene.normals[scene.triangles[ids[i]][c]];
      }
      if (letters[i] == 'T') query.eta[i] = index_ratio(scene, ids[i]);
    }
  };
  // Tuples go through the batch API (SIMD lanes across the tuples of this shading point, where
  // the chain has them, on this thread: the renderer's threads already take the pixels), in
  // flushes of kFlush tuples whose queries are reused from flush to flush.
  constexpr size_t kFlush = 256;
  thread_local std::vector<Query> pending;
  thread_local std::vector<int> pending_ids;
  size_t queued = 0;
  auto flush = [&] {
    if (queued == 0) return;
    const double t0 = seconds_now();
    BatchOptions options;
    options.threads = 1;
    options.batch = static_cast<int>(queued);
    BatchPaths answers;
    try {
      answers = solve_batch_paths(pending.data(), queued, Precision::kDouble, Options{}, options);
    } catch (const QueryError&) {
      // The solver's errors are the chain's (no generated kernels, say): no tuple has a path.
      // Geometry errors cannot arise: scenes drop zero-area triangles and reject zero normals
      // with the solver's own criteria (scene/meshes.py, query_check.cpp).
      answers = BatchPaths{};
    }
    const double t1 = seconds_now();
    solving += t1 - t0;
    for (size_t i = 0; i < answers.size(); ++i)
      for (int p = answers.offsets[i]; p < answers.offsets[i + 1]; ++p) {
        ++counts->paths_found;
        keep(&pending_ids[i * size_t(k)], &answers.vertices[size_t(p) * size_t(k)]);
      }
    validation += seconds_now() - t1;
    queued = 0;
  };
  TraversalStats traversal;
  set.enumerate(
      letters, light, end,
      [&](const int* ids) {
        ++counts->tuples_solved;
        if (pending.size() <= queued) pending.resize(queued + 1);
        pending_ids.resize((queued + 1) * size_t(k));
        fill(pending[queued], ids);
        std::copy(ids, ids + k, pending_ids.begin() + std::ptrdiff_t(queued * size_t(k)));
        ++queued;
        if (queued == kFlush) flush();
      },
      &traversal);
  flush();
  counts->tuples_tested += traversal.tuples_tested + traversal.tuples_culled_leaf;
  counts->paths_valid += static_cast<long long>(found.size());
  timers->solving += solving;
  timers->validation += validation;
  timers->pruning += seconds_now() - start - solving - validation;
  return found;
}

}  // namespace specpoly::render
