// The independent physical check of a candidate path, in double precision on the original
// (un-normalised) geometry, whatever precision produced the candidate.
#pragma once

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

// Law at one vertex: `letter` R or T, eta = index behind / index in front.
Verdict check_vertex(char letter, const Vec3<double>& from, const Vec3<double>& x,
                     const Vec3<double>& to, const Triangle& t, double u, double v, double eta,
                     double law_tolerance);

}  // namespace specpoly
