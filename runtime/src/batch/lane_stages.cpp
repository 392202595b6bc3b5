// Run-time choice of the batched stages: the widest instruction set that both the processor
// (cpuid, through xsimd) and the build support.
#include "batch/lane_stages.hpp"

#include <xsimd/xsimd.hpp>

#include "specpoly/solver.hpp"

namespace specpoly::batch {
namespace {

bool has_avx512() { return xsimd::available_architectures().avx512f != 0; }
bool has_avx2() { return xsimd::available_architectures().fma3_avx2 != 0; }

template <typename Scalar>
struct Table;
template <>
struct Table<double> {
  static LaneStages<double> scalar() { return stages_scalar_double(); }
  static LaneStages<double> avx2() { return stages_avx2_double(); }
  static LaneStages<double> avx512() { return stages_avx512_double(); }
};
template <>
struct Table<float> {
  static LaneStages<float> scalar() { return stages_scalar_float(); }
  static LaneStages<float> avx2() { return stages_avx2_float(); }
  static LaneStages<float> avx512() { return stages_avx512_float(); }
};

}  // namespace

std::string best_arch() { return has_avx512() ? "avx512" : (has_avx2() ? "avx2" : "scalar"); }

template <typename Scalar>
LaneStages<Scalar> select_stages(const std::string& arch) {
  const std::string chosen = arch == "auto" ? best_arch() : arch;
  if (chosen == "scalar") return Table<Scalar>::scalar();
  if (chosen == "avx2") {
    if (!has_avx2()) throw QueryError("arch: this processor has no AVX2 + FMA");
    return Table<Scalar>::avx2();
  }
  if (chosen == "avx512") {
    if (!has_avx512()) throw QueryError("arch: this processor has no AVX-512");
    return Table<Scalar>::avx512();
  }
  throw QueryError("arch: unknown value '" + arch + "' (expected auto, avx512, avx2 or scalar)");
}

template LaneStages<double> select_stages<double>(const std::string&);
template LaneStages<float> select_stages<float>(const std::string&);

}  // namespace specpoly::batch
