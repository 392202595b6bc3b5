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
  static void evaluate(const Rows<Scalar>& p, V u, V v, V& f, V& fu, V& fv, V& size) {
    p.evaluate_at(
        u, v, f, fu, fv, size, [](Scalar x) { return splat(x); }, [](V x) { return abs(x); });
  }

  // newton_polish of every seed, the lanes fed as a queue: a lane whose seed has stopped (or
  // taken its `steps` steps) writes it out and takes the next seed, whose first evaluation is
  // the same call as the other lanes' next one. Seeds differ widely in how many steps they take
  // (a b-seed far from any root wanders until its residual stops falling), and lanes that waited
  // for the slowest seed of their batch were idle most of the polish. Each seed's operations
  // are newton_polish's in its order, whichever lane takes it and whatever runs beside it.
  static void run(const Rows<Scalar>& a, const Rows<Scalar>& b, int steps, int count, Scalar* u,
                  Scalar* v, Scalar* f, Scalar* size, Scalar* g) {
    if (count <= 0) return;
    const V rounding = splat(Scalar(16) * std::numeric_limits<Scalar>::epsilon());
    const V infinity = splat(std::numeric_limits<Scalar>::infinity());
    int seed[kWidth];  // the lane's seed, or -1 once the queue is empty
    int next = 0;
    V uu, vv;
    for (int l = 0; l < kWidth; ++l) {
      seed[l] = next < count ? next++ : -1;
      uu[l] = u[seed[l] >= 0 ? seed[l] : count - 1];
      vv[l] = v[seed[l] >= 0 ? seed[l] : count - 1];
    }
    V f0, f1, s0, s1, au, av, bu, bv, last = infinity;
    I taken = I{};  // steps each lane's seed has taken
    evaluate(a, uu, vv, f0, au, av, s0);
    evaluate(b, uu, vv, f1, bu, bv, s1);
    for (;;) {
      // newton_polish's tests at step `taken`: a stopped lane keeps its last evaluation.
      I stop = (taken >= steps) | ((abs(f0) <= rounding * s0) & (abs(f1) <= rounding * s1));
      const V residual = abs(f0) / s0 + abs(f1) / s1;
      stop |= (taken >= 2) & ~(residual < splat(Scalar(0.75)) * last);
      last = residual;
      const V j = au * bv - av * bu;
      stop |= ~(abs(j) > 0);
      const V du = (f0 * bv - f1 * av) / j, dv = (f1 * au - f0 * bu) / j;
      stop |= ~(abs(du) < splat(Scalar(0.25))) | ~(abs(dv) < splat(Scalar(0.25)));
      bool busy = false;
      for (int l = 0; l < kWidth; ++l) {
        if (seed[l] < 0 || !stop[l]) {
          busy |= seed[l] >= 0;
          continue;
        }
        const int k = seed[l];
        u[k] = uu[l];
        v[k] = vv[l];
        f[2 * k] = f0[l], f[2 * k + 1] = f1[l];
        size[2 * k] = s0[l], size[2 * k + 1] = s1[l];
        g[4 * k] = au[l], g[4 * k + 1] = av[l], g[4 * k + 2] = bu[l], g[4 * k + 3] = bv[l];
        seed[l] = next < count ? next++ : -1;
        if (seed[l] < 0) continue;
        busy = true;
        uu[l] = u[seed[l]];
        vv[l] = v[seed[l]];
        last[l] = infinity[l];
        taken[l] = 0;
      }
      if (!busy) break;
      // The lanes that go on step; the lanes that took a new seed evaluate it where it is.
      uu = stop ? uu : uu - du;
      vv = stop ? vv : vv - dv;
      taken = stop ? taken : taken + 1;
      evaluate(a, uu, vv, f0, au, av, s0);
      evaluate(b, uu, vv, f1, bu, bv, s1);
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
