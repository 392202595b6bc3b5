// Exact forward tracing of a chain from barycentrics of its first vertex, in double precision:
// the independent check and the exact Newton polish of paths found through approximated systems.
#pragma once

#include <vector>

#include "specpoly/query.hpp"
#include "specpoly/validate.hpp"

namespace specpoly {

// Follows the laws exactly from the start through (u, v) on the first triangle to every later
// triangle's plane. False when a ray runs parallel to or away from the next plane, or a
// refraction is totally internally reflected.
bool trace_chain(const Query& q, double u, double v, std::vector<PathVertex>& out);

// Inside every triangle and every law at every vertex, the last one towards the end point.
Verdict check_chain(const Query& q, const std::vector<PathVertex>& path, double inside_tolerance,
                    double law_tolerance);

// The last vertex's exact law mismatch r at (u, v) and its central-difference Jacobian
// j[i][k] = d r_i / d (u, v)_k; false when a trace fails.
bool chain_jacobian(const Query& q, double u, double v, double r[2], double j[2][2]);

// Newton steps on the last vertex's exact law mismatch, with a central-difference Jacobian in
// (u, v); returns false when the trace fails along the way.
bool polish_chain(const Query& q, double& u, double& v, int steps);

}  // namespace specpoly
