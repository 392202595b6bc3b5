// The runtime's view of the generated kernels: one entry per generated chain, looked up by name.
#pragma once

#include <string>
#include <vector>

#include "registry.hpp"

namespace specpoly {

template <typename Scalar>
struct ChainKernels {
  const char* name;
  int length;
  int input_count;
  int terms_a, terms_b;
  const int (*exp_a)[2];
  const int (*exp_b)[2];
  int size, entry_degree, det_degree, flops;
  int scratch;  // temporaries the kernels need in their last argument
  void (*coefficients)(const Scalar*, Scalar*, Scalar*, Scalar*);
  // Unrolled Bézout and determinant; nullptr for chains whose matrix is built at each v.
  void (*bezout)(const Scalar*, const Scalar*, Scalar*, Scalar*);
  void (*determinant)(const Scalar*, Scalar*, Scalar*);
};

// Capacities of fixed-size scratch arrays: every generated chain fits, and so does a reduced-degree
// determinant (its degree never exceeds the generated one's bound).
struct Capacity {
  static constexpr int kInputs = generated::kMaxInputs;
  static constexpr int kScratch = generated::kMaxScratch;
  static constexpr int kTerms = generated::kMaxTerms;
  static constexpr int kSize = generated::kMaxSize;  // u-degree of any chain
  static constexpr int kVDegree = generated::kMaxDegree;
  // Only chains with unrolled kernels store whole Bézout matrices and determinants.
  static constexpr int kExpandSize = generated::kMaxExpandSize;
  static constexpr int kEntryDegree = generated::kMaxEntryDegree;
  static constexpr int kDetDegree = generated::kMaxDetDegree;
  static constexpr int kReducedDetDegree = generated::kMaxReducedDetDegree;
  static constexpr int kExpandInputs = generated::kMaxExpandInputs;
  static constexpr int kExpandTerms = generated::kMaxExpandTerms;
};

// nullptr when the chain has no generated kernels.
template <typename Scalar>
const ChainKernels<Scalar>* find_chain(const std::string& name);

std::vector<std::string> generated_chains();

// The chain's position in generated_chains() (and SPECPOLY_FOR_EACH_CHAIN); -1 if not generated.
int chain_index(const std::string& name);

}  // namespace specpoly
