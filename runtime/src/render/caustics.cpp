#include "specpoly/render/caustics.hpp"

#include <cmath>

namespace specpoly::render {

Vec caustic_irradiance(const RenderContext& context, const Vec& x, const Vec& facing, int triangle,
                       RenderStats* stats, SearchTimers* timers) {
  Vec total{0, 0, 0};
  for (const PointLight& light : context.scene.lights) {
    for (const std::string& chain : context.chains) {
      const auto paths = find_paths(context.scene, context.rays, context.specular, chain,
                                    light.position, x, triangle, &stats->caustics[chain], timers);
      for (const FoundPath& f : paths) {
        // Light must arrive on the side the point is seen from.
        if (dot(f.path.vertices.back() - x, facing) <= 0) continue;
        const double density = flux_density(context.scene, light.position, f.path, x, facing);
        for (int c = 0; c < 3; ++c) total[c] += light.intensity[c] * f.throughput[c] * density;
      }
    }
  }
  return total;
}

Vec direct_irradiance(const RenderContext& context, const Vec& x, const Vec& facing, int triangle) {
  Vec total{0, 0, 0};
  for (const PointLight& light : context.scene.lights) {
    const Vec to_light = light.position - x;
    const double d2 = dot(to_light, to_light);
    const double cosine = dot(to_light, facing) / std::sqrt(d2);
    if (cosine <= 0 || !context.rays.visible(x, light.position, triangle, -1)) continue;
    total = total + light.intensity * (cosine / d2);
  }
  return total;
}

}  // namespace specpoly::render
