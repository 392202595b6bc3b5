#include "specpoly/forward_trace.hpp"

#include <cmath>

namespace specpoly {
namespace {

// Mismatch of the last vertex's outgoing direction, in a frame perpendicular to it.
bool mismatch(const Query& q, double u, double v, double r[2]) {
  thread_local std::vector<PathVertex> path;  // reused: this runs five times per polish step
  if (!trace_chain(q, u, v, path)) return false;
  const size_t k = path.size();
  const Vec3<double> from = k > 1 ? path[k - 2].position : q.start;
  const Vec3<double>& x = path[k - 1].position;
  const Triangle& t = q.triangles[k - 1];
  const Vec3<double> d_in = normalize(x - from), d_out = normalize(q.end - x);
  Vec3<double> ideal;
  const double ratio = index_ratio(t, from, x, q.eta[k - 1]);
  if (!specular_direction(q.chain[k - 1], d_in,
                          normalize(surface_normal(t, path[k - 1].u, path[k - 1].v)), ratio, ideal))
    return false;
  const Vec3<double> helper =
      std::abs(d_out.x) < 0.6 ? Vec3<double>{1, 0, 0} : Vec3<double>{0, 1, 0};
  const Vec3<double> e1 = normalize(cross(d_out, helper)), e2 = cross(d_out, e1);
  const Vec3<double> diff = ideal - d_out;
  r[0] = dot(diff, e1);
  r[1] = dot(diff, e2);
  return true;
}

}  // namespace

bool trace_chain(const Query& q, double u, double v, std::vector<PathVertex>& out) {
  out.clear();
  Vec3<double> from = q.start;
  for (size_t i = 0; i < q.triangles.size(); ++i) {
    const Triangle& t = q.triangles[i];
    const Vec3<double> x = surface_point(t, u, v);
    out.push_back({x, u, v});
    if (i + 1 == q.triangles.size()) break;
    Vec3<double> w;
    const Vec3<double> d_in = normalize(x - from);
    if (!specular_direction(q.chain[i], d_in, normalize(surface_normal(t, u, v)),
                            index_ratio(t, from, x, q.eta[i]), w))
      return false;
    // Cramer's rule for x + s w = P0 + u' e1 + v' e2 on the next triangle's plane.
    const Triangle& next = q.triangles[i + 1];
    const Vec3<double> e1 = next.p[1] - next.p[0], e2 = next.p[2] - next.p[0];
    const Vec3<double> rhs = x - next.p[0];
    const double det = dot(e1, cross(e2, -w));
    if (!(std::abs(det) > 0)) return false;
    const double s = dot(e1, cross(e2, rhs)) / det;
    if (!(s > 0)) return false;
    u = dot(rhs, cross(e2, -w)) / det;
    v = dot(e1, cross(rhs, -w)) / det;
    from = x;
  }
  return true;
}

Verdict check_chain(const Query& q, const std::vector<PathVertex>& path, double inside_tolerance,
                    double law_tolerance) {
  Verdict verdict{true, 0};
  for (size_t i = 0; i < path.size(); ++i) {
    if (!inside_triangle(path[i].u, path[i].v, inside_tolerance)) return Verdict{};
    const Vec3<double> from = i ? path[i - 1].position : q.start;
    const Vec3<double> to = i + 1 < path.size() ? path[i + 1].position : q.end;
    const Verdict at = check_vertex(q.chain[i], from, path[i].position, to, q.triangles[i],
                                    path[i].u, path[i].v, q.eta[i], law_tolerance);
    if (!at.valid) return Verdict{};
    verdict.residual = std::max(verdict.residual, at.residual);
  }
  return verdict;
}

bool chain_jacobian(const Query& q, double u, double v, double r[2], double j[2][2]) {
  const double h = 1e-7;
  double a[2], b[2];
  if (!mismatch(q, u, v, r)) return false;
  if (!mismatch(q, u + h, v, a) || !mismatch(q, u - h, v, b)) return false;
  j[0][0] = (a[0] - b[0]) / (2 * h), j[1][0] = (a[1] - b[1]) / (2 * h);
  if (!mismatch(q, u, v + h, a) || !mismatch(q, u, v - h, b)) return false;
  j[0][1] = (a[0] - b[0]) / (2 * h), j[1][1] = (a[1] - b[1]) / (2 * h);
  return true;
}

bool polish_chain(const Query& q, double& u, double& v, int steps) {
  // Forward differences: two traces per Jacobian instead of four. Their O(h) error only slows
  // Newton to a linear rate of about h, which still reaches the rounding level from the seeds'
  // 1e-8 in one step or two.
  const double h = 1e-8;
  for (int step = 0; step < steps; ++step) {
    double r[2], j[2][2], a[2], b[2];
    if (!mismatch(q, u, v, r)) return false;
    if (std::abs(r[0]) + std::abs(r[1]) < 1e-15) return true;
    if (!mismatch(q, u + h, v, a) || !mismatch(q, u, v + h, b)) return false;
    j[0][0] = (a[0] - r[0]) / h, j[1][0] = (a[1] - r[1]) / h;
    j[0][1] = (b[0] - r[0]) / h, j[1][1] = (b[1] - r[1]) / h;
    const double det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
    if (!(std::abs(det) > 0)) return true;
    const double du = (r[0] * j[1][1] - j[0][1] * r[1]) / det;
    const double dv = (j[0][0] * r[1] - r[0] * j[1][0]) / det;
    if (!(std::abs(du) < 0.1 && std::abs(dv) < 0.1)) return true;
    u -= du;
    v -= dv;
    // A step at the rounding level of the barycentrics: the next one cannot do better.
    if (std::abs(du) + std::abs(dv) < 1e-14) return true;
  }
  return true;
}

}  // namespace specpoly
