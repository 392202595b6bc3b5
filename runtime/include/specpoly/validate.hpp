// The independent physical check of a candidate path, in double precision on the original
// (un-normalised) geometry, whatever precision produced the candidate.
#pragma once

#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "specpoly/query.hpp"

namespace specpoly {

struct Verdict {
  bool valid = false;
  double residual = 0;  // |outgoing unit direction - ideal specular direction|
};

// Position of barycentrics (u, v) on a triangle and its interpolated (unnormalised) normal.
Vec3<double> surface_point(const Triangle& t, double u, double v);
Vec3<double> surface_normal(const Triangle& t, double u, double v);

bool inside_triangle(double u, double v, double tolerance);

// Index in / index out for light reaching triangle t at x from `from`; eta = behind / front.
double index_ratio(const Triangle& t, const Vec3<double>& from, const Vec3<double>& x, double eta);

// The mirror (R) or Snell (T) direction of unit d_in at unit normal n (either orientation); false
// on total internal reflection.
bool specular_direction(char letter, const Vec3<double>& d_in, Vec3<double> n, double ratio,
                        Vec3<double>& out);

// Two answers closer than this in the first vertex's (u, v) are one path (found from both
// polynomials, or as a double root).
template <typename Scalar>
constexpr double same_path_distance() {
  return sizeof(Scalar) == sizeof(float) ? 1e-3 : 1e-5;
}

// A one-vertex path without a vertex list of its own (the expand solver's answers, gathered in a
// list that keeps its capacity from tuple to tuple).
struct FoundVertex {
  PathVertex vertex;
  double residual = 0;
};

inline const PathVertex& first_vertex(const Path& p) { return p.vertices[0]; }
inline const PathVertex& first_vertex(const FoundVertex& p) { return p.vertex; }

// Adds a path unless it repeats answers already there (the first vertices' (u, v) within `same`
// of it): then all of them and it are one path, kept once with the lowest residual (an answer
// already there wins a tie), in the place of the first. Merging into the first repeat alone let
// the kept answer move within `same` of another one (A and B just over `same` apart, then C
// between them with a lower residual than A's replaced A), so the list held one path twice.
//
// Always inlined: for the batch API's small answers, a call took the answer by value through the
// stack, and reloading it there in wider pieces than its fields were stored in stalled store
// forwarding (about 5% of an R tuple).
template <typename P>
[[gnu::always_inline]] inline void add_path(std::vector<P>& paths, P path, double same) {
  const PathVertex at = first_vertex(path);
  auto repeats = [&](const P& p) {
    const PathVertex& y = first_vertex(p);
    return std::abs(y.u - at.u) < same && std::abs(y.v - at.v) < same;
  };
  const size_t n = paths.size();
  size_t first = n, best = n;  // best == n: the new path
  double best_residual = path.residual;
  for (size_t i = 0; i < n; ++i) {
    if (!repeats(paths[i])) continue;
    if (first == n) first = i;
    if (best == n ? paths[i].residual <= best_residual : paths[i].residual < best_residual) {
      best = i;
      best_residual = paths[i].residual;
    }
  }
  if (first == n) {
    paths.push_back(std::move(path));
    return;
  }
  if (best == n) {
    paths[first] = std::move(path);
  } else if (best != first) {
    paths[first] = std::move(paths[best]);
  }
  // The other repeats go (the moved-from one is not looked at).
  size_t kept = first + 1;
  for (size_t i = first + 1; i < n; ++i) {
    if (i == best || repeats(paths[i])) continue;
    if (kept != i) paths[kept] = std::move(paths[i]);
    ++kept;
  }
  paths.erase(paths.begin() + static_cast<std::ptrdiff_t>(kept), paths.end());
}

// Law at one vertex: `letter` R or T, eta = index behind / index in front.
Verdict check_vertex(char letter, const Vec3<double>& from, const Vec3<double>& x,
                     const Vec3<double>& to, const Triangle& t, double u, double v, double eta,
                     double law_tolerance);

}  // namespace specpoly
