// The end state of a path (GeodesicPath's frames, end_surface_point, tangents, transport) against
// exact answers: great circles and Gauss-Bonnet on the unit sphere, chaining on the sphere, a
// torus and across the seam of a Moebius strip, the flat Moebius strip's flipped side.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "geotrace/engine/batch.h"
#include "geotrace/engine/check.h"
#include "geotrace/engine/seed.h"
#include "geotrace/engine/trace.h"
#include "geotrace/mesh/errors.h"
#include "geotrace/mesh/generators.h"
#include "geotrace/testing/reference_geodesic.h"

using namespace geotrace;

namespace {

constexpr double pi = std::numbers::pi;

Model exact(TriangleSoup soup) { return make_model(std::move(soup), {.normals = NormalSource::file}); }

// The M-hat point a path ends at (its end as a start point).
Vec3 end_position(const Model& m, const GeodesicPath& p) {
  return m.surface().position(p.end_surface_point.face, p.end_surface_point.bary);
}

// The path continued from where `p` ends, along its end tangent, for `length`.
GeodesicPath continued(const Model& m, Method method, const GeodesicPath& p, double length, TraceOptions options = {}) {
  options.length = length;
  return trace(m, method, p.end_surface_point, p.end_tangent, options);
}

// `t` turned by `degrees` about `n`, counter-clockwise.
Vec3 turned(const Vec3& t, const Vec3& n, double degrees) {
  const double a = degrees * pi / 180.0;
  return std::cos(a) * t + std::sin(a) * cross(n, t);
}

std::string violations(const Model& m, const GeodesicPath& p, Method method, const SurfacePoint& start,
                       const Vec3& direction, const TraceOptions& options) {
  return check_path(m, p, {.request = {method, start, direction, options}}).summary();
}

// Seeds at every `every`-th vertex with `dirs` directions each.
template <class F>
void for_each_seed(const Model& m, int every, int dirs, F&& f) {
  for (std::size_t v = 0; v < m.mesh().vertex_count(); v += every) {
    const SurfacePoint p = vertex_point(m, std::uint32_t(v));
    for (int k = 0; k < dirs; ++k) f(p, direction_at_angle(m, p, 360.0 * k / dirs + 11.0));
  }
}

}  // namespace

TEST_CASE("end state: on the unit sphere the end frame of a great circle converges to the analytic one") {
  // The great circle from a vertex x0 (on the sphere, its exact normal x0) along t0 ends at
  // x = cos L x0 + sin L t0 with tangent t = -sin L x0 + cos L t0 and normal x. M-hat is not the
  // sphere: its normal there is off by e_N, which bounds how close the end frame can come. Both
  // shrink with the mesh: the frame converges at M-hat's own order.
  const double length = 2.0;
  double previous = 0.0, previous_h = 0.0;
  for (const int level : {2, 3, 4}) {
    const Model m = exact(make_icosphere(level));
    double tangent = 0.0, normal = 0.0, point = 0.0, surface = 0.0, flat_tangent = 0.0;
    for_each_seed(m, level == 4 ? 64 : 16, 6, [&](const SurfacePoint& p, const Vec3& dir) {
      const TraceOptions options{.length = length};
      const GeodesicPath path = trace(m, Method::png1, p, dir, options);
      REQUIRE(violations(m, path, Method::png1, p, dir, options) == "");
      REQUIRE(path.termination == Termination::length);
      const Vec3 x0 = m.surface().position(p.face, p.bary), t0 = path.start_tangent;
      CHECK(std::abs(dot(t0, x0)) < 1e-12);
      CHECK(norm(path.start_normal - x0) < 1e-12);  // the outward exact normal, the start face's side
      const Vec3 x = std::cos(length) * x0 + std::sin(length) * t0, t = -std::sin(length) * x0 + std::cos(length) * t0;
      const Vec3 end = end_position(m, path);
      tangent = std::max(tangent, norm(path.end_tangent - t));
      normal = std::max(normal, norm(path.end_normal - x));
      point = std::max(point, norm(end - x));
      surface = std::max(surface, norm(path.end_normal - normalize(end)));  // M-hat's normal against the sphere's there
      const GeodesicPath flat = trace(m, Method::straightest, p, dir, options);
      REQUIRE(violations(m, flat, Method::straightest, p, dir, options) == "");
      flat_tangent = std::max(flat_tangent, norm(flat.end_tangent - t));
    });
    const double h = m.mean_edge_length();
    MESSAGE("icosphere:" << level << " (h " << h << "), great circles of length 2: png1 end tangent off by " << tangent
                         << ", end normal " << normal << ", end point " << point << "; M-hat's normal off the sphere's "
                         << surface << "; straightest's end tangent " << flat_tangent);
    // The end normal is M-hat's there (to round-off), so it is off by M-hat's error plus the end
    // point's; the tangent, perpendicular to it, by as much again.
    CHECK(normal <= surface + point + 1e-12);
    CHECK(tangent <= 2 * (surface + point));
    CHECK(flat_tangent > 30 * tangent);  // measured 65x at level 2, 1260x at level 4
    if (previous > 0.0) {
      const double order = std::log(previous / tangent) / std::log(previous_h / h);
      MESSAGE("  order of the end tangent's convergence " << order);
      CHECK(order > 2.5);  // measured 2.9 and 3.1: M-hat's normal converges at third order here
    }
    previous = tangent;
    previous_h = h;
  }
}

TEST_CASE("end state: per-point tangents are the curve's, and asking for them changes no point") {
  const Model m = exact(make_icosphere(3));
  const SurfacePoint p = vertex_point(m, 5);
  const Vec3 dir = direction_at_angle(m, p, 30.0);
  for (const Method method : {Method::png1, Method::straightest}) {
    const GeodesicPath plain = trace(m, method, p, dir, {.length = 2.5});
    const TraceOptions with{.length = 2.5, .tangents = true};
    const GeodesicPath path = trace(m, method, p, dir, with);
    REQUIRE(violations(m, path, method, p, dir, with) == "");
    CHECK(plain.tangents.empty());
    REQUIRE(path.tangents.size() == path.points.size());
    REQUIRE(path.points.size() == plain.points.size());
    for (std::size_t i = 0; i < path.points.size(); ++i) CHECK(path.points[i].xyz == plain.points[i].xyz);
    CHECK(path.tangents.front() == path.start_tangent);
    CHECK(path.tangents.back() == path.end_tangent);
    if (method != Method::png1) continue;
    // At every step point x the tangent is the great circle's there, axis x (x / |x|), to within
    // what bounds the end frame (the test above): M-hat's normal error and the point's distance
    // from the circle.
    const Vec3 axis = cross(path.start_normal, path.start_tangent);
    double off = 0.0, bound = 0.0;
    for (std::size_t i = 0; i < path.points.size(); ++i) {
      if (path.points[i].crossing) continue;
      const Vec3 x = path.points[i].surface_xyz;
      off = std::max(off, norm(path.tangents[i] - cross(axis, normalize(x))));
      const Vec3 n = m.surface().eval(path.points[i].point).normal;
      bound = std::max(bound, norm(n - normalize(m.surface().eval(path.points[i].point).position)) +
                                  std::abs(dot(x, axis)) + std::abs(norm(x) - 1.0));
    }
    MESSAGE("png1 step-point tangents on a great circle: off the circle's by " << off << ", M-hat's error there " << bound);
    CHECK(off < 2 * bound);  // measured 2.6e-4 against 3.3e-4
  }
}

TEST_CASE("end state: transport keeps a vector's angle to the geodesic: the great circle's axis stays the axis") {
  const Model m = exact(make_icosphere(3));
  const SurfacePoint p = vertex_point(m, 17);
  const GeodesicPath path = trace(m, Method::png1, p, direction_at_angle(m, p, 70.0), {.length = 2.2});
  const Vec3 axis = cross(path.start_normal, path.start_tangent);
  CHECK(norm(transport(path, axis) - axis) < 7e-5);  // the binormal of a great circle is its axis
  CHECK(norm(transport(path, path.start_tangent) - path.end_tangent) < 1e-15);
  CHECK(norm(transport(path, path.start_normal) - path.end_normal) < 1e-15);
  const Vec3 v = 0.6 * path.start_tangent + 0.8 * axis;
  const Vec3 w = transport(path, v);
  CHECK(std::abs(norm(w) - 1.0) < 1e-12);
  CHECK(std::abs(dot(w, path.end_tangent) - 0.6) < 1e-12);
}

TEST_CASE("end state: chaining on the unit sphere traces the path of the summed length, to the step's error") {
  const Model m = exact(make_icosphere(3));
  const double l1 = 1.3, l2 = 1.7;
  double chain = 0.0, error = 0.0;
  for_each_seed(m, 32, 4, [&](const SurfacePoint& p, const Vec3& dir) {
    const GeodesicPath whole = trace(m, Method::png1, p, dir, {.length = l1 + l2});
    const GeodesicPath first = trace(m, Method::png1, p, dir, {.length = l1});
    const GeodesicPath second = continued(m, Method::png1, first, l2);
    REQUIRE(second.termination == Termination::length);
    CHECK(std::abs(first.length_surface + second.length_surface - whole.length_surface) < 1e-12);
    const Vec3 x0 = m.surface().position(p.face, p.bary), t0 = whole.start_tangent;
    const Vec3 x = std::cos(l1 + l2) * x0 + std::sin(l1 + l2) * t0;
    chain = std::max(chain, norm(end_position(m, second) - end_position(m, whole)) +
                                norm(second.end_tangent - whole.end_tangent));
    error = std::max({error, norm(end_position(m, whole) - x), norm(end_position(m, second) - x)});
  });
  MESSAGE("sphere, " << l1 << " + " << l2 << ": chained against whole " << chain << " (point + tangent), either off the "
                     << "great circle by up to " << error);
  // The chained path differs from the whole one only where their steps fall (the continuation
  // restarts the step controller), each step within the tolerance 1e-4 h = 1.5e-5; so the two
  // differ by less than either's error, not by anything of the mesh's size.
  CHECK(chain < error);  // measured 8.5e-6 against 1.05e-4
  CHECK(chain < 0.001 * m.mean_edge_length());
}

// The angle about the z axis of the mesh's first twisted interior edge (0 where there is none).
double twist_angle(const Model& m) {
  for (std::uint32_t e = 0; e < m.mesh().edge_count(); ++e) {
    const Halfedge h = HalfedgeMesh::halfedge(Edge{e});
    if (!m.mesh().twisted(Edge{e}) || m.mesh().is_exterior(h) || m.mesh().is_exterior(HalfedgeMesh::twin(h))) continue;
    const Vec3 x = 0.5 * (m.mesh().position(m.mesh().tail(h)) + m.mesh().position(m.mesh().tip(h)));
    return std::atan2(x.y, x.x);
  }
  return 0.0;
}

// Starts along a torus or a Moebius strip: faces' centroids (every `every`-th face) at angles
// about the z axis between `from` and `to` after `origin`, heading round the axis, so that paths
// run along the strip (and across its twisted edge, at `origin`, from just before it).
std::vector<std::pair<SurfacePoint, Vec3>> around_z(const Model& m, std::size_t every, double origin, double from, double to) {
  std::vector<std::pair<SurfacePoint, Vec3>> starts;
  for (std::size_t f = 0; f < m.mesh().face_count(); f += every) {
    const SurfacePoint p{Face{std::uint32_t(f)}, {1.0 / 3, 1.0 / 3, 1.0 / 3}};
    const Vec3 x = m.surface().position(p.face, p.bary);
    const double t = std::atan2(x.y, x.x);
    const double after = std::remainder(t - origin, 2 * pi);
    if (!(after >= from && after <= to)) continue;
    // Round the axis, turned up and down the strip's width (its direction there, on a Moebius
    // strip; z on a torus) by up to 30 degrees.
    const Vec3 along{-std::sin(t), std::cos(t), 0.0};
    const Vec3 width{std::cos(t / 2) * std::cos(t), std::cos(t / 2) * std::sin(t), std::sin(t / 2)};
    for (const double a : {-30.0, -15.0, 0.0, 15.0, 30.0})
      starts.push_back({p, std::cos(a * pi / 180) * along + std::sin(a * pi / 180) * width});
  }
  return starts;
}

TEST_CASE("end state: chaining on a torus and across the seam of a Moebius strip traces the whole path") {
  // The bound: the whole path's own error, estimated as its distance from the same path at a
  // tolerance 16 times finer. Chaining only moves where the steps fall, so the chained path is
  // as close to the whole as either is to the geodesic.
  struct Case {
    const char* name;
    Model model;
    double l1, l2;
    std::size_t every;
    double from, to;
  };
  Case cases[] = {{"torus", exact(make_torus(48, 24, 1.0, 0.4)), 1.9, 2.6, 97, -pi, pi},
                  // These paths set off just before the twisted edge (where the builder put it).
                  {"moebius", make_model(make_moebius(40, 0.3)), 0.3, 0.3, 1, -0.5, -0.05}};
  for (Case& c : cases) {
    const Model& m = c.model;
    double chain = 0.0, error = 0.0;
    std::size_t compared = 0, seams = 0;
    for (const auto& [p, dir] : around_z(m, c.every, twist_angle(m), c.from, c.to)) {
      const GeodesicPath whole = trace(m, Method::png1, p, dir, {.length = c.l1 + c.l2});
      const GeodesicPath first = trace(m, Method::png1, p, dir, {.length = c.l1});
      if (whole.termination != Termination::length || first.termination != Termination::length) continue;
      const GeodesicPath finer = trace(m, Method::png1, p, dir, {.length = c.l1 + c.l2, .tolerance = Length::relative(1e-4 / 16)});
      const GeodesicPath second = continued(m, Method::png1, first, c.l2);
      CHECK(violations(m, second, Method::png1, first.end_surface_point, first.end_tangent, {.length = c.l2}) == "");
      REQUIRE(second.termination == Termination::length);
      chain = std::max(chain, norm(end_position(m, second) - end_position(m, whole)));
      error = std::max(error, norm(end_position(m, finer) - end_position(m, whole)));
      // The normals carried along both: the same side at the end, across the twist too, once the
      // continuation's start (on its start face's side) is related to the first path's end.
      const double restart = dot(first.end_normal, second.start_normal);
      CHECK(std::abs(restart) > 0.999);
      CHECK(std::copysign(1.0, restart) * dot(second.end_normal, whole.end_normal) > 0.999);
      seams += dot(whole.end_normal, m.surface().eval(whole.end_surface_point).normal) < 0.0;
      ++compared;
    }
    MESSAGE(std::string(c.name) << ": " << compared << " paths chained at " << c.l1 << " + " << c.l2 << ", " << seams
                   << " ending across the twist; end points apart by up to " << chain << ", the whole path's error "
                   << error << " (h = " << m.mean_edge_length() << ")");
    REQUIRE(compared >= 10);
    // Measured: torus 4.9e-4 against 2.2e-3 (h = 0.135); Moebius, 24 paths all across the
    // twist, 6.2e-3 against 7.1e-3 (h = 0.38, M-hat over one strip of long faces).
    CHECK(chain < error);
    if (std::string(c.name) == "moebius") CHECK(seams > 0);
  }
}

TEST_CASE("end state: the end normal is carried continuously, across the twisted seam of a Moebius strip too") {
  const Model m = make_model(make_moebius(80, 0.3));
  REQUIRE(!m.mesh().orientable());
  std::size_t flipped = 0, paths = 0;
  for_each_seed(m, 13, 6, [&](const SurfacePoint& p, const Vec3& dir) {
    const GeodesicPath path = trace(m, Method::png1, p, dir, {.length = 9.0});
    // The normal carried by hand: M-hat's normal at each point's face coordinates, its sign chosen
    // to agree with the point before (consecutive points are at most a step apart, where the normal
    // turns by a few degrees).
    Vec3 n = path.start_normal;
    for (const PathPoint& q : path.points) {
      const Vec3 next = m.surface().eval(q.point).normal;
      n = dot(next, n) < 0.0 ? -next : next;
    }
    CHECK(dot(n, path.end_normal) > 0.99);
    const Vec3 stored = m.surface().eval(path.end_surface_point).normal;  // the end face's winding
    flipped += dot(stored, path.end_normal) < 0.0;
    ++paths;
  });
  MESSAGE(paths << " paths of length 9 on a Moebius strip, " << flipped << " ending on the side opposite their end face's");
  CHECK(flipped > 0);
  CHECK(flipped < paths);
}

TEST_CASE("end state: through the vertices of a Klein bottle the normal is carried by the fans' windings") {
  // Paths along edges from vertices (angle 0 and 180: along the fan's first edge) pass through
  // vertices, where the step's crossings name no edge: the sign comes from the windings of the
  // faces about the vertex (SectionSolver::fan_sign).
  const Model m = make_model(make_klein_bottle(30, 12));
  REQUIRE(!m.mesh().orientable());
  std::size_t flipped = 0, paths = 0;
  double lowest = 1.0;
  for (std::uint32_t v = 0; v < m.mesh().vertex_count(); v += 7)
    for (const double angle : {0.0, 180.0, 61.0}) {
      const SurfacePoint p = vertex_point(m, v);
      const TraceOptions options{.length = 12.0};
      const GeodesicPath path = trace(m, Method::png1, p, direction_at_angle(m, p, angle), options);
      CHECK(violations(m, path, Method::png1, p, direction_at_angle(m, p, angle), options) == "");
      Vec3 n = path.start_normal;
      for (const PathPoint& q : path.points) {
        const Vec3 next = m.surface().eval(q.point).normal;
        n = dot(next, n) < 0.0 ? -next : next;
      }
      // The hand-carried normal is M-hat's at the last foot's face coordinates, another point of
      // this coarse M-hat than the end: measured at least 0.95 alike. A wrong sign would be -1.
      lowest = std::min(lowest, dot(n, path.end_normal));
      flipped += dot(m.surface().eval(path.end_surface_point).normal, path.end_normal) < 0.0;
      ++paths;
    }
  MESSAGE(paths << " paths of length 12 on a Klein bottle (30 x 12), " << flipped
                << " ending opposite their end face's side; the carried normals agree to " << lowest);
  CHECK(lowest > 0.8);
  CHECK(flipped > 0);
}

TEST_CASE("end state: a geodesic triangle of three chained paths turns its transported frame by its area") {
  // The octant triangle: three quarter circles with left turns of 90 degrees, enclosing pi / 2 of
  // the unit sphere. Gauss-Bonnet: a vector transported around it comes back turned by the
  // enclosed curvature, pi / 2 counter-clockwise, and the triangle closes at its start.
  const Model m = exact(make_icosphere(4));
  double closing = 0.0, holonomy = 0.0;
  for (std::uint32_t v : {0u, 100u, 777u, 2000u}) {
    const SurfacePoint p = vertex_point(m, v);
    const Vec3 x0 = m.surface().position(p.face, p.bary);
    GeodesicPath side = trace(m, Method::png1, p, direction_at_angle(m, p, 40.0), {.length = pi / 2});
    const Vec3 v0 = side.start_tangent, n0 = side.start_normal;
    Vec3 carried = transport(side, v0);
    for (int k = 1; k < 3; ++k) {
      side = trace(m, Method::png1, side.end_surface_point, turned(side.end_tangent, side.end_normal, 90.0), {.length = pi / 2});
      carried = transport(side, carried);
    }
    closing = std::max(closing, norm(end_position(m, side) - x0));
    const double angle = std::atan2(dot(cross(v0, carried), n0), dot(v0, carried));
    holonomy = std::max(holonomy, std::abs(angle - pi / 2));
  }
  MESSAGE("octant triangles on the exact-normal icosphere (2562 V): closing gap " << closing
                                                                                     << ", holonomy off pi/2 by " << holonomy);
  // Measured (2026-12-22) 5.9e-6 and 3.7e-6 rad: at the tolerance's scale (1e-4 h = 7.5e-6 at
  // level 4); the bounds are 3x and 5x that.
  CHECK(closing < 2e-5);
  CHECK(holonomy < 2e-5);
}

TEST_CASE("end state: a batch traces each job to its own length, the same path as one trace") {
  const Model m = exact(make_icosphere(3));
  std::vector<BatchJob> jobs;
  for (std::uint32_t v = 0; v < 40; ++v) {
    const SurfacePoint p = vertex_point(m, v * 13);
    jobs.push_back({p, direction_at_angle(m, p, 9.0 * v), v, 0, 0.3 + 0.1 * v});
  }
  jobs[7].length = 0.0;  // the batch's own length
  const BatchOptions options{.trace = {.length = 1.25}, .threads = 2};
  std::vector<GeodesicPath> paths;
  trace_batch(m, jobs.size(), [&](std::size_t i) { return jobs[i]; }, options,
              [&](std::size_t, const BatchJob&, GeodesicPath&& p) { paths.push_back(std::move(p)); });
  REQUIRE(paths.size() == jobs.size());
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const double length = jobs[i].length > 0.0 ? jobs[i].length : 1.25;
    CHECK(std::abs(paths[i].length_surface - length) < 1e-9 * length);
    const GeodesicPath one = trace(m, Method::png1, jobs[i].start, jobs[i].direction, {.length = length});
    REQUIRE(one.points.size() == paths[i].points.size());
    CHECK(one.points.back().xyz == paths[i].points.back().xyz);
    CHECK(one.end_tangent == paths[i].end_tangent);
  }
  jobs[3].length = -1.0;
  CHECK_THROWS_WITH_AS(trace_batch(m, jobs.size(), [&](std::size_t i) { return jobs[i]; }, options,
                                   [](std::size_t, const BatchJob&, GeodesicPath&&) {}),
                       doctest::Contains("length must be a positive finite number"), InputError);
}
