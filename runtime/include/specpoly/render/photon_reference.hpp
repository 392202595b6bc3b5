// An independent reference for caustics: photons shot from the point lights, traced through the
// specular surfaces by ray casting with Fresnel-weighted Russian roulette, stored where they land
// on diffuse surfaces, and density-estimated at shading points. It shares no code with the
// specular-polynomial solver, the pruning hierarchy or the generalised geometry term, so agreement
// with the deterministic image checks all three.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "specpoly/render/embree_scene.hpp"

namespace specpoly::render {

struct PhotonSettings {
  long long photons = 1000000;  // per light, aimed at the specular surfaces' bounding sphere
  double radius = 0;            // density-estimation radius; 0: 1/200 of the scene's extent
  std::uint64_t seed = 1;
  bool dielectric_reflection = false;
};

class PhotonMap {
 public:
  // Photons whose specular letters (light first) form one of `chains`.
  PhotonMap(const Scene& scene, const EmbreeScene& rays, const std::vector<std::string>& chains,
            const PhotonSettings& settings, int threads);

  // Caustic irradiance at x, seen from the side of unit normal `facing`.
  Vec irradiance(const Vec& x, const Vec& facing) const;

  long long stored() const { return static_cast<long long>(photons_.size()); }
  double radius() const { return radius_; }

 private:
  struct Photon {
    Vec position, power, direction;  // direction of travel on arrival
    int triangle;
  };
  long long cell_key(const Vec& p) const;

  std::vector<Photon> photons_;
  std::unordered_map<long long, std::vector<int>> grid_;
  double radius_ = 0;
  Vec origin_;
};

}  // namespace specpoly::render
