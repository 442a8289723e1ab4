// The geotrace program, run as a user would: output shapes, exit codes, one-line errors.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "geotrace/engine/batch.h"
#include "geotrace/engine/directions.h"
#include "geotrace/engine/seed.h"
#include "geotrace/formats/path_writer.h"
#include "geotrace/mesh/generators.h"
#include "support.h"

using namespace geotrace;
using geotrace::test::run_geotrace;

namespace {

std::string write_obj(const TriangleSoup& s, const std::string& name) { return test::write_temp(name, test::obj_text(s)); }

// The 642-vertex unit icosphere the program generates for this name (mesh/generated.h).
const std::string sphere = "icosphere:3";

// An OBJ file with no normals (the level-2 icosphere's positions and faces only).
std::string obj_without_normals() {
  TriangleSoup s = make_icosphere(2);
  s.corner_normals.clear();
  return write_obj(s, "bare.obj");
}

// An error run: exit code, exactly one line on stderr that contains `needle`, nothing on stdout.
void check_error(const std::string& args, int code, const std::string& needle) {
  test::check_error_run(args, code, needle);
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

TEST_CASE("geotrace info prints a readable table, --normalize maps into [-1,1]^3") {
  const test::CommandResult r = run_geotrace("info " + test::test_mesh("moebius.obj"));
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("orientable            no") != std::string::npos);
  CHECK(r.out.find("boundary loops        1") != std::string::npos);
  // An ellipsoid in large units far from the origin (as the elephant asset is: diagonal 186).
  TriangleSoup far = make_ellipsoid(48, 24, 90.0, 40.0, 25.0);
  for (Vec3& p : far.positions) p += Vec3{300.0, -120.0, 45.0};
  far.corner_normals.clear();
  const test::CommandResult n = run_geotrace("info " + write_obj(far, "far.obj") + " --normalize --json");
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

TEST_CASE("geotrace info --split-nonmanifold accepts two spheres touching at a vertex and says it was not manifold") {
  // As the teapot asset's patches touch: the level-1 icosphere and a copy moved by twice its
  // vertex 0, whose antipode (vertex 3) then sits on vertex 0 and is merged with it.
  const TriangleSoup one = make_icosphere(1);
  TriangleSoup two = one;
  two.corner_normals.clear();
  const auto n = std::uint32_t(one.positions.size());
  REQUIRE(norm(one.positions[3] + one.positions[0]) < 1e-15);
  for (std::uint32_t v = 0; v < n; ++v)
    if (v != 3) two.positions.push_back(one.positions[v] + 2.0 * one.positions[0]);
  for (auto t : one.triangles) {
    for (std::uint32_t& v : t) v = v == 3 ? 0 : v < 3 ? v + n : v + n - 1;
    two.triangles.push_back(t);
  }
  const std::string path = write_obj(two, "touching.obj");
  check_error("info " + path, 1, "non-manifold vertex");
  const test::CommandResult r = run_geotrace("info " + path + " --split-nonmanifold --json");
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["manifold"] == false);
  CHECK(j["vertices_split"].get<int>() == 1);
  CHECK(j["components"] == 2);
}

TEST_CASE("geotrace info: bad input exits 1 with one line naming the problem") {
  check_error("info /nonexistent/mesh.obj", 1, "/nonexistent/mesh.obj: no such file");
  check_error("info " + test::temp_dir(), 1, "is a directory");
  check_error("info " + test::write_temp("e.obj", ""), 1, "empty file");
  check_error("info " + test::write_temp("g.obj", std::string("\x01\x02\x03\x00zz", 6)), 1, "binary data");
  check_error("info " + test::write_temp("n.obj", "v 0 0 0\nv nan 1 0\nv 1 1 0\nf 1 2 3\n"), 1, "line 2: non-finite");
  check_error("info " + test::write_temp("t.obj", "hello world\n"), 1, "no faces");
  check_error("info " + obj_without_normals() + " --normals file", 1, "the file has no normals");
  check_error("info " + test::write_temp("m.xyz", "1 2 3"), 1, "unknown mesh format");
}

TEST_CASE("geotrace usage errors exit 2 with one line, --help exits 0") {
  check_error("", 2, "usage error");
  check_error("frobnicate", 2, "usage error");
  check_error("info", 2, "MESH");
  check_error("info " + sphere + " --no-such-option", 2, "usage error");
  check_error("info " + sphere + " --normals smooth", 2, "usage error");
  const test::CommandResult r = run_geotrace("--help");
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("info") != std::string::npos);
}

TEST_CASE("geotrace eval: flat point, surface point and normal, corners reproduce the mesh") {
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
  const std::string mesh = sphere;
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

TEST_CASE("geotrace trace: JSON paths with the contract keys, every point on the mesh") {
  const TriangleSoup ico = make_icosphere(3);
  const std::string mesh = write_obj(ico, "ico.obj");
  const std::string out = test::temp_dir() + "/paths.json";
  const std::string edge = "e:" + std::to_string(ico.triangles[0][0]) + "," + std::to_string(ico.triangles[0][1]) + ":0.25";
  const test::CommandResult r = run_geotrace("trace " + mesh + " --seed v:0 --seed f:10:0.2,0.3,0.5 --seed " + edge +
                                             " --seed p:0,0,2 --directions 6 --length 1.7 --step 0.125h --out " + out);
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.empty());
  std::ifstream in(out);
  const auto j = nlohmann::json::parse(in);
  REQUIRE(j["paths"].size() == 24);
  for (const auto& p : j["paths"]) {
    for (const char* key : {"seed", "direction", "termination", "length_mesh", "length_surface", "points"})
      CHECK_MESSAGE(p.contains(key), key);
    CHECK(p["termination"] == "length");
    CHECK(p["length_surface"].get<double>() == doctest::Approx(1.7));
    CHECK(p["length_mesh"].get<double>() == doctest::Approx(1.7).epsilon(0.02));
    for (const auto& q : p["points"])
      for (const char* key : {"face", "bary", "xyz", "surface_xyz"}) CHECK_MESSAGE(q.contains(key), key);
  }
  CHECK(j["paths"][6]["seed"] == 1);
  CHECK(j["paths"][7]["direction"] == 1);
  // p:0,0,2 lands on the sphere's top: its paths start at z ~ 1.
  CHECK(j["paths"][18]["points"][0]["xyz"][2].get<double>() > 0.99);
  // No temporary file is left beside the output.
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(std::filesystem::path(out).parent_path())) ++files;
  CHECK(files == 1);
}

TEST_CASE("geotrace trace: CSV rows per point, OBJ polylines, straightest paths") {
  const std::string mesh = test::bundled_mesh("spot_low_resolution.obj");
  const test::CommandResult csv = run_geotrace("trace " + mesh + " --seed v:5 --angle 0 --angle 90 --length 0.3 --format csv");
  REQUIRE(csv.exit_code == 0);
  CHECK(csv.out.rfind("path,seed,direction,point,face,b0,b1,b2,x,y,z,sx,sy,sz,termination\n", 0) == 0);
  CHECK(csv.out.find("\n1,0,1,") != std::string::npos);
  const std::string obj = test::temp_dir() + "/p.obj";
  const test::CommandResult o = run_geotrace("trace " + mesh + " --seed v:5 --directions 3 --length 0.3 --out " + obj);
  REQUIRE(o.exit_code == 0);
  std::ifstream in(obj);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(std::count(text.begin(), text.end(), 'l') >= 3);
  const test::CommandResult s =
      run_geotrace("trace " + mesh + " --seed v:5 --dir 1,0,0 --length 0.3 --method straightest --format json");
  REQUIRE(s.exit_code == 0);
  const auto j = nlohmann::json::parse(s.out);
  CHECK(j["method"] == "straightest");
  CHECK(j["paths"][0]["termination"] == "length");
  CHECK_FALSE(j["paths"][0]["points"][0].contains("surface_xyz"));
}

TEST_CASE("geotrace trace: bad seeds, directions and options exit with one line and write nothing") {
  const std::string mesh = sphere;
  const std::string dir = test::temp_dir();
  const std::string out = dir + "/never.json";
  auto t = [&](const std::string& args) { return "trace " + mesh + " " + args + " --out " + out; };
  check_error(t("--seed v:642 --dir 1,0,0 --length 1"), 1, "vertex 642 out of range");
  check_error(t("--seed v:-1 --dir 1,0,0 --length 1"), 1, "out of range");
  check_error(t("--seed x:1 --dir 1,0,0 --length 1"), 1, "expected v:IDX");
  check_error(t("--seed e:0,5:0.5 --dir 1,0,0 --length 1"), 1, "share no edge");
  check_error(t("--seed v:0 --dir 0,0,0 --length 1"), 1, "direction is zero");
  check_error(t("--seed v:0 --dir nan,0,0 --length 1"), 1, "--dir");
  check_error(t("--seed v:0 --length 1"), 1, "exactly one of --dir, --angle or --directions");
  check_error(t("--seed v:0 --dir 1,0,0 --length 0"), 1, "--length");
  check_error(t("--seed v:0 --dir 1,0,0 --length nan"), 1, "--length");
  check_error(t("--seed v:0 --dir 1,0,0 --length 1 --step 0"), 1, "--step");
  check_error(t("--seed v:0 --dir 1,0,0 --length 1 --step -0.1h"), 1, "--step");
  check_error(t("--seed v:0 --dir 1,0,0 --length 1 --step abc"), 1, "--step");
  check_error(t("--seed v:0 --directions 0 --length 1"), 2, "usage error");
  check_error(t("--seed v:0 --dir 1,0,0 --length 1 --method magic"), 2, "usage error");
  CHECK_FALSE(std::filesystem::exists(out));
  // A direction along the seed's normal leaves nothing tangent (exact normals: vertex 0 of the
  // icosphere sits at (-1, t, 0) / |.|, t the golden ratio).
  const std::string ico = write_obj(make_icosphere(1), "ico.obj");
  check_error("trace " + ico + " --normals file --seed v:0 --dir -1,1.6180339887498949,0 --length 1", 1, "parallel");
  check_error("trace " + test::test_mesh("moebius.obj") + " --seed v:0 --dir 1,0,0 --length 1 --out /nonexistent-dir/x.json", 1,
              "/nonexistent-dir/x.json: cannot write");
}

TEST_CASE("geotrace trace batches: seeds files, reproducible random seeds, summaries, any thread count") {
  const std::string mesh = test::bundled_mesh("spot_low_resolution.obj");
  const test::CommandResult bad = run_geotrace("trace " + mesh + " --seeds " + test::write_temp("s.txt", "v:1\nv:zz\n") +
                                               " --directions 2 --length 0.1");
  CHECK(bad.exit_code == 1);
  CHECK(bad.err.find("s.txt: line 2: seed 'v:zz'") != std::string::npos);
  const std::string good = test::write_temp("g.txt", "# two seeds\nv:3\n\n  f:10:0.2,0.3,0.5   # a face point\n");
  const std::string dir = test::temp_dir();
  const test::CommandResult a = run_geotrace("trace " + mesh + " --seeds " + good + " --random-seeds 5 --rng-seed 9 --directions 7 "
                                             "--length 0.4 --threads 1 --out " + dir + "/a.json --summary " + dir + "/a.csv");
  const test::CommandResult b = run_geotrace("trace " + mesh + " --seeds " + good + " --random-seeds 5 --rng-seed 9 --directions 7 "
                                             "--length 0.4 --threads 2 --quiet --out " + dir + "/b.json --summary " + dir + "/b.csv");
  const test::CommandResult c = run_geotrace("trace " + mesh + " --random-seeds 5 --rng-seed 10 --directions 7 --length 0.4 --summary " +
                                             dir + "/c.csv");
  REQUIRE(a.exit_code == 0);
  REQUIRE(b.exit_code == 0);
  REQUIRE(c.exit_code == 0);
  CHECK(b.err.empty());
  auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  CHECK(slurp(dir + "/a.json") == slurp(dir + "/b.json"));
  CHECK(slurp(dir + "/a.csv") == slurp(dir + "/b.csv"));
  const std::string summary = slurp(dir + "/a.csv");
  CHECK(summary.rfind("seed,direction,termination,length_mesh,length_surface,steps,end_face", 0) == 0);
  CHECK(std::count(summary.begin(), summary.end(), '\n') == 1 + 7 * 7);
  CHECK(slurp(dir + "/c.csv") != summary);  // another rng seed, other vertices
  CHECK_FALSE(std::filesystem::exists(dir + "/c.json"));
  const auto j = nlohmann::json::parse(slurp(dir + "/a.json"));
  CHECK(j["paths"].size() == 49);
  CHECK(j["paths"][48]["seed"] == 6);
  check_error("trace " + mesh + " --random-seeds 100000 --directions 2 --length 0.1", 1, "--random-seeds 100000");
  check_error("trace " + mesh + " --directions 2 --length 0.1", 1, "give seeds");
  check_error("trace " + mesh + " --seed v:1 --directions 2 --length 0.1 --threads 0", 2, "usage error");
  check_error("trace " + mesh + " --seeds /nonexistent/seeds.txt --directions 2 --length 0.1", 1, "cannot read the seeds file");
}

TEST_CASE("geotrace expmap writes the mesh with polar texture coordinates, bad options exit 1") {
  const std::string mesh = write_obj(make_icosphere(3), "ico.obj");
  const std::string out = test::temp_dir() + "/disc.obj";
  const test::CommandResult r = run_geotrace("expmap " + mesh + " --normals file --seed v:0 --radius 1.0 --directions 60 --out " + out);
  REQUIRE(r.exit_code == 0);
  // One summary line on stderr (--quiet: none).
  CHECK(r.err.rfind("geotrace expmap: 1 seeds, 60.0 rays per seed, ", 0) == 0);
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  CHECK(run_geotrace("expmap " + mesh + " --normals file --seed v:0 --radius 1.0 --quiet --out " + out).err.empty());
  std::ifstream in(out);
  std::string line;
  std::size_t v = 0, vt = 0, textured = 0;
  while (std::getline(in, line)) {
    v += line.rfind("v ", 0) == 0;
    vt += line.rfind("vt ", 0) == 0;
    textured += line.rfind("f ", 0) == 0 && line.find('/') != std::string::npos;
  }
  CHECK(v == 642);
  CHECK(vt > 100);   // the vertices of the disc of radius 1 (a fifth of the sphere's area)
  CHECK(vt < 200);
  CHECK(textured > 150);
  check_error("expmap " + mesh + " --seed v:0 --radius 0 --out " + out, 1, "--radius");
  check_error("expmap " + mesh + " --seed v:9999 --radius 1 --out " + out, 1, "out of range");
  check_error("expmap " + mesh + " --seed v:0 --radius 1 --directions 2 --out " + out, 2, "usage error");
  check_error("expmap " + mesh + " --seed v:0 --radius 1", 2, "--out");
}

namespace {

std::string slurp_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A path object without its labels, seed and direction: what a --jobs path shares with the same
// path traced from --seed and --dir or --angle.
nlohmann::json unlabelled(nlohmann::json path) {
  path.erase("seed");
  path.erase("direction");
  return path;
}

// Four jobs on the unit sphere: a vector, an angle from a face point with the default length, a
// vector from a vertex, an angle from a point seed; comments, a blank line and a tab between fields.
const std::string kJobs =
    "# SEED DIRECTION [LENGTH]\n"
    "v:5 1,0,0 0.5\n"
    "\n"
    "f:10:0.2,0.3,0.5\tangle:30    # a face point, the default length\n"
    "v:7 0,0,1\n"
    "  p:0,0,2 angle:-45 1.25\n";
const double kJobLengths[] = {0.5, 0.7, 0.7, 1.25};  // with --length 0.7

}  // namespace

TEST_CASE("geotrace trace --jobs traces line i as path i, from its seed in its direction to its own length") {
  const std::string jobs = test::write_temp("jobs.txt", kJobs), dir = test::temp_dir();
  const test::CommandResult r = run_geotrace("trace icosphere:3 --jobs " + jobs + " --length 0.7 --out " + dir +
                                             "/p.json --summary " + dir + "/s.csv");
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.empty());
  const auto j = nlohmann::json::parse(slurp_file(dir + "/p.json"));
  CHECK(j["length"] == 0.7);
  REQUIRE(j["paths"].size() == 4);
  std::istringstream summary(slurp_file(dir + "/s.csv"));
  std::string row;
  std::getline(summary, row);  // the header
  for (std::size_t i = 0; i < 4; ++i) {
    CAPTURE(i);
    const auto& p = j["paths"][i];
    CHECK(p["seed"] == i);
    CHECK(p["direction"] == i);
    CHECK(p["termination"] == "length");  // a closed sphere: every path reaches its length, exactly
    CHECK(p["length_surface"].get<double>() == kJobLengths[i]);
    REQUIRE(std::getline(summary, row));
    std::vector<std::string> cells;
    std::istringstream fields(row);
    for (std::string cell; std::getline(fields, cell, ',');) cells.push_back(cell);
    REQUIRE(cells.size() == 24);
    CHECK(cells[0] == std::to_string(i));
    CHECK(cells[1] == std::to_string(i));
    CHECK(std::stod(cells[4]) == kJobLengths[i]);
  }
  // p:0,0,2 lands on the sphere's top.
  CHECK(j["paths"][3]["points"][0]["xyz"][2].get<double>() > 0.99);
}

TEST_CASE("a --jobs line traces the path that --seed with --dir or --angle traces, to the last digit") {
  const std::string jobs = test::write_temp("jobs.txt", kJobs), dir = test::temp_dir();
  REQUIRE(run_geotrace("trace icosphere:3 --jobs " + jobs + " --length 0.7 --out " + dir + "/jobs.json").exit_code == 0);
  const auto paired = nlohmann::json::parse(slurp_file(dir + "/jobs.json"))["paths"];
  const std::vector<std::string> grid{"--seed v:5 --dir 1,0,0 --length 0.5", "--seed f:10:0.2,0.3,0.5 --angle 30 --length 0.7",
                                      "--seed v:7 --dir 0,0,1 --length 0.7", "--seed p:0,0,2 --angle -45 --length 1.25"};
  for (std::size_t i = 0; i < grid.size(); ++i) {
    CAPTURE(grid[i]);
    REQUIRE(run_geotrace("trace icosphere:3 " + grid[i] + " --out " + dir + "/one.json").exit_code == 0);
    const auto one = nlohmann::json::parse(slurp_file(dir + "/one.json"))["paths"];
    REQUIRE(one.size() == 1);
    CHECK(unlabelled(paired[i]).dump() == unlabelled(one[0]).dump());
  }
}

TEST_CASE("geotrace trace --jobs without --length, every line with its own: every format, any thread count") {
  const std::string jobs =
      test::write_temp("jobs.txt", "v:1 angle:0 0.3\nv:2 angle:90 0.6\nv:3 1,1,1 0.9\nv:4 angle:200 1.2\nv:9 0,1,0 0.4\n");
  const std::string dir = test::temp_dir();
  const std::string t = "trace icosphere:2 --jobs " + jobs + " --quiet";
  for (const char* format : {"json", "csv", "obj", "npy"}) {
    CAPTURE(format);
    for (int threads : {1, 2}) {
      const std::string out = dir + "/t" + std::to_string(threads) + "." + format;
      REQUIRE(run_geotrace(t + " --format " + format + " --threads " + std::to_string(threads) + " --out " + out +
                           " --summary " + dir + "/s" + std::to_string(threads) + ".csv")
                  .exit_code == 0);
    }
    if (std::string(format) == "npy") {
      for (const char* file : {"points.npy", "end_tangent.npy", "length_surface.npy", "seed.npy", "meta.json"})
        CHECK(slurp_file(dir + "/t1.npy/" + file) == slurp_file(dir + "/t2.npy/" + file));
      CHECK(nlohmann::json::parse(slurp_file(dir + "/t1.npy/meta.json"))["length"].is_null());
    } else {
      CHECK(slurp_file(dir + "/t1." + format) == slurp_file(dir + "/t2." + format));
    }
    CHECK(slurp_file(dir + "/s1.csv") == slurp_file(dir + "/s2.csv"));
  }
  const auto j = nlohmann::json::parse(slurp_file(dir + "/t1.json"));
  CHECK(j["length"].is_null());  // no one length: each path has its own
  REQUIRE(j["paths"].size() == 5);
  const double lengths[] = {0.3, 0.6, 0.9, 1.2, 0.4};
  for (std::size_t i = 0; i < 5; ++i) CHECK(j["paths"][i]["length_surface"].get<double>() == lengths[i]);
  const std::string csv = slurp_file(dir + "/t1.csv");
  CHECK(csv.find("\n4,4,4,0,") != std::string::npos);  // path 4 is line 4's seed 4, direction 4
}

TEST_CASE("geotrace trace --tangents writes a unit tangent per point in JSON and CSV, the end frame always") {
  const std::string dir = test::temp_dir();
  const std::string t = "trace torus:24,12,1,0.4 --seed v:5 --directions 3 --length 2 --quiet";
  REQUIRE(run_geotrace(t + " --tangents --out " + dir + "/with.json").exit_code == 0);
  REQUIRE(run_geotrace(t + " --out " + dir + "/without.json").exit_code == 0);
  REQUIRE(run_geotrace(t + " --tangents --out " + dir + "/with.csv").exit_code == 0);
  auto with = nlohmann::json::parse(slurp_file(dir + "/with.json"));
  const auto without = nlohmann::json::parse(slurp_file(dir + "/without.json"));
  const auto unit = [](const nlohmann::json& v) {
    return std::abs(std::hypot(v[0].get<double>(), v[1].get<double>(), v[2].get<double>()) - 1.0) < 1e-9;
  };
  std::size_t points = 0, not_unit = 0;
  std::vector<nlohmann::json> tangents;  // in CSV row order
  for (auto& p : with["paths"]) {
    CHECK(unit(p["end_tangent"]));
    CHECK(unit(p["end_normal"]));
    for (auto& q : p["points"]) {
      REQUIRE(q.contains("tangent"));
      not_unit += !unit(q["tangent"]);
      tangents.push_back(q["tangent"]);
      q.erase("tangent");
      ++points;
    }
  }
  CHECK(points > 30);
  CHECK(not_unit == 0);
  CHECK(with == without);  // asking for tangents changes nothing else
  for (const auto& p : without["paths"]) {
    CHECK(p.contains("end_tangent"));
    CHECK_FALSE(p["points"][0].contains("tangent"));
  }
  std::istringstream csv(slurp_file(dir + "/with.csv"));
  std::string row;
  std::getline(csv, row);
  CHECK(row == "path,seed,direction,point,face,b0,b1,b2,x,y,z,sx,sy,sz,termination,tx,ty,tz");
  std::size_t rows = 0, differ = 0;
  for (; std::getline(csv, row); ++rows) {
    std::vector<std::string> cells;
    std::istringstream fields(row);
    for (std::string cell; std::getline(fields, cell, ',');) cells.push_back(cell);
    REQUIRE(cells.size() == 18);
    REQUIRE(rows < tangents.size());
    for (std::size_t c = 0; c < 3; ++c) differ += std::stod(cells[15 + c]) != tangents[rows][c].get<double>();
  }
  CHECK(rows == points);
  CHECK(differ == 0);
  const test::CommandResult flat = run_geotrace(t + " --tangents --method straightest --format csv");
  REQUIRE(flat.exit_code == 0);
  CHECK(flat.out.rfind("path,seed,direction,point,face,b0,b1,b2,x,y,z,termination,tx,ty,tz\n", 0) == 0);
}

TEST_CASE("geotrace expmap steps automatically by default, sampling the rays every h/16") {
  const std::string dir = test::temp_dir();
  const std::string e = "expmap icosphere:3 --seed v:0 --radius 0.8 --directions 24 --out " + dir;
  REQUIRE(run_geotrace(e + "/default.obj").exit_code == 0);
  REQUIRE(run_geotrace(e + "/auto.obj --step auto").exit_code == 0);
  REQUIRE(run_geotrace(e + "/fixed.obj --step 0.0625h").exit_code == 0);
  CHECK(slurp_file(dir + "/default.obj") == slurp_file(dir + "/auto.obj"));
  CHECK(slurp_file(dir + "/default.obj") != slurp_file(dir + "/fixed.obj"));  // the comparison can tell them apart
  const test::CommandResult help = run_geotrace("expmap --help");
  CHECK(help.out.find("--step TEXT=auto") != std::string::npos);
}

TEST_CASE("a summary's end state as --jobs lines continues its paths: L1 then L2 ends where L1 + L2 does") {
  // The summary's end_surface_* name each path's last M-hat point (its end_face, end_b* the foot on
  // M) and %.17g prints them exactly, so a jobs line "f:FACE:B0,B1,B2 TX,TY,TZ L2" restarts on the
  // traced curve.
  const std::string dir = test::temp_dir();
  const std::string common = "trace icosphere:3 --normals file --seed v:5 --seed v:200 --directions 6 --quiet ";
  REQUIRE(run_geotrace(common + "--length 2.5 --out " + dir + "/whole.json").exit_code == 0);
  REQUIRE(run_geotrace(common + "--length 1 --summary " + dir + "/first.csv").exit_code == 0);
  std::istringstream summary(slurp_file(dir + "/first.csv"));
  std::string row, jobs;
  std::getline(summary, row);
  std::vector<std::string> header;
  {
    std::istringstream fields(row);
    for (std::string cell; std::getline(fields, cell, ',');) header.push_back(cell);
  }
  const auto column = [&](const std::string& name) {
    return std::size_t(std::find(header.begin(), header.end(), name) - header.begin());
  };
  while (std::getline(summary, row)) {
    std::vector<std::string> cells;
    std::istringstream fields(row);
    for (std::string cell; std::getline(fields, cell, ',');) cells.push_back(cell);
    REQUIRE(cells.size() == header.size());
    jobs += "f:" + cells[column("end_surface_face")] + ":" + cells[column("end_surface_b0")] + "," +
            cells[column("end_surface_b1")] + "," + cells[column("end_surface_b2")] + " " + cells[column("end_tx")] + "," +
            cells[column("end_ty")] + "," + cells[column("end_tz")] + " 1.5\n";
  }
  const std::string file = test::write_temp("continue.txt", jobs);
  const test::CommandResult r = run_geotrace("trace icosphere:3 --normals file --quiet --jobs " + file + " --out " + dir + "/second.json");
  REQUIRE(r.exit_code == 0);
  const auto whole = nlohmann::json::parse(slurp_file(dir + "/whole.json"))["paths"];
  const auto second = nlohmann::json::parse(slurp_file(dir + "/second.json"))["paths"];
  REQUIRE(whole.size() == 12);
  REQUIRE(second.size() == 12);
  double gap = 0.0;
  for (std::size_t i = 0; i < 12; ++i) {
    const auto a = whole[i]["points"].back()["surface_xyz"], b = second[i]["points"].back()["surface_xyz"];
    gap = std::max(gap, std::hypot(a[0].get<double>() - b[0].get<double>(), a[1].get<double>() - b[1].get<double>(),
                                   a[2].get<double>() - b[2].get<double>()));
  }
  MESSAGE("12 paths on the exact-normal icosphere continued from their summary rows: the end " << gap
                                                                                               << " from the whole path's");
  // Measured 1.8e-5: of the order of the automatic step's tolerance, 1e-4 h = 1.5e-5 here, as the
  // library's chaining (tests/test_end_state.cpp).
  CHECK(gap < 5e-5);
}

TEST_CASE("the library's defaults trace the program's paths: TraceOptions{} and geotrace trace without a step agree byte for byte") {
  // One default everywhere (the Python module's side: python/tests/test_against_cli.py).
  const std::string dir = test::temp_dir();
  const test::CommandResult r =
      run_geotrace("trace icosphere:3 --seed v:7 --seed f:100:0.2,0.3,0.5 --directions 5 --length 2 --threads 1 --quiet --out " +
                   dir + "/cli.csv --summary " + dir + "/cli_summary.csv");
  REQUIRE(r.exit_code == 0);
  const Model model = make_model(make_icosphere(3));
  const std::vector<SurfacePoint> starts = {vertex_point(model, 7), face_point(model, 100, {0.2, 0.3, 0.5})};
  const JobGrid jobs(model, starts, DirectionSet{.evenly = 5});
  BatchOptions options;  // every default but the length
  options.trace.length = 2.0;
  OutputInfo info;
  info.with_surface_points = true;
  const PathFormatter csv(OutputFormat::csv, info);
  std::string points = csv.head(), summary = SummaryFormatter::head();
  std::size_t first_point = 0;
  trace_batch(model, jobs.size(), [&](std::size_t i) { return jobs(i); }, options,
              [&](std::size_t i, const BatchJob& job, GeodesicPath&& path) {
                csv.append(points, {i, first_point}, job, path);
                SummaryFormatter::append(summary, job, path);
                first_point += path.points.size();
              });
  CHECK(points == slurp_file(dir + "/cli.csv"));
  CHECK(summary == slurp_file(dir + "/cli_summary.csv"));
}

TEST_CASE("geotrace expmap maps many seeds into an npy folder or a csv, the same bytes on any thread count") {
  const std::string mesh = write_obj(make_icosphere(3), "ico.obj");
  const std::string dir = test::temp_dir();
  const std::string seeds = test::write_temp("seeds.txt", "# two seeds\nv:3\nf:7:0.2,0.3,0.5\n");
  const std::string common = "expmap " + mesh + " --normals file --seeds " + seeds + " --seed v:100 --random-seeds 20 --radius 4h";
  for (const std::string threads : {"1", "2", "3"}) {
    const test::CommandResult r = run_geotrace(common + " --threads " + threads + " --out " + dir + "/maps" + threads);
    REQUIRE(r.exit_code == 0);
    INFO(r.err);
    CHECK(r.err.rfind("geotrace expmap: 23 seeds, ", 0) == 0);
    REQUIRE(run_geotrace(common + " --threads " + threads + " --quiet --out " + dir + "/maps" + threads + ".csv").exit_code == 0);
  }
  for (const char* file : {"offsets.npy", "vertex.npy", "uv.npy", "frame.npy", "unmapped.npy", "ray_count.npy", "meta.json"}) {
    const std::string one = slurp_file(dir + "/maps1/" + file);
    CHECK(!one.empty());
    CHECK(one == slurp_file(dir + "/maps2/" + file));
    CHECK(one == slurp_file(dir + "/maps3/" + file));
  }
  const std::string csv = slurp_file(dir + "/maps1.csv");
  CHECK(csv.rfind("seed,vertex,u,v\n", 0) == 0);
  CHECK(csv == slurp_file(dir + "/maps2.csv"));
  CHECK(csv == slurp_file(dir + "/maps3.csv"));
  // The folder is replaced by a later run (it is ours), and --all-vertices maps every vertex.
  REQUIRE(run_geotrace("expmap " + mesh + " --all-vertices --radius 2h --quiet --out " + dir + "/maps1").exit_code == 0);
  CHECK(slurp_file(dir + "/maps1/meta.json").find("\"seed_count\": 642") != std::string::npos);
}

TEST_CASE("geotrace expmap refuses bad input in one line and writes nothing") {
  const std::string mesh = write_obj(make_icosphere(2), "ico.obj");
  const std::string dir = test::temp_dir();
  check_error("expmap " + mesh + " --seed v:0 --radius -1h --out " + dir + "/a", 1, "--radius");
  check_error("expmap " + mesh + " --seed v:0 --seed v:99999 --radius 1 --out " + dir + "/a", 1, "out of range");
  check_error("expmap " + mesh + " --radius 1 --out " + dir + "/a", 1, "give seeds with --seed, --seeds, --random-seeds or --all-vertices");
  check_error("expmap " + mesh + " --random-seeds 100000 --radius 1 --out " + dir + "/a", 1, "--random-seeds");
  check_error("expmap " + mesh + " --seed v:0 --seed v:1 --radius 1 --out " + dir + "/a.obj", 1, "--format obj writes one seed's map");
  const std::string bad_seeds = test::write_temp("bad_seeds.txt", "v:0\nv:zero\n");
  check_error("expmap " + mesh + " --seeds " + bad_seeds + " --radius 1 --out " + dir + "/a", 1, "line 2");
  check_error("expmap " + mesh + " --seed v:0 --radius 1 --directions auto3 --out " + dir + "/a", 2, "--directions");
  CHECK(!std::filesystem::exists(dir + "/a"));
  CHECK(!std::filesystem::exists(dir + "/a.obj"));
  // A folder that is not a previous output of ours is left alone.
  const std::string theirs = dir + "/theirs";
  std::filesystem::create_directories(theirs);
  { std::ofstream(theirs + "/notes.txt") << "keep me"; }
  check_error("expmap " + mesh + " --seed v:0 --radius 1 --out " + theirs, 1, theirs);
  CHECK(slurp_file(theirs + "/notes.txt") == "keep me");
  CHECK(!std::filesystem::exists(theirs + "/meta.json"));
}
