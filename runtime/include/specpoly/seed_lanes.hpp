// The Newton polish of many seeds of one system at once, a seed per SIMD lane: the bisection
// solver seeds every root of det R(v) from the real roots of a(., v), and those seeds were
// polished one by one, each step evaluating a and b at one point (RR: 45 and 136 terms).
#pragma once

#include "specpoly/coefficient_rows.hpp"

namespace specpoly {

// For k < count: newton_polish(a, b, steps, u[k], v[k], f + 2k, size + 2k, g + 4k), with the
// same bits (each lane repeats Rows::evaluate's and newton_polish's operations in their order,
// and nothing is contracted into FMA); u and v are polished in place. vector_bytes as for
// bezout_determinants.
void polish_seeds(const Rows<double>& a, const Rows<double>& b, int steps, int count, double* u,
                  double* v, double* f, double* size, double* g, int vector_bytes = 0);
void polish_seeds(const Rows<float>& a, const Rows<float>& b, int steps, int count, float* u,
                  float* v, float* f, float* size, float* g, int vector_bytes = 0);

}  // namespace specpoly
