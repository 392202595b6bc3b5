// Real roots of univariate polynomials on an interval by recursive derivative-based isolation
// (after C. Yuksel, "High-Performance Polynomial Root Finding for Graphics", HPG 2022).
//
// Between consecutive roots of p' the polynomial p is monotonic, so a sign change brackets its
// only root there; the roots of p' come from p'' the same way, down to a closed-form linear or
// quadratic. Each bracketed root is polished by safeguarded Newton steps (with Halley's
// curvature correction) that fall back to bisection, which keeps convergence guaranteed.
//
// One refinement over the plain scheme roughly halves the work: the recursion steps two
// derivative orders at a time. Between consecutive roots of p'' the polynomial p is convex or
// concave, so it has at most one extremum and at most two roots there, and the values and slopes
// at the piece ends usually settle the piece without the extremum: opposite signs mean exactly
// one root, and an extremum that points away from zero (or whose tangent-line bound does) means
// none. Only the remaining pieces solve p' = 0 for the extremum, on which p' is monotonic.
//
// Header-only, no heap, no exceptions. Math calls are unqualified (after `using std::...`) so that
// a user-defined Scalar can supply them through argument-dependent lookup. Levels up to degree
// kFixedMax run with their degree known at compile time (unrolled evaluation); higher degrees
// take a runtime-degree path, so that large MaxDegree costs neither compile time nor code size.
// Scratch is about 13 (MaxDegree + 1) Scalars of stack.
#pragma once

#include <array>
#include <cmath>
#include <limits>

namespace specpoly {

// p(x) = c[0] + c[1] x + ... + c[degree] x^degree, by Horner.
template <typename Scalar>
inline Scalar eval_poly(const Scalar* c, int degree, Scalar x) {
  if (degree < 0) return Scalar(0);
  Scalar p = c[degree];
  for (int i = degree - 1; i >= 0; --i) p = p * x + c[i];
  return p;
}

// p(x) and p'(x) in one Horner pass.
template <typename Scalar>
inline void eval_poly_deriv(const Scalar* c, int degree, Scalar x, Scalar& p, Scalar& dp) {
  if (degree < 0) {
    p = Scalar(0);
    dp = Scalar(0);
    return;
  }
  p = c[degree];
  dp = Scalar(0);
  for (int i = degree - 1; i >= 0; --i) {
    dp = dp * x + p;
    p = p * x + c[i];
  }
}

// p(x) as four Horner chains in x^4, one per residue of the index mod 4, for the runtime-degree
// levels: the chains are independent, so their latencies overlap, where Horner's one chain of
// `degree` dependent steps bound those levels. The bisection solver's u-seeds reach degree 56
// (RRR's b), and there a find_roots call took 1.8x fewer cycles (RRR's 3206 b-polynomials of
// one benchmark run, 72195 -> 40828 cycles per call). The rounding is Horner's in kind: about
// (degree + 4) eps sum |c_i| |x|^i.
template <typename Scalar>
inline Scalar eval_poly_4way(const Scalar* c, int degree, Scalar x) {
  if (degree < 8) return eval_poly(c, degree, x);
  const Scalar x2 = x * x, x4 = x2 * x2;
  // Chain j holds c[j], c[j + 4], ...; its top index is the largest j + 4k <= degree.
  const int top = degree - degree % 4;  // chain 0's top; chains j <= degree % 4 reach top + j
  Scalar s[4];
  for (int j = 0; j < 4; ++j) s[j] = j <= degree % 4 ? c[top + j] : Scalar(0);
  for (int i = top - 4; i >= 0; i -= 4)
    for (int j = 0; j < 4; ++j) s[j] = s[j] * x4 + c[i + j];
  return (s[0] + x * s[1]) + x2 * (s[2] + x * s[3]);
}

namespace detail {

// Levels of degree up to this run with the degree known at compile time.
constexpr int kFixedMax = 16;

template <typename Scalar>
struct RootLimits {
  // Bisection alone needs about `digits` halvings from an O(1) bracket, so these caps leave room
  // for a few non-productive steps while still bounding the work on pathological input.
  static constexpr int kMaxIter = std::numeric_limits<Scalar>::digits > 24 ? 64 : 40;
};

constexpr int floor_pow2(int n) {
  int m = 1;
  while (m * 2 <= n) m *= 2;
  return m;
}

constexpr int ilog2(int n) {
  int k = 0;
  while ((2 << k) <= n) ++k;
  return k;
}

// pw[j] = x^(2^j), as many as a degree-N Estrin evaluation needs.
template <int N, typename Scalar>
struct Powers {
  static constexpr int kCount = N >= 2 ? ilog2(N) + 1 : 1;
  Scalar pw[kCount];
  explicit Powers(Scalar x) {
    pw[0] = x;
    for (int j = 1; j < kCount; ++j) pw[j] = pw[j - 1] * pw[j - 1];
  }
};

// Estrin's scheme at compile-time degree N: p = low(x) + x^M high(x) with M the largest power of
// two <= N. The solver is bound by the latency of these evaluations, and this tree has depth
// log2(N) instead of Horner's N dependent multiply-adds.
template <int N, typename Scalar>
inline Scalar estrin(const Scalar* c, const Scalar* pw) {
  if constexpr (N <= 0) {
    return c[0];
  } else if constexpr (N == 1) {
    return c[0] + c[1] * pw[0];
  } else {
    constexpr int M = floor_pow2(N);
    return estrin<M - 1>(c, pw) + pw[ilog2(M)] * estrin<N - M>(c + M, pw);
  }
}

// A point at which to evaluate p and its derivatives: at compile-time degree N by Estrin, with
// the powers of x shared, or at runtime degree (N == 0) by Horner.
template <int N, typename Scalar>
struct At {
  Powers<N, Scalar> pw;
  explicit At(Scalar x) : pw(x) {}
  template <int D>
  Scalar eval(const Scalar* c, int) const {
    return estrin<D>(c, pw.pw);
  }
};

template <typename Scalar>
struct At<0, Scalar> {
  Scalar x;
  explicit At(Scalar x0) : x(x0) {}
  template <int D>
  Scalar eval(const Scalar* c, int degree) const {
    return eval_poly_4way(c, degree, x);
  }
};

// (i + k)! / i!, the factor of c[i + k] in the k-th derivative, from a table built at compile
// time.
template <int MaxDegree>
struct FallingTable {
  double v[MaxDegree + 1][MaxDegree + 1];
  constexpr FallingTable() : v() {
    for (int k = 0; k <= MaxDegree; ++k) {
      for (int i = 0; i + k <= MaxDegree; ++i) {
        double f = 1;
        for (int j = i + 1; j <= i + k; ++j) f *= j;
        v[k][i] = f;
      }
    }
  }
};

// C(i + r, r) at [r][i], for the scaled derivative rows p^(r) / r! above kFixedMax: built at
// compile time by the recurrence that had run per call, C(i + r + 1, r) = C(i + r, r) (i + r +
// 1) / (i + 1), in Scalar, so the rows keep their bits. Per call, that chain of about degree^2 / 2
// dependent divisions had been a third of a degree-56 find_roots.
template <int MaxDegree, typename Scalar>
struct BinomialRows {
  Scalar v[MaxDegree + 2][MaxDegree + 1];
  constexpr BinomialRows() : v() {
    for (int r = 0; r <= MaxDegree + 1; ++r) {
      Scalar binom(1);
      for (int i = 0; i + r <= MaxDegree; ++i) {
        v[r][i] = binom;
        binom = binom * Scalar(i + r + 1) / Scalar(i + 1);
      }
    }
  }
};

template <int MaxDegree, typename Scalar>
inline Scalar falling(int i, int k) {
  static constexpr FallingTable<MaxDegree> kTable{};
  return Scalar(kTable.v[k][i]);
}

template <typename Scalar>
inline bool opposite(Scalar u, Scalar v) {
  return (u < Scalar(0) && v > Scalar(0)) || (u > Scalar(0) && v < Scalar(0));
}

// sum |c_i| ax^i, with ax = |x|: the size of the terms that cancel in p(x), i.e. the scale of the
// rounding noise in a computed p(x).
template <typename Scalar>
inline Scalar eval_abs_poly(const Scalar* c, int degree, Scalar ax) {
  using std::abs;
  Scalar s = abs(c[degree]);
  for (int i = degree - 1; i >= 0; --i) s = s * ax + abs(c[i]);
  return s;
}

// Collects roots in ascending order. Dropping near-duplicates here is what turns an exact zero
// at a piece boundary, found from both sides, into a single report. The capacity check keeps
// degenerate input from ever writing past the caller's buffer. Rounding noise near clustered or
// tangential roots can produce more candidates than the degree allows; then the least certain
// one gives way, so that noise never crowds out a clear root elsewhere. Certainty of a sign
// change is the smaller |p| of its bracket ends; exact zeros are certain, tangencies least so.
template <typename Scalar>
struct RootSink {
  Scalar* out;
  Scalar* certainty;  // room for cap entries
  int cap;
  Scalar xtol;
  int count;

  static Scalar sure() { return std::numeric_limits<Scalar>::max(); }
  static Scalar of_sign_change(Scalar fa, Scalar fb) {
    using std::abs;
    return abs(fa) < abs(fb) ? abs(fa) : abs(fb);
  }

  void push(Scalar r, Scalar cert) {
    if (count > 0 && r - out[count - 1] < xtol) {
      if (cert > certainty[count - 1]) certainty[count - 1] = cert;
      return;
    }
    if (count < cap) {
      out[count] = r;
      certainty[count++] = cert;
      return;
    }
    evict(r, cert);
  }

  void evict(Scalar r, Scalar cert) {
    if (count == 0) return;  // a zero-capacity sink keeps nothing
    int w = 0;
    for (int i = 1; i < count; ++i) w = certainty[i] < certainty[w] ? i : w;
    if (!(certainty[w] < cert)) return;
    for (int i = w; i + 1 < count; ++i) {
      out[i] = out[i + 1];
      certainty[i] = certainty[i + 1];
    }
    out[count - 1] = r;  // r is above all kept roots, so the order holds
    certainty[count - 1] = cert;
  }
};

// Tolerances of one level. Only the final level uses touch; on the levels below, a near-double
// root of a derivative just yields two close critical points, which is harmless.
template <typename Scalar>
struct Tolerances {
  Scalar rtol;        // accuracy of the roots reported by this level
  Scalar ctol;        // accuracy of extrema that only delimit pieces
  Scalar xtol;        // roots closer than this are reported once
  Scalar touch;       // |p(x*)| <= touch * scale(x*): the extremum x* is in the tangency band
  Scalar merge_dist;  // sign changes this close to an extremum in the band are reported as it
  // Exact zeros at lo and hi count as the caller sees them: with the caller's coefficients and
  // Horner's rule, not after normalization and in the evaluation order used inside. That check
  // runs only where the inside value is small enough to be such a zero (at most zero_bound).
  const Scalar* user_c;  // null on levels below the final one
  int user_degree;
  Scalar zero_bound;

  Scalar end_value(Scalar x, Scalar fx) const {
    using std::abs;
    if (user_c != nullptr && abs(fx) <= zero_bound &&
        eval_poly(user_c, user_degree, x) == Scalar(0)) {
      return Scalar(0);
    }
    return fx;
  }
};

// Reports what lies around an extremum xc of p (value fc) between a and b, given the roots rl in
// (a, xc) and rr in (xc, b) where the signs prove them (has_l, has_r). An extremum in the
// tangency band with no sign change next to it is a tangential root. One with sign changes that
// all lie within merge_dist is a double root split by rounding noise (a double root is only
// defined to about sqrt(eps)), which would otherwise be reported twice at noise-determined
// places.
template <typename Scalar>
inline void report_extremum(Scalar xc, Scalar fa, Scalar fc, Scalar fb, bool in_band, bool has_l,
                            Scalar rl, bool has_r, Scalar rr, Scalar merge_dist,
                            RootSink<Scalar>& sink) {
  if (fc == Scalar(0)) {
    sink.push(xc, sink.sure());
    return;
  }
  if (in_band && (!has_l || xc - rl <= merge_dist) && (!has_r || rr - xc <= merge_dist)) {
    sink.push(xc, has_l || has_r ? Scalar(0) : Scalar(-1));
    return;
  }
  if (has_l) sink.push(rl, sink.of_sign_change(fa, fc));
  if (has_r) sink.push(rr, sink.of_sign_change(fc, fb));
}

// Whether the extremum value fx at x is in the tangency band; `bound` >= touch * scale anywhere
// on the interval lets the common case skip the extra Horner pass.
template <typename Scalar>
inline bool in_touch_band(const Scalar* c, int degree, Scalar x, Scalar fx, Scalar touch,
                          Scalar bound) {
  using std::abs;
  if (fx == Scalar(0)) return true;
  const Scalar afx = abs(fx);
  return afx <= bound && afx <= touch * eval_abs_poly(c, degree, abs(x));
}

// Root of p (degree N, or deg at runtime when N == 0; derivatives dc, d2c, d3c) in (a, b) given
// f(a), f(b) of strictly opposite signs, starting at x0. With kScaled, the rows hold derivatives
// divided by constants, and m[j] restores the j-th one. Safeguarded in the style of rtsafe: a
// step that leaves the bracket, or that is not at least halving the step of two iterations ago,
// is replaced by bisection, so the bracket keeps shrinking geometrically. The step is Newton's
// with Halley's curvature correction: p'' costs an evaluation that runs in parallel with p and p',
// and cubic convergence saves about one latency-bound iteration per root.
template <int N, bool kScaled, typename Scalar>
inline Scalar bracketed_root(const Scalar* c, const Scalar* dc, const Scalar* d2c,
                             const Scalar* d3c, const Scalar* m, int deg, Scalar a, Scalar b,
                             Scalar fa, Scalar x0, Scalar tol) {
  using std::abs;
  const Scalar half(0.5);
  const bool rising = fa < Scalar(0);
  Scalar x = (x0 > a && x0 < b) ? x0 : half * (a + b);
  Scalar step_old = b - a;
  Scalar step = step_old;
  bool was_halley = false;
  // Predicting convergence from the derivatives right after a step (see below) costs an
  // evaluation of p''' per iteration. It pays off only when a single step from a start good to
  // a few 1e-3 can already land within tol, i.e. for tol above about 1e-7 (relative).
  const Scalar span = abs(a) > abs(b) ? abs(a) : abs(b);
  const bool analytic = tol >= Scalar(1e-7) * (span > Scalar(1) ? span : Scalar(1));
  for (int it = 0; it < RootLimits<Scalar>::kMaxIter; ++it) {
    const At<N, Scalar> at(x);
    const Scalar f = at.template eval<N>(c, deg);
    Scalar df = at.template eval<N - 1>(dc, deg - 1);
    Scalar d2f = at.template eval<N - 2>(d2c, deg - 2);
    if constexpr (kScaled) {
      df *= m[1];
      d2f *= m[2];
    }
    if (f == Scalar(0)) return x;
    const bool below = (f < Scalar(0)) == rising;
    a = below ? x : a;
    b = below ? b : x;
    // Halley's step is Newton's times 1 / (1 - f f'' / 2 f'^2). Where f f'' rivals f'^2, near a
    // stationary point of p, it heads for that point instead of the root, with steps small
    // enough to pass for convergence; Newton's step is then large and gets bisected instead.
    const Scalar ff2 = half * f * d2f;
    const Scalar df2 = df * df;
    const bool halley = abs(ff2) <= half * df2;
    const Scalar dx = halley ? f * df / (df2 - ff2) : f / df;
    const Scalar adx = abs(dx);
    // Tested before the bracket check: a converged iterate usually sits on a bracket end, where
    // even a sub-ulp step would look like it leaves the bracket and trigger useless bisection.
    Scalar xn = x - dx;
    if (adx <= tol) return xn < a ? a : (xn > b ? b : xn);  // may step just past the bracket
    // The negated comparison also catches zero denominators and NaN steps.
    if (!(xn > a && xn < b) || adx * Scalar(2) > abs(step_old)) {
      xn = half * (a + b);
      if (b - a <= tol) return xn;
      step_old = step;
      step = x - xn;
      was_halley = false;
    } else {
      // Halley's error goes as C e^3 with C = (p''/2p')^2 - p'''/6p'; once the predicted error
      // after this step is below tol, the confirming evaluation can be skipped. The observed
      // ratio |s_k|^4 / |s_{k-1}|^3 estimates C from the second step on; computing C from the
      // derivatives allows it right after the first. Both are multiplied out to keep divisions
      // off the critical path.
      if (halley && analytic) {
        Scalar d3f = at.template eval<N - 3>(d3c, deg - 3);
        if constexpr (kScaled) d3f *= m[3];
        const Scalar cn = Scalar(0.25) * d2f * d2f - d3f * df * Scalar(1.0 / 6.0);
        if (Scalar(2) * abs(cn) * adx * adx * adx <= tol * df2) return xn;
      }
      if (halley && was_halley && adx * adx * adx * adx <= tol * abs(step * step * step)) {
        return xn;
      }
      step_old = step;
      step = dx;
      was_halley = halley;
    }
    x = xn;
  }
  return x;
}

// Start for the root of p in (a, b), a piece on which p is convex or concave and changes sign:
// the zero of the tangent at the end with f f'' > 0 (Fourier's condition), which lies between
// that end and the root, so the first step cannot overshoot.
template <typename Scalar>
inline Scalar fourier_start(Scalar a, Scalar b, Scalar fa, Scalar fb, Scalar ga, Scalar gb,
                            bool convex) {
  const bool from_b = (fb > Scalar(0)) == convex;
  const Scalar x = from_b ? b - fb / gb : a - fa / ga;
  if (x > a && x < b) return x;
  return a + (b - a) * (fa / (fa - fb));
}

// Start for the root of p in (a, b) where p is monotonic with nonzero slopes at both ends:
// cubic Hermite interpolation of the inverse function x(y) through (fa, a, 1/ga) and
// (fb, b, 1/gb), evaluated at y = 0. Unlike a root of a forward model it needs no iteration, and
// its three divisions are independent, so they overlap.
template <typename Scalar>
inline Scalar inverse_hermite_start(Scalar a, Scalar b, Scalar fa, Scalar fb, Scalar ga, Scalar gb,
                                    bool convex) {
  const Scalar dy = fb - fa;
  const Scalar s = -fa / dy;
  const Scalar ia = Scalar(1) / ga;
  const Scalar ib = Scalar(1) / gb;
  const Scalar u = Scalar(1) - s;
  const Scalar h01 = s * s * (Scalar(3) - Scalar(2) * s);
  const Scalar x = a + (b - a) * h01 + dy * s * u * (u * ia - s * ib);
  if (x > a && x < b) return x;
  return fourier_start(a, b, fa, fb, ga, gb, convex);
}

// Start for the root of p between its extremum xc (value fc, p''(xc) = f2c) and the end e (value
// fe, slope ge), where p is monotonic. Near an extremum, x - xc is a smooth function of
// w = sqrt((p(x) - fc) / alpha), alpha = p''(xc) / 2, while as a function of p(x) it has an
// infinite slope at xc; cubic Hermite interpolation of x(w) between w = 0 (slope 1) and the end,
// evaluated at the w of the root, is accurate to a few digits where a tangent or a secant start
// is poor.
template <typename Scalar>
inline Scalar extremum_side_start(Scalar xc, Scalar fc, Scalar f2c, Scalar e, Scalar fe,
                                  Scalar ge) {
  using std::sqrt;
  const Scalar rise = fe - fc;
  const Scalar s = sqrt(-fc / rise);  // w of the root over w of the end, in (0, 1)
  const Scalar wh = sqrt(Scalar(2) * rise / f2c);
  const Scalar w_end = e > xc ? wh : -wh;
  const Scalar u = Scalar(1) - s;
  const Scalar h01 = s * s * (Scalar(3) - Scalar(2) * s);
  const Scalar x = xc + (e - xc) * h01 + s * u * (w_end * u - Scalar(2) * rise / ge * s);
  const Scalar lo = e > xc ? xc : e;
  const Scalar hi = e > xc ? e : xc;
  if (x > lo && x < hi) return x;
  return e - fe / ge;  // tangent at the outer end, the Fourier end of this half
}

// Start for the root of p' in (a, b) where p' is monotonic and flat at ends that are roots of
// p'': a parabola with vertex at the flat end, or for two flat ends the cubic smoothstep, whose
// inverse is approximated by sqrt(s/3) (1 + 0.449 s) (error < 0.01). A secant start would land
// in the flat part, where Newton steps are poor.
template <typename Scalar>
inline Scalar flat_start(Scalar a, Scalar b, Scalar ga, Scalar gb, bool flat_a, bool flat_b) {
  using std::sqrt;
  const Scalar half(0.5);
  const Scalar s = ga / (ga - gb);  // fraction of the change of p' at its root, in (0, 1)
  if (flat_a && flat_b) {
    const Scalar u = s < half ? s : Scalar(1) - s;
    const Scalar t = sqrt(u * Scalar(1.0 / 3.0)) * (Scalar(1) + Scalar(0.449) * u);
    return s < half ? a + (b - a) * t : b - (b - a) * t;
  }
  if (flat_a) return a + (b - a) * sqrt(s);
  if (flat_b) return b - (b - a) * sqrt(Scalar(1) - s);
  return a + (b - a) * s;
}

// sum |q_i| max(|lo|, |hi|)^i.
template <typename Scalar>
inline Scalar big_bound(const Scalar* q, Scalar lo, Scalar hi) {
  using std::abs;
  const Scalar r = abs(lo) > abs(hi) ? abs(lo) : abs(hi);
  return eval_abs_poly(q, 2, r);
}

// Closed-form roots of q0 + q1 x + q2 x^2 (q2 != 0) in [lo, hi], with the extremum rules of
// report_extremum at the vertex.
template <typename Scalar>
inline int quadratic_roots(const Scalar* q, Scalar lo, Scalar hi, const Tolerances<Scalar>& tol,
                           Scalar* out) {
  using std::abs;
  using std::sqrt;
  Scalar certainty[2];
  RootSink<Scalar> sink{out, certainty, 2, tol.xtol, 0};
  const Scalar flo = tol.end_value(lo, eval_poly(q, 2, lo));
  const Scalar fhi = tol.end_value(hi, eval_poly(q, 2, hi));
  // Adding same-signed terms avoids the cancellation of the textbook formula. A sign change can
  // coexist with a rounded discriminant <= 0 only at a double root, where both formulas give xv.
  const Scalar xv = -q[1] / (Scalar(2) * q[2]);
  const Scalar disc = q[1] * q[1] - Scalar(4) * q[2] * q[0];
  const Scalar sd = disc > Scalar(0) ? sqrt(disc) : Scalar(0);
  const Scalar t = Scalar(-0.5) * (q[1] < Scalar(0) ? q[1] - sd : q[1] + sd);
  Scalar r0 = t != Scalar(0) ? t / q[2] : xv;
  Scalar r1 = t != Scalar(0) ? q[0] / t : xv;
  if (r1 < r0) {
    const Scalar tmp = r0;
    r0 = r1;
    r1 = tmp;
  }
  // Sign changes decide which roots exist; the formulas only place them, clamped to the piece so
  // that rounding cannot drop a root that the signs prove.
  auto clamp = [](Scalar x, Scalar l, Scalar h) { return x < l ? l : (x > h ? h : x); };
  if (flo == Scalar(0)) sink.push(lo, sink.sure());
  if (xv > lo && xv < hi) {
    const Scalar fv = eval_poly(q, 2, xv);
    const bool in_band = in_touch_band(q, 2, xv, fv, tol.touch, tol.touch * big_bound(q, lo, hi));
    report_extremum(xv, flo, fv, fhi, in_band, opposite(flo, fv), clamp(r0, lo, xv),
                    opposite(fv, fhi), clamp(r1, xv, hi), tol.merge_dist, sink);
  } else if (opposite(flo, fhi)) {
    // Monotonic on [lo, hi]: the vertex is outside, so is one of the two roots.
    sink.push(clamp(xv <= lo ? r1 : r0, lo, hi), sink.of_sign_change(flo, fhi));
  }
  if (fhi == Scalar(0)) sink.push(hi, sink.sure());
  return sink.count;
}

template <typename Scalar>
struct LevelArgs {
  // Rows of one level: p (degree deg >= 3) and its first four derivatives, the fourth being zero
  // for a cubic. Scaled rows hold each derivative divided by a constant; dm[j] turns row j into
  // the j-th derivative of row 0, em[j] row j + 1 into the j-th derivative of row 1.
  const Scalar* c;
  const Scalar* dc;
  const Scalar* d2c;
  const Scalar* d3c;
  const Scalar* d4c;
  Scalar dm[4];
  Scalar em[4];
  const Scalar* infl;  // ascending roots of p'' in [lo, hi]
  int m;               // how many
  Scalar lo, hi;
  Tolerances<Scalar> tol;
  Scalar touch_bound;  // >= touch * sum |c_i| |x|^i anywhere on [lo, hi]
  Scalar noise;        // >= the rounding error of p and p' anywhere on [lo, hi]
  Scalar* out;         // room for deg roots
};

// Roots of p on [a, b], a piece between consecutive roots of p'' (or lo, hi), given p and p' at
// its ends. flat_a / flat_b: the end is a root of p'', i.e. p' is flat there.
template <int N, bool kScaled, typename Scalar>
inline void piece_roots(const LevelArgs<Scalar>& g, int deg, Scalar a, Scalar b, Scalar fa,
                        Scalar fb, Scalar ga, Scalar gb, bool flat_a, bool flat_b,
                        RootSink<Scalar>& sink) {
  using std::abs;
  constexpr int kExt = N > 0 ? N - 1 : 0;
  const Scalar rtol = g.tol.rtol;
  if (!opposite(ga, gb)) {
    // p' keeps its sign: p is monotonic, with a root exactly when the ends disagree in sign.
    if (opposite(fa, fb)) {
      const Scalar x0 = inverse_hermite_start(a, b, fa, fb, ga, gb, gb > ga);
      sink.push(bracketed_root<N, kScaled>(g.c, g.dc, g.d2c, g.d3c, g.dm, deg, a, b, fa, x0, rtol),
                sink.of_sign_change(fa, fb));
    }
    return;
  }
  // One extremum inside. Orient values so that it is a minimum (convex case).
  const bool convex = ga < Scalar(0);
  const Scalar sfa = convex ? fa : -fa;
  const Scalar sfb = convex ? fb : -fb;
  bool need_extremum;
  if (sfa > Scalar(0) && sfb > Scalar(0)) {
    // Tangents at the ends lie below a convex function, so their intersection bounds the
    // minimum from below; most pieces without roots are rejected here without solving p' = 0.
    // The bound is a difference of terms that can dwarf it (steep ends far from a shallow
    // minimum), so it only rejects when it clears its own rounding error and that of the data.
    const Scalar h = b - a;
    const Scalar den = ga - gb;
    const Scalar lb = (ga * fb - gb * fa - ga * gb * h) / den;
    const Scalar err = Scalar(4) * std::numeric_limits<Scalar>::epsilon() *
                           (abs(ga * fb) + abs(gb * fa) + abs(ga * gb * h)) / abs(den) +
                       g.noise;
    need_extremum = (convex ? lb : -lb) <= g.touch_bound + err;
  } else if (sfa < Scalar(0) && sfb < Scalar(0)) {
    // The minimum is below both ends: no root, and a tangential root only if both are tiny.
    need_extremum = -sfa <= g.touch_bound && -sfb <= g.touch_bound;
  } else if (sfa != Scalar(0) && sfb != Scalar(0)) {
    // Exactly one root, on the side of the positive end. The extremum, further from zero than
    // the negative end, only matters if it may be in the tangency band.
    need_extremum = (sfa < Scalar(0) ? -sfa : -sfb) <= g.touch_bound;
    if (!need_extremum) {
      const Scalar x0 = fourier_start(a, b, fa, fb, ga, gb, convex);
      sink.push(bracketed_root<N, kScaled>(g.c, g.dc, g.d2c, g.d3c, g.dm, deg, a, b, fa, x0, rtol),
                sink.of_sign_change(fa, fb));
      return;
    }
  } else {
    need_extremum = true;  // an exact zero at an end; resolve with the extremum (rare)
  }
  if (!need_extremum) return;

  const Scalar x0 = flat_start(a, b, ga, gb, flat_a, flat_b);
  const Scalar xc = bracketed_root<kExt, kScaled>(g.dc, g.d2c, g.d3c, g.d4c, g.em, deg - 1, a, b,
                                                  ga, x0, g.tol.ctol);
  const At<N, Scalar> at(xc);
  const Scalar fc = at.template eval<N>(g.c, deg);
  Scalar f2c = at.template eval<N - 2>(g.d2c, deg - 2);
  if constexpr (kScaled) f2c *= g.dm[2];
  const bool in_band =
      g.tol.touch > Scalar(0) && in_touch_band(g.c, deg, xc, fc, g.tol.touch, g.touch_bound);
  if (fc == Scalar(0) || (in_band && !opposite(fa, fc) && !opposite(fc, fb))) {
    report_extremum(xc, fa, fc, fb, in_band, false, xc, false, xc, g.tol.merge_dist, sink);
    return;
  }
  // Both halves are monotonic, with p' = 0 at xc.
  const bool has_l = opposite(fa, fc);
  const bool has_r = opposite(fc, fb);
  Scalar rl = xc;
  Scalar rr = xc;
  if (has_l) {
    const Scalar s0 = extremum_side_start(xc, fc, f2c, a, fa, ga);
    rl = bracketed_root<N, kScaled>(g.c, g.dc, g.d2c, g.d3c, g.dm, deg, a, xc, fa, s0, rtol);
  }
  if (has_r) {
    const Scalar s1 = extremum_side_start(xc, fc, f2c, b, fb, gb);
    rr = bracketed_root<N, kScaled>(g.c, g.dc, g.d2c, g.d3c, g.dm, deg, xc, b, fc, s1, rtol);
  }
  report_extremum(xc, fa, fc, fb, in_band, has_l, rl, has_r, rr, g.tol.merge_dist, sink);
}

// Roots of a level of degree deg >= 3 (N: the same at compile time, or 0) in [lo, hi] from the
// roots of its second derivative. kCap bounds deg.
template <int N, int kCap, bool kScaled, typename Scalar>
inline int level_roots(const LevelArgs<Scalar>& g, int deg) {
  const int m = g.m;
  Scalar xs[kCap];  // m <= deg - 2 inflection points plus lo and hi
  Scalar fs[kCap];
  Scalar gs[kCap];
  // All values first: they are independent, so their latencies overlap.
  auto eval_at = [&](int j, Scalar x) {
    const At<N, Scalar> at(x);
    xs[j] = x;
    fs[j] = at.template eval<N>(g.c, deg);
    gs[j] = at.template eval<N - 1>(g.dc, deg - 1);
    if constexpr (kScaled) gs[j] *= g.dm[1];
  };
  eval_at(0, g.lo);
  for (int j = 0; j < m; ++j) eval_at(j + 1, g.infl[j]);
  eval_at(m + 1, g.hi);
  fs[0] = g.tol.end_value(g.lo, fs[0]);
  fs[m + 1] = g.tol.end_value(g.hi, fs[m + 1]);

  Scalar certainty[kCap];
  RootSink<Scalar> sink{g.out, certainty, deg, g.tol.xtol, 0};
  if (fs[0] == Scalar(0)) sink.push(xs[0], sink.sure());
  for (int j = 0; j <= m; ++j) {
    piece_roots<N, kScaled>(g, deg, xs[j], xs[j + 1], fs[j], fs[j + 1], gs[j], gs[j + 1], j > 0,
                            j < m, sink);
    if (fs[j + 1] == Scalar(0)) sink.push(xs[j + 1], sink.sure());
  }
  return sink.count;
}

// Runtime degree -> compile-time degree, for the levels of the fixed path.
template <int N, bool kScaled, typename Scalar>
struct LevelDispatch {
  static int run(int degree, const LevelArgs<Scalar>& g) {
    if (degree == N) return level_roots<N, N, kScaled>(g, N);
    return LevelDispatch<N - 1, kScaled, Scalar>::run(degree, g);
  }
};

template <bool kScaled, typename Scalar>
struct LevelDispatch<2, kScaled, Scalar> {
  static int run(int, const LevelArgs<Scalar>&) { return 0; }
};

template <int MaxDegree, bool kScaled, typename Scalar>
inline int run_level(int degree, const LevelArgs<Scalar>& g) {
  constexpr int kTop = MaxDegree < 3 ? 2 : (MaxDegree < kFixedMax ? MaxDegree : kFixedMax);
  if constexpr (MaxDegree > kFixedMax) {
    if (degree > kFixedMax) return level_roots<0, MaxDegree, kScaled>(g, degree);
  }
  return LevelDispatch<kTop, kScaled, Scalar>::run(degree, g);
}

}  // namespace detail

// Writes every real root of p(x) = c[0] + ... + c[degree] x^degree in [lo, hi] to roots[] in
// ascending order and returns how many; roots[] needs room for `degree` entries.
//
// Reported: every sign change of p; exact zeros of p at lo and hi; and local extrema x* in
// [lo, hi] with |p(x*)| <= touch_tol * scale(x*), scale(x) = sum |c_i| |x|^i, that have no sign
// change next to them (tangential roots). Where such an extremum does have sign changes next to
// it and their roots lie within 4 sqrt(eps) max(1, |lo|, |hi|) of it, they are a double root
// split by rounding noise, and x* is reported once in their place.
// Roots closer than xtol are reported once. Should rounding noise at clustered roots produce more
// candidates than `degree`, the least certain ones (smallest |p| at their bracket ends,
// tangencies first) are dropped. Leading coefficients below 8 eps max|c_i| are dropped.
// Returns 0 for the zero polynomial, for non-finite coefficients, for NaN bounds, and when the
// effective degree exceeds MaxDegree. Infinite bounds are clipped to the Cauchy root bound.
// xtol <= 0 selects 4 eps max(1, |lo|, |hi|); touch_tol < 0 selects 64 eps.
template <int MaxDegree, typename Scalar>
int find_roots(const Scalar* c, int degree, Scalar lo, Scalar hi, Scalar* roots,
               Scalar xtol = Scalar(0), Scalar touch_tol = Scalar(-1)) {
  static_assert(MaxDegree >= 1, "MaxDegree must be at least 1");
  using std::abs;
  using std::cbrt;
  using std::sqrt;
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  const Scalar big = std::numeric_limits<Scalar>::max();
  if (degree < 0 || !(lo <= hi)) return 0;

  Scalar cmax(0);
  for (int i = 0; i <= degree; ++i) {
    const Scalar a = abs(c[i]);
    if (!(a <= big)) return 0;  // NaN or Inf would otherwise poison every comparison below
    cmax = a > cmax ? a : cmax;
  }
  if (!(cmax > Scalar(0))) return 0;
  int n = degree;
  // A leading coefficient at rounding-noise level would create spurious huge roots and make the
  // derivative chain ill-conditioned; its contribution on a bounded interval is noise anyway.
  const Scalar trim = Scalar(8) * eps * cmax;
  while (n > 0 && abs(c[n]) < trim) --n;
  if (n == 0 || n > MaxDegree) return 0;

  // p / max|c|: normalizing keeps float evaluations away from overflow and underflow whatever
  // the caller's units; roots are unchanged by the scaling.
  std::array<Scalar, MaxDegree + 1> p;
  {
    const Scalar inv = Scalar(1) / cmax;
    if (inv <= big) {
      for (int i = 0; i <= n; ++i) p[i] = c[i] * inv;
    } else {
      for (int i = 0; i <= n; ++i) p[i] = c[i] / cmax;
    }
  }

  if (!(abs(lo) <= big) || !(abs(hi) <= big)) {
    Scalar b(0);
    for (int i = 0; i < n; ++i) b = abs(p[i]) > b ? abs(p[i]) : b;
    b = Scalar(1) + b / abs(p[n]);
    if (lo < -b) lo = -b;
    if (hi > b) hi = b;
    if (!(lo <= hi)) return 0;
  }

  Scalar rmax(1);
  if (abs(lo) > rmax) rmax = abs(lo);
  if (abs(hi) > rmax) rmax = abs(hi);
  if (!(xtol > Scalar(0))) xtol = Scalar(4) * eps * rmax;
  if (!(touch_tol >= Scalar(0))) touch_tol = Scalar(64) * eps;

  // Extrema of p only delimit pieces. An error delta in one changes p there by p'' delta^2 / 2,
  // so delta ~ sqrt(eps) / 16 keeps that far below the rounding noise. The levels below only
  // supply inflection points, whose errors change the convexity of p in a sliver of width delta,
  // i.e. p by O(p''' delta^3): cbrt(eps) / 64 is enough there, and saves Newton steps.
  Scalar ctol = sqrt(eps) * rmax * Scalar(0.0625);
  if (ctol < xtol) ctol = xtol;
  Scalar itol = cbrt(eps) * rmax * Scalar(0.015625);
  if (itol < ctol) itol = ctol;
  // Rounding noise of size eps * scale splits a double root into two about sqrt(eps) apart.
  const Scalar merge_dist = Scalar(4) * sqrt(eps) * rmax;
  // (n + 1) rmax^n >= sum |p_i| |x|^i on [lo, hi], since max |p_i| = 1: for cheap tests before
  // an exact one.
  Scalar rpow_n(1);
  for (int i = 0; i < n; ++i) rpow_n *= rmax;
  const Scalar bound = Scalar(n + 1) * rpow_n;
  // A caller's exact zero differs from the value inside by rounding only: both evaluations err
  // by at most about 2 (degree + 1) eps scale.
  const Scalar zero_bound = Scalar(4 * (degree + 1)) * eps * bound;
  const detail::Tolerances<Scalar> final_tol{xtol,       ctol, xtol,   touch_tol,
                                             merge_dist, c,    degree, zero_bound};
  // The levels below report extrema within rounding noise of zero as roots too, without merging
  // anything: an extra split point costs nothing, while a missed sign change of p^(k+2) would
  // leave a piece of p^(k) that is not convex.
  const Scalar inner_touch = Scalar(64) * eps;
  const detail::Tolerances<Scalar> inner_tol{itol,      itol,    xtol, inner_touch,
                                             Scalar(0), nullptr, 0,    Scalar(0)};

  if (n == 1) {
    Scalar certainty[1];
    detail::RootSink<Scalar> sink{roots, certainty, 1, xtol, 0};
    const Scalar flo = final_tol.end_value(lo, eval_poly(p.data(), 1, lo));
    const Scalar fhi = final_tol.end_value(hi, eval_poly(p.data(), 1, hi));
    if (flo == Scalar(0)) sink.push(lo, sink.sure());
    if (detail::opposite(flo, fhi)) {
      Scalar r = -p[0] / p[1];
      r = r < lo ? lo : (r > hi ? hi : r);
      sink.push(r, sink.of_sign_change(flo, fhi));
    }
    if (fhi == Scalar(0)) sink.push(hi, sink.sure());
    return sink.count;
  }
  if (n == 2) return detail::quadratic_roots(p.data(), lo, hi, final_tol, roots);
  if constexpr (MaxDegree < 3) {
    return 0;  // n <= MaxDegree: handled above
  } else {
    // Derivative rows. Up to degree kFixedMax they are the derivatives themselves, all built up
    // front from p (directly, not from the previous row: no dependency chain through memory, and
    // one rounding per coefficient). Above, row r holds p^(r) / r!, whose coefficients are
    // binomial multiples of those of p and so grow like 2^n rather than n!, which would overflow
    // float by degree 35; and only a ring of six rows is kept, built when first needed, which is
    // what the levels in flight use: level k reads rows k..k+4, the next level k-2..k+2. Row
    // n + 1 is zero (the p'''' of a cubic level).
    constexpr int kSmall = MaxDegree < detail::kFixedMax ? MaxDegree : detail::kFixedMax;
    constexpr int kSlots = 6;
    const bool scaled = n > detail::kFixedMax;
    std::array<std::array<Scalar, kSmall + 1>, kSmall + 2> table;
    std::array<Scalar, kSmall + 2> table_sum;
    constexpr int kRing = MaxDegree > detail::kFixedMax ? kSlots : 1;
    std::array<std::array<Scalar, MaxDegree + 1>, kRing> ring;
    int slot_row[kSlots] = {-1, -1, -1, -1, -1, -1};
    Scalar slot_sum[kSlots];
    Scalar p_sum(0);
    for (int i = 0; i <= n; ++i) p_sum += abs(p[i]);
    if (!scaled) {
      for (int r = 1; r <= n; ++r) {
        Scalar sum(0);
        for (int i = 0; i <= n - r; ++i) {
          table[r][i] = p[i + r] * detail::falling<kSmall, Scalar>(i, r);
          sum += abs(table[r][i]);
        }
        table_sum[r] = sum;
      }
      table[n + 1][0] = Scalar(0);
      table_sum[n + 1] = Scalar(0);
    }
    auto ring_row = [&](int r) -> const Scalar* {
      const int s = r % kRing;
      if (slot_row[s] != r) {
        Scalar* q = ring[s].data();
        Scalar sum(0);
        // Constant-initialised where Scalar is a literal type (float, double).
        static const detail::BinomialRows<MaxDegree, Scalar> kBinomial{};
        const Scalar* binom = kBinomial.v[r];  // C(i + r, r)
        for (int i = 0; i <= n - r; ++i) {
          q[i] = p[i + r] * binom[i];
          sum += abs(q[i]);
        }
        if (r > n) q[0] = Scalar(0);
        slot_row[s] = r;
        slot_sum[s] = sum;
      }
      return ring[s].data();
    };
    auto row = [&](int r) -> const Scalar* {
      if (r == 0) return p.data();
      if constexpr (MaxDegree > detail::kFixedMax) {
        if (scaled) return ring_row(r);
      }
      return table[r].data();
    };
    auto row_sum = [&](int r) {
      if (r == 0) return p_sum;
      return scaled ? slot_sum[r % kRing] : table_sum[r];
    };
    // Factor turning row k + j into the j-th derivative of row k: (k + j)! / k! when scaled.
    auto unit = [&](int k, int j) {
      Scalar u(1);
      for (int i = 1; i <= j; ++i) u *= Scalar(k + i);
      return u;
    };

    // The levels solved are p^(k) for k = n-2 or n-1 (closed form), then every second one down to
    // p itself. Roots of one level live in one buffer while the next level writes the other; the
    // final level writes straight into the caller's array.
    std::array<Scalar, MaxDegree> buf_a, buf_b;
    Scalar* infl = buf_a.data();
    Scalar* next = buf_b.data();
    int k = (n % 2 == 0) ? n - 2 : n - 1;
    int m;
    if (k == n - 2) {
      m = detail::quadratic_roots(row(k), lo, hi, inner_tol, infl);
    } else {
      m = 0;
      const Scalar* q = row(k);
      const Scalar r = -q[0] / q[1];
      if (r >= lo && r <= hi) infl[m++] = r;
    }

    Scalar rpow(1);  // rmax^deg of the level
    for (int i = 0; i < n - k; ++i) rpow *= rmax;
    for (k -= 2; k >= 0; k -= 2) {
      const int deg = n - k;
      rpow *= rmax * rmax;
      const bool final_level = k == 0;
      Scalar* out = final_level ? roots : next;
      const Scalar* d4c = row(k + 4);
      const Scalar* d3c = row(k + 3);
      const Scalar* d2c = row(k + 2);
      const Scalar* dc = row(k + 1);
      const Scalar* c0 = row(k);
      detail::LevelArgs<Scalar> args{
          c0,
          dc,
          d2c,
          d3c,
          d4c,
          {Scalar(1), Scalar(1), Scalar(1), Scalar(1)},
          {Scalar(1), Scalar(1), Scalar(1), Scalar(1)},
          infl,
          m,
          lo,
          hi,
          final_level ? final_tol : inner_tol,
          final_level ? touch_tol * bound : inner_touch * rpow * row_sum(k),
          Scalar(0),
          out};
      if (scaled) {
        for (int j = 1; j <= 3; ++j) {
          args.dm[j] = unit(k, j);
          args.em[j] = unit(k + 1, j);
        }
      }
      // Evaluation error bound of p and p' on [lo, hi]: about 2 (deg + 1) eps times the scale.
      args.noise =
          Scalar(2 * (deg + 2)) * eps * rpow * (row_sum(k) + rmax * args.dm[1] * row_sum(k + 1));
      if constexpr (MaxDegree > detail::kFixedMax) {
        m = scaled ? detail::run_level<MaxDegree, true>(deg, args)
                   : detail::run_level<MaxDegree, false>(deg, args);
      } else {
        m = detail::run_level<MaxDegree, false>(deg, args);
      }
      Scalar* tmp = infl;
      infl = next;
      next = tmp;
    }
    return m;
  }
}

}  // namespace specpoly
