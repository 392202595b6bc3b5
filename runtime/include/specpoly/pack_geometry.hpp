// A tuple's geometry as the generated kernels take it: translated to the first triangle's
// centroid, scaled to unit size, vertex normals normalised, index ratios oriented by the side the
// light arrives from, and the gauge axis. A template on the lane type, so that the scalar solver
// (S = double, Phases::pack) and the batched pack stage (S = a SIMD batch of doubles, one tuple
// per lane) compute the same inputs bit for bit.
#pragma once

#include "registry.hpp"
#include "specpoly/simd/lanes.hpp"
#include "specpoly/simd/vec3_lanes.hpp"
#include "specpoly/vec3.hpp"

namespace specpoly {

template <typename S>
struct PackInput {
  Vec3<S> start, end;
  const Vec3<S>* p;  // 3 per vertex, in chain order
  const Vec3<S>* n;  // 3 per vertex: the query's (unnormalised) vertex normals
  const S* eta;      // per vertex: index behind / index in front
  int length;
};

namespace pack_detail {

template <typename S>
S max(S a, S b) {
  return simd::Lanes<S>::max(a, b);
}

// Whether a triangle's vertex normals point the same way to rounding (flat shading). Squared
// lengths: this runs for every tuple, and the test needs no square root.
template <typename S>
typename simd::Lanes<S>::Mask parallel_normals(const Vec3<S>* n) {
  auto all = !(simd::Lanes<S>::none());
  for (int i = 0; i < 3; ++i) {
    const Vec3<S>& a = n[i];
    const Vec3<S>& b = n[(i + 1) % 3];
    const Vec3<S> c = cross(a, b);
    all = all && dot(a, b) > S(0) && !(dot(c, c) > S(1e-24) * dot(a, a) * dot(b, b));
    if (!simd::Lanes<S>::any(all)) break;  // the usual case: the first pair already differs
  }
  return all;
}

// An axis along the plane-of-incidence normal keeps the reflection constraint free of a shared
// factor; when start-end is parallel to the normal any axis perpendicular to it does.
template <typename S>
Vec3<S> gauge_axis(const Vec3<S>& s, const Vec3<S>& normal) {
  using L = simd::Lanes<S>;
  const Vec3<S> k = cross(normal, s);
  const S ls = length(s), ln = length(normal), lk = length(k);
  const S zero(0), one(1);
  return choose(
      lk > S(1e-3) * ls * ln, [&] { return k * (one / lk); },
      [&] {
        const Vec3<S> d = s * (one / ls);
        const auto x_free = L::abs(d.x) < S(0.57), y_free = L::abs(d.y) < S(0.57);
        const Vec3<S> helper =
            select(x_free, Vec3<S>{one, zero, zero},
                   select(y_free, Vec3<S>{zero, one, zero}, Vec3<S>{zero, zero, one}));
        return normalize(cross(d, helper));
      });
}

}  // namespace pack_detail

// Writes the kernels' inputs (the chain's kInputCount values) to in[] and the oriented index
// ratio of each vertex to eta_side[].
template <typename S>
void pack_geometry(const PackInput<S>& q, S* in, S* eta_side) {
  using L = simd::Lanes<S>;
  using pack_detail::max;
  const S zero(0), one(1);
  const Vec3<S>* p0 = q.p;
  const Vec3<S> center = (p0[0] + p0[1] + p0[2]) * (one / S(3));
  // Largest squared distances, then one square root (monotonic and correctly rounded: the same
  // value as the largest root).
  S extent2 = zero;
  for (int i = 0; i < 3 * q.length; ++i)
    extent2 = max(extent2, dot(q.p[i] - center, q.p[i] - center));
  const S extent = L::sqrt(extent2);
  const S scale = L::select(extent > zero, extent, one);
  const S inv = one / scale;
  int k = 0;
  auto put = [&](const Vec3<S>& v) {
    in[k++] = v.x;
    in[k++] = v.y;
    in[k++] = v.z;
  };
  put((q.start - center) * inv);
  put((q.end - center) * inv);
  for (int i = 0; i < q.length; ++i) {
    const Vec3<S>* p = q.p + 3 * i;
    const Vec3<S>* n = q.n + 3 * i;
    for (int c = 0; c < 3; ++c) put((p[c] - center) * inv);
    S longest2 = zero;
    for (int c = 0; c < 3; ++c) longest2 = max(longest2, dot(n[c], n[c]));
    const S nmax = L::sqrt(longest2);
    // Parallel vertex normals of different lengths interpolate to one direction scaled by a
    // linear factor that then divides both constraints, and det R(v) vanishes for every v (the
    // stability suite's flat class lost half its paths). The shading direction is the same with
    // equal normals, which is what the kernels get; validation keeps the query's own.
    const auto parallel = pack_detail::parallel_normals(n);
    const auto common = [&] { return normalize(n[0] + n[1] + n[2]); };
    const S inv_n = one / nmax;
    for (int c = 0; c < 3; ++c) put(choose(parallel, common, [&] { return n[c] * inv_n; }));
    // Light that arrives from behind sees the reciprocal ratio of indices. It arrives from the
    // start at the first vertex and from the previous triangle after.
    const Vec3<S> g = cross(p[1] - p[0], p[2] - p[0]);
    const Vec3<S> from = i == 0 ? q.start : (p[-3] + p[-2] + p[-1]) * (one / S(3));
    const auto front = dot(g, from - p[0]) >= zero;
    eta_side[i] = L::select(front, q.eta[i], one / q.eta[i]);
    S* scalars = in + 6 + i * generated::kVertexStride;
    scalars[generated::kScalarEta] = eta_side[i];
    scalars[generated::kScalarInvEta] = one / eta_side[i];
    scalars[generated::kScalarSigma] = L::select(front, S(-1), one);
    // The square-root approximant's inputs belong to refractions before the last vertex; the
    // bin coefficients are set per system by the solver.
    for (int s : {generated::kScalarMu, generated::kScalarSmu, generated::kScalarC0,
                  generated::kScalarC1, generated::kScalarD0, generated::kScalarD1})
      scalars[s] = one;
    if (i == 0 && q.length > 1) {
      // beta <= |x - start|^2 |n|^2, each bounded by its largest value at a corner (normalised).
      S dmax = zero, nmax2 = zero;
      for (int c = 0; c < 3; ++c) dmax = max(dmax, dot(p[c] - q.start, p[c] - q.start));
      for (int c = 0; c < 3; ++c) nmax2 = max(nmax2, dot(n[c], n[c]) / (nmax * nmax));
      const S mu = dmax * inv * inv * nmax2;
      scalars[generated::kScalarMu] = mu;
      scalars[generated::kScalarSmu] = L::sqrt(mu);
      const Vec3<S> mean = n[0] + n[1] + n[2];
      const Vec3<S> centroid = (p[0] + p[1] + p[2]) * (one / S(3));
      scalars[generated::kScalarSigma] =
          L::select(dot(centroid - q.start, mean) >= zero, one, S(-1));
    }
    k += generated::kVertexStride - 18;
  }
  const Vec3<S>* last_p = q.p + 3 * (q.length - 1);
  const Vec3<S>* last_n = q.n + 3 * (q.length - 1);
  Vec3<S> mean_normal{zero, zero, zero};
  for (int c = 0; c < 3; ++c) mean_normal = mean_normal + normalize(last_n[c]);
  const Vec3<S> ng = cross(last_p[1] - last_p[0], last_p[2] - last_p[0]);
  mean_normal = choose(
      length(mean_normal) < S(1e-6), [&] { return ng; }, [&] { return mean_normal; });
  put(pack_detail::gauge_axis(q.end - q.start, mean_normal));
}

}  // namespace specpoly
