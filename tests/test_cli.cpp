// The geotrace program, run as a user would: output shapes, exit codes, one-line errors.
#include <doctest/doctest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "geotrace/mesh/generators.h"
#include "support.h"

using namespace geotrace;
using geotrace::test::run_geotrace;

namespace {

std::string write_obj(const TriangleSoup& s, const std::string& name) {
  std::ostringstream o;
  o.precision(17);
  for (const Vec3& p : s.positions) o << "v " << p.x << " " << p.y << " " << p.z << "\n";
  for (const Vec3& n : s.corner_normals) o << "vn " << n.x << " " << n.y << " " << n.z << "\n";
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    o << "f";
    for (int i = 0; i < 3; ++i) {
      o << " " << s.triangles[t][i] + 1;
      if (!s.corner_normals.empty()) o << "//" << 3 * t + i + 1;
    }
    o << "\n";
  }
  return test::write_temp(name, o.str());
}

// An error run: exit code, exactly one line on stderr that contains `needle`, nothing on stdout.
void check_error(const std::string& args, int code, const std::string& needle) {
  CAPTURE(args);
  const test::CommandResult r = run_geotrace(args);
  CHECK(r.exit_code == code);
  CHECK(r.out.empty());
  REQUIRE_FALSE(r.err.empty());
  CHECK(r.err.find('\n') == r.err.size() - 1);
  CHECK(r.err.find(needle) != std::string::npos);
}

}  // namespace

TEST_CASE("geotrace info --json reports the contract keys with the right values") {
  const std::string path = write_obj(make_icosphere(2), "ico.obj");
  const test::CommandResult r = run_geotrace("info " + path + " --json");
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.empty());
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"vertices", "faces", "edges", "components", "boundary_loops", "euler_characteristic",
                          "orientable", "manifold", "faces_flipped", "mean_edge_length", "bbox_min", "bbox_max"})
    CHECK_MESSAGE(j.contains(key), key);
  CHECK(j["vertices"] == 162);
  CHECK(j["faces"] == 320);
  CHECK(j["edges"] == 480);
  CHECK(j["components"] == 1);
  CHECK(j["boundary_loops"] == 0);
  CHECK(j["euler_characteristic"] == 2);
  CHECK(j["orientable"] == true);
  CHECK(j["manifold"] == true);
  CHECK(j["faces_flipped"] == 0);
  CHECK(j["normals"] == "file");
  CHECK(j["bbox_max"][2].get<double>() == doctest::Approx(1.0));
  CHECK(j["component_details"][0]["genus"] == 0);
}

TEST_CASE("geotrace info prints a readable table; --normalize maps into [-1,1]^3") {
  const test::CommandResult r = run_geotrace("info " + test::shared_mesh("moebius.obj"));
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("orientable            no") != std::string::npos);
  CHECK(r.out.find("boundary loops        1") != std::string::npos);
  const test::CommandResult n = run_geotrace("info " + test::shared_mesh("elephant.obj") + " --normalize --json");
  REQUIRE(n.exit_code == 0);
  const auto j = nlohmann::json::parse(n.out);
  double longest = 0.0;
  for (int k = 0; k < 3; ++k) {
    CHECK(j["bbox_min"][k].get<double>() >= -1.0 - 1e-12);
    CHECK(j["bbox_max"][k].get<double>() <= 1.0 + 1e-12);
    longest = std::max(longest, j["bbox_max"][k].get<double>() - j["bbox_min"][k].get<double>());
  }
  CHECK(longest == doctest::Approx(2.0));
}

TEST_CASE("geotrace info --split-nonmanifold accepts the teapot and says it was not manifold") {
  check_error("info " + test::shared_mesh("teapot.obj"), 1, "non-manifold vertex");
  const test::CommandResult r = run_geotrace("info " + test::shared_mesh("teapot.obj") + " --split-nonmanifold --json");
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["manifold"] == false);
  CHECK(j["vertices_split"].get<int>() > 0);
}

TEST_CASE("geotrace info: bad input exits 1 with one line naming the problem") {
  check_error("info /nonexistent/mesh.obj", 1, "/nonexistent/mesh.obj: no such file");
  check_error("info " + test::temp_dir(), 1, "is a directory");
  check_error("info " + test::write_temp("e.obj", ""), 1, "empty file");
  check_error("info " + test::write_temp("g.obj", std::string("\x01\x02\x03\x00zz", 6)), 1, "binary data");
  check_error("info " + test::write_temp("n.obj", "v 0 0 0\nv nan 1 0\nv 1 1 0\nf 1 2 3\n"), 1, "line 2: non-finite");
  check_error("info " + test::write_temp("t.obj", "hello world\n"), 1, "no faces");
  check_error("info " + test::shared_mesh("spot_triangulated.obj") + " --normals file", 1, "the file has no normals");
  check_error("info " + test::write_temp("m.xyz", "1 2 3"), 1, "unknown mesh format");
}

TEST_CASE("geotrace usage errors exit 2 with one line; --help exits 0") {
  check_error("", 2, "usage error");
  check_error("frobnicate", 2, "usage error");
  check_error("info", 2, "MESH");
  check_error("info " + test::shared_mesh("sphere.obj") + " --no-such-option", 2, "usage error");
  check_error("info " + test::shared_mesh("sphere.obj") + " --normals smooth", 2, "usage error");
  const test::CommandResult r = run_geotrace("--help");
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("info") != std::string::npos);
}

TEST_CASE("geotrace eval: flat point, surface point and normal; corners reproduce the mesh") {
  const std::string path = write_obj(make_icosphere(2), "ico.obj");
  const test::CommandResult r = run_geotrace("eval " + path + " --normals file --json --at f:3:0.2,0.3,0.5 --at f:7:0,1,0");
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j.is_array());
  REQUIRE(j.size() == 2);
  for (const auto& q : j)
    for (const char* key : {"face", "bary", "flat_xyz", "surface_xyz", "normal"}) CHECK_MESSAGE(q.contains(key), key);
  CHECK(j[0]["face"] == 3);
  // The curved point lies (nearly) on the unit sphere, the flat one inside it.
  double flat = 0, curved = 0, corner_gap = 0;
  for (int k = 0; k < 3; ++k) {
    flat += std::pow(j[0]["flat_xyz"][k].get<double>(), 2);
    curved += std::pow(j[0]["surface_xyz"][k].get<double>(), 2);
    corner_gap += std::abs(j[1]["flat_xyz"][k].get<double>() - j[1]["surface_xyz"][k].get<double>());
  }
  CHECK(std::sqrt(flat) < 0.99);
  CHECK(std::abs(std::sqrt(curved) - 1) < 3e-4);
  CHECK(corner_gap == 0.0);
  const test::CommandResult one = run_geotrace("eval " + path + " --json --at f:0:1,0,0");
  REQUIRE(one.exit_code == 0);
  CHECK(nlohmann::json::parse(one.out).is_object());
}

TEST_CASE("geotrace eval: bad queries exit 1 with one line") {
  const std::string mesh = test::shared_mesh("sphere.obj");
  check_error("eval " + mesh + " --at f:1280:1,0,0", 1, "face 1280 out of range");
  check_error("eval " + mesh + " --at f:-1:1,0,0", 1, "face -1 out of range");
  check_error("eval " + mesh + " --at f:0:0.5,0.5,0.1", 1, "must sum to 1");
  check_error("eval " + mesh + " --at f:0:-0.5,0.5,1", 1, "must not be negative");
  check_error("eval " + mesh + " --at f:0:a,b,c", 1, "is not a number");
  check_error("eval " + mesh + " --at f:0:nan,0,1", 1, "is not finite");
  check_error("eval " + mesh + " --at f:0:1,0", 1, "three comma-separated numbers");
  check_error("eval " + mesh + " --at v:3", 1, "expected a face point");
  check_error("eval " + mesh, 2, "--at");
}
