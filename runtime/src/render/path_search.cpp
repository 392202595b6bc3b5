#include "specpoly/render/path_search.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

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
  Query query;
  query.chain = letters;
  query.start = light;
  query.end = end;
  query.triangles.resize(k);
  query.eta.assign(k, 1.0);
  double solving = 0, validation = 0;
  const double start = seconds_now();
  TraversalStats traversal;
  set.enumerate(
      letters, light, end,
      [&](const int* ids) {
        const double t0 = seconds_now();
        for (int i = 0; i < k; ++i) {
          for (int c = 0; c < 3; ++c) {
            query.triangles[i].p[c] = scene.positions[scene.triangles[ids[i]][c]];
            query.triangles[i].n[c] = scene.normals[scene.triangles[ids[i]][c]];
          }
          if (letters[i] == 'T') query.eta[i] = index_ratio(scene, ids[i]);
        }
        ++counts->tuples_solved;
        Result result;
        try {
          result = solve(query, Precision::kDouble);
        } catch (const QueryError&) {
          // A tuple the solver cannot take (say, a triangle degenerate in double) has no path.
        }
        const double t1 = seconds_now();
        solving += t1 - t0;
        counts->paths_found += static_cast<long long>(result.paths.size());
        for (const Path& p : result.paths) {
          FoundPath f;
          f.path.letters = letters;
          f.path.triangles.assign(ids, ids + k);
          for (const PathVertex& v : p.vertices) {
            f.path.vertices.push_back(v.position);
            f.path.u.push_back(v.u);
            f.path.v.push_back(v.v);
          }
          if (has_short_segment(f.path, set.min_segment())) continue;
          bool duplicate = false;
          for (const FoundPath& g : found) duplicate |= same_path(g.path, f.path, rays.epsilon());
          if (duplicate) continue;
          if (!path_throughput(scene, light, f.path, end, &f.throughput)) continue;
          bool visible = rays.visible(light, f.path.vertices[0], -1, ids[0]);
          for (int i = 0; visible && i + 1 < k; ++i)
            visible = rays.visible(f.path.vertices[i], f.path.vertices[i + 1], ids[i], ids[i + 1]);
          if (visible)
            visible = rays.visible(f.path.vertices[k - 1], end, ids[k - 1], end_triangle);
          if (visible) found.push_back(std::move(f));
        }
        validation += seconds_now() - t1;
      },
      &traversal);
  counts->tuples_tested += traversal.tuples_tested + traversal.tuples_culled_leaf;
  counts->paths_valid += static_cast<long long>(found.size());
  timers->solving += solving;
  timers->validation += validation;
  timers->pruning += seconds_now() - start - solving - validation;
  return found;
}

}  // namespace specpoly::render
