// What a caller asks of the solver and what it gets back.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "specpoly/vec3.hpp"

namespace specpoly {

// Positions P0..P2 and unnormalised vertex normals N0..N2; x = (1-u-v) P0 + u P1 + v P2.
struct Triangle {
  std::array<Vec3<double>, 3> p;
  std::array<Vec3<double>, 3> n;
};

struct Query {
  std::string chain;
  Vec3<double> start, end;
  std::vector<Triangle> triangles;  // one per chain letter, in chain order
  std::vector<double> eta;          // index behind / index in front, one per chain letter
};

enum class Precision { kFloat, kDouble };

// expand: roots of the unrolled det R(v) (single-vertex chains). bisection: signs of det R(v)
// by LU of the numerically built Bézout matrix on m pieces, then I halvings (any chain). qz: real
// generalised eigenvalues of the companion pencil of R(v) (any chain; slow, a cross-check).
enum class Solver { kAuto, kExpand, kBisection, kQz };

struct Options {
  Solver solver = Solver::kAuto;
  int pieces = 0;      // bisection: uniform pieces of [0, 1]; 0: 69 up to 16x16 Bézout, else 133
  int iterations = 3;  // bisection: refinement steps per root bracket (each ~1000x narrower)
  int dent_steps = 3;  // bisection: steps searching a dip of |det| for a close pair of roots
  double truncation = 1e-9;  // bisection: drop terms below this times the largest coefficient
  // bisection: the square-root approximant's bins, (lo, hi, c0, c1, d0, d1) each, covering
  // [0, 1] in order; empty: the six generated bins of the supplement's table.
  std::vector<std::array<double, 6>> sqrt_table;
  // bisection: the coefficient kernels of a tuple's systems (approximant bins, index ratios) side
  // by side in SIMD lanes; the answers are the same bits either way (off: for comparison).
  bool system_lanes = true;
  // Newton steps on the exact constraints after root finding; they make float answers usable
  // and double answers exact to rounding.
  int newton_steps = -1;  // < 0: 2 in double, 4 in float
  // Barycentric slack of the inside-triangle test, so that paths through a shared edge or vertex
  // are found from either side (deduplication across triangles is the caller's).
  double inside_tolerance = -1;  // < 0: 1e-7 in double, 1e-4 in float
  // Largest accepted deviation of the outgoing unit direction from the ideal specular one.
  double law_tolerance = -1;  // < 0: 1e-6 in double, 2e-3 in float
};

struct PathVertex {
  Vec3<double> position;
  double u = 0, v = 0;
};

struct Path {
  std::vector<PathVertex> vertices;
  double residual = 0;  // largest deviation of an outgoing unit direction from the law's
};

struct SolveStats {
  int det_degree = 0;           // effective degree of det R(v) after trimming
  int bezout_size = 0;          // size of the Bézout matrix actually used
  bool reduced_degree = false;  // the u-degree dropped and the runtime Bézout path ran
  bool degenerate = false;      // a or b vanished identically: no isolated solutions exist
  int v_roots = 0;              // roots of det R(v) in the search interval
  int candidates = 0;           // (u, v) pairs that went to validation
  int rejected = 0;             // candidates that failed validation
  int det_evaluations = 0;      // bisection: determinant evaluations (LU factorisations)
  int systems = 0;              // systems solved: square-root bins that can hold a solution,
                                // times both index ratios when the side of arrival is unknown
  // Bisection: seconds in the coefficient kernels, the root scan of det R(v), and seeding,
  // polishing and validating candidates (for the benchmark's phase breakdown).
  double seconds_coefficients = 0, seconds_roots = 0, seconds_validation = 0;
};

struct Result {
  std::vector<Path> paths;
  SolveStats stats;
};

}  // namespace specpoly
