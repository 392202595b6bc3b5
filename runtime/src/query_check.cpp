#include "specpoly/query_check.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace specpoly {
namespace {

// Twice a triangle's area below this fraction of its longest edge squared is zero: collinear
// corners leave only rounding noise of about 1e-16 there (scene/meshes.py uses the same).
constexpr double kDegenerate = 1e-12;

bool finite(const Vec3<double>& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// The first bad value of q, as the message's field and complaint; k is the triangle or ratio.
struct Fault {
  enum Kind { kNone, kStart, kEnd, kTriangleValue, kNormal, kArea, kEta } kind = kNone;
  size_t k = 0;
  int corner = 0;
};

Fault find_fault(const Query& q) {
  if (!finite(q.start)) return {Fault::kStart};
  if (!finite(q.end)) return {Fault::kEnd};
  for (size_t k = 0; k < q.triangles.size(); ++k) {
    const Triangle& t = q.triangles[k];
    for (int c = 0; c < 3; ++c) {
      if (!finite(t.p[size_t(c)]) || !finite(t.n[size_t(c)])) return {Fault::kTriangleValue, k};
      if (!(dot(t.n[size_t(c)], t.n[size_t(c)]) > 0)) return {Fault::kNormal, k, c};
    }
    // Corners scaled by a power of two (exactly) to a largest component in [1, 2), so that the
    // test means the same at every scale: unscaled, the cross product's square overflowed at
    // 1e100 and let flat triangles through, and an edge between finite corners can overflow.
    double m = 0;
    for (const Vec3<double>& p : t.p)
      m = std::max({m, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
    if (!(m > 0)) return {Fault::kArea, k};
    // Between 2^-100 and 2^100 nothing below can overflow or underflow (the smallest edge that
    // is not rounding noise is 2^-152, its squares 2^-608), so scaling would give the same bits;
    // skipping it saves ldexp's nine library calls, 10% of an R tuple's batched solve.
    const int e = (m >= 0x1p-100 && m <= 0x1p100) ? 0 : -std::ilogb(m);
    auto scaled = [e](const Vec3<double>& p) {
      if (e == 0) return p;
      return Vec3<double>{std::ldexp(p.x, e), std::ldexp(p.y, e), std::ldexp(p.z, e)};
    };
    const Vec3<double> p0 = scaled(t.p[0]), e1 = scaled(t.p[1]) - p0, e2 = scaled(t.p[2]) - p0;
    const Vec3<double> e3 = e2 - e1;
    const double longest = std::max({dot(e1, e1), dot(e2, e2), dot(e3, e3)});
    if (!(length(cross(e1, e2)) > kDegenerate * longest)) return {Fault::kArea, k};
  }
  for (size_t k = 0; k < q.eta.size(); ++k)
    if (!std::isfinite(q.eta[k]) || !(q.eta[k] > 0)) return {Fault::kEta, k};
  return {};
}

}  // namespace

bool query_geometry_ok(const Query& q) { return find_fault(q).kind == Fault::kNone; }

void check_query_geometry(const Query& q, long row) {
  // Checked for every tuple of every batch: names are formatted only for a fault.
  const Fault f = find_fault(q);
  if (f.kind == Fault::kNone) return;
  const bool batch = row >= 0;
  const std::string index = batch ? std::to_string(row) : std::string();
  auto field = [&](const char* one, const char* many) {
    return batch ? std::string(many) + "[" + index + "]" : std::string(one);
  };
  auto item = [&](const char* name) {
    return std::string(name) + "[" + (batch ? index + ", " : std::string()) + std::to_string(f.k) +
           "]";
  };
  switch (f.kind) {
    case Fault::kStart:
      throw QueryError(field("start", "starts") + ": values must be finite");
    case Fault::kEnd:
      throw QueryError(field("end", "ends") + ": values must be finite");
    case Fault::kTriangleValue:
      throw QueryError(item("triangles") + ": values must be finite");
    case Fault::kNormal:
      throw QueryError(item("triangles") + ": zero normal at corner " + std::to_string(f.corner));
    case Fault::kArea:
      throw QueryError(item("triangles") + ": zero-area (degenerate) triangle");
    case Fault::kEta:
      throw QueryError(item("eta") + ": must be finite and > 0, got " + std::to_string(q.eta[f.k]));
    case Fault::kNone:
      break;
  }
}

}  // namespace specpoly
