// Every valid specular path of one chain type between two points: pruning-hierarchy traversal,
// the exact solver on each surviving tuple, then sides, visibility and deduplication.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "specpoly/render/cone_tree.hpp"
#include "specpoly/render/embree_scene.hpp"
#include "specpoly/render/path_measure.hpp"
#include "specpoly/render/render_stats.hpp"

namespace specpoly::render {

// The scene's specular triangles, one hierarchy per law letter.
class SpecularSet {
 public:
  // dielectric_reflection: dielectric triangles also hold R vertices. prune false: every tuple
  // goes to the solver (the brute force that the hierarchy must agree with). Paths with
  // consecutive vertices closer than min_segment are dropped (ConeTreeOptions::min_segment).
  SpecularSet(const Scene& scene, bool dielectric_reflection, bool prune = true,
              double min_segment = 0);
  double min_segment() const { return min_segment_; }
  const ConeTree* tree(char letter) const;  // nullptr if no triangle holds that law
  // Number of candidate tuples of a chain (the product of the letters' triangle counts).
  long long tuple_count(const std::string& letters) const;
  // Tuples of a chain that may hold a path a -> ... -> b (all of them without pruning).
  void enumerate(const std::string& letters, const Vec& a, const Vec& b,
                 const std::function<void(const int* ids)>& visit, TraversalStats* stats) const;

 private:
  std::unique_ptr<ConeTree> reflecting_, refracting_;
  bool prune_;
  double min_segment_;
};

struct FoundPath {
  SpecularPath path;
  Vec throughput;  // Fresnel product per channel
};

struct SearchTimers {
  double pruning = 0, solving = 0, validation = 0;
};

// Paths light -> chain `letters` -> end, where end lies on triangle end_triangle (-1: none, as
// for the camera). A path through a shared edge or vertex is returned once; one with consecutive
// vertices closer than set.min_segment() is not returned.
std::vector<FoundPath> find_paths(const Scene& scene, const EmbreeScene& rays,
                                  const SpecularSet& set, const std::string& letters,
                                  const Vec& light, const Vec& end, int end_triangle,
                                  ChainCounts* counts, SearchTimers* timers);

}  // namespace specpoly::render
