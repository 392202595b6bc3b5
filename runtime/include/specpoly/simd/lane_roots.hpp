// Every real root of a polynomial of compile-time degree N on [lo, hi], for all lanes of a batch
// in lockstep: the batched form of the root stage (roots.hpp's find_roots is the scalar one).
//
// Isolation by Bernstein subdivision. On [lo, hi] the polynomial is converted once to Bernstein
// form, then split at midpoints by de Casteljau's algorithm (averages only: stable, and the same
// operations in every lane) into kLeaves equal pieces. On a piece, the number of sign variations
// V of its Bernstein coefficients bounds the number of roots there and has its parity (Descartes'
// rule for the Bernstein basis): V = 0 means no root, V = 1 exactly one, and its end values
// (the first and last coefficients) then differ in sign. Each such root is refined by safeguarded
// Newton steps on the monomial form, all roots of all lanes in lockstep.
//
// A lane where some piece has V >= 2, a coefficient within rounding of zero (a root at a piece
// end, a close pair, a polynomial that is rounding noise), or room for an extremum inside
// find_roots' tangency band, is handed back to the caller as a fallback lane, for find_roots'
// complete treatment of exactly those cases (tangencies, double roots split by rounding, exact
// zeros). |p| on a piece is at least its smallest coefficient's magnitude where they share a
// sign, and p is monotonic where consecutive differences share one, so a piece settled here
// holds no such case: completeness is find_roots'.
#pragma once

#include <cmath>
#include <limits>

#include "specpoly/simd/lanes.hpp"

namespace specpoly::simd {

// Depth of the midpoint subdivision: 2^4 pieces of [lo, hi]. Finer pieces separate closer roots
// (fewer fallback lanes) at 2^depth (N + 1) N / 2 averages per batch.
inline constexpr int kLaneRootDepth = 4;
inline constexpr int kLaneRootLeaves = 1 << kLaneRootDepth;

template <typename B, int N>
struct LaneRootsOut {
  using S = typename Lanes<B>::Scalar;
  S roots[Lanes<B>::kSize][N];  // ascending per lane
  int count[Lanes<B>::kSize];
  bool fallback[Lanes<B>::kSize];  // the lane needs find_roots; its roots here are not set
};

namespace detail {

template <typename B>
inline typename Lanes<B>::Mask opposite(B u, B v) {
  const B zero(0);
  return (u < zero && v > zero) || (u > zero && v < zero);
}

constexpr double binomial(int n, int k) {
  double r = 1;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}

// m[i][k] = C(i, k) / C(N, k): monomial (scaled Taylor) to Bernstein coefficients, built at
// compile time (a constexpr variable: the divisions must not run per call).
template <int N>
struct ToBernstein {
  double m[N + 1][N + 1];
  constexpr ToBernstein() : m() {
    for (int i = 0; i <= N; ++i)
      for (int k = 0; k <= i; ++k) m[i][k] = binomial(i, k) / binomial(N, k);
  }
};

// Root in each bracket [a[j], b[j]] (count of them, all with a sign change: fa[j] is p at a[j])
// of p (degree N, derivative dp), all brackets and lanes advancing together; x holds the starts
// on entry and the roots on return. Each step evaluates every bracket with the Horner recurrences
// interleaved: independent multiply-add chains keep both FMA ports busy.
template <int N, int kMax, typename B>
inline void lockstep_newton(const B* p, const B* dp, B* a, B* b, const B* fa,
                            const typename Lanes<B>::Mask* active, int count, B tol, B* x) {
  using L = Lanes<B>;
  using M = typename L::Mask;
  using S = typename L::Scalar;
  constexpr int kMaxIter = std::numeric_limits<S>::digits > 24 ? 64 : 40;
  const B half(0.5), zero(0), two(2);
  B step_old[kMax], step[kMax];
  M done[kMax], rising[kMax];
  M all_done = !L::none();
  for (int j = 0; j < count; ++j) {
    step_old[j] = step[j] = b[j] - a[j];
    done[j] = !active[j];
    rising[j] = fa[j] < zero;
    all_done = all_done && done[j];
  }
  for (int it = 0; it < kMaxIter && !L::all(all_done); ++it) {
    B f[kMax], df[kMax];
    for (int j = 0; j < count; ++j) {
      f[j] = p[N];
      df[j] = dp[N - 1];
    }
    for (int i = N - 1; i >= 0; --i)
      for (int j = 0; j < count; ++j) f[j] = L::fma(f[j], x[j], p[i]);
    for (int i = N - 2; i >= 0; --i)
      for (int j = 0; j < count; ++j) df[j] = L::fma(df[j], x[j], dp[i]);
    all_done = !L::none();
    for (int j = 0; j < count; ++j) {
      const B xj = x[j];
      const M below = (f[j] < zero) == rising[j];
      a[j] = L::select(below, xj, a[j]);
      b[j] = L::select(below, b[j], xj);
      const B dx = L::newton_step(f[j], df[j]);
      B xn = xj - dx;
      const B adx = L::abs(dx);
      // Converged: the step is within tolerance (a step that lands just outside the bracket is
      // clamped back into it), or p is exactly zero.
      const M exact = f[j] == zero;
      const M converged = adx <= tol || exact;
      const B clamped = L::min(L::max(xn, a[j]), b[j]);
      // The negated comparison also catches zero slopes and NaN steps.
      const M bad = !(xn > a[j] && xn < b[j]) || adx * two > L::abs(step_old[j]);
      const B mid = half * (a[j] + b[j]);
      const M narrow = (b[j] - a[j]) <= tol;
      xn = L::select(bad, mid, xn);
      const M finish = !done[j] && (converged || (bad && narrow));
      const B result = L::select(exact, xj, L::select(converged, clamped, mid));
      step_old[j] = step[j];
      step[j] = L::select(bad, xj - xn, dx);
      x[j] = L::select(done[j], xj, L::select(finish, result, xn));
      done[j] = done[j] || finish;
      all_done = all_done && done[j];
    }
  }
}

// What the subdivision records per lane and piece, at the index of the piece's first leaf:
// whether it holds exactly one root, its end values, and how many leaves it spans (0: none
// recorded there); and the lanes that need find_roots. A lane's pieces are those where it
// settled, whatever its neighbours need, so a tuple's roots do not depend on its batch.
template <typename B, int kLeaves>
struct Leaves {
  typename Lanes<B>::Mask single[kLeaves];
  B left[kLeaves], right[kLeaves];
  B span[kLeaves];
  typename Lanes<B>::Mask unsure, alive;
  B noise;  // rounding of a coefficient
  B lo, width;
  const B* abs_p;  // |p_i|: find_roots' tangency band is 64 eps sum |p_i| |x|^i
};

// Classifies Bernstein coefficients q of a piece: sign variations 0 (no root), 1 (one root),
// more or a coefficient within noise of zero (not settled: split further, or at the deepest
// level hand the lane to find_roots). Lanes that settle are recorded on the piece whole and take
// no part below it; while some lane has not, the piece is split at its midpoint (de Casteljau,
// unrolled at compile time).
template <int N, int Depth, int Index, typename B, int kLeaves>
inline void subdivide(const B* q, Leaves<B, kLeaves>& leaves) {
  using L = Lanes<B>;
  using M = typename L::Mask;
  const B one(1), zero(0);
  B variations(0), slope_changes(0);
  M near_zero = L::abs(q[0]) <= leaves.noise;
  // The band at the piece's end farthest from 0 bounds it anywhere on the piece.
  constexpr int kParts = 1 << (kLaneRootDepth - Depth);
  const B x0 = leaves.lo + leaves.width * B(double(Index) / kParts);
  const B x1 = leaves.lo + leaves.width * B(double(Index + 1) / kParts);
  const B far = L::max(L::abs(x0), L::abs(x1));
  B terms = leaves.abs_p[N];
  for (int i = N - 1; i >= 0; --i) terms = L::fma(terms, far, leaves.abs_p[i]);
  using S = typename L::Scalar;
  const B band = L::max(leaves.noise, B(S(64) * std::numeric_limits<S>::epsilon()) * terms);
  M in_band = L::abs(q[0]) <= band;
  M flat = L::none();
  const B slope_noise = B(2) * leaves.noise;
  for (int i = 0; i < N; ++i) {
    variations = variations + L::select(opposite(q[i], q[i + 1]), one, zero);
    near_zero = near_zero || L::abs(q[i + 1]) <= leaves.noise;
    in_band = in_band || L::abs(q[i + 1]) <= band;
    const B d = q[i + 1] - q[i];
    flat = flat || L::abs(d) <= slope_noise;
    if (i > 0) slope_changes = slope_changes + L::select(opposite(q[i] - q[i - 1], d), one, zero);
  }
  const M monotonic = !flat && slope_changes == zero;
  const M clear = !near_zero && (!in_band || (variations == one && monotonic));
  const M unsettled = leaves.alive && (!clear || variations > one);
  const M settled = leaves.alive && !unsettled;
  constexpr int g = Index << Depth;
  leaves.single[g] = (settled && variations == one) || (!settled && leaves.single[g]);
  leaves.left[g] = L::select(settled, q[0], leaves.left[g]);
  leaves.right[g] = L::select(settled, q[N], leaves.right[g]);
  leaves.span[g] = L::select(settled, B(double(1 << Depth)), leaves.span[g]);
  if (Depth == 0 || !L::any(unsettled)) {
    leaves.unsure = leaves.unsure || unsettled;
    return;
  }
  if constexpr (Depth > 0) {
    const M outer = leaves.alive;
    leaves.alive = unsettled;
    const B half(0.5);
    B t[N + 1], left[N + 1], right[N + 1];
    for (int i = 0; i <= N; ++i) t[i] = q[i];
    left[0] = t[0];
    right[N] = t[N];
    for (int r = 1; r <= N; ++r) {
      for (int i = 0; i <= N - r; ++i) t[i] = half * (t[i] + t[i + 1]);
      left[r] = t[0];
      right[N - r] = t[N - r];
    }
    subdivide<N, Depth - 1, 2 * Index>(left, leaves);
    subdivide<N, Depth - 1, 2 * Index + 1>(right, leaves);
    leaves.alive = outer;
  }
}

}  // namespace detail

// The roots of p = c[0] + ... + c[N] x^N on [lo, hi] per lane. As in find_roots, coefficients
// are scaled to unit size and leading ones below 8 eps max|c_i| dropped; lanes with non-finite or
// all-zero coefficients have no roots.
template <int N, typename B>
void lane_roots(const B* c, B lo, B hi, LaneRootsOut<B, N>& out) {
  static_assert(N >= 1, "degree at least 1");
  using L = Lanes<B>;
  using M = typename L::Mask;
  using S = typename L::Scalar;
  constexpr int W = L::kSize;
  constexpr int kLeaves = kLaneRootLeaves;
  const S eps = std::numeric_limits<S>::epsilon();
  const B zero(0), one(1), half(0.5);

  B cmax(0);
  M finite = !L::none();
  for (int i = 0; i <= N; ++i) {
    const B a = L::abs(c[i]);
    finite = finite && a <= B(std::numeric_limits<S>::max());
    cmax = L::max(cmax, a);
  }
  M alive = finite && cmax > zero;
  const B inv = L::select(alive, one / cmax, zero);
  B p[N + 1];
  for (int i = 0; i <= N; ++i) p[i] = L::select(alive, c[i] * inv, zero);
  M trimming = alive;
  for (int i = N; i >= 1; --i) {
    trimming = trimming && L::abs(p[i]) < B(S(8) * eps);
    p[i] = L::select(trimming, zero, p[i]);
  }
  alive = alive && !trimming;  // a nonzero constant has no roots

  // Bernstein coefficients on [lo, hi]: the Taylor shift to lo, powers of the width, then
  // b_i = sum_k C(i, k) / C(N, k) a_k.
  const B width = hi - lo;
  B a[N + 1];
  for (int i = 0; i <= N; ++i) a[i] = p[i];
  for (int k = 0; k < N; ++k)
    for (int i = N - 1; i >= k; --i) a[i] = L::fma(lo, a[i + 1], a[i]);
  B wk = one;
  for (int k = 1; k <= N; ++k) {
    wk = wk * width;
    a[k] = a[k] * wk;
  }
  static constexpr detail::ToBernstein<N> kToBernstein{};
  B top[N + 1];
  for (int i = 0; i <= N; ++i) {
    B bi(0);
    for (int k = 0; k <= i; ++k) bi = L::fma(a[k], B(S(kToBernstein.m[i][k])), bi);
    top[i] = bi;
  }
  B scale(0);
  for (int i = 0; i <= N; ++i) scale = L::max(scale, L::abs(top[i]));
  // Coefficients this close to zero may have the wrong sign: the conversion errs by about
  // (N + 1) eps times the largest coefficient, and each halving adds a rounding.
  //
  // find_roots also reports tangential roots: extrema where |p| is within 64 eps of the term
  // size sum |p_i| |x|^i, with or without a sign change next to them. A piece may only be
  // settled here if it cannot hold such an extremum: either all its coefficients clear that
  // band (the smallest one bounds |p| from below), or it has one root and p is monotonic on it
  // (the differences of consecutive coefficients, p' in Bernstein form up to a positive factor,
  // all of one sign and clear of their rounding).
  const B rmax = L::max(one, L::max(L::abs(lo), L::abs(hi)));
  B abs_p[N + 1];
  for (int i = 0; i <= N; ++i) abs_p[i] = L::abs(p[i]);
  detail::Leaves<B, kLeaves> leaves;
  leaves.noise = B(S(16 * (N + 1 + kLaneRootDepth)) * eps) * scale;
  leaves.lo = lo;
  leaves.width = width;
  leaves.abs_p = abs_p;
  leaves.alive = alive;
  leaves.unsure = L::none();
  for (int g = 0; g < kLeaves; ++g) {
    leaves.single[g] = L::none();
    leaves.left[g] = leaves.right[g] = zero;
    leaves.span[g] = zero;
  }
  detail::subdivide<N, kLaneRootDepth, 0>(top, leaves);
  const M unsure = leaves.unsure;

  // Per lane, the pieces with one root, compacted into brackets.
  alignas(64) S lo_s[W], width_s[W];
  L::store(lo, lo_s);
  L::store(width, width_s);
  // Masks and end values to memory once, for the per-lane compaction below.
  alignas(64) bool single_s[kLeaves][W];
  alignas(64) bool unsure_s[W];
  alignas(64) S left_s[kLeaves][W], right_s[kLeaves][W], span_s[kLeaves][W];
  for (int g = 0; g < kLeaves; ++g) {
    L::store_mask(leaves.single[g], single_s[g]);
    L::store(leaves.left[g], left_s[g]);
    L::store(leaves.right[g], right_s[g]);
    L::store(leaves.span[g], span_s[g]);
  }
  L::store_mask(unsure, unsure_s);
  alignas(64) S ba[N][W], bb[N][W], bfa[N][W], bfb[N][W];
  alignas(64) bool bactive[N][W];
  int brackets = 0;
  for (int l = 0; l < W; ++l) {
    out.fallback[l] = unsure_s[l];
    out.count[l] = 0;
    if (out.fallback[l]) continue;
    int n = 0;
    // A lane's recorded pieces tile [lo, hi]; one that never settled anywhere (no roots: dead
    // from the start) has none.
    for (int g = 0, span; g < kLeaves && n < N; g += span) {
      span = static_cast<int>(span_s[g][l]);
      if (span <= 0) break;
      if (!single_s[g][l]) continue;
      ba[n][l] = lo_s[l] + width_s[l] * (S(g) / S(kLeaves));
      bb[n][l] = lo_s[l] + width_s[l] * (S(g + span) / S(kLeaves));
      bfa[n][l] = left_s[g][l];
      bfb[n][l] = right_s[g][l];
      ++n;
    }
    out.count[l] = n;
    brackets = n > brackets ? n : brackets;
  }
  if (brackets == 0) return;
  B ra[N], rb[N], rfa[N], x[N];
  M active[N];
  for (int j = 0; j < brackets; ++j) {
    for (int l = 0; l < W; ++l) {
      bactive[j][l] = j < out.count[l];
      if (!bactive[j][l]) ba[j][l] = bb[j][l] = lo_s[l], bfa[j][l] = bfb[j][l] = S(1);
    }
    ra[j] = L::load(ba[j]);
    rb[j] = L::load(bb[j]);
    rfa[j] = L::load(bfa[j]);
    const B rfb = L::load(bfb[j]);
    active[j] = L::load_mask(bactive[j]);
    // Regula falsi start: inside the bracket where the end values differ in sign.
    const B s = ra[j] + (rb[j] - ra[j]) * (rfa[j] / (rfa[j] - rfb));
    x[j] = L::select(s > ra[j] && s < rb[j], s, half * (ra[j] + rb[j]));
  }
  B dp[N];
  for (int i = 0; i < N; ++i) dp[i] = p[i + 1] * B(S(i + 1));
  // A Newton step of size dx leaves an error of about C dx^2: stopping once dx is below
  // sqrt(eps) / 16 returns roots accurate to rounding for all but clustered roots (whose accuracy
  // rounding limits anyway); the candidate polish on (a, b) follows regardless.
  const B tol = B(std::sqrt(eps) * S(0.0625)) * rmax;
  detail::lockstep_newton<N, N>(p, dp, ra, rb, rfa, active, brackets, tol, x);
  for (int j = 0; j < brackets; ++j) {
    alignas(64) S xs[W];
    L::store(x[j], xs);
    for (int l = 0; l < W; ++l)
      if (j < out.count[l]) out.roots[l][j] = xs[l];
  }
}

}  // namespace specpoly::simd
