#include "specpoly/bisection.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <utility>
#include <vector>

#include "batch/lane_stages.hpp"
#include "specpoly/bivariate.hpp"
#include "specpoly/coefficient_rows.hpp"
#include "specpoly/det_scan.hpp"
#include "specpoly/forward_trace.hpp"
#include "specpoly/reduced_resultant.hpp"
#include "specpoly/seed_lanes.hpp"
#include "specpoly/seed_roots.hpp"

namespace specpoly {
namespace {

// Real eigenvalues in [lo, hi] of the matrix polynomial R(v) = sum_k R_k v^k, from a block
// companion matrix after a Moebius change of variable (below). The coefficient matrices come
// from the same Chionh-Zhang-Goldman recurrence, on polynomial entries.
template <typename Scalar>
void qz_roots(const Rows<Scalar>& a, const Rows<Scalar>& b, int n, Scalar lo, Scalar hi,
              std::vector<Scalar>& roots) {
  using Poly = std::vector<double>;
  auto rows = [n](const Rows<Scalar>& r) {
    std::vector<Poly> out(size_t(n) + 1);
    for (int i = 0; i <= std::min(n, r.du); ++i)
      for (int j = 0; j <= r.dv; ++j)
        out[size_t(i)].push_back(double(r.c[size_t(i) * (r.dv + 1) + j]));
    return out;
  };
  const auto r = bezout_polynomials(rows(a), rows(b), n);
  int d = 0;
  double scale = 0;
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j)
      for (size_t k = 0; k < r[i][j].size(); ++k) scale = std::max(scale, std::abs(r[i][j][k]));
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j)
      for (size_t k = 0; k < r[i][j].size(); ++k)
        if (std::abs(r[i][j][k]) > 1e-14 * scale) d = std::max(d, int(k));
  if (d < 1) return;
  auto coefficient = [&](int i, int j, int k) {
    const Poly& p = r[i][j];
    return size_t(k) < p.size() ? p[size_t(k)] : 0.0;
  };
  // R_k, symmetric (the Bezout matrix is).
  std::vector<Eigen::MatrixXd> rk(size_t(d) + 1, Eigen::MatrixXd::Zero(n, n));
  for (int k = 0; k <= d; ++k)
    for (int i = 0; i < n; ++i)
      for (int j = i; j < n; ++j) rk[size_t(k)](i, j) = rk[size_t(k)](j, i) = coefficient(i, j, k);
  // v = s + 1 / w: w^d R(s + 1 / w) = sum_k R_k (s w + 1)^k w^(d - k) has the leading matrix
  // R(s), invertible for a shift s off the roots, and its trailing one R_d may be singular (the
  // infinite eigenvalues become w = 0). So the eigenvalues are those of one monic block
  // companion matrix, by Eigen's real Schur form, which (unlike its QZ, whose exceptional shifts
  // draw from std::rand) gives the same answer whatever ran before.
  for (const double shift : {-0.61803398875, -1.41421356237, 2.23606797750}) {
    const double s = double(lo) + (shift < 0 ? shift : double(hi - lo) + shift - 1);
    std::vector<Eigen::MatrixXd> q(size_t(d) + 1, Eigen::MatrixXd::Zero(n, n));
    for (int k = 0; k <= d; ++k) {
      // (s w + 1)^k = sum_m C(k, m) s^m w^m, times w^(d - k): the power of w is m + d - k.
      double binomial = 1, power = 1;
      for (int m = 0; m <= k; ++m) {
        q[size_t(m + d - k)] += rk[size_t(k)] * (binomial * power);
        binomial = binomial * double(k - m) / double(m + 1);
        power *= s;
      }
    }
    const Eigen::PartialPivLU<Eigen::MatrixXd> lead(q[size_t(d)]);
    const double size = q[size_t(d)].cwiseAbs().maxCoeff();
    const double pivot = lead.matrixLU().diagonal().cwiseAbs().minCoeff();
    if (!(size > 0) || !(pivot > 1e-10 * size)) continue;
    const int total = n * d;
    Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(total, total);
    for (int blk = 0; blk + 1 < d; ++blk)
      companion.block(blk * n, (blk + 1) * n, n, n) = Eigen::MatrixXd::Identity(n, n);
    for (int m = 0; m < d; ++m)
      companion.block((d - 1) * n, m * n, n, n) = -lead.solve(q[size_t(m)]);
    const Eigen::EigenSolver<Eigen::MatrixXd> eigen(companion, false);
    if (eigen.info() != Eigen::Success) continue;
    for (Eigen::Index i = 0; i < total; ++i) {
      const std::complex<double> w = eigen.eigenvalues()(i);
      if (!(std::abs(w) > 0)) continue;
      const std::complex<double> v = s + 1.0 / w;
      // A double root can come out as a complex pair a rounding away from the real axis.
      if (std::abs(v.imag()) > 1e-6 * (1 + std::abs(v.real()))) continue;
      if (v.real() >= double(lo) && v.real() <= double(hi)) roots.push_back(Scalar(v.real()));
    }
    return;
  }
  // A pencil singular at every shift (RR's Bezout matrices lose rank for every v): the generalised
  // problem, by QZ. Its exceptional shifts draw from std::rand, so the draws restart from one seed
  // under a lock, and a tuple's roots do not depend on what was solved before or beside it.
  const int total = n * d;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(total, total),
                  B = Eigen::MatrixXd::Identity(total, total);
  for (int blk = 0; blk + 1 < d; ++blk)
    for (int i = 0; i < n; ++i) A(blk * n + i, (blk + 1) * n + i) = 1.0;
  for (int k = 0; k < d; ++k) A.block((d - 1) * n, k * n, n, n) = -rk[size_t(k)];
  B.block((d - 1) * n, (d - 1) * n, n, n) = rk[size_t(d)];
  Eigen::GeneralizedEigenSolver<Eigen::MatrixXd> ges;
  ges.setMaxIterations(100);
  {
    static std::mutex seeded;
    const std::lock_guard<std::mutex> lock(seeded);
    std::srand(1);
    ges.compute(A, B, false);
  }
  if (ges.info() != Eigen::Success) return;
  for (Eigen::Index i = 0; i < total; ++i) {
    const std::complex<double> alpha = ges.alphas()(i);
    const double beta = ges.betas()(i);
    if (!(std::abs(beta) > 0)) continue;
    const std::complex<double> v = alpha / beta;
    if (std::abs(v.imag()) > 1e-6 * (1 + std::abs(v.real()))) continue;
    if (v.real() >= double(lo) && v.real() <= double(hi)) roots.push_back(Scalar(v.real()));
  }
}

constexpr int kSeedPolishSteps = 12;
using Clock = std::chrono::steady_clock;

// Offsets along a near-singular Jacobian's null direction where a merged sibling path is sought,
// and the singular-value ratio below which it is.
constexpr double kSiblingOffsets[] = {-0.04, -0.015, 0.015, 0.04};
constexpr double kNearSingular = 0.05;
// The sine of the crossing angle of a = 0 and b = 0 below which a path's neighbourhood is searched.
// Measured on RR: 0.1 finds the 5 paths of 4000 that 0.02 misses, for about 1 µs per tuple.
constexpr double kGrazing = 0.1;

// The unit right singular vector of the smaller singular value of a 2x2 matrix, when the ratio
// of the singular values is below kNearSingular.
bool near_singular_direction(const double j[2][2], double& nu, double& nv) {
  // Eigen-decomposition of J^T J = [[p, q], [q, r]].
  const double p = j[0][0] * j[0][0] + j[1][0] * j[1][0];
  const double q = j[0][0] * j[0][1] + j[1][0] * j[1][1];
  const double r = j[0][1] * j[0][1] + j[1][1] * j[1][1];
  const double mean = 0.5 * (p + r), spread = std::hypot(0.5 * (p - r), q);
  const double big = mean + spread, small = mean - spread;
  if (!(big > 0) || !(std::sqrt(std::max(small, 0.0) / big) < kNearSingular)) return false;
  // (J^T J - small I) x = 0.
  nu = q, nv = small - p;
  if (std::abs(nu) + std::abs(nv) < 1e-300) nu = r - small, nv = -q;
  const double norm = std::hypot(nu, nv);
  if (!(norm > 0)) return false;
  nu /= norm, nv /= norm;
  return true;
}

// The partition when the query leaves it to the solver: det R(v) of a larger Bézout matrix has a
// higher degree and more closely spaced roots, so it gets a finer grid (the settings table of
// docs/benchmarks.md shows recall against pieces). The scan evaluates pieces + 3 samples in batches
// of 8 (double) or 16 (float) lanes: 69 and 133 pieces fill the batches that 64 and 128 pieces
// leave nearly empty, a finer grid at no cost. A system with the square-root approximant is one
// of several bins, each holding the paths of its own range of beta / mu, and 37 pieces (five
// batches) find as many of them as 133: TR misses 10 against 9 of 3000 planted paths, TT 1
// against 1 of 1500, at 0.6 of the time (docs/tradeoff.md has the sweep).
int auto_pieces(int bezout_size, bool approximant) {
  if (approximant) return 37;
  return bezout_size <= 16 ? 69 : 133;
}

// Whether the corners of `from` lie on both sides of the plane of `to`.
bool straddles(const Triangle& from, const Triangle& to) {
  const Vec3<double> g = cross(to.p[1] - to.p[0], to.p[2] - to.p[0]);
  bool front = false, back = false;
  for (const auto& p : from.p) {
    const double side = dot(g, p - to.p[0]);
    front |= side >= 0;
    back |= side <= 0;
  }
  return front && back;
}
constexpr double kSeedMargin = 0.01;
constexpr int kSeedsPerRoot = 2;

// A lower bound of beta / mu over the first triangle, beta = |d|^2 |n|^2 (1 - r^2) + r^2 (d.n)^2
// the radicand of the first refraction (d = x - start, n the interpolated normal, r = 1 / eta)
// and mu its upper bound from the corners. beta >= (1 - r^2) |d|^2 |n|^2 when r < 1, and |d|, |n|
// are bounded below by their projections on one direction, linear over the triangle and so
// smallest at a corner. Bins wholly below the bound hold no solution and are not solved; light
// leaving a denser medium (r > 1) can approach total internal reflection, and keeps every bin.
double radicand_ratio_bound(const Query& query, double eta) {
  const double r = 1.0 / eta;
  if (!(r < 1)) return 0;
  const Triangle& t = query.triangles[0];
  const Vec3<double> centroid = (t.p[0] + t.p[1] + t.p[2]) * (1.0 / 3.0);
  Vec3<double> mean{};
  for (const auto& n : t.n) mean = mean + n;
  if (!(length(mean) > 0) || !(length(centroid - query.start) > 0)) return 0;
  const Vec3<double> ds = normalize(centroid - query.start), ns = normalize(mean);
  double dmin = 1e300, nmin = 1e300, dmax = 0, nmax = 0;
  for (int k = 0; k < 3; ++k) {
    const Vec3<double> d = t.p[k] - query.start;
    dmin = std::min(dmin, dot(d, ds));
    nmin = std::min(nmin, dot(t.n[k], ns));
    dmax = std::max(dmax, dot(d, d));
    nmax = std::max(nmax, dot(t.n[k], t.n[k]));
  }
  if (!(dmin > 0) || !(nmin > 0)) return 0;
  return (1 - r * r) * dmin * dmin * nmin * nmin / (dmax * nmax);
}

}  // namespace

template <typename Scalar>
void solve_by_bisection(const Query& query, const Options& options, const Phases<Scalar>& phases,
                        TupleState<Scalar>& s, const Scalar* first_a, const Scalar* first_b) {
  using std::abs;
  const ChainKernels<Scalar>& k = *s.kernels;
  const bool approximant = k.length > 1 && query.chain[0] == 'T';
  // The approximant's table: the query's, or the generated one (converted once).
  static const std::vector<std::array<double, 6>> generated_table = [] {
    std::vector<std::array<double, 6>> out;
    for (const auto& row : generated::kSqrtBins)
      out.push_back({row[0], row[1], row[2], row[3], row[4], row[5]});
    return out;
  }();
  const auto& table = options.sqrt_table.empty() ? generated_table : options.sqrt_table;
  const int bins = approximant ? int(table.size()) : 1;
  const double slack = phases.inside_tolerance();
  const int steps = phases.newton_steps();
  std::vector<PathVertex> path;
  const double lowest = approximant ? radicand_ratio_bound(query, s.eta[0]) : 0.0;
  // Which side of the last triangle's plane the light arrives from decides its index ratio, and
  // the packed inputs assume the previous triangle's centroid; when that triangle straddles the
  // plane, the other side's ratio is solved too (validation checks the true side).
  const int last = k.length - 1;
  const bool both_sides =
      k.length > 1 && query.chain[size_t(last)] == 'T' &&
      straddles(query.triangles[size_t(last) - 1], query.triangles[size_t(last)]);
  const int systems = bins * (both_sides ? 2 : 1);
  Scalar packed[Capacity::kInputs];
  std::copy(s.in, s.in + k.input_count, packed);
  // A system's inputs: the packed ones, with the other side's index ratio for the second half of
  // the systems and the bin's approximant coefficients.
  auto set_inputs = [&](Scalar* in, int system) {
    if (system >= bins) {
      Scalar* scalars = in + 6 + last * generated::kVertexStride;
      std::swap(scalars[generated::kScalarEta], scalars[generated::kScalarInvEta]);
    }
    if (approximant) {
      const auto& row = table[size_t(system % bins)];
      Scalar* scalars = in + 6;  // the first vertex's block
      scalars[generated::kScalarC0] = Scalar(row[2]);
      scalars[generated::kScalarC1] = Scalar(row[3]);
      scalars[generated::kScalarD0] = Scalar(row[4]);
      scalars[generated::kScalarD1] = Scalar(row[5]);
    }
  };
  auto skipped = [&](int system) {
    return approximant && table[size_t(system % bins)][1] < lowest * (1 - 1e-9);
  };
  // Raw kernel outputs computed before the loop below takes the systems in turn: the caller's
  // for the first system, or those of the approximant's bins, a lane per system.
  std::vector<const Scalar*> given_a(size_t(systems), nullptr), given_b(size_t(systems), nullptr);
  if (first_a && !approximant) given_a[0] = first_a, given_b[0] = first_b;
  static const batch::LaneStages<Scalar> lanes = batch::select_stages<Scalar>("auto");
  thread_local std::vector<Scalar> lane_in, lane_a, lane_b;
  if (approximant && options.system_lanes) {
    const auto t0 = Clock::now();
    const int chain = chain_index(k.name);
    std::vector<int> active;
    for (int system = 0; system < systems; ++system)
      if (!skipped(system)) active.push_back(system);
    const size_t n = active.size();
    lane_in.resize(n * size_t(k.input_count));
    lane_a.resize(n * size_t(k.terms_a));
    lane_b.resize(n * size_t(k.terms_b));
    for (size_t i = 0; i < n; ++i) {
      Scalar* in = lane_in.data() + i * size_t(k.input_count);
      std::copy(packed, packed + k.input_count, in);
      set_inputs(in, active[i]);
    }
    bool done = true;
    for (size_t first = 0; first < n && done; first += size_t(lanes.lanes)) {
      const int count = int(std::min(n - first, size_t(lanes.lanes)));
      done = lanes.systems(chain, count, lane_in.data() + first * size_t(k.input_count),
                           lane_a.data() + first * size_t(k.terms_a),
                           lane_b.data() + first * size_t(k.terms_b));
    }
    if (done)
      for (size_t i = 0; i < n; ++i) {
        given_a[size_t(active[i])] = lane_a.data() + i * size_t(k.terms_a);
        given_b[size_t(active[i])] = lane_b.data() + i * size_t(k.terms_b);
      }
    s.result.stats.seconds_coefficients += std::chrono::duration<double>(Clock::now() - t0).count();
  }
  for (int system = 0; system < systems; ++system) {
    if (skipped(system)) continue;
    ++s.result.stats.systems;
    const auto t0 = Clock::now();
    if (given_a[size_t(system)]) {
      std::copy_n(given_a[size_t(system)], k.terms_a, s.a);
      std::copy_n(given_b[size_t(system)], k.terms_b, s.b);
      phases.normalise(s);
    } else {
      std::copy(packed, packed + k.input_count, s.in);
      set_inputs(s.in, system);
      phases.coefficients(s);
    }
    const auto t1 = Clock::now();
    s.result.stats.seconds_coefficients += std::chrono::duration<double>(t1 - t0).count();
    if (s.result.stats.degenerate) continue;
    // Seeds come from, and are polished on, the whole system (fa, fb); the determinant is taken
    // of the truncated one (ra, rb), which serves its conditioning, while the dropped powers
    // still move roots a little.
    Rows<Scalar> fa, fb;
    fa.build(s.a, k.exp_a, k.terms_a);
    fb.build(s.b, k.exp_b, k.terms_b);
    // Most systems lose no power of u to truncation, and then share the whole system's rows.
    Rows<Scalar> ta, tb;
    auto truncate = [&](const Rows<Scalar>& full, Rows<Scalar>& kept) -> const Rows<Scalar>& {
      const Scalar cutoff = Scalar(options.truncation);
      if (full.kept_degree(cutoff) == full.du) return full;
      kept = full.truncated(cutoff);
      return kept;
    };
    const Rows<Scalar>& ra = truncate(fa, ta);
    const Rows<Scalar>& rb = truncate(fb, tb);
    const int n = std::max(ra.du, rb.du);
    if (n < 1) continue;
    s.result.stats.bezout_size = n;
    const int m = options.pieces > 0 ? options.pieces : auto_pieces(n, approximant);
    const Scalar lo = Scalar(-slack), hi = Scalar(1 + slack);
    std::vector<Scalar> roots;
    if (options.solver == Solver::kQz) qz_roots(ra, rb, n, lo, hi, roots);
    if (options.solver != Solver::kQz) {
      ScanSettings settings;
      settings.pieces = m;
      settings.iterations = options.iterations;
      settings.dent_steps = options.dent_steps;
      s.result.stats.det_evaluations += scan_det_roots(ra, rb, n, lo, hi, settings, roots);
    }
    s.result.stats.v_roots += int(roots.size());
    const auto t2 = Clock::now();
    s.result.stats.seconds_roots += std::chrono::duration<double>(t2 - t1).count();
    // A candidate (u, v) polished on the (possibly approximated) system, then on the exact laws,
    // and validated; true when it gave a path. The seed's v is only as good as det R's
    // conditioning lets its sign be, so the first polish runs to convergence (it stops at the
    // rounding level) rather than a fixed few steps.
    std::vector<std::pair<Scalar, Scalar>> polished;
    // Exact-law polish of (u, v) in place, exact trace and validation of every vertex; the path
    // is added (once) when valid.
    auto accept = [&](double& u, double& v, int polish_steps) {
      if (!polish_chain(query, u, v, polish_steps) || !trace_chain(query, u, v, path)) return false;
      const Verdict verdict =
          check_chain(query, path, phases.inside_tolerance(), phases.law_tolerance());
      if (verdict.valid)
        add_path(s.result.paths, Path{path, verdict.residual}, same_path_distance<Scalar>());
      return verdict.valid;
    };
    // The square-root approximant perturbs the system by up to 1e-3, enough to merge two
    // nearby exact paths into one approximate root (or none). An exact path with a nearly
    // singular Jacobian may have such a sibling: it is sought along the null direction.
    auto seek_sibling = [&](double u, double v) {
      double r[2], j[2][2];
      if (!chain_jacobian(query, u, v, r, j)) return;
      double nu = 0, nv = 0;
      if (!near_singular_direction(j, nu, nv)) return;
      for (const double t : kSiblingOffsets) {
        double su = u + t * nu, sv = v + t * nv;
        accept(su, sv, kSeedPolishSteps);
      }
    };
    // What a seed led to: no root of (a, b) to try (none, or one outside the first triangle), a
    // root that an earlier seed already tried, a root that is no path, or a path.
    enum class Seed { kNone, kRepeat, kNoPath, kPath };
    // Where the curves a = 0 and b = 0 cross at a small angle, a second crossing (a second path)
    // can lie close by, inside the same piece of the partition or the same basin of Newton: it is
    // sought from seeds along the tangent of a = 0, after every root has had its seeds. (An
    // approximated system's siblings come from the exact chain instead, below.)
    std::vector<std::pair<Scalar, Scalar>> siblings;
    const int seed_steps = std::max(steps, kSeedPolishSteps);
    // A seed (u0, w0) and what the polish made of it: (u, w), the residuals f and sizes of a
    // and b there, and their gradients g.
    struct Polished {
      Scalar u0, w0, u, w, f[2], size[2], g[4];
    };
    auto try_seed = [&](const Polished& p, bool sibling = false) {
      const Scalar u0 = p.u0, w0 = p.w0;
      Scalar u = p.u, w = p.w;
      const Scalar *f = p.f, *size = p.size, *g = p.g;
      // Cheap rejections before the exact polish: a seed that is no root of (a, b), lies well
      // outside the first triangle, or repeats an earlier seed's root cannot add a path.
      using std::sqrt;
      const Scalar loose = sqrt(std::numeric_limits<Scalar>::epsilon());
      // An approximated system's roots sit up to the approximant's error away from the paths.
      const Scalar margin = Scalar(16) * Scalar(slack) + Scalar(approximant ? 0.05 : 1e-3);
      if (!(abs(f[0]) <= loose * size[0] && abs(f[1]) <= loose * size[1])) {
        // The approximant can lift two nearby exact paths off each other so that the curves no
        // longer cross (det R keeps only a dent, whose bottom is the seed): the exact chain is
        // polished from the seed itself. Measured: TR misses 14 -> 11 and TT 3 -> 2 per 4000
        // and 2000 planted paths, for about 1% more time.
        if (approximant) {
          double ud = double(u0), vd = double(w0);
          if (accept(ud, vd, kSeedPolishSteps)) return Seed::kPath;
        }
        return Seed::kNone;
      }
      if (!(u > -margin) || !(w > -margin) || !(u + w < 1 + margin)) return Seed::kNone;
      for (const auto& [pu, pv] : polished)
        if (abs(pu - u) + abs(pv - w) < Scalar(64) * std::numeric_limits<Scalar>::epsilon())
          return Seed::kRepeat;
      polished.emplace_back(u, w);
      ++s.result.stats.candidates;
      double ud = double(u), vd = double(w);
      if (!accept(ud, vd, std::max(steps + 1, kSeedPolishSteps))) {
        ++s.result.stats.rejected;
        return Seed::kNoPath;
      }
      if (approximant) seek_sibling(ud, vd);
      Scalar tu, tv;
      if (!approximant && !sibling && grazing_tangent(g, Scalar(kGrazing), tu, tv))
        for (const double t : kSiblingOffsets)
          siblings.emplace_back(u + Scalar(t) * tu, w + Scalar(t) * tv);
      return Seed::kPath;
    };
    // Seeds for u are the real roots of a(., v), the lower-degree constraint. Where the curve
    // a = 0 turns vertical at the solution, those roots are a near-double pair that rounding in
    // v can push off the real axis, so the roots of b(., v) are tried when a's gave no path.
    // The range is a little wider than the triangle: the polish moves seeds, validation judges.
    const Scalar u_lo = Scalar(-kSeedMargin), u_slack = Scalar(kSeedMargin);
    // Of one polynomial's roots, the common root is where the other polynomial is smallest
    // (relative to its term sizes); the best few are polished, not all of them.
    const Rows<Scalar>* other[2] = {&fb, &fa};
    // The seeds of one polynomial at v: its real u-roots in range, best first.
    auto seeds_of = [&](int which, Scalar v, Scalar* out) {
      const Rows<Scalar>& rows = which == 0 ? fa : fb;
      Scalar cu[Capacity::kSize + 2], us[Capacity::kSize + 1];
      rows.at(v, cu, rows.du);
      const int count = seed_roots(cu, rows.du, u_lo, Scalar(1) - v + u_slack, us);
      Scalar closeness[Capacity::kSize + 1];
      other[which]->relative_values(us, count, v, closeness);
      std::pair<Scalar, Scalar> ranked[Capacity::kSize + 1];
      for (int r = 0; r < count; ++r) ranked[r] = {closeness[r], us[r]};
      std::sort(ranked, ranked + count);
      const int kept = std::min(count, kSeedsPerRoot);
      for (int r = 0; r < kept; ++r) out[r] = ranked[r].second;
      return kept;
    };
    // polish_one of every seed (u0, w0) of `seeds`, side by side in SIMD lanes (the same bits as
    // one by one), into `out`.
    thread_local std::vector<Scalar> pu, pw, pf, psize, pg;
    auto polish_all = [&](const std::vector<std::pair<Scalar, Scalar>>& seeds,
                          std::vector<Polished>& out) {
      const size_t n = seeds.size();
      out.resize(n);
      if (n == 0) return;
      pu.resize(n), pw.resize(n), pf.resize(2 * n), psize.resize(2 * n), pg.resize(4 * n);
      for (size_t k = 0; k < n; ++k) pu[k] = seeds[k].first, pw[k] = seeds[k].second;
      polish_seeds(fa, fb, seed_steps, int(n), pu.data(), pw.data(), pf.data(), psize.data(),
                   pg.data());
      for (size_t k = 0; k < n; ++k) {
        Polished& p = out[k];
        p.u0 = seeds[k].first, p.w0 = seeds[k].second;
        p.u = pu[k], p.w = pw[k];
        std::copy_n(pf.data() + 2 * k, 2, p.f);
        std::copy_n(psize.data() + 2 * k, 2, p.size);
        std::copy_n(pg.data() + 4 * k, 4, p.g);
      }
    };
    // Every root's a-seeds are tried whatever comes of the others, so they are found and
    // polished up front; b's seeds are only sought for a root that a's did not settle, as before.
    thread_local std::vector<std::pair<Scalar, Scalar>> a_seeds;
    thread_local std::vector<Polished> first_seeds, sibling_seeds;
    thread_local std::vector<int> first_begin;
    a_seeds.clear();
    first_begin.assign(1, 0);
    for (const Scalar v : roots) {
      if (fa.du >= 1) {
        Scalar us[kSeedsPerRoot];
        const int kept = seeds_of(0, v, us);
        for (int r = 0; r < kept; ++r) a_seeds.emplace_back(us[r], v);
      }
      first_begin.push_back(int(a_seeds.size()));
    }
    polish_all(a_seeds, first_seeds);
    // A root of det R is settled by a path, or by a seed that leads to a root tried before: det
    // R's roots come in close clusters around one common root (double roots, rounding), and
    // the cluster's first member answered for it. A tried root that is no path does not settle
    // its v: another common root may share it (seen on RRR, where the b seeds then find it).
    //
    // Whether a root is settled depends only on its own a-seeds (a seed that repeats another's
    // root settles it as a path does), so every root's a-seeds are tried first, and then the
    // b-seeds of all the roots they left unsettled are polished together in SIMD lanes: RRR's
    // tens of v-roots fill the lanes, where one root's one or two b-seeds left them idle (RR
    // 36.4 -> 37.8 us when polished root by root). The paths are the same; when two seeds reach
    // one root, which of them is tried first can move its bits by rounding.
    thread_local std::vector<std::pair<Scalar, Scalar>> b_seeds;
    thread_local std::vector<Polished> second_seeds;
    b_seeds.clear();
    for (size_t root = 0; root < roots.size(); ++root) {
      bool settled = false;
      for (int k = first_begin[root]; k < first_begin[root + 1]; ++k) {
        const Seed seed = try_seed(first_seeds[size_t(k)]);
        settled |= seed == Seed::kRepeat || seed == Seed::kPath;
      }
      if (settled || fb.du < 1) continue;
      Scalar us[kSeedsPerRoot];
      const int kept = seeds_of(1, roots[root], us);
      for (int r = 0; r < kept; ++r) b_seeds.emplace_back(us[r], roots[root]);
    }
    polish_all(b_seeds, second_seeds);
    for (const Polished& p : second_seeds) try_seed(p);
    // The siblings' polishes do not depend on one another's outcomes: all of them up front, then
    // tried in order.
    polish_all(siblings, sibling_seeds);
    for (const Polished& p : sibling_seeds) try_seed(p, true);
    s.result.stats.seconds_validation += std::chrono::duration<double>(Clock::now() - t2).count();
  }
}

template void solve_by_bisection<float>(const Query&, const Options&, const Phases<float>&,
                                        TupleState<float>&, const float*, const float*);
template void solve_by_bisection<double>(const Query&, const Options&, const Phases<double>&,
                                         TupleState<double>&, const double*, const double*);

}  // namespace specpoly
