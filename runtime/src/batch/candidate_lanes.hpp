// The candidate stage of the expand solver in SIMD lanes: the u-roots of a(u, v) at each root v
// of det R(v), and the Newton polish of each (u, v) on (a, b). These were half of a batched R or
// T tuple when they ran per tuple (Phases::validate).
//
// Lanes here are candidates, not tuples: the (tuple, v-root) pairs of all the lane groups of a
// chunk, and then their (u, v) seeds, are packed densely into batches, so that a tuple with four
// roots does not leave the other lanes idle, nor does a group whose last batch is part full. Each
// lane repeats the scalar path's operations in its order (find_roots' closed-form quadratic,
// Bivariate::evaluate, newton_polish), so a candidate's bits do not depend on its neighbours. What
// the scalar path treats specially is not repeated: a tuple where a u-polynomial is rounding noise,
// or a u-root may sit at an interval end or be a tangency, is flagged kLaneValidateScalar, and
// Phases::validate takes the whole tuple.
#pragma once

#include <algorithm>
#include <limits>
#include <utility>

#include "batch/lane_block.hpp"
#include "specpoly/polish_rules.hpp"
#include "specpoly/simd/lanes.hpp"
#include "specpoly/vertex_law.hpp"

namespace specpoly::batch {

// Largest exponent of u (column 0) or v (column 1) in an exponent table.
template <int kTerms>
constexpr int max_exponent(const int (&e)[kTerms][2], int column) {
  int m = 0;
  for (int t = 0; t < kTerms; ++t) m = e[t][column] > m ? e[t][column] : m;
  return m;
}

template <typename B, typename K>
struct CandidateLanes {
  using L = simd::Lanes<B>;
  using S = typename L::Scalar;
  using M = typename L::Mask;
  static constexpr int kW = L::kSize;
  static constexpr int kDuA = max_exponent<K::kTermsA>(K::kExpA, 0);
  static constexpr int kDvA = max_exponent<K::kTermsA>(K::kExpA, 1);
  static constexpr int kDuB = max_exponent<K::kTermsB>(K::kExpB, 0);
  static constexpr int kDvB = max_exponent<K::kTermsB>(K::kExpB, 1);
  // The scalar path takes u from a when its u-degree is the lower one; quadratic is closed form.
  static constexpr bool kQuadraticA = kDuA == 2 && kDuA <= kDuB;
  static constexpr int kMaxSlots = kChunkTuples * K::kDetDegree;

  // One of the two polynomials with its exponents as constants, so that the term loops below
  // unroll into straight-line code on registers (a runtime-indexed row would live in memory).
  template <bool kA>
  struct Poly {
    static constexpr int kTerms = kA ? K::kTermsA : K::kTermsB;
    static constexpr int kDu = kA ? kDuA : kDuB;
    static constexpr int kDv = kA ? kDvA : kDvB;
    static constexpr int u(int t) {
      if constexpr (kA)
        return K::kExpA[t][0];
      else
        return K::kExpB[t][0];
    }
    static constexpr int v(int t) {
      if constexpr (kA)
        return K::kExpA[t][1];
      else
        return K::kExpB[t][1];
    }
  };
  using PolyA = Poly<true>;
  using PolyB = Poly<false>;

  // Bivariate::evaluate's rows, term by term in its order (a left-to-right fold).
  template <typename P, size_t... I>
  static void rows(const B* c, const B* pv, const B* dpv, B* row, B* row_v, B* row_abs,
                   std::index_sequence<I...>) {
    ((row[P::u(I)] = row[P::u(I)] + c[I] * pv[P::v(I)],
      row_v[P::u(I)] = row_v[P::u(I)] + c[I] * dpv[P::v(I)],
      row_abs[P::u(I)] = row_abs[P::u(I)] + L::abs(c[I] * pv[P::v(I)])),
     ...);
  }

  // Bivariate::evaluate's arithmetic, in its order: f, df/du, df/dv and sum |c u^i v^j|.
  template <typename P>
  static void evaluate(const B* c, B u, B v, B& f, B& fu, B& fv, B& size) {
    constexpr int kDu = P::kDu, kDv = P::kDv;
    B pv[kDv + 1], dpv[kDv + 1], row[kDu + 1], row_v[kDu + 1], row_abs[kDu + 1];
    for (int i = 0; i <= kDu; ++i) row[i] = row_v[i] = row_abs[i] = B(S(0));
    pv[0] = B(S(1));
    dpv[0] = B(S(0));
    for (int j = 1; j <= kDv; ++j) {
      dpv[j] = B(S(j)) * pv[j - 1];
      pv[j] = pv[j - 1] * v;
    }
    rows<P>(c, pv, dpv, row, row_v, row_abs, std::make_index_sequence<P::kTerms>{});
    const B au = L::abs(u);
    f = row[kDu];
    fv = row_v[kDu];
    size = row_abs[kDu];
    fu = B(S(0));
    for (int i = kDu - 1; i >= 0; --i) {
      fu = fu * u + f;
      f = f * u + row[i];
      fv = fv * u + row_v[i];
      size = size * au + row_abs[i];
    }
  }

  // Tuple t of a chunk is lane t % kMaxLanes of its group t / kMaxLanes.
  static LaneBlock<S>& group(LaneBlock<S>* const* groups, int t) { return *groups[t / kMaxLanes]; }

  // Values k of an SoA array of the groups (`row` picks it: a, b or geometry) for the tuples
  // t[0..width) of a batch of lane type X, set up once per batch: where the tuples share one
  // group, its row is read as a lane group's (in registers on AVX-512), else lane by lane.
  template <typename X>
  struct Gather {
    using LX = simd::Lanes<X>;
    using SX = typename LX::Scalar;
    static constexpr int kWX = LX::kSize;
    const SX* first;    // the group's array, when the tuples share one
    const SX* at[kWX];  // each tuple's value 0
    int lane[kWX];
    int lanes;
    bool one_group = true;
    template <typename Row>
    Gather(LaneBlock<S>* const* groups, Row row, const int* t) {
      const int g0 = t[0] / kMaxLanes;
      lanes = groups[g0]->lanes;
      first = row(*groups[g0]);
      for (int i = 0; i < kWX; ++i) {
        one_group &= t[i] / kMaxLanes == g0;
        lane[i] = t[i] % kMaxLanes;
        at[i] = row(group(groups, t[i])) + lane[i];
      }
    }
    X operator()(int k) const {
      if (one_group) return LX::gather_row(first + k * lanes, lanes, lane);
      alignas(64) SX tmp[kWX];
      for (int i = 0; i < kWX; ++i) tmp[i] = at[i][k * lanes];
      return LX::load(tmp);
    }
  };
  static const S* row_a(const LaneBlock<S>& g) { return g.a; }
  static const S* row_b(const LaneBlock<S>& g) { return g.b; }
  static const double* row_geometry(const LaneBlock<S>& g) { return g.geometry; }

  static B load(const S* p) { return L::load(p); }

  // The candidate stage of the `count` lane groups of a chunk, its batches packed across them.
  static void candidates(LaneBlock<S>* const* groups, int count) {
    for (int g = 0; g < count; ++g)
      for (int l = 0; l < groups[g]->lanes; ++l) groups[g]->cand_count[l] = 0;
    if constexpr (!kQuadraticA) {
      for (int g = 0; g < count; ++g)
        for (int l = 0; l < groups[g]->lanes; ++l) groups[g]->flags[l] |= kLaneValidateScalar;
    } else {
      // (tuple, v) for every root of every tuple that validation would see, in its order.
      alignas(64) S slot_v[kMaxSlots + kW];
      int slot_tuple[kMaxSlots + kW];
      int slots = 0;
      for (int g = 0; g < count; ++g) {
        const LaneBlock<S>& blk = *groups[g];
        for (int l = 0; l < blk.lanes; ++l) {
          if (blk.flags[l] & (kLaneReduced | kLaneDegenerate)) continue;
          for (int r = 0; r < blk.root_count[l]; ++r) {
            slot_tuple[slots] = g * kMaxLanes + l;
            slot_v[slots++] = blk.roots[l][r];
          }
        }
      }
      if (slots == 0) return;
      Seeds seeds;
      for (int base = 0; base < slots; base += kW) {
        // Lanes past the last slot repeat it: valid data whose answers are dropped.
        for (int i = slots; i < base + kW; ++i) {
          slot_tuple[i] = slot_tuple[slots - 1];
          slot_v[i] = slot_v[slots - 1];
        }
        alignas(64) S r0[kW], r1[kW];
        alignas(64) bool has0[kW], has1[kW], special[kW];
        u_roots(groups, slot_tuple + base, load(slot_v + base), r0, r1, has0, has1, special);
        for (int i = 0; i < kW && base + i < slots; ++i) {
          const int t = slot_tuple[base + i];
          LaneBlock<S>& blk = group(groups, t);
          const int l = t % kMaxLanes;
          if (special[i]) {
            blk.flags[l] |= kLaneValidateScalar;
            continue;
          }
          for (int k = 0; k < 2; ++k)
            if (k == 0 ? has0[i] : has1[i])
              seeds.add(t, blk.cand_count[l]++, k == 0 ? r0[i] : r1[i], slot_v[base + i]);
        }
      }
      // add_candidate's two polishes: the default steps, then more for a candidate left near a
      // root but unconverged (a near-double root, where Newton only halves the error per step).
      Seeds retry;
      polish_all(groups, seeds, groups[0]->newton_steps, &retry);
      polish_all(groups, retry, kMorePolishSteps, nullptr);
      check_all(groups, count);
    }
  }

  // The physics check of every converged candidate, in double lanes of this architecture.
  static void check_all(LaneBlock<S>* const* groups, int count) {
    using D = typename simd::DoubleLanes<B>::type;
    using LD = simd::Lanes<D>;
    constexpr int kWD = LD::kSize;
    const LaneBlock<S>& settings = *groups[0];
    int tuple[kChunkTuples * kMaxCandidates + kWD], slot[kChunkTuples * kMaxCandidates + kWD];
    int n = 0;
    for (int g = 0; g < count; ++g)
      for (int l = 0; l < groups[g]->lanes; ++l)
        for (int c = 0; c < groups[g]->cand_count[l]; ++c)
          if (groups[g]->cand_ok[l][c]) tuple[n] = g * kMaxLanes + l, slot[n++] = c;
    for (int base = 0; base < n; base += kWD) {
      alignas(64) double u[kWD], v[kWD];
      int index[kWD];
      for (int i = 0; i < kWD; ++i) {
        const int k = std::min(base + i, n - 1);
        index[i] = tuple[k];
        const LaneBlock<S>& own = group(groups, tuple[k]);
        u[i] = double(own.cand_u[tuple[k] % kMaxLanes][slot[k]]);
        v[i] = double(own.cand_v[tuple[k] % kMaxLanes][slot[k]]);
      }
      D geo[kGeometry];
      const Gather<D> geometry(groups, row_geometry, index);
      for (int g = 0; g < kGeometry; ++g) geo[g] = geometry(g);
      auto vec = [&](int g) { return Vec3<D>{geo[g], geo[g + 1], geo[g + 2]}; };
      const D du = LD::load(u), dv = LD::load(v);
      const D tol(settings.inside_tolerance);
      // inside_triangle; comparisons also reject non-finite (u, v).
      const auto inside = du >= -tol && dv >= -tol && du + dv <= D(1.0) + tol;
      const Vec3<D> p0 = vec(kGeoP0), p1 = vec(kGeoP1), p2 = vec(kGeoP2);
      const Vec3<D> x = barycentric(p0, p1, p2, du, dv);
      const LawCheck<D> law = check_law(K::kRefract, vec(kGeoStart), x, vec(kGeoEnd), p0, p1, p2,
                                        barycentric(vec(kGeoN0), vec(kGeoN1), vec(kGeoN2), du, dv),
                                        geo[kGeoEta], D(settings.law_tolerance));
      alignas(64) bool valid[kWD];
      alignas(64) double residual[kWD], px[3][kWD];
      LD::store_mask(inside && law.valid, valid);
      LD::store(law.residual, residual);
      LD::store(x.x, px[0]);
      LD::store(x.y, px[1]);
      LD::store(x.z, px[2]);
      for (int i = 0; i < kWD && base + i < n; ++i) {
        LaneBlock<S>& own = group(groups, tuple[base + i]);
        const int l = tuple[base + i] % kMaxLanes, c = slot[base + i];
        own.cand_valid[l][c] = valid[i];
        own.cand_residual[l][c] = residual[i];
        own.cand_x[l][c] = Vec3<double>{px[0][i], px[1][i], px[2][i]};
      }
    }
  }

  // Seeds of the polish: tuple (of the chunk), position in its candidate list, and (u, v).
  struct Seeds {
    int count = 0;
    int tuple[2 * kMaxSlots + kW], slot[2 * kMaxSlots + kW];
    alignas(64) S u[2 * kMaxSlots + kW], v[2 * kMaxSlots + kW];
    void add(int t, int position, S su, S sv) {
      tuple[count] = t;
      slot[count] = position;
      u[count] = su;
      v[count++] = sv;
    }
  };

  static void polish_all(LaneBlock<S>* const* groups, Seeds& seeds, int steps, Seeds* retry) {
    const int n = seeds.count;
    for (int base = 0; base < n; base += kW) {
      for (int i = n; i < base + kW; ++i) {
        seeds.tuple[i] = seeds.tuple[n - 1];
        seeds.slot[i] = seeds.slot[n - 1];
        seeds.u[i] = seeds.u[n - 1];
        seeds.v[i] = seeds.v[n - 1];
      }
      polish(groups, seeds.tuple + base, seeds.slot + base, load(seeds.u + base),
             load(seeds.v + base), std::min(kW, n - base), steps, retry);
    }
  }

  // find_roots(a(., v), 2, -w, 1 - v + w), w the seed window, where its outcome is clear-cut;
  // `special` where the scalar path may differ (its root-at-boundary, tangency and degree-drop
  // rules).
  static void u_roots(LaneBlock<S>* const* groups, const int* tuple, B v, S* r0_out, S* r1_out,
                      bool* has0_out, bool* has1_out, bool* special_out) {
    constexpr S eps = std::numeric_limits<S>::epsilon();
    const B zero(S(0)), one(S(1)), two(S(2)), half(S(0.5));
    B c[3] = {zero, zero, zero};
    {
      const Gather<B> coefficient(groups, row_a, tuple);
      B pv[kDvA + 1];
      pv[0] = one;
      for (int j = 1; j <= kDvA; ++j) pv[j] = pv[j - 1] * v;
      for (int k = 0; k < K::kTermsA; ++k)
        c[K::kExpA[k][0]] = c[K::kExpA[k][0]] + coefficient(k) * pv[K::kExpA[k][1]];
    }
    const B noise(S(64) * eps);
    B cmax = L::max(L::max(L::abs(c[0]), L::abs(c[1])), L::abs(c[2]));
    const M finite = cmax <= B(std::numeric_limits<S>::max());
    M special = !finite || !(cmax > noise) || L::abs(c[2]) < B(S(8) * eps) * cmax;
    const B inv = one / L::select(special, one, cmax);
    B p[3];
    for (int i = 0; i < 3; ++i) p[i] = c[i] * inv;
    const B window(groups[0]->seed_window);  // every group of a chunk has the same settings
    const B lo = -window, hi = one - v + window;
    const M ordered = lo <= hi;
    const B rmax = L::max(one, L::max(L::abs(lo), L::abs(hi)));
    const B xtol = B(S(4) * eps) * rmax;
    const B bound = B(S(3)) * (rmax * rmax);
    const B zero_bound = B(S(12) * eps) * bound;
    auto eval = [&](B x) { return (p[2] * x + p[1]) * x + p[0]; };
    auto eval_abs = [&](B ax) { return (L::abs(p[2]) * ax + L::abs(p[1])) * ax + L::abs(p[0]); };
    auto opposite = [&](B a, B b) { return (a < zero && b > zero) || (a > zero && b < zero); };
    const B flo = eval(lo), fhi = eval(hi);
    // end_value: an end value this small may be the caller's exact zero.
    special = special || L::abs(flo) <= zero_bound || L::abs(fhi) <= zero_bound;
    const B xv = -p[1] / (two * p[2]);
    const B disc = p[1] * p[1] - B(S(4)) * p[2] * p[0];
    const B sd = L::sqrt(L::select(disc > zero, disc, zero));
    const B t = B(S(-0.5)) * L::select(p[1] < zero, p[1] - sd, p[1] + sd);
    const M t_zero = t == zero;
    const B t_safe = L::select(t_zero, one, t);
    B r0 = L::select(t_zero, xv, t / p[2]);
    B r1 = L::select(t_zero, xv, p[0] / t_safe);
    const B lower = L::min(r0, r1);
    r1 = L::max(r0, r1);
    r0 = lower;
    const M inside = xv > lo && xv < hi;
    const B fv = eval(xv);
    const B touch(S(64) * eps);
    const B big = eval_abs(L::max(L::abs(lo), L::abs(hi)));
    const M in_band =
        fv == zero || (L::abs(fv) <= touch * big && L::abs(fv) <= touch * eval_abs(L::abs(xv)));
    special = special || (inside && in_band);
    const M left = inside && opposite(flo, fv);
    const M right = inside && opposite(fv, fhi);
    const M mono = !inside && opposite(flo, fhi);
    const B rl = L::min(L::max(r0, lo), xv), rr = L::min(L::max(r1, xv), hi);
    const B rm = L::min(L::max(L::select(xv <= lo, r1, r0), lo), hi);
    // RootSink would merge two roots closer than xtol.
    special = special || (left && right && rr - rl < xtol);
    const M has0 = ordered && (left || mono);
    const M has1 = ordered && right && left;
    const B first = L::select(left, rl, rm);
    const B second = rr;
    // Only a right root (no left one) goes first.
    const M only_right = ordered && right && !left;
    L::store(L::select(only_right, rr, first), r0_out);
    L::store(second, r1_out);
    L::store_mask(has0 || only_right, has0_out);
    L::store_mask(has1, has1_out);
    L::store_mask(special && ordered, special_out);
    (void)half;
  }

  // newton_polish(a, b, steps, u, v) and add_candidate's convergence tests: each candidate's
  // outcome goes to its slot; one near a root but unconverged goes to retry (when given).
  static void polish(LaneBlock<S>* const* groups, const int* tuple, const int* slot, B u, B v,
                     int count, int steps, Seeds* retry) {
    constexpr S eps = std::numeric_limits<S>::epsilon();
    const B zero(S(0));
    B ca[K::kTermsA], cb[K::kTermsB];
    const Gather<B> coefficient_a(groups, row_a, tuple), coefficient_b(groups, row_b, tuple);
    for (int k = 0; k < K::kTermsA; ++k) ca[k] = coefficient_a(k);
    for (int k = 0; k < K::kTermsB; ++k) cb[k] = coefficient_b(k);
    B f0, f1, au, av, bu, bv, s0, s1;
    evaluate<PolyA>(ca, u, v, f0, au, av, s0);
    evaluate<PolyB>(cb, u, v, f1, bu, bv, s1);
    const B rounding(S(16) * eps);
    B last(std::numeric_limits<S>::infinity());
    M stopped = L::none();
    for (int step = 0; step < steps; ++step) {
      M stop = L::abs(f0) <= rounding * s0 && L::abs(f1) <= rounding * s1;
      const B residual = L::abs(f0) / s0 + L::abs(f1) / s1;
      if (step >= 2) stop = stop || !(residual < B(S(0.75)) * last);
      last = L::select(stopped || stop, last, residual);
      const B j = au * bv - av * bu;
      stop = stop || !(L::abs(j) > zero);
      const B du = (f0 * bv - f1 * av) / j, dv = (f1 * au - f0 * bu) / j;
      stop = stop || !(L::abs(du) < B(S(0.25))) || !(L::abs(dv) < B(S(0.25)));
      stopped = stopped || stop;
      if (L::all(stopped)) break;
      u = L::select(stopped, u, u - du);
      v = L::select(stopped, v, v - dv);
      B nf0, nf1, nau, nav, nbu, nbv, ns0, ns1;
      evaluate<PolyA>(ca, u, v, nf0, nau, nav, ns0);
      evaluate<PolyB>(cb, u, v, nf1, nbu, nbv, ns1);
      f0 = L::select(stopped, f0, nf0), f1 = L::select(stopped, f1, nf1);
      au = L::select(stopped, au, nau), av = L::select(stopped, av, nav);
      bu = L::select(stopped, bu, nbu), bv = L::select(stopped, bv, nbv);
      s0 = L::select(stopped, s0, ns0), s1 = L::select(stopped, s1, ns1);
    }
    const B tolerance(groups[0]->candidate_tolerance), noise(S(64) * eps);
    const M converged =
        L::abs(f0) <= tolerance * (s0 + noise) && L::abs(f1) <= tolerance * (s1 + noise);
    // add_candidate polishes these further: the scalar validation's case.
    const M near = L::abs(f0) <= B(S(kNearRoot)) * s0 && L::abs(f1) <= B(S(kNearRoot)) * s1;
    alignas(64) S us[kW], vs[kW], g[4][kW];
    alignas(64) bool conv[kW], more[kW];
    L::store(u, us);
    L::store(v, vs);
    L::store(au, g[0]);
    L::store(av, g[1]);
    L::store(bu, g[2]);
    L::store(bv, g[3]);
    L::store_mask(converged, conv);
    L::store_mask(!converged && near, more);
    for (int i = 0; i < count; ++i) {
      LaneBlock<S>& blk = group(groups, tuple[i]);
      const int l = tuple[i] % kMaxLanes, n = slot[i];
      blk.cand_ok[l][n] = conv[i];
      if (more[i] && retry) retry->add(tuple[i], n, us[i], vs[i]);
      if (!conv[i]) continue;
      blk.cand_u[l][n] = us[i];
      blk.cand_v[l][n] = vs[i];
      for (int k = 0; k < 4; ++k) blk.cand_g[l][n][k] = g[k][i];
    }
  }
};

}  // namespace specpoly::batch
