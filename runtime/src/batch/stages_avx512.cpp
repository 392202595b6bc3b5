// AVX-512 lanes (8 doubles, 16 floats); this file alone is compiled with -mavx512f.
#include "batch/expand_lanes.hpp"
#include "batch/lane_stages.hpp"

namespace specpoly::batch {

LaneStages<double> stages_avx512_double() {
  return make_stages<xsimd::batch<double, xsimd::avx512f>>("avx512");
}
LaneStages<float> stages_avx512_float() {
  return make_stages<xsimd::batch<float, xsimd::avx512f>>("avx512");
}

}  // namespace specpoly::batch
