// The checks every solve makes of a query's geometry before solving it: a NaN or infinite
// coordinate, a zero normal, a zero-area triangle or an index ratio that is not finite and > 0 is
// an error naming its field, never a silently empty answer (such a tuple's coefficients vanish,
// and it would come back "degenerate" with no paths). The JSON front end (query.py) makes the
// same checks under its own names; scenes drop zero-area triangles with the same criterion
// (scene/meshes.py) before the renderer queues any tuple.
#pragma once

#include "specpoly/query.hpp"
#include "specpoly/solver.hpp"

namespace specpoly {

// Throws QueryError for the first bad value of q. row < 0: a single query, whose fields are
// named start, end, triangles[k] and eta[k]; row >= 0: tuple `row` of a batch, named as the batch
// arrays are (starts[row], ends[row], triangles[row, k], eta[row, k]).
void check_query_geometry(const Query& q, long row = -1);

// Whether check_query_geometry would pass q, without building a message: the batch API's threads
// test their own tuples, and the first bad one is reported by the throwing check afterwards.
bool query_geometry_ok(const Query& q);

}  // namespace specpoly
