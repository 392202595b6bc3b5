// The scalar fallback: the same stage templates at one lane, compiled for the baseline x86-64.
#include "batch/expand_lanes.hpp"
#include "batch/lane_stages.hpp"

namespace specpoly::batch {

LaneStages<double> stages_scalar_double() { return make_stages<double>("scalar"); }
LaneStages<float> stages_scalar_float() { return make_stages<float>("scalar"); }

}  // namespace specpoly::batch
