// Glints: pure specular paths camera -> chain -> point light, each splatted into the pixel it
// lands in with its measurement contribution (irradiance at the pinhole over the pixel's solid
// angle, so that a glint and a surface of equal brightness read the same).
#pragma once

#include <vector>

#include "specpoly/render/camera.hpp"
#include "specpoly/render/render_context.hpp"

namespace specpoly::render {

struct Splat {
  int x, y;  // pixel
  Vec value;
};

std::vector<Splat> find_glints(const RenderContext& context, const PinholeCamera& camera,
                               RenderStats* stats, SearchTimers* timers);

}  // namespace specpoly::render
