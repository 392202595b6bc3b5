#include "specpoly/validate.hpp"

#include <cmath>
#include <utility>

#include "specpoly/vertex_law.hpp"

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

double index_ratio(const Triangle& t, const Vec3<double>& from, const Vec3<double>& x, double eta) {
  const Vec3<double> g = cross(t.p[1] - t.p[0], t.p[2] - t.p[0]);
  return dot(g, from - x) > 0 ? 1 / eta : eta;
}

bool specular_direction(char letter, const Vec3<double>& d_in, Vec3<double> n, double ratio,
                        Vec3<double>& out) {
  // Orient the shading normal towards the side the light arrives from.
  if (dot(n, d_in) > 0) n = -n;
  const double cos_in = -dot(n, d_in);
  if (letter == 'R') {
    out = d_in + n * (2 * cos_in);
    return true;
  }
  const double sin2_out = ratio * ratio * (1 - cos_in * cos_in);
  if (sin2_out > 1) return false;  // total internal reflection: no refracted path
  out = d_in * ratio + n * (ratio * cos_in - std::sqrt(1 - sin2_out));
  return true;
}

Verdict check_vertex(char letter, const Vec3<double>& from, const Vec3<double>& x,
                     const Vec3<double>& to, const Triangle& t, double u, double v, double eta,
                     double law_tolerance) {
  const LawCheck<double> law = check_law(letter == 'T', from, x, to, t.p[0], t.p[1], t.p[2],
                                         surface_normal(t, u, v), eta, law_tolerance);
  return Verdict{law.valid, law.valid ? law.residual : 0.0};
}

}  // namespace specpoly
