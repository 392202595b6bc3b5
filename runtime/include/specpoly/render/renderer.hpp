// The deterministic renderer: camera rays continued through specular surfaces to diffuse points,
// where direct light and caustics are gathered, plus glints splatted from camera -> chain -> light.
#pragma once

#include <atomic>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "specpoly/render/embree_scene.hpp"
#include "specpoly/render/path_search.hpp"
#include "specpoly/render/render_stats.hpp"

namespace specpoly::render {

// Pixels [x0, x1) x [y0, y1) of the frame.
struct Tile {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

struct Image {
  Tile tile;
  std::vector<float> rgb;  // row-major over the tile, 3 floats per pixel
  bool complete = true;    // false when cancelled part-way: unfinished rows stay black
};

class PhotonMap;

struct RenderSettings {
  bool dielectric_reflection = false;  // dielectrics also hold R vertices in caustic chains
  int max_camera_bounces = 6;          // specular continuation depth of camera rays
  int samples = 1;                     // per pixel: samples x samples stratified positions
  bool prune = true;                   // false: brute force over every tuple
  bool direct_light = true;            // false: caustics and glints only (reference checks)
  // Reference mode, for checking the deterministic estimators. photons: caustics by density
  // estimation instead of the solver. light_radius > 0: glints from spheres of that radius (same
  // power) hit by camera rays instead of splatted paths.
  const PhotonMap* photons = nullptr;
  double light_radius = 0;
};

// Thrown for a scene the renderer cannot take; the message names the field.
class SceneError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Chains among scene.chains that have no generated kernel in this build.
std::vector<std::string> missing_chains(const Scene& scene);

class Renderer {
 public:
  Renderer(Scene scene, RenderSettings settings);

  // Switches to (or, with nullptr and 0, back from) the reference estimators; photons must
  // outlive the renders.
  void set_reference(const PhotonMap* photons, double light_radius, int samples);
  const EmbreeScene& rays() const { return *rays_; }
  int samples() const { return settings_.samples; }
  bool dielectric_reflection() const { return settings_.dielectric_reflection; }
  ~Renderer();

  // Renders a tile with `threads` threads (0: all cores). rows_done counts finished rows so that
  // another thread can show progress; cancel stops the render between rows.
  Image render(const Tile& tile, int threads, const std::atomic<bool>* cancel,
               std::atomic<long long>* rows_done, RenderStats* stats) const;

  const Scene& scene() const { return scene_; }
  double seconds_setup() const { return seconds_setup_; }

 private:
  Scene scene_;
  RenderSettings settings_;
  std::unique_ptr<EmbreeScene> rays_;
  std::unique_ptr<SpecularSet> specular_;
  double seconds_setup_ = 0;
};

}  // namespace specpoly::render
