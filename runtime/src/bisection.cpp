#include "specpoly/bisection.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include "specpoly/bivariate.hpp"
#include "specpoly/forward_trace.hpp"
#include "specpoly/reduced_resultant.hpp"
#include "specpoly/roots.hpp"

namespace specpoly {
namespace {

template <typename Scalar>
using Matrix =
    Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, 0, Capacity::kSize, Capacity::kSize>;

// Coefficient rows of a polynomial in u: rows[i * (dv + 1) + j] is the u^i v^j coefficient.
template <typename Scalar>
struct Rows {
  int du = -1, dv = 0;
  std::vector<Scalar> c;

  void build(const Scalar* coeffs, const int (*e)[2], int terms, Scalar cutoff) {
    du = -1;
    dv = 0;
    for (int k = 0; k < terms; ++k) {
      if (std::abs(coeffs[k]) <= cutoff) continue;
      du = std::max(du, e[k][0]);
      dv = std::max(dv, e[k][1]);
    }
    c.assign(size_t(std::max(du, 0) + 1) * size_t(dv + 1), Scalar(0));
    for (int k = 0; k < terms; ++k)
      if (std::abs(coeffs[k]) > cutoff) c[size_t(e[k][0]) * (dv + 1) + e[k][1]] = coeffs[k];
  }

  // out[i] = coefficient of u^i at v, for i = 0 .. n (zero beyond du).
  void at(Scalar v, Scalar* out, int n) const {
    for (int i = 0; i <= n; ++i) {
      Scalar acc = Scalar(0);
      if (i <= du)
        for (int j = dv; j >= 0; --j) acc = acc * v + c[size_t(i) * (dv + 1) + j];
      out[i] = acc;
    }
  }
};

// Sign of det R(v), R the Chionh-Zhang-Goldman Bézout matrix of a(., v) and b(., v).
template <typename Scalar>
int det_sign(const Rows<Scalar>& a, const Rows<Scalar>& b, int n, Scalar v) {
  Scalar av[Capacity::kSize + 2], bv[Capacity::kSize + 2];
  a.at(v, av, n);
  b.at(v, bv, n);
  Matrix<Scalar> r(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) r(i, j) = av[i] * bv[j + 1] - bv[i] * av[j + 1];
  for (int i = 1; i < n - 1; ++i)
    for (int j = i; j < n - 1; ++j) r(i, j) += r(i - 1, j + 1);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < i; ++j) r(i, j) = r(j, i);
  const Eigen::PartialPivLU<Matrix<Scalar>> lu(r);
  int sign = int(lu.permutationP().determinant());
  for (int i = 0; i < n; ++i) {
    const Scalar d = lu.matrixLU()(i, i);
    if (!(d != Scalar(0))) return 0;
    if (d < Scalar(0)) sign = -sign;
  }
  return sign;
}

// Real eigenvalues in [lo, hi] of the matrix polynomial R(v) = sum_k R_k v^k, from its companion
// pencil (A - v B) with Eigen's real QZ (at most 100 iterations). The coefficient matrices come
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
  // First companion form: A x = v B x with blocks [0 I; ...; -R0 -R1 ... -R(d-1)], B = diag(I, Rd).
  const int size = n * d;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(size, size), B = Eigen::MatrixXd::Identity(size, size);
  for (int blk = 0; blk + 1 < d; ++blk)
    for (int i = 0; i < n; ++i) A(blk * n + i, (blk + 1) * n + i) = 1.0;
  for (int k = 0; k < d; ++k)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) A((d - 1) * n + i, k * n + j) = -coefficient(i, j, k);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) B((d - 1) * n + i, (d - 1) * n + j) = coefficient(i, j, d);
  Eigen::GeneralizedEigenSolver<Eigen::MatrixXd> ges;
  ges.setMaxIterations(100);
  ges.compute(A, B, false);
  if (ges.info() != Eigen::Success) return;
  for (Eigen::Index i = 0; i < size; ++i) {
    const std::complex<double> alpha = ges.alphas()(i);
    const double beta = ges.betas()(i);
    if (!(std::abs(beta) > 0)) continue;
    const std::complex<double> v = alpha / beta;
    // A double root can come out as a complex pair a rounding away from the real axis.
    if (std::abs(v.imag()) > 1e-6 * (1 + std::abs(v.real()))) continue;
    if (v.real() >= double(lo) && v.real() <= double(hi)) roots.push_back(Scalar(v.real()));
  }
}

}  // namespace

template <typename Scalar>
void solve_by_bisection(const Query& query, const Options& options, const Phases<Scalar>& phases,
                        TupleState<Scalar>& s) {
  using std::abs;
  const ChainKernels<Scalar>& k = *s.kernels;
  const bool approximant = k.length > 1 && query.chain[0] == 'T';
  const int bins = approximant ? generated::kSqrtBinCount : 1;
  const double slack = phases.inside_tolerance();
  const int steps = phases.newton_steps();
  std::vector<PathVertex> path;
  for (int bin = 0; bin < bins; ++bin) {
    if (approximant) {
      Scalar* scalars = s.in + 6;  // the first vertex's block
      scalars[generated::kScalarC0] = Scalar(generated::kSqrtBins[bin][2]);
      scalars[generated::kScalarC1] = Scalar(generated::kSqrtBins[bin][3]);
      scalars[generated::kScalarD0] = Scalar(generated::kSqrtBins[bin][4]);
      scalars[generated::kScalarD1] = Scalar(generated::kSqrtBins[bin][5]);
    }
    phases.coefficients(s);
    if (s.result.stats.degenerate) continue;
    Rows<Scalar> ra, rb;
    ra.build(s.a, k.exp_a, k.terms_a, Scalar(options.truncation));
    rb.build(s.b, k.exp_b, k.terms_b, Scalar(options.truncation));
    const int n = std::max(ra.du, rb.du);
    if (n < 1) continue;
    s.result.stats.bezout_size = n;
    const int m = std::max(1, options.pieces);
    const Scalar lo = Scalar(-slack), hi = Scalar(1 + slack);
    std::vector<Scalar> roots;
    if (options.solver == Solver::kQz) qz_roots(ra, rb, n, lo, hi, roots);
    Scalar v0 = lo;
    int s0 = options.solver == Solver::kQz ? 1 : det_sign(ra, rb, n, v0);
    for (int piece = 1; piece <= (options.solver == Solver::kQz ? 0 : m); ++piece) {
      const Scalar v1 = lo + (hi - lo) * Scalar(piece) / Scalar(m);
      const int s1 = det_sign(ra, rb, n, v1);
      if (s0 == 0) roots.push_back(v0);
      if (s0 != 0 && s1 != 0 && s0 != s1) {
        Scalar a = v0, b = v1;
        int sa = s0;
        for (int it = 0; it < options.iterations; ++it) {
          const Scalar mid = Scalar(0.5) * (a + b);
          const int sm = det_sign(ra, rb, n, mid);
          if (sm == 0) {
            a = b = mid;
            break;
          }
          if (sm == sa) {
            a = mid;
          } else {
            b = mid;
          }
        }
        roots.push_back(Scalar(0.5) * (a + b));
      }
      v0 = v1;
      s0 = s1;
    }
    s.result.stats.v_roots += int(roots.size());
    const Bivariate<Scalar> fa(s.a, k.exp_a, k.terms_a), fb(s.b, k.exp_b, k.terms_b);
    for (const Scalar v : roots) {
      Scalar cu[Capacity::kSize + 2], us[Capacity::kSize + 1];
      const Rows<Scalar>& first = ra.du >= 1 ? ra : rb;
      first.at(v, cu, first.du);
      const int count =
          find_roots<Capacity::kSize>(cu, first.du, lo, Scalar(1) - v + Scalar(slack), us);
      for (int r = 0; r < count; ++r) {
        Scalar u = us[r], w = v, f[2], size[2];
        // Newton on the (possibly approximated) system, then on the exact laws.
        newton_polish(fa, fb, steps, u, w, f, size);
        ++s.result.stats.candidates;
        double ud = double(u), vd = double(w);
        if (!polish_chain(query, ud, vd, steps + 1) || !trace_chain(query, ud, vd, path)) {
          ++s.result.stats.rejected;
          continue;
        }
        const Verdict verdict =
            check_chain(query, path, phases.inside_tolerance(), phases.law_tolerance());
        if (!verdict.valid) {
          ++s.result.stats.rejected;
          continue;
        }
        add_path(s.result.paths, Path{path, verdict.residual}, same_path_distance<Scalar>());
      }
    }
  }
}

template void solve_by_bisection<float>(const Query&, const Options&, const Phases<float>&,
                                        TupleState<float>&);
template void solve_by_bisection<double>(const Query&, const Options&, const Phases<double>&,
                                         TupleState<double>&);

}  // namespace specpoly
