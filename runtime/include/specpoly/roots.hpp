// Real roots of univariate polynomials on an interval by recursive derivative-based isolation
// (after C. Yuksel, "High-Performance Polynomial Root Finding for Graphics", HPG 2022).
//
// The roots of p' split [lo, hi] into pieces on which p is monotonic, so each piece holds at most
// one root and a sign change brackets it. The roots of p' are found the same way from p'', and so
// on down to a quadratic that is solved in closed form. Each bracketed root is polished by Newton
// steps that fall back to bisection, which keeps convergence guaranteed.
//
// Header-only, no heap, no exceptions. Math calls are unqualified (after `using std::...`) so that
// a user-defined Scalar can supply them through argument-dependent lookup.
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

namespace detail {

template <typename Scalar>
struct RootLimits {
  // Bisection alone needs about `digits` halvings from an O(1) bracket, so these caps leave room
  // for a few non-productive Newton steps while still bounding the work on pathological input.
  static constexpr int kMaxIter = std::numeric_limits<Scalar>::digits > 24 ? 64 : 40;
};

// Collects roots in ascending order. Dropping near-duplicates here is what turns a tangential
// root seen from both sides, or an exact zero at a piece boundary, into a single report. The
// capacity check keeps degenerate input from ever writing past the caller's buffer.
template <typename Scalar>
struct RootSink {
  Scalar* out;
  int cap;
  Scalar xtol;
  int count;

  void push(Scalar r) {
    if (count > 0 && r - out[count - 1] < xtol) return;
    if (count < cap) out[count++] = r;
  }
};

// sum |c_i| ax^i, with ax = |x|: the size of the terms that cancel in p(x), i.e. the scale of the
// rounding noise in a computed p(x).
template <typename Scalar>
inline Scalar eval_abs_poly(const Scalar* c, int degree, Scalar ax) {
  using std::abs;
  Scalar s = abs(c[degree]);
  for (int i = degree - 1; i >= 0; --i) s = s * ax + abs(c[i]);
  return s;
}

// A value indistinguishable from zero at a local extremum is a tangential root: flushing it to
// exactly zero makes the caller report the extremum itself and skip both neighboring pieces, so
// the root is not reported twice (once from each side) at noise-determined positions.
// `bound` >= scale anywhere in the interval lets the common case skip the extra Horner pass.
template <typename Scalar>
inline Scalar flush_touch(const Scalar* c, int degree, Scalar x, Scalar fx, Scalar touch,
                          Scalar bound) {
  using std::abs;
  const Scalar afx = abs(fx);
  if (afx <= touch * bound && afx <= touch * eval_abs_poly(c, degree, abs(x))) return Scalar(0);
  return fx;
}

// Root of p in (a, b) given f(a), f(b) of strictly opposite signs. Safeguarded Newton in the
// style of rtsafe: a step that leaves the bracket, or that is not at least halving the step of two
// iterations ago, is replaced by bisection, so the bracket keeps shrinking geometrically.
template <typename Scalar>
inline Scalar bracketed_root(const Scalar* c, int degree, Scalar a, Scalar b, Scalar fa,
                             Scalar fb, Scalar xtol) {
  using std::abs;
  const Scalar half(0.5);
  const bool rising = fa < Scalar(0);
  // The secant through the bracket ends is a much better start than the midpoint when p is
  // close to linear on the piece, which is the usual case once pieces are small.
  Scalar x = a - fa * (b - a) / (fb - fa);
  if (!(x > a && x < b)) x = half * (a + b);
  Scalar step_old = b - a;
  Scalar step = step_old;
  bool was_newton = false;
  for (int it = 0; it < RootLimits<Scalar>::kMaxIter; ++it) {
    Scalar f, df;
    eval_poly_deriv(c, degree, x, f, df);
    if (f == Scalar(0)) return x;
    if ((f < Scalar(0)) == rising) {
      a = x;
    } else {
      b = x;
    }
    const Scalar newton = f / df;
    const Scalar an = abs(newton);
    // Tested before the bracket check: a converged iterate usually sits on a bracket end, where
    // even a sub-ulp step would look like it leaves the bracket and trigger useless bisection.
    if (an <= xtol) return x - newton;
    Scalar xn = x - newton;
    // The negated comparison also catches df == 0 and NaN steps.
    if (!(xn > a && xn < b) || an * Scalar(2) > abs(step_old)) {
      xn = half * (a + b);
      if (b - a <= xtol) return xn;
      step_old = step;
      step = x - xn;
      was_newton = false;
    } else {
      // Quadratic convergence predicts the error after this step as |s_k|^3 / s_{k-1}^2; when
      // that is already below xtol the confirming evaluation can be skipped.
      if (was_newton && an * an * an <= xtol * step * step) return xn;
      step_old = step;
      step = newton;
      was_newton = true;
    }
    x = xn;
  }
  return x;
}

// Closed-form roots of q0 + q1 x + q2 x^2 (q2 != 0) in [lo, hi].
template <typename Scalar>
inline int quadratic_roots(const Scalar* q, Scalar lo, Scalar hi, Scalar xtol, Scalar touch,
                           Scalar* out, int cap) {
  using std::abs;
  using std::sqrt;
  RootSink<Scalar> sink{out, cap, xtol, 0};
  const Scalar flo = eval_poly(q, 2, lo);
  const Scalar fhi = eval_poly(q, 2, hi);
  if (flo == Scalar(0)) sink.push(lo);
  const Scalar xv = -q[1] / (Scalar(2) * q[2]);
  bool touched = false;
  if (xv >= lo && xv <= hi) {
    // Same tangency rule as the higher levels; it also merges two roots too close to resolve.
    const Scalar fv = eval_poly(q, 2, xv);
    touched = abs(fv) <= touch * eval_abs_poly(q, 2, abs(xv));
    if (touched) sink.push(xv);
  }
  if (!touched) {
    const Scalar disc = q[1] * q[1] - Scalar(4) * q[2] * q[0];
    if (disc > Scalar(0)) {
      // Adding same-signed terms avoids the cancellation of the textbook formula.
      const Scalar s = sqrt(disc);
      const Scalar t = Scalar(-0.5) * (q[1] < Scalar(0) ? q[1] - s : q[1] + s);
      Scalar r0 = t / q[2];
      Scalar r1 = q[0] / t;
      if (r1 < r0) {
        const Scalar tmp = r0;
        r0 = r1;
        r1 = tmp;
      }
      if (r0 >= lo && r0 <= hi) sink.push(r0);
      if (r1 >= lo && r1 <= hi) sink.push(r1);
    }
  }
  if (fhi == Scalar(0)) sink.push(hi);
  return sink.count;
}

// Roots in [lo, hi] of p (degree >= 3) given crit[0..m), the ascending roots of p' in [lo, hi].
template <typename Scalar>
inline int level_roots(const Scalar* c, int degree, const Scalar* crit, int m, Scalar lo,
                       Scalar hi, Scalar xtol, Scalar touch, Scalar touch_bound, Scalar* out,
                       int cap) {
  RootSink<Scalar> sink{out, cap, xtol, 0};
  Scalar xa = lo;
  Scalar fa = eval_poly(c, degree, lo);
  if (fa == Scalar(0)) sink.push(lo);
  for (int j = 0; j <= m; ++j) {
    Scalar xb, fb;
    if (j < m) {
      xb = crit[j];
      fb = flush_touch(c, degree, xb, eval_poly(c, degree, xb), touch, touch_bound);
    } else {
      xb = hi;
      fb = eval_poly(c, degree, hi);
    }
    // A zero endpoint is already reported and, p being monotonic on the piece, is its only root.
    if (fa != Scalar(0) && fb != Scalar(0) && ((fa < Scalar(0)) != (fb < Scalar(0)))) {
      sink.push(bracketed_root(c, degree, xa, xb, fa, fb, xtol));
    }
    if (fb == Scalar(0)) sink.push(xb);
    xa = xb;
    fa = fb;
  }
  return sink.count;
}

}  // namespace detail

// Writes every real root of p(x) = c[0] + ... + c[degree] x^degree in [lo, hi] to roots[] in
// ascending order and returns how many; roots[] needs room for `degree` entries.
// A root is reported where p changes sign, where p is exactly zero at lo or hi, and at a local
// extremum x* in [lo, hi] with |p(x*)| <= touch_tol * sum |c_i| |x*|^i (tangential roots).
// Roots closer than xtol are reported once. Leading coefficients below 8 eps max|c_i| are
// dropped. Returns 0 for the zero polynomial, for non-finite coefficients or bounds that are NaN,
// and when the effective degree exceeds MaxDegree. Infinite bounds are clipped to the Cauchy
// root bound. xtol <= 0 selects 4 eps max(1, |lo|, |hi|); touch_tol < 0 selects 64 eps.
template <int MaxDegree, typename Scalar>
int find_roots(const Scalar* c, int degree, Scalar lo, Scalar hi, Scalar* roots,
               Scalar xtol = Scalar(0), Scalar touch_tol = Scalar(-1)) {
  static_assert(MaxDegree >= 1, "MaxDegree must be at least 1");
  using std::abs;
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  const Scalar big = std::numeric_limits<Scalar>::max();
  if (degree < 0 || !(lo <= hi)) return 0;

  Scalar cmax(0);
  for (int i = 0; i <= degree; ++i) {
    const Scalar a = abs(c[i]);
    if (!(a <= big)) return 0;  // NaN or Inf would otherwise poison every comparison below
    if (a > cmax) cmax = a;
  }
  if (!(cmax > Scalar(0))) return 0;
  int n = degree;
  // A leading coefficient at rounding-noise level would create spurious huge roots and make the
  // derivative chain ill-conditioned; its contribution on a bounded interval is noise anyway.
  const Scalar trim = Scalar(8) * eps * cmax;
  while (n > 0 && abs(c[n]) < trim) --n;
  if (n == 0 || n > MaxDegree) return 0;

  // d[k] holds the k-th derivative of p / max|c|. Normalizing keeps float evaluations away from
  // overflow and underflow whatever the caller's units; roots are unchanged by the scaling.
  std::array<std::array<Scalar, MaxDegree + 1>, MaxDegree + 1> d;
  {
    const Scalar inv = Scalar(1) / cmax;
    if (inv <= big) {
      for (int i = 0; i <= n; ++i) d[0][i] = c[i] * inv;
    } else {
      for (int i = 0; i <= n; ++i) d[0][i] = c[i] / cmax;
    }
  }

  if (!(abs(lo) <= big) || !(abs(hi) <= big)) {
    Scalar b(0);
    for (int i = 0; i < n; ++i) {
      const Scalar a = abs(d[0][i]);
      if (a > b) b = a;
    }
    b = Scalar(1) + b / abs(d[0][n]);
    if (lo < -b) lo = -b;
    if (hi > b) hi = b;
    if (!(lo <= hi)) return 0;
  }

  Scalar rmax(1);
  if (abs(lo) > rmax) rmax = abs(lo);
  if (abs(hi) > rmax) rmax = abs(hi);
  if (!(xtol > Scalar(0))) xtol = Scalar(4) * eps * rmax;
  if (!(touch_tol >= Scalar(0))) touch_tol = Scalar(64) * eps;

  if (n == 1) {
    detail::RootSink<Scalar> sink{roots, 1, xtol, 0};
    const Scalar r = -d[0][0] / d[0][1];
    if (eval_poly(d[0].data(), 1, lo) == Scalar(0)) sink.push(lo);
    if (r >= lo && r <= hi) sink.push(r);
    if (eval_poly(d[0].data(), 1, hi) == Scalar(0)) sink.push(hi);
    return sink.count;
  }

  for (int k = 1; k <= n - 2; ++k) {
    for (int i = 0; i <= n - k; ++i) d[k][i] = d[k - 1][i + 1] * Scalar(i + 1);
  }

  // Critical points of the current level live in one buffer while the next level's roots are
  // written to the other; the final level writes straight into the caller's array.
  std::array<Scalar, MaxDegree> buf_a, buf_b;
  Scalar* crit = buf_a.data();
  Scalar* next = buf_b.data();
  int m = detail::quadratic_roots(d[n - 2].data(), lo, hi, xtol, touch_tol, n == 2 ? roots : crit,
                                  2);
  if (n == 2) return m;

  // rmax^deg times sum |c_i| bounds the tangency scale on [lo, hi] for the cheap pre-test.
  Scalar rpow = rmax * rmax;
  for (int k = n - 3; k >= 0; --k) {
    const int deg = n - k;
    rpow *= rmax;
    Scalar sum_abs(0);
    for (int i = 0; i <= deg; ++i) sum_abs += abs(d[k][i]);
    Scalar* out = k == 0 ? roots : next;
    m = detail::level_roots(d[k].data(), deg, crit, m, lo, hi, xtol, touch_tol, sum_abs * rpow,
                            out, deg);
    Scalar* tmp = crit;
    crit = next;
    next = tmp;
  }
  return m;
}

}  // namespace specpoly
