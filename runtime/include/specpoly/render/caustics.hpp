// Caustics: the irradiance a diffuse point receives from each point light through every chain
// type of the scene, each path weighted by its Fresnel throughput and generalised geometry term.
#pragma once

#include "specpoly/render/render_context.hpp"

namespace specpoly::render {

// Irradiance (W/m^2 per channel) at x on triangle `triangle`, whose unit geometric normal facing
// the viewer is `facing`.
Vec caustic_irradiance(const RenderContext& context, const Vec& x, const Vec& facing, int triangle,
                       RenderStats* stats, SearchTimers* timers);

// Unoccluded direct irradiance at x from the point lights.
Vec direct_irradiance(const RenderContext& context, const Vec& x, const Vec& facing, int triangle);

}  // namespace specpoly::render
