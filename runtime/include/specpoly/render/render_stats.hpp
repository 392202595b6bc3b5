// What a render did: tuple counts per chain type and thread-seconds per phase.
#pragma once

#include <chrono>
#include <map>
#include <string>

namespace specpoly::render {

// A monotonic clock in seconds, for the per-phase timers.
inline double seconds_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct ChainCounts {
  long long tuples_all = 0;     // every tuple of candidate triangles, over all end-point pairs
  long long tuples_tested = 0;  // tuples the pruning hierarchy reached at its leaves
  long long tuples_solved = 0;  // tuples that survived pruning and went to the solver
  long long paths_found = 0;    // paths the solver returned
  long long paths_valid = 0;  // distinct paths that passed the side, visibility and measure checks

  void add(const ChainCounts& o) {
    tuples_all += o.tuples_all;
    tuples_tested += o.tuples_tested;
    tuples_solved += o.tuples_solved;
    paths_found += o.paths_found;
    paths_valid += o.paths_valid;
  }
};

struct RenderStats {
  // Thread-seconds (summed over threads) in each phase.
  double seconds_camera = 0;      // camera rays, their specular continuation, direct light
  double seconds_pruning = 0;     // hierarchy traversal, excluding the solves it triggers
  double seconds_solving = 0;     // specpoly::solve on surviving tuples
  double seconds_validation = 0;  // sides, visibility and the generalised geometry term
  double seconds_glints = 0;      // the whole camera -> chain -> light search
  long long pixels = 0;
  long long shading_points = 0;  // diffuse points where caustics were gathered
  long long glint_paths = 0;     // glint paths splatted into this render's pixels
  std::map<std::string, ChainCounts> caustics, glints;

  void add(const RenderStats& o) {
    seconds_camera += o.seconds_camera;
    seconds_pruning += o.seconds_pruning;
    seconds_solving += o.seconds_solving;
    seconds_validation += o.seconds_validation;
    seconds_glints += o.seconds_glints;
    pixels += o.pixels;
    shading_points += o.shading_points;
    glint_paths += o.glint_paths;
    for (const auto& [k, v] : o.caustics) caustics[k].add(v);
    for (const auto& [k, v] : o.glints) glints[k].add(v);
  }
};

}  // namespace specpoly::render
