// What every estimator of a render shares: the scene, its ray queries and its specular set.
#pragma once

#include <string>
#include <vector>

#include "specpoly/render/path_search.hpp"

namespace specpoly::render {

struct RenderContext {
  const Scene& scene;
  const EmbreeScene& rays;
  const SpecularSet& specular;
  const std::vector<std::string>& chains;  // light-first letter order
};

}  // namespace specpoly::render
