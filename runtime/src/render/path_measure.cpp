#include "specpoly/render/path_measure.hpp"

#include <cmath>

#include "specpoly/render/embree_scene.hpp"
#include "specpoly/render/fresnel.hpp"

namespace specpoly::render {

namespace {

// Ray-plane intersection; false when the ray runs parallel or the plane is behind.
bool hit_plane(const Vec& origin, const Vec& dir, const Vec& point, const Vec& normal, Vec* out) {
  const double denominator = dot(dir, normal);
  if (denominator == 0) return false;
  const double t = dot(point - origin, normal) / denominator;
  if (!(t > 0)) return false;
  *out = origin + dir * t;
  return true;
}

// The trace from the light through x1 = barycentric (u, v) on the first triangle onto the plane.
bool trace(const Scene& scene, const Vec& light, const SpecularPath& path, double u, double v,
           const Vec& plane_point, const Vec& plane_normal, Vec* landing) {
  const int k = static_cast<int>(path.triangles.size());
  const auto& first = scene.triangles[path.triangles[0]];
  Vec x = barycentric(scene.positions[first[0]], scene.positions[first[1]],
                      scene.positions[first[2]], u, v);
  Vec d = normalize(x - light);
  for (int i = 0; i < k; ++i) {
    const int t = path.triangles[i];
    const double eta = path.letters[i] == 'T' ? index_ratio(scene, t) : 1.0;
    if (!scatter(path.letters[i], d, shading_normal(scene, t, u, v), eta, &d)) return false;
    if (i + 1 == k) return hit_plane(x, d, plane_point, plane_normal, landing);
    const int next = path.triangles[i + 1];
    const auto& tri = scene.triangles[next];
    const Vec& p0 = scene.positions[tri[0]];
    const Vec n = cross(scene.positions[tri[1]] - p0, scene.positions[tri[2]] - p0);
    if (!hit_plane(x, d, p0, n, &x)) return false;
    barycentrics(scene, next, x, &u, &v);
  }
  return false;
}

}  // namespace

double index_ratio(const Scene& scene, int triangle) {
  const Material& m = scene.materials[scene.material_of[triangle]];
  return m.int_ior / m.ext_ior;
}

bool scatter(char letter, const Vec& d, const Vec& n, double eta, Vec* out) {
  const double c = dot(d, n);
  if (letter == 'R') {
    *out = d - n * (2 * c);
    return true;
  }
  // From the front (against n) light enters the inside: relative index ext/int = 1/eta.
  const double relative = c < 0 ? 1.0 / eta : eta;
  const Vec facing = c < 0 ? n : -n;
  const double cos_i = std::abs(c);
  const double k = 1 - relative * relative * (1 - cos_i * cos_i);
  if (k < 0) return false;
  *out = normalize(d * relative + facing * (relative * cos_i - std::sqrt(k)));
  return true;
}

bool path_throughput(const Scene& scene, const Vec& light, const SpecularPath& path, const Vec& end,
                     Vec* throughput) {
  Vec total{1, 1, 1};
  const int k = static_cast<int>(path.vertices.size());
  for (int i = 0; i < k; ++i) {
    const Vec& x = path.vertices[i];
    const Vec previous = i == 0 ? light : path.vertices[i - 1];
    const Vec next = i + 1 == k ? end : path.vertices[i + 1];
    const int t = path.triangles[i];
    const Vec ng = geometric_normal(scene, t);
    const Vec to_previous = normalize(previous - x), to_next = normalize(next - x);
    const double side_in = dot(to_previous, ng), side_out = dot(to_next, ng);
    const bool crosses = side_in * side_out < 0;
    if (crosses != (path.letters[i] == 'T')) return false;
    const Vec ns = shading_normal(scene, t, path.u[i], path.v[i]);
    const double cos_i = std::abs(dot(to_previous, ns));
    const Material& m = scene.materials[scene.material_of[t]];
    Vec factor;
    if (m.kind == MaterialKind::kDielectric) {
      const double f = dielectric_reflectance(m, cos_i, side_in > 0);
      factor = m.specular * (path.letters[i] == 'T' ? 1 - f : f);
    } else {
      factor = conductor_reflectance(m, cos_i);
    }
    for (int c = 0; c < 3; ++c) total[c] *= factor[c];
  }
  *throughput = total;
  return true;
}

double flux_density(const Scene& scene, const Vec& light, const SpecularPath& path,
                    const Vec& plane_point, const Vec& plane_normal) {
  // Central differences in the first vertex's barycentrics: the step balances truncation
  // (h^2) against rounding (eps / h) for coordinates normalised to the triangle.
  constexpr double h = 2e-5;
  const double u = path.u[0], v = path.v[0];
  Vec pu, mu, pv, mv;
  if (!trace(scene, light, path, u + h, v, plane_point, plane_normal, &pu) ||
      !trace(scene, light, path, u - h, v, plane_point, plane_normal, &mu) ||
      !trace(scene, light, path, u, v + h, plane_point, plane_normal, &pv) ||
      !trace(scene, light, path, u, v - h, plane_point, plane_normal, &mv))
    return 0;
  const Vec dy_du = (pu - mu) * (0.5 / h), dy_dv = (pv - mv) * (0.5 / h);
  const double landing_area = length(cross(dy_du, dy_dv));
  const auto& tri = scene.triangles[path.triangles[0]];
  const Vec& p0 = scene.positions[tri[0]];
  const Vec e = cross(scene.positions[tri[1]] - p0, scene.positions[tri[2]] - p0);
  const Vec to_vertex = path.vertices[0] - light;
  const double r2 = dot(to_vertex, to_vertex);
  // d omega = |cos| dA1 / r^2 with dA1 = |e1 x e2| du dv.
  const double source = std::abs(dot(to_vertex, e)) / std::sqrt(r2) / r2;
  if (!(landing_area > 0)) return 0;
  return source / landing_area;
}

}  // namespace specpoly::render
