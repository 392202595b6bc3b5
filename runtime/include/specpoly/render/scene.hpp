// The renderer's view of a scene: flat triangle arrays with one material per triangle, point
// lights and a pinhole camera. Loading, tessellation and transforms happen before this (Python).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "specpoly/vec3.hpp"

namespace specpoly::render {

using Vec = Vec3<double>;

enum class MaterialKind { kDiffuse, kConductor, kDielectric };

struct Material {
  std::string name;
  MaterialKind kind = MaterialKind::kDiffuse;
  Vec albedo{0.5, 0.5, 0.5};            // diffuse
  Vec specular{1, 1, 1};                // conductor and dielectric: a scale on the Fresnel term
  bool complex_ior = false;             // conductor: false is a perfect mirror (Fresnel 1)
  Vec eta{0, 0, 0}, k{0, 0, 0};         // conductor: complex index per RGB channel
  double int_ior = 1.5, ext_ior = 1.0;  // dielectric: inside (behind the normal), outside
};

struct PointLight {
  Vec position;
  Vec intensity;  // W/sr per RGB channel
};

struct Camera {
  Vec origin, target, up;
  double fov = 40;  // degrees, horizontal
  int width = 256, height = 256;
};

struct Scene {
  std::vector<Vec> positions, normals;  // per vertex; normals need not be unit
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> material_of;  // per triangle, an index into materials
  std::vector<Material> materials;
  std::vector<PointLight> lights;
  Camera camera;
  std::vector<std::string> chains;  // chain types to render, e.g. {"T"} or {"R", "RR"}
};

}  // namespace specpoly::render
