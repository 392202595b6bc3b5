// The pruning hierarchy over specular triangles: which tuples of triangles (t1, ..., tk) can hold
// a specular path a -> x1 -> ... -> xk -> b with x_i on t_i. Conservative: a tuple for which the
// exact solver (specpoly::solve, double precision, default tolerances) can return a path is
// always visited; most others are not.
//
// Vertex law at x with neighbours p (previous) and q (next), w_p = normalize(p - x),
// w_q = normalize(q - x), n the interpolated shading normal:
//   R: w_p + w_q parallel to n, p and q on the same side of the triangle's plane and of n;
//   T: w_p + eta w_q parallel to n with eta = int/ext when p is in front of the plane, else
//      ext/int; p and q on opposite sides of the plane and of n.
// Each node bounds its triangles by a box, a cone of shading normals and a cone of plane normals;
// a node (or tuple of nodes) is tested with the cones of directions between consecutive bounds.
// A single triangle is also tested with two polynomial conditions (coplanarity and equal sines,
// bounded by Bernstein coefficients); a tuple of triangles is retested on pieces of them. Why:
// docs/design.md, "Pruning hierarchy".
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "specpoly/render/scene.hpp"

namespace specpoly::render {

// One specular triangle: positions, vertex normals (need not be unit; the shading normal is their
// barycentric interpolation, as in specpoly::Triangle), eta = int_ior / ext_ior (index behind /
// index in front of the geometric normal (p1 - p0) x (p2 - p0); read for T vertices only, so 1 is
// fine for mirrors), and the caller's id, reported by the traversals. Ids identify triangles
// across trees: consecutive vertices on the same id are skipped.
struct ConeTriangle {
  std::array<Vec, 3> p;
  std::array<Vec, 3> n;
  double eta = 1;
  int id = 0;
};

// Counters, added to (not reset) by each traversal.
struct TraversalStats {
  long long nodes_visited = 0;       // box tests: nodes (k = 1) or tuples of nodes (k > 1)
  long long tuples_tested = 0;       // leaf tuples that passed and went to visit
  long long tuples_culled_leaf = 0;  // leaf tuples tested and culled (or repeating a triangle)
};

// Slack that keeps the hierarchy conservative for the solver's tolerances (query.hpp: a
// barycentric slack of 1e-7 and a law tolerance of 1e-6 on unit directions in double). Raise
// them for float solves (1e-4 and 2e-3 there).
struct ConeTreeOptions {
  double inside_slack = 1e-6;  // each triangle is dilated about its centroid by 1 + 3 * this
  double law_slack = 1e-5;     // tolerated deviation of a unit direction from the exact law
  // Paths with two consecutive vertices closer than this are not wanted (the renderer drops
  // them: below its ray epsilon). A positive value lets the traversal separate triangles that
  // touch, which the cones of directions alone cannot: the segment between them then cannot be
  // arbitrarily short, so its direction stays near the chords between the exact triangles. It
  // takes effect once it is several times the dilation (3 inside_slack times a triangle's size).
  double min_segment = 0;
};

class ConeTree {
 public:
  // Builds a BVH with one triangle per leaf (median split of centroids on the longest axis). Per
  // node: the box of its (dilated) triangles, cones bounding all their shading normals and all
  // their plane normals, and the range of their eta. About 1 KB per triangle.
  explicit ConeTree(std::vector<ConeTriangle> triangles, const ConeTreeOptions& options = {});

  // Every triangle that may hold a vertex with law `letter` ('R' or 'T', else
  // std::invalid_argument) between points a (previous) and b (next): Walter et al. 2009-style
  // culling. visit gets ConeTriangle::id, once per triangle; stats may be null. No allocation;
  // safe to call concurrently.
  void single(const Vec& a, const Vec& b, char letter, const std::function<void(int id)>& visit,
              TraversalStats* stats) const;

  size_t size() const { return triangles_.size(); }
  const ConeTriangle& triangle(size_t i) const { return triangles_[i]; }  // as given

  // Internal layout, public only for the traversals in cone_tree.cpp. A cone is an axis and the
  // cos / sin of its half-angle; 90 degrees or more is stored as cos 0, sin 1 (it culls nothing).
  struct Cone {
    Vec axis;
    double cos, sin;
  };
  struct Node {
    Vec centre;     // box centre
    double radius;  // |half|: the box's bounding sphere about centre
    Cone shading;   // all shading normals
    Cone plane;     // all unit geometric normals
    double eta_lo, eta_hi;
    int child;  // internal: index of the first child (the second is child + 1); leaf: -1
    int leaf;   // leaf: index into leaves(); internal: -1
    Vec half;   // box half extents
  };
  struct Leaf {
    std::array<Vec, 3> p;  // the triangle as given
    std::array<Vec, 3> q;  // the dilated triangle
    std::array<Vec, 3> m;  // its vertex normals (extrapolated like the positions)
    double m_max;          // the largest |m[i]|
    double reach;          // how far a point of q lies from p at most (the dilation)
    Vec g;                 // unit geometric normal
    double eta;
    int id;
  };
  // The two children of an internal node, lane by lane (siblings are tested together).
  struct alignas(16) Pair {
    double cx[2], cy[2], cz[2], radius[2];
    double ax[2], ay[2], az[2], cos_cone[2], sin_cone[2];  // shading
    double gx[2], gy[2], gz[2], gcos[2], gsin[2];          // plane
    double eta_lo[2], eta_hi[2], inv_lo[2], inv_hi[2];     // inv: [1 / eta_hi, 1 / eta_lo]
    int next[2];  // internal child: the index of its children's pair; leaf: ~(its node index)
  };
  const std::vector<Node>& nodes() const { return nodes_; }
  const std::vector<Leaf>& leaves() const { return leaves_; }
  const ConeTreeOptions& options() const { return options_; }

 private:
  void build(std::vector<int>& order, int begin, int end, int index);

  std::vector<ConeTriangle> triangles_;
  std::vector<Node> nodes_;
  std::vector<Pair> pairs_;  // pairs_[(c - 1) / 2]: children c and c + 1
  std::vector<Leaf> leaves_;
  ConeTreeOptions options_;
  int next_ = 0;  // build: the next free node
};

// Every tuple (t1, ..., tk), t_i from trees[i] with law letters[i], that may hold a path
// a -> x1 -> ... -> xk -> b; visit gets the k ids (valid during the call). k = 1 is
// ConeTree::single; k > 1 traverses tuples of nodes (a Path-Cuts-style dual traversal for k = 2),
// always refining the internal node with the largest bounding sphere and testing every vertex's
// law with the direction cones between consecutive bounds; a tuple of leaves is tested for
// segments of at least ConeTreeOptions::min_segment, then retested on pieces of its triangles
// (split in four, up to six levels, at most refine_budget tests: the solve a cull saves should
// outweigh them, so costlier chains warrant more). Tuples with
// equal consecutive ids are skipped; triangles sharing a vertex are rarely separated (their
// direction cones are whole spheres). std::invalid_argument for a letter per tree missing, a null
// tree, a letter other than R and T, or k > 16. Uses a thread_local stack (no allocation once
// warm); safe to call concurrently and from within visit.
void tuples(const std::vector<const ConeTree*>& trees, const std::string& letters, const Vec& a,
            const Vec& b, const std::function<void(const int* ids)>& visit, TraversalStats* stats,
            int refine_budget = 64);

}  // namespace specpoly::render
