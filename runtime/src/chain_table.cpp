#include "specpoly/chain_table.hpp"

#include "registry.hpp"

namespace specpoly {
namespace {

#define SPECPOLY_ENTRY(C)                                           \
  ChainKernels<Scalar>{generated::chain_##C::kName,                 \
                       generated::chain_##C::kLength,               \
                       generated::chain_##C::kInputCount,           \
                       generated::chain_##C::kTermsA,               \
                       generated::chain_##C::kTermsB,               \
                       generated::chain_##C::kExpA,                 \
                       generated::chain_##C::kExpB,                 \
                       generated::chain_##C::kSize,                 \
                       generated::chain_##C::kEntryDegree,          \
                       generated::chain_##C::kDetDegree,            \
                       generated::chain_##C::kFlops,                \
                       generated::chain_##C::kScratch,              \
                       &generated::chain_##C::coefficients<Scalar>, \
                       generated::chain_##C::kBezout<Scalar>,       \
                       generated::chain_##C::kDeterminant<Scalar>},

template <typename Scalar>
const std::vector<ChainKernels<Scalar>>& table() {
  static const std::vector<ChainKernels<Scalar>> entries = {
      SPECPOLY_FOR_EACH_CHAIN(SPECPOLY_ENTRY)};
  return entries;
}

}  // namespace

template <typename Scalar>
const ChainKernels<Scalar>* find_chain(const std::string& name) {
  for (const auto& entry : table<Scalar>()) {
    if (name == entry.name) return &entry;
  }
  return nullptr;
}

std::vector<std::string> generated_chains() {
  std::vector<std::string> names;
  for (const auto& entry : table<double>()) names.emplace_back(entry.name);
  return names;
}

int chain_index(const std::string& name) {
  // Once: the renderer calls the batch API per shading point.
  static const std::vector<std::string> names = generated_chains();
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return -1;
}

template const ChainKernels<float>* find_chain<float>(const std::string&);
template const ChainKernels<double>* find_chain<double>(const std::string&);

}  // namespace specpoly
