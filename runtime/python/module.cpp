// Python binding of the runtime: solving single queries and numpy batches, raw kernel evaluation
// for verification against SymPy, and the phase benchmark.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "specpoly/bench.hpp"
#include "specpoly/bezout_lanes.hpp"
#include "specpoly/chain_table.hpp"
#include "specpoly/fma_peak.hpp"
#include "specpoly/roots.hpp"
#include "specpoly/solver.hpp"

namespace py = pybind11;
using namespace specpoly;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

Precision parse_precision(const std::string& name) {
  if (name == "double") return Precision::kDouble;
  if (name == "float") return Precision::kFloat;
  throw QueryError("precision: unknown value '" + name + "' (expected float or double)");
}

Solver parse_solver(const std::string& name) {
  if (name == "auto") return Solver::kAuto;
  if (name == "expand") return Solver::kExpand;
  if (name == "bisection") return Solver::kBisection;
  if (name == "qz") return Solver::kQz;
  throw QueryError("solver: unknown value '" + name + "' (expected auto, expand, bisection or qz)");
}

Options make_options(int newton_steps, double inside_tolerance, double law_tolerance) {
  Options o;
  o.newton_steps = newton_steps;
  o.inside_tolerance = inside_tolerance;
  o.law_tolerance = law_tolerance;
  return o;
}

using SqrtTable = std::vector<std::array<double, 6>>;

// A square-root approximant table must cover [0, 1] with contiguous bins of finite coefficients.
void check_sqrt_table(const SqrtTable& table) {
  if (table.empty()) return;
  double edge = 0;
  for (size_t i = 0; i < table.size(); ++i) {
    const auto& row = table[i];
    for (const double x : row)
      if (!std::isfinite(x))
        throw QueryError("sqrt_table[" + std::to_string(i) + "]: values must be finite");
    if (row[0] != edge || !(row[1] > row[0]))
      throw QueryError("sqrt_table[" + std::to_string(i) +
                       "]: bins must cover [0, 1] in order (lo = previous hi, hi > lo)");
    edge = row[1];
  }
  if (edge != 1.0) throw QueryError("sqrt_table: the last bin must end at 1");
}

BatchOptions batch_options(int threads, int batch, const std::string& lanes) {
  if (threads < 0) throw QueryError("threads: must be >= 0 (0: all cores)");
  if (batch <= 0) throw QueryError("batch: must be positive");
  BatchOptions b;
  b.threads = threads;
  b.batch = batch;
  b.arch = lanes;
  return b;
}

Options solver_options(Options o, const std::string& solver, int pieces, int iterations,
                       int dent_steps, double truncation, const SqrtTable& sqrt_table) {
  o.solver = parse_solver(solver);
  o.pieces = pieces;
  o.iterations = iterations;
  o.dent_steps = dent_steps;
  o.truncation = truncation;
  check_sqrt_table(sqrt_table);
  o.sqrt_table = sqrt_table;
  return o;
}

// starts (N,3), ends (N,3), triangles (N,k,2,3,3) as [position|normal][corner][xyz], eta (N,k).
std::vector<Query> make_queries(const std::string& chain, const Array& starts, const Array& ends,
                                const Array& triangles, const Array& eta) {
  const auto s = starts.unchecked<2>();
  const auto e = ends.unchecked<2>();
  const auto t = triangles.unchecked<5>();
  const auto h = eta.unchecked<2>();
  const py::ssize_t n = s.shape(0);
  if (s.shape(1) != 3 || e.shape(0) != n || e.shape(1) != 3 || t.shape(0) != n || t.shape(2) != 2 ||
      t.shape(3) != 3 || t.shape(4) != 3 || h.shape(0) != n || h.shape(1) != t.shape(1))
    throw QueryError(
        "batch: arrays must be starts (N,3), ends (N,3), triangles (N,k,2,3,3), eta (N,k)");
  std::vector<Query> queries(static_cast<size_t>(n));
  // Values are checked by the solve (check_query_geometry), which names a bad row as these arrays
  // do: starts[i], triangles[i, k], eta[i, k].
  for (py::ssize_t i = 0; i < n; ++i) {
    Query& q = queries[static_cast<size_t>(i)];
    q.chain = chain;
    q.start = {s(i, 0), s(i, 1), s(i, 2)};
    q.end = {e(i, 0), e(i, 1), e(i, 2)};
    for (py::ssize_t k = 0; k < t.shape(1); ++k) {
      Triangle tri;
      for (int c = 0; c < 3; ++c) {
        tri.p[c] = {t(i, k, 0, c, 0), t(i, k, 0, c, 1), t(i, k, 0, c, 2)};
        tri.n[c] = {t(i, k, 1, c, 0), t(i, k, 1, c, 1), t(i, k, 1, c, 2)};
      }
      q.triangles.push_back(tri);
      q.eta.push_back(h(i, k));
    }
  }
  return queries;
}

// The flat batch answers as numpy arrays (no Python object per path).
py::dict to_numpy(const BatchPaths& flat) {
  const auto tuples = py::ssize_t(flat.size());
  const auto paths = py::ssize_t(flat.residuals.size());
  const auto length = py::ssize_t(flat.length);
  py::array_t<long long> offsets(tuples + 1);
  py::array_t<double> positions({paths, length, py::ssize_t(3)});
  py::array_t<double> uv({paths, length, py::ssize_t(2)});
  py::array_t<double> residual(paths);
  py::array_t<int> v_roots(tuples), candidates(tuples), rejected(tuples);
  py::array_t<bool> degenerate(tuples);
  auto o = offsets.mutable_unchecked<1>();
  for (py::ssize_t i = 0; i <= tuples; ++i) o(i) = flat.offsets[size_t(i)];
  auto x = positions.mutable_unchecked<3>();
  auto w = uv.mutable_unchecked<3>();
  auto r = residual.mutable_unchecked<1>();
  for (py::ssize_t p = 0; p < paths; ++p) {
    r(p) = flat.residuals[size_t(p)];
    for (py::ssize_t k = 0; k < length; ++k) {
      const PathVertex& v = flat.vertices[size_t(p * length + k)];
      x(p, k, 0) = v.position.x, x(p, k, 1) = v.position.y, x(p, k, 2) = v.position.z;
      w(p, k, 0) = v.u, w(p, k, 1) = v.v;
    }
  }
  auto vr = v_roots.mutable_unchecked<1>();
  auto ca = candidates.mutable_unchecked<1>();
  auto re = rejected.mutable_unchecked<1>();
  auto de = degenerate.mutable_unchecked<1>();
  for (py::ssize_t i = 0; i < tuples; ++i) {
    const SolveStats& st = flat.stats[size_t(i)];
    vr(i) = st.v_roots, ca(i) = st.candidates, re(i) = st.rejected, de(i) = st.degenerate;
  }
  py::dict out;
  out["offsets"] = offsets;
  out["positions"] = positions;
  out["uv"] = uv;
  out["residual"] = residual;
  out["v_roots"] = v_roots;
  out["candidates"] = candidates;
  out["rejected"] = rejected;
  out["degenerate"] = degenerate;
  return out;
}

py::dict to_python(const Result& r) {
  py::list paths;
  for (const Path& p : r.paths) {
    py::list vertices;
    for (const PathVertex& v : p.vertices) {
      py::dict d;
      d["position"] = py::make_tuple(v.position.x, v.position.y, v.position.z);
      d["uv"] = py::make_tuple(v.u, v.v);
      vertices.append(d);
    }
    py::dict d;
    d["vertices"] = vertices;
    d["residual"] = p.residual;
    paths.append(d);
  }
  py::dict stats;
  stats["det_degree"] = r.stats.det_degree;
  stats["bezout_size"] = r.stats.bezout_size;
  stats["reduced_degree"] = r.stats.reduced_degree;
  stats["degenerate"] = r.stats.degenerate;
  stats["v_roots"] = r.stats.v_roots;
  stats["candidates"] = r.stats.candidates;
  stats["rejected"] = r.stats.rejected;
  stats["det_evaluations"] = r.stats.det_evaluations;
  stats["systems"] = r.stats.systems;
  py::dict out;
  out["paths"] = paths;
  out["stats"] = stats;
  return out;
}

template <typename Scalar>
py::dict evaluate_typed(const ChainKernels<Scalar>& k, const Array& inputs) {
  const auto in = inputs.unchecked<2>();
  const py::ssize_t n = in.shape(0);
  if (in.shape(1) != k.input_count)
    throw QueryError("inputs: expected " + std::to_string(k.input_count) + " columns");
  const py::ssize_t rn = k.size * k.size * (k.entry_degree + 1);
  Array a({n, py::ssize_t(k.terms_a)}), b({n, py::ssize_t(k.terms_b)}), r({n, rn}),
      det({n, py::ssize_t(k.det_degree + 1)});
  std::vector<Scalar> x(k.input_count), ca(k.terms_a), cb(k.terms_b), cr(rn), cd(k.det_degree + 1),
      scratch(k.scratch + 1);
  for (py::ssize_t i = 0; i < n; ++i) {
    for (int j = 0; j < k.input_count; ++j) x[j] = Scalar(in(i, j));
    k.coefficients(x.data(), ca.data(), cb.data(), scratch.data());
    // Chains solved by bisection have no unrolled Bézout or determinant to report.
    if (k.bezout) {
      // The kernel writes R(v)'s upper triangle (cr's other entries stay zero); the lower one
      // is its mirror, reported so that callers see the whole matrix.
      k.bezout(ca.data(), cb.data(), cr.data(), scratch.data());
      const int width = k.entry_degree + 1;
      for (int row = 1; row < k.size; ++row)
        for (int col = 0; col < row; ++col)
          std::copy_n(cr.data() + (col * k.size + row) * width, width,
                      cr.data() + (row * k.size + col) * width);
    }
    if (k.determinant) k.determinant(cr.data(), cd.data(), scratch.data());
    for (int j = 0; j < k.terms_a; ++j) a.mutable_at(i, j) = double(ca[j]);
    for (int j = 0; j < k.terms_b; ++j) b.mutable_at(i, j) = double(cb[j]);
    for (py::ssize_t j = 0; j < rn; ++j) r.mutable_at(i, j) = double(cr[j]);
    for (int j = 0; j <= k.det_degree; ++j) det.mutable_at(i, j) = double(cd[j]);
  }
  py::dict out;
  out["a"] = a;
  out["b"] = b;
  out["r"] = r;
  out["det"] = det;
  return out;
}

// R(v) at each v for each input row, from the generated coefficients without truncation.
template <typename Scalar>
py::dict bezout_typed(const ChainKernels<Scalar>& k, const Array& inputs,
                      const std::vector<double>& vs) {
  const auto in = inputs.unchecked<2>();
  if (in.shape(1) != k.input_count)
    throw QueryError("inputs: expected " + std::to_string(k.input_count) + " columns");
  const py::ssize_t rows = in.shape(0), count = py::ssize_t(vs.size());
  std::vector<Scalar> x(k.input_count), ca(k.terms_a), cb(k.terms_b), scratch(k.scratch + 1);
  std::vector<Scalar> v(vs.begin(), vs.end());
  int size = 0;
  std::vector<std::vector<Scalar>> all;
  for (py::ssize_t i = 0; i < rows; ++i) {
    for (int j = 0; j < k.input_count; ++j) x[j] = Scalar(in(i, j));
    k.coefficients(x.data(), ca.data(), cb.data(), scratch.data());
    Rows<Scalar> ra, rb;
    ra.build(ca.data(), k.exp_a, k.terms_a);
    rb.build(cb.data(), k.exp_b, k.terms_b);
    const int n = std::max(ra.du, rb.du);
    if (i > 0 && n != size) throw QueryError("inputs: rows have different u-degrees");
    size = n;
    std::vector<Scalar> m(size_t(count) * size_t(n) * size_t(n));
    bezout_matrices(ra, rb, n, v.data(), int(count), m.data());
    all.push_back(std::move(m));
  }
  Array out({rows, count, py::ssize_t(size), py::ssize_t(size)});
  auto o = out.mutable_unchecked<4>();
  for (py::ssize_t i = 0; i < rows; ++i)
    for (py::ssize_t c = 0; c < count; ++c)
      for (int r = 0; r < size; ++r)
        for (int q = 0; q < size; ++q)
          o(i, c, r, q) = double(all[size_t(i)][(size_t(c) * size + r) * size + q]);
  py::dict d;
  d["size"] = size;
  d["matrices"] = out;
  return d;
}

const ChainKernels<double>& chain_or_throw(const std::string& chain) {
  const auto* k = find_chain<double>(chain);
  if (!k)
    throw QueryError("chain: '" + chain + "' has no generated kernel; generate it with: " +
                     "specpoly generate --chains " + chain);
  return *k;
}

}  // namespace

void bind_render(py::module_& m);
void bind_mesh_io(py::module_& m);

PYBIND11_MODULE(_specpoly, m) {
  m.doc() = "specpoly runtime: exact specular-path solving from generated kernels";
  py::register_exception<QueryError>(m, "QueryError", PyExc_ValueError);
  bind_render(m);
  bind_mesh_io(m);

  m.def("generated_chains", &generated_chains);

  m.def("default_options", [] {
    const Options o;
    py::dict d;
    d["pieces"] = o.pieces;
    d["iterations"] = o.iterations;
    d["dent_steps"] = o.dent_steps;
    d["truncation"] = o.truncation;
    d["newton_steps"] = o.newton_steps;
    return d;
  });

  m.def("has_expand",
        [](const std::string& chain) { return chain_or_throw(chain).determinant != nullptr; });

  m.def("chain_info", [](const std::string& chain) {
    const auto& k = chain_or_throw(chain);
    py::dict d;
    std::vector<std::pair<int, int>> ea, eb;
    for (int i = 0; i < k.terms_a; ++i) ea.emplace_back(k.exp_a[i][0], k.exp_a[i][1]);
    for (int i = 0; i < k.terms_b; ++i) eb.emplace_back(k.exp_b[i][0], k.exp_b[i][1]);
    d["length"] = k.length;
    d["input_count"] = k.input_count;
    d["a_terms"] = ea;
    d["b_terms"] = eb;
    d["size"] = k.size;
    d["entry_degree"] = k.entry_degree;
    d["det_degree"] = k.det_degree;
    d["flops"] = k.flops;
    return d;
  });

  m.def(
      "evaluate_kernels",
      [](const std::string& chain, const Array& inputs, const std::string& precision) {
        chain_or_throw(chain);
        if (parse_precision(precision) == Precision::kFloat)
          return evaluate_typed(*find_chain<float>(chain), inputs);
        return evaluate_typed(*find_chain<double>(chain), inputs);
      },
      py::arg("chain"), py::arg("inputs"), py::arg("precision") = "double",
      "Raw generated kernels on rows of the flat input layout: a, b, Bézout entries, det.");

  m.def(
      "bezout_at",
      [](const std::string& chain, const Array& inputs, const std::vector<double>& vs,
         const std::string& precision) {
        chain_or_throw(chain);
        if (parse_precision(precision) == Precision::kFloat)
          return bezout_typed(*find_chain<float>(chain), inputs, vs);
        return bezout_typed(*find_chain<double>(chain), inputs, vs);
      },
      py::arg("chain"), py::arg("inputs"), py::arg("v"), py::arg("precision") = "double",
      "The solver's Bézout matrices R(v) (SIMD-lane assembly) at given v, per input row.");

  m.def(
      "find_roots",
      [](const std::vector<double>& coeffs, double lo, double hi, const std::string& precision) {
        if (coeffs.empty() || coeffs.size() > size_t(Capacity::kDetDegree) + 1)
          throw QueryError("coeffs: need 1.." + std::to_string(Capacity::kDetDegree + 1) +
                           " values");
        const int degree = static_cast<int>(coeffs.size()) - 1;
        std::vector<double> out;
        if (parse_precision(precision) == Precision::kFloat) {
          std::vector<float> c(coeffs.begin(), coeffs.end()), r(coeffs.size());
          const int n =
              find_roots<Capacity::kDetDegree>(c.data(), degree, float(lo), float(hi), r.data());
          out.assign(r.begin(), r.begin() + n);
        } else {
          std::vector<double> r(coeffs.size());
          const int n = find_roots<Capacity::kDetDegree>(coeffs.data(), degree, lo, hi, r.data());
          out.assign(r.begin(), r.begin() + n);
        }
        return out;
      },
      py::arg("coeffs"), py::arg("lo") = 0.0, py::arg("hi") = 1.0, py::arg("precision") = "double",
      "Real roots in [lo, hi] by the runtime's root finder.");

  m.def(
      "solve_batch",
      [](const std::string& chain, const Array& starts, const Array& ends, const Array& triangles,
         const Array& eta, const std::string& precision, int newton_steps, double inside_tolerance,
         double law_tolerance, const std::string& solver, int pieces, int iterations,
         int dent_steps, double truncation, const SqrtTable& sqrt_table, int threads, int batch,
         const std::string& lanes, bool arrays) {
        const auto queries = make_queries(chain, starts, ends, triangles, eta);
        const Precision p = parse_precision(precision);
        const Options o =
            solver_options(make_options(newton_steps, inside_tolerance, law_tolerance), solver,
                           pieces, iterations, dent_steps, truncation, sqrt_table);
        const BatchOptions b = batch_options(threads, batch, lanes);
        BatchPaths flat;
        {
          py::gil_scoped_release release;
          flat = solve_batch_paths(queries, p, o, b);
        }
        if (arrays) return py::object(to_numpy(flat));
        py::list out;
        for (size_t i = 0; i < flat.size(); ++i) out.append(to_python(flat.result(i)));
        return py::object(out);
      },
      py::arg("chain"), py::arg("starts"), py::arg("ends"), py::arg("triangles"), py::arg("eta"),
      py::arg("precision") = "double", py::arg("newton_steps") = Options{}.newton_steps,
      py::arg("inside_tolerance") = -1.0, py::arg("law_tolerance") = -1.0,
      py::arg("solver") = "auto", py::arg("pieces") = Options{}.pieces,
      py::arg("iterations") = Options{}.iterations, py::arg("dent_steps") = Options{}.dent_steps,
      py::arg("truncation") = Options{}.truncation, py::arg("sqrt_table") = SqrtTable{},
      py::arg("threads") = 0, py::arg("batch") = BatchOptions{}.batch, py::arg("lanes") = "auto",
      py::arg("arrays") = false,
      "Solves N tuples of one chain (numpy arrays: starts (N,3), ends (N,3), triangles "
      "(N,k,2,3,3), eta (N,k)) through the batch API: SIMD lanes (lanes: auto, avx512, avx2, "
      "scalar; none: the scalar solver tuple by tuple) and threads (0: all cores). A list of "
      "{paths, stats} per tuple; with arrays=True one dict of numpy arrays instead: tuple i's "
      "paths are rows offsets[i]:offsets[i+1] of positions (P,k,3), uv (P,k,2) and residual "
      "(P), and v_roots, candidates, rejected, degenerate are per tuple.");

  m.def(
      "batch_arch", [](const std::string& lanes) { return batch_arch(lanes); },
      py::arg("lanes") = "auto", "The SIMD architecture that lanes='auto' picks here.");
  m.def(
      "batch_lanes",
      [](const std::string& precision, const std::string& lanes) {
        return batch_lanes(parse_precision(precision), lanes);
      },
      py::arg("precision") = "double", py::arg("lanes") = "auto");

  m.def(
      "fma_peak",
      [](const std::string& precision, int threads, double seconds, int rounds) {
        const FmaPeak peak = measure_fma_peak(parse_precision(precision), threads, seconds, rounds);
        py::dict out;
        out["flops_per_second"] = peak.flops_per_second;
        out["threads"] = peak.threads;
        out["vector_bytes"] = peak.vector_bytes;
        out["fused"] = peak.fused;
        return out;
      },
      py::arg("precision") = "double", py::arg("threads") = 1, py::arg("seconds") = 0.05,
      py::arg("rounds") = 3,
      "The measured floating-point peak of `threads` threads (0: all cores) running independent "
      "vector FMAs at once in the widest registers the batched stages use: flops_per_second "
      "(all threads; an FMA counts two), threads, vector_bytes and whether the loop was fused.");

  m.def(
      "bench_batch",
      [](const std::string& chain, const Array& starts, const Array& ends, const Array& triangles,
         const Array& eta, const std::string& precision, int repeats, int threads, int batch,
         const std::string& lanes, const std::string& solver) {
        const auto queries = make_queries(chain, starts, ends, triangles, eta);
        const Options o =
            solver_options(make_options(-1, -1, -1), solver, Options{}.pieces, Options{}.iterations,
                           Options{}.dent_steps, Options{}.truncation, SqrtTable{});
        const BatchOptions b = batch_options(threads, batch, lanes);
        const BenchResult r = [&] {
          py::gil_scoped_release release;
          return bench_batch(queries, parse_precision(precision), o, b, repeats);
        }();
        py::dict d;
        d["us_per_tuple"] = r.us_per_tuple;
        py::dict phases;
        for (const auto& [name, us] : r.phases) phases[py::str(name)] = us;
        d["phases"] = phases;
        d["tuples"] = r.tuples;
        d["repeats"] = r.repeats;
        d["paths"] = r.paths;
        py::dict scalar;
        scalar["roots"] = r.roots_scalar;
        scalar["reduced"] = r.reduced;
        scalar["validation"] = r.validation_scalar;
        d["scalar_fallbacks"] = scalar;
        return d;
      },
      py::arg("chain"), py::arg("starts"), py::arg("ends"), py::arg("triangles"), py::arg("eta"),
      py::arg("precision") = "double", py::arg("repeats") = 5, py::arg("threads") = 1,
      py::arg("batch") = BatchOptions{}.batch, py::arg("lanes") = "auto",
      py::arg("solver") = "auto",
      "Wall µs per tuple of the batch API (all threads), and thread-µs per tuple by stage.");

  m.def(
      "bench",
      [](const std::string& chain, const Array& starts, const Array& ends, const Array& triangles,
         const Array& eta, const std::string& precision, int newton_steps, int repeats,
         const std::string& solver, int pieces, int iterations, int dent_steps, double truncation,
         const SqrtTable& sqrt_table) {
        const auto queries = make_queries(chain, starts, ends, triangles, eta);
        const Options o = solver_options(make_options(newton_steps, -1, -1), solver, pieces,
                                         iterations, dent_steps, truncation, sqrt_table);
        const BenchResult r = [&] {
          py::gil_scoped_release release;
          return bench(queries, parse_precision(precision), o, repeats);
        }();
        py::dict d;
        d["us_per_tuple"] = r.us_per_tuple;
        py::dict phases;  // insertion-ordered: phase order
        for (const auto& [name, us] : r.phases) phases[py::str(name)] = us;
        d["phases"] = phases;
        d["tuples"] = r.tuples;
        d["repeats"] = r.repeats;
        d["paths"] = r.paths;
        d["det_evaluations"] = r.det_evaluations;
        d["systems"] = r.systems;
        return d;
      },
      py::arg("chain"), py::arg("starts"), py::arg("ends"), py::arg("triangles"), py::arg("eta"),
      py::arg("precision") = "double", py::arg("newton_steps") = Options{}.newton_steps,
      py::arg("repeats") = 5, py::arg("solver") = "auto", py::arg("pieces") = Options{}.pieces,
      py::arg("iterations") = Options{}.iterations, py::arg("dent_steps") = Options{}.dent_steps,
      py::arg("truncation") = Options{}.truncation, py::arg("sqrt_table") = SqrtTable{});
}
