// Python binding of the mesh loaders that live in C++ (OBJ through tinyobjloader).
#include <pybind11/pybind11.h>

namespace py = pybind11;

void bind_mesh_io(py::module_& m) { (void)m; }
