// The PNG1 tracer against the smooth surfaces' true geodesics, and its robustness.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "geotrace/engine/check.h"
#include "geotrace/engine/seed.h"
#include "geotrace/engine/trace.h"
#include "geotrace/mesh/errors.h"
#include "geotrace/mesh/generators.h"
#include "geotrace/mesh/stats.h"
#include "geotrace/testing/reference_geodesic.h"
#include "support.h"

using namespace geotrace;

namespace {

Model exact(TriangleSoup soup) { return make_model(std::move(soup), {.normals = NormalSource::file}); }

double mean_edge(const Model& m) { return compute_stats(m.mesh()).mean_edge_length; }

struct Deviation {
  double mean = 0.0, max = 0.0, end = 0.0;  // of M-hat points; end: distance at the last point
  double flat_mean = 0.0;                   // of the flat points on M
  std::size_t paths = 0, not_length = 0, steps = 0;
};

// Seeds (every `every`-th vertex) with `dirs` directions each, and their reference geodesics.
struct Workload {
  std::vector<SurfacePoint> starts;
  std::vector<Vec3> dirs;
  std::vector<std::vector<Vec3>> refs;
  double length = 0.0;
};

Workload workload(const Model& m, const test::ImplicitSurface& surface, double length, int every, int dirs) {
  Workload w;
  w.length = length;
  for (std::size_t v = 0; v < m.mesh().vertex_count(); v += every) {
    const SurfacePoint p = vertex_point(m, std::uint32_t(v));
    for (int k = 0; k < dirs; ++k) {
      const Vec3 dir = direction_at_angle(m, p, 360.0 * k / dirs + 7.0);
      w.starts.push_back(p);
      w.dirs.push_back(dir);
      w.refs.push_back(test::reference_geodesic(surface, m.mesh().position(Vertex{std::uint32_t(v)}), dir, length * 1.1));
    }
  }
  return w;
}

// Distance of the traced points from the reference geodesics (each point compared near its
// arc length along the traced curve).
Deviation deviation(const Model& m, const Workload& w, TraceOptions options, Method method = Method::png1) {
  Deviation d;
  std::size_t n = 0;
  options.length = w.length;
  for (std::size_t i = 0; i < w.starts.size(); ++i) {
    const GeodesicPath path = trace(m, method, w.starts[i], w.dirs[i], options);
    ++d.paths;
    d.steps += path.steps;
    d.not_length += path.termination != Termination::length;
    // Step points only (inserted crossings are not points of the traced curve); the arc length
    // runs along the traced curve: on M-hat for png1, on M for flat methods.
    double arc = 0.0;
    const PathPoint* previous = nullptr;
    for (const PathPoint& q : path.points) {
      if (q.crossing) continue;
      const Vec3 x = method == Method::png1 ? q.surface_xyz : q.xyz;
      if (previous) arc += norm(x - (method == Method::png1 ? previous->surface_xyz : previous->xyz));
      previous = &q;
      const double e = test::distance_to_reference(w.refs[i], 1e-4, x, arc);
      d.mean += e;
      d.max = std::max(d.max, e);
      d.flat_mean += test::distance_to_reference(w.refs[i], 1e-4, q.xyz, arc);
      ++n;
    }
    d.end += test::distance_to_reference(w.refs[i], 1e-4, method == Method::png1 ? previous->surface_xyz : previous->xyz, arc);
  }
  d.mean /= double(n);
  d.flat_mean /= double(n);
  d.end /= double(d.paths);
  return d;
}

Deviation deviation(const Model& m, const Workload& w, double step, Method method = Method::png1, bool adaptive = false) {
  return deviation(m, w, {.step = Step::absolute(step), .control = StepControl::fixed, .adaptive = adaptive}, method);
}

// The automatic step at `tolerance` (a multiple of h).
TraceOptions automatic(double tolerance) {
  return {.control = StepControl::automatic, .tolerance = Length::relative(tolerance)};
}

}  // namespace

TEST_CASE("on the 642-vertex unit sphere PNG1 paths stay on the great circle to the surface's own accuracy") {
  const Model m = exact(make_icosphere(3));
  const double h = mean_edge(m);
  const Workload w = workload(m, test::unit_sphere(), std::sqrt(3.0), 16, 6);
  for (double div : {2.0, 4.0, 8.0, 16.0}) {
    const Deviation d = deviation(m, w, h / div);
    MESSAGE("sphere, step h/" << div << ": mean " << d.mean << ", max " << d.max << ", end " << d.end << ", flat mean "
                              << d.flat_mean << " over " << d.paths << " paths");
    // Measured: mean 2.04e-5 (h/2) .. 1.72e-5 (h/16), max 1.9e-4 .. 1.1e-4, end 3.1e-5, flat mean
    // 2.3e-3 .. 2.7e-3 (the flat mesh's own distance from the sphere). M-hat itself is up to 1.7e-5
    // off the sphere, so these are at the surface's accuracy. Bounds: measured + ~25%.
    CHECK(d.not_length == 0);
    CHECK(d.mean < 2.6e-5);
    CHECK(d.max < 2.5e-4);
    CHECK(d.end < 4e-5);
    CHECK(d.flat_mean < 3.5e-3);
  }
}

TEST_CASE("the adaptive step (seed paper 6.3) keeps the accuracy of small fixed steps") {
  const Model m = exact(make_icosphere(3));
  const double h = mean_edge(m);
  const Workload w = workload(m, test::unit_sphere(), std::sqrt(3.0), 32, 6);
  const Deviation fixed = deviation(m, w, h / 16), adaptive = deviation(m, w, h / 2, Method::png1, true);
  MESSAGE("sphere: fixed h/16 mean " << fixed.mean << " in " << fixed.steps << " steps; adaptive from h/2 mean "
                                     << adaptive.mean << " in " << adaptive.steps << " steps");
  CHECK(adaptive.not_length == 0);
  // Measured: 1.72e-5 in 7,686 steps against 1.74e-5 in 23,184 steps at h/16.
  CHECK(adaptive.mean < 1.5 * fixed.mean);
  CHECK(adaptive.steps * 2 < fixed.steps);
}

TEST_CASE("on a fixed mesh the M-hat path converges as the step shrinks") {
  for (int surface = 0; surface < 2; ++surface) {
    const Model m = surface == 0 ? exact(make_icosphere(2)) : exact(make_torus(30, 10, 3.0, 1.0));
    const double h = mean_edge(m);
    std::vector<double> errors(3, 0.0);
    for (std::size_t v = 0; v < m.mesh().vertex_count(); v += 9) {
      const SurfacePoint p = vertex_point(m, std::uint32_t(v));
      const Vec3 dir = direction_at_angle(m, p, 33.0);
      const double length = 2.0;
      const GeodesicPath ref = trace(m, Method::png1, p, dir, {.length = length, .step = Step::absolute(h / 128), .control = StepControl::fixed});
      for (int i = 0; i < 3; ++i) {
        const GeodesicPath path = trace(m, Method::png1, p, dir, {.length = length, .step = Step::absolute(h / (2 << i)), .control = StepControl::fixed});
        errors[i] = std::max(errors[i], norm(path.points.back().surface_xyz - ref.points.back().surface_xyz));
      }
    }
    const std::string name = surface == 0 ? "sphere 162 V" : "torus 300 V";
    MESSAGE(name << ": end point error at h/2, h/4, h/8: " << errors[0] << ", " << errors[1] << ", " << errors[2]
                 << "  orders " << std::log2(errors[0] / errors[1]) << ", " << std::log2(errors[1] / errors[2]));
    // Measured on the sphere 8.8e-5, 1.0e-5, 2.1e-6 (orders 3.1, 2.2): each step ends at arc
    // length delta (chord shortened by k_n^2 delta^2 / 24); with a plain chord of delta every point
    // runs ahead, 1.8e-3, 4.6e-4, 1.2e-4 (second order). On the coarse torus the curvature jumps
    // across patch edges (G1, not C2) dominate: 1.08e-2, 3.7e-3, 1.5e-3 (orders 1.55, 1.26;
    // 1.38e-2 at h/2 with plain chords).
    const double min_order = surface == 0 ? 2.0 : 1.2;
    CHECK(std::log2(errors[0] / errors[1]) > min_order);
    CHECK(std::log2(errors[1] / errors[2]) > min_order);
    CHECK(errors[0] < (surface == 0 ? 2e-4 : 1.25e-2));
  }
}

TEST_CASE("as the mesh is refined the PNG1 geodesic converges to the smooth one") {
  // Measured mean distance of the M-hat points from the true geodesic at step h/8 (flat points):
  //   sphere 162/642/2562 V        2.1e-4, 1.5e-5, 1.2e-6   (1.1e-2, 2.7e-3, 6.7e-4)
  //   ellipsoid 10/20/40 grid      3.8e-3, 3.0e-4, 2.7e-5   (5.9e-2, 1.5e-2, 3.6e-3)
  //   torus 20x10/40x20/80x40      5.3e-3, 7.7e-4, 1.4e-4   (3.8e-2, 1.0e-2, 3.1e-3)
  //   hyperboloid 8x16 .. 32x64    9.1e-4, 9.4e-5, 8.2e-6   (2.2e-2, 5.6e-3, 1.4e-3)
  // i.e. order ~3.7 on sphere and ellipsoid, ~2.6 on the torus; the flat points converge at 2.
  auto check_refinement = [](const std::string& name, const std::vector<Deviation>& d, double min_factor) {
    for (std::size_t i = 0; i + 1 < d.size(); ++i) {
      MESSAGE(name << " level " << i << " -> " << i + 1 << ": mean " << d[i].mean << " -> " << d[i + 1].mean << ", flat "
                   << d[i].flat_mean << " -> " << d[i + 1].flat_mean);
      CHECK(d[i].mean / d[i + 1].mean > min_factor);
      CHECK(d[i].flat_mean / d[i + 1].flat_mean > 3.0);
      CHECK(d[i + 1].not_length == 0);
    }
  };
  std::vector<Deviation> sphere, ellipsoid, torus;
  for (int level = 2; level <= 4; ++level) {
    const Model m = exact(make_icosphere(level));
    sphere.push_back(deviation(m, workload(m, test::unit_sphere(), std::sqrt(3.0), 8 << (2 * (level - 2)), 4), mean_edge(m) / 8));
  }
  for (int n : {10, 20, 40}) {
    const Model m = exact(make_ellipsoid(n, n, 2, 2, 3));
    ellipsoid.push_back(deviation(m, workload(m, test::ellipsoid(2, 2, 3), 3.0, n * n / 16, 4), mean_edge(m) / 8));
  }
  for (int n : {10, 20, 40}) {
    const Model m = exact(make_torus(2 * n, n, 3, 1));
    torus.push_back(deviation(m, workload(m, test::torus(3, 1), 4.0, n * n / 8, 4), mean_edge(m) / 8));
  }
  // The open hyperboloid (2 cos v sqrt(1+u^2), 2 sin v sqrt(1+u^2), 4u): paths may end on its
  // boundary; the traced part is compared all the same.
  std::vector<Deviation> hyperboloid;
  for (int n : {8, 16, 32}) {
    const Model m = exact(make_hyperboloid(n, 2 * n, 2.0, 4.0));
    hyperboloid.push_back(deviation(m, workload(m, test::hyperboloid(2.0, 4.0), 3.0, n * n / 8, 4), mean_edge(m) / 8));
    hyperboloid.back().not_length = 0;
  }
  check_refinement("hyperboloid", hyperboloid, 4.0);
  check_refinement("sphere", sphere, 8.0);
  check_refinement("ellipsoid", ellipsoid, 8.0);
  check_refinement("torus", torus, 4.0);
}

namespace {

// Traces `request` and checks the path against the contract (engine/check.h, with every check
// on: degenerate endings are for degenerate input only, and on every mesh here, wild file normals
// included, each step is found or walked). Returns the number of kinds of violation, each
// reported.
std::size_t trace_and_check(const Model& m, const PathRequest& request, double diameter, GeodesicPath* traced = nullptr) {
  const GeodesicPath path = trace(m, request.method, request.start, request.direction, request.options);
  const PathCheck check = check_path(m, path, {.request = request, .diameter = diameter});
  if (!check.ok())
    MESSAGE("invalid path: " << check.summary() << " (" << std::string(to_string(path.termination)) << ", "
                             << path.points.size() << " points)");
  if (traced) *traced = path;
  return check.violations.size();
}

// Random seeds on vertices, edges and faces, random directions, lengths up to `max_lengths`
// times the bounding-box diagonal, fixed steps of step_in_h h (0: the automatic step at the
// default tolerance); returns the number of invalid paths.
std::size_t random_traces(const Model& m, int count, double max_lengths, double step_in_h, unsigned rng_seed,
                          std::size_t* boundary = nullptr, std::size_t* fallback_steps = nullptr) {
  std::mt19937 rng(rng_seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const MeshStats s = compute_stats(m.mesh());
  const double diag = norm(s.bbox_max - s.bbox_min);
  std::size_t invalid = 0;
  for (int i = 0; i < count; ++i) {
    SurfacePoint p;
    const Face f{std::uint32_t(rng() % m.mesh().face_count())};
    const int kind = i % 3;
    if (kind == 0) {
      p = SurfacePoint{f, {0, 0, 0}};
      p.bary[rng() % 3] = 1.0;
    } else {
      double a = u(rng), b = kind == 1 ? 1 - a : u(rng);
      if (a + b > 1) a = 1 - a, b = 1 - b;
      p = SurfacePoint{f, {1 - a - b, a, b}};
    }
    const double length = diag * max_lengths * (0.05 + u(rng));
    TraceOptions options{.length = length, .step = Step::absolute(step_in_h * s.mean_edge_length), .control = StepControl::fixed};
    if (step_in_h == 0.0) options = {.length = length, .control = StepControl::automatic};
    const PathRequest request{Method::png1, p, direction_at_angle(m, p, 360 * u(rng)), options};
    GeodesicPath path;
    invalid += trace_and_check(m, request, diag, &path) > 0;
    if (boundary) *boundary += path.termination == Termination::boundary;
    if (fallback_steps) *fallback_steps += path.fallback_steps;
  }
  return invalid;
}

}  // namespace

TEST_CASE("Moebius strips and Klein bottles: long paths in all directions stay valid") {
  const Model strip = make_model(make_moebius(40, 0.3));
  std::size_t boundary = 0;
  CHECK(random_traces(strip, 60, 5.0, 0.25, 1, &boundary) == 0);
  CHECK(boundary > 0);
  // The bundled quad strip, and 80 columns of 3 rows in place of the shared moebius_big.ply (GPL,
  // not bundled).
  CHECK(random_traces(load_model(test::test_mesh("moebius.obj")), 60, 5.0, 0.25, 2) == 0);
  CHECK(random_traces(make_model(make_moebius(80, 0.6, 3)), 60, 5.0, 0.25, 2) == 0);
  const Model klein = make_model(make_klein_bottle(60, 24));
  CHECK(random_traces(klein, 60, 3.0, 0.25, 3) == 0);
  // The automatic step's events cross twisted edges (and the strip's boundary) as well.
  std::size_t automatic_boundary = 0;
  CHECK(random_traces(strip, 60, 5.0, 0.0, 1, &automatic_boundary) == 0);
  CHECK(automatic_boundary > 0);
  CHECK(random_traces(klein, 60, 3.0, 0.0, 3) == 0);
}

TEST_CASE("every real mesh: random seeds on vertices, edges and faces, all directions, all paths valid") {
  if (test::skip_without_shared_meshes()) return;
  for (const char* file : {"bunny.obj", "stanford-bunny.obj", "spot_triangulated.obj", "spot_low_resolution.obj", "bob_tri.obj",
                           "bob_small.ply", "armadillo.obj", "fandisk.obj", "teapot.obj", "elephant.obj", "wingnut.obj",
                           "hand_lowres.obj", "demosthenes-low-res.obj", "plane_holes.obj", "nefertiti-lowres.obj",
                           "moebius.obj", "moebius.ply", "moebius_big.ply", "torus.obj", "sphere.obj"}) {
    const std::string name = file;
    CAPTURE(name);
    const Model m = load_model(test::shared_mesh(file), {.split_nonmanifold = true});
    CHECK(random_traces(m, 24, 2.0, 0.5, 7) == 0);
    CHECK(random_traces(m, 24, 2.0, 0.0, 8) == 0);
  }
}

namespace {

// A path that ended degenerate, or took a detour on M, before the walk fallback and the checks on
// the section's branch (bench_robust's failing cases of 2026-12-12; see bench/README.md).
struct WalkCase {
  std::string mesh;  // a path
  const char* seed;
  double angle, length, step;
  bool adaptive;
  std::size_t max_fallbacks = 5;
};

// Each case traces validly within its fallback budget. The cases were found over the Voronoi
// normals that `auto` gave these files then; over the fitted normals it gives now they trace
// validly too, with a few more walks on wingnut's thin wing (its two-ring reaches across the wing).
void check_walk_cases(const std::vector<WalkCase>& cases) {
  for (const WalkCase& c : cases) {
    CAPTURE(c.mesh);
    CAPTURE(std::string(c.seed));
    for (const NormalSource normals : {NormalSource::voronoi, NormalSource::automatic}) {
      const Model m = load_model(c.mesh, {.normals = normals, .split_nonmanifold = true});
      const SurfacePoint p = resolve_seed(m, parse_seed(c.seed));
      const PathRequest request{Method::png1, p, direction_at_angle(m, p, c.angle),
                                {.length = c.length, .step = Step::absolute(c.step), .control = StepControl::fixed, .adaptive = c.adaptive, .max_steps = 1000}};
      const MeshStats st = compute_stats(m.mesh());
      GeodesicPath path;
      CHECK(trace_and_check(m, request, norm(st.bbox_max - st.bbox_min), &path) == 0);
      CHECK(path.fallback_steps <= (normals == NormalSource::voronoi ? c.max_fallbacks : c.max_fallbacks + 5));
    }
  }
}

}  // namespace

TEST_CASE("the walk fallback: never on regular surfaces, and it carries paths through wild file normals") {
  // Regular surfaces: exact normals on the sphere and torus, Voronoi normals on spot; steps from
  // h/64 to 2h. Every step is a section (fallback_steps counts the others).
  for (const double step : {1.0 / 64, 0.25, 1.0, 2.0}) {
    CAPTURE(step);
    std::size_t walks = 0;
    CHECK(random_traces(exact(make_icosphere(3)), 30, 3.0, step, 11, nullptr, &walks) == 0);
    CHECK(random_traces(exact(make_torus(30, 20, 3.0, 1.0)), 30, 3.0, step, 12, nullptr, &walks) == 0);
    CHECK(random_traces(load_model(test::bundled_mesh("spot_low_resolution.obj")), 30, 3.0, step, 13, nullptr, &walks) == 0);
    CHECK(walks == 0);
  }
  const std::string wingnut = test::test_mesh("wingnut.obj");
  check_walk_cases({
      // hops to and fro across an edge of a patch over wild normals (wingnut's file normals)
      {wingnut, "e:711,2761:0.15582808509502799", 57.392643725448671, 85.423104004300342, 0.016175148258263654, false},
      // a step longer than a thin wing is thick: the chord met on the far side, then back. The path
      // is chaotic there (a change of the last bits of the patch kernel moves it): over 30 angles
      // 1e-9 degrees apart it takes 1-6 fallback steps (mean 3.2) with the kernel of 2026-12-17
      // morning and 0-7 (mean 2.7) with the chart-coordinate kernel; at this angle 1 and 6.
      {wingnut, "f:5740:0.11764030427224614,0.32843037431824451,0.55392932140950935", 67.864683992762423, 50.213597199417585,
       0.15645798930896462, false, 8},
      // a vertex seed whose wedges do not cover the direction
      {wingnut, "v:551", 254.65457531661562, 27.550839064214269, 0.21197686350917866, false},
      // Newton's iterates wandering round a vertex: the chain of faces left the line on M
      {test::bundled_mesh("spot_low_resolution.obj"), "v:722", 256.2624739804325, 26.299637001294496, 0.13048743862562356, true},
  });
  // Steps of 1.7h on the Klein bottle's tight neck: Newton met the plane on the tube's far side
  // (a solution more than delta / 2 from the predicted point is refused and the step halved).
  const Model klein = make_model(make_klein_bottle(60, 24));
  const SurfacePoint p{Face{1287}, {0.40615015281412659, 0.031268959400270635, 0.56258088778560278}};
  const PathRequest request{
      Method::png1, p, {-0.76594482303974087, 0.59213240803914502, 0.25041513414405209},
      {.length = 10.64992625984139, .step = Step::absolute(0.7082618296308969), .control = StepControl::fixed, .projection = Projection::parametric}};
  const MeshStats st = compute_stats(klein.mesh());
  GeodesicPath path;
  CHECK(trace_and_check(klein, request, norm(st.bbox_max - st.bbox_min), &path) == 0);
  CHECK(path.fallback_steps == 0);
}

TEST_CASE("a path reaching the boundary stops exactly on a boundary edge") {
  const Model band = exact(make_hyperboloid(8, 16, 2.0, 4.0));
  std::size_t boundary = 0;
  CHECK(random_traces(band, 60, 3.0, 0.25, 5, &boundary) == 0);
  CHECK(boundary > 30);
  const Model hand = load_model(test::test_mesh("hand_lowres.obj"));
  CHECK(random_traces(hand, 30, 3.0, 0.25, 6) == 0);
}

TEST_CASE("a long fixed step that meets a boundary loop the geodesic passes by does not end the path there") {
  if (test::skip_without_shared_meshes()) return;
  // bench_robust's teapot detours (issue 23): steps of about 1.6 h whose first or later section
  // met a boundary loop and ended the path there, the polyline on M running 2.4-9 times the M-hat
  // length through vertex fans to reach it. With v:217's step the path ended after 0.286; now it
  // runs 0.71 before it reaches the boundary. (Where it does depends on the step: these
  // geodesics graze the boundary loops, and at an eighth of the step v:217's runs 1.0.)
  struct Case {
    const char* seed;
    double angle, length, step;
  };
  const Case cases[] = {
      {"v:217", 195.50414340781708, 25.828224729470705, 0.30755448427032173},
      {"v:3629", 188.28212261896454, 59.992011466051331, 0.29811434441835122},
      {"f:3881:0.44219546622839956,0.05484560276410344,0.502958931007497", 112.84856886734391, 19.396572142078892,
       0.31174468662736238},
  };
  const Model m = load_model(test::shared_mesh("teapot.obj"), {.split_nonmanifold = true});
  const MeshStats st = compute_stats(m.mesh());
  for (const Case& c : cases) {
    CAPTURE(std::string(c.seed));
    const SurfacePoint p = resolve_seed(m, parse_seed(c.seed));
    const PathRequest request{Method::png1, p, direction_at_angle(m, p, c.angle),
                              {.length = c.length, .step = Step::absolute(c.step), .control = StepControl::fixed, .max_steps = 1000}};
    GeodesicPath path;
    CHECK(trace_and_check(m, request, norm(st.bbox_max - st.bbox_min), &path) == 0);  // detour included
    CHECK(path.termination == Termination::boundary);
    // The polyline on M follows the M-hat curve (the check's bound is 1.2 x + 2 h).
    CHECK(path.length_mesh < 1.05 * path.length_surface);
  }
}

namespace {

// A path with the automatic step at `tolerance` (a multiple of h) that took a detour over folded
// normals before the normal repair.
struct DetourCase {
  std::string mesh;  // a path
  const char* seed;
  double angle, length, tolerance;
};

// Each case traces validly with the normals repaired and as they were; repaired, its polyline on M
// stays within 2 % + h/2 of its M-hat length. Over the normals as they were the bound tells a
// folded surface's path apart where `folded_seed` is its seed.
void check_detour_cases(const std::vector<DetourCase>& cases, const std::string& folded_seed = "") {
  for (const DetourCase& c : cases) {
    CAPTURE(std::string(c.seed));
    for (const bool repair : {true, false}) {
      CAPTURE(repair);
      const Model m = load_model(c.mesh, {.split_nonmanifold = true, .repair_normals = repair});
      const MeshStats st = compute_stats(m.mesh());
      const SurfacePoint p = resolve_seed(m, parse_seed(c.seed));
      const PathRequest request{Method::png1, p, direction_at_angle(m, p, c.angle),
                                {.length = c.length, .control = StepControl::automatic, .tolerance = Length::relative(c.tolerance),
                                 .max_steps = 1000}};
      GeodesicPath path;
      const std::size_t broken = trace_and_check(m, request, norm(st.bbox_max - st.bbox_min), &path);
      const double ratio = path.length_mesh / (1.02 * path.length_surface + 0.5 * m.mean_edge_length());
      MESSAGE(std::filesystem::path(c.mesh).filename().string() << " " << std::string(c.seed) << std::string(repair ? " repaired" : " as they were")
                     << ": M " << path.length_mesh << " for M-hat " << path.length_surface);
      CHECK(broken == 0);  // detour included
      if (repair)
        CHECK(ratio < 1.0);
      else if (c.seed == folded_seed)
        CHECK(ratio > 1.0);
    }
  }
}

}  // namespace

TEST_CASE("paths that took detours over folded normals follow M-hat once the normals are repaired") {
  // bench_robust's automatic-step detours before the normal repair (issue 23; 2026-12-22, at
  // ~1e-9 h): on wingnut's folded M-hat no foot along the normal was found, the point fell back
  // to its parametric twin up to half an edge away, and the polyline on M ran there and back.
  // Repaired (the default), each path's polyline stays within 2 % + h/2 of its M-hat length.
  // Over the normals as they were (repair off) none takes a detour now either. Wingnut's still
  // run 1.10-1.33 times their M-hat length there, through feet along a folded surface's normal:
  // the repair, not the projection, is what makes them follow M-hat.
  const std::string wingnut = test::test_mesh("wingnut.obj");
  const std::string folded = "f:2695:0.16408508549879741,0.056461226364801331,0.77945368813640126";
  check_detour_cases({{wingnut, "e:1514,1513:0.5149356116560414", 69.146106213155221, 82.262430120564161, 2.2614687322280837e-09},
                      {wingnut, "e:36,945:0.79072306611891863", 296.29437906411005, 13.13107837200735, 1.9607437869484547e-09},
                      {wingnut, folded.c_str(), 6.7103018446413154, 2.7212683490561798, 1.2479322492458014e-08}},
                     folded);
}

TEST_CASE("bench_robust's cases on shared scans not bundled: the walk fallback on nefertiti and fandisk, no detour on demosthenes") {
  if (test::skip_without_shared_meshes()) return;  // scans too large, or without a license, to bundle
  check_walk_cases({
      // a face whose three file normals all lean more than 100 degrees from it: a fold line
      // where the chart degenerates (the walk goes on in the flat face's chart)
      {test::shared_mesh("nefertiti-lowres.obj"), "e:30873,32270:0.79616820020860934", 89.686531500595152, 4498.5840627512916,
       1.0081131686056397, true},
      // Newton's iterates wandering round a vertex, as on spot
      {test::shared_mesh("fandisk.obj"), "f:7660:0.13483736098784516,0.68574162457796106,0.17942101443419378", 156.02846366118123,
       1.0871206788957999, 0.1489063514162266, false},
  });
  // The detour over folded normals on demosthenes (2026-12-22). Over the normals as they were
  // (repair off) it is gone too: a foot along M-hat's swinging normal more than twice as far as
  // the one-ring's nearest point gives way to that point (0.330 on M for 0.206 on M-hat before,
  // 0.234 now).
  check_detour_cases({{test::shared_mesh("demosthenes-low-res.obj"), "f:172:0.20368113955597122,0.66509181420793206,0.13122704623609671",
                       350.50363649133755, 0.41335445055759945, 2.2647886595052304e-09}});
}

TEST_CASE("bad directions and options are errors, not paths") {
  const Model m = exact(make_icosphere(2));
  const SurfacePoint p = resolve_seed(m.mesh(), parse_seed("v:0"));
  const Vec3 normal = m.mesh().position(Vertex{0});
  CHECK_THROWS_WITH_AS(trace(m, Method::png1, p, normal, {.length = 1, .step = Step::absolute(0.01), .control = StepControl::fixed}), doctest::Contains("parallel"), InputError);
  CHECK_THROWS_AS(trace(m, Method::png1, p, Vec3{std::nan(""), 0, 0}, {.length = 1, .step = Step::absolute(0.01), .control = StepControl::fixed}), InputError);
  CHECK_THROWS_AS(trace(m, Method::png1, p, Vec3{1, 0, 0}, {.length = 0, .step = Step::absolute(0.01), .control = StepControl::fixed}), InputError);
  CHECK_THROWS_AS(trace(m, Method::png1, p, Vec3{1, 0, 0}, {.length = 1, .step = Step::absolute(-1), .control = StepControl::fixed}), InputError);
  CHECK_THROWS_AS(trace(m, Method::png1, p, Vec3{1, 0, 0}, {.length = std::nan(""), .step = Step::absolute(0.1), .control = StepControl::fixed}), InputError);
}

TEST_CASE("paths started exactly along edges and through vertices are never stuck") {
  // Angle 0 at a vertex leaves along its first edge: on these symmetric meshes such paths run
  // along edges and through vertices for their whole length.
  for (int which = 0; which < 3; ++which) {
    const Model m = which == 0 ? exact(make_icosphere(3)) : which == 1 ? exact(make_torus(24, 12, 3, 1))
                                                                       : make_model(make_disc(6, 12));
    const double h = mean_edge(m);
    const double diag = norm(compute_stats(m.mesh()).bbox_max - compute_stats(m.mesh()).bbox_min);
    std::size_t invalid = 0, short_paths = 0;
    for (std::size_t v = 0; v < m.mesh().vertex_count(); v += 3) {
      const SurfacePoint p = vertex_point(m, std::uint32_t(v));
      for (double angle : {0.0, 60.0, 180.0}) {
        const PathRequest request{Method::png1, p, direction_at_angle(m, p, angle), {.length = 3.0, .step = Step::absolute(h / 4), .control = StepControl::fixed}};
        GeodesicPath path;
        invalid += trace_and_check(m, request, diag, &path) > 0;
        short_paths += which < 2 && path.termination != Termination::length;
      }
    }
    CHECK(invalid == 0);
    CHECK(short_paths == 0);
  }
}

TEST_CASE("on the 600-face torus PNG1 paths are several times closer to the true geodesic than straightest ones") {
  // The seed paper's Fig. 16 setting: ((3 + cos v) cos u, (3 + cos v) sin u, sin v), 300 vertices.
  const Model m = exact(make_torus(25, 12, 3.0, 1.0));
  const double h = mean_edge(m);
  const Workload w = workload(m, test::torus(3, 1), 4 * std::sqrt(3.0), 10, 6);
  const Deviation straightest = deviation(m, w, h, Method::straightest);
  MESSAGE("torus 600 faces, straightest: mean " << straightest.mean << ", max " << straightest.max << ", end "
                                                << straightest.end);
  // Measured (60 paths of length 4 sqrt 3, i.e. sqrt 3 at the paper's 1/4 scale): straightest mean
  // 0.18 (max 2.4: paths wander off); PNG1 M-hat mean 1.6e-2, 1.0e-2, 8.2e-3, 7.4e-3 at h/2 .. h/16,
  // its points on M 3.5e-2 .. 3.0e-2 (the flat mesh itself is up to 1.6e-2 off the torus).
  double previous = 1e300;
  for (double div : {2.0, 4.0, 8.0, 16.0}) {
    const Deviation d = deviation(m, w, h / div);
    MESSAGE("torus 600 faces, PNG1 h/" << div << ": M-hat mean " << d.mean << ", max " << d.max << ", end " << d.end
                                       << "; on M mean " << d.flat_mean);
    CHECK(d.not_length == 0);
    CHECK(d.mean < previous);  // falls as the step shrinks
    previous = d.mean;
    CHECK(straightest.mean > 4.0 * d.flat_mean);  // the discrete geodesic on M: ~6x closer
    if (div == 16.0) CHECK(straightest.mean > 15.0 * d.mean);  // the M-hat curve: ~25x closer
  }
}

TEST_CASE("the automatic step matches h/16 on the sphere and the coarse torus in fewer steps") {
  struct Case {
    std::string name;
    Model model;
    test::ImplicitSurface surface;
    double length;
    int every;
    double max_ratio, min_fewer;  // bounds: automatic mean / h/16 mean, h/16 steps / automatic steps
  };
  // Measured at the default 1e-4 h: sphere 1.86e-5 in 6,305 steps against 1.72e-5 in 45,264 at
  // h/16 (every step ends on an edge, its error estimate below the tolerance); torus 8.02e-3 in
  // 10,076 against 7.42e-3 in 27,540. Part of the torus's
  // ratio is where the points sit: on edges, where M-hat is farther from the torus than inside
  // faces. Bounds: measured + ~10% (ratios), - ~15% (step counts).
  Case cases[] = {{"sphere 642 V", exact(make_icosphere(3)), test::unit_sphere(), std::sqrt(3.0), 16, 1.2, 6.0},
                  {"torus 600 faces", exact(make_torus(25, 12, 3.0, 1.0)), test::torus(3, 1), 4 * std::sqrt(3.0), 10, 1.15, 2.5}};
  for (const Case& c : cases) {
    const double h = mean_edge(c.model);
    const Workload w = workload(c.model, c.surface, c.length, c.every, 6);
    const Deviation fixed = deviation(c.model, w, h / 16);
    const Deviation automatic_step = deviation(c.model, w, automatic(default_tolerance.value));
    MESSAGE(c.name << ": h/16 mean " << fixed.mean << " in " << fixed.steps << " steps; automatic mean "
                   << automatic_step.mean << " (max " << automatic_step.max << ") in " << automatic_step.steps << " steps");
    CHECK(automatic_step.not_length == 0);
    CHECK(automatic_step.mean < c.max_ratio * fixed.mean);
    CHECK(double(fixed.steps) > c.min_fewer * double(automatic_step.steps));
  }
}

TEST_CASE("the automatic step's own error falls with its tolerance") {
  // End points against h/1024 fixed steps on the same M-hat (the 300-vertex torus, whose curvature
  // jumps across edges are large: fixed steps converge there at order 1.3-1.6 only; h/128 was
  // itself 6e-6 off, too close for the smallest tolerance).
  const Model m = exact(make_torus(30, 10, 3.0, 1.0));
  const double h = mean_edge(m);
  const double tolerances[] = {1e-4, 1e-6, 1e-8};
  double errors[3] = {};
  std::size_t steps[3] = {};
  for (std::size_t v = 0; v < m.mesh().vertex_count(); v += 9) {
    const SurfacePoint p = vertex_point(m, std::uint32_t(v));
    const Vec3 dir = direction_at_angle(m, p, 33.0);
    const GeodesicPath ref = trace(m, Method::png1, p, dir, {.length = 2.0, .step = Step::absolute(h / 1024), .control = StepControl::fixed});
    for (int i = 0; i < 3; ++i) {
      TraceOptions o = automatic(tolerances[i]);
      o.length = 2.0;
      const GeodesicPath path = trace(m, Method::png1, p, dir, o);
      CHECK(path.termination == Termination::length);
      errors[i] = std::max(errors[i], norm(path.points.back().surface_xyz - ref.points.back().surface_xyz));
      steps[i] += path.steps;
    }
  }
  MESSAGE("torus 300 V: end point error at tolerance 1e-4 h, 1e-6 h, 1e-8 h: " << errors[0] << ", " << errors[1] << ", "
                                                                               << errors[2] << " in " << steps[0] << ", "
                                                                               << steps[1] << ", " << steps[2] << " steps");
  // Measured: 6.6e-4, 7.0e-6, 1.35e-6 in 550, 1,387, 3,967 steps (the end points' error is the
  // local errors accumulated over the path, and the torus's geodesics diverge from each other;
  // without the plane's predicted shift, 1.05e-3, 4.7e-5, 5.1e-6 in 662, 2,663, 11,831 steps).
  CHECK(errors[1] < errors[0] / 10);
  CHECK(errors[2] < errors[1] / 3);
  CHECK(steps[0] < steps[1]);
  CHECK(steps[1] < steps[2]);
}

TEST_CASE("a PathTracer reused from path to path gives trace()'s paths exactly") {
  const Model m = exact(make_torus(25, 12, 3.0, 1.0));
  for (const StepControl control : {StepControl::fixed, StepControl::automatic}) {
    const TraceOptions options{.length = 6.0, .step = Step::relative(0.25), .control = control};
    PathTracer tracer(m, Method::png1, options);
    for (std::uint32_t v = 0; v < m.mesh().vertex_count(); v += 23) {
      const SurfacePoint p = vertex_point(m, v);
      const Vec3 dir = direction_at_angle(m, p, 11.0 * v);
      const GeodesicPath a = tracer.trace(p, dir), b = trace(m, Method::png1, p, dir, options);
      REQUIRE(a.points.size() == b.points.size());
      for (std::size_t i = 0; i < a.points.size(); ++i) CHECK(a.points[i].xyz == b.points[i].xyz);
      CHECK(a.steps == b.steps);
    }
  }
}

namespace {

bool has_violation(const PathCheck& check, PathViolationKind kind) {
  for (const PathViolation& v : check.violations)
    if (v.kind == kind) return true;
  return false;
}

// A copy of `path` whose step points after the first two go back and forth between them.
GeodesicPath back_and_forth(const GeodesicPath& path, int turns) {
  std::vector<PathPoint> steps;
  for (const PathPoint& q : path.points)
    if (!q.crossing && steps.size() < 2) steps.push_back(q);
  GeodesicPath copy = path;
  copy.points.clear();
  for (int k = 0; k < turns + 2; ++k) copy.points.push_back(steps[std::size_t(k % 2)]);
  return copy;
}

}  // namespace

TEST_CASE("the bounce check: a path going to and fro on a gentle surface, not a geodesic winding round a needle") {
  // On the flat disc, chords of a full step each turning back by 180 degrees: three in a row are
  // a bounce, two are not.
  const Model disc = exact(make_disc(6, 24));
  const double h = disc.mean_edge_length();
  const TraceOptions options{.length = 2 * h, .step = Step::absolute(h / 8), .control = StepControl::fixed};
  const SurfacePoint start{Face{0}, {0.2, 0.3, 0.5}};
  const PathRequest request{Method::png1, start, direction_at_angle(disc, start, 30), options};
  const GeodesicPath path = trace(disc, request.method, request.start, request.direction, request.options);
  REQUIRE(path.points.size() > 4);
  CHECK(has_violation(check_path(disc, back_and_forth(path, 3), {.request = request}), PathViolationKind::bounce));
  CHECK_FALSE(has_violation(check_path(disc, back_and_forth(path, 2), {.request = request}), PathViolationKind::bounce));
  CHECK_FALSE(has_violation(check_path(disc, path, {.request = request}), PathViolationKind::bounce));

  // A sliver's two faces closed into a pillow, a needle 0.16 across and 4 long (fuzz input
  // bounce_helix_on_a_needle.bin): a geodesic winds round it, and with a step of about half its
  // girth every chord turns back where the step passes a rim. M-hat's normal turns by more than
  // 60 degrees over each such step, so these turns are not judged; the path keeps the contract.
  TriangleSoup needle;
  needle.positions = {{0.125, 0, 0}, {0, -4, -0.03125}, {-0.03125, -0.03125, -0.03125}};
  needle.triangles = {{2, 1, 0}, {0, 1, 2}};
  const Model pillow = make_model(std::move(needle));
  const SurfacePoint on{Face{1}, {0.096073138714853387, 0.63359645800164799, 0.27033040328349872}};
  const TraceOptions along{.length = 26.580387192018961, .step = Step::absolute(0.10382963746882407),
                           .control = StepControl::fixed, .projection = Projection::parametric};
  const PathRequest wind{Method::png1, on, Vec3{-0.70126850467263291, 0.70747593235942163, -0.087751293360135055}, along};
  const GeodesicPath winding = trace(pillow, wind.method, wind.start, wind.direction, wind.options);
  const PathCheck check = check_path(pillow, winding, {.request = wind});
  CHECK_MESSAGE(check.ok(), check.summary());
}
