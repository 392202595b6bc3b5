// The law at one specular vertex, checked on the query's own geometry in double precision: the
// independent physical check of every returned path. A template on the lane type, so that the
// scalar validation (check_vertex, S = double) and the batched candidate stage (S = a SIMD batch
// of doubles) run the same operations in the same order and reach the same verdicts.
#pragma once

#include "specpoly/simd/lanes.hpp"
#include "specpoly/simd/vec3_lanes.hpp"
#include "specpoly/vec3.hpp"

namespace specpoly {

template <typename S>
struct LawCheck {
  typename simd::Lanes<S>::Mask valid;
  S residual;  // |outgoing unit direction - ideal specular direction|, where valid
};

// Light from `from` meets the triangle (p0, p1, p2) at x with interpolated shading normal
// `normal` and leaves towards `to`, by reflection (refract false) or by refraction with
// eta = index behind / index in front.
template <typename S>
LawCheck<S> check_law(bool refract, const Vec3<S>& from, const Vec3<S>& x, const Vec3<S>& to,
                      const Vec3<S>& p0, const Vec3<S>& p1, const Vec3<S>& p2,
                      const Vec3<S>& normal, S eta, S law_tolerance) {
  using L = simd::Lanes<S>;
  using std::sqrt;
  const S zero(0), one(1);
  const Vec3<S> in_vec = x - from, out_vec = to - x;
  const S lin = length(in_vec), lout = length(out_vec), ln = length(normal);
  auto ok = lin > zero && lout > zero && ln > zero;
  const Vec3<S> d_in = in_vec * (one / lin), d_out = out_vec * (one / lout);
  Vec3<S> n = normal * (one / ln);
  // Orient the shading normal towards the side the light arrives from.
  n = select(dot(n, d_in) > zero, -n, n);
  const Vec3<S> g = cross(p1 - p0, p2 - p0);
  const S side_from = dot(g, from - x), side_to = dot(g, to - x);
  const S sides = side_from * side_to, facing = dot(n, d_out);
  // Reflection stays on its side of the surface; refraction crosses it.
  ok = ok && (refract ? (sides < zero && facing < zero) : (sides > zero && facing > zero));
  const S ratio = L::select(side_from > zero, one / eta, eta);  // index in / index out
  const S cos_in = -dot(n, d_in);
  Vec3<S> ideal;
  if (refract) {
    const S sin2_out = ratio * ratio * (one - cos_in * cos_in);
    ok = ok && !(sin2_out > one);  // total internal reflection: no refracted path
    ideal = d_in * ratio + n * (ratio * cos_in - sqrt(L::select(ok, one - sin2_out, zero)));
  } else {
    ideal = d_in + n * (S(2) * cos_in);
  }
  const S residual = length(d_out - ideal);
  return {ok && residual <= law_tolerance, residual};
}

}  // namespace specpoly
