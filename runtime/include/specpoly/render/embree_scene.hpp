// Every ray query of the renderer, answered by Embree 3 over the scene's triangles.
#pragma once

#include <embree3/rtcore.h>

#include <limits>

#include "specpoly/render/scene.hpp"

namespace specpoly::render {

struct Hit {
  int triangle = -1;  // -1: the ray left the scene
  double t = 0;
  double u = 0, v = 0;  // barycentrics on the hit triangle, recomputed in double
  Vec position;
};

class EmbreeScene {
 public:
  explicit EmbreeScene(const Scene& scene);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  // Nearest hit along origin + t dir (dir need not be unit), t in (epsilon, t_max), ignoring the
  // triangle `skip` (the one the ray leaves from).
  Hit intersect(const Vec& origin, const Vec& dir, int skip = -1,
                double t_max = std::numeric_limits<double>::infinity()) const;

  // Whether the open segment a-b is free of triangles other than skip_a and skip_b, the path's
  // own vertices at its ends (their neighbours sharing the vertex are passed over by epsilon).
  bool visible(const Vec& a, const Vec& b, int skip_a, int skip_b) const;

  double epsilon() const { return epsilon_; }  // a length below the scene's resolution

 private:
  static constexpr int kMiss = -1, kGaveUp = -2;
  // The first triangle other than skip_a and skip_b along unit d with t in (t_near, t_far), its
  // float distance in *t; kMiss, or kGaveUp after many skipped hits (treated as blocked).
  int first_hit(const Vec& origin, const Vec& d, double t_near, double t_far, int skip_a,
                int skip_b, double* t) const;

  const Scene& scene_;
  RTCDevice device_ = nullptr;
  RTCScene rtc_ = nullptr;
  double epsilon_ = 1e-6;
  Vec centre_{0, 0, 0};  // Embree's origin, in scene coordinates
};

// Barycentrics (u, v) of p projected onto the plane of triangle t of the scene.
void barycentrics(const Scene& scene, int triangle, const Vec& p, double* u, double* v);

// Interpolated unit shading normal of triangle t at (u, v).
Vec shading_normal(const Scene& scene, int triangle, double u, double v);

// Unit geometric normal of triangle t, oriented like its vertex normals.
Vec geometric_normal(const Scene& scene, int triangle);

}  // namespace specpoly::render
