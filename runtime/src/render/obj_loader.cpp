#include "specpoly/render/obj_loader.hpp"

#include <tiny_obj_loader.h>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <unordered_map>

namespace specpoly::render {
namespace {

// What the pre-scan keeps of the file: coordinates in double with their lines, and the line of
// every face in file order (tinyobjloader reports faces in that order but without lines).
struct Scan {
  std::vector<std::array<double, 3>> positions, normals;
  std::vector<int> position_lines, normal_lines, face_lines;
};

[[noreturn]] void fail(const std::string& path, int line, const std::string& message) {
  if (line > 0) throw ObjError(path + ":" + std::to_string(line) + ": " + message);
  throw ObjError(path + ": " + message);
}

bool is_blank(char c) { return c == ' ' || c == '\t'; }

// The first three numbers after a `v` or `vn` keyword; extra ones (w, vertex colours) are
// tinyobjloader's business.
std::array<double, 3> read_triple(const std::string& path, int line, const char* text,
                                  const char* what) {
  std::array<double, 3> out{};
  for (int i = 0; i < 3; ++i) {
    char* end = nullptr;
    out[i] = std::strtod(text, &end);
    if (end == text || (*end != '\0' && !is_blank(*end)))
      fail(path, line, std::string(what) + " needs three numbers");
    if (!std::isfinite(out[i])) fail(path, line, std::string(what) + " is not finite");
    text = end;
  }
  return out;
}

int count_tokens(const char* text) {
  int n = 0;
  while (*text) {
    while (is_blank(*text)) ++text;
    if (!*text) break;
    ++n;
    while (*text && !is_blank(*text)) ++text;
  }
  return n;
}

// Keywords are recognised exactly as tinyobjloader does (leading blanks, keyword, blank), so the
// k-th `v` line here is its k-th position.
Scan scan(const std::string& path, const std::string& text) {
  Scan s;
  std::istringstream in(text);
  std::string raw;
  int line = 0;
  while (std::getline(in, raw)) {
    ++line;
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();
    const char* p = raw.c_str();
    while (is_blank(*p)) ++p;
    if (p[0] == 'v' && is_blank(p[1])) {
      s.positions.push_back(read_triple(path, line, p + 2, "vertex position"));
      s.position_lines.push_back(line);
    } else if (p[0] == 'v' && p[1] == 'n' && is_blank(p[2])) {
      s.normals.push_back(read_triple(path, line, p + 3, "vertex normal"));
      s.normal_lines.push_back(line);
    } else if (p[0] == 'f' && is_blank(p[1])) {
      if (count_tokens(p + 2) < 3) fail(path, line, "a face needs at least three vertices");
      s.face_lines.push_back(line);
    }
  }
  return s;
}

// tinyobjloader's messages end in "line N.)" or "line: N"; the number moves to the front.
[[noreturn]] void fail_tinyobj(const std::string& path, std::string message) {
  const size_t eol = message.find('\n');
  if (eol != std::string::npos) message.resize(eol);
  int line = 0;
  const size_t at = message.find("line");
  if (at != std::string::npos) {
    size_t i = at + 4;
    while (i < message.size() && !std::isdigit(static_cast<unsigned char>(message[i]))) ++i;
    if (i < message.size()) line = std::atoi(message.c_str() + i);
  }
  fail(path, line, message.empty() ? "cannot parse the file" : message);
}

}  // namespace

ObjMesh load_obj(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) fail(path, 0, "cannot open the file");
  std::stringstream buffer;
  buffer << file.rdbuf();
  const std::string text = buffer.str();
  const Scan s = scan(path, text);

  tinyobj::ObjReaderConfig config;
  config.triangulate = false;  // fans are built below, where each face's line is known
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  if (!reader.ParseFromString(text, "", config)) fail_tinyobj(path, reader.Error());
  const tinyobj::attrib_t& attrib = reader.GetAttrib();
  if (attrib.vertices.size() != 3 * s.positions.size() ||
      attrib.normals.size() != 3 * s.normals.size())
    fail(path, 0, "tinyobjloader and the pre-scan disagree on the number of vertices");

  size_t faces = 0;
  bool any_normal = false;
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    faces += shape.mesh.num_face_vertices.size();
    for (const tinyobj::index_t& index : shape.mesh.indices)
      any_normal = any_normal || index.normal_index >= 0;
  }
  const bool lines_known = faces == s.face_lines.size();

  ObjMesh mesh;
  std::unordered_map<uint64_t, int> unified;  // (position, normal) -> vertex
  const int np = static_cast<int>(s.positions.size());
  const int nn = static_cast<int>(s.normals.size());
  size_t face = 0;
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    size_t first = 0;
    for (const unsigned char corners : shape.mesh.num_face_vertices) {
      const int line = lines_known ? s.face_lines[face] : 0;
      const std::string where = lines_known ? "" : "face " + std::to_string(face) + ": ";
      std::vector<int> polygon;
      for (size_t c = 0; c < corners; ++c) {
        const tinyobj::index_t& index = shape.mesh.indices[first + c];
        const int v = index.vertex_index, n = index.normal_index;
        if (v < 0 || v >= np)
          fail(path, line,
               where + "vertex index " + std::to_string(v + 1) + " is out of range (the file has " +
                   std::to_string(np) + " positions)");
        if (any_normal && n < 0)
          fail(path, line, where + "face without vertex normals in a file whose faces have them");
        if (n >= nn)
          fail(path, line,
               where + "normal index " + std::to_string(n + 1) + " is out of range (the file has " +
                   std::to_string(nn) + " normals)");
        if (n >= 0) {
          const auto& normal = s.normals[n];
          if (normal[0] == 0 && normal[1] == 0 && normal[2] == 0)
            fail(path, s.normal_lines[n],
                 "zero vertex normal (used by the face on line " + std::to_string(line) + ")");
        }
        const uint64_t key =
            static_cast<uint64_t>(v) * static_cast<uint64_t>(nn + 1) + static_cast<uint64_t>(n + 1);
        const auto [it, added] = unified.emplace(key, static_cast<int>(mesh.positions.size()));
        if (added) {
          mesh.positions.push_back(s.positions[v]);
          if (n >= 0) mesh.normals.push_back(s.normals[n]);
        }
        polygon.push_back(it->second);
      }
      for (size_t c = 1; c + 1 < polygon.size(); ++c)
        mesh.triangles.push_back({polygon[0], polygon[c], polygon[c + 1]});
      first += corners;
      ++face;
    }
  }
  return mesh;
}

}  // namespace specpoly::render
