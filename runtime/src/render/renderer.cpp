#include "specpoly/render/renderer.hpp"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "specpoly/chain_table.hpp"
#include "specpoly/render/camera.hpp"
#include "specpoly/render/caustics.hpp"
#include "specpoly/render/fresnel.hpp"
#include "specpoly/render/glints.hpp"
#include "specpoly/render/photon_reference.hpp"

namespace specpoly::render {

namespace {

bool finite(const Vec& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

void check(bool ok, const std::string& message) {
  if (!ok) throw SceneError(message);
}

void validate(const Scene& s) {
  check(s.normals.size() == s.positions.size(),
        "normals: " + std::to_string(s.normals.size()) + " rows for " +
            std::to_string(s.positions.size()) + " positions");
  for (size_t i = 0; i < s.positions.size(); ++i) {
    check(finite(s.positions[i]), "positions[" + std::to_string(i) + "]: not finite");
    check(finite(s.normals[i]), "normals[" + std::to_string(i) + "]: not finite");
  }
  check(s.material_of.size() == s.triangles.size(),
        "material_of: " + std::to_string(s.material_of.size()) + " entries for " +
            std::to_string(s.triangles.size()) + " triangles");
  for (size_t t = 0; t < s.triangles.size(); ++t) {
    for (int c = 0; c < 3; ++c)
      check(s.triangles[t][c] >= 0 && s.triangles[t][c] < static_cast<int>(s.positions.size()),
            "triangles[" + std::to_string(t) + "]: vertex index out of range");
    check(s.material_of[t] >= 0 && s.material_of[t] < static_cast<int>(s.materials.size()),
          "material_of[" + std::to_string(t) + "]: material index out of range");
  }
  for (const Material& m : s.materials) {
    if (m.kind == MaterialKind::kDielectric)
      check(m.int_ior > 0 && m.ext_ior > 0 && std::isfinite(m.int_ior) && std::isfinite(m.ext_ior),
            "materials." + m.name + ": int_ior and ext_ior must be finite and > 0");
  }
  for (size_t i = 0; i < s.lights.size(); ++i)
    check(finite(s.lights[i].position) && finite(s.lights[i].intensity),
          "lights[" + std::to_string(i) + "]: not finite");
  const Camera& c = s.camera;
  check(c.width > 0 && c.height > 0, "camera: resolution must be positive");
  check(c.fov > 0 && c.fov < 180, "camera.fov: must lie in (0, 180) degrees");
  check(finite(c.origin) && finite(c.target) && finite(c.up), "camera: not finite");
  const Vec view = c.target - c.origin;
  check(length(view) > 0, "camera: origin equals target");
  check(length(cross(normalize(view), c.up)) > 1e-9 * length(c.up),
        "camera.up: parallel to the view direction");
  for (const std::string& chain : s.chains) {
    check(!chain.empty() && chain.find_first_not_of("RT") == std::string::npos,
          "chains: '" + chain + "' is not a word over R and T");
  }
  const auto missing = missing_chains(s);
  if (!missing.empty()) {
    std::string list;
    for (const auto& m : missing) list += (list.empty() ? "" : ",") + m;
    throw SceneError("chains: " + list + " has no built kernel; generate it with `specpoly " +
                     "generate --scene SCENE` (or `make generate CHAINS=...`)");
  }
}

struct Branch {
  Vec origin, direction, weight;
  int skip, depth;
  char letters[8];  // specular letters so far, camera first
};

Branch extend(const Branch& b, const Vec& origin, const Vec& direction, const Vec& weight,
              int triangle, char letter) {
  Branch next{origin, direction, weight, triangle, b.depth + 1, {}};
  std::copy(b.letters, b.letters + 8, next.letters);
  if (b.depth < 7) next.letters[b.depth] = letter;
  return next;
}

// Distance along unit d from o to the sphere (c, r), or infinity.
double sphere_hit(const Vec& o, const Vec& d, const Vec& c, double r) {
  const Vec oc = o - c;
  const double b = dot(oc, d), q = dot(oc, oc) - r * r;
  const double disc = b * b - q;
  if (disc < 0) return INFINITY;
  const double t = -b - std::sqrt(disc);
  return t > 0 ? t : INFINITY;
}

// Reference glints: radiance of the light spheres a specular camera branch runs into, when the
// light-first letters of the branch form one of the scene's chains.
Vec sphere_lights(const RenderContext& context, double radius, const Branch& b, double t_hit) {
  Vec total{0, 0, 0};
  if (b.depth == 0 || b.depth > 7) return total;
  std::string word(b.letters, b.letters + b.depth);
  std::reverse(word.begin(), word.end());
  if (std::find(context.chains.begin(), context.chains.end(), word) == context.chains.end())
    return total;
  const Vec d = normalize(b.direction);
  for (const PointLight& light : context.scene.lights) {
    if (sphere_hit(b.origin, d, light.position, radius) >= t_hit) continue;
    total = total + light.intensity * (1 / (M_PI * radius * radius));
  }
  return total;
}

// Radiance through one pixel centre: the camera ray split deterministically at specular surfaces
// (both branches of a dielectric), ending at diffuse points lit directly and through caustics.
Vec shade(const RenderContext& context, const RenderSettings& settings, const PinholeCamera& camera,
          double px, double py, RenderStats* stats, SearchTimers* timers) {
  const Scene& scene = context.scene;
  Vec radiance{0, 0, 0};
  Branch stack[32];
  int top = 0;
  stack[top++] = {camera.origin(), camera.direction(px, py), {1, 1, 1}, -1, 0, {}};
  while (top > 0) {
    const Branch b = stack[--top];
    const double t0 = seconds_now();
    const Hit hit = context.rays.intersect(b.origin, b.direction, b.skip);
    if (settings.light_radius > 0) {
      const Vec e = sphere_lights(context, settings.light_radius, b,
                                  hit.triangle < 0 ? INFINITY : hit.t / length(b.direction));
      for (int c = 0; c < 3; ++c) radiance[c] += b.weight[c] * e[c];
    }
    if (hit.triangle < 0) {
      stats->seconds_camera += seconds_now() - t0;
      continue;
    }
    const Vec d = normalize(b.direction);
    const Material& m = scene.materials[scene.material_of[hit.triangle]];
    const Vec ng = geometric_normal(scene, hit.triangle);
    if (m.kind == MaterialKind::kDiffuse) {
      const Vec facing = dot(ng, d) < 0 ? ng : -ng;
      Vec irradiance = settings.direct_light
                           ? direct_irradiance(context, hit.position, facing, hit.triangle)
                           : Vec{0, 0, 0};
      stats->seconds_camera += seconds_now() - t0;
      ++stats->shading_points;
      irradiance =
          irradiance + (settings.photons ? settings.photons->irradiance(hit.position, facing)
                                         : caustic_irradiance(context, hit.position, facing,
                                                              hit.triangle, stats, timers));
      for (int c = 0; c < 3; ++c) radiance[c] += b.weight[c] * m.albedo[c] / M_PI * irradiance[c];
      continue;
    }
    stats->seconds_camera += seconds_now() - t0;
    if (b.depth >= settings.max_camera_bounces || top + 2 > 32) continue;
    const Vec ns = shading_normal(scene, hit.triangle, hit.u, hit.v);
    const double cos_i = std::abs(dot(d, ns));
    Vec reflected;
    scatter('R', d, ns, 1, &reflected);
    if (m.kind == MaterialKind::kConductor) {
      const Vec r = conductor_reflectance(m, cos_i);
      const Vec w{b.weight.x * r.x, b.weight.y * r.y, b.weight.z * r.z};
      stack[top++] = extend(b, hit.position, reflected, w, hit.triangle, 'R');
      continue;
    }
    const bool from_outside = dot(d, ng) < 0;
    const double n_near = from_outside ? m.ext_ior : m.int_ior;
    const double n_far = from_outside ? m.int_ior : m.ext_ior;
    const double f = dielectric_reflectance(m, cos_i, from_outside);
    Vec refracted;
    constexpr double kCutoff = 1e-4;
    const double strongest = std::max({b.weight.x, b.weight.y, b.weight.z});
    if (f * strongest > kCutoff)
      stack[top++] = extend(b, hit.position, reflected, b.weight * f, hit.triangle, 'R');
    if ((1 - f) * strongest > kCutoff && scatter('T', d, ns, m.int_ior / m.ext_ior, &refracted)) {
      // Radiance over n^2 is invariant across the interface.
      const double scale = (1 - f) * (n_near / n_far) * (n_near / n_far);
      stack[top++] = extend(b, hit.position, refracted, b.weight * scale, hit.triangle, 'T');
    }
  }
  return radiance;
}

}  // namespace

std::vector<std::string> missing_chains(const Scene& scene) {
  std::vector<std::string> missing;
  for (const std::string& chain : scene.chains)
    if (!find_chain<double>(chain)) missing.push_back(chain);
  return missing;
}

Renderer::Renderer(Scene scene, RenderSettings settings)
    : scene_(std::move(scene)), settings_(settings) {
  const double t0 = seconds_now();
  validate(scene_);
  rays_ = std::make_unique<EmbreeScene>(scene_);
  // Segments shorter than the ray epsilon are below the scene's resolution.
  specular_ = std::make_unique<SpecularSet>(scene_, settings_.dielectric_reflection,
                                            settings_.prune, rays_->epsilon());
  seconds_setup_ = seconds_now() - t0;
}

Renderer::~Renderer() = default;

void Renderer::set_reference(const PhotonMap* photons, double light_radius, int samples) {
  settings_.photons = photons;
  settings_.light_radius = light_radius;
  if (samples > 0) settings_.samples = samples;
}

Image Renderer::render(const Tile& tile, int threads, const std::atomic<bool>* cancel,
                       std::atomic<long long>* rows_done, RenderStats* stats) const {
  const PinholeCamera camera(scene_.camera);
  const RenderContext context{scene_, *rays_, *specular_, scene_.chains};
  const int width = tile.x1 - tile.x0, height = tile.y1 - tile.y0;
  if (tile.x0 < 0 || tile.y0 < 0 || width <= 0 || height <= 0 || tile.x1 > camera.width() ||
      tile.y1 > camera.height())
    throw SceneError("tile: outside the frame or empty");
  Image image;
  image.tile = tile;
  image.rgb.assign(static_cast<size_t>(width) * height * 3, 0.0f);

  RenderStats total;
  if (settings_.light_radius <= 0) {
    // Glints are found once for the whole frame and kept where they land in this tile, so a
    // tiled render equals a whole one.
    const double t0 = seconds_now();
    SearchTimers timers;
    RenderStats local;
    for (const Splat& s : find_glints(context, camera, &local, &timers)) {
      if (s.x < tile.x0 || s.x >= tile.x1 || s.y < tile.y0 || s.y >= tile.y1) continue;
      float* pixel = &image.rgb[3 * (static_cast<size_t>(s.y - tile.y0) * width + s.x - tile.x0)];
      for (int c = 0; c < 3; ++c) pixel[c] += static_cast<float>(s.value[c]);
      ++local.glint_paths;
    }
    local.seconds_glints = seconds_now() - t0;
    total.add(local);
  }

  std::atomic<bool> stopped{false};
  tbb::enumerable_thread_specific<RenderStats> per_thread;
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(tile.y0, tile.y1, 1), [&](const auto& rows) {
      RenderStats& local = per_thread.local();
      for (int y = rows.begin(); y < rows.end(); ++y) {
        if (cancel && cancel->load(std::memory_order_relaxed)) {
          stopped = true;
          return;
        }
        SearchTimers timers;
        const int n = settings_.samples;
        for (int x = tile.x0; x < tile.x1; ++x) {
          Vec l{0, 0, 0};
          for (int i = 0; i < n * n; ++i) {
            const double sx = x + (i % n + 0.5) / n, sy = y + (i / n + 0.5) / n;
            l = l + shade(context, settings_, camera, sx, sy, &local, &timers) * (1.0 / (n * n));
          }
          float* pixel = &image.rgb[3 * (static_cast<size_t>(y - tile.y0) * width + x - tile.x0)];
          for (int c = 0; c < 3; ++c) pixel[c] += static_cast<float>(l[c]);
          ++local.pixels;
        }
        local.seconds_pruning += timers.pruning;
        local.seconds_solving += timers.solving;
        local.seconds_validation += timers.validation;
        if (rows_done) rows_done->fetch_add(1, std::memory_order_relaxed);
      }
    });
  });
  for (const RenderStats& s : per_thread) total.add(s);
  image.complete = !stopped;
  if (stats) stats->add(total);
  return image;
}

}  // namespace specpoly::render
