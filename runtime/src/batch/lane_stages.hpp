// The batched stages each architecture provides, and the choice among them at run time.
#pragma once

#include <string>

#include "batch/lane_block.hpp"

namespace specpoly::batch {

// Defined in one translation unit each, compiled with that instruction set (stages_*.cpp).
LaneStages<double> stages_scalar_double();
LaneStages<float> stages_scalar_float();
LaneStages<double> stages_avx2_double();
LaneStages<float> stages_avx2_float();
LaneStages<double> stages_avx512_double();
LaneStages<float> stages_avx512_float();

// "auto" (the widest this processor runs), "avx512", "avx2" or "scalar"; an architecture the
// processor lacks throws QueryError.
template <typename Scalar>
LaneStages<Scalar> select_stages(const std::string& arch);

// The architecture "auto" picks on this processor.
std::string best_arch();

}  // namespace specpoly::batch
