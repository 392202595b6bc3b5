// Every real root of a polynomial of compile-time degree N on [lo, hi], for all lanes of a batch
// in lockstep: the batched form of the root stage (roots.hpp's find_roots is the scalar one).
//
// Isolation by Bernstein subdivision. On [lo, hi] the polynomial is converted once to Bernstein
// form, then split at midpoints by de Casteljau's algorithm (averages only: stable, and the same
// operations in every lane) into up to 2^Depth equal pieces. On a piece, the number of
// sign variations V of its Bernstein coefficients bounds the number of roots there and has its
// parity (Descartes' rule for the Bernstein basis): V = 0 means no root, V = 1 exactly one, and its
// end values (the first and last coefficients) then differ in sign. Each such root is refined by
// safeguarded Newton steps on the monomial form, all roots of all lanes in lockstep.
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
#include <type_traits>

#include "specpoly/simd/lanes.hpp"

namespace specpoly::simd {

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

// c[0] + ... + c[D] x^D as E(x^2) + x O(x^2): two independent multiply-add chains of half the
// length, for the latency-bound Newton steps below (Horner's one chain is N deep).
template <int D, typename B>
inline B eval_split(const B* c, B x, B x2) {
  using L = Lanes<B>;
  if constexpr (D == 0) {
    return c[0];
  } else {
    constexpr int kEven = D - D % 2, kOdd = D - 1 + D % 2;  // the highest even, odd index
    B e = c[kEven], o = c[kOdd];
    for (int i = kEven - 2; i >= 0; i -= 2) e = L::fma(e, x2, c[i]);
    for (int i = kOdd - 2; i >= 1; i -= 2) o = L::fma(o, x2, c[i]);
    return L::fma(o, x, e);
  }
}

// Root in each bracket [a[j], b[j]] (j < slots; lane l holds count[l] of them, each with a sign
// change: fa[j] is p at a[j]) of p (degree N, derivative dp), all brackets and lanes advancing
// together; x holds the starts on entry and the roots on return. Each step evaluates only the
// brackets that some lane still refines.
template <int N, int kMax, typename B>
inline void lockstep_newton(const B* p, const B* dp, B* a, B* b, const B* fa, B count, int slots,
                            B tol, B fine, B* x) {
  using L = Lanes<B>;
  using M = typename L::Mask;
  using S = typename L::Scalar;
  constexpr int kMaxIter = std::numeric_limits<S>::digits > 24 ? 64 : 40;
  const B half(0.5), zero(0), two(2);
  B step_old[kMax], step[kMax];
  M done[kMax], rising[kMax], newton[kMax];
  int open[kMax], n_open = 0;
  for (int j = 0; j < slots; ++j) {
    step_old[j] = step[j] = b[j] - a[j];
    done[j] = !(B(S(j)) < count);
    rising[j] = fa[j] < zero;
    newton[j] = L::none();
    if (!L::all(done[j])) open[n_open++] = j;
  }
  for (int it = 0; it < kMaxIter && n_open > 0; ++it) {
    B f[kMax], df[kMax];
    for (int k = 0; k < n_open; ++k) {
      const B xk = x[open[k]], x2 = xk * xk;
      f[k] = eval_split<N>(p, xk, x2);
      df[k] = eval_split<N - 1>(dp, xk, x2);
    }
    int still = 0;
    for (int k = 0; k < n_open; ++k) {
      const int j = open[k];
      const B xj = x[j];
      const M below = (f[k] < zero) == rising[j];
      a[j] = L::select(below, xj, a[j]);
      b[j] = L::select(below, b[j], xj);
      const B dx = L::newton_step(f[k], df[k]);
      B xn = xj - dx;
      const B adx = L::abs(dx);
      // Converged: the step is within tolerance (a step that lands just outside the bracket is
      // clamped back into it), or p is exactly zero, or two Newton steps in a row show the
      // quadratic convergence that leaves an error of C dx^2 after this one: with C estimated
      // as |dx| / dx_prev^2, below `fine` (saves the confirming step).
      const M exact = f[k] == zero;
      const B prev = L::abs(step[j]);
      const M quadratic =
          newton[j] && adx * B(8) <= prev && adx * adx * adx <= fine * (prev * prev);
      const M converged = adx <= tol || exact || quadratic;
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
      newton[j] = !bad;
      x[j] = L::select(done[j], xj, L::select(finish, result, xn));
      done[j] = done[j] || finish;
      if (!L::all(done[j])) open[still++] = j;
    }
    n_open = still;
  }
}

// The state of the subdivision. Each lane's brackets are kept newest first (a shift register per
// lane, so that recording one is a few selects and no lane reads another's), which the pieces'
// left-to-right order makes descending. A lane's brackets are those of the pieces where it
// settled, whatever its neighbours need, so a tuple's roots do not depend on its batch.
template <typename B, int N>
struct Subdivision {
  typename Lanes<B>::Mask unsure, alive;
  B noise;        // rounding of a coefficient
  B slope_noise;  // rounding of a difference of coefficients
  B band_max;     // the tangency band (below) at the end of [lo, hi] farthest from 0, and more
  B touch;        // the band's width relative to the term size
  B lo, width;
  const B* abs_p;  // |p_i|: find_roots' tangency band is 64 eps sum |p_i| |x|^i
  B a[N], b[N], fa[N], x[N];
  B count;    // brackets per lane
  int slots;  // the most brackets any lane has
};

// Classifies Bernstein coefficients q of a piece: sign variations 0 (no root), 1 (one root),
// more or a coefficient within noise of zero (not settled: split further, or at the deepest
// level hand the lane to find_roots). Lanes that settle are recorded on the piece whole and take
// no part below it; while some lane has not, the piece is split at its midpoint (de Casteljau,
// unrolled at compile time).
// Piece `index` of the 2^(kTotal - Depth) pieces of the subdivision's level Depth (a runtime
// index: one instantiation per level, not per piece, so that depth costs no code size).
template <int N, int kTotal, int Depth, typename B>
inline void subdivide(const B* q, Subdivision<B, N>& s, int index) {
  using L = Lanes<B>;
  using M = typename L::Mask;
  using S = typename L::Scalar;
  const B one(1), zero(0), half(0.5);
  constexpr int kParts = 1 << (kTotal - Depth);
  // With no coefficient zero, sum sg_i sg_{i+1} = N - 2 V over the signs sg_i = +-1 (exact).
  B sg[N + 1];
  B min_abs = L::abs(q[0]);
  sg[0] = L::sign(q[0]);
  B pairs0(0), pairs1(0);
  for (int i = 1; i <= N; ++i) {
    min_abs = L::min(min_abs, L::abs(q[i]));
    sg[i] = L::sign(q[i]);
    if (i % 2)
      pairs0 = L::fma(sg[i - 1], sg[i], pairs0);
    else
      pairs1 = L::fma(sg[i - 1], sg[i], pairs1);
  }
  const B pairs = pairs0 + pairs1;
  const M one_root = pairs == B(S(N - 2));
  const M many = pairs < B(S(N - 2));
  const M near_zero = min_abs <= s.noise;
  M in_band = min_abs <= s.band_max;
  if (L::any(s.alive && in_band)) {
    // The band at the piece's end farthest from 0 bounds it anywhere on the piece.
    const B x0 = s.lo + s.width * B(double(index) / kParts);
    const B x1 = s.lo + s.width * B(double(index + 1) / kParts);
    const B far = L::max(L::abs(x0), L::abs(x1));
    B terms = s.abs_p[N];
    for (int i = N - 1; i >= 0; --i) terms = L::fma(terms, far, s.abs_p[i]);
    const B band = L::max(s.noise, s.touch * terms);
    in_band = min_abs <= band;
  }
  M monotonic = L::none();
  if (L::any(s.alive && in_band && one_root && !near_zero)) {
    // The differences all clear of their rounding and of one sign.
    const B slope_noise = s.slope_noise;
    B dmin = q[1] - q[0], dmax = dmin;
    for (int i = 1; i < N; ++i) {
      const B d = q[i + 1] - q[i];
      dmin = L::min(dmin, d);
      dmax = L::max(dmax, d);
    }
    monotonic = dmin > slope_noise || dmax < -slope_noise;
  }
  const M clear = !near_zero && (!in_band || (one_root && monotonic));
  M unsettled = s.alive && (!clear || many);
  M fresh = s.alive && !unsettled && one_root;
  if (L::any(fresh)) {
    // At most N brackets per lane (variation diminishing); more is rounding, for find_roots.
    const M full = fresh && s.count >= B(S(N));
    s.unsure = s.unsure || full;
    fresh = fresh && !full;
    if (L::any(fresh && s.count == B(S(s.slots)))) ++s.slots;
    const B x0 = s.lo + s.width * B(double(index) / kParts);
    const B x1 = s.lo + s.width * B(double(index + 1) / kParts);
    // Start where the control polygon crosses zero (its one sign change): a closer start than
    // the chord of the end values, most of all on the wide pieces that settle early.
    B num(0), den(0), at(0);
    for (int i = 0; i < N; ++i) {
      const B w = half * (one - sg[i] * sg[i + 1]);  // 1 at the sign change, else 0
      num = L::fma(w, q[i], num);
      den = L::fma(w, q[i] - q[i + 1], den);
      at = L::fma(w, B(S(i)), at);
    }
    const B t = (at + num / den) * B(S(1) / S(N));
    const B start = L::fma(x1 - x0, t, x0);
    const B x = L::select(start > x0 && start < x1, start, half * (x0 + x1));
    for (int j = s.slots - 1; j >= 1; --j) {
      s.a[j] = L::select(fresh, s.a[j - 1], s.a[j]);
      s.b[j] = L::select(fresh, s.b[j - 1], s.b[j]);
      s.fa[j] = L::select(fresh, s.fa[j - 1], s.fa[j]);
      s.x[j] = L::select(fresh, s.x[j - 1], s.x[j]);
    }
    s.a[0] = L::select(fresh, x0, s.a[0]);
    s.b[0] = L::select(fresh, x1, s.b[0]);
    s.fa[0] = L::select(fresh, q[0], s.fa[0]);
    s.x[0] = L::select(fresh, x, s.x[0]);
    s.count = s.count + L::select(fresh, one, zero);
  }
  if (Depth == 0 || !L::any(unsettled)) {
    s.unsure = s.unsure || unsettled;
    return;
  }
  if constexpr (Depth > 0) {
    const M outer = s.alive;
    s.alive = unsettled;
    // de Casteljau at 1/2 on sums, not averages: level r holds 2^r times the averages, the
    // same numbers exactly (scaling by powers of two does not round), for one multiply per
    // coefficient instead of one per sum.
    B t[N + 1], left[N + 1], right[N + 1];
    for (int i = 0; i <= N; ++i) t[i] = q[i];
    left[0] = t[0];
    right[N] = t[N];
    S scale = 1;
    for (int r = 1; r <= N; ++r) {
      for (int i = 0; i <= N - r; ++i) t[i] = t[i] + t[i + 1];
      scale *= S(0.5);
      left[r] = t[0] * B(scale);
      right[N - r] = t[N - r] * B(scale);
    }
    subdivide<N, kTotal, Depth - 1>(left, s, 2 * index);
    subdivide<N, kTotal, Depth - 1>(right, s, 2 * index + 1);
    s.alive = outer;
  }
}

}  // namespace detail

// The roots of p = c[0] + ... + c[N] x^N on [lo, hi] per lane. As in find_roots, coefficients
// are scaled to unit size and leading ones below 8 eps max|c_i| dropped; lanes with non-finite or
// all-zero coefficients have no roots. touch is find_roots' touch_tol (negative: 64 eps). Depth
// is the subdivision's: at most 2^Depth pieces, split only where some lane is unsettled. Finer
// pieces separate closer roots, so fewer lanes fall back to find_roots; the caller picks it
// (root_rules.hpp), since deeper pieces cost more where fallbacks have other causes.
template <int N, int Depth, typename B>
void lane_roots(const B* c, B lo, B hi, LaneRootsOut<B, N>& out,
                typename Lanes<B>::Scalar touch = -1) {
  static_assert(N >= 1, "degree at least 1");
  using L = Lanes<B>;
  // det R(v) is isolated in double whatever the solver's precision (root_rules.hpp).
  static_assert(std::is_same<typename L::Scalar, double>::value, "double lanes");
  using M = typename L::Mask;
  using S = typename L::Scalar;
  constexpr int W = L::kSize;
  const S eps = std::numeric_limits<S>::epsilon();
  const B zero(0), one(1);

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
  // find_roots also reports tangential roots: extrema where |p| is within touch (64 eps) of the
  // term size sum |p_i| |x|^i, with or without a sign change next to them. A piece may only be
  // settled here if it cannot hold such an extremum: either all its coefficients clear that
  // band (the smallest one bounds |p| from below), or it has one root and p is monotonic on it
  // (the differences of consecutive coefficients, p' in Bernstein form up to a positive factor,
  // all of one sign and clear of their rounding).
  const B rmax = L::max(one, L::max(L::abs(lo), L::abs(hi)));
  B abs_p[N + 1];
  for (int i = 0; i <= N; ++i) abs_p[i] = L::abs(p[i]);
  detail::Subdivision<B, N> sub;
  sub.touch = B(touch >= S(0) ? touch : S(64) * eps);
  sub.noise = B(S(16 * (N + 1 + Depth)) * eps) * scale;
  sub.slope_noise = B(2) * sub.noise;
  {
    // Above the band of every piece: the margin covers the rounding of the pieces' ends.
    const B far = L::max(L::abs(lo), L::abs(hi)) * B(S(1) + S(1) / S(64));
    B terms = abs_p[N];
    for (int i = N - 1; i >= 0; --i) terms = L::fma(terms, far, abs_p[i]);
    sub.band_max = L::max(sub.noise, sub.touch * terms);
  }
  sub.lo = lo;
  sub.width = width;
  sub.abs_p = abs_p;
  sub.alive = alive;
  sub.unsure = L::none();
  for (int j = 0; j < N; ++j) sub.a[j] = sub.b[j] = sub.x[j] = lo, sub.fa[j] = one;
  sub.count = zero;
  sub.slots = 0;
  detail::subdivide<N, Depth, Depth>(top, sub, 0);

  alignas(64) S count_s[W];
  alignas(64) bool unsure_s[W];
  L::store(sub.count, count_s);
  L::store_mask(sub.unsure, unsure_s);
  for (int l = 0; l < W; ++l) {
    out.fallback[l] = unsure_s[l];
    out.count[l] = out.fallback[l] ? 0 : static_cast<int>(count_s[l]);
  }
  if (sub.slots == 0) return;
  // A Newton step of size dx leaves an error of about C dx^2: stopping once dx is below
  // sqrt(eps) / 16 returns roots accurate to rounding for all but clustered roots (whose accuracy
  // rounding limits anyway); the candidate polish on (a, b) follows regardless.
  B dp[N];
  for (int i = 0; i < N; ++i) dp[i] = p[i + 1] * B(S(i + 1));
  const B tol = B(std::sqrt(eps) * S(0.0625)) * rmax;
  detail::lockstep_newton<N, N>(p, dp, sub.a, sub.b, sub.fa, sub.count, sub.slots, tol,
                                B(S(16) * eps) * rmax, sub.x);
  for (int j = 0; j < sub.slots; ++j) {
    alignas(64) S xs[W];
    L::store(sub.x[j], xs);
    for (int l = 0; l < W; ++l)
      if (j < out.count[l]) out.roots[l][out.count[l] - 1 - j] = xs[l];
  }
}

}  // namespace specpoly::simd
