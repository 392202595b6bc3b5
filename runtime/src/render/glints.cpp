#include "specpoly/render/glints.hpp"

#include <cmath>

namespace specpoly::render {

std::vector<Splat> find_glints(const RenderContext& context, const PinholeCamera& camera,
                               RenderStats* stats, SearchTimers* timers) {
  std::vector<Splat> splats;
  const Vec& eye = camera.origin();
  for (const PointLight& light : context.scene.lights) {
    for (const std::string& chain : context.chains) {
      const auto paths = find_paths(context.scene, context.rays, context.specular, chain,
                                    light.position, eye, -1, &stats->glints[chain], timers);
      for (const FoundPath& f : paths) {
        const Vec& last = f.path.vertices.back();
        double px, py;
        if (!camera.project(last, &px, &py)) continue;
        const Vec arrival = normalize(eye - last);
        const double density = flux_density(context.scene, light.position, f.path, eye, arrival);
        const double weight = density / camera.pixel_solid_angle(last - eye);
        Splat s{static_cast<int>(std::floor(px)), static_cast<int>(std::floor(py)), {0, 0, 0}};
        for (int c = 0; c < 3; ++c) s.value[c] = light.intensity[c] * f.throughput[c] * weight;
        splats.push_back(s);
      }
    }
  }
  return splats;
}

}  // namespace specpoly::render
