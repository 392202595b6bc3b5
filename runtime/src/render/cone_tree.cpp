#include "specpoly/render/cone_tree.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <stdexcept>

namespace specpoly::render {

namespace {

using Node = ConeTree::Node;
using Leaf = ConeTree::Leaf;
using NormalCone = ConeTree::Cone;

constexpr double kPi = 3.14159265358979323846;
constexpr int kMaxChain = 16;      // longest chain tuples() takes
constexpr int kSingleStack = 160;  // a median-split tree of n leaves is ceil(log2 n) deep
constexpr int kPendingLeaves = 32;
constexpr double kSideMargin = 1e-7;   // on sines: a cap is strictly on one side beyond this
constexpr double kPlaneMargin = 1e-9;  // relative: a point is off a plane beyond this

double l1(const Vec& v) { return std::abs(v.x) + std::abs(v.y) + std::abs(v.z); }

// ---------------------------------------------------------------------------------------------
// Scalar tests (leaves, the root, tuples of nodes)

// A cap of unit vectors: axis and cos / sin of a half-angle of at most 90 degrees; {0, 1} stands
// for anything (the whole sphere). It lies in the ball B(cos axis, sin).
struct Cap {
  Vec axis{0, 0, 0};
  double cos = 0, sin = 1;
};

Cap negated(Cap c) {
  c.axis = -c.axis;
  return c;
}

// Directions of the points of the ball B(v, r) (anything if it holds the origin).
inline Cap cap_of_ball(const Vec& v, double r) {
  const double d2 = dot(v, v);
  const double inv = 1 / std::sqrt(std::max(d2, 1e-300));
  Cap c;
  c.axis = v * inv;
  c.cos = std::sqrt(std::max(d2 - r * r, 0.0)) * inv;
  c.sin = std::min(r * inv, 1.0);
  return c;
}

// Directions of the points of the convex hull of w[0..M): inside the cap about the mean unit
// vector through the farthest one, when that is narrower than 90 degrees (a convex cone then).
template <int M>
inline Cap cap_of_hull(const Vec* w) {
  Cap c;
  Vec u[M];
  Vec s{0, 0, 0};
  for (int i = 0; i < M; ++i) {
    const double l2 = dot(w[i], w[i]);
    if (!(l2 > 0)) return c;
    u[i] = w[i] * (1 / std::sqrt(l2));
    s = s + u[i];
  }
  const double s2 = dot(s, s);
  if (!(s2 > 0)) return c;
  const Vec axis = s * (1 / std::sqrt(s2));
  double m = 1;
  for (int i = 0; i < M; ++i) m = std::min(m, dot(axis, u[i]));
  if (!(m > 1e-12)) return c;
  c.axis = axis;
  c.cos = m;
  c.sin = std::sqrt(std::max(0.0, 1 - m * m));
  return c;
}

// +1: every direction of the cap is strictly in front of every normal of the cone (angle between
// the axes + both half-angles below 90 degrees); -1: strictly behind; 0: cannot tell.
inline int cap_side(const Cap& x, const NormalCone& n) {
  const double cos_sum = x.cos * n.cos - x.sin * n.sin;
  const double sin_sum = x.sin * n.cos + x.cos * n.sin + kSideMargin;
  const double d = dot(x.axis, n.axis);
  return (cos_sum > 0) * ((d > sin_sum) - (d < -sin_sum));
}

// Whether the ball B(c, r) holds a nonzero multiple of some normal of the cone: its directions
// lie within gamma = asin(r / |c|) of c, the normals within beta of the axis, and a line meets
// them iff the angle between c and +-axis is at most gamma + beta, i.e.
// |c . axis| >= |c| cos(gamma + beta) = sqrt(|c|^2 - r^2) cos beta - r sin beta.
inline bool ball_meets_normals(const Vec& c, double r, const NormalCone& n) {
  const double c2 = dot(c, c), r2 = r * r;
  return (c2 <= r2) |
         (std::abs(dot(c, n.axis)) + r * n.sin >= std::sqrt(std::max(c2 - r2, 0.0)) * n.cos);
}

// w_p + eta w_q for w_p in A, w_q in B and eta in [lo, hi] lies in one ball; the law slack
// covers an outgoing direction off the ideal one by up to `slack`.
inline bool law_ball(const Cap& A, const Cap& B, double lo, double hi, double slack,
                     const NormalCone& n) {
  const double mid = 0.5 * (lo + hi);
  const Vec c = A.axis * A.cos + B.axis * (B.cos * mid);
  const double r = A.sin + hi * B.sin + 0.5 * (hi - lo) * B.cos + (1 + hi) * slack;
  return ball_meets_normals(c, r, n);
}

// The law `letter` at a vertex of node nd with w_p in A and w_q in B: the sides of the shading
// normals and of the planes (R keeps its side, T crosses), then the law itself. side_p, side_q:
// the sides of the neighbours' bounds relative to a leaf's plane; for an internal node they come
// from the cone of its planes.
inline bool vertex_may_hold(char letter, const Cap& A, const Cap& B, const Node& nd,
                            const Leaf* leaf, int side_p, int side_q, double slack) {
  if (!leaf) {
    side_p = cap_side(A, nd.plane);
    side_q = cap_side(B, nd.plane);
  }
  const int sa = cap_side(A, nd.shading), sb = cap_side(B, nd.shading);
  if (letter == 'R') {
    if (sa * sb < 0 || side_p * side_q < 0) return false;
    return law_ball(A, B, 1, 1, slack, nd.shading);
  }
  if (sa * sb > 0 || side_p * side_q > 0) return false;
  // eta = index at q / index at p: int / ext when p is in front.
  const double lo = leaf ? leaf->eta : nd.eta_lo, hi = leaf ? leaf->eta : nd.eta_hi;
  if (side_p >= 0 && law_ball(A, B, lo, hi, slack, nd.shading)) return true;
  return side_p <= 0 && law_ball(A, B, 1 / hi, 1 / lo, slack, nd.shading);
}

// Side of a point relative to a leaf's plane: +1 in front, -1 behind, 0 too close to tell.
inline int point_side(const Leaf& l, const Vec& p) {
  const Vec d = p - l.q[0];
  const double s = dot(l.g, d), tol = kPlaneMargin * (l1(d) + l1(l.q[0]));
  return (s > tol) - (s < -tol);
}

inline int triangle_side(const Leaf& l, const Leaf& other) {
  const int s0 = point_side(l, other.q[0]), s1 = point_side(l, other.q[1]),
            s2 = point_side(l, other.q[2]);
  return (s0 == s1 && s1 == s2) ? s0 : 0;
}

inline int box_side(const Leaf& l, const Node& box) {
  const Vec d = box.centre - l.q[0];
  const double s = dot(l.g, d);
  const double e =
      std::abs(l.g.x) * box.half.x + std::abs(l.g.y) * box.half.y + std::abs(l.g.z) * box.half.z;
  const double tol = kPlaneMargin * (l1(d) + l1(l.q[0]) + l1(box.half));
  return (s - e > tol) - (s + e < -tol);
}

// Whether the plane of incidence can hold the normal: n(x) . ((p - x) x (q - x)) = 0 for some x
// on the leaf's triangle, p in the hull of P[0..np), q in the hull of Q[0..nq). The form is
// quadratic in x's barycentrics and linear in those of p and q, since (p - x) x (q - x) is linear
// in x; its Bernstein coefficients bound it, and one sign beyond a margin for the law tolerance
// (|form| <= |n| |p - x| |q - x| slack at a path) excludes a zero.
inline bool coplanar_may_hold(const Leaf& l, const Vec* P, int np, const Vec* Q, int nq,
                              double slack) {
  double p2 = 0, q2 = 0;
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < np; ++i) p2 = std::max(p2, dot(P[i] - l.q[j], P[i] - l.q[j]));
    for (int i = 0; i < nq; ++i) q2 = std::max(q2, dot(Q[i] - l.q[j], Q[i] - l.q[j]));
  }
  const double tol = slack * l.m_max * std::sqrt(p2 * q2);
  int sign = 0;
  for (int i = 0; i < np; ++i) {
    for (int k = 0; k < nq; ++k) {
      double d[3][3];
      for (int j = 0; j < 3; ++j) {
        const Vec c = cross(P[i] - l.q[j], Q[k] - l.q[j]);
        for (int r = 0; r < 3; ++r) d[r][j] = dot(l.m[r], c);
      }
      const double b[6] = {d[0][0],
                           d[1][1],
                           d[2][2],
                           0.5 * (d[0][1] + d[1][0]),
                           0.5 * (d[1][2] + d[2][1]),
                           0.5 * (d[0][2] + d[2][0])};
      for (double v : b) {
        const int s = (v > tol) - (v < -tol);
        if (s == 0 || s * sign < 0) return true;
        sign = s;
      }
    }
  }
  return false;
}

// Directions from points of a node (its triangle for a leaf) to p.
inline Cap cap_to_point(const ConeTree& tree, const Node& nd, const Vec& p) {
  if (nd.leaf >= 0) {
    const Leaf& l = tree.leaves()[nd.leaf];
    const Vec w[3] = {p - l.q[0], p - l.q[1], p - l.q[2]};
    return cap_of_hull<3>(w);
  }
  return cap_of_ball(p - nd.centre, nd.radius);
}

// Directions from points of node m (tree s) to points of node n (tree t).
inline Cap cap_between(const ConeTree& s, const Node& m, const ConeTree& t, const Node& n) {
  if (m.leaf >= 0 && n.leaf >= 0) {
    const Leaf& p = s.leaves()[m.leaf];
    const Leaf& q = t.leaves()[n.leaf];
    Vec w[9];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) w[3 * i + j] = q.q[j] - p.q[i];
    return cap_of_hull<9>(w);
  }
  // The Minkowski difference of the boxes is the box about c_n - c_m of half extents h_m + h_n.
  return cap_of_ball(n.centre - m.centre, length(m.half + n.half));
}

// Bernstein forms over a triangle, homogeneous in the barycentrics (w0, w1, w2): the
// coefficients of degree d, indexed by (i, j, d - i - j) in rows i = d, ..., 0 and, within a
// row, j = d - i, ..., 0. A product of forms of degrees p and q has the coefficients
// c_(alpha + beta) += C(p; alpha) C(q; beta) / C(p + q; alpha + beta) a_alpha b_beta
// (multinomials).
constexpr int multi_index(int d, int i, int j) {
  int index = 0;
  for (int r = d; r > i; --r) index += d - r + 1;
  return index + (d - i - j);
}

constexpr double factorial(int n) { return n <= 1 ? 1.0 : n * factorial(n - 1); }
constexpr double multinomial(int d, int i, int j) {
  return factorial(d) / (factorial(i) * factorial(j) * factorial(d - i - j));
}

struct ProductTerm {
  int a, b, out;
  double weight;
};

template <int P, int Q>
struct ProductTable {
  static constexpr int kSize = (P + 1) * (P + 2) / 2 * ((Q + 1) * (Q + 2) / 2);
  ProductTerm terms[kSize] = {};
  constexpr ProductTable() {
    int n = 0;
    for (int i = P; i >= 0; --i)
      for (int j = P - i; j >= 0; --j)
        for (int k = Q; k >= 0; --k)
          for (int l = Q - k; l >= 0; --l)
            terms[n++] = {
                multi_index(P, i, j), multi_index(Q, k, l), multi_index(P + Q, i + k, j + l),
                multinomial(P, i, j) * multinomial(Q, k, l) / multinomial(P + Q, i + k, j + l)};
  }
};

// The square of a form of degree P: the terms alpha <= beta of the product, doubled off the
// diagonal.
template <int P>
struct SquareTable {
  static constexpr int kCount = (P + 1) * (P + 2) / 2;
  static constexpr int kSize = kCount * (kCount + 1) / 2;
  ProductTerm terms[kSize] = {};
  constexpr SquareTable() {
    const ProductTable<P, P> full;
    int n = 0;
    for (const ProductTerm& t : full.terms) {
      if (t.a > t.b) continue;
      terms[n] = t;
      if (t.a < t.b) terms[n].weight *= 2;
      ++n;
    }
  }
};

constexpr SquareTable<2> kSquare2;
constexpr ProductTable<4, 2> kProduct42;

// Degree-2 vector form u x v and degree-2 scalar form u . v of two linear vector forms.
void cross_form(const Vec* u, const Vec* v, Vec* out) {
  for (int i = 0; i < 3; ++i)
    out[multi_index(2, i == 0 ? 2 : 0, i == 1 ? 2 : 0)] = cross(u[i], v[i]);
  out[multi_index(2, 1, 1)] = (cross(u[0], v[1]) + cross(u[1], v[0])) * 0.5;
  out[multi_index(2, 1, 0)] = (cross(u[0], v[2]) + cross(u[2], v[0])) * 0.5;
  out[multi_index(2, 0, 1)] = (cross(u[1], v[2]) + cross(u[2], v[1])) * 0.5;
}
void dot_form(const Vec* u, const Vec* v, double* out) {
  for (int i = 0; i < 3; ++i) out[multi_index(2, i == 0 ? 2 : 0, i == 1 ? 2 : 0)] = dot(u[i], v[i]);
  out[multi_index(2, 1, 1)] = 0.5 * (dot(u[0], v[1]) + dot(u[1], v[0]));
  out[multi_index(2, 1, 0)] = 0.5 * (dot(u[0], v[2]) + dot(u[2], v[0]));
  out[multi_index(2, 0, 1)] = 0.5 * (dot(u[1], v[2]) + dot(u[2], v[1]));
}

// |c|^2 |d|^2 for a degree-2 vector form c and a degree-2 scalar form d2 = |d|^2: degree 6.
// (Unrolled, so that the table's indices are constants.)
void norm_product(const Vec* c, const double* d2, double* out) {
  double c2[15] = {};
#pragma GCC unroll 32
  for (int i = 0; i < SquareTable<2>::kSize; ++i) {
    const ProductTerm& t = kSquare2.terms[i];
    c2[t.out] += t.weight * dot(c[t.a], c[t.b]);
  }
  std::fill(out, out + 28, 0.0);
#pragma GCC unroll 128
  for (int i = 0; i < ProductTable<4, 2>::kSize; ++i) {
    const ProductTerm& t = kProduct42.terms[i];
    out[t.out] += t.weight * c2[t.a] * d2[t.b];
  }
}

// The equal-sines law, necessary for both laws: with d_in = x - a, d_out = b - x and n the
// interpolated normal, F = |d_in x n|^2 |d_out|^2 - eta^2 |d_out x n|^2 |d_in|^2 vanishes at a
// path (R: eta = 1). It is a sextic in the barycentrics; one sign of its Bernstein coefficients
// beyond the margin for the law tolerance, |F| <= 2 eta^2 slack |d_in|^2 |d_out|^2 |n|^2,
// excludes a path on the triangle. eta2[0..count): the squared index ratios to try.
bool sines_may_hold(const Leaf& l, const Vec& a, const Vec& b, const double* eta2, int count,
                    double slack) {
  Vec in[3], out[3];
  double in2 = 0, out2 = 0;
  for (int i = 0; i < 3; ++i) {
    in[i] = l.q[i] - a;
    out[i] = b - l.q[i];
    in2 = std::max(in2, dot(in[i], in[i]));
    out2 = std::max(out2, dot(out[i], out[i]));
  }
  Vec c[6];
  double d2[6], f_in[28], f_out[28];
  cross_form(in, l.m.data(), c);
  dot_form(out, out, d2);
  norm_product(c, d2, f_in);
  cross_form(out, l.m.data(), c);
  dot_form(in, in, d2);
  norm_product(c, d2, f_out);
  const double scale = 2 * slack * in2 * out2 * l.m_max * l.m_max;
  for (int e = 0; e < count; ++e) {
    const double tol = scale * eta2[e];
    int sign = 0;
    bool culled = true;
    for (int i = 0; i < 28 && culled; ++i) {
      const double v = f_in[i] - eta2[e] * f_out[i];
      const int s = (v > tol) - (v < -tol);
      culled = s != 0 && s * sign >= 0;
      sign = s;
    }
    if (!culled) return true;
  }
  return false;
}

// The single-vertex test of a node's box (the root's; siblings use pairs_may_hold).
inline bool box_may_hold(char letter, const Node& nd, const Vec& a, const Vec& b, double slack) {
  return vertex_may_hold(letter, cap_of_ball(a - nd.centre, nd.radius),
                         cap_of_ball(b - nd.centre, nd.radius), nd, nullptr, 0, 0, slack);
}

// The side of p relative to the shading normals of a leaf, from the Bernstein coefficients of
// (p - x) . n(x), a quadratic form in the barycentrics (w[i] = p - q[i]): +1 if all are
// positive, -1 if all negative, 0 otherwise.
inline int shading_side(const Leaf& l, const Vec* w) {
  double f[6];
  dot_form(w, l.m.data(), f);
  double w2 = 0;
  for (int i = 0; i < 3; ++i) w2 = std::max(w2, dot(w[i], w[i]));
  const double tol = 1e-12 * std::sqrt(w2) * l.m_max;
  int pos = 0, neg = 0;
  for (double v : f) {
    pos += v > tol;
    neg += v < -tol;
  }
  return (pos == 6) - (neg == 6);
}

// The single-vertex test of a leaf's triangle, cheapest first: the sides of its plane, the plane
// of incidence, equal sines, the sides of its shading normals, and the cones of directions from
// the triangle itself to the end points.
inline bool leaf_may_hold(char letter, const Node& nd, const Leaf& l, const Vec& a, const Vec& b,
                          double slack) {
  const int sp = point_side(l, a), sq = point_side(l, b);
  if (letter == 'R' ? sp * sq < 0 : sp * sq > 0) return false;
  if (!coplanar_may_hold(l, &a, 1, &b, 1, slack)) return false;
  if (letter == 'R') {
    const double one = 1;
    if (!sines_may_hold(l, a, b, &one, 1, slack)) return false;
  } else {
    // eta = index at b / index at a: int / ext when a is in front.
    const double e2 = l.eta * l.eta, eta2[2] = {sp < 0 ? 1 / e2 : e2, 1 / e2};
    if (!sines_may_hold(l, a, b, eta2, sp == 0 ? 2 : 1, slack)) return false;
  }
  const Vec wa[3] = {a - l.q[0], a - l.q[1], a - l.q[2]};
  const Vec wb[3] = {b - l.q[0], b - l.q[1], b - l.q[2]};
  const int ha = shading_side(l, wa), hb = shading_side(l, wb);
  if (letter == 'R' ? ha * hb < 0 : ha * hb > 0) return false;
  return vertex_may_hold(letter, cap_of_hull<3>(wa), cap_of_hull<3>(wb), nd, &l, sp, sq, slack);
}

// ---------------------------------------------------------------------------------------------
// The box test of two pairs of siblings at once, one node per lane (GCC vector extensions: two
// SSE2 registers, or one AVX register where the build targets it), without branches. It
// uses the chord ball B(axis, rho) of a cap, rho >= 2 sin(alpha / 2), which needs no cos: with
// s = sin(alpha) <= 1, 2 sin(alpha / 2) = s sqrt(2 / (1 + sqrt(1 - s^2))) <= s (1 + s^2 / 8 +
// 0.3 s^4); rho = 2 (the whole sphere) for s >= 1. The cos of a cap is bracketed by 1 - s^2 and
// 1 - s^2 / 2, and the line test is squared. The vectors only travel between inlined functions
// of this file, so the ABI note GCC gives for passing them by value does not apply (GCC reports
// it at the end of the file, so it stays off from here on).

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

typedef double D4 __attribute__((vector_size(32)));
typedef std::int64_t I4 __attribute__((vector_size(32)));

inline D4 splat(double x) { return D4{x, x, x, x}; }
inline D4 vsqrt(const D4& x) {
  return D4{std::sqrt(x[0]), std::sqrt(x[1]), std::sqrt(x[2]), std::sqrt(x[3])};
}
inline D4 select(const I4& mask, const D4& yes, const D4& no) {
  return reinterpret_cast<D4>((mask & reinterpret_cast<I4>(yes)) |
                              (~mask & reinterpret_cast<I4>(no)));
}
inline D4 vmax(const D4& x, const D4& y) { return select(x > y, x, y); }
inline D4 vabs(const D4& x) {
  return reinterpret_cast<D4>(reinterpret_cast<I4>(x) & ~reinterpret_cast<I4>(splat(-0.0)));
}

// The lanes of two pairs: p's children in lanes 0 and 1, q's in 2 and 3.
inline D4 gather(const ConeTree::Pair& p, const ConeTree::Pair& q,
                 const double (ConeTree::Pair::*field)[2]) {
  D4 v;
  __builtin_memcpy(&v, p.*field, 2 * sizeof(double));
  __builtin_memcpy(reinterpret_cast<char*>(&v) + 2 * sizeof(double), q.*field, 2 * sizeof(double));
  return v;
}

struct Caps4 {
  D4 x, y, z, s, rho;  // axis, sin and chord-ball radius
};

struct Cones4 {
  D4 x, y, z, cos, sin;
};

inline Caps4 caps_of_balls(const D4& cx, const D4& cy, const D4& cz, const D4& radius,
                           const Vec& p) {
  const D4 vx = splat(p.x) - cx, vy = splat(p.y) - cy, vz = splat(p.z) - cz;
  const D4 d2 = vx * vx + vy * vy + vz * vz;
  const D4 inv = splat(1) / vsqrt(vmax(d2, splat(1e-300)));
  const D4 s = radius * inv, s2 = s * s;
  const D4 rho =
      select(s < splat(1), s * (splat(1) + s2 * (splat(0.125) + splat(0.3) * s2)), splat(2));
  return {vx * inv, vy * inv, vz * inv, s, rho};
}

// Lanes where the cap is strictly in front of (front) or behind (back) every normal of the cone.
inline void caps_side(const Caps4& c, const Cones4& n, I4& front, I4& back) {
  const D4 s2 = c.s * c.s;
  const D4 cos_sum = (splat(1) - s2) * n.cos - c.s * n.sin;
  const D4 sin_sum = c.s * n.cos + (splat(1) - splat(0.5) * s2) * n.sin + splat(kSideMargin);
  const D4 d = c.x * n.x + c.y * n.y + c.z * n.z;
  const I4 narrow = cos_sum > splat(0);
  front = narrow & (d > sin_sum);
  back = narrow & (d < -sin_sum);
}

// law_ball on chord balls, (|c . axis| + r sin beta)^2 >= (|c|^2 - r^2) cos^2 beta.
inline I4 law_balls(const Caps4& A, const Caps4& B, const D4& lo, const D4& hi, double slack,
                    const Cones4& n) {
  const D4 mid = splat(0.5) * (lo + hi);
  const D4 r = A.rho + hi * B.rho + splat(0.5) * (hi - lo) + (splat(1) + hi) * splat(slack);
  const D4 cx = A.x + B.x * mid, cy = A.y + B.y * mid, cz = A.z + B.z * mid;
  const D4 along = vabs(cx * n.x + cy * n.y + cz * n.z) + r * n.sin;
  return along * along >= (cx * cx + cy * cy + cz * cz - r * r) * (n.cos * n.cos);
}

template <bool kRefract>
inline I4 pairs_may_hold(const ConeTree::Pair& p, const ConeTree::Pair& q, const Vec& a,
                         const Vec& b, double slack) {
  using P = ConeTree::Pair;
  const D4 cx = gather(p, q, &P::cx), cy = gather(p, q, &P::cy), cz = gather(p, q, &P::cz);
  const D4 radius = gather(p, q, &P::radius);
  const Caps4 A = caps_of_balls(cx, cy, cz, radius, a), B = caps_of_balls(cx, cy, cz, radius, b);
  const Cones4 n{gather(p, q, &P::ax), gather(p, q, &P::ay), gather(p, q, &P::az),
                 gather(p, q, &P::cos_cone), gather(p, q, &P::sin_cone)};
  if (!kRefract) {
    // The sides of the shading normals (those of the planes add little on smooth surfaces).
    I4 fa, ba, fb, bb;
    caps_side(A, n, fa, ba);
    caps_side(B, n, fb, bb);
    return law_balls(A, B, splat(1), splat(1), slack, n) & ~((fa & bb) | (ba & fb));
  }
  // The sides of the planes, which also tell the index ratio: a in front of every plane, eta =
  // int / ext only; behind, its inverse only.
  const Cones4 g{gather(p, q, &P::gx), gather(p, q, &P::gy), gather(p, q, &P::gz),
                 gather(p, q, &P::gcos), gather(p, q, &P::gsin)};
  I4 fa, ba, fb, bb;
  caps_side(A, g, fa, ba);
  caps_side(B, g, fb, bb);
  const I4 law =
      (law_balls(A, B, gather(p, q, &P::eta_lo), gather(p, q, &P::eta_hi), slack, n) & ~ba) |
      (law_balls(A, B, gather(p, q, &P::inv_lo), gather(p, q, &P::inv_hi), slack, n) & ~fa);
  return law & ~((fa & fb) | (ba & bb));
}

// ---------------------------------------------------------------------------------------------
// Build

// A cone with its half-angle in radians (build time only).
struct AngleCone {
  Vec axis{0, 0, 1};
  double angle = kPi;
};

double angle_between(const Vec& a, const Vec& b) {
  return std::atan2(length(cross(a, b)), dot(a, b));
}

// A small cap holding three unit vectors: the best of the mean, the pair midpoints and the
// circumcentre.
AngleCone cone_of_normals(const std::array<Vec, 3>& n) {
  AngleCone best;
  std::array<Vec, 3> u;
  for (int i = 0; i < 3; ++i) {
    const double l = length(n[i]);
    if (!(l > 0)) return best;
    u[i] = n[i] * (1 / l);
  }
  auto consider = [&](Vec axis) {
    const double l = length(axis);
    if (!(l > 0)) return;
    axis = axis * (1 / l);
    double angle = 0;
    for (const Vec& v : u) angle = std::max(angle, angle_between(axis, v));
    if (angle < best.angle) best = {axis, angle};
  };
  consider(u[0] + u[1] + u[2]);
  consider(u[0] + u[1]);
  consider(u[1] + u[2]);
  consider(u[0] + u[2]);
  Vec w = cross(u[1] - u[0], u[2] - u[0]);
  if (dot(w, u[0]) < 0) w = -w;
  consider(w);
  return best;
}

AngleCone merge(const AngleCone& a, const AngleCone& b) {
  if (a.angle >= kPi / 2 || b.angle >= kPi / 2) return {};
  const double theta = angle_between(a.axis, b.axis);
  if (theta + b.angle <= a.angle) return a;
  if (theta + a.angle <= b.angle) return b;
  const double g = 0.5 * (a.angle + b.angle + theta);
  if (g >= kPi / 2) return {};
  const double t = g - a.angle;  // rotate a's axis towards b's by t
  const Vec axis = normalize(a.axis * std::sin(theta - t) + b.axis * std::sin(t));
  return {axis, g + 1e-12};
}

NormalCone stored(const AngleCone& c) {
  if (!(c.angle < kPi / 2)) return {Vec{0, 0, 1}, 0, 1};
  return {c.axis, std::cos(c.angle), std::sin(c.angle)};
}

AngleCone unstored(const NormalCone& c) { return {c.axis, std::atan2(c.sin, c.cos)}; }

}  // namespace

ConeTree::ConeTree(std::vector<ConeTriangle> triangles, const ConeTreeOptions& options)
    : triangles_(std::move(triangles)), options_(options) {
  const int n = static_cast<int>(triangles_.size());
  leaves_.resize(n);
  const double grow = 1 + 3 * options_.inside_slack;
  for (int i = 0; i < n; ++i) {
    const ConeTriangle& t = triangles_[i];
    Leaf& l = leaves_[i];
    const Vec centroid = (t.p[0] + t.p[1] + t.p[2]) * (1.0 / 3);
    const Vec mean = (t.n[0] + t.n[1] + t.n[2]) * (1.0 / 3);
    l.m_max = 0;
    l.p = t.p;
    l.reach = 0;
    for (int c = 0; c < 3; ++c) {
      l.q[c] = centroid + (t.p[c] - centroid) * grow;
      // A point of q with barycentrics w is sum w p + 3 slack (sum w p - centroid).
      l.reach = std::max(l.reach, length(l.q[c] - t.p[c]) * (1 + 1e-9) + 1e-300);
      l.m[c] = mean + (t.n[c] - mean) * grow;
      l.m_max = std::max(l.m_max, length(l.m[c]));
    }
    const Vec g = cross(t.p[1] - t.p[0], t.p[2] - t.p[0]);
    const double lg = length(g);
    l.g = lg > 0 ? g * (1 / lg) : Vec{0, 0, 0};
    l.eta = t.eta;
    l.id = t.id;
  }
  if (n == 0) return;
  nodes_.resize(2 * static_cast<size_t>(n) - 1);
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  next_ = 1;
  build(order, 0, n, 0);
  pairs_.resize(static_cast<size_t>(n) - 1);
  for (size_t p = 0; p < pairs_.size(); ++p) {
    Pair& q = pairs_[p];
    for (int lane = 0; lane < 2; ++lane) {
      const int index = static_cast<int>(2 * p + 1) + lane;
      const Node& nd = nodes_[index];
      q.cx[lane] = nd.centre.x;
      q.cy[lane] = nd.centre.y;
      q.cz[lane] = nd.centre.z;
      q.radius[lane] = nd.radius;
      q.ax[lane] = nd.shading.axis.x;
      q.ay[lane] = nd.shading.axis.y;
      q.az[lane] = nd.shading.axis.z;
      q.cos_cone[lane] = nd.shading.cos;
      q.sin_cone[lane] = nd.shading.sin;
      q.gx[lane] = nd.plane.axis.x;
      q.gy[lane] = nd.plane.axis.y;
      q.gz[lane] = nd.plane.axis.z;
      q.gcos[lane] = nd.plane.cos;
      q.gsin[lane] = nd.plane.sin;
      q.eta_lo[lane] = nd.eta_lo;
      q.eta_hi[lane] = nd.eta_hi;
      q.inv_lo[lane] = 1 / nd.eta_hi;
      q.inv_hi[lane] = 1 / nd.eta_lo;
      q.next[lane] = nd.leaf >= 0 ? ~index : (nd.child - 1) / 2;
    }
  }
}

void ConeTree::build(std::vector<int>& order, int begin, int end, int index) {
  Node& nd = nodes_[index];
  if (end - begin == 1) {
    const int i = order[begin];
    const Leaf& l = leaves_[i];
    const ConeTriangle& t = triangles_[i];
    Vec lo = l.q[0], hi = l.q[0];
    for (int c = 1; c < 3; ++c) {
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], l.q[c][k]);
        hi[k] = std::max(hi[k], l.q[c][k]);
      }
    }
    nd.centre = (lo + hi) * 0.5;
    nd.half = (hi - lo) * (0.5 * (1 + 1e-12));
    nd.radius = length(nd.half);
    // Barycentrics down to -inside_slack move the interpolated normal off the cone of the three
    // by about that fraction of the normals' spread (more where their lengths differ).
    AngleCone cone = cone_of_normals(t.n);
    double lmin = length(t.n[0]), lmax = lmin;
    for (int c = 1; c < 3; ++c) {
      lmin = std::min(lmin, length(t.n[c]));
      lmax = std::max(lmax, length(t.n[c]));
    }
    const double ratio = lmin > 0 ? lmax / lmin : 1;
    cone.angle += 1e-9 + 10 * options_.inside_slack * ratio * (cone.angle + 1e-3);
    nd.shading = stored(cone);
    nd.plane = dot(l.g, l.g) > 0 ? stored(AngleCone{l.g, 1e-9}) : stored(AngleCone{});
    nd.eta_lo = nd.eta_hi = t.eta;
    nd.child = -1;
    nd.leaf = i;
    return;
  }
  Vec lo{1e300, 1e300, 1e300}, hi = -lo;
  for (int j = begin; j < end; ++j) {
    const ConeTriangle& t = triangles_[order[j]];
    const Vec c = (t.p[0] + t.p[1] + t.p[2]) * (1.0 / 3);
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], c[k]);
      hi[k] = std::max(hi[k], c[k]);
    }
  }
  const Vec extent = hi - lo;
  const int axis =
      extent.x >= extent.y && extent.x >= extent.z ? 0 : (extent.y >= extent.z ? 1 : 2);
  const int mid = begin + (end - begin) / 2;
  auto key = [&](int i) {
    const ConeTriangle& t = triangles_[i];
    return t.p[0][axis] + t.p[1][axis] + t.p[2][axis];
  };
  std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                   [&](int x, int y) { return key(x) < key(y); });
  const int child = next_;
  next_ += 2;
  build(order, begin, mid, child);
  build(order, mid, end, child + 1);
  const Node& a = nodes_[child];
  const Node& b = nodes_[child + 1];
  Vec blo, bhi;
  for (int k = 0; k < 3; ++k) {
    blo[k] = std::min(a.centre[k] - a.half[k], b.centre[k] - b.half[k]);
    bhi[k] = std::max(a.centre[k] + a.half[k], b.centre[k] + b.half[k]);
  }
  nd.centre = (blo + bhi) * 0.5;
  // Rounding of the centre is absorbed by a relative widening of the half extents.
  nd.half = (bhi - blo) * (0.5 * (1 + 1e-12));
  nd.radius = length(nd.half);
  nd.shading = stored(merge(unstored(a.shading), unstored(b.shading)));
  nd.plane = stored(merge(unstored(a.plane), unstored(b.plane)));
  nd.eta_lo = std::min(a.eta_lo, b.eta_lo);
  nd.eta_hi = std::max(a.eta_hi, b.eta_hi);
  nd.child = child;
  nd.leaf = -1;
}

namespace {

template <bool kRefract>
void single_traversal(const ConeTree& tree, const ConeTree::Pair* pairs, const Vec& a, const Vec& b,
                      const std::function<void(int id)>& visit, TraversalStats* stats) {
  const char letter = kRefract ? 'T' : 'R';
  const double slack = tree.options().law_slack;
  const Node* nodes = tree.nodes().data();
  const Leaf* leaves = tree.leaves().data();
  long long visited = 1, passed = 0, culled = 0;
  // Internal nodes that passed their box test, by the index of their children's pair, and leaves
  // that passed it, by node index. Two pairs are tested per step (independent work for the
  // pipeline), so the stack holds at most two entries per level and four more.
  int stack[kSingleStack];
  int top = 0;
  int pending[kPendingLeaves];
  int count = 0;
  auto test_leaves = [&] {
    for (int i = 0; i < count; ++i) {
      const Node& nd = nodes[pending[i]];
      const Leaf& l = leaves[nd.leaf];
      if (leaf_may_hold(letter, nd, l, a, b, slack)) {
        ++passed;
        visit(l.id);
      } else {
        ++culled;
      }
    }
    count = 0;
  };
  auto push = [&](const ConeTree::Pair& q, std::int64_t ok0, std::int64_t ok1) {
    const std::int64_t ok[2] = {ok0, ok1};
    for (int lane = 1; lane >= 0; --lane) {
      const int next = q.next[lane];
      const bool pass = ok[lane] != 0, leaf = next < 0;
      __builtin_prefetch(pairs + std::max(next, 0));
      stack[top] = next;
      top += pass & !leaf;
      pending[count] = ~next;
      count += pass & leaf;
    }
  };
  if (box_may_hold(letter, nodes[0], a, b, slack)) {
    if (nodes[0].leaf >= 0) {
      pending[count++] = 0;
    } else {
      stack[top++] = 0;
    }
  }
  while (top > 0) {
    // Two pairs per test; the last one alone is tested twice.
    const ConeTree::Pair& p = pairs[stack[top - 1]];
    const ConeTree::Pair& q = pairs[stack[top > 1 ? top - 2 : top - 1]];
    const bool two = top > 1;
    top -= two ? 2 : 1;
    const I4 ok = pairs_may_hold<kRefract>(p, q, a, b, slack);
    visited += two ? 4 : 2;
    if (two) push(q, ok[2], ok[3]);
    push(p, ok[0], ok[1]);
    if (count > kPendingLeaves - 4) test_leaves();
  }
  test_leaves();
  if (stats) {
    stats->nodes_visited += visited;
    stats->tuples_tested += passed;
    stats->tuples_culled_leaf += culled;
  }
}

}  // namespace

void ConeTree::single(const Vec& a, const Vec& b, char letter,
                      const std::function<void(int id)>& visit, TraversalStats* stats) const {
  if (nodes_.empty()) return;
  if (letter == 'R') {
    single_traversal<false>(*this, pairs_.data(), a, b, visit, stats);
  } else if (letter == 'T') {
    single_traversal<true>(*this, pairs_.data(), a, b, visit, stats);
  } else {
    throw std::invalid_argument("ConeTree::single: the law letter is R or T");
  }
}

namespace {

// The shading cone of a piece of a triangle: the mean of its unit corner normals and the widest
// of them (the normals of a piece interpolate its corners' exactly).
NormalCone piece_cone(const Leaf& l) {
  Vec u[3], s{0, 0, 0};
  for (int i = 0; i < 3; ++i) {
    const double n = length(l.m[i]);
    if (!(n > 0)) return {Vec{0, 0, 1}, 0, 1};
    u[i] = l.m[i] * (1 / n);
    s = s + u[i];
  }
  const double n = length(s);
  if (!(n > 0)) return {Vec{0, 0, 1}, 0, 1};
  const Vec axis = s * (1 / n);
  double c = 1;
  for (const Vec& v : u) c = std::min(c, dot(axis, v));
  c -= 1e-9;
  if (!(c > 0)) return {Vec{0, 0, 1}, 0, 1};
  return {axis, c, std::sqrt(std::max(0.0, 1 - c * c))};
}

// ---------------------------------------------------------------------------------------------
// Segments between touching triangles. Their hull cones are whole spheres, yet on one smooth
// surface every chord between them runs close to the surface, while the laws confine the segment
// to caps that the chords miss: Snell keeps the direction on the denser side within
// asin(thin / dense) of the normal, and a mirror sends a narrow cap of incoming directions into a
// narrow cap. What makes the chords usable is the shortest segment the renderer keeps.

// Whether no segment x -> y, x on `from` and y on `to` (both dilated), |y - x| >= min_segment,
// points into the cap. x = x' + e and y = y' + f with x', y' on the exact triangles and |e|, |f|
// within their reach; so if s . (y' - x') >= lo (<= 0) at the 9 vertex chords (hence on all
// chords), then s . unit(y - x) >= (lo - reach_x - reach_y) / min_segment, and a cap whose
// directions all lie below that holds none. Candidates for s: both triangles' planes, either way
// (the chords between neighbours on a smooth surface stay between the two planes), and the cap's
// reverse axis.
bool segments_avoid(const Leaf& from, const Leaf& to, const Cap& cap, double min_segment) {
  if (!(cap.cos > 0) || !(min_segment > 0)) return false;
  Vec w[9];
  double wmax = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      w[3 * i + j] = to.p[j] - from.p[i];
      wmax = std::max(wmax, l1(w[3 * i + j]));
    }
  const double rounding = 1e-12 * wmax, reach = from.reach + to.reach + 2 * rounding;
  auto separates = [&](const Vec& s) {
    double lo = 0;
    for (const Vec& v : w) lo = std::min(lo, dot(s, v));
    // s . (y - x) >= lo - reach with lo <= 0, and |y - x| >= min_segment.
    const double bound = (lo - reach) / min_segment;
    // The largest s . d over the cap: 1 when s is inside it, else cos(angle(s, axis) - half).
    const double c = dot(s, cap.axis);
    const double top =
        c >= cap.cos ? 1 : c * cap.cos + std::sqrt(std::max(0.0, 1 - c * c)) * cap.sin;
    return top < bound;
  };
  const Vec mean = from.g + to.g;
  const double lm = length(mean);
  const Vec m = lm > 0 ? mean * (1 / lm) : mean;
  for (const Vec& s : {from.g, -from.g, to.g, -to.g, m, -m, -cap.axis})
    if (separates(s)) return true;
  // Last, -axis moved into the half-spaces s . w >= 0 by cyclic projections (they converge into
  // the intersection when it is not empty).
  Vec pocs = -cap.axis;
  for (int sweep = 0; sweep < 8; ++sweep) {
    for (const Vec& v : w) {
      const double d = dot(pocs, v), v2 = dot(v, v);
      if (d < 0 && v2 > 0) pocs = pocs - v * (d / v2 * (1 + 1e-9));
    }
  }
  const double lp = length(pocs);
  return lp > 0 && separates(pocs * (1 / lp));
}

double half_angle(double cos, double sin) { return std::atan2(sin, cos); }

Cap cap_of_angle(const Vec& axis, double angle) {
  Cap c;
  if (!(angle < kPi / 2)) return c;
  c.axis = axis;
  c.cos = std::cos(angle);
  c.sin = std::sin(angle);
  return c;
}

// Mirror directions of a cap about normals of a cone: reflection is the half-turn about n, and
// half-turns about axes gamma apart differ by a rotation of 2 gamma.
Cap reflected(const Cap& w, const NormalCone& n, double slack) {
  if (!(w.cos > 0) || !(n.cos > 0)) return {};
  const Vec axis = n.axis * (2 * dot(n.axis, w.axis)) - w.axis;
  return cap_of_angle(axis, half_angle(w.cos, w.sin) + 2 * half_angle(n.cos, n.sin) + slack);
}

// Whether the laws of a tuple of triangles allow segments between consecutive ones of at least
// min_segment. e[j]: the hull cones of directions between bounds j and j + 1 (bound 0 = a);
// side_p / side_q as in vertex_may_hold.
bool segments_may_hold(int k, const Leaf* const* leaf, const Node* const* nd,
                       const std::string& letters, const Cap* e, const int* side_p,
                       const int* side_q, double min_segment, const double* slack) {
  if (!(min_segment > 0)) return true;
  // Whether the direction from vertex i to its neighbour j (i +- 1) can lie in the cap; points
  // (the ends) are not tested.
  auto open = [&](int i, int j, const Cap& cap) {
    return j < 0 || j >= k || !segments_avoid(*leaf[i], *leaf[j], cap, min_segment);
  };
  for (int i = 0; i < k; ++i) {
    const NormalCone& n = nd[i]->shading;
    if (letters[i] == 'R') {
      if (!open(i, i + 1, reflected(negated(e[i]), n, slack[i]))) return false;
      if (!open(i, i - 1, reflected(e[i + 1], n, slack[i]))) return false;
      continue;
    }
    // Snell: sin theta_q = (n_p / n_q) sin theta_p, angles to the normal line. A narrow cap of
    // one direction bounds its angle; the denser side's angle stays below asin(thin / dense)
    // whatever the other does. n_p / n_q is 1 / eta with p in front, eta behind, and the larger
    // of the two where the side is unknown (and n_q / n_p likewise).
    const double eta = leaf[i]->eta;  // int / ext
    const int front = side_p[i] != 0 ? side_p[i] : -side_q[i];
    const double either = std::max(eta, 1 / eta);
    const double ratio_q = front > 0 ? 1 / eta : (front < 0 ? eta : either);
    const double ratio_p = front > 0 ? eta : (front < 0 ? 1 / eta : either);
    const double beta = half_angle(n.cos, n.sin);
    auto direction_open = [&](int j, const Cap& other, double r) {
      double sin_other = 1;
      if (other.cos > 0) {
        const double off = std::acos(std::min(1.0, std::abs(dot(other.axis, n.axis))));
        const double angle = off + half_angle(other.cos, other.sin) + beta;
        if (angle < kPi / 2) sin_other = std::sin(angle);
      }
      const double x = r * sin_other;
      if (!(x < 1)) return true;
      const double angle = std::asin(x) + beta + (1 + r) * slack[i];
      return open(i, j, cap_of_angle(n.axis, angle)) || open(i, j, cap_of_angle(-n.axis, angle));
    };
    if (!direction_open(i + 1, negated(e[i]), ratio_q)) return false;
    if (!direction_open(i - 1, e[i + 1], ratio_p)) return false;
  }
  return true;
}

// A tuple of triangles (or pieces of them): the cones of directions between consecutive ones
// (their hulls), and at every vertex the sides of its plane, the law and the plane of incidence.
bool leaf_tuple_may_hold(int k, const Leaf* const* leaf, const NormalCone* cone,
                         const std::string& letters, const Vec& a, const Vec& b,
                         const double* slack) {
  Cap e[kMaxChain + 1];
  {
    const Vec w[3] = {a - leaf[0]->q[0], a - leaf[0]->q[1], a - leaf[0]->q[2]};
    e[0] = negated(cap_of_hull<3>(w));
  }
  for (int j = 1; j < k; ++j) {
    Vec w[9];
    for (int i = 0; i < 3; ++i)
      for (int c = 0; c < 3; ++c) w[3 * i + c] = leaf[j]->q[c] - leaf[j - 1]->q[i];
    e[j] = cap_of_hull<9>(w);
  }
  {
    const Leaf& l = *leaf[k - 1];
    const Vec w[3] = {b - l.q[0], b - l.q[1], b - l.q[2]};
    e[k] = cap_of_hull<3>(w);
  }
  for (int i = 0; i < k; ++i) {
    const Leaf& l = *leaf[i];
    const int sp = i == 0 ? point_side(l, a) : triangle_side(l, *leaf[i - 1]);
    const int sq = i == k - 1 ? point_side(l, b) : triangle_side(l, *leaf[i + 1]);
    Node nd{};
    nd.shading = cone[i];
    if (!vertex_may_hold(letters[i], negated(e[i]), e[i + 1], nd, &l, sp, sq, slack[i]))
      return false;
    const Vec* P = i == 0 ? &a : leaf[i - 1]->q.data();
    const Vec* Q = i == k - 1 ? &b : leaf[i + 1]->q.data();
    if (!coplanar_may_hold(l, P, i == 0 ? 1 : 3, Q, i == k - 1 ? 1 : 3, slack[i])) return false;
  }
  return true;
}

// Splits the largest piece (bounding radius) into four at its edge midpoints, down to
// kRefineDepth levels per triangle, until a tuple of pieces holds at the finest level (true) or
// every piece is culled (false); past `budget` tests it gives up and answers true. Consecutive
// vertices close together see each other under wide cones; pieces narrow them (at 1/64 of a
// triangle, the pairs through a wavy slab that survive drop from about 160 to 5 per point).
constexpr int kRefineDepth = 6;

double piece_radius(const Leaf& l) {
  const Vec c = (l.q[0] + l.q[1] + l.q[2]) * (1.0 / 3);
  return std::max(
      {dot(l.q[0] - c, l.q[0] - c), dot(l.q[1] - c, l.q[1] - c), dot(l.q[2] - c, l.q[2] - c)});
}

bool refine(int k, const Leaf** leaf, NormalCone* cone, int* depth, const std::string& letters,
            const Vec& a, const Vec& b, const double* slack, int& budget) {
  int split = -1;
  double largest = -1;
  for (int i = 0; i < k; ++i) {
    if (depth[i] >= kRefineDepth) continue;
    const double r = piece_radius(*leaf[i]);
    if (r > largest) largest = r, split = i;
  }
  if (split < 0 || budget <= 0) return true;
  const Leaf* parent = leaf[split];
  const NormalCone parent_cone = cone[split];
  const Leaf& l = *parent;
  Vec q[6] = {l.q[0],
              l.q[1],
              l.q[2],
              (l.q[0] + l.q[1]) * 0.5,
              (l.q[1] + l.q[2]) * 0.5,
              (l.q[2] + l.q[0]) * 0.5};
  Vec m[6] = {l.m[0],
              l.m[1],
              l.m[2],
              (l.m[0] + l.m[1]) * 0.5,
              (l.m[1] + l.m[2]) * 0.5,
              (l.m[2] + l.m[0]) * 0.5};
  static constexpr int kChildren[4][3] = {{0, 3, 5}, {3, 1, 4}, {5, 4, 2}, {3, 4, 5}};
  bool found = false;
  ++depth[split];
  for (int c = 0; c < 4 && !found; ++c) {
    Leaf piece = l;
    piece.m_max = 0;
    for (int v = 0; v < 3; ++v) {
      piece.q[v] = q[kChildren[c][v]];
      piece.m[v] = m[kChildren[c][v]];
      piece.m_max = std::max(piece.m_max, length(piece.m[v]));
    }
    leaf[split] = &piece;
    cone[split] = piece_cone(piece);
    --budget;
    if (leaf_tuple_may_hold(k, leaf, cone, letters, a, b, slack))
      found = refine(k, leaf, cone, depth, letters, a, b, slack, budget);
  }
  --depth[split];
  leaf[split] = parent;
  cone[split] = parent_cone;
  return found;
}

}  // namespace

void tuples(const std::vector<const ConeTree*>& trees, const std::string& letters, const Vec& a,
            const Vec& b, const std::function<void(const int* ids)>& visit, TraversalStats* stats,
            int refine_budget) {
  const int k = static_cast<int>(trees.size());
  if (static_cast<int>(letters.size()) != k)
    throw std::invalid_argument("tuples: one law letter per tree");
  if (k > kMaxChain) throw std::invalid_argument("tuples: chain longer than 16");
  for (int i = 0; i < k; ++i) {
    if (!trees[i]) throw std::invalid_argument("tuples: null tree");
    if (letters[i] != 'R' && letters[i] != 'T')
      throw std::invalid_argument("tuples: law letters are R or T");
    if (trees[i]->size() == 0) return;
  }
  if (k == 0) return;
  if (k == 1) {
    trees[0]->single(
        a, b, letters[0], [&visit](int id) { visit(&id); }, stats);
    return;
  }
  // Tuples of node indices, k per entry; entries above `base` are this call's (visit may nest).
  thread_local std::vector<int> stack;
  const size_t base = stack.size();
  struct Restore {  // also when visit throws
    std::vector<int>& stack;
    size_t size;
    ~Restore() { stack.resize(size); }
  } restore{stack, base};
  stack.resize(base + k, 0);
  long long visited = 0, passed = 0, culled = 0;
  int nodes[kMaxChain];
  const Node* nd[kMaxChain];
  const Leaf* leaf[kMaxChain];
  Cap e[kMaxChain + 1];  // e[j]: directions from bound j to bound j + 1 (bound 0 = a, k + 1 = b)
  int ids[kMaxChain];
  double min_segment = trees[0]->options().min_segment;
  double slack[kMaxChain];
  for (int i = 0; i < k; ++i) {
    min_segment = std::min(min_segment, trees[i]->options().min_segment);
    slack[i] = trees[i]->options().law_slack;
  }
  while (stack.size() > base) {
    std::copy(stack.end() - k, stack.end(), nodes);
    stack.resize(stack.size() - k);
    ++visited;
    bool all_leaves = true, repeat = false;
    for (int i = 0; i < k; ++i) {
      nd[i] = &trees[i]->nodes()[nodes[i]];
      leaf[i] = nd[i]->leaf >= 0 ? &trees[i]->leaves()[nd[i]->leaf] : nullptr;
      all_leaves &= leaf[i] != nullptr;
      repeat |= i > 0 && leaf[i] && leaf[i - 1] && leaf[i]->id == leaf[i - 1]->id;
    }
    if (repeat) {
      culled += all_leaves;
      continue;
    }
    e[0] = negated(cap_to_point(*trees[0], *nd[0], a));
    for (int j = 1; j < k; ++j) e[j] = cap_between(*trees[j - 1], *nd[j - 1], *trees[j], *nd[j]);
    e[k] = cap_to_point(*trees[k - 1], *nd[k - 1], b);
    // Sides of each leaf's plane: of the neighbouring point, triangle or box (0: unknown).
    int side_p[kMaxChain] = {}, side_q[kMaxChain] = {};
    for (int i = 0; i < k; ++i) {
      if (!leaf[i]) continue;
      side_p[i] = i == 0 ? point_side(*leaf[i], a)
                         : (leaf[i - 1] ? triangle_side(*leaf[i], *leaf[i - 1])
                                        : box_side(*leaf[i], *nd[i - 1]));
      side_q[i] = i == k - 1 ? point_side(*leaf[i], b)
                             : (leaf[i + 1] ? triangle_side(*leaf[i], *leaf[i + 1])
                                            : box_side(*leaf[i], *nd[i + 1]));
    }
    // First, as it is what separates touching triangles, the bulk of a smooth surface's pairs.
    if (all_leaves &&
        !segments_may_hold(k, leaf, nd, letters, e, side_p, side_q, min_segment, slack)) {
      ++culled;
      continue;
    }
    bool ok = true;
    for (int i = 0; ok && i < k; ++i) {
      const Vec* P = i == 0 ? &a : (leaf[i - 1] ? leaf[i - 1]->q.data() : nullptr);
      const Vec* Q = i == k - 1 ? &b : (leaf[i + 1] ? leaf[i + 1]->q.data() : nullptr);
      ok = vertex_may_hold(letters[i], negated(e[i]), e[i + 1], *nd[i], leaf[i], side_p[i],
                           side_q[i], slack[i]);
      // The plane of incidence, where the neighbours are points or triangles.
      if (ok && leaf[i] && P && Q)
        ok = coplanar_may_hold(*leaf[i], P, i == 0 ? 1 : 3, Q, i == k - 1 ? 1 : 3, slack[i]);
    }
    if (!ok) {
      culled += all_leaves;
      continue;
    }
    if (all_leaves) {
      // The same tests on pieces of the triangles.
      const Leaf* pieces[kMaxChain];
      NormalCone cones[kMaxChain];
      int depth[kMaxChain];
      for (int i = 0; i < k; ++i) {
        pieces[i] = leaf[i];
        cones[i] = nd[i]->shading;
        depth[i] = 0;
      }
      int budget = refine_budget;
      if (!refine(k, pieces, cones, depth, letters, a, b, slack, budget)) {
        ++culled;
        continue;
      }
      ++passed;
      for (int i = 0; i < k; ++i) ids[i] = leaf[i]->id;
      visit(ids);
      continue;
    }
    int split = -1;
    for (int i = 0; i < k; ++i)
      if (!leaf[i] && (split < 0 || nd[i]->radius > nd[split]->radius)) split = i;
    const int child = nd[split]->child;
    for (int c : {child + 1, child}) {
      nodes[split] = c;
      stack.insert(stack.end(), nodes, nodes + k);
    }
  }
  if (stats) {
    stats->nodes_visited += visited;
    stats->tuples_tested += passed;
    stats->tuples_culled_leaf += culled;
  }
}

}  // namespace specpoly::render
