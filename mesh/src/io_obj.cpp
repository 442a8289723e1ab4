// Wavefront OBJ. Plain files take the fast path (io_obj_fast.cpp); the reference reader takes
// the rest: tinyobjloader does the parsing; a first pass over the text checks what it lets
// through silently (non-numeric or non-finite coordinates, faces with fewer than three corners,
// indices out of range) and records each face's line for later error messages.
#include <tiny_obj_loader.h>

#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "geotrace/mesh/errors.h"
#include "geotrace/mesh/io.h"
#include "io_common.h"

namespace geotrace {

namespace {

struct ObjScan {
  std::vector<std::uint64_t> face_lines;  // line of every `f` statement, in file order
};

// Checks one reference `v`, `v/t`, `v//n` or `v/t/n`; `count` is how many of that element the
// file has defined so far (negative indices count back from there).
void check_index(std::string_view token, std::int64_t count, const char* what, const char* plural,
                 const std::string& at) {
  std::int64_t i = 0;
  if (!detail::parse_number(token, i))
    throw InputError(at + ": " + what + " index '" + std::string(token) + "' is not an integer");
  if (i == 0) throw InputError(at + ": " + what + " index 0 (OBJ indices start at 1)");
  if (i < 0 ? count + i < 0 : i > count)
    throw InputError(at + ": " + what + " index " + std::to_string(i) + " out of range (" + std::to_string(count) +
                     " " + plural + " defined so far)");
}

ObjScan scan_obj(const std::string& path, std::string_view text) {
  ObjScan scan;
  std::int64_t vertices = 0, normals = 0;
  std::uint64_t line_no = 0;
  for (std::size_t pos = 0; pos < text.size();) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view rest = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    const std::string_view key = detail::next_token(rest);
    if (key == "v" || key == "vn") {
      const bool is_vertex = key == "v";
      for (int k = 0; k < 3; ++k) {
        const std::string_view token = detail::next_token(rest);
        double x = 0.0;
        const std::string at = path + ": line " + std::to_string(line_no);
        if (token.empty()) throw InputError(at + ": " + (is_vertex ? "vertex" : "normal") + " needs three coordinates");
        if (!detail::parse_number(token, x))
          throw InputError(at + ": coordinate '" + std::string(token) + "' is not a number");
        if (!std::isfinite(x)) throw InputError(at + ": non-finite coordinate '" + std::string(token) + "'");
      }
      ++(is_vertex ? vertices : normals);
    } else if (key == "f") {
      scan.face_lines.push_back(line_no);
      const std::string at = path + ": line " + std::to_string(line_no);
      int corners = 0;
      for (std::string_view token = detail::next_token(rest); !token.empty(); token = detail::next_token(rest)) {
        ++corners;
        const std::size_t slash = token.find('/');
        check_index(token.substr(0, slash), vertices, "vertex", "vertices", at);
        if (slash == std::string_view::npos) continue;
        const std::size_t slash2 = token.find('/', slash + 1);
        if (slash2 != std::string_view::npos && slash2 + 1 < token.size())
          check_index(token.substr(slash2 + 1), normals, "normal", "normals", at);
      }
      if (corners < 3) throw InputError(at + ": face has " + std::to_string(corners) + " corners (at least 3 needed)");
      if (corners > 255) throw InputError(at + ": face has " + std::to_string(corners) + " corners (at most 255 supported)");
    }
  }
  return scan;
}

}  // namespace

TriangleSoup read_obj(const std::string& path) { return parse_obj(detail::read_file_bytes(path), path); }

TriangleSoup parse_obj(std::string_view text, const std::string& path) {
  if (std::optional<TriangleSoup> soup = parse_obj_fast(text, path)) return std::move(*soup);
  return parse_obj_reference(text, path);
}

TriangleSoup parse_obj_reference(std::string_view text, const std::string& path) {
  if (detail::looks_binary(text)) throw InputError(path + ": not a text OBJ file (binary data)");
  const ObjScan scan = scan_obj(path, text);

  tinyobj::ObjReaderConfig config;
  config.triangulate = false;  // we fan-triangulate ourselves to keep polygon <-> triangle ids
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  if (!reader.ParseFromString(std::string(text), std::string(), config)) {
    std::string message = reader.Error();
    message = message.substr(0, message.find('\n'));
    throw InputError(path + ": " + (message.empty() ? std::string("cannot parse OBJ") : message));
  }
  const tinyobj::attrib_t& attrib = reader.GetAttrib();

  TriangleSoup soup;
  soup.source = path;
  const std::size_t nv = attrib.vertices.size() / 3, nn = attrib.normals.size() / 3;
  soup.positions.resize(nv);
  for (std::size_t v = 0; v < nv; ++v)
    soup.positions[v] = {attrib.vertices[3 * v], attrib.vertices[3 * v + 1], attrib.vertices[3 * v + 2]};

  std::vector<std::uint32_t> corners;
  std::vector<Vec3> normals;
  std::size_t polygon = 0;
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    std::size_t offset = 0;
    for (const unsigned char n : shape.mesh.num_face_vertices) {
      const std::uint64_t line = polygon < scan.face_lines.size() ? scan.face_lines[polygon] : 0;
      corners.clear();
      normals.clear();
      bool any_normal = false;
      for (std::size_t k = 0; k < n; ++k) {
        const tinyobj::index_t& index = shape.mesh.indices[offset + k];
        if (index.vertex_index < 0 || std::size_t(index.vertex_index) >= nv)
          throw InputError(path + ": line " + std::to_string(line) + ": vertex index out of range");
        corners.push_back(std::uint32_t(index.vertex_index));
        const bool has = index.normal_index >= 0 && std::size_t(index.normal_index) < nn;
        any_normal |= has;
        normals.push_back(has ? Vec3{attrib.normals[3 * index.normal_index], attrib.normals[3 * index.normal_index + 1],
                                     attrib.normals[3 * index.normal_index + 2]}
                              : Vec3{});
      }
      soup.add_polygon(corners, any_normal ? std::span<const Vec3>(normals) : std::span<const Vec3>(), line);
      offset += n;
      ++polygon;
    }
  }
  return soup;
}

}  // namespace geotrace
