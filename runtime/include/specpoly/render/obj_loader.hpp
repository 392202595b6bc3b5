// Wavefront OBJ meshes as unified, triangulated vertex arrays.
#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace specpoly::render {

// One line, "path:line: message" where the line is known, else "path: message".
class ObjError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ObjMesh {
  std::vector<std::array<double, 3>> positions;
  std::vector<std::array<double, 3>> normals;  // one per position, or empty: the file has none
  std::vector<std::array<int, 3>> triangles;   // polygons split into fans
};

// Faces go through tinyobjloader; the numbers on `v` and `vn` lines are read here in double (the
// linked tinyobjloader is its float build, and it reads "nan" as 0 without a word). A vertex is
// one (position, normal) pair of the file. Throws ObjError: unreadable file, parse errors,
// non-finite or missing coordinates, indices out of range, zero normals that a face uses, and
// faces without normals in a file whose other faces have them.
ObjMesh load_obj(const std::string& path);

}  // namespace specpoly::render
