#include "specpoly/validate.hpp"

#include <cmath>
#include <utility>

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

void add_path(std::vector<Path>& paths, Path path, double same) {
  for (Path& p : paths) {
    if (std::abs(p.vertices[0].u - path.vertices[0].u) < same &&
        std::abs(p.vertices[0].v - path.vertices[0].v) < same) {
      if (path.residual < p.residual) p = std::move(path);
      return;
    }
  }
  paths.push_back(std::move(path));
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
  if (dot(n, d_in) > 0) n = -n;
  const Vec3<double> g = cross(t.p[1] - t.p[0], t.p[2] - t.p[0]);
  const double side_from = dot(g, from - x), side_to = dot(g, to - x);
  // Reflection stays on its side of the surface; refraction crosses it.
  if (letter == 'R') {
    if (!(side_from * side_to > 0) || !(dot(n, d_out) > 0)) return verdict;
  } else {
    if (!(side_from * side_to < 0) || !(dot(n, d_out) < 0)) return verdict;
  }
  Vec3<double> ideal;
  const double ratio = side_from > 0 ? 1 / eta : eta;  // as index_ratio, from the side at hand
  if (!specular_direction(letter, d_in, n, ratio, ideal)) return verdict;
  verdict.residual = length(d_out - ideal);
  verdict.valid = verdict.residual <= law_tolerance;
  return verdict;
}

}  // namespace specpoly
