// The typed library API of <geotrace/geotrace.h>: seeds built from ids and points, options
// valid as constructed, the read-only Model, the version, and meshes generated from a spec.
#include <doctest/doctest.h>

#include <cmath>
#include <type_traits>

#include "geotrace/geotrace.h"
#include "geotrace/mesh/generated.h"
#include "geotrace/mesh/generators.h"
#include "support.h"

using namespace geotrace;

namespace {

Model exact(TriangleSoup soup) { return make_model(std::move(soup), {.normals = NormalSource::file}); }

}  // namespace

// Read-only after construction: no copies, no default construction, no mutable access.
static_assert(!std::is_copy_constructible_v<Model> && !std::is_default_constructible_v<Model>);
static_assert(std::is_nothrow_move_constructible_v<Model>);
static_assert(std::is_same_v<decltype(std::declval<const Model&>().mesh()), const HalfedgeMesh&>);
static_assert(GEOTRACE_VERSION_MAJOR >= 0 && GEOTRACE_VERSION_MINOR >= 0 && GEOTRACE_VERSION_PATCH >= 0);

TEST_CASE("api: typed seeds are the points the seed strings resolve to") {
  const Model m = exact(make_icosphere(2));
  for (std::uint32_t v : {0u, 17u, 161u}) {
    const SurfacePoint p = vertex_point(m, v);
    const SurfacePoint q = resolve_seed(m, parse_seed("v:" + std::to_string(v)));
    CHECK(p == q);
    CHECK(norm(m.mesh().position(p) - m.mesh().position(Vertex{v})) == 0.0);
  }
  const auto& c = m.mesh().corners(Face{5});
  const SurfacePoint e = edge_point(m, c[0].idx(), c[1].idx(), 0.25);
  const Vec3 expected = 0.75 * m.mesh().position(c[0]) + 0.25 * m.mesh().position(c[1]);
  CHECK(norm(m.mesh().position(e) - expected) < 1e-15);
  const SurfacePoint f = face_point(m, 5, {0.2, 0.3, 0.5});
  CHECK(f.face == Face{5});
  CHECK(f.bary[2] == 0.5);
  // A tiny negative is clamped and the sum renormalised, as for f: seeds.
  const SurfacePoint g = face_point(m, 5, {-1e-12, 0.5, 0.5 + 1e-12});
  CHECK(g.bary[0] == 0.0);
  CHECK(g.bary[0] + g.bary[1] + g.bary[2] == doctest::Approx(1.0).epsilon(1e-15));
  const std::optional<SurfacePoint> near = closest_point(m, Vec3{0.0, 0.0, 2.0});
  REQUIRE(near);
  CHECK(norm(m.mesh().position(*near) - Vec3{0.0, 0.0, 1.0}) < 0.03);  // the flat mesh lies inside the sphere
}

TEST_CASE("api: typed seeds reject bad ids, parameters and barycentrics with InputError") {
  const Model m = exact(make_icosphere(1));
  CHECK_THROWS_WITH_AS(vertex_point(m, 42), "vertex 42 out of range (the mesh has 42 vertices)", InputError);
  CHECK_THROWS_WITH_AS(face_point(m, 80, {1, 0, 0}), "face 80 out of range (the mesh has 80 faces)", InputError);
  CHECK_THROWS_WITH_AS(face_point(m, 0, {0.5, 0.6, 0}), "barycentric coordinates must sum to 1", InputError);
  CHECK_THROWS_WITH_AS(face_point(m, 0, {-0.1, 0.6, 0.5}), "barycentric coordinates must not be negative", InputError);
  CHECK_THROWS_WITH_AS(face_point(m, 0, {std::nan(""), 0.5, 0.5}), "barycentric coordinates must be finite", InputError);
  const auto& c = m.mesh().corners(Face{0});
  CHECK_THROWS_WITH_AS(edge_point(m, c[0].idx(), c[1].idx(), 1.5), "edge parameter must lie in [0, 1]", InputError);
  CHECK_THROWS_WITH_AS(edge_point(m, c[0].idx(), c[1].idx(), std::nan("")), "edge parameter must lie in [0, 1]",
                       InputError);
  CHECK_THROWS_AS(edge_point(m, c[0].idx(), c[0].idx(), 0.5), InputError);  // no edge from a vertex to itself
  CHECK_THROWS_WITH_AS(closest_point(m, Vec3{std::nan(""), 0, 0}), "point coordinates must be finite", InputError);
  CHECK_THROWS_WITH_AS(closest_point(m, Vec3{1e19, 0, 0}), "point out of range (coordinates beyond 1e18)", InputError);
  // A vertex no face uses.
  TriangleSoup soup = make_icosphere(1);
  soup.positions.push_back({5, 5, 5});
  const Model lonely = exact(std::move(soup));
  CHECK_THROWS_WITH_AS(vertex_point(lonely, 42), "vertex 42 is not used by any face", InputError);
}

TEST_CASE("api: TraceOptions with only length set takes the automatic step at 1e-4 h, and fixed steps of h/16 on request") {
  const Model m = exact(make_icosphere(3));
  TraceOptions options;
  options.length = 0.5;
  CHECK(options.control == StepControl::automatic);
  CHECK(options.tolerance.length(m.mean_edge_length()) == 1e-4 * m.mean_edge_length());
  const SurfacePoint seed = vertex_point(m, 0);
  const Vec3 direction = direction_at_angle(m, seed, 0.0);
  const GeodesicPath path = trace(m, Method::png1, seed, direction, options);
  CHECK(path.termination == Termination::length);
  // The same as asking for the automatic step at the default tolerance by name: identical points.
  const GeodesicPath named = trace(m, Method::png1, seed, direction,
                                   {.length = 0.5, .control = StepControl::automatic, .tolerance = Length::relative(1e-4)});
  REQUIRE(named.points.size() == path.points.size());
  for (std::size_t i = 0; i < path.points.size(); ++i) CHECK(named.points[i].xyz == path.points[i].xyz);
  // Fixed steps: the step's default is h/16, and an absolute h/16 traces the same points.
  TraceOptions fixed = options;
  fixed.control = StepControl::fixed;
  CHECK(fixed.step.length(m.mean_edge_length()) == m.mean_edge_length() / 16);
  const GeodesicPath sixteenths = trace(m, Method::png1, seed, direction, fixed);
  CHECK(sixteenths.steps == std::size_t(std::ceil(0.5 / (m.mean_edge_length() / 16))));
  TraceOptions absolute = fixed;
  absolute.step = Step::absolute(m.mean_edge_length() / 16);
  const GeodesicPath same = trace(m, Method::png1, seed, direction, absolute);
  REQUIRE(same.points.size() == sixteenths.points.size());
  for (std::size_t i = 0; i < sixteenths.points.size(); ++i) CHECK(same.points[i].xyz == sixteenths.points[i].xyz);
  CHECK(Step::relative(0.5).length(0.2) == 0.1);
  CHECK(Step::absolute(0.5).length(0.2) == 0.5);
}

TEST_CASE("api: generated meshes from a spec, with defaults and checked parameters") {
  const auto ico = generate_mesh("icosphere:2");
  REQUIRE(ico);
  CHECK(ico->positions.size() == 162);
  CHECK(ico->source == "icosphere:2");
  CHECK(generate_mesh("icosphere")->positions.size() == 642);  // default level 3
  CHECK(generate_mesh("torus")->triangles.size() == 2 * 48 * 24);
  CHECK(generate_mesh("torus:10,8")->triangles.size() == 160);
  CHECK(generate_mesh("rp2")->triangles.size() == 10);
  CHECK_FALSE(generate_mesh("mesh.obj"));
  CHECK_FALSE(generate_mesh("tor:3"));
  CHECK_THROWS_WITH_AS(generate_mesh("torus:10,x"), "generated mesh 'torus:10,x': NV 'x' is not a number", InputError);
  CHECK_THROWS_WITH_AS(generate_mesh("icosphere:9"), "generated mesh 'icosphere:9': LEVEL must be in [0, 8], got '9'",
                       InputError);
  CHECK_THROWS_WITH_AS(generate_mesh("disc:2.5"), "generated mesh 'disc:2.5': RINGS must be an integer, got '2.5'",
                       InputError);
  CHECK_THROWS_WITH_AS(generate_mesh("moebius:40,0"), "generated mesh 'moebius:40,0': W must be in (0, 0.9], got '0'",
                       InputError);
  CHECK_THROWS_WITH_AS(generate_mesh("rp2:1"), "generated mesh 'rp2:1': rp2 takes 0 parameters, got 1", InputError);

  // load_model reads them like files; a Moebius strip comes out non-orientable with a boundary.
  const Model moebius = load_model("moebius:40,0.3");
  CHECK(moebius.path() == "moebius:40,0.3");
  CHECK(moebius.mesh().face_count() == 80);
  const Model torus = load_model("torus:24,12,1,0.4");
  CHECK(torus.file_has_normals());  // the exact normals of the sampled torus
  // The program too, and a bad spec is a one-line error with exit code 1.
  const test::CommandResult info = test::run_geotrace("info klein:30,12 --json");
  CHECK(info.exit_code == 0);
  CHECK(info.out.find("\"orientable\": false") != std::string::npos);
  test::check_error_run("info torus:0", 1, "NU must be in [3, 10000], got '0'");
}
