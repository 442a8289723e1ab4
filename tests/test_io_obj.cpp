// The OBJ reader and the checks every soup passes: each bad input gets one clear message
// naming the file and line.
#include <doctest/doctest.h>

#include <filesystem>

#include "geotrace/mesh/errors.h"
#include "geotrace/mesh/io.h"
#include "support.h"

using namespace geotrace;
using geotrace::test::write_temp;

namespace {

// Reads `content` as an OBJ file and returns the error message (empty if it loaded).
std::string obj_error(const std::string& content) {
  const std::string path = write_temp("bad.obj", content);
  try {
    read_mesh(path);
  } catch (const InputError& e) {
    const std::string message = e.what();
    CHECK(message.rfind(path, 0) == 0);                    // starts with the file name
    CHECK(message.find('\n') == std::string::npos);        // one line
    return message.substr(path.size());
  }
  return "";
}

const char* tetra = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n";

}  // namespace

TEST_CASE("OBJ: positions, per-corner normals and faces keep the file's order") {
  const std::string path = write_temp("t.obj", std::string(tetra) +
                                                   "vn 0 0 -1\nvn 0 0 1\n"
                                                   "f 1//1 3//1 2//1\nf 1 2 4\ng side\nf 2/5/2 3 4\nf -4 -1 -2\n");
  const TriangleSoup s = read_mesh(path);
  REQUIRE(s.triangles.size() == 4);
  CHECK(s.positions.size() == 4);
  CHECK(s.triangles[0] == std::array<std::uint32_t, 3>{0, 2, 1});
  CHECK(s.triangles[2] == std::array<std::uint32_t, 3>{1, 2, 3});
  CHECK(s.triangles[3] == std::array<std::uint32_t, 3>{0, 3, 2});  // negative indices count back
  REQUIRE(s.corner_normals.size() == 12);
  CHECK(s.corner_normals[0] == Vec3{0, 0, -1});
  CHECK(s.corner_normals[3] == Vec3{});  // a face without normals
  CHECK(s.corner_normals[6] == Vec3{0, 0, 1});
  CHECK(s.where(2) == path + ": line 10");
}

TEST_CASE("OBJ: polygons are fan-triangulated from their first corner, remembering their line") {
  const std::string path = write_temp("q.obj", "# quad and pentagon\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 0.5 0\n"
                                               "f 1 2 3 4\nf 1 4 5\n");
  const TriangleSoup s = read_mesh(path);
  REQUIRE(s.triangles.size() == 3);
  CHECK(s.triangles[0] == std::array<std::uint32_t, 3>{0, 1, 2});
  CHECK(s.triangles[1] == std::array<std::uint32_t, 3>{0, 2, 3});
  CHECK(s.triangle_polygon == std::vector<std::uint32_t>{0, 0, 1});
  CHECK(s.where(1) == path + ": line 7");
  CHECK(s.where(2) == path + ": line 8");
}

TEST_CASE("bad files: missing, a directory, empty, binary garbage, not a mesh") {
  CHECK_THROWS_WITH_AS(read_mesh("/nonexistent/x.obj"), "/nonexistent/x.obj: no such file", InputError);
  const std::string dir = geotrace::test::temp_dir() + "/d.obj";
  std::filesystem::create_directories(dir);
  CHECK_THROWS_WITH_AS(read_mesh(dir), (dir + ": is a directory, not a mesh file").c_str(), InputError);
  CHECK(obj_error("") == ": empty file");
  CHECK(obj_error(std::string("\x7f" "ELF\x02\x01\x01\x00\x00garbage", 16)) == ": not a text OBJ file (binary data)");
  CHECK(obj_error("Dear reader,\nthis is a letter, not a mesh.\n") == ": no faces");
  CHECK(obj_error("v 0 0 0\nv 1 0 0\nv 0 1 0\n") == ": no faces");
  CHECK_THROWS_WITH_AS(read_mesh(write_temp("m.stl", "solid")), doctest::Contains("unknown mesh format '.stl'"), InputError);
}

TEST_CASE("bad coordinates: NaN, Inf, non-numbers, too few, truncated lines") {
  CHECK(obj_error("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n") == ": line 2: non-finite coordinate 'nan'");
  CHECK(obj_error("v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n") == ": line 3: non-finite coordinate 'inf'");
  CHECK(obj_error("v 0 0 0\nv 1e999 0 0\nv 0 1 0\nf 1 2 3\n") == ": line 2: non-finite coordinate '1e999'");
  CHECK(obj_error("v 0 0 0\nv 1 0 x\nv 0 1 0\nf 1 2 3\n") == ": line 2: coordinate 'x' is not a number");
  CHECK(obj_error("v 0 0 0\nv 1 0 0\nv 0 1") == ": line 3: vertex needs three coordinates");  // truncated file
  CHECK(obj_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 nan 1\nf 1 2 3\n") == ": line 4: non-finite coordinate 'nan'");
}

TEST_CASE("bad faces: too few corners, zero, out-of-range and negative-out-of-range indices") {
  CHECK(obj_error(std::string(tetra) + "f 1 2\n") == ": line 5: face has 2 corners (at least 3 needed)");
  CHECK(obj_error(std::string(tetra) + "f 1 2 3\nf 0 1 2\n") == ": line 6: vertex index 0 (OBJ indices start at 1)");
  CHECK(obj_error(std::string(tetra) + "f 1 2 9\n") == ": line 5: vertex index 9 out of range (4 vertices defined so far)");
  CHECK(obj_error(std::string(tetra) + "f -1 -2 -7\n") ==
        ": line 5: vertex index -7 out of range (4 vertices defined so far)");
  CHECK(obj_error(std::string(tetra) + "f 1 2 x\n") == ": line 5: vertex index 'x' is not an integer");
  CHECK(obj_error(std::string(tetra) + "vn 0 0 1\nf 1//1 2//3 3//1\n") ==
        ": line 6: normal index 3 out of range (1 normals defined so far)");
}

TEST_CASE("bad geometry: a repeated index, collinear and coincident corners") {
  CHECK(obj_error(std::string(tetra) + "f 1 2 3\nf 2 4 2\n") == ": line 6: face uses vertex 1 twice");  // ids in messages are 0-based
  CHECK(obj_error("v 0 0 0\nv 1 1 1\nv 2 2 2\nf 1 2 3\n") ==
        ": line 4: zero-area face (vertices 0, 1, 2 are collinear or coincide)");
  CHECK(obj_error("v 0 0 0\nv 1 0 0\nv 1 0 0\nf 1 2 3\n") ==
        ": line 4: zero-area face (vertices 0, 1, 2 are collinear or coincide)");
}
