// What a found specular path carries: its Fresnel throughput and its generalised geometry term,
// the density of the light's solid angle over the area it lands on (as in manifold exploration).
#pragma once

#include <string>
#include <vector>

#include "specpoly/render/scene.hpp"

namespace specpoly::render {

// A specular path from a point light: vertices[i] on triangles[i] with law letters[i].
struct SpecularPath {
  std::string letters;
  std::vector<int> triangles;
  std::vector<Vec> vertices;
  std::vector<double> u, v;  // barycentrics of each vertex
};

// int_ior / ext_ior of a dielectric triangle (index behind the normal over index in front).
double index_ratio(const Scene& scene, int triangle);

// Outgoing unit direction after law `letter` at shading normal n for incoming unit direction d;
// false on total internal reflection (T) or a degenerate normal.
bool scatter(char letter, const Vec& d, const Vec& n, double eta, Vec* out);

// Per-channel product of the Fresnel factors along light -> path -> end, checking that each
// vertex is crossed (T) or bounced off (R) on the geometric sides its law demands; false if not.
bool path_throughput(const Scene& scene, const Vec& light, const SpecularPath& path, const Vec& end,
                     Vec* throughput);

// |d omega_light / d A|: the light's solid angle per unit area where the path lands on the plane
// through plane_point with normal plane_normal, by central differences of the deterministic
// trace from the light through the path's triangles (extended planes, interpolated normals).
// Irradiance there is intensity * throughput * this. Returns 0 where the trace breaks down.
double flux_density(const Scene& scene, const Vec& light, const SpecularPath& path,
                    const Vec& plane_point, const Vec& plane_normal);

}  // namespace specpoly::render
