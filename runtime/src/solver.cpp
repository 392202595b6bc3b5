#include "specpoly/solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "specpoly/bisection.hpp"
#include "specpoly/bivariate.hpp"
#include "specpoly/pack_geometry.hpp"
#include "specpoly/phases.hpp"
#include "specpoly/polish_rules.hpp"
#include "specpoly/query_check.hpp"
#include "specpoly/reduced_resultant.hpp"
#include "specpoly/root_rules.hpp"
#include "specpoly/roots.hpp"
#include "specpoly/simd/lanes.hpp"
#include "specpoly/validate.hpp"

namespace specpoly {
namespace {

template <typename Scalar>
constexpr double default_inside_tolerance() {
  return sizeof(Scalar) == sizeof(float) ? 1e-4 : 1e-7;
}
template <typename Scalar>
constexpr double default_law_tolerance() {
  return sizeof(Scalar) == sizeof(float) ? 2e-3 : 1e-6;
}

template <typename Scalar>
Scalar max_abs(const Scalar* c, int n) {
  using std::abs;
  Scalar m = Scalar(0);
  for (int i = 0; i < n; ++i) m = std::max(m, Scalar(abs(c[i])));
  return m;
}

}  // namespace

template <typename Scalar>
Phases<Scalar>::Phases(const Query& query, const Options& options)
    : Phases(query, options, find_chain<Scalar>(query.chain)) {}

template <typename Scalar>
Phases<Scalar>::Phases(const Query& query, const Options& options,
                       const ChainKernels<Scalar>* kernels)
    : query_(query),
      kernels_(kernels),
      newton_steps_(options.newton_steps >= 0 ? options.newton_steps
                                              : (sizeof(Scalar) == sizeof(float) ? 4 : 2)),
      inside_tolerance_(options.inside_tolerance >= 0 ? options.inside_tolerance
                                                      : default_inside_tolerance<Scalar>()),
      law_tolerance_(options.law_tolerance >= 0 ? options.law_tolerance
                                                : default_law_tolerance<Scalar>()) {
  if (!kernels_) {
    throw QueryError("chain: '" + query.chain +
                     "' has no generated kernel; generate it with: specpoly generate --chains " +
                     query.chain);
  }
  if (static_cast<int>(query.triangles.size()) != kernels_->length) {
    throw QueryError("triangles: chain " + query.chain + " needs " +
                     std::to_string(kernels_->length) + " triangle(s), got " +
                     std::to_string(query.triangles.size()));
  }
  if (static_cast<int>(query.eta.size()) != kernels_->length) {
    throw QueryError("eta: chain " + query.chain + " needs " + std::to_string(kernels_->length) +
                     " value(s), got " + std::to_string(query.eta.size()));
  }
  if (options.solver == Solver::kExpand && !kernels_->determinant) {
    throw QueryError("solver: expand needs an unrolled determinant, and chain " + query.chain +
                     " has a " + std::to_string(kernels_->size) + "x" +
                     std::to_string(kernels_->size) + " Bezout matrix; use bisection");
  }
}

template <typename Scalar>
void Phases<Scalar>::reset(TupleState<Scalar>& s) const {
  s.kernels = kernels_;
  if (s.scratch.size() < size_t(kernels_->scratch) + 1) s.scratch.resize(kernels_->scratch + 1);
  s.result.paths.clear();
  s.found.clear();
  s.result.stats = SolveStats{};
}

template <typename Scalar>
void Phases<Scalar>::pack(TupleState<Scalar>& s) const {
  reset(s);
  constexpr int kMax = sizeof(s.eta) / sizeof(s.eta[0]);
  const int length = kernels_->length;
  if (length > kMax) throw std::logic_error("chain longer than the tuple state holds");
  // One triangle's corners and normals are contiguous already; longer chains are gathered.
  Vec3<double> p[3 * kMax], n[3 * kMax];
  const Vec3<double>* corners = query_.triangles[0].p.data();
  const Vec3<double>* normals = query_.triangles[0].n.data();
  if (length > 1) {
    for (int i = 0; i < length; ++i)
      for (int c = 0; c < 3; ++c) {
        p[3 * i + c] = query_.triangles[size_t(i)].p[size_t(c)];
        n[3 * i + c] = query_.triangles[size_t(i)].n[size_t(c)];
      }
    corners = p;
    normals = n;
  }
  double in[Capacity::kInputs];
  pack_geometry(
      PackInput<double>{query_.start, query_.end, corners, normals, query_.eta.data(), length}, in,
      s.eta);
  for (int k = 0; k < kernels_->input_count; ++k) s.in[k] = Scalar(in[k]);
}

template <typename Scalar>
void Phases<Scalar>::coefficients(TupleState<Scalar>& s) const {
  kernels_->coefficients(s.in, s.a, s.b, s.scratch.data());
  normalise(s);
}

template <typename Scalar>
void Phases<Scalar>::normalise(TupleState<Scalar>& s) const {
  // Each polynomial may be scaled freely; unit size keeps float away from overflow. The scale
  // is the batched stages' (simd::UnitScale), so both give the same bits.
  const Scalar ma = max_abs(s.a, kernels_->terms_a), mb = max_abs(s.b, kernels_->terms_b);
  if (ma > Scalar(0)) {
    const simd::UnitScale<Scalar> scale(ma);
    for (int k = 0; k < kernels_->terms_a; ++k) s.a[k] = scale(s.a[k]);
  }
  if (mb > Scalar(0)) {
    const simd::UnitScale<Scalar> scale(mb);
    for (int k = 0; k < kernels_->terms_b; ++k) s.b[k] = scale(s.b[k]);
  }
  s.result.stats.degenerate = !(ma > Scalar(0)) || !(mb > Scalar(0));
}

template <typename Scalar>
void Phases<Scalar>::bezout(TupleState<Scalar>& s) const {
  using std::abs;
  const ChainKernels<Scalar>& k = *kernels_;
  SolveStats& stats = s.result.stats;
  s.det_degree = -1;
  if (stats.degenerate) return;
  // The numerical u-degree: rows whose coefficients are all rounding noise do not count.
  const Scalar noise = Scalar(64) * std::numeric_limits<Scalar>::epsilon();
  int du = 0;
  for (int t = 0; t < k.terms_a; ++t)
    if (abs(s.a[t]) > noise) du = std::max(du, k.exp_a[t][0]);
  for (int t = 0; t < k.terms_b; ++t)
    if (abs(s.b[t]) > noise) du = std::max(du, k.exp_b[t][0]);
  stats.bezout_size = du;
  s.full_degree = du == k.size;
  if (s.full_degree) {
    k.bezout(s.a, s.b, s.r, s.scratch.data());
  } else {
    stats.reduced_degree = true;
    if (du == 0) {
      stats.degenerate = true;
      return;
    }
    std::vector<std::vector<Scalar>> ra(du + 1), rb(du + 1);
    auto rows = [&](const Scalar* c, const int(*e)[2], int terms,
                    std::vector<std::vector<Scalar>>& out) {
      for (int t = 0; t < terms; ++t) {
        if (e[t][0] > du || abs(c[t]) <= noise) continue;
        auto& row = out[e[t][0]];
        if (static_cast<int>(row.size()) <= e[t][1]) row.resize(e[t][1] + 1, Scalar(0));
        row[e[t][1]] = c[t];
      }
    };
    rows(s.a, k.exp_a, k.terms_a, ra);
    rows(s.b, k.exp_b, k.terms_b, rb);
    std::vector<Scalar> det;
    reduced_determinant(ra, rb, du, det);
    s.det_degree = static_cast<int>(det.size()) - 1;
    if (s.det_degree > Capacity::kReducedDetDegree) {
      throw std::logic_error("reduced determinant degree exceeds its bound");
    }
    for (int i = 0; i <= s.det_degree; ++i) s.det[i] = det[i];
  }
}

template <typename Scalar>
void Phases<Scalar>::determinant(TupleState<Scalar>& s) const {
  SolveStats& stats = s.result.stats;
  if (stats.degenerate) return;
  if (s.full_degree) {
    kernels_->determinant(s.r, s.det, s.scratch.data());
    s.det_degree = kernels_->det_degree;
  }
  const Scalar m = max_abs(s.det, s.det_degree + 1);
  if (m > Scalar(0)) {
    const simd::UnitScale<Scalar> scale(m);
    for (int i = 0; i <= s.det_degree; ++i) s.det[i] = scale(s.det[i]);
  } else
    stats.degenerate = true;  // det R(v) vanishes for every v: a and b share a curve
}

template <typename Scalar>
void Phases<Scalar>::roots(TupleState<Scalar>& s) const {
  s.v_count = 0;
  if (s.det_degree < 1) return;
  // Isolated in double, with this precision's tangency band (root_rules.hpp).
  const double slack = double(Scalar(inside_tolerance_));
  const double touch = det_touch_tolerance<Scalar>();
  double det[Capacity::kReducedDetDegree + 1], v_roots[Capacity::kReducedDetDegree];
  for (int k = 0; k <= s.det_degree; ++k) det[k] = double(s.det[k]);
  // The generated degree gets its own, smaller instantiation: scratch sized to the degree.
  s.v_count = s.det_degree <= Capacity::kDetDegree
                  ? find_roots<Capacity::kDetDegree>(det, s.det_degree, -slack, 1 + slack, v_roots,
                                                     0.0, touch)
                  : find_roots<Capacity::kReducedDetDegree>(det, s.det_degree, -slack, 1 + slack,
                                                            v_roots, 0.0, touch);
  for (int r = 0; r < s.v_count; ++r) s.v_roots[r] = Scalar(v_roots[r]);
  s.result.stats.v_roots = s.v_count;
  int degree = s.det_degree;
  while (degree > 0 && s.det[degree] == Scalar(0)) --degree;
  s.result.stats.det_degree = degree;
}

template <typename Scalar>
void Phases<Scalar>::add_candidate(TupleState<Scalar>& s, const ExpandBivariate<Scalar>& fa,
                                   const ExpandBivariate<Scalar>& fb, Scalar u, Scalar v,
                                   std::vector<std::pair<Scalar, Scalar>>* siblings) const {
  using std::abs;
  Scalar f[2], size[2], g[4];
  newton_polish(fa, fb, siblings ? newton_steps_ : std::max(newton_steps_, 8), u, v, f, size, g);
  // Both constraints must (nearly) vanish; validation then judges the physics.
  const Scalar tolerance = Scalar(candidate_tolerance<Scalar>());
  const Scalar noise = Scalar(64) * std::numeric_limits<Scalar>::epsilon();
  auto converged = [&] {
    return abs(f[0]) <= tolerance * (size[0] + noise) && abs(f[1]) <= tolerance * (size[1] + noise);
  };
  // newton_polish stops a seed that stops converging; see kNearRoot.
  const Scalar near_root = Scalar(kNearRoot);
  const bool near = abs(f[0]) <= near_root * size[0] && abs(f[1]) <= near_root * size[1];
  if (!converged() && near) newton_polish(fa, fb, kMorePolishSteps, u, v, f, size, g);
  if (!converged()) return;
  accept_candidate(s, u, v, g, siblings);
}

template <typename Scalar>
void Phases<Scalar>::accept_candidate(TupleState<Scalar>& s, Scalar u, Scalar v, const Scalar g[4],
                                      std::vector<std::pair<Scalar, Scalar>>* siblings) const {
  ++s.result.stats.candidates;
  const double ud = double(u), vd = double(v);
  if (!std::isfinite(ud) || !std::isfinite(vd) || !inside_triangle(ud, vd, inside_tolerance_)) {
    ++s.result.stats.rejected;
    return;
  }
  const Triangle& t = query_.triangles[0];
  const Vec3<double> x = surface_point(t, ud, vd);
  const Verdict verdict = check_vertex(query_.chain[0], query_.start, x, query_.end, t, ud, vd,
                                       query_.eta[0], law_tolerance_);
  if (!verdict.valid) {
    ++s.result.stats.rejected;
    return;
  }
  record_path(s, u, v, x, verdict.residual, g, siblings);
}

template <typename Scalar>
void Phases<Scalar>::record_path(TupleState<Scalar>& s, Scalar u, Scalar v, const Vec3<double>& x,
                                 double residual, const Scalar g[4],
                                 std::vector<std::pair<Scalar, Scalar>>* siblings) const {
  add_path(s.found, FoundVertex{{x, double(u), double(v)}, residual}, same_path_distance<Scalar>());
  // Two paths about to merge (near a caustic) give det R(v) a close pair of roots that rounding
  // can take off the real axis, one or both: the neighbour is sought along the tangent of a = 0.
  Scalar tu, tv;
  if (siblings && grazing_tangent(g, Scalar(0.01), tu, tv))
    for (const double t : {-0.01, -0.001, 0.001, 0.01})
      siblings->emplace_back(u + Scalar(t) * tu, v + Scalar(t) * tv);
}

template <typename Scalar>
void Phases<Scalar>::validate(TupleState<Scalar>& s) const {
  using std::abs;
  const ChainKernels<Scalar>& k = *kernels_;
  const ExpandBivariate<Scalar> fa{s.a, k.exp_a, k.terms_a}, fb{s.b, k.exp_b, k.terms_b};
  const int da = fa.degree_u(), db = fb.degree_u();
  const Scalar window = Scalar(seed_window());
  const Scalar noise = Scalar(64) * std::numeric_limits<Scalar>::epsilon();
  thread_local std::vector<std::pair<Scalar, Scalar>> siblings;
  siblings.clear();
  s.found.clear();
  for (int r = 0; r < s.v_count; ++r) {
    const Scalar v = s.v_roots[r];
    // u comes from the polynomial of lower u-degree; the other one must (nearly) vanish there.
    // When the preferred one vanishes identically at this v, the other one supplies u.
    Scalar ca[Capacity::kSize + 1], cb[Capacity::kSize + 1], us[Capacity::kSize];
    const bool a_first = da <= db;
    const ExpandBivariate<Scalar>& preferred = a_first ? fa : fb;
    const ExpandBivariate<Scalar>& fallback = a_first ? fb : fa;
    Scalar* first = a_first ? ca : cb;
    int d_first = preferred.degree_u();
    preferred.in_u(v, first);
    if (!(max_abs(first, d_first + 1) > noise)) {
      first = a_first ? cb : ca;
      d_first = fallback.degree_u();
      fallback.in_u(v, first);
    }
    // Inside the triangle u <= 1 - v; the window's margin lets edge paths through
    // (kSeedWindowMargin). Unrolled chains have u-degrees within kExpandSize, and the root
    // finder's scratch is sized by its bound.
    const int n =
        find_roots<Capacity::kExpandSize>(first, d_first, -window, Scalar(1) - v + window, us);
    for (int i = 0; i < n; ++i) add_candidate(s, fa, fb, us[i], v, &siblings);
  }
  for (const auto& [u, v] : siblings) add_candidate(s, fa, fb, u, v, nullptr);
  s.result.paths.clear();
  for (const FoundVertex& p : s.found) s.result.paths.push_back(Path{{p.vertex}, p.residual});
}

namespace {

template <typename Scalar>
Result solve_phases(const Query& query, const Options& options, bool check_geometry) {
  Phases<Scalar> phases(query, options);  // the chain's errors come first
  if (check_geometry) check_query_geometry(query);
  TupleState<Scalar> state;
  phases.pack(state);
  const bool expand = options.solver == Solver::kExpand ||
                      (options.solver == Solver::kAuto && state.kernels->determinant);
  if (!expand) {
    solve_by_bisection(query, options, phases, state);
    return state.result;
  }
  phases.coefficients(state);
  phases.bezout(state);
  phases.determinant(state);
  phases.roots(state);
  phases.validate(state);
  return state.result;
}

}  // namespace

template <typename Scalar>
Result solve(const Query& query, const Options& options) {
  return solve_phases<Scalar>(query, options, true);
}

template <typename Scalar>
Result solve_checked(const Query& query, const Options& options) {
  return solve_phases<Scalar>(query, options, false);
}

Result solve(const Query& query, Precision precision, const Options& options) {
  return precision == Precision::kFloat ? solve<float>(query, options)
                                        : solve<double>(query, options);
}

template class Phases<float>;
template class Phases<double>;
template Result solve<float>(const Query&, const Options&);
template Result solve<double>(const Query&, const Options&);
template Result solve_checked<float>(const Query&, const Options&);
template Result solve_checked<double>(const Query&, const Options&);

}  // namespace specpoly
