// Python binding of the renderer: a scene dictionary in, an image array and statistics out. The
// render runs on its own thread so that the caller's thread can show progress and turn Ctrl-C
// into a cancellation that still returns the rows finished so far.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <string>
#include <thread>

#include "specpoly/render/photon_reference.hpp"
#include "specpoly/render/renderer.hpp"

namespace py = pybind11;
using namespace specpoly::render;

namespace {

using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;
using Ints = py::array_t<int, py::array::c_style | py::array::forcecast>;

Vec vec(const py::handle& h, const std::string& field) {
  const auto values = h.cast<std::vector<double>>();
  if (values.size() != 3) throw SceneError(field + ": expected 3 numbers");
  return {values[0], values[1], values[2]};
}

std::vector<Vec> rows(const py::dict& d, const char* key) {
  const Doubles a = d[key].cast<Doubles>();
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw SceneError(std::string(key) + ": expected an (N, 3) array");
  std::vector<Vec> out(a.shape(0));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) out[i] = {a.at(i, 0), a.at(i, 1), a.at(i, 2)};
  return out;
}

Scene to_scene(const py::dict& d) {
  Scene s;
  s.positions = rows(d, "positions");
  s.normals = rows(d, "normals");
  const Ints triangles = d["triangles"].cast<Ints>();
  if (triangles.ndim() != 2 || triangles.shape(1) != 3)
    throw SceneError("triangles: expected an (F, 3) array");
  for (py::ssize_t t = 0; t < triangles.shape(0); ++t)
    s.triangles.push_back({triangles.at(t, 0), triangles.at(t, 1), triangles.at(t, 2)});
  const Ints material_of = d["material_of"].cast<Ints>();
  if (material_of.ndim() != 1) throw SceneError("material_of: expected an (F,) array");
  s.material_of.assign(material_of.data(), material_of.data() + material_of.shape(0));
  for (const auto& item : d["materials"]) {
    const py::dict m = item.cast<py::dict>();
    Material mat;
    mat.name = m["name"].cast<std::string>();
    const auto type = m["type"].cast<std::string>();
    const std::string field = "materials." + mat.name;
    if (type == "diffuse") {
      mat.kind = MaterialKind::kDiffuse;
    } else if (type == "conductor") {
      mat.kind = MaterialKind::kConductor;
    } else if (type == "dielectric") {
      mat.kind = MaterialKind::kDielectric;
    } else {
      throw SceneError(field + ".type: unknown material type '" + type + "'");
    }
    mat.albedo = vec(m["albedo"], field + ".albedo");
    mat.specular = vec(m["specular"], field + ".specular");
    mat.complex_ior = m["complex_ior"].cast<bool>();
    mat.eta = vec(m["eta"], field + ".eta");
    mat.k = vec(m["k"], field + ".k");
    mat.int_ior = m["int_ior"].cast<double>();
    mat.ext_ior = m["ext_ior"].cast<double>();
    s.materials.push_back(mat);
  }
  for (const auto& item : d["lights"]) {
    const py::dict l = item.cast<py::dict>();
    s.lights.push_back(
        {vec(l["position"], "lights.position"), vec(l["intensity"], "lights.intensity")});
  }
  const py::dict c = d["camera"].cast<py::dict>();
  s.camera.origin = vec(c["origin"], "camera.origin");
  s.camera.target = vec(c["target"], "camera.target");
  s.camera.up = vec(c["up"], "camera.up");
  s.camera.fov = c["fov"].cast<double>();
  s.camera.width = c["width"].cast<int>();
  s.camera.height = c["height"].cast<int>();
  s.chains = d["chains"].cast<std::vector<std::string>>();
  return s;
}

py::dict counts_dict(const ChainCounts& c) {
  py::dict d;
  d["tuples_all"] = c.tuples_all;
  d["tuples_tested"] = c.tuples_tested;
  d["tuples_solved"] = c.tuples_solved;
  d["paths_found"] = c.paths_found;
  d["paths_valid"] = c.paths_valid;
  return d;
}

py::dict stats_dict(const RenderStats& s) {
  py::dict d;
  d["seconds_camera"] = s.seconds_camera;
  d["seconds_pruning"] = s.seconds_pruning;
  d["seconds_solving"] = s.seconds_solving;
  d["seconds_validation"] = s.seconds_validation;
  d["seconds_glints"] = s.seconds_glints;
  d["pixels"] = s.pixels;
  d["shading_points"] = s.shading_points;
  d["glint_paths"] = s.glint_paths;
  py::dict caustics, glints;
  for (const auto& [k, v] : s.caustics) caustics[py::str(k)] = counts_dict(v);
  for (const auto& [k, v] : s.glints) glints[py::str(k)] = counts_dict(v);
  d["caustics"] = caustics;
  d["glints"] = glints;
  return d;
}

py::dict render(const Renderer& renderer, py::object tile_arg, int threads, py::object progress) {
  const Camera& camera = renderer.scene().camera;
  Tile tile{0, 0, camera.width, camera.height};
  if (!tile_arg.is_none()) {
    const auto t = tile_arg.cast<std::vector<int>>();
    if (t.size() != 4) throw SceneError("tile: expected (x0, y0, x1, y1)");
    tile = {t[0], t[1], t[2], t[3]};
  }
  std::atomic<bool> cancel{false};
  std::atomic<long long> rows_done{0};
  RenderStats stats;
  Image image;
  std::exception_ptr failure;
  bool interrupted = false;
  {
    py::gil_scoped_release release;
    // The worker wakes the poll when it ends, so a small tile does not wait out a poll period
    // (a tile farm renders many of them).
    std::mutex mutex;
    std::condition_variable ended;
    bool finished = false;
    std::thread worker([&] {
      try {
        image = renderer.render(tile, threads, &cancel, &rows_done, &stats);
      } catch (...) {
        failure = std::current_exception();
      }
      const std::lock_guard<std::mutex> lock(mutex);
      finished = true;
      ended.notify_one();
    });
    while (true) {
      {
        std::unique_lock<std::mutex> lock(mutex);
        if (ended.wait_for(lock, std::chrono::milliseconds(50), [&] { return finished; })) break;
      }
      py::gil_scoped_acquire acquire;
      if (PyErr_CheckSignals() != 0) {
        PyErr_Clear();
        interrupted = true;
        cancel = true;
      }
      if (!progress.is_none() && !interrupted) {
        try {
          progress(rows_done.load(), tile.y1 - tile.y0);
        } catch (py::error_already_set& e) {
          if (!e.matches(PyExc_KeyboardInterrupt)) {
            cancel = true;
            py::gil_scoped_release again;
            worker.join();
            throw;
          }
          interrupted = true;
          cancel = true;
        }
      }
      if (interrupted) break;
    }
    worker.join();
  }
  if (failure) std::rethrow_exception(failure);
  const int width = tile.x1 - tile.x0, height = tile.y1 - tile.y0;
  py::array_t<float> pixels({height, width, 3});
  std::copy(image.rgb.begin(), image.rgb.end(), pixels.mutable_data());
  py::dict out;
  out["image"] = pixels;
  out["complete"] = image.complete && !interrupted;
  out["interrupted"] = interrupted;
  out["stats"] = stats_dict(stats);
  out["tile"] = py::make_tuple(tile.x0, tile.y0, tile.x1, tile.y1);
  return out;
}

py::dict render_reference(Renderer& renderer, long long photons, double radius, double light_radius,
                          int samples, std::uint64_t seed, int threads, py::object progress) {
  if (photons <= 0) throw SceneError("photons: must be positive");
  if (radius < 0 || light_radius < 0 || samples < 1)
    throw SceneError("radius, light_radius and samples: must be positive");
  PhotonSettings settings;
  settings.photons = photons;
  settings.radius = radius;
  settings.seed = seed;
  settings.dielectric_reflection = renderer.dielectric_reflection();
  std::unique_ptr<PhotonMap> map;
  {
    py::gil_scoped_release release;
    map = std::make_unique<PhotonMap>(renderer.scene(), renderer.rays(), renderer.scene().chains,
                                      settings, threads);
  }
  const int before = renderer.samples();
  renderer.set_reference(map.get(), light_radius, samples);
  py::dict out;
  try {
    out = render(renderer, py::none(), threads, progress);
  } catch (...) {
    renderer.set_reference(nullptr, 0, before);
    throw;
  }
  renderer.set_reference(nullptr, 0, before);
  out["photons_stored"] = map->stored();
  out["photon_radius"] = map->radius();
  return out;
}

}  // namespace

void bind_render(py::module_& m) {
  py::register_exception<SceneError>(m, "SceneError", PyExc_ValueError);
  py::class_<Renderer>(m, "Renderer")
      .def(py::init([](const py::dict& scene, bool dielectric_reflection, int max_bounces,
                       bool prune, bool direct_light, int samples) {
             RenderSettings settings;
             settings.samples = std::max(1, samples);
             settings.prune = prune;
             settings.direct_light = direct_light;
             settings.dielectric_reflection = dielectric_reflection;
             settings.max_camera_bounces = max_bounces;
             return std::make_unique<Renderer>(to_scene(scene), settings);
           }),
           py::arg("scene"), py::arg("dielectric_reflection") = false,
           py::arg("max_camera_bounces") = 6, py::arg("prune") = true,
           py::arg("direct_light") = true, py::arg("samples") = 1)
      .def_property_readonly("seconds_setup", &Renderer::seconds_setup)
      .def_property_readonly("chains", [](const Renderer& r) { return r.scene().chains; })
      .def("render", &render, py::arg("tile") = py::none(), py::arg("threads") = 0,
           py::arg("progress") = py::none())
      .def("render_reference", &render_reference, py::arg("photons"), py::arg("radius") = 0.0,
           py::arg("light_radius") = 0.0, py::arg("samples") = 1, py::arg("seed") = 1,
           py::arg("threads") = 0, py::arg("progress") = py::none());
  m.def(
      "missing_chains",
      [](const std::vector<std::string>& chains) {
        Scene s;
        s.chains = chains;
        return missing_chains(s);
      },
      py::arg("chains"));
}
