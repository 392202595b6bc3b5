// The pruning hierarchy against brute force: every tuple for which the exact solver finds a path
// (and every path planted by forward tracing) must be visited; the culling ratio and the speed of
// single-vertex queries on a 20k-triangle wavy heightfield are printed.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "specpoly/render/cone_tree.hpp"
#include "specpoly/solver.hpp"

namespace {

using specpoly::render::ConeTree;
using specpoly::render::ConeTriangle;
using specpoly::render::TraversalStats;
using specpoly::render::Vec;
using Tuple = std::vector<int>;

double height(const Vec& x, double amplitude) {
  return amplitude * (std::sin(2.1 * x.x + 0.3) * std::cos(1.7 * x.z - 0.2) +
                      0.5 * std::sin(3.3 * (x.x + x.z) + 1.1));
}

Vec height_normal(const Vec& x, double amplitude) {
  const double hx = amplitude * (2.1 * std::cos(2.1 * x.x + 0.3) * std::cos(1.7 * x.z - 0.2) +
                                 0.5 * 3.3 * std::cos(3.3 * (x.x + x.z) + 1.1));
  const double hz = amplitude * (-1.7 * std::sin(2.1 * x.x + 0.3) * std::sin(1.7 * x.z - 0.2) +
                                 0.5 * 3.3 * std::cos(3.3 * (x.x + x.z) + 1.1));
  return specpoly::normalize(Vec{-hx, 1, -hz});
}

// A wavy sheet y = y0 + h(x, z) over [x0, x0 + size]^2 (x and z), cells x cells squares of two
// triangles, smooth vertex normals; up: geometric and shading normals point to +y, else to -y.
std::vector<ConeTriangle> heightfield(int cells, double x0, double size, double y0,
                                      double amplitude, bool up, double eta, int first_id) {
  std::vector<ConeTriangle> out;
  const double step = size / cells;
  auto vertex = [&](int i, int j) {
    Vec p{x0 + i * step, 0, x0 + j * step};
    p.y = y0 + height(p, amplitude);
    return p;
  };
  auto add = [&](Vec p0, Vec p1, Vec p2) {
    ConeTriangle t;
    if (!up) std::swap(p1, p2);
    t.p = {p0, p1, p2};
    for (int c = 0; c < 3; ++c) t.n[c] = height_normal(t.p[c], amplitude) * (up ? 1.0 : -1.0);
    t.eta = eta;
    t.id = first_id + static_cast<int>(out.size());
    out.push_back(t);
  };
  for (int i = 0; i < cells; ++i) {
    for (int j = 0; j < cells; ++j) {
      add(vertex(i, j), vertex(i, j + 1), vertex(i + 1, j));
      add(vertex(i + 1, j), vertex(i, j + 1), vertex(i + 1, j + 1));
    }
  }
  return out;
}

// Random triangles in [-1, 1]^3 with vertex normals perturbed off the geometric normal.
std::vector<ConeTriangle> random_triangles(std::mt19937& rng, int count, double eta, int first_id) {
  std::uniform_real_distribution<double> u(-1, 1), size(0.2, 0.6);
  auto rvec = [&] { return Vec{u(rng), u(rng), u(rng)}; };
  std::vector<ConeTriangle> out;
  for (int i = 0; i < count; ++i) {
    ConeTriangle t;
    const Vec c = rvec();
    t.p = {c + rvec() * size(rng), c + rvec() * size(rng), c + rvec() * size(rng)};
    const Vec g = specpoly::cross(t.p[1] - t.p[0], t.p[2] - t.p[0]);
    if (specpoly::length(g) < 1e-3) {
      --i;
      continue;
    }
    for (int k = 0; k < 3; ++k) t.n[k] = specpoly::normalize(g) + rvec() * 0.3;
    t.eta = eta;
    t.id = first_id + i;
    out.push_back(t);
  }
  return out;
}

specpoly::Triangle to_triangle(const ConeTriangle& t) { return {t.p, t.n}; }

// Tuples (by id) for which the exact solver returns at least one path.
// Whether a path keeps its consecutive vertices min_segment apart (the renderer drops others).
bool long_segments(const specpoly::Path& p, double min_segment) {
  for (size_t i = 0; i + 1 < p.vertices.size(); ++i)
    if (specpoly::length(p.vertices[i + 1].position - p.vertices[i].position) < min_segment)
      return false;
  return true;
}

std::set<Tuple> brute_force(const std::vector<const std::vector<ConeTriangle>*>& sets,
                            const std::string& letters, const Vec& a, const Vec& b, long long* all,
                            double min_segment) {
  std::set<Tuple> truth;
  specpoly::Query q;
  q.chain = letters;
  q.start = a;
  q.end = b;
  const int k = static_cast<int>(letters.size());
  q.triangles.resize(k);
  q.eta.assign(k, 1.0);
  std::vector<size_t> index(k, 0);
  while (true) {
    bool repeat = false;
    Tuple ids(k);
    for (int i = 0; i < k; ++i) {
      const ConeTriangle& t = (*sets[i])[index[i]];
      ids[i] = t.id;
      repeat |= i > 0 && ids[i] == ids[i - 1];
      q.triangles[i] = to_triangle(t);
      q.eta[i] = letters[i] == 'T' ? t.eta : 1.0;
    }
    if (!repeat) {
      ++*all;
      try {
        for (const specpoly::Path& p : specpoly::solve(q, specpoly::Precision::kDouble).paths)
          if (long_segments(p, min_segment)) truth.insert(ids);
      } catch (const specpoly::QueryError&) {
      }
    }
    int i = k - 1;
    while (i >= 0 && ++index[i] == sets[i]->size()) index[i--] = 0;
    if (i < 0) break;
  }
  return truth;
}

std::set<Tuple> traversed(const std::vector<const ConeTree*>& trees, const std::string& letters,
                          const Vec& a, const Vec& b, TraversalStats* stats, int budget = 64) {
  std::set<Tuple> out;
  const size_t k = letters.size();
  specpoly::render::tuples(
      trees, letters, a, b, [&](const int* ids) { out.insert(Tuple(ids, ids + k)); }, stats,
      budget);
  return out;
}

// --- forward tracing, written here independently of the solver and the tree ---

Vec interpolate(const std::array<Vec, 3>& v, double u, double w) {
  return v[0] * (1 - u - w) + v[1] * u + v[2] * w;
}

Vec geometric_normal(const ConeTriangle& t) {
  return specpoly::cross(t.p[1] - t.p[0], t.p[2] - t.p[0]);
}

// The specular direction at x for a ray arriving along unit d; false on total internal reflection.
bool scatter(char letter, const ConeTriangle& t, const Vec& from, const Vec& x, double u, double w,
             Vec* out) {
  const Vec d = specpoly::normalize(x - from);
  Vec n = specpoly::normalize(interpolate(t.n, u, w));
  if (specpoly::dot(n, d) > 0) n = -n;
  const double c = -specpoly::dot(n, d);
  if (letter == 'R') {
    *out = d + n * (2 * c);
  } else {
    const bool front = specpoly::dot(geometric_normal(t), from - x) > 0;
    const double ratio = front ? 1 / t.eta : t.eta;  // index in / index out
    const double s2 = ratio * ratio * (1 - c * c);
    if (s2 > 1) return false;
    *out = d * ratio + n * (ratio * c - std::sqrt(1 - s2));
  }
  // The side conditions the solver's validation applies: R stays, T crosses the plane.
  const Vec g = geometric_normal(t);
  const double s_from = specpoly::dot(g, from - x), s_to = specpoly::dot(g, *out);
  return letter == 'R' ? s_from * s_to > 0 : s_from * s_to < 0;
}

// Ray x + s d against t (s > 1e-9): the barycentrics of the hit.
bool intersect(const ConeTriangle& t, const Vec& x, const Vec& d, double* u, double* w) {
  const Vec e1 = t.p[1] - t.p[0], e2 = t.p[2] - t.p[0];
  const Vec p = specpoly::cross(d, e2);
  const double det = specpoly::dot(e1, p);
  if (std::abs(det) < 1e-14) return false;
  const Vec s = x - t.p[0];
  *u = specpoly::dot(s, p) / det;
  const Vec qv = specpoly::cross(s, e1);
  *w = specpoly::dot(d, qv) / det;
  const double dist = specpoly::dot(e2, qv) / det;
  return *u >= 0 && *w >= 0 && *u + *w <= 1 && dist > 1e-9;
}

struct Planted {
  Tuple ids;
  Vec a, b;
};

// Paths a -> x1 (on a random triangle of sets[0]) -> x2 (wherever the ray hits sets[1]) -> b.
std::vector<Planted> plant(std::mt19937& rng,
                           const std::vector<const std::vector<ConeTriangle>*>& sets,
                           const std::string& letters, const Vec& a_lo, const Vec& a_hi,
                           int count) {
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<Planted> out;
  for (int attempt = 0; attempt < 200 * count && static_cast<int>(out.size()) < count; ++attempt) {
    Planted p;
    p.a = {a_lo.x + (a_hi.x - a_lo.x) * unit(rng), a_lo.y + (a_hi.y - a_lo.y) * unit(rng),
           a_lo.z + (a_hi.z - a_lo.z) * unit(rng)};
    const ConeTriangle* t = &(*sets[0])[rng() % sets[0]->size()];
    double u = unit(rng), w = unit(rng);
    if (u + w > 1) u = 1 - u, w = 1 - w;
    Vec from = p.a, x = interpolate(t->p, u, w), dir;
    bool ok = true;
    for (size_t i = 0; ok && i < letters.size(); ++i) {
      if (!scatter(letters[i], *t, from, x, u, w, &dir)) ok = false;
      p.ids.push_back(t->id);
      if (!ok || i + 1 == letters.size()) break;
      const ConeTriangle* next = nullptr;
      for (const ConeTriangle& c : *sets[i + 1]) {
        double hu, hw;
        if (c.id != t->id && intersect(c, x, dir, &hu, &hw)) next = &c, u = hu, w = hw;
      }
      if (!next) ok = false;
      if (ok) from = x, t = next, x = interpolate(t->p, u, w);
    }
    if (!ok) continue;
    p.b = x + dir * (0.3 + 1.5 * unit(rng));
    out.push_back(p);
  }
  return out;
}

Vec random_in(std::mt19937& rng, const Vec& lo, const Vec& hi) {
  std::uniform_real_distribution<double> unit(0, 1);
  return {lo.x + (hi.x - lo.x) * unit(rng), lo.y + (hi.y - lo.y) * unit(rng),
          lo.z + (hi.z - lo.z) * unit(rng)};
}

struct Scenario {
  std::string name, letters;
  std::vector<std::vector<ConeTriangle>> sets;  // one per letter
  Vec a_lo, a_hi, b_lo, b_hi;                   // boxes of the random end points
  int pairs;                                    // brute force: random end points, and as many
                                                // planted ones (0: planted paths only)
  int plants = 200;
  specpoly::render::ConeTreeOptions options = {};
  int budget = 64;  // refinement tests per tuple of triangles
};

struct Tally {
  long long all = 0, truths = 0, visited = 0;
  double ratio() const { return double(visited) / double(all); }
};

// Brute force over every tuple for the end points of s.pairs random and s.pairs planted paths,
// and the planted paths' own tuples.
Tally check(const Scenario& s, std::mt19937& rng) {
  const int k = static_cast<int>(s.letters.size());
  std::vector<ConeTree> trees;
  std::vector<const std::vector<ConeTriangle>*> sets;
  for (int i = 0; i < k; ++i) trees.emplace_back(s.sets[i], s.options);
  std::vector<const ConeTree*> tree_ptrs;
  for (int i = 0; i < k; ++i) {
    tree_ptrs.push_back(&trees[i]);
    sets.push_back(&s.sets[i]);
  }
  const std::vector<Planted> planted = plant(rng, sets, s.letters, s.a_lo, s.a_hi, s.plants);
  Tally tally;
  for (int pair = 0; pair < 2 * s.pairs; ++pair) {
    Vec a = random_in(rng, s.a_lo, s.a_hi), b = random_in(rng, s.b_lo, s.b_hi);
    if (pair % 2 && !planted.empty()) {
      a = planted[pair % planted.size()].a;
      b = planted[pair % planted.size()].b;
    }
    const std::set<Tuple> truth =
        brute_force(sets, s.letters, a, b, &tally.all, s.options.min_segment);
    TraversalStats stats;
    const std::set<Tuple> seen = traversed(tree_ptrs, s.letters, a, b, &stats, s.budget);
    EXPECT_EQ(static_cast<long long>(seen.size()), stats.tuples_tested);
    for (const Tuple& t : truth) {
      EXPECT_TRUE(seen.count(t)) << s.name << ": tuple with a path culled, first id " << t[0];
    }
    tally.truths += static_cast<long long>(truth.size());
    tally.visited += static_cast<long long>(seen.size());
  }
  int planted_seen = 0;
  for (const Planted& p : planted) {
    const std::set<Tuple> seen = traversed(tree_ptrs, s.letters, p.a, p.b, nullptr, s.budget);
    planted_seen += static_cast<int>(seen.count(p.ids));
    EXPECT_TRUE(seen.count(p.ids)) << s.name << ": planted path culled, first id " << p.ids[0];
  }
  if (s.pairs > 0) {
    std::printf(
        "[cone_tree] %-20s tuples %7lld, with paths %4lld, visited %6lld (%.3f of all); "
        "planted paths kept %d/%zu\n",
        s.name.c_str(), tally.all, tally.truths, tally.visited, tally.ratio(), planted_seen,
        planted.size());
    EXPECT_GT(tally.truths, 0) << s.name << ": no tuple with a path, the scenario tests nothing";
  } else {
    std::printf("[cone_tree] %-20s planted paths kept %d/%zu\n", s.name.c_str(), planted_seen,
                planted.size());
  }
  EXPECT_GE(2 * planted.size(), static_cast<size_t>(s.plants)) << s.name;
  return tally;
}

TEST(ConeTree, SingleVertexIsConservative) {
  std::mt19937 rng(11);
  // Water: a wavy sheet, light above; R to points above, T to points below (and back).
  const auto water = heightfield(5, -1, 2, 0, 0.12, true, 1.33, 0);
  const Vec above_lo{-1.5, 0.5, -1.5}, above_hi{1.5, 2, 1.5};
  const Vec below_lo{-1.5, -1.5, -1.5}, below_hi{1.5, -0.3, 1.5};
  EXPECT_LT(
      check({"R water", "R", {water}, above_lo, above_hi, above_lo, above_hi, 20}, rng).ratio(),
      0.2);
  EXPECT_LT(
      check({"T water", "T", {water}, above_lo, above_hi, below_lo, below_hi, 20}, rng).ratio(),
      0.2);
  check({"T water from below", "T", {water}, below_lo, below_hi, above_lo, above_hi, 20}, rng);
  // Random triangles with perturbed normals, random end points.
  const auto mirrors = random_triangles(rng, 50, 1.0, 0);
  const auto glass = random_triangles(rng, 50, 1.5, 0);
  const Vec lo{-2, -2, -2}, hi{2, 2, 2};
  check({"R random", "R", {mirrors}, lo, hi, lo, hi, 30}, rng);
  check({"T random", "T", {glass}, lo, hi, lo, hi, 30}, rng);
}

TEST(ConeTree, TwoVerticesAreConservative) {
  std::mt19937 rng(23);
  // RR: a wavy floor and a wavy ceiling, end points between them.
  const auto floor = heightfield(3, -1, 2, 0, 0.1, true, 1, 0);
  const auto ceiling = heightfield(3, -1, 2, 1.2, 0.1, false, 1, 100);
  std::vector<ConeTriangle> both = floor;
  both.insert(both.end(), ceiling.begin(), ceiling.end());
  const Vec between_lo{-1, 0.3, -1}, between_hi{1, 0.9, 1};
  check({"RR floor/ceiling", "RR", {both, both}, between_lo, between_hi, between_lo, between_hi, 3},
        rng);
  // TT: a glass slab with wavy faces (normals outwards), light above, end below.
  const auto top = heightfield(2, -1, 2, 0.3, 0.08, true, 1.5, 0);
  const auto bottom = heightfield(2, -1, 2, -0.3, 0.08, false, 1.5, 100);
  check({"TT slab", "TT", {top, bottom}, {-1, 1, -1}, {1, 2, 1}, {-1, -2, -1}, {1, -1, 1}, 2}, rng);
  // RT: a wavy mirror ceiling above water; light between them, end under the water.
  const auto water = heightfield(3, -1, 2, 0, 0.1, true, 1.33, 100);
  const auto mirror = heightfield(3, -1, 2, 1.2, 0.1, false, 1, 0);
  const Tally rt = check({"RT mirror/water",
                          "RT",
                          {mirror, water},
                          between_lo,
                          between_hi,
                          {-1, -1.5, -1},
                          {1, -0.3, 1},
                          3},
                         rng);
  EXPECT_LT(rt.ratio(), 0.25);
  // RR on random triangles, one tree for both vertices.
  const auto mirrors = random_triangles(rng, 24, 1.0, 0);
  check(
      {"RR random", "RR", {mirrors, mirrors}, {-2, -2, -2}, {2, 2, 2}, {-2, -2, -2}, {2, 2, 2}, 3},
      rng);
}

// Both faces of a slab in one tree, as the renderer builds it: pairs of touching triangles on
// one face have whole spheres of directions between them, and only the shortest segment kept
// (min_segment) separates them. Culling must stay conservative against brute force with the
// same rule, and keep far fewer tuples than without it. It separates segments once min_segment
// is several times the triangles' dilation (3e-6 of their size by default): the renderer's ray
// epsilon, 1e-6 of the scene, is that for triangles a tenth of the scene; these are a third.
TEST(ConeTree, TouchingTrianglesAreSeparatedByTheShortestSegment) {
  std::mt19937 rng(41);
  const auto top = heightfield(3, -1, 2, 0.3, 0.08, true, 1.5, 0);
  const auto bottom = heightfield(3, -1, 2, -0.3, 0.08, false, 1.5, 100);
  std::vector<ConeTriangle> glass = top;
  glass.insert(glass.end(), bottom.begin(), bottom.end());
  Scenario tt{"TT slab, one tree", "TT",         {glass, glass}, {-1, 1, -1},
              {1, 2, 1},           {-1, -2, -1}, {1, -1, 1},     1};
  tt.budget = 4096;
  const Tally plain = check(tt, rng);
  tt.name = "TT slab, min segment";
  tt.options.min_segment = 1e-5;
  const Tally separated = check(tt, rng);
  EXPECT_LT(separated.ratio(), 0.5 * plain.ratio());
  // Mirrors: a wavy floor and ceiling in one tree, and a glint-like query (both ends above).
  const auto floor = heightfield(3, -1, 2, 0, 0.1, true, 1, 0);
  const auto ceiling = heightfield(3, -1, 2, 1.2, 0.1, false, 1, 100);
  std::vector<ConeTriangle> both = floor;
  both.insert(both.end(), ceiling.begin(), ceiling.end());
  Scenario rr{"RR floor/ceiling, min segment",
              "RR",
              {both, both},
              {-1, 0.3, -1},
              {1, 0.9, 1},
              {-1, 0.3, -1},
              {1, 0.9, 1},
              3};
  rr.options.min_segment = 1e-5;
  check(rr, rng);
  // Glint-like queries through the slab, both ends above it: brute force finds (next to) no
  // path, and most touching pairs on the bottom face, reached from inside, go too.
  specpoly::render::ConeTreeOptions options;
  options.min_segment = 1e-5;
  const ConeTree tree(glass, options);
  const std::vector<const std::vector<ConeTriangle>*> sets = {&glass, &glass};
  const ConeTree unseparated(glass);
  long long all = 0, seen_count = 0, unseparated_count = 0;
  for (int pair = 0; pair < 2; ++pair) {
    const Vec a = random_in(rng, {-1, 1, -1}, {1, 2, 1}),
              b = random_in(rng, {-1, 1, -1}, {1, 2, 1});
    const std::set<Tuple> truth = brute_force(sets, "TT", a, b, &all, options.min_segment);
    const std::set<Tuple> seen = traversed({&tree, &tree}, "TT", a, b, nullptr, 4096);
    for (const Tuple& t : truth) EXPECT_TRUE(seen.count(t)) << "glint tuple culled " << t[0];
    seen_count += static_cast<long long>(seen.size());
    unseparated_count += static_cast<long long>(
        traversed({&unseparated, &unseparated}, "TT", a, b, nullptr, 4096).size());
  }
  std::printf("[cone_tree] TT slab glints        tuples %7lld, visited %lld (without: %lld)\n", all,
              seen_count, unseparated_count);
  EXPECT_LT(seen_count, unseparated_count / 2);
}

TEST(ConeTree, LongerChainsKeepPlantedPaths) {
  std::mt19937 rng(31);
  const auto floor = heightfield(2, -1, 2, 0, 0.1, true, 1.5, 0);
  const auto ceiling = heightfield(2, -1, 2, 1.2, 0.1, false, 1.5, 100);
  std::vector<ConeTriangle> both = floor;
  both.insert(both.end(), ceiling.begin(), ceiling.end());
  const Vec lo{-1, 0.3, -1}, hi{1, 0.9, 1};
  check({"RRR floor/ceiling", "RRR", {both, both, both}, lo, hi, lo, hi, 0, 40}, rng);
  // Into a slab, reflected off its bottom face from inside, out through the top.
  const auto top = heightfield(2, -1, 2, 0.3, 0.08, true, 1.5, 0);
  const auto bottom = heightfield(2, -1, 2, -0.3, 0.08, false, 1.5, 100);
  check({"TRT slab", "TRT", {top, bottom, top}, {-1, 1, -1}, {1, 2, 1}, lo, hi, 0, 40}, rng);
}

TEST(ConeTree, FlatMirrorFarFromTheReflectionPointIsCulled) {
  // 20 000 flat triangles in y = 0; the mirror point of a -> b is near x = -8.
  const auto flat = heightfield(100, -10, 20, 0, 0, true, 1, 0);
  const ConeTree tree(flat);
  ASSERT_EQ(tree.size(), 20000u);
  const Vec a{-8.3, 1, -0.1}, b{-7.6, 0.5, 0.4};
  // The mirror image of a is (-8.3, -1, -0.1); the line to b meets y = 0 at t = 2/3.
  const Vec x = Vec{-8.3, -1, -0.1} + (b - Vec{-8.3, -1, -0.1}) * (2.0 / 3);
  TraversalStats stats;
  std::vector<int> ids;
  tree.single(
      a, b, 'R', [&](int id) { ids.push_back(id); }, &stats);
  bool holds = false;
  for (int id : ids) {
    double u, w;
    holds |= intersect(flat[id], x + Vec{0, 1, 0}, Vec{0, -1, 0}, &u, &w);
  }
  EXPECT_TRUE(holds);
  const double ratio = double(ids.size()) / double(tree.size());
  std::printf("[cone_tree] flat mirror R: %zu of %zu triangles visited (%.5f), %lld nodes\n",
              ids.size(), tree.size(), ratio, stats.nodes_visited);
  EXPECT_LT(ratio, 0.001);
  EXPECT_LT(stats.nodes_visited, 200);
  // Refraction needs the end points on opposite sides.
  ids.clear();
  tree.single(
      a, b, 'T', [&](int id) { ids.push_back(id); }, nullptr);
  EXPECT_TRUE(ids.empty());
}

TEST(ConeTree, WavyWaterMicroBenchmark) {
  // 20 000 triangles of wavy water over 10 x 10, light above, shading points above (R) or on a
  // pool floor below (T).
  const auto water = heightfield(100, -5, 10, 0, 0.08, true, 1.33, 0);
  const ConeTree tree(water);
  std::mt19937 rng(5);
  for (char letter : {'R', 'T'}) {
    const int queries = 2000;
    std::vector<std::pair<Vec, Vec>> ends;
    for (int i = 0; i < queries; ++i) {
      const Vec light = random_in(rng, {-2, 4, -2}, {2, 5, 2});
      const Vec end = letter == 'R' ? random_in(rng, {-5, 0.3, -5}, {5, 2, 5})
                                    : random_in(rng, {-5, -2, -5}, {5, -1, 5});
      ends.push_back({light, end});
    }
    TraversalStats stats;
    long long found = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (const auto& [light, end] : ends)
      tree.single(
          light, end, letter, [&](int) { ++found; }, &stats);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf(
        "[cone_tree] 20k wavy water %c: %.2f us per query; per query %.1f nodes, %.1f "
        "leaves culled, %.2f of %zu triangles visited\n",
        letter, 1e6 * seconds / queries, double(stats.nodes_visited) / queries,
        double(stats.tuples_culled_leaf) / queries, double(found) / queries, tree.size());
  }
}

TEST(ConeTree, EmptyAndDegenerateInputs) {
  const ConeTree empty(std::vector<ConeTriangle>{});
  EXPECT_EQ(empty.size(), 0u);
  int calls = 0;
  empty.single(
      {0, 1, 0}, {1, 1, 0}, 'R', [&](int) { ++calls; }, nullptr);
  specpoly::render::tuples(
      {&empty, &empty}, "RR", {0, 1, 0}, {1, 1, 0}, [&](const int*) { ++calls; }, nullptr);
  EXPECT_EQ(calls, 0);
  // Two triangles: RR never goes through the same one twice.
  const ConeTree two(heightfield(1, -1, 2, 0, 0, true, 1, 7));
  specpoly::render::tuples(
      {&two, &two}, "RR", {0, 1, 0}, {0.1, 1, 0},
      [&](const int* ids) { calls += ids[0] == ids[1]; }, nullptr);
  EXPECT_EQ(calls, 0);
  // Degenerate queries: coincident end points, end points in the plane, a zero vertex normal.
  std::vector<ConeTriangle> odd = heightfield(2, -1, 2, 0, 0, true, 1.5, 0);
  odd[0].n[1] = Vec{0, 0, 0};
  const ConeTree tree(odd);
  for (char letter : {'R', 'T'}) {
    tree.single(
        {0.1, 1, 0.2}, {0.1, 1, 0.2}, letter, [](int) {}, nullptr);
    tree.single(
        {0.1, 0, 0.2}, {0.3, 1, 0.2}, letter, [](int) {}, nullptr);
    tree.single(
        {-0.5, 0, -0.5}, {0.5, 0, 0.5}, letter, [](int) {}, nullptr);
  }
  EXPECT_THROW(tree.single(
                   {0, 1, 0}, {0, 1, 0}, 'X', [](int) {}, nullptr),
               std::invalid_argument);
  EXPECT_THROW(specpoly::render::tuples(
                   {&two}, "RR", {0, 1, 0}, {0, 1, 0}, [](const int*) {}, nullptr),
               std::invalid_argument);
}

}  // namespace
