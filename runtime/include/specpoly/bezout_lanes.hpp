// det R(v) at many v at once: R the Chionh-Zhang-Goldman Bézout matrix of a(., v) and b(., v),
// built and factorised with one v per SIMD lane. The uniform scan of the bisection solver knows
// all its sample points in advance, and lanes make its LU factorisations several times cheaper
// than one matrix at a time, whose short rows leave vector units idle.
#pragma once

#include <limits>
#include <vector>

#include "specpoly/coefficient_rows.hpp"

namespace specpoly {

// A determinant as its sign and binary logarithm: those of the 20x20 to 60x60 Bézout matrices of
// multi-vertex chains leave the floating-point range long before their sign stops meaning much.
template <typename Scalar>
struct SignedLog {
  int sign = 0;  // 0: a zero pivot column (singular to working precision)
  Scalar log2 = -std::numeric_limits<Scalar>::infinity();
};

// n at most this (the elimination's storage is sized per call, this bounds the work).
inline constexpr int kMaxOrder = 256;

// Values of v per batch: a call costs the same for any count up to this.
template <typename Scalar>
constexpr int bezout_lane_count() {
  return int(64 / sizeof(Scalar));
}

// The widest lane register this CPU runs (bytes: 64 with AVX-512, 32 with AVX2, else 16).
int native_vector_bytes();

// A row order for the elimination, handed from call to call of one scan. Partial pivoting's
// search for every pivot, and its exchanges, took a third of a determinant's time (RR's 15 x 15:
// 0.317 -> 0.204 us per value without them, on the AVX2 EPYC), while nearby v mostly pivot alike.
// With a hint the elimination is threshold pivoting that prefers the hint's order: at step k, row
// k stays the pivot row in every lane where its entry is at least kPivotThreshold of the largest
// below it, so no multiplier exceeds 1 / kPivotThreshold (sparse direct solvers use the same
// bound; 0.01 is MA57's default). Only a step where some lane's entry falls short searches, and
// only those lanes exchange rows: 2-3% of RR's, RT's and TR's steps. Empty at first: the first
// batch of values pivots partially, and the last of them gives the hint its order.
struct PivotHint {
  std::vector<int> rows;  // rows[i]: the row of R eliminated i-th
  int sign = 1;           // that order's parity
};
inline constexpr double kPivotThreshold = 0.01;

// out[k] = sign and log2 |det R(v[k])| for k < count; n is the Bézout size (<= kMaxOrder).
// vector_bytes: the lanes' register width, 16, 32 or 64 up to what the CPU has (0: the widest);
// every width gives the same bits, the others are there to test that. hint: see PivotHint (null:
// partial pivoting throughout); the answers then depend on the hint, but never on the width.
void bezout_determinants(const Rows<double>& a, const Rows<double>& b, int n, const double* v,
                         int count, SignedLog<double>* out, int vector_bytes = 0,
                         PivotHint* hint = nullptr);
void bezout_determinants(const Rows<float>& a, const Rows<float>& b, int n, const float* v,
                         int count, SignedLog<float>* out, int vector_bytes = 0,
                         PivotHint* hint = nullptr);

// The matrices R(v[k]) themselves, row-major, n * n values each: the same assembly as above (the
// baseline instruction set), for verification against an exact Bézout matrix.
template <typename Scalar>
void bezout_matrices(const Rows<Scalar>& a, const Rows<Scalar>& b, int n, const Scalar* v,
                     int count, Scalar* out);

}  // namespace specpoly
