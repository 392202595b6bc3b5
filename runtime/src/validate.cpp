#include "specpoly/validate.hpp"

#include <cmath>

namespace specpoly {

Vec3<double> surface_point(const Triangle& t, double u, double v) {
  return barycentric(t.p[0], t.p[1], t.p[2], u, v);
}

Vec3<double> surface_normal(const Triangle& t, double u, double v) {
  return barycentric(t.n[0], t.n[1], t.n[2], u, v);
}

bool inside_triangle(double u, double v, double tolerance) {
  return u >= -tolerance && v >= -tolerance && u + v <= 1 + tolerance;
}

Verdict check_vertex(char letter, const Vec3<double>& from, const Vec3<double>& x,
                     const Vec3<double>& to, const Triangle& t, double u, double v, double eta,
                     double law_tolerance) {
  Verdict verdict;
  const Vec3<double> in_vec = x - from, out_vec = to - x;
  const double lin = length(in_vec), lout = length(out_vec);
  Vec3<double> n = surface_normal(t, u, v);
  const double ln = length(n);
  if (!(lin > 0) || !(lout > 0) || !(ln > 0)) return verdict;
  const Vec3<double> d_in = in_vec * (1 / lin), d_out = out_vec * (1 / lout);
  n = n * (1 / ln);
  const Vec3<double> g = cross(t.p[1] - t.p[0], t.p[2] - t.p[0]);
  const double side_from = dot(g, from - x), side_to = dot(g, to - x);
  // Orient the shading normal towards the side the light arrives from.
  if (dot(n, d_in) > 0) n = -n;
  const double cos_in = -dot(n, d_in);
  Vec3<double> ideal;
  if (letter == 'R') {
    if (!(side_from * side_to > 0) || !(dot(n, d_out) > 0)) return verdict;
    ideal = d_in + n * (2 * cos_in);
  } else {
    if (!(side_from * side_to < 0) || !(dot(n, d_out) < 0)) return verdict;
    const double ratio = side_from > 0 ? 1 / eta : eta;  // index in / index out
    const double sin2_out = ratio * ratio * (1 - cos_in * cos_in);
    if (sin2_out > 1) return verdict;  // total internal reflection: no refracted path
    ideal = d_in * ratio + n * (ratio * cos_in - std::sqrt(1 - sin2_out));
  }
  verdict.residual = length(d_out - ideal);
  verdict.valid = verdict.residual <= law_tolerance;
  return verdict;
}

}  // namespace specpoly
