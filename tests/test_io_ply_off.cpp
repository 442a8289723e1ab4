// PLY and OFF readers: encodings, skipped properties and elements, normals, polygons, error messages,
// robustness against truncated or corrupted files, and the shared PLY meshes.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "geotrace/mesh/errors.h"
#include "geotrace/mesh/generators.h"
#include "geotrace/mesh/io.h"
#include "geotrace/mesh/soup.h"
#include "support.h"

namespace {

using geotrace::InputError;
using geotrace::TriangleSoup;
using geotrace::Vec3;
using Triangle = std::array<std::uint32_t, 3>;

// A fresh folder under the system temp directory, removed with everything in it at scope exit.
class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
    dir_ = std::filesystem::temp_directory_path() /
           ("geotrace_io_ply_off_" + std::to_string(std::random_device{}()) + "_" + std::to_string(stamp) +
            "_" + std::to_string(counter++));
    std::filesystem::create_directories(dir_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  // Writes `bytes` to a file `name` in the folder and returns its path.
  std::string write(const std::string& name, const std::string& bytes) const {
    const std::filesystem::path path = dir_ / name;
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    REQUIRE(out.good());
    return path.string();
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

 private:
  std::filesystem::path dir_;
};

// The message of the InputError that `read` throws; empty if it throws none.
template <class F>
std::string input_error_of(F&& read) {
  try {
    read();
  } catch (const InputError& e) {
    return e.what();
  }
  return {};
}

// The message is one line and reads "<path>: <expected>...".
void check_message(const std::string& message, const std::string& path, const std::string& expected) {
  CAPTURE(message);
  CHECK(message.starts_with(path + ": " + expected));
  CHECK(message.find('\n') == std::string::npos);
}

void replace_once(std::string& text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  REQUIRE(at != std::string::npos);
  text.replace(at, from.size(), to);
}

// --- PLY writer for the tests: one description, any of the three encodings ---------------------

struct PlyProperty {
  std::string type;
  std::string name;
  std::string list_count_type;  // non-empty for a list property
};
struct PlyElement {
  std::string name;
  std::vector<PlyProperty> properties;
  // One row per item: the property values in order; a list gives its length, then its items.
  std::vector<std::vector<double>> rows;
};

template <class T>
void put_bytes(std::string& out, T value, bool big) {
  auto bytes = std::bit_cast<std::array<unsigned char, sizeof(T)>>(value);
  if (big == (std::endian::native == std::endian::little)) std::reverse(bytes.begin(), bytes.end());
  out.append(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

void put_value(std::string& out, const std::string& type, double v, bool big) {
  if (type == "char" || type == "int8") return put_bytes(out, static_cast<std::int8_t>(v), big);
  if (type == "uchar" || type == "uint8") return put_bytes(out, static_cast<std::uint8_t>(v), big);
  if (type == "short" || type == "int16") return put_bytes(out, static_cast<std::int16_t>(v), big);
  if (type == "ushort" || type == "uint16") return put_bytes(out, static_cast<std::uint16_t>(v), big);
  if (type == "int" || type == "int32") return put_bytes(out, static_cast<std::int32_t>(v), big);
  if (type == "uint" || type == "uint32") return put_bytes(out, static_cast<std::uint32_t>(v), big);
  if (type == "float" || type == "float32") return put_bytes(out, static_cast<float>(v), big);
  REQUIRE((type == "double" || type == "float64"));
  put_bytes(out, v, big);
}

std::string ascii_value(const std::string& type, double v) {
  std::ostringstream s;
  if (type.find("float") != std::string::npos || type == "double" || !std::isfinite(v)) {
    s.precision(17);
    s << v;
  } else {
    s << static_cast<long long>(v);
  }
  return s.str();
}

// format: "ascii", "binary_little_endian" or "binary_big_endian". `header_extra` goes after the
// format line (comments, obj_info).
std::string ply_file(const std::string& format, const std::vector<PlyElement>& elements,
                     const std::string& header_extra = "") {
  std::string text = "ply\nformat " + format + " 1.0\n" + header_extra;
  for (const PlyElement& e : elements) {
    text += "element " + e.name + " " + std::to_string(e.rows.size()) + "\n";
    for (const PlyProperty& p : e.properties)
      text += "property " + (p.list_count_type.empty() ? "" : "list " + p.list_count_type + " ") + p.type +
              " " + p.name + "\n";
  }
  text += "end_header\n";
  const bool ascii = format == "ascii";
  const bool big = format == "binary_big_endian";
  for (const PlyElement& e : elements)
    for (const std::vector<double>& row : e.rows) {
      std::size_t k = 0;
      std::string line;
      const auto put = [&](const std::string& type) {
        REQUIRE(k < row.size());
        if (ascii) {
          if (!line.empty()) line += ' ';
          line += ascii_value(type, row[k]);
        } else {
          put_value(text, type, row[k], big);
        }
        ++k;
      };
      for (const PlyProperty& p : e.properties) {
        if (p.list_count_type.empty()) {
          put(p.type);
          continue;
        }
        const auto n = static_cast<std::size_t>(std::max(0.0, row.at(k)));
        put(p.list_count_type);
        for (std::size_t j = 0; j < n; ++j) put(p.type);
      }
      REQUIRE(k == row.size());
      if (ascii) text += line + "\n";
    }
  return text;
}

const std::vector<std::string> ply_formats{"ascii", "binary_little_endian", "binary_big_endian"};

// The tetrahedron every test reads: four vertices, four outward triangles.
const std::vector<Vec3> tetra_positions{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
const std::vector<Triangle> tetra_triangles{{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
const std::vector<Vec3> tetra_normals{{-1, -1, -1}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};

PlyElement tetra_vertices(const std::string& type = "float", bool normals = false) {
  PlyElement e{"vertex", {{type, "x", ""}, {type, "y", ""}, {type, "z", ""}}, {}};
  if (normals)
    e.properties.insert(e.properties.end(), {{type, "nx", ""}, {type, "ny", ""}, {type, "nz", ""}});
  for (std::size_t v = 0; v < tetra_positions.size(); ++v) {
    const Vec3& p = tetra_positions[v];
    const Vec3& n = tetra_normals[v];
    e.rows.push_back(normals ? std::vector<double>{p.x, p.y, p.z, n.x, n.y, n.z}
                             : std::vector<double>{p.x, p.y, p.z});
  }
  return e;
}

PlyElement tetra_faces(const std::string& count_type = "uchar", const std::string& index_type = "int") {
  PlyElement e{"face", {{index_type, "vertex_indices", count_type}}, {}};
  for (const Triangle& t : tetra_triangles) e.rows.push_back({3, double(t[0]), double(t[1]), double(t[2])});
  return e;
}

// The tetrahedron's positions and triangles, one polygon per triangle.
void check_tetrahedron(const TriangleSoup& soup, const std::string& path) {
  CHECK(soup.source == path);
  CHECK(soup.positions == tetra_positions);
  CHECK(soup.triangles == tetra_triangles);
  CHECK(soup.triangle_polygon == std::vector<std::uint32_t>{0, 1, 2, 3});
  CHECK(soup.polygon_line.size() == 4);
}

// Every corner of every triangle holds its vertex's normal.
void check_tetra_corner_normals(const TriangleSoup& soup) {
  REQUIRE(soup.corner_normals.size() == 3 * soup.triangles.size());
  for (std::size_t t = 0; t < soup.triangles.size(); ++t)
    for (std::size_t k = 0; k < 3; ++k)
      CHECK(soup.corner_normals[3 * t + k] == tetra_normals[soup.triangles[t][k]]);
}

const std::string tetra_off =
    "OFF\n"
    "4 4 6\n"
    "0 0 0\n"
    "1 0 0\n"
    "0 1 0\n"
    "0 0 1\n"
    "3 0 2 1\n"
    "3 0 1 3\n"
    "3 0 3 2\n"
    "3 1 2 3\n";

// A binary PLY laid out as VCGLib writes one (the shared moebius.ply, GPL, not bundled): a
// Moebius strip of 80 vertices and 80 triangles, vertex flags and RGBA colour after the
// coordinates, a flags property after each face's index list: 3,275 bytes, as that file.
std::string vcglib_style_moebius() {
  const TriangleSoup strip = geotrace::make_moebius(40, 0.3);
  PlyElement vertices{"vertex",
                      {{"float", "x", ""}, {"float", "y", ""}, {"float", "z", ""}, {"int", "flags", ""},
                       {"uchar", "red", ""}, {"uchar", "green", ""}, {"uchar", "blue", ""}, {"uchar", "alpha", ""}},
                      {}};
  for (const Vec3& p : strip.positions) vertices.rows.push_back({p.x, p.y, p.z, 0, 192, 192, 192, 255});
  PlyElement faces{"face", {{"int", "vertex_indices", "uchar"}, {"int", "flags", ""}}, {}};
  for (const Triangle& t : strip.triangles) faces.rows.push_back({3, double(t[0]), double(t[1]), double(t[2]), 0});
  return ply_file("binary_little_endian", {vertices, faces}, "comment VCGLIB generated\n");
}

}  // namespace

// ------------------------------------------------------------------------------------------------
// PLY: reading

TEST_CASE("PLY ascii tetrahedron: positions, triangles in file corner order, face lines") {
  TempDir dir;
  const std::string path = dir.write("tetra.ply", ply_file("ascii", {tetra_vertices(), tetra_faces()}));
  const TriangleSoup soup = geotrace::read_ply(path);
  check_tetrahedron(soup, path);
  // Header: 9 lines, then 4 vertex lines; faces are on lines 14..17.
  CHECK(soup.polygon_line == std::vector<std::uint64_t>{14, 15, 16, 17});
  CHECK(soup.corner_normals.empty());
  CHECK(soup.where(3) == path + ": line 17");
}

TEST_CASE("PLY binary little- and big-endian tetrahedra read like ascii, with line 0") {
  TempDir dir;
  for (const std::string format : {"binary_little_endian", "binary_big_endian"}) {
    CAPTURE(format);
    const std::string path = dir.write(format + ".ply", ply_file(format, {tetra_vertices(), tetra_faces()}));
    const TriangleSoup soup = geotrace::read_ply(path);
    check_tetrahedron(soup, path);
    CHECK(soup.polygon_line == std::vector<std::uint64_t>(4, 0));
    CHECK(soup.where(2) == path + ": face 2");
  }
}

TEST_CASE("PLY vertex nx ny nz become per-corner normals in all three encodings") {
  TempDir dir;
  for (const std::string& format : ply_formats) {
    CAPTURE(format);
    const std::string path =
        dir.write(format + ".ply", ply_file(format, {tetra_vertices("double", true), tetra_faces()}));
    const TriangleSoup soup = geotrace::read_ply(path);
    check_tetrahedron(soup, path);
    check_tetra_corner_normals(soup);
  }
}

TEST_CASE("PLY with only some of nx ny nz has no normals") {
  TempDir dir;
  PlyElement vertices = tetra_vertices();
  vertices.properties.push_back({"float", "nx", ""});
  for (auto& row : vertices.rows) row.push_back(1.0);
  const std::string path = dir.write("partial.ply", ply_file("ascii", {vertices, tetra_faces()}));
  const TriangleSoup soup = geotrace::read_ply(path);
  check_tetrahedron(soup, path);
  CHECK(soup.corner_normals.empty());
}

TEST_CASE("PLY quads and pentagons are fan-triangulated with triangle_polygon and normals per corner") {
  TempDir dir;
  PlyElement vertices{"vertex",
                      {{"float", "x", ""},
                       {"float", "y", ""},
                       {"float", "z", ""},
                       {"float", "nx", ""},
                       {"float", "ny", ""},
                       {"float", "nz", ""}},
                      {}};
  for (int v = 0; v < 6; ++v) vertices.rows.push_back({double(v), double(v * v), 0, 0, 0, double(v)});
  const PlyElement faces{
      "face", {{"int", "vertex_indices", "uchar"}}, {{4, 0, 1, 2, 3}, {3, 5, 4, 3}, {5, 1, 2, 3, 4, 5}}};
  for (const std::string& format : ply_formats) {
    CAPTURE(format);
    const std::string path = dir.write(format + ".ply", ply_file(format, {vertices, faces}));
    const TriangleSoup soup = geotrace::read_ply(path);
    CHECK(soup.triangles ==
          std::vector<Triangle>{{0, 1, 2}, {0, 2, 3}, {5, 4, 3}, {1, 2, 3}, {1, 3, 4}, {1, 4, 5}});
    CHECK(soup.triangle_polygon == std::vector<std::uint32_t>{0, 0, 1, 2, 2, 2});
    CHECK(soup.polygon_line.size() == 3);
    REQUIRE(soup.corner_normals.size() == 18);
    for (std::size_t c = 0; c < 18; ++c)
      CHECK(soup.corner_normals[c] == Vec3{0, 0, double(soup.triangles[c / 3][c % 3])});
  }
}

TEST_CASE("PLY skips extra vertex and face properties, list properties and extra elements in all encodings") {
  TempDir dir;
  PlyElement vertices{"vertex",
                      {{"int", "flags", ""},
                       {"float", "x", ""},
                       {"float", "weights", "uchar"},
                       {"float", "y", ""},
                       {"uchar", "red", ""},
                       {"uchar", "green", ""},
                       {"uchar", "blue", ""},
                       {"uchar", "alpha", ""},
                       {"float", "z", ""},
                       {"int", "flags2", ""}},
                      {}};
  for (std::size_t v = 0; v < 4; ++v) {
    const Vec3& p = tetra_positions[v];
    std::vector<double> row{12345, p.x, double(v)};
    for (std::size_t k = 0; k < v; ++k) row.push_back(0.5 + double(k));  // lists of length 0..3
    row.insert(row.end(), {p.y, 255, 128, 7, 1, p.z, -99});
    vertices.rows.push_back(row);
  }
  const PlyElement edges{
      "edge", {{"int", "vertex1", ""}, {"int", "vertex2", ""}, {"uchar", "red", ""}}, {{0, 1, 9}, {1, 2, 9}}};
  const PlyElement nothing{"nothing", {}, {{}, {}, {}}};  // items without properties take no bytes
  PlyElement faces{"face",
                   {{"uchar", "tag", ""},
                    {"int", "vertex_indices", "uchar"},
                    {"int", "flags", ""},
                    {"double", "extra", "ushort"}},
                   {}};
  for (const Triangle& t : tetra_triangles)
    faces.rows.push_back({42, 3, double(t[0]), double(t[1]), double(t[2]), -7, 2, 1.5, 2.5});
  const PlyElement material{"material", {{"uchar", "red", ""}, {"float", "shine", ""}}, {{1, 0.25}}};
  for (const std::string& format : ply_formats) {
    CAPTURE(format);
    const std::string path =
        dir.write(format + ".ply", ply_file(format, {vertices, edges, nothing, faces, material}));
    const TriangleSoup soup = geotrace::read_ply(path);
    check_tetrahedron(soup, path);
    CHECK(soup.corner_normals.empty());
  }
}

TEST_CASE("PLY accepts every scalar type name and alias for coordinates, list counts and indices") {
  TempDir dir;
  const std::vector<std::string> integer_types{"char",   "int8",   "uchar", "uint8", "short", "int16",
                                               "ushort", "uint16", "int",   "int32", "uint",  "uint32"};
  std::vector<std::string> all_types = integer_types;
  all_types.insert(all_types.end(), {"float", "float32", "double", "float64"});
  for (const std::string& format : ply_formats)
    for (std::size_t k = 0; k < all_types.size(); ++k) {
      const std::string& coordinate_type = all_types[k];
      const std::string& index_type = integer_types[k % integer_types.size()];
      const std::string& count_type = integer_types[(k + 5) % integer_types.size()];
      CAPTURE(format);
      CAPTURE(coordinate_type);
      CAPTURE(index_type);
      CAPTURE(count_type);
      const std::string path =
          dir.write("types.ply",
                    ply_file(format, {tetra_vertices(coordinate_type), tetra_faces(count_type, index_type)}));
      check_tetrahedron(geotrace::read_ply(path), path);
    }
}

TEST_CASE("PLY face element before the vertex element still gets its indices checked and its normals") {
  TempDir dir;
  for (const std::string& format : ply_formats) {
    CAPTURE(format);
    const std::string path =
        dir.write(format + ".ply", ply_file(format, {tetra_faces(), tetra_vertices("float", true)}));
    const TriangleSoup soup = geotrace::read_ply(path);
    check_tetrahedron(soup, path);
    check_tetra_corner_normals(soup);
  }
}

TEST_CASE("PLY header comments, obj_info, CRLF line ends, blank body lines and the vertex_index name") {
  TempDir dir;
  const std::string text =
      "ply\r\n"
      "format ascii 1.0\r\n"
      "comment made by hand\r\n"
      "obj_info a tetrahedron\r\n"
      "element vertex 4\r\n"
      "property float x\r\n"
      "property float y\r\n"
      "comment between properties\r\n"
      "property float z\r\n"
      "element face 4\r\n"
      "property list uchar uint vertex_index\r\n"
      "end_header\r\n"
      "0 0 0\r\n"
      "1 0 0\r\n"
      "\r\n"
      "0 1 0\r\n"
      "0 0 1\r\n"
      "3 0 2 1\r\n"
      "3\t0 1 3\r\n"
      "3 0 3 2   \r\n"
      "3 1 2 3";  // no final newline
  const std::string path = dir.write("crlf.ply", text);
  const TriangleSoup soup = geotrace::read_ply(path);
  check_tetrahedron(soup, path);
  CHECK(soup.polygon_line == std::vector<std::uint64_t>{18, 19, 20, 21});
}

TEST_CASE("PLY trailing data after the last element is ignored") {
  TempDir dir;
  for (const std::string& format : ply_formats) {
    CAPTURE(format);
    const std::string path = dir.write(
        format + ".ply", ply_file(format, {tetra_vertices(), tetra_faces()}) + "trailing garbage\n\x01\x02");
    check_tetrahedron(geotrace::read_ply(path), path);
  }
}

// ------------------------------------------------------------------------------------------------
// PLY: errors

TEST_CASE("PLY and OFF: a missing file, a directory and an empty file are InputErrors naming the path") {
  TempDir dir;
  const std::string missing = dir.path("missing.ply");
  check_message(input_error_of([&] { geotrace::read_ply(missing); }), missing, "no such file");
  check_message(input_error_of([&] { geotrace::read_off(dir.path("missing.off")); }), dir.path("missing.off"),
                "no such file");
  std::filesystem::create_directories(dir.path("folder.ply"));
  check_message(input_error_of([&] { geotrace::read_ply(dir.path("folder.ply")); }), dir.path("folder.ply"),
                "is a directory");
  const std::string empty_ply = dir.write("empty.ply", "");
  const std::string empty_off = dir.write("empty.off", "");
  check_message(input_error_of([&] { geotrace::read_ply(empty_ply); }), empty_ply, "empty file");
  check_message(input_error_of([&] { geotrace::read_off(empty_off); }), empty_off, "empty file");
}

TEST_CASE("PLY header errors name the path and the header line") {
  struct Case {
    const char* what;
    std::string text;
    std::string expected;  // what follows "<path>: "
  };
  const std::string vertex_xyz = "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n";
  const std::vector<Case> cases{
      {"bad magic", "plx\nformat ascii 1.0\n", "not a PLY file"},
      {"binary junk", std::string("\x7f\x45LF\x02\x01", 6), "not a PLY file"},
      {"unknown format", "ply\nformat binary_middle_endian 1.0\n" + vertex_xyz + "end_header\n",
       "line 2: unknown PLY format 'binary_middle_endian'"},
      {"no format line", "ply\n" + vertex_xyz + "end_header\n0 0 0\n",
       "line 6: the header has no 'format' line"},
      {"element without count", "ply\nformat ascii 1.0\nelement vertex\n",
       "line 3: element 'vertex' has no count"},
      {"element without name", "ply\nformat ascii 1.0\nelement\n", "line 3: element without a name"},
      {"negative count", "ply\nformat ascii 1.0\nelement vertex -4\n",
       "line 3: element 'vertex' has an invalid count '-4'"},
      {"non-numeric count", "ply\nformat ascii 1.0\nelement face many\n",
       "line 3: element 'face' has an invalid count 'many'"},
      {"vertex count beyond 32 bits", "ply\nformat ascii 1.0\nelement vertex 5000000000\n",
       "line 3: element 'vertex' count 5000000000 is too large"},
      {"second vertex element", "ply\nformat ascii 1.0\n" + vertex_xyz + vertex_xyz,
       "line 7: second element 'vertex'"},
      {"unknown property type", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float16 x\n",
       "line 4: unknown property type 'float16'"},
      {"property without type", "ply\nformat ascii 1.0\nelement vertex 1\nproperty\n",
       "line 4: property without a type"},
      {"property without name", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float\n",
       "line 4: property without a name"},
      {"unknown list index type",
       "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar integer vertex_indices\n",
       "line 4: unknown property type 'integer'"},
      {"float list count", "ply\nformat ascii 1.0\nelement face 1\nproperty list float int vertex_indices\n",
       "line 4: list count type must be an integer type"},
      {"property before element", "ply\nformat ascii 1.0\nproperty float x\n",
       "line 3: property before any element"},
      {"unknown keyword", "ply\nformat ascii 1.0\nelemnt vertex 1\n",
       "line 3: unknown header keyword 'elemnt'"},
      {"no end_header", "ply\nformat ascii 1.0\n" + vertex_xyz, "line 6: the file ends before 'end_header'"},
      {"no vertex element",
       "ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n",
       "line 5: the header declares no 'vertex' element"},
      {"missing z",
       "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n",
       "line 3: element 'vertex' has no 'z' property"},
      {"list coordinate",
       "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
       "property list uchar float z\nend_header\n",
       "line 3: property 'z' of element 'vertex' is a list, expected a scalar"},
      {"face without indices",
       "ply\nformat ascii 1.0\n" + vertex_xyz + "element face 1\nproperty int flags\nend_header\n",
       "line 7: element 'face' has no 'vertex_indices' list property"},
      {"scalar indices",
       "ply\nformat ascii 1.0\n" + vertex_xyz + "element face 1\nproperty int vertex_indices\nend_header\n",
       "line 7: face property 'vertex_indices' is not a list"},
      {"float indices",
       "ply\nformat ascii 1.0\n" + vertex_xyz +
           "element face 1\nproperty list uchar float vertex_indices\nend_header\n",
       "line 7: face property 'vertex_indices' must hold integer indices"},
  };
  TempDir dir;
  for (const Case& c : cases) {
    CAPTURE(c.what);
    const std::string path = dir.write("header.ply", c.text);
    check_message(input_error_of([&] { geotrace::read_ply(path); }), path, c.expected);
  }
}

TEST_CASE("PLY ascii body errors name the line and the element item") {
  // The header has 9 lines: vertices are on lines 10..13, faces on 14..17.
  const std::string good = ply_file("ascii", {tetra_vertices(), tetra_faces()});
  struct Case {
    const char* what;
    std::string from, to;  // edit applied to the good file
    std::string expected;
  };
  const std::vector<Case> cases{
      {"fewer vertices than declared", "0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n", "0 1 0\n",
       "line 13: vertex 3: unexpected end of file (the header declares 4 'vertex' elements)"},
      {"fewer faces than declared", "3 1 2 3\n", "", "line 17: face 3: unexpected end of file"},
      {"non-numeric coordinate", "\n1 0 0\n", "\n1 zero 0\n",
       "line 11: vertex 1: 'zero' is not a valid number (property 'y')"},
      {"too few values", "\n1 0 0\n", "\n1 0\n",
       "line 11: vertex 1: too few values on the line (property 'z' is missing)"},
      {"NaN coordinate", "\n0 1 0\n", "\n0 nan 0\n", "line 12: vertex 2: non-finite coordinate (0, nan, 0)"},
      {"infinite coordinate", "\n0 0 1\n", "\n0 0 -inf\n",
       "line 13: vertex 3: non-finite coordinate (0, 0, -inf)"},
      {"face with 2 corners", "3 0 1 3\n", "2 0 1\n", "line 15: face 1: has 2 corners, need at least 3"},
      {"face with 0 corners", "3 0 1 3\n", "0\n", "line 15: face 1: has 0 corners, need at least 3"},
      {"negative list length", "3 0 1 3\n", "-3 0 1 3\n", "line 15: face 1: negative list length -3"},
      {"negative index", "3 0 3 2\n", "3 0 -1 2\n",
       "line 16: face 2: vertex index -1 out of range (4 vertices)"},
      {"index out of range", "3 1 2 3\n", "3 1 2 4\n",
       "line 17: face 3: vertex index 4 out of range (4 vertices)"},
      {"fractional index", "3 1 2 3\n", "3 1 2.5 3\n", "line 17: face 3: '2.5' is not a valid integer"},
      {"missing index", "3 1 2 3\n", "3 1 2\n", "line 17: face 3: too few values on the line"},
      {"huge list length", "3 1 2 3\n", "4000000000 1 2 3\n", "line 17: face 3: too few values on the line"},
  };
  TempDir dir;
  for (const Case& c : cases) {
    CAPTURE(c.what);
    std::string text = good;
    replace_once(text, c.from, c.to);
    const std::string path = dir.write("body.ply", text);
    check_message(input_error_of([&] { geotrace::read_ply(path); }), path, c.expected);
  }
}

TEST_CASE("PLY binary body errors name the element item, in both byte orders") {
  TempDir dir;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const std::string format : {"binary_little_endian", "binary_big_endian"}) {
    CAPTURE(format);
    const std::string good = ply_file(format, {tetra_vertices(), tetra_faces()});
    const std::size_t header = good.find("end_header\n") + 11;
    const std::size_t vertices_end = header + 4 * 12;  // 4 vertices of 3 floats, then faces of 13 bytes
    const auto edited = [&](const std::string& from, const std::string& to) {
      std::string text = good;
      replace_once(text, from, to);
      return text;
    };
    PlyElement nan_coordinate = tetra_vertices();
    nan_coordinate.rows[1][2] = nan;
    PlyElement nan_normal = tetra_vertices("float", true);
    nan_normal.rows[3][4] = nan;
    PlyElement two_corners = tetra_faces();
    two_corners.rows[2] = {2, 0, 1};
    PlyElement negative_length = tetra_faces("char");
    negative_length.rows[1] = {-1};
    PlyElement negative_index = tetra_faces();
    negative_index.rows[0] = {3, 0, -5, 1};
    PlyElement index_out_of_range = tetra_faces("uchar", "uint");
    index_out_of_range.rows[1] = {3, 0, 1, 7};
    const PlyElement extra{"extra", {{"double", "value", ""}}, {{1.0}}};
    std::string huge_extra = ply_file(format, {tetra_vertices(), extra, tetra_faces()});
    replace_once(huge_extra, "element extra 1\n", "element extra 9000000000000000000\n");
    // The last face is a uint length and 3 ints: its length becomes 0xffffffff.
    std::string huge_list = ply_file(format, {tetra_vertices(), tetra_faces("uint")});
    huge_list.replace(huge_list.size() - 16, 4, "\xff\xff\xff\xff");

    struct Case {
      const char* what;
      std::string text;
      std::string expected;
    };
    const std::vector<Case> cases{
        {"fewer vertices than declared", good.substr(0, header + 2 * 12 + 5),
         "vertex 2: unexpected end of file (the header declares 4 'vertex' elements)"},
        {"fewer faces than declared", good.substr(0, vertices_end + 3 * 13),
         "face 3: unexpected end of file (the header declares 4 'face' elements)"},
        {"end inside an index list", good.substr(0, vertices_end + 13 + 6), "face 1: unexpected end of file"},
        {"NaN coordinate", ply_file(format, {nan_coordinate, tetra_faces()}),
         "vertex 1: non-finite coordinate (1, 0, nan)"},
        {"NaN normal", ply_file(format, {nan_normal, tetra_faces()}),
         "vertex 3: non-finite normal (0, nan, 1)"},
        {"face with 2 corners", ply_file(format, {tetra_vertices(), two_corners}),
         "face 2: has 2 corners, need at least 3"},
        {"negative list length", ply_file(format, {tetra_vertices(), negative_length}),
         "face 1: negative list length -1"},
        {"negative index", ply_file(format, {tetra_vertices(), negative_index}),
         "face 0: vertex index -5 out of range (4 vertices)"},
        {"index out of range", ply_file(format, {tetra_vertices(), index_out_of_range}),
         "face 1: vertex index 7 out of range (4 vertices)"},
        // Absurd counts fail at the end of the data, without reserving or looping for them.
        {"absurd face count", edited("element face 4\n", "element face 4000000000\n"),
         "face 4: unexpected end of file (the header declares 4000000000 'face' elements)"},
        // The 52 bytes of faces read as 4 more vertices and a bit.
        {"absurd vertex count", edited("element vertex 4\n", "element vertex 4294967295\n"),
         "vertex 8: unexpected end of file (the header declares 4294967295 'vertex' elements)"},
        // The 8-byte item and the 52 bytes of faces read as 7 items.
        {"absurd count of an extra element", huge_extra, "extra 7: unexpected end of file"},
        {"absurd list length", huge_list, "face 3: unexpected end of file"},
    };
    for (const Case& c : cases) {
      CAPTURE(c.what);
      const std::string path = dir.write("binary.ply", c.text);
      check_message(input_error_of([&] { geotrace::read_ply(path); }), path, c.expected);
    }
  }
}

// ------------------------------------------------------------------------------------------------
// OFF

TEST_CASE("OFF tetrahedron: positions, triangles in file corner order, face lines") {
  TempDir dir;
  const std::string path = dir.write("tetra.off", tetra_off);
  const TriangleSoup soup = geotrace::read_off(path);
  check_tetrahedron(soup, path);
  CHECK(soup.polygon_line == std::vector<std::uint64_t>{7, 8, 9, 10});
  CHECK(soup.corner_normals.empty());
}

TEST_CASE("OFF with counts on the header line, comments everywhere, blank lines and no edge count") {
  TempDir dir;
  const std::string text =
      "# a tetrahedron\n"
      "\n"
      "OFF 4 4   # counts on the keyword line, no edge count\n"
      "# vertices\n"
      "0 0 0\n"
      "  1 0 0 # second\n"
      "\n"
      "0 1 0\r\n"
      "0 0 1\n"
      "#faces\n"
      "3 0 2 1\n"
      "3 0 1 3#tight comment\n"
      "\t3 0 3 2\n"
      "3 1 2 3";
  const std::string path = dir.write("comments.off", text);
  const TriangleSoup soup = geotrace::read_off(path);
  check_tetrahedron(soup, path);
  CHECK(soup.polygon_line == std::vector<std::uint64_t>{11, 12, 13, 14});
}

TEST_CASE("NOFF vertex normals become per-corner normals") {
  TempDir dir;
  const std::string text =
      "NOFF\n4 4 0\n"
      "0 0 0 -1 -1 -1\n"
      "1 0 0 1 0 0\n"
      "0 1 0 0 1 0\n"
      "0 0 1 0 0 1\n"
      "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  const std::string path = dir.write("tetra.off", text);
  const TriangleSoup soup = geotrace::read_off(path);
  check_tetrahedron(soup, path);
  check_tetra_corner_normals(soup);
}

TEST_CASE("COFF and CNOFF ignore vertex and face colours") {
  TempDir dir;
  const std::string coff =
      "COFF\n4 4 6\n"
      "0 0 0 255 0 0 255\n"
      "1 0 0 0 255 0 255\n"
      "0 1 0 0 0 255 255\n"
      "0 0 1 0.5 0.5 0.5 1\n"
      "3 0 2 1 255 0 0\n3 0 1 3 0.1 0.2 0.3 0.4\n3 0 3 2 7\n3 1 2 3\n";
  const std::string coff_path = dir.write("tetra_c.off", coff);
  const TriangleSoup soup = geotrace::read_off(coff_path);
  check_tetrahedron(soup, coff_path);
  CHECK(soup.corner_normals.empty());

  const std::string cnoff =
      "CNOFF\n4 4 6\n"
      "0 0 0 -1 -1 -1 255 0 0 255\n"
      "1 0 0 1 0 0 0 255 0 255\n"
      "0 1 0 0 1 0 0 0 255 255\n"
      "0 0 1 0 0 1 1 1 1 1\n"
      "3 0 2 1 1 0 0\n3 0 1 3\n3 0 3 2\n3 1 2 3 0 0 1 1\n";
  const std::string cnoff_path = dir.write("tetra_cn.off", cnoff);
  const TriangleSoup with_normals = geotrace::read_off(cnoff_path);
  check_tetrahedron(with_normals, cnoff_path);
  check_tetra_corner_normals(with_normals);
}

TEST_CASE("OFF quads and pentagons are fan-triangulated with triangle_polygon set") {
  TempDir dir;
  const std::string text =
      "OFF\n6 3 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 0 0\n2 1 0\n"
      "4 0 1 2 3\n3 5 4 1\n5 1 4 5 2 3\n";
  const std::string path = dir.write("poly.off", text);
  const TriangleSoup soup = geotrace::read_off(path);
  CHECK(soup.triangles ==
        std::vector<Triangle>{{0, 1, 2}, {0, 2, 3}, {5, 4, 1}, {1, 4, 5}, {1, 5, 2}, {1, 2, 3}});
  CHECK(soup.triangle_polygon == std::vector<std::uint32_t>{0, 0, 1, 2, 2, 2});
  CHECK(soup.polygon_line == std::vector<std::uint64_t>{9, 10, 11});
}

TEST_CASE("OFF errors name the path and the line") {
  struct Case {
    const char* what;
    std::string text;
    std::string expected;
  };
  const std::string faces = "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  const std::vector<Case> cases{
      {"not OFF", "ply\nformat ascii 1.0\n", "line 1: not an OFF file (first token 'ply'"},
      {"only comments", "# nothing\n\n# here\n", "not an OFF file (only comments and blank lines)"},
      {"4D variant", "4OFF\n1 0 0\n0 0 0 0\n", "line 1: unsupported OFF variant '4OFF'"},
      {"binary OFF", std::string("OFF BINARY\n\x00\x00\x00\x04\x00\x00\x00\x01", 19),
       "line 1: binary OFF is not supported"},
      {"missing counts", "OFF\n# no counts\n",
       "line 3: unexpected end of file before the vertex and face counts"},
      {"missing face count", "OFF\n4\n", "line 2: missing face count"},
      {"invalid vertex count", "OFF\nfour 4 6\n", "line 2: invalid vertex count 'four'"},
      {"negative face count", "OFF 4 -4 6\n", "line 1: invalid face count '-4'"},
      {"count beyond 32 bits", "OFF\n5000000000 1 0\n", "line 2: vertex count 5000000000 is too large"},
      {"fewer vertices than declared", "OFF\n4 4 6\n0 0 0\n1 0 0\n# end\n",
       "line 6: unexpected end of file after 2 of 4 vertices"},
      {"fewer faces than declared", tetra_off.substr(0, tetra_off.size() - 8),
       "line 10: unexpected end of file after 3 of 4 faces"},
      {"absurd vertex count", "OFF\n4000000000 1 0\n0 0 0\n",
       "line 4: unexpected end of file after 1 of 4000000000 vertices"},
      {"non-numeric coordinate", "OFF\n4 4 6\n0 0 0\n1 O 0\n", "line 4: vertex 1: 'O' is not a valid number"},
      {"too few coordinates", "OFF\n4 4 6\n0 0 0\n1 0\n",
       "line 4: vertex 1: expected 3 numbers (x y z), found 2"},
      {"too few NOFF values", "NOFF\n4 4 6\n0 0 0 1 0\n",
       "line 3: vertex 0: expected 6 numbers (x y z nx ny nz), found 5"},
      {"NaN coordinate", "OFF\n4 4 6\n0 0 0\n1 0 0\nnan 1 0\n0 0 1\n" + faces,
       "line 5: vertex 2: non-finite coordinate (nan, 1, 0)"},
      {"overflowing coordinate", "OFF\n1 0 0\n1e400 0 0\n",
       "line 3: vertex 0: non-finite coordinate (inf, 0, 0)"},
      {"infinite normal", "NOFF\n1 0 0\n0 0 0 0 inf 0\n", "line 3: vertex 0: non-finite normal (0, inf, 0)"},
      {"face with 2 corners", "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n2 0 1\n",
       "line 8: face 1: has 2 corners, need at least 3"},
      {"non-integer corner count", "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\nthree 0 2 1\n",
       "line 7: face 0: corner count 'three' is not an integer"},
      {"negative index", "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 -1 3\n",
       "line 8: face 1: vertex index -1 out of range (4 vertices)"},
      {"index out of range", "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 4\n",
       "line 9: face 2: vertex index 4 out of range (4 vertices)"},
      {"fractional index", "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1.0\n",
       "line 7: face 0: vertex index '1.0' is not an integer"},
      {"too few indices", "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n4 0 2 1\n",
       "line 7: face 0: expected 4 vertex indices, found 3"},
      {"huge corner count", "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n9000000000000 0 2 1\n",
       "line 7: face 0: expected 9000000000000 vertex indices, found 3"},
  };
  TempDir dir;
  for (const Case& c : cases) {
    CAPTURE(c.what);
    const std::string path = dir.write("bad.off", c.text);
    check_message(input_error_of([&] { geotrace::read_off(path); }), path, c.expected);
  }
}

// ------------------------------------------------------------------------------------------------
// Robustness and the shared meshes

TEST_CASE("PLY and OFF files cut at any byte or with corrupted bytes give a soup or an InputError") {
  TempDir dir;
  std::vector<std::pair<std::string, std::string>> files;  // extension, content
  for (const std::string& format : ply_formats)
    files.emplace_back(".ply", ply_file(format, {tetra_vertices("float", true), tetra_faces()}));
  files.emplace_back(".off", tetra_off);
  files.emplace_back(".ply", vcglib_style_moebius());
  REQUIRE(files.back().second.size() > 1000);
  const auto read = [](const std::string& path, const std::string& ext) {
    if (ext == ".ply")
      (void)geotrace::read_ply(path);
    else
      (void)geotrace::read_off(path);
  };
  std::mt19937 random(12345);
  for (const auto& [ext, content] : files) {
    const std::string path = dir.path("damaged" + ext);
    // About 150 prefixes of each file, from 1 byte to all but the last byte.
    const std::size_t step = std::max<std::size_t>(1, content.size() / 150);
    for (std::size_t size = 1; size < content.size(); size += step) {
      dir.write("damaged" + ext, content.substr(0, size));
      try {
        read(path, ext);
      } catch (const InputError&) {
      }
    }
    for (int trial = 0; trial < 60; ++trial) {
      std::string damaged = content;
      for (int k = 0; k < 3; ++k) damaged[random() % damaged.size()] = static_cast<char>(random() & 0xff);
      dir.write("damaged" + ext, damaged);
      try {
        read(path, ext);
      } catch (const InputError&) {
      }
    }
  }
}

TEST_CASE("the shared binary PLY meshes load with their vertex and triangle counts and indices in range") {
  if (geotrace::test::skip_without_shared_meshes()) return;
  struct Mesh {
    const char* name;
    std::size_t vertices, triangles;
  };
  for (const Mesh& m :
       {Mesh{"bob_small.ply", 250, 500}, Mesh{"moebius.ply", 80, 80}, Mesh{"moebius_big.ply", 320, 480}}) {
    CAPTURE(m.name);
    const std::string path = geotrace::test::shared_mesh(m.name);
    const TriangleSoup soup = geotrace::read_ply(path);
    CHECK(soup.source == path);
    CHECK(soup.positions.size() == m.vertices);
    CHECK(soup.triangles.size() == m.triangles);
    CHECK(soup.polygon_line == std::vector<std::uint64_t>(m.triangles, 0));
    CHECK(soup.corner_normals.empty());
    const bool in_range = std::all_of(soup.triangles.begin(), soup.triangles.end(), [&](const Triangle& t) {
      return std::all_of(t.begin(), t.end(), [&](std::uint32_t i) { return i < soup.positions.size(); });
    });
    CHECK(in_range);
    CHECK(std::all_of(soup.positions.begin(), soup.positions.end(),
                      [](const Vec3& p) { return geotrace::is_finite(p); }));
    CHECK_NOTHROW(geotrace::validate_soup(soup));
  }
}
