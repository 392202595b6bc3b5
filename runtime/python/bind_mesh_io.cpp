// Python binding of the mesh loaders that live in C++ (OBJ through tinyobjloader).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <string>
#include <vector>

#include "specpoly/render/obj_loader.hpp"

namespace py = pybind11;

namespace {

template <typename T, size_t N>
py::array_t<T> to_array(const std::vector<std::array<T, N>>& rows) {
  py::array_t<T> out({static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(N)});
  auto view = out.template mutable_unchecked<2>();
  for (size_t i = 0; i < rows.size(); ++i)
    for (size_t j = 0; j < N; ++j) view(i, j) = rows[i][j];
  return out;
}

}  // namespace

void bind_mesh_io(py::module_& m) {
  m.def(
      "load_obj",
      [](const std::string& path) {
        specpoly::render::ObjMesh mesh;
        try {
          mesh = specpoly::render::load_obj(path);
        } catch (const specpoly::render::ObjError& error) {
          throw py::value_error(error.what());
        }
        py::dict d;
        d["positions"] = to_array(mesh.positions);
        d["normals"] = mesh.normals.empty() ? py::object(py::none()) : to_array(mesh.normals);
        d["triangles"] = to_array(mesh.triangles);
        return d;
      },
      py::arg("path"),
      "Loads a Wavefront OBJ file: positions (V, 3) float64, normals (V, 3) float64 or None, "
      "triangles (F, 3) int32. Raises ValueError with one line naming the file and line.");
}
