#include "specpoly/seed_lanes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vector_lanes.hpp"

namespace specpoly {
namespace {

template <typename Scalar, int kBytes>
struct SeedLanes {
  using V = typename vector_lanes::Lanes<Scalar, kBytes>::V;
  using I = typename vector_lanes::Lanes<Scalar, kBytes>::I;
  static constexpr int kWidth = vector_lanes::Lanes<Scalar, kBytes>::kWidth;

  static V splat(Scalar x) { return V{} + x; }
  // std::abs lane by lane: the sign bit cleared (x < 0 ? -x : x would keep -0).
  static V abs(V x) {
    vector_lanes::Lanes<Scalar, kBytes>::clear_sign(x);
    return x;
  }
  static bool all(I m) {
    for (int l = 0; l < kWidth; ++l)
      if (!m[l]) return false;
    return true;
  }

  static void evaluate(const Rows<Scalar>& p, V u, V v, V& f, V& fu, V& fv, V& size) {
    p.evaluate_at(
        u, v, f, fu, fv, size, [](Scalar x) { return splat(x); }, [](V x) { return abs(x); });
  }

  // newton_polish in every lane: a lane that stops keeps the values of its last evaluation.
  static void polish(const Rows<Scalar>& a, const Rows<Scalar>& b, int steps, V& u, V& v, V& f0,
                     V& f1, V& s0, V& s1, V& au, V& av, V& bu, V& bv) {
    const V rounding = splat(Scalar(16) * std::numeric_limits<Scalar>::epsilon());
    evaluate(a, u, v, f0, au, av, s0);
    evaluate(b, u, v, f1, bu, bv, s1);
    V last = splat(std::numeric_limits<Scalar>::infinity());
    I stopped = I{};
    for (int step = 0; step < steps; ++step) {
      I stop = (abs(f0) <= rounding * s0) & (abs(f1) <= rounding * s1);
      const V residual = abs(f0) / s0 + abs(f1) / s1;
      if (step >= 2) stop |= ~(residual < splat(Scalar(0.75)) * last);
      last = (stopped | stop) ? last : residual;
      const V j = au * bv - av * bu;
      stop |= ~(abs(j) > 0);
      const V du = (f0 * bv - f1 * av) / j, dv = (f1 * au - f0 * bu) / j;
      stop |= ~(abs(du) < splat(Scalar(0.25))) | ~(abs(dv) < splat(Scalar(0.25)));
      stopped |= stop;
      if (all(stopped)) break;
      u = stopped ? u : u - du;
      v = stopped ? v : v - dv;
      V nf0, nf1, ns0, ns1, nau, nav, nbu, nbv;
      evaluate(a, u, v, nf0, nau, nav, ns0);
      evaluate(b, u, v, nf1, nbu, nbv, ns1);
      f0 = stopped ? f0 : nf0, f1 = stopped ? f1 : nf1;
      s0 = stopped ? s0 : ns0, s1 = stopped ? s1 : ns1;
      au = stopped ? au : nau, av = stopped ? av : nav;
      bu = stopped ? bu : nbu, bv = stopped ? bv : nbv;
    }
  }

  static void run(const Rows<Scalar>& a, const Rows<Scalar>& b, int steps, int count, Scalar* u,
                  Scalar* v, Scalar* f, Scalar* size, Scalar* g) {
    for (int start = 0; start < count; start += kWidth) {
      // Lanes past the last seed repeat it: valid data whose answers are dropped.
      V uu, vv;
      for (int l = 0; l < kWidth; ++l) {
        const int k = std::min(start + l, count - 1);
        uu[l] = u[k];
        vv[l] = v[k];
      }
      V f0, f1, s0, s1, au, av, bu, bv;
      polish(a, b, steps, uu, vv, f0, f1, s0, s1, au, av, bu, bv);
      for (int l = 0; l < kWidth && start + l < count; ++l) {
        const int k = start + l;
        u[k] = uu[l];
        v[k] = vv[l];
        f[2 * k] = f0[l], f[2 * k + 1] = f1[l];
        size[2 * k] = s0[l], size[2 * k + 1] = s1[l];
        g[4 * k] = au[l], g[4 * k + 1] = av[l], g[4 * k + 2] = bu[l], g[4 * k + 3] = bv[l];
      }
    }
  }
};

template <typename Scalar>
struct Seeds {
  template <int kBytes>
  static void run(const Rows<Scalar>* a, const Rows<Scalar>* b, int steps, int count, Scalar* u,
                  Scalar* v, Scalar* f, Scalar* size, Scalar* g) {
    SeedLanes<Scalar, kBytes>::run(*a, *b, steps, count, u, v, f, size, g);
  }
};

}  // namespace

void polish_seeds(const Rows<double>& a, const Rows<double>& b, int steps, int count, double* u,
                  double* v, double* f, double* size, double* g, int vector_bytes) {
  vector_lanes::dispatch<Seeds<double>>(vector_bytes, &a, &b, steps, count, u, v, f, size, g);
}
void polish_seeds(const Rows<float>& a, const Rows<float>& b, int steps, int count, float* u,
                  float* v, float* f, float* size, float* g, int vector_bytes) {
  vector_lanes::dispatch<Seeds<float>>(vector_bytes, &a, &b, steps, count, u, v, f, size, g);
}

}  // namespace specpoly
