// Solving one tuple of triangles for every admissible specular path of a chain.
#pragma once

#include <stdexcept>
#include <string>

#include "specpoly/query.hpp"

namespace specpoly {

// Thrown for a query the solver cannot take (unknown chain, wrong triangle count, ...).
class QueryError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

template <typename Scalar>
Result solve(const Query& query, const Options& options = {});

Result solve(const Query& query, Precision precision, const Options& options = {});

}  // namespace specpoly
