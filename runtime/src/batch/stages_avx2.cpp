// AVX2 + FMA lanes (4 doubles, 8 floats); this file alone is compiled with -mavx2 -mfma.
#include "batch/expand_lanes.hpp"
#include "batch/lane_stages.hpp"

namespace specpoly::batch {

LaneStages<double> stages_avx2_double() {
  return make_stages<xsimd::batch<double, xsimd::fma3<xsimd::avx2>>>("avx2");
}
LaneStages<float> stages_avx2_float() {
  return make_stages<xsimd::batch<float, xsimd::fma3<xsimd::avx2>>>("avx2");
}

}  // namespace specpoly::batch
