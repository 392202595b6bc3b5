#include "specpoly/det_scan.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include "specpoly/bezout_lanes.hpp"

namespace specpoly {
namespace {

template <typename Scalar>
struct Sample {
  Scalar v;
  SignedLog<Scalar> d;
};

// Refinement stops at this width: the (u, v) Newton polish that follows converges from there,
// and narrower brackets only cost evaluations.
template <typename Scalar>
constexpr Scalar kRootWidth = std::is_same_v<Scalar, float> ? Scalar(1e-4) : Scalar(1e-7);

// A sample this many bits below the chord of its neighbours' log |det| marks a notch: a smooth
// log |det| bends far less over one piece (RR recall 0.9985 -> 0.9995 on 2000 cases, two more
// evaluations per tuple).
template <typename Scalar>
constexpr Scalar kNotchBits = Scalar(1);

// One search of the lockstep scan: a bracket of a root (end signs differ), or a dent (three
// samples of equal sign, the middle lowest) that may hide a close pair of roots. Each step
// evaluates a few trial points, as many as the SIMD lanes left over by the other searches allow:
// a bracket tries the regula falsi point and points at growing distances on both sides of it, so
// one step usually shrinks it a thousandfold; a dent tries the vertex of the parabola through
// log |det| (smooth away from the notch that a close pair cuts into it) and evenly spaced points.
// Every sign change among the samples becomes a bracket, so no root seen is dropped.
// A search's trial samples in a fixed buffer: a step has at most a batch of them, and this runs
// for every search at every step.
template <typename Scalar>
struct Span {
  static constexpr int kCapacity = bezout_lane_count<Scalar>() + 3;
  Sample<Scalar> items[kCapacity];
  size_t count = 0;
  void push_back(const Sample<Scalar>& s) { items[count++] = s; }
  Sample<Scalar>* begin() { return items; }
  Sample<Scalar>* end() { return items + count; }
  size_t size() const { return count; }
  Sample<Scalar>& operator[](size_t i) { return items[i]; }
};

template <typename Scalar>
struct Search {
  bool dent = false;
  Sample<Scalar> l, c, r;  // a bracket uses l and r
  // A dent next to a sign change searches only its equal-sign side: the other side's root is
  // already bracketed.
  Scalar window_lo = -std::numeric_limits<Scalar>::infinity();
  Scalar window_hi = std::numeric_limits<Scalar>::infinity();
  int steps = 0;
  Scalar last_width = 0;
  bool done = false;

  static Search bracket(const Sample<Scalar>& lo, const Sample<Scalar>& hi) {
    Search s;
    s.l = lo;
    s.r = hi;
    return s;
  }

  Scalar secant() const {
    const Scalar t = Scalar(1) / (Scalar(1) + std::exp2(r.d.log2 - l.d.log2));
    const Scalar v = l.v + t * (r.v - l.v);
    return v > l.v && v < r.v ? v : (l.v + r.v) / Scalar(2);
  }

  void trials(int k, std::vector<Scalar>& out) const {
    const Scalar w = r.v - l.v;
    const Scalar lo = std::max(l.v, window_lo), hi = std::min(r.v, window_hi);
    auto put = [&](Scalar x) {
      if (x > lo && x < hi) out.push_back(x);
    };
    if (!dent) {
      // Halve when the last step did not: the secant point can stall on one side.
      const bool stalled = steps > 0 && !(w < Scalar(0.5) * last_width);
      const Scalar x = stalled ? l.v + w / Scalar(2) : secant();
      put(x);
      Scalar d = std::max(w * Scalar(1.0 / 1024), kRootWidth<Scalar> / Scalar(4));
      for (int i = 1; i + 1 < k; i += 2, d *= Scalar(16)) {
        put(x - d);
        put(x + d);
      }
      return;
    }
    const Scalar hl = c.v - l.v, hr = r.v - c.v;
    const Scalar sl = (l.d.log2 - c.d.log2) / hl, sr = (r.d.log2 - c.d.log2) / hr;
    const Scalar q = (sr + sl) / (hl + hr);
    Scalar x = q > Scalar(0) ? c.v - (sr - q * hr) / (Scalar(2) * q) : l.v + w / Scalar(2);
    // A step onto the middle sample would learn nothing: probe a tenth of the bracket aside.
    if (!(x > l.v && x < r.v) || std::abs(x - c.v) < Scalar(1e-3) * w)
      x = c.v + (hr > hl ? Scalar(0.1) : Scalar(-0.1)) * w;
    if (!(x > lo && x < hi)) x = (lo + hi) / Scalar(2);
    put(x);
    // The other lanes straddle the vertex at growing distances: the notch of a close pair is
    // narrower than the parabola's aim, and a pair it straddles shows as a sign change.
    Scalar d = (hi - lo) * Scalar(1.0 / 256);
    for (int i = 1; i + 1 < k; i += 2, d *= Scalar(4)) {
      put(x - d);
      put(x + d);
    }
  }

  // tried: this search's trial samples, with room for three more; new brackets go to spawned,
  // finished roots to roots.
  void update(Span<Scalar>& tried, const ScanSettings& settings, std::vector<Search>& spawned,
              std::vector<Scalar>& roots) {
    ++steps;
    last_width = r.v - l.v;
    tried.push_back(l);
    tried.push_back(r);
    if (dent) tried.push_back(c);
    std::sort(tried.begin(), tried.end(),
              [](const Sample<Scalar>& x, const Sample<Scalar>& y) { return x.v < y.v; });
    bool changes = false;
    for (size_t i = 0; i < tried.size(); ++i) {
      if (tried[i].d.sign == 0) {
        roots.push_back(tried[i].v);
        changes = true;
      } else if (i + 1 < tried.size() && tried[i + 1].d.sign != 0 &&
                 tried[i + 1].d.sign != tried[i].d.sign && tried[i].v >= window_lo &&
                 tried[i + 1].v <= window_hi) {
        Search b = bracket(tried[i], tried[i + 1]);
        b.steps = dent ? 0 : steps;
        b.last_width = dent ? Scalar(0) : last_width;
        spawned.push_back(b);
        changes = true;
      }
    }
    if (changes) {
      done = true;  // this search lives on as the brackets it spawned
      return;
    }
    if (!dent) {  // every sample has one sign: the bracket's root is a zero or lost to rounding
      roots.push_back(secant());
      done = true;
      return;
    }
    size_t low = 1;
    for (size_t i = 1; i + 1 < tried.size(); ++i)
      if (tried[i].d.log2 < tried[low].d.log2) low = i;
    l = tried[low - 1];
    c = tried[low];
    r = tried[low + 1];
    // A dent that never changed sign may still be a double root (two paths merging, or a
    // tangency that rounding turned into a complex pair): its bottom goes to validation, which
    // costs a polish, not a determinant.
    if (steps >= settings.dent_steps || r.v - l.v <= kRootWidth<Scalar>) {
      if (c.v > window_lo && c.v < window_hi) roots.push_back(c.v);
      done = true;
    }
  }

  // A bracket that is narrow enough, or out of steps, gives its root.
  bool finish(const ScanSettings& settings, std::vector<Scalar>& roots) {
    if (done || dent) return done;
    if (steps >= settings.iterations || r.v - l.v <= kRootWidth<Scalar>) {
      roots.push_back(secant());
      done = true;
    }
    return done;
  }
};

template <typename Scalar>
struct Evaluator {
  const Rows<Scalar>& a;
  const Rows<Scalar>& b;
  int n;
  int count = 0;
  std::vector<SignedLog<Scalar>>& out;
  PivotHint* hint;

  const std::vector<SignedLog<Scalar>>& operator()(const std::vector<Scalar>& vs) {
    out.resize(vs.size());
    bezout_determinants(a, b, n, vs.data(), int(vs.size()), out.data(), 0, hint);
    count += int(vs.size());
    return out;
  }
};

}  // namespace

template <typename Scalar>
int scan_det_roots(const Rows<Scalar>& a, const Rows<Scalar>& b, int n, Scalar lo, Scalar hi,
                   const ScanSettings& settings, std::vector<Scalar>& roots) {
  // Working lists kept per thread: allocated per call, they were 2% of an RR tuple (malloc and
  // free alone).
  thread_local std::vector<SignedLog<Scalar>> values;
  thread_local std::vector<Scalar> vs;
  thread_local std::vector<Sample<Scalar>> samples;
  thread_local std::vector<Search<Scalar>> searches, spawned;
  thread_local std::vector<size_t> first_trial;
  vs.clear();
  samples.clear();
  searches.clear();
  // Double's scan prefers the row order its first samples pivoted in (bezout_lanes.hpp): RR
  // 52.4 -> 41.3, RT 191.2 -> 161.4 and TR 867 -> 778 us per tuple on the AVX2 EPYC (best of 6,
  // 5 and 3 interleaved rounds), recall unchanged (1.0 on the benchmark's planted tuples). Float
  // keeps partial pivoting: its determinant's sign is rounding noise over wide stretches of v, its
  // recall rests on those signs, and the order moved it (RR 1.0 -> 0.9995, RRR 0.9667 -> 0.9833)
  // for 2-4% of its time.
  thread_local PivotHint hint;
  hint.rows.clear();
  Evaluator<Scalar> det{a, b, n, 0, values, std::is_same_v<Scalar, double> ? &hint : nullptr};
  const int pieces = std::max(1, settings.pieces);
  // One sample beyond each end gives the end pieces neighbours, so a close pair at v = 0 or 1 is
  // searched like any other.
  const Scalar h = (hi - lo) / Scalar(pieces);
  for (int i = -1; i <= pieces + 1; ++i) vs.push_back(lo + h * Scalar(i));
  {
    const auto& d = det(vs);
    for (size_t i = 0; i < vs.size(); ++i) samples.push_back({vs[i], d[i]});
  }
  const size_t first = roots.size();
  for (size_t i = 0; i + 1 < samples.size(); ++i) {
    const auto &s = samples[i], &t = samples[i + 1];
    if (s.d.sign == 0) {
      roots.push_back(s.v);
    } else if (t.d.sign != 0 && t.d.sign != s.d.sign) {
      searches.push_back(Search<Scalar>::bracket(s, t));
    }
  }
  // Dents: sampled local minima of |det|, and notches on a slope. One beside a sign change is
  // searched on its other side only, where a close pair can hide behind the simple root's dip.
  for (size_t i = 1; i + 1 < samples.size() && settings.dent_steps > 0; ++i) {
    const auto &p = samples[i - 1], &s = samples[i], &t = samples[i + 1];
    const bool minimum = s.d.log2 < p.d.log2 && s.d.log2 <= t.d.log2;
    // A sample well below the chord of its neighbours' log |det| is a notch on a slope.
    const bool notch = (p.d.log2 + t.d.log2) / Scalar(2) - s.d.log2 > kNotchBits<Scalar>;
    if (s.d.sign == 0 || !(minimum || notch)) continue;
    const bool left = p.d.sign == s.d.sign, right = t.d.sign == s.d.sign;
    if (!left && !right) continue;
    Search<Scalar> dent;
    dent.dent = true;
    dent.l = p;
    dent.c = s;
    dent.r = t;
    if (!left) dent.window_lo = s.v;
    if (!right) dent.window_hi = s.v;
    searches.push_back(dent);
  }
  const int lanes = bezout_lane_count<Scalar>();
  while (true) {
    searches.erase(std::remove_if(searches.begin(), searches.end(),
                                  [&](Search<Scalar>& s) { return s.finish(settings, roots); }),
                   searches.end());
    if (searches.empty()) break;
    // Fill whole batches: the lanes cost the same used or not.
    const int batches = (int(searches.size()) + lanes - 1) / lanes;
    const int k = std::min(lanes, std::max(1, batches * lanes / int(searches.size())));
    vs.clear();
    first_trial.clear();
    for (const auto& search : searches) {
      first_trial.push_back(vs.size());
      search.trials(k, vs);
    }
    first_trial.push_back(vs.size());
    const auto& d = det(vs);
    spawned.clear();
    for (size_t i = 0; i < searches.size(); ++i) {
      Span<Scalar> tried;
      for (size_t j = first_trial[i]; j < first_trial[i + 1]; ++j) tried.push_back({vs[j], d[j]});
      searches[i].update(tried, settings, spawned, roots);
    }
    searches.erase(std::remove_if(searches.begin(), searches.end(),
                                  [](const Search<Scalar>& s) { return s.done; }),
                   searches.end());
    searches.insert(searches.end(), spawned.begin(), spawned.end());
  }
  roots.erase(std::remove_if(roots.begin() + std::ptrdiff_t(first), roots.end(),
                             [&](Scalar v) { return !(v >= lo && v <= hi); }),
              roots.end());
  return det.count;
}

template int scan_det_roots<float>(const Rows<float>&, const Rows<float>&, int, float, float,
                                   const ScanSettings&, std::vector<float>&);
template int scan_det_roots<double>(const Rows<double>&, const Rows<double>&, int, double, double,
                                    const ScanSettings&, std::vector<double>&);

}  // namespace specpoly
