// The structure-of-arrays block that the batched stages of the expand solver share: up to
// kMaxLanes tuples of one chain, value k of lane i at [k * lanes + i], so that one aligned load
// gives value k for every lane of a SIMD batch.
//
// This header is what the per-architecture translation units see of the runtime: plain arrays
// and function pointers, no library types, so that they instantiate nothing but templates on
// their own batch types (a non-template inline function compiled with AVX-512 could otherwise be
// the copy the linker keeps for the whole program).
#pragma once

#include "specpoly/chain_table.hpp"
#include "specpoly/vec3.hpp"

namespace specpoly::batch {

inline constexpr int kMaxLanes = 16;  // AVX-512 floats
// Tuples per pass of the stages over a thread's lane groups (a chunk).
inline constexpr int kChunkTuples = 32;

// Per-lane outcome of the batched stages.
enum LaneFlag : unsigned char {
  kLaneOk = 0,
  kLaneDegenerate = 1,       // a or b vanished: no isolated solutions
  kLaneReduced = 2,          // the numerical u-degree dropped: the lane goes the scalar way
  kLaneDetZero = 4,          // det R(v) vanished for every v: a and b share a curve
  kLaneRootsScalar = 8,      // det R(v) has roots the lanes cannot isolate: find_roots takes it
  kLaneValidateScalar = 16,  // a candidate needs the scalar validation's special cases
};

// A tuple's own geometry, for the pack stage and the physics check: value k of lane i at
// [k * lanes + i], from these first rows: start, end, P0, P1, P2, N0, N1, N2 (x, y, z each;
// unnormalised, as the query gives them), then eta.
enum GeometryRow : int {
  kGeoStart = 0,
  kGeoEnd = 3,
  kGeoP0 = 6,
  kGeoP1 = 9,
  kGeoP2 = 12,
  kGeoN0 = 15,
  kGeoN1 = 18,
  kGeoN2 = 21,
  kGeoEta = 24,
  kGeometry = 25,
};

// The u-roots at each v-root give at most two candidates (a is quadratic in u where the
// candidate stage runs).
inline constexpr int kMaxCandidates = 2 * Capacity::kDetDegree;

template <typename Scalar>
struct LaneBlock {
  int lanes = 1;           // SIMD width of the stages that fill this block
  Scalar slack = 0;        // the inside-triangle slack: roots are sought on [-slack, 1 + slack]
  Scalar seed_window = 0;  // u-seeds are sought on [-seed_window, 1 - v + seed_window]
  int newton_steps = 2;    // polish steps per candidate (Options::newton_steps)
  Scalar candidate_tolerance = 0;  // |a|, |b| over their term sizes for a converged candidate
  double inside_tolerance = 0;     // barycentric slack of the physics check
  double law_tolerance = 0;        // largest accepted residual of the law
  alignas(64) double geometry[kGeometry * kMaxLanes];
  // Sized for the chains the lanes run (those with unrolled kernels), not for every chain: at
  // RRR's 1653 terms a and b made a block 510 kB instead of 87 kB (a thread holds four).
  alignas(64) Scalar in[Capacity::kExpandInputs * kMaxLanes];
  alignas(64) Scalar a[Capacity::kExpandTerms * kMaxLanes];
  alignas(64) Scalar b[Capacity::kExpandTerms * kMaxLanes];
  // Storage for the Bézout matrix R(v) as objects of the lane type, which the Bézout stage
  // creates in place and the determinant stage reads: copying it through Scalar arrays was 8% of
  // a T tuple (18 kB per lane group). Nothing else reads it.
  alignas(64) unsigned char r[sizeof(Scalar) * Capacity::kExpandSize * Capacity::kExpandSize *
                              (Capacity::kEntryDegree + 1) * kMaxLanes];
  alignas(64) Scalar det[(Capacity::kDetDegree + 1) * kMaxLanes];
  Scalar roots[kMaxLanes][Capacity::kDetDegree];  // per lane, ascending
  int root_count[kMaxLanes];
  unsigned char flags[kMaxLanes];
  // Polished candidates, per lane in the scalar validation's order (by v-root, then by u-root):
  // whether each converged, and if so (u, v) and (da/du, da/dv, db/du, db/dv) there.
  Scalar cand_u[kMaxLanes][kMaxCandidates], cand_v[kMaxLanes][kMaxCandidates];
  Scalar cand_g[kMaxLanes][kMaxCandidates][4];
  bool cand_ok[kMaxLanes][kMaxCandidates];
  // For converged candidates, the physics check: whether the law holds inside the triangle, its
  // residual, and the surface point.
  bool cand_valid[kMaxLanes][kMaxCandidates];
  double cand_residual[kMaxLanes][kMaxCandidates];
  Vec3<double> cand_x[kMaxLanes][kMaxCandidates];
  int cand_count[kMaxLanes];
};

// The batched stages of one architecture, for chain `chain` (its index in
// SPECPOLY_FOR_EACH_CHAIN; only chains with unrolled kernels, but for systems). Each reads what the
// one before wrote into the block.
template <typename Scalar>
struct LaneStages {
  const char* arch;
  int lanes;
  void (*pack)(int chain, LaneBlock<Scalar>& block);
  void (*coefficients)(int chain, LaneBlock<Scalar>& block);
  void (*bezout)(int chain, LaneBlock<Scalar>& block);
  void (*determinant)(int chain, LaneBlock<Scalar>& block);
  void (*roots)(int chain, LaneBlock<Scalar>& block);
  // The candidate stage takes a chunk's `count` groups at once: it packs their candidates into
  // its batches.
  void (*candidates)(int chain, LaneBlock<Scalar>* const* groups, int count);
  // The coefficient kernels of up to `lanes` systems of one multi-vertex chain (the bisection
  // solver's), inputs and outputs one system after another in the scalar kernels' layout, the
  // same bits as those kernels; false for one-vertex chains.
  bool (*systems)(int chain, int count, const Scalar* in, Scalar* a, Scalar* b);
};

}  // namespace specpoly::batch
