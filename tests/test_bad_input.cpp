// Bad input, one checklist (issue 8): every kind of bad input, through the command line and
// through the library API the command line calls.
//
// Command line: exit 1 for bad input, 2 for usage errors (docs/cli.md, "Results, errors and exit codes"),
// exactly one line on stderr, "geotrace: error: ..." (or "usage error") naming the problem,
// nothing on stdout, and where --out was given nothing left in its folder (no output file, no
// temporary). Library: the exception type (InputError, TopologyError) and a one-line message
// naming the problem.
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "geotrace/engine/expmap.h"
#include "geotrace/formats/atomic_file.h"
#include "geotrace/formats/path_writer.h"
#include "geotrace/geotrace.h"
#include "geotrace/mesh/generators.h"
#include "support.h"

using namespace geotrace;
using geotrace::test::run_geotrace;

namespace {

constexpr double nan_value = std::numeric_limits<double>::quiet_NaN();
constexpr double inf_value = std::numeric_limits<double>::infinity();

bool folder_is_empty(const std::string& dir) { return std::filesystem::is_empty(dir); }

// A failing run: the exit code, one line on stderr that starts like every geotrace error and
// contains `needle`, nothing on stdout.
void check_cli(const std::string& args, int code, const std::string& needle) {
  CAPTURE(args);
  const test::CommandResult r = test::check_error_run(args, code, needle);
  CHECK(std::none_of(r.err.begin(), r.err.end() - 1, [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return u < 0x20 || u == 0x7f;
  }));
  CHECK(r.err.rfind(code == 2 ? "geotrace: usage error: " : "geotrace: error: ", 0) == 0);
}

// The same with `--out DIR/FILE` appended: afterwards DIR is still empty.
void check_cli_out(const std::string& args, int code, const std::string& needle, const std::string& file = "out.json") {
  const std::string dir = test::temp_dir();
  check_cli(args + " --out " + dir + "/" + file, code, needle);
  CHECK_MESSAGE(folder_is_empty(dir), args);
}

// `f()` throws E (exactly that type of the hierarchy) with a one-line message containing `needle`.
template <class E = InputError, class F>
void check_api(const std::string& what, F&& f, const std::string& needle) {
  CAPTURE(what);
  try {
    f();
    FAIL_CHECK("no exception, expected one naming '" << needle << "'");
  } catch (const E& e) {
    const std::string message = e.what();
    CHECK_MESSAGE(message.find(needle) != std::string::npos, message);
    CHECK(message.find('\n') == std::string::npos);
  } catch (const std::exception& e) {
    FAIL_CHECK("wrong exception type: " << e.what());
  }
}

using test::obj_text;

// The unit icosphere the program generates for this name (mesh/generated.h): 642 vertices, 1280
// faces, exact normals. The command line and load_model take the name as they take a file.
const std::string sphere = "icosphere:3";

const std::string triangle_obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
const std::string ply_header_ascii =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
const std::string ply_header_binary =
    "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";

// A mesh file that must be refused: through `info`, through `trace ... --out` (nothing written)
// and through load_model (exception E).
struct BadFile {
  std::string name, content, needle;
};

template <class E = InputError>
void check_bad_file(const std::string& path, const std::string& needle) {
  check_cli("info " + path, 1, needle);
  check_cli_out("trace " + path + " --seed v:0 --dir 1,0,0 --length 1", 1, needle);
  check_api<E>("load_model " + path, [&] { load_model(path); }, needle);
}

template <class E = InputError>
void check_bad_files(const std::vector<BadFile>& files) {
  for (const BadFile& f : files) {
    CAPTURE(f.name);
    check_bad_file<E>(test::write_temp(f.name, f.content), f.needle);
  }
}

TraceOptions options_of(double length, double step) {
  TraceOptions o;
  o.length = length;
  o.step = Step::absolute(step);
  o.control = StepControl::fixed;
  return o;
}

}  // namespace

TEST_CASE("bad input: missing, directory, empty, binary, truncated and non-mesh files exit 1") {
  check_bad_file("/nonexistent/mesh.obj", "/nonexistent/mesh.obj: no such file");
  check_bad_file(test::temp_dir(), "is a directory");
  const std::string garbage("\x7f\x01\x02\x00\xff\xfe garbage \x03\x04", 16);
  check_bad_files({
      {"empty.obj", "", "empty file"},
      {"empty.ply", "", "empty file"},
      {"empty.off", "", "empty file"},
      {"garbage.obj", garbage, "not a text OBJ file (binary data)"},
      {"garbage.ply", garbage, "not a PLY file"},
      {"garbage.off", garbage, "not an OFF file"},
      {"truncated.obj", "v 0 0 0\nv 1 0 0\nv 0 1", "line 3: vertex needs three coordinates"},
      {"truncated.ply", ply_header_ascii + "0 0 0\n1 0 0\n", "unexpected end of file"},
      {"truncated_binary.ply", ply_header_binary + std::string(6, '\0'), "unexpected end of file"},
      {"truncated.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "unexpected end of file after 1 of 2 faces"},
      {"text.obj", "hello world\nthis is not a mesh\n", "no faces"},
      {"text.ply", "hello world\n", "not a PLY file"},
      {"text.off", "hello world\n", "not an OFF file"},
      {"mesh.xyz", triangle_obj, "unknown mesh format '.xyz'"},
  });
}

TEST_CASE("bad input: faces with fewer than three corners, zero and out-of-range indices exit 1") {
  check_bad_files({
      {"two_corners.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", "line 4: face has 2 corners"},
      {"two_corners.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", "face 0: has 2 corners"},
      {"two_corners.ply", ply_header_ascii + "0 0 0\n1 0 0\n0 1 0\n2 0 1\n", "face 0: has 2 corners"},
      {"zero_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "vertex index 0 (OBJ indices start at 1)"},
      {"index_too_big.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "vertex index 4 out of range"},
      {"index_too_big.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", "vertex index 3 out of range"},
      {"index_too_big.ply", ply_header_ascii + "0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n", "vertex index 5 out of range"},
      {"negative_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 1 2\n", "vertex index -4 out of range"},
      {"negative_index.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n", "vertex index -1 out of range"},
      {"negative_index.ply", ply_header_ascii + "0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n", "vertex index -1 out of range"},
  });
  // Polygons are not bad input: a quad becomes two triangles, a fan from its first corner.
  const test::CommandResult quad = run_geotrace("info --json " + test::write_temp("quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n"));
  CHECK(quad.exit_code == 0);
  CHECK(quad.out.find("\"faces\": 2") != std::string::npos);
  // The library's arrays are checked the same way.
  const std::vector<Vec3> p{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const std::vector<std::array<std::uint32_t, 3>> out_of_range{{0, 1, 3}};
  check_api("model_from_arrays, index 3", [&] { model_from_arrays(p, out_of_range); }, "vertex index 3 out of range");
  const std::vector<std::array<std::uint32_t, 3>> wrapped{{0, 1, std::uint32_t(-1)}};
  check_api("model_from_arrays, index -1", [&] { model_from_arrays(p, wrapped); }, "vertex index 4294967295 out of range");
}

TEST_CASE("bad input: NaN and infinite coordinates exit 1 naming the line or vertex") {
  check_bad_files({
      {"nan.obj", "v 0 0 0\nv nan 1 0\nv 1 1 0\nf 1 2 3\n", "line 2: non-finite coordinate 'nan'"},
      {"inf.obj", "v 0 0 0\nv 1 -inf 0\nv 1 1 0\nf 1 2 3\n", "line 2: non-finite coordinate '-inf'"},
      {"overflow.obj", "v 0 0 0\nv 1 1e999 0\nv 1 1 0\nf 1 2 3\n", "line 2: non-finite coordinate '1e999'"},
      {"nan.ply", ply_header_ascii + "0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n", "vertex 1: non-finite coordinate"},
      {"inf.off", "OFF\n3 1 0\n0 0 0\ninf 0 0\n0 1 0\n3 0 1 2\n", "vertex 1: non-finite coordinate"},
      {"nan_normal.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 nan\nf 1//1 2//1 3//1\n", "non-finite coordinate 'nan'"},
  });
  for (const double bad : {nan_value, inf_value, -inf_value}) {
    const std::vector<Vec3> p{{0, 0, 0}, {1, 0, 0}, {0, bad, 0}};
    const std::vector<std::array<std::uint32_t, 3>> t{{0, 1, 2}};
    check_api("model_from_arrays, non-finite position", [&] { model_from_arrays(p, t); }, "vertex 2 has a non-finite coordinate");
    const std::vector<Vec3> good{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    const std::vector<Vec3> normals{{0, 0, 1}, {0, 0, 1}, {bad, 0, 1}};
    check_api("model_from_arrays, non-finite normal", [&] { model_from_arrays(good, t, normals); }, "non-finite normal");
  }
}

TEST_CASE("bad input: repeated indices, zero-area faces and files without faces exit 1") {
  check_bad_files({
      {"repeated.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 1 2\n", "line 5: face uses vertex 0 twice"},
      {"repeated_polygon.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3 1\n", "face uses vertex 0 twice"},
      {"repeated.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 2 2 1\n", "face uses vertex 2 twice"},
      {"collinear.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", "line 4: zero-area face (vertices 0, 1, 2"},
      {"coincident.obj", "v 0 0 0\nv 1 0 0\nv 1 0 0\nf 1 2 3\n", "zero-area face"},
      {"collinear.ply", ply_header_ascii + "0 0 0\n1 1 1\n3 3 3\n3 0 1 2\n", "zero-area face"},
      {"no_faces.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n", "no faces"},
      {"no_faces.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", "no faces"},
      {"no_faces.ply",
       "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 0\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n",
       "no faces"},
  });
  const std::vector<Vec3> p{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}};
  const std::vector<std::array<std::uint32_t, 3>> repeated{{0, 3, 3}}, collinear{{0, 1, 2}}, none;
  check_api("model_from_arrays, repeated", [&] { model_from_arrays(p, repeated); }, "face uses vertex 3 twice");
  check_api("model_from_arrays, collinear", [&] { model_from_arrays(p, collinear); }, "zero-area face");
  check_api("model_from_arrays, no faces", [&] { model_from_arrays(p, none); }, "no faces");
}

TEST_CASE("bad input: non-manifold edges and vertices exit 1 naming the vertices") {
  // Three triangles on the edge (0, 0, 0)-(1, 0, 0); two triangles touching only at vertex 0.
  const std::string edge = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n";
  const std::string vertex = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv -1 0 0\nv 0 -1 0\nf 1 2 3\nf 1 4 5\n";
  check_bad_files<TopologyError>({
      {"nonmanifold_edge.obj", edge, "non-manifold edge between vertex 0 (0, 0, 0) and vertex 1 (1, 0, 0): shared by 3 faces"},
      {"nonmanifold_vertex.obj", vertex, "non-manifold vertex 0 (0, 0, 0): its faces form 2 separate fans"},
  });
  // --split-nonmanifold mends vertices, never edges.
  const std::string vertex_file = test::write_temp("v.obj", vertex), edge_file = test::write_temp("e.obj", edge);
  CHECK(run_geotrace("info " + vertex_file + " --split-nonmanifold").exit_code == 0);
  check_cli("info " + edge_file + " --split-nonmanifold", 1, "non-manifold edge");
  CHECK(load_model(vertex_file, {.split_nonmanifold = true}).report().vertices_split == 1);
  check_api<TopologyError>("load_model --split-nonmanifold, edge", [&] { load_model(edge_file, {.split_nonmanifold = true}); },
                           "non-manifold edge");
  const std::vector<Vec3> p{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
  const std::vector<std::array<std::uint32_t, 3>> fin{{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  check_api<TopologyError>("model_from_arrays, non-manifold edge", [&] { model_from_arrays(p, fin); }, "non-manifold edge");
}

TEST_CASE("bad input: --normals file on a mesh without (complete) normals exits 1") {
  TriangleSoup bare = make_icosphere(2);
  bare.corner_normals.clear();
  const std::string none = test::write_temp("bare.obj", obj_text(bare));
  const std::string partial = test::write_temp("partial.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\n"
                                                              "f 1//1 2//1 3//1\nf 2 4 3\n");
  check_cli("info " + none + " --normals file", 1, "--normals file, but the file has no normals");
  check_cli_out("trace " + none + " --normals file --seed v:0 --dir 1,0,0 --length 1", 1, "the file has no normals");
  check_cli("info " + partial + " --normals file", 1, "face 1 corner 0 (vertex 1) has no normal in the file");
  check_api("load_model, normals file", [&] { load_model(none, {.normals = NormalSource::file}); }, "the file has no normals");
  check_api("load_model, partial normals", [&] { load_model(partial, {.normals = NormalSource::file}); },
            "has no normal in the file");
  const TriangleSoup ico = make_icosphere(1);
  check_api("model_from_arrays, normals file without normals",
            [&] { model_from_arrays(ico.positions, ico.triangles, {}, {.normals = NormalSource::file}); }, "has no normals");
  const std::vector<Vec3> two{{0, 0, 1}, {0, 0, 1}};
  check_api("model_from_arrays, normal count", [&] { model_from_arrays(ico.positions, ico.triangles, two); },
            "2 normals for 42 vertices");
  check_api("parse_normal_source", [] { parse_normal_source("smooth"); }, "unknown normal source 'smooth'");
}

TEST_CASE("bad input: seeds out of range, negative, unused or malformed exit 1") {
  const std::string mesh = sphere;
  const std::vector<std::pair<std::string, std::string>> seeds{
      {"v:642", "vertex 642 out of range (the mesh has 642 vertices)"},
      {"v:-1", "vertex -1 out of range"},
      {"v:99999999999999999999", "is not an integer"},
      {"f:1280:1,0,0", "face 1280 out of range (the mesh has 1280 faces)"},
      {"f:-1:1,0,0", "face -1 out of range"},
      {"e:0,642:0.5", "vertex 642 out of range"},
      {"e:-3,0:0.5", "vertex -3 out of range"},
      {"e:0,5:0.5", "vertices 0 and 5 share no edge"},
      {"e:0,0:0.5", "vertices 0 and 0 share no edge"},
      {"e:0,1:1.5", "edge parameter must lie in [0, 1]"},
      {"e:0,1:-0.5", "edge parameter must lie in [0, 1]"},
      {"p:1e30,0,0", "point out of range (coordinates beyond 1e18)"},
      {"x:1", "expected v:IDX, f:FACE:B0,B1,B2, e:V0,V1:T or p:X,Y,Z"},
      {"v:1:2", "expected v:IDX"},
      {"v", "expected v:IDX"},
      {"v:", "'' is not an integer"},
      {"v:abc", "'abc' is not an integer"},
      {"v:1.5", "'1.5' is not an integer"},
      {"f:0:1,0", "expected three comma-separated numbers, got '1,0'"},
      {"f:0:a,b,c", "'a' is not a number"},
      {"f:0:nan,0,1", "'nan' is not finite"},
      {"e:0:0.5", "expected two vertex ids V0,V1"},
      {"p:1,2", "expected three comma-separated numbers"},
      {"p:inf,0,0", "'inf' is not finite"},
  };
  const Model model = load_model(mesh);
  for (const auto& [seed, needle] : seeds) {
    check_cli_out("trace " + mesh + " --seed " + seed + " --dir 1,0,0 --length 1", 1, needle);
    check_api(seed, [&] { resolve_seed(model, parse_seed(seed)); }, needle);
  }
  check_cli_out("trace " + mesh + " --seed '' --dir 1,0,0 --length 1", 1, "seed '': expected v:IDX");
  // A vertex no face uses is no seed either.
  const std::string unused = test::write_temp("unused.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 5 5\nf 1 2 3\n");
  check_cli_out("trace " + unused + " --seed v:3 --dir 1,0,0 --length 1", 1, "vertex 3 is not used by any face");
  check_api("unused vertex", [&] { resolve_seed(load_model(unused).mesh(), parse_seed("v:3")); }, "vertex 3 is not used by any face");
  // A start point the library is handed directly.
  const SurfacePoint centre{Face{0}, {1.0 / 3, 1.0 / 3, 1.0 / 3}};
  const TraceOptions o = options_of(1.0, 0.01);
  for (const Method method : {Method::png1, Method::straightest}) {
    check_api("trace, face 1280", [&] { trace(model, method, {Face{1280}, centre.bary}, {1, 0, 0}, o); },
              "start face 1280 is not a face of the mesh (1280 faces)");
    check_api("trace, invalid face", [&] { trace(model, method, {Face{}, centre.bary}, {1, 0, 0}, o); }, "is not a face");
  }
  check_api("direction_at_angle, face 1280", [&] { direction_at_angle(model, {Face{1280}, centre.bary}, 0.0); },
            "start face 1280 is not a face");
}

TEST_CASE("bad input: barycentrics negative, not finite or not summing to 1 exit 1") {
  const std::string mesh = sphere;
  const Model model = load_model(mesh);
  for (const auto& [seed, needle] : std::vector<std::pair<std::string, std::string>>{
           {"f:0:-0.5,0.5,1", "barycentric coordinates must not be negative"},
           {"f:0:0.5,0.5,0.1", "barycentric coordinates must sum to 1"},
           {"f:0:0.5,0.5,0.5", "barycentric coordinates must sum to 1"},
           {"f:0:0,0,0", "barycentric coordinates must sum to 1"}}) {
    check_cli_out("trace " + mesh + " --seed " + seed + " --dir 1,0,0 --length 1", 1, needle);
    check_cli("eval " + mesh + " --at " + seed, 1, needle);
    check_api(seed, [&] { resolve_seed(model, parse_seed(seed)); }, needle);
  }
  const TraceOptions o = options_of(1.0, 0.01);
  for (const Method method : {Method::png1, Method::straightest}) {
    check_api("trace, negative", [&] { trace(model, method, {Face{0}, {-0.5, 0.5, 1.0}}, {1, 0, 0}, o); },
              "start barycentrics must not be negative");
    check_api("trace, sum", [&] { trace(model, method, {Face{0}, {0.5, 0.5, 0.1}}, {1, 0, 0}, o); },
              "start barycentrics must sum to 1");
    check_api("trace, NaN", [&] { trace(model, method, {Face{0}, {nan_value, 0.5, 0.5}}, {1, 0, 0}, o); },
              "start barycentrics must be finite");
  }
}

TEST_CASE("bad input: directions zero, not finite, malformed or along the normal exit 1") {
  // Exact normals: vertex 0 of the icosphere sits at (-1, t, 0) / |.|, t the golden ratio.
  const TriangleSoup ico = make_icosphere(1);
  const std::string mesh = test::write_temp("ico.obj", obj_text(ico));
  const auto t = [&](const std::string& dir) { return "trace " + mesh + " --normals file --seed v:0 --dir " + dir + " --length 1"; };
  check_cli_out(t("0,0,0"), 1, "--dir '0,0,0': the direction is zero");
  check_cli_out(t("-0,0,-0"), 1, "the direction is zero");
  check_cli_out(t("nan,0,0"), 1, "--dir 'nan,0,0': expected three finite numbers X,Y,Z");
  check_cli_out(t("inf,0,0"), 1, "--dir 'inf,0,0': expected three finite numbers");
  check_cli_out(t("1,0"), 1, "--dir '1,0': expected three finite numbers");
  check_cli_out(t("1,0,0,0"), 1, "--dir '1,0,0,0': expected three finite numbers");
  check_cli_out(t("a,b,c"), 1, "--dir 'a,b,c': expected three finite numbers");
  check_cli_out(t("-1,1.6180339887498949,0"), 1, "seed 'v:0': the direction is parallel to the surface normal there");
  check_cli_out(t("-1e300,1.6180339887498949e300,0"), 1, "parallel to the surface normal");
  check_cli_out("trace " + mesh + " --normals file --seed v:0 --angle nan --length 1", 1, "--angle must be finite");
  // Huge and tiny vectors are fine directions: they are scaled before anything else.
  for (const char* dir : {"1e308,0,1e308", "1e-320,0,1e-320"}) {
    const test::CommandResult r = run_geotrace(t(dir) + " --format csv");
    CHECK_MESSAGE(r.exit_code == 0, dir, r.err);
    CHECK(r.out.find("nan") == std::string::npos);
  }

  const Model model = make_model(ico, {.normals = NormalSource::file});
  const SurfacePoint at_vertex = resolve_seed(model, parse_seed("v:0"));
  const Vec3 normal = ico.positions[0];
  const SurfacePoint in_face{Face{0}, {0.2, 0.3, 0.5}};
  const Vec3 face_normal = model.mesh().face_normal(Face{0});
  const TraceOptions o = options_of(1.0, 0.01);
  for (const Method method : {Method::png1, Method::straightest}) {
    CAPTURE(int(method));
    check_api("zero", [&] { trace(model, method, at_vertex, {0, 0, 0}, o); }, "direction is zero");
    check_api("NaN", [&] { trace(model, method, at_vertex, {nan_value, 0, 0}, o); }, "direction is not finite");
    check_api("Inf", [&] { trace(model, method, in_face, {0, inf_value, 0}, o); }, "direction is not finite");
  }
  check_api("png1, along the normal", [&] { trace(model, Method::png1, at_vertex, normal, o); },
            "direction is parallel to the surface normal at the seed");
  check_api("straightest, along the normal", [&] { trace(model, Method::straightest, at_vertex, normal, o); },
            "direction has no component in the tangent plane at vertex 0");
  check_api("straightest, along the face normal", [&] { trace(model, Method::straightest, in_face, face_normal, o); },
            "direction has no component in the plane of face 0");
  // Directions reach the library as vectors; their text form is the point seed's syntax.
  check_api("malformed vector", [] { parse_seed("p:a,b,c"); }, "'a' is not a number");
}

TEST_CASE("bad input: length <= 0 or not finite, step <= 0, or too many steps exit 1") {
  const std::string mesh = sphere;
  const auto t = [&](const std::string& rest) { return "trace " + mesh + " --seed v:0 --dir 1,0,0 " + rest; };
  for (const char* length : {"0", "-1", "nan", "inf"})
    check_cli_out(t("--length " + std::string(length)), 1, "--length must be a positive finite number");
  check_cli_out(t("--length abc"), 2, "--length");
  check_cli_out(t(""), 2, "--length is required");
  for (const char* step : {"0", "0h", "-0.1h", "-1"}) check_cli_out(t("--length 1 --step " + std::string(step)), 1, "--step must be positive");
  for (const char* step : {"nan", "inf", "abc", "h", "1hh"}) check_cli_out(t("--length 1 --step " + std::string(step)), 1, "expected a number");
  // Requests no path could finish: refused up front instead of running (almost) forever.
  check_cli_out(t("--length 1e300"), 1, "steps of");
  check_cli_out(t("--length 1 --step 1e-300h"), 1, "more than the 10000000 a path may take");
  check_cli_out(t("--length 1e300 --method straightest"), 1, "more than the 10000000 a path may take");
  check_cli_out("expmap " + mesh + " --seed v:0 --radius 0", 1, "--radius must be a positive finite number", "disc.obj");
  check_cli_out("expmap " + mesh + " --seed v:0 --radius 1e300", 1, "a path may take", "disc.obj");

  const Model model = load_model(mesh);
  const SurfacePoint seed = resolve_seed(model, parse_seed("v:0"));
  const double h = model.mean_edge_length();
  for (const Method method : {Method::png1, Method::straightest}) {
    CAPTURE(int(method));
    for (const double length : {0.0, -1.0, nan_value, inf_value})
      check_api("length", [&] { trace(model, method, seed, {1, 0, 0}, options_of(length, h)); },
                "length must be a positive finite number");
    check_api("too long", [&] { trace(model, method, seed, {1, 0, 0}, options_of(1e300, h)); }, "a path may take");
    // An explicit guard bounds the work instead: the path stops there.
    TraceOptions guarded = options_of(1e300, h);
    guarded.max_steps = 10;
    const GeodesicPath p = trace(model, method, seed, {1, 0, 0}, guarded);
    CHECK(p.termination == Termination::max_steps);
    CHECK(p.steps == 10);
  }
  for (const double step : {0.0, -1.0, nan_value, inf_value})
    check_api("step", [&] { trace(model, Method::png1, seed, {1, 0, 0}, options_of(1.0, step)); },
              "step must be a positive finite number");
  check_api("tiny step", [&] { trace(model, Method::png1, seed, {1, 0, 0}, options_of(1.0, 1e-300)); }, "a path may take");
  // The flat baseline has no step: it is not checked.
  CHECK(trace(model, Method::straightest, seed, {1, 0, 0}, options_of(1.0, 0.0)).termination == Termination::length);
  ExpMapOptions e;
  e.radius = 0.0;
  e.trace.step = Step::absolute(h);
  e.trace.control = StepControl::fixed;
  check_api("expmap radius", [&] { compute_expmap(model, seed, e); }, "radius must be a positive finite number");
}

TEST_CASE("bad input: automatic step tolerances not positive or finite, or with --adaptive, exit 1") {
  const std::string mesh = sphere;
  const auto t = [&](const std::string& rest) { return "trace " + mesh + " --seed v:0 --dir 1,0,0 --length 1 " + rest; };
  for (const char* tolerance : {"0", "-1e-4h", "nan", "inf", "abc", "1e-4hh"})
    check_cli_out(t("--step auto --tolerance " + std::string(tolerance)), 1, "--tolerance");
  check_cli_out(t("--step auto --adaptive"), 1, "exclude each other");
  check_cli_out(t("--step Auto"), 1, "or auto");
  check_cli_out("expmap " + mesh + " --seed v:0 --radius 0.5 --step auto --tolerance 0", 1, "--tolerance", "disc.obj");

  const Model model = load_model(mesh);
  const SurfacePoint seed = resolve_seed(model, parse_seed("v:0"));
  TraceOptions o{.length = 1.0, .control = StepControl::automatic};
  for (const double tolerance : {0.0, -1.0, nan_value, inf_value}) {
    o.tolerance = Length::absolute(tolerance);
    check_api("tolerance", [&] { trace(model, Method::png1, seed, {1, 0, 0}, o); },
              "tolerance must be a positive finite number");
  }
  o.tolerance = default_tolerance;
  o.adaptive = true;
  check_api("adaptive and automatic", [&] { trace(model, Method::png1, seed, {1, 0, 0}, o); }, "exclude each other");
  // The automatic step ignores the fixed step's value.
  o.adaptive = false;
  o.step = Step::absolute(0.0);
  CHECK(trace(model, Method::png1, seed, {1, 0, 0}, o).termination == Termination::length);
}

TEST_CASE("bad input: --threads 0 and --directions 0 are usage errors (exit 2)") {
  const std::string mesh = sphere;
  check_cli_out("trace " + mesh + " --seed v:0 --dir 1,0,0 --length 1 --threads 0", 2, "--threads: Value 0 not in range 1 to 65536");
  check_cli_out("trace " + mesh + " --seed v:0 --dir 1,0,0 --length 1 --threads -2", 2, "--threads");
  check_cli_out("trace " + mesh + " --seed v:0 --dir 1,0,0 --length 1 --threads many", 2, "--threads");
  check_cli_out("trace " + mesh + " --seed v:0 --directions 0 --length 1", 2, "--directions: Value 0 not in range 1 to");
  check_cli_out("trace " + mesh + " --seed v:0 --directions -1 --length 1", 2, "--directions");
  check_cli_out("expmap " + mesh + " --seed v:0 --radius 1 --directions 0", 2, "--directions", "disc.obj");
  // In the library 0 threads means all cores, and the output does not depend on the count.
  const Model model = load_model(mesh);
  const SurfacePoint seed = resolve_seed(model, parse_seed("v:0"));
  auto run = [&](int threads) {
    BatchOptions b;
    b.threads = threads;
    b.trace = options_of(0.5, model.mean_edge_length() / 4);
    std::vector<std::size_t> steps;
    trace_batch(model, 8, [&](std::size_t i) { return BatchJob{seed, direction_at_angle(model, seed, 45.0 * double(i)), 0, i}; },
                b, [&](std::size_t, const BatchJob&, GeodesicPath&& p) { steps.push_back(p.steps); });
    return steps;
  };
  CHECK(run(0) == run(1));
  std::size_t calls = 0;
  trace_batch(model, 0, [&](std::size_t) { return BatchJob{}; }, {}, [&](std::size_t, const BatchJob&, GeodesicPath&&) { ++calls; });
  CHECK(calls == 0);
  ExpMapOptions e;
  e.radius = 0.5;
  e.directions = 2;
  e.trace.step = Step::absolute(model.mean_edge_length());
  e.trace.control = StepControl::fixed;
  check_api("expmap, 2 directions", [&] { compute_expmap(model, seed, e); }, "at least 3 directions are needed, got 2");
}

TEST_CASE("bad input: unknown commands, options, methods and values are usage errors (exit 2)") {
  const std::string mesh = sphere;
  const std::string t = "trace " + mesh + " --seed v:0 --dir 1,0,0 --length 1";
  check_cli("", 2, "A subcommand is required");
  check_cli("frobnicate " + mesh, 2, "unknown command 'frobnicate' (expected info, eval, trace");
  check_cli("info", 2, "MESH is required");
  check_cli("info " + mesh + " --bogus", 2, "--bogus");
  check_cli("info " + mesh + " --normals smooth", 2, "--normals: smooth not in {auto,file,voronoi,fitted}");
  check_cli("eval " + mesh + " --surface bezier --at f:0:1,0,0", 2, "--surface");
  check_cli_out(t + " --bogus", 2, "--bogus");
  check_cli_out(t + " --method magic", 2, "--method: magic not in {png1,straightest}");
  check_cli_out(t + " --projection sideways", 2, "--projection");
  check_cli_out(t + " --format xml", 2, "--format: xml not in {json,csv,obj,npy}");
  check_cli_out("trace " + mesh + " --seed v:0 --length 1", 1, "give exactly one of --dir, --angle or --directions");
  check_cli_out("trace " + mesh + " --dir 1,0,0 --length 1", 1, "give seeds with --seed, --seeds or --random-seeds");
  check_api("parse_output_format", [] { parse_output_format("xml"); }, "unknown output format 'xml'");
}

TEST_CASE("bad input: missing, unreadable and malformed seeds files exit 1") {
  const std::string mesh = sphere;
  const auto t = [&](const std::string& file) { return "trace " + mesh + " --seeds " + file + " --dir 1,0,0 --length 1"; };
  check_cli_out(t("/nonexistent/seeds.txt"), 1, "/nonexistent/seeds.txt: cannot read the seeds file");
  check_cli_out(t(test::temp_dir()), 1, "is a directory, not a seeds file");
  check_cli_out(t(test::write_temp("empty.txt", "# only a comment\n\n")), 1, "empty.txt: no seeds in the file");
  check_cli_out(t(test::write_temp("bad.txt", "v:1\nv:zz\n")), 1, "bad.txt: line 2: seed 'v:zz': 'zz' is not an integer");
  check_cli_out(t(test::write_temp("binary.txt", std::string("v:1\n\x01\x02\x00", 7))), 1, "line 2: seed");
  check_cli_out(t(test::write_temp("range.txt", "v:1\nv:9999\n")), 1, "seed 'v:9999': vertex 9999 out of range");
}

TEST_CASE("bad input: unwritable output paths exit 1 and leave no file") {
  const std::string mesh = sphere;
  const std::string t = "trace " + mesh + " --seed v:0 --dir 1,0,0 --length 0.1";
  check_cli(t + " --out /nonexistent-dir/x.json", 1, "/nonexistent-dir/x.json: cannot write (No such file or directory)");
  const std::string dir = test::temp_dir();
  check_cli(t + " --out " + dir, 1, dir + ": is a directory");
  CHECK(folder_is_empty(dir));
  check_cli(t + " --out " + dir + "/p.json --summary /nonexistent-dir/s.csv", 1, "/nonexistent-dir/s.csv: cannot write");
  check_cli(t + " --summary " + dir + "/s.csv --out /nonexistent-dir/p.json", 1, "/nonexistent-dir/p.json: cannot write");
  CHECK(folder_is_empty(dir));
  check_cli("expmap " + mesh + " --seed v:0 --radius 0.3 --out /nonexistent-dir/d.obj", 1, "/nonexistent-dir/d.obj: cannot write");

  // Not bad input, but where a careless atomic write goes wrong: a symbolic link is written
  // through (the link stays), never replaced by a regular file.
  const std::string linked = test::temp_dir();
  std::filesystem::create_symlink(linked + "/real.json", linked + "/link.json");
  CHECK(run_geotrace(t + " --out " + linked + "/link.json").exit_code == 0);
  CHECK(std::filesystem::is_symlink(linked + "/link.json"));
  CHECK(std::filesystem::file_size(linked + "/real.json") > 0);

  check_api("write_file_atomically, no folder", [] { write_file_atomically("/nonexistent-dir/x.json", [](std::ostream&) {}); },
            "/nonexistent-dir/x.json: cannot write");
  check_api("write_file_atomically, a folder", [&] { write_file_atomically(dir, [](std::ostream&) {}); }, "is a directory");
  // A failure while writing leaves neither the file nor its temporary.
  check_api("write_file_atomically, failing writer",
            [&] {
              write_file_atomically(dir + "/half.json", [](std::ostream& o) {
                o << "{\"paths\": [";
                throw InputError("stopped half way");
              });
            },
            "stopped half way");
  CHECK(folder_is_empty(dir));
}

TEST_CASE("bad input: an error inside a batch reaches the caller as its InputError") {
  const Model model = load_model(sphere);
  const SurfacePoint seed = resolve_seed(model, parse_seed("v:0"));
  BatchOptions b;
  b.trace = options_of(0.2, model.mean_edge_length() / 4);
  for (const int threads : {1, 2}) {
    b.threads = threads;
    std::size_t delivered = 0;
    check_api("bad job",
              [&] {
                trace_batch(model, 200,
                            [&](std::size_t i) {
                              return BatchJob{i == 150 ? SurfacePoint{Face{99999}, seed.bary} : seed, {1, 0, 0}, i, 0};
                            },
                            b, [&](std::size_t, const BatchJob&, GeodesicPath&&) { ++delivered; });
              },
              "start face 99999 is not a face");
    CHECK(delivered < 200);
  }
}

TEST_CASE("bad input: a bad --jobs line exits 1 with one line naming the file and line, and nothing is written") {
  // Exact normals: vertex 0 of the icosphere sits at (-1, t, 0) / |.|, t the golden ratio.
  const std::string mesh = test::write_temp("ico.obj", obj_text(make_icosphere(1)));
  const std::string good = "# two good lines before the bad one\nv:1 1,0,0 0.5\n\nv:2 angle:10\n";  // lines 1-4
  const std::vector<std::pair<std::string, std::string>> lines{
      {"x:1 1,0,0 1", "seed 'x:1': expected v:IDX, f:FACE:B0,B1,B2, e:V0,V1:T or p:X,Y,Z"},
      {"v:99999 1,0,0 1", "seed 'v:99999': vertex 99999 out of range (the mesh has 42 vertices)"},
      {"f:0:0.5,0.5,0.5 1,0,0 1", "seed 'f:0:0.5,0.5,0.5': barycentric coordinates must sum to 1"},
      {"v:1 a,b,c 1", "direction 'a,b,c': expected X,Y,Z (three finite numbers) or angle:DEG"},
      {"v:1 1,0 1", "direction '1,0': expected X,Y,Z"},
      {"v:1 1,0,0,0 1", "direction '1,0,0,0': expected X,Y,Z"},
      {"v:1 nan,0,0 1", "direction 'nan,0,0': expected X,Y,Z"},
      {"v:1 1,inf,0 1", "direction '1,inf,0': expected X,Y,Z"},
      {"v:1 0,0,0 1", "direction '0,0,0': the direction is zero"},
      {"v:1 -0,0,-0", "direction '-0,0,-0': the direction is zero"},
      {"v:1 angle:abc 1", "direction 'angle:abc': expected angle:DEG, DEG a finite number of degrees"},
      {"v:1 angle:nan 1", "direction 'angle:nan': expected angle:DEG"},
      {"v:1 angle: 1", "direction 'angle:': expected angle:DEG"},
      {"v:0 -1,1.6180339887498949,0 1", "seed 'v:0': the direction is parallel to the surface normal there"},
      {"v:1 1,0,0 0", "length '0': expected a positive finite number"},
      {"v:1 1,0,0 -2", "length '-2': expected a positive finite number"},
      {"v:1 1,0,0 abc", "length 'abc': expected a positive finite number"},
      {"v:1 1,0,0 nan", "length 'nan': expected a positive finite number"},
      {"v:1 1,0,0 inf", "length 'inf': expected a positive finite number"},
      {"v:1 1,0,0 1h", "length '1h': expected a positive finite number"},
      {"v:1 1,0,0 1e300", "length 1e+300 needs"},
      {"v:1", "no DIRECTION after the seed (expected SEED DIRECTION [LENGTH])"},
      {"v:1 1,0,0 1 2", "4 fields, expected SEED DIRECTION [LENGTH]"},
  };
  for (const auto& [line, needle] : lines) {
    const std::string jobs = test::write_temp("jobs.txt", good + line + "\n");
    const std::string dir = test::temp_dir();
    for (const char* output : {" --out DIR/p.json --summary DIR/s.csv", " --format npy --out DIR/arrays"}) {
      std::string args = "trace " + mesh + " --normals file --jobs " + jobs + " --length 1" + output;
      for (std::size_t at; (at = args.find("DIR")) != std::string::npos;) args.replace(at, 3, dir);
      check_cli(args, 1, jobs + ": line 5: " + needle);
      CHECK_MESSAGE(folder_is_empty(dir), line);
    }
  }
  // A line without LENGTH needs --length; with every line's own LENGTH, --length may be left out.
  const std::string jobs = test::write_temp("jobs.txt", "v:1 1,0,0 0.5\nv:2 angle:10\n");
  check_cli_out("trace " + mesh + " --jobs " + jobs, 1, jobs + ": line 2: no LENGTH, and no --length to default to");
  CHECK(run_geotrace("trace " + mesh + " --jobs " + test::write_temp("own.txt", "v:1 1,0,0 0.5\n")).exit_code == 0);
  check_cli_out("trace " + mesh + " --jobs " + jobs + " --length 0", 1, "--length must be a positive finite number");
  // The file itself.
  check_cli_out("trace " + mesh + " --jobs /nonexistent/jobs.txt --length 1", 1, "/nonexistent/jobs.txt: cannot read the jobs file");
  const std::string folder = test::temp_dir();
  check_cli_out("trace " + mesh + " --jobs " + folder + " --length 1", 1, folder + ": is a directory, not a jobs file");
  const std::string empty = test::write_temp("empty.txt", "# only a comment\n\n   \n");
  check_cli_out("trace " + mesh + " --jobs " + empty + " --length 1", 1, empty + ": no jobs in the file");
  check_cli_out("trace " + mesh + " --jobs " + test::write_temp("none.txt", "") + " --length 1", 1, "no jobs in the file");
}

TEST_CASE("bad input: --jobs with seed or direction options is a usage error (exit 2)") {
  const std::string jobs = test::write_temp("jobs.txt", "v:1 1,0,0\n");
  const std::string seeds = test::write_temp("seeds.txt", "v:1\n");
  for (const std::string& other : std::vector<std::string>{"--seed v:1", "--seeds " + seeds, "--random-seeds 2",
                                                            "--dir 1,0,0", "--angle 30", "--directions 4"}) {
    CAPTURE(other);
    check_cli_out("trace icosphere:1 --jobs " + jobs + " --length 1 " + other, 2, "excludes");
  }
  // --length stays required without --jobs, as the parser required it before.
  check_cli_out("trace icosphere:1 --seed v:1 --dir 1,0,0", 2, "--length is required");
}
