// The straightest-geodesic baseline (Polthier & Schmies): exact answers on flat meshes and the
// cube corner, symmetry, the sphere's great circles, non-orientable surfaces, boundaries, and
// robustness on every real mesh.
#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "geotrace/engine/check.h"
#include "geotrace/engine/straightest.h"
#include "geotrace/engine/trace.h"
#include "geotrace/mesh/errors.h"
#include "geotrace/mesh/generators.h"
#include "geotrace/mesh/stats.h"
#include "support.h"

using namespace geotrace;

namespace {

constexpr double pi = std::numbers::pi;

Vec3 flat_point(const HalfedgeMesh& mesh, const SurfacePoint& p) {
  const auto& c = mesh.corners(p.face);
  return p.bary[0] * mesh.position(c[0]) + p.bary[1] * mesh.position(c[1]) + p.bary[2] * mesh.position(c[2]);
}

double bbox_diagonal(const Model& m) {
  const MeshStats s = compute_stats(m.mesh());
  return norm(s.bbox_max - s.bbox_min);
}

// A flat n x n grid of unit squares in the z = 0 plane, each cut along its (0,0)-(1,1) diagonal.
TriangleSoup make_grid(int n) {
  TriangleSoup s;
  s.source = "grid";
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) s.positions.push_back({double(i), double(j), 0.0});
  auto at = [n](int i, int j) { return std::uint32_t(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      s.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      s.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return s;
}

// The surface of the unit cube [0,1]^3, two triangles per side, wound outwards. Vertex
// x + 2y + 4z is the corner (x, y, z).
TriangleSoup make_cube() {
  TriangleSoup s;
  s.source = "cube";
  for (int v = 0; v < 8; ++v) s.positions.push_back({double(v & 1), double(v >> 1 & 1), double(v >> 2 & 1)});
  s.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                 {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  return s;
}

// A flat Moebius strip: the rectangle [0, 12] x [-1, 1] with (12, y) ~ (0, -y), folded flat
// into the z = 0 plane along three creases (180-degree folds at 60, 120 and 60 degrees through
// (2, 0), (6, 0), (10, 0): the paper-strip triangle fold). The section x in [0, 2) keeps its
// intrinsic coordinates. `columns` columns per region between creases, rows at y = -1, 0, 1.
TriangleSoup make_folded_moebius(int columns) {
  const double c = 1.0 / std::sqrt(3.0);  // cot 60
  // Cut lines x = x0 + y cot: the seam, the three creases, the seam again.
  const double x0[5] = {0.0, 2.0, 6.0, 10.0, 12.0}, cot[5] = {0.0, c, -c, c, 0.0};
  // The map of region k is M_k = M_(k-1) o R_k, R_k the reflection in crease k.
  struct Affine {
    double a, b, cc, d, tx, ty;  // (x, y) -> (a x + b y + tx, cc x + d y + ty)
    Vec3 operator()(double x, double y) const { return {a * x + b * y + tx, cc * x + d * y + ty, 0.0}; }
  };
  Affine maps[4];
  maps[0] = {1, 0, 0, 1, 0, 0};
  for (int k = 1; k < 4; ++k) {
    const double alpha = std::atan2(1.0, cot[k]), c2 = std::cos(2 * alpha), s2 = std::sin(2 * alpha);
    // Reflection in the line through (x0, 0) at angle alpha: p -> (x0,0) + Ref (p - (x0,0)).
    const Affine r{c2, s2, s2, -c2, x0[k] - c2 * x0[k], -s2 * x0[k]};
    const Affine& m = maps[k - 1];
    maps[k] = {m.a * r.a + m.b * r.cc, m.a * r.b + m.b * r.d,          m.cc * r.a + m.d * r.cc,
               m.cc * r.b + m.d * r.d, m.a * r.tx + m.b * r.ty + m.tx, m.cc * r.tx + m.d * r.ty + m.ty};
  }
  TriangleSoup s;
  s.source = "folded moebius";
  const int ncol = 4 * columns;  // column ncol is column 0 upside down
  for (int col = 0; col < ncol; ++col) {
    const int k = col / columns;
    const double f = double(col % columns) / columns;
    for (int row = 0; row < 3; ++row) {
      const double y = row - 1.0;
      const double x = (1 - f) * (x0[k] + y * cot[k]) + f * (x0[k + 1] + y * cot[k + 1]);
      s.positions.push_back(maps[k](x, y));
    }
  }
  auto at = [ncol](int col, int row) { return col < ncol ? std::uint32_t(3 * col + row) : std::uint32_t(2 - row); };
  for (int col = 0; col < ncol; ++col)
    for (int row = 0; row < 2; ++row) {
      s.triangles.push_back({at(col, row), at(col + 1, row), at(col + 1, row + 1)});
      s.triangles.push_back({at(col, row), at(col + 1, row + 1), at(col, row + 1)});
    }
  // The last region's map takes the far seam onto the near one, flipped.
  for (int row = 0; row < 3; ++row) REQUIRE(norm(maps[3](12.0, row - 1.0) - s.positions[2 - row]) < 1e-12);
  return s;
}

Model model_of(TriangleSoup soup) { return make_model(std::move(soup)); }

// The face of a planar (z = 0) mesh holding (x, y), with its barycentrics.
SurfacePoint locate(const HalfedgeMesh& mesh, double x, double y) {
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const Face face{std::uint32_t(f)};
    const auto& c = mesh.corners(face);
    const Vec3 a = mesh.position(c[0]), b = mesh.position(c[1]), d = mesh.position(c[2]);
    const double det = (b.x - a.x) * (d.y - a.y) - (d.x - a.x) * (b.y - a.y);
    const double l1 = ((x - a.x) * (d.y - a.y) - (d.x - a.x) * (y - a.y)) / det;
    const double l2 = ((b.x - a.x) * (y - a.y) - (x - a.x) * (b.y - a.y)) / det;
    if (l1 >= 0 && l2 >= 0 && l1 + l2 <= 1) return {face, {1 - l1 - l2, l1, l2}};
  }
  FAIL("no face holds the point");
  return {};
}

SurfacePoint at_vertex(const HalfedgeMesh& mesh, Vertex v) {
  const Halfedge h = mesh.halfedge(v);
  SurfacePoint p{mesh.face(h), {0.0, 0.0, 0.0}};
  p.bary[mesh.corner_index(h)] = 1.0;
  return p;
}

// Does p lie on the mesh boundary (a boundary edge of its face, or a boundary vertex)?
bool on_boundary(const HalfedgeMesh& mesh, const SurfacePoint& p) {
  for (int k = 0; k < 3; ++k) {
    if (p.bary[k] == 1.0) return mesh.is_boundary(mesh.corners(p.face)[k]);
    if (p.bary[k] == 0.0 && mesh.is_exterior(HalfedgeMesh::twin(mesh.next(mesh.corner_halfedge(p.face, k)))))
      return true;
  }
  return false;
}

// The path contract (engine/check.h) for a straightest path traced to `length`: its violations,
// or "".
std::string violations(const Model& m, const GeodesicPath& path, double length) {
  return check_path(m, path, {.request = {.method = Method::straightest, .options = {.length = length}}}).summary();
}

// Unit tangent frame at a seed: the vertex normal the tracer reads at a vertex, else the face's.
Vec3 seed_normal(const Model& m, const SurfacePoint& p) {
  for (int k = 0; k < 3; ++k)
    if (p.bary[k] == 1.0) {
      const Halfedge h = m.mesh().halfedge(m.mesh().corners(p.face)[k]);
      return m.normals().at(m.mesh().face(h), m.mesh().corner_index(h));
    }
  return m.mesh().face_normal(p.face);
}

// Random seeds: vertices, edge points and face points in turn.
SurfacePoint random_seed(const HalfedgeMesh& mesh, std::mt19937& rng, int kind) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (kind == 0) {
    for (;;) {
      const Vertex v{std::uint32_t(rng() % mesh.vertex_count())};
      if (mesh.is_referenced(v)) return at_vertex(mesh, v);
    }
  }
  const Face f{std::uint32_t(rng() % mesh.face_count())};
  SurfacePoint p{f, {u(rng), u(rng), u(rng)}};
  if (kind == 1) p.bary[rng() % 3] = 0.0;
  const double sum = p.bary[0] + p.bary[1] + p.bary[2];
  for (double& x : p.bary) x /= sum;
  return p;
}

struct Tally {
  std::size_t paths = 0, length = 0, boundary = 0, max_steps = 0, points = 0;
  double seconds = 0.0;  // in trace_straightest
  void add(const GeodesicPath& p) {
    ++paths;
    points += p.points.size();
    length += p.termination == Termination::length;
    boundary += p.termination == Termination::boundary;
    max_steps += p.termination == Termination::max_steps;
  }
};

// `seeds` random seeds x `directions` directions each, random lengths in [lo, hi] x scale;
// checks every path.
Tally stress(const Model& m, int seeds, int directions, double lo, double hi, double scale, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Tally tally;
  for (int s = 0; s < seeds; ++s) {
    const SurfacePoint p = random_seed(m.mesh(), rng, s % 3);
    const Vec3 n = seed_normal(m, p);
    const Vec3 t1 = normalize(tangential_part(Vec3{u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5}, n)), t2 = cross(n, t1);
    for (int k = 0; k < directions; ++k) {
      const double a = 2 * pi * k / directions;
      const double length = scale * lo * std::pow(hi / lo, u(rng));
      const auto t0 = std::chrono::steady_clock::now();
      const GeodesicPath path = trace_straightest(m, p, std::cos(a) * t1 + std::sin(a) * t2, {.length = length});
      tally.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      INFO(m.path(), ": seed face ", p.face.idx(), " bary ", p.bary[0], ",", p.bary[1], ",", p.bary[2], " direction ", k,
           " length ", length, " termination ", to_string(path.termination));
      CHECK(violations(m, path, length) == "");
      tally.add(path);
    }
  }
  return tally;
}

double line_distance(const Vec3& x, const Vec3& origin, const Vec3& unit) { return norm(tangential_part(x - origin, unit)); }

}  // namespace

TEST_CASE("straightest: a ray on a flat grid aimed exactly through vertices stays one straight line") {
  const Model m = model_of(make_grid(12));
  struct Ray {
    double x, y, dx, dy;
  };
  // Through the vertex (5, 4); along the diagonal edges through (2,2), (3,3), ...; along the
  // horizontal edges of row 6; through the vertices (3, 2), (5, 3), (7, 4) of a 2:1 line.
  const Ray rays[] = {
      {1.3, 2.1, 5.0 - 1.3, 4.0 - 2.1}, {1.5, 1.5, 1.0, 1.0}, {0.5, 6.0, 1.0, 0.0}, {1.4, 1.2, 2.0, 1.0}};
  for (const Ray& r : rays) {
    const SurfacePoint p = locate(m.mesh(), r.x, r.y);
    const Vec3 origin{r.x, r.y, 0.0}, d = normalize(Vec3{r.dx, r.dy, 0.0});
    const double length = 9.0;
    const GeodesicPath path = trace_straightest(m, p, d, {.length = length});
    CHECK(violations(m, path, length) == "");
    REQUIRE(path.termination == Termination::length);
    double off = 0.0;
    std::size_t vertices = 0;
    for (const PathPoint& q : path.points) {
      off = std::max(off, line_distance(q.xyz, origin, d));
      vertices += std::count(q.point.bary.begin(), q.point.bary.end(), 1.0);
    }
    const double end_error = norm(path.points.back().xyz - (origin + length * d));
    MESSAGE("ray from (" << r.x << ", " << r.y << "): " << vertices << " vertices passed, max distance from the line "
                         << off << ", end error " << end_error);
    CHECK(vertices >= 1);
    CHECK(off < 1e-14);
    CHECK(end_error < 1e-14);
  }
}

TEST_CASE("straightest: random rays on a flat disc and grid end exactly at start + L * direction") {
  const Model disc = model_of(make_disc(8, 24));
  const Model grid = model_of(make_grid(10));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst = 0.0, worst_line = 0.0;
  std::size_t vertex_paths = 0;
  for (int i = 0; i < 2000; ++i) {
    const bool on_disc = i % 2 == 0;
    const Model& m = on_disc ? disc : grid;
    SurfacePoint p;
    if (i % 5 == 0) {
      // Vertex seeds too: on a flat mesh every interior vertex has total angle 2 pi, so the
      // normalised angle is the plain one.
      for (;;) {
        const Vertex v{std::uint32_t(rng() % m.mesh().vertex_count())};
        const Vec3 x = m.mesh().position(v);
        if (on_disc ? norm(x) < 0.5 : (x.x > 3 && x.x < 7 && x.y > 3 && x.y < 7)) {
          p = at_vertex(m.mesh(), v);
          break;
        }
      }
    } else {
      const double r = 0.5 * std::sqrt(u(rng)), a = 2 * pi * u(rng);
      p = on_disc ? locate(m.mesh(), r * std::cos(a), r * std::sin(a)) : locate(m.mesh(), 3 + 4 * u(rng), 3 + 4 * u(rng));
    }
    const double a = 2 * pi * u(rng);
    const Vec3 d{std::cos(a), std::sin(a), 0.0};
    const double length = on_disc ? 0.45 * u(rng) + 1e-3 : 3 * u(rng) + 1e-3;
    const GeodesicPath path = trace_straightest(m, p, d, {.length = length});
    CHECK(violations(m, path, length) == "");
    CHECK(path.termination == Termination::length);
    const Vec3 origin = flat_point(m.mesh(), p);
    for (const PathPoint& q : path.points) worst_line = std::max(worst_line, line_distance(q.xyz, origin, d));
    worst = std::max(worst, norm(path.points.back().xyz - (origin + length * d)));
    vertex_paths += i % 5 == 0;
  }
  MESSAGE("2000 rays (" << vertex_paths << " from vertices): worst end error " << worst
                        << ", worst distance from the line " << worst_line);
  CHECK(worst < 1e-13);
  CHECK(worst_line < 1e-13);
}

TEST_CASE("straightest: rays passing ever closer to a flat vertex stay straight and never stall") {
  const Model m = model_of(make_grid(10));
  // Rays along direction (1, 0.3) passing the vertex (5, 5) at signed distance delta.
  const Vec3 d = normalize(Vec3{1.0, 0.3, 0.0}), across{-d.y, d.x, 0.0};
  for (double delta : {1e-3, 1e-6, 1e-8, 1e-9, 1e-10, 1e-12, 1e-14, 1e-16, 0.0, -1e-16, -1e-12, -1e-9, -1e-6}) {
    const Vec3 origin = Vec3{5.0, 5.0, 0.0} + delta * across - 3.0 * d;
    const GeodesicPath path = trace_straightest(m, locate(m.mesh(), origin.x, origin.y), d, {.length = 6.0});
    INFO("delta ", delta);
    CHECK(violations(m, path, 6.0) == "");
    CHECK(path.termination == Termination::length);
    // Snapping to the vertex moves the path by at most 1e-9 of an edge length.
    CHECK(norm(path.points.back().xyz - (origin + 6.0 * d)) < 2e-9);
  }
}

TEST_CASE("straightest: rays across a row of flat cap slivers (heights down to 2e-12) stay straight") {
  for (double eps : {1e-4, 1e-9, 2e-12}) {
    // Rows y = 0, 0.5, 1; above each pair of the middle row's vertices (i, 0.5) an apex
    // (i + 0.5, 0.5 + eps) makes a cap sliver, its apex angle 180 degrees less about 4 eps rad.
    const int n = 8;
    TriangleSoup s;
    s.source = "slivers";
    auto bottom = [](int i) { return std::uint32_t(i); };
    auto middle = [](int i) { return std::uint32_t(n + 1 + i); };
    auto apex = [](int i) { return std::uint32_t(2 * n + 2 + i); };
    auto top = [](int i) { return std::uint32_t(3 * n + 2 + i); };
    for (int i = 0; i <= n; ++i) s.positions.push_back({double(i), 0.0, 0.0});
    for (int i = 0; i <= n; ++i) s.positions.push_back({double(i), 0.5, 0.0});
    for (int i = 0; i < n; ++i) s.positions.push_back({i + 0.5, 0.5 + eps, 0.0});
    for (int i = 0; i <= n; ++i) s.positions.push_back({double(i), 1.0, 0.0});
    for (int i = 0; i < n; ++i) {
      s.triangles.push_back({bottom(i), bottom(i + 1), middle(i + 1)});
      s.triangles.push_back({bottom(i), middle(i + 1), middle(i)});
      s.triangles.push_back({middle(i), middle(i + 1), apex(i)});
      s.triangles.push_back({middle(i), apex(i), top(i)});
      s.triangles.push_back({apex(i), middle(i + 1), top(i + 1)});
      s.triangles.push_back({apex(i), top(i + 1), top(i)});
    }
    const Model m = model_of(s);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    double worst = 0.0;
    for (int k = 0; k < 2000; ++k) {
      const Vec3 origin{1.0 + 6.0 * u(rng), 0.05 + 0.4 * u(rng), 0.0};
      // Every fourth ray aims at an apex, the sliver's near-180-degree corner.
      const double a = k % 4 == 0 ? std::atan2(0.5 + eps - origin.y, std::floor(origin.x) + 0.5 - origin.x)
                                  : 0.3 + (pi - 0.6) * u(rng);
      const Vec3 d{std::cos(a), std::sin(a), 0.0};
      const double length = (0.95 - origin.y) / d.y;
      if (origin.x + length * d.x < 0.05 || origin.x + length * d.x > n - 0.05) continue;
      const GeodesicPath path = trace_straightest(m, locate(m.mesh(), origin.x, origin.y), d, {.length = length});
      CHECK(violations(m, path, length) == "");
      CHECK(path.termination == Termination::length);
      worst = std::max(worst, norm(path.points.back().xyz - (origin + length * d)));
    }
    MESSAGE("slivers of height " << eps << ": worst end error " << worst);
    CHECK(worst < 1e-13);
  }
}

TEST_CASE("straightest: past the cube corner (angle sum 3 pi / 2) the path leaves 135 degrees on either side") {
  const Model m = model_of(make_cube());
  // Top face z = 1, triangle (4, 7, 6): (0.3, 0.6, 1) = 0.4 (0,0,1) + 0.3 (1,1,1) + 0.3 (0,1,1).
  const SurfacePoint start{Face{3}, {0.4, 0.3, 0.3}};
  REQUIRE(norm(flat_point(m.mesh(), start) - Vec3{0.3, 0.6, 1.0}) < 1e-15);
  const Vec3 d = normalize(Vec3{0.7, 0.4, 0.0});
  const GeodesicPath path = trace_straightest(m, start, d, {.length = 1.2});
  CHECK(violations(m, path, 1.2) == "");
  REQUIRE(path.termination == Termination::length);
  // The corner (1,1,1) is a point of the path; then the face x = 1, 135 degrees from the
  // incoming ray on each side: 45 + atan(4/7) degrees below the edge towards -y.
  REQUIRE(path.points.size() == 3);
  CHECK(path.points[1].xyz == Vec3{1.0, 1.0, 1.0});
  const double r = 1.2 - std::sqrt(0.65), beta = pi / 4 + std::atan2(0.4, 0.7);
  const Vec3 expected{1.0, 1.0 - r * std::cos(beta), 1.0 - r * std::sin(beta)};
  const Vec3 end = path.points.back().xyz;
  MESSAGE("cube corner: end (" << end.x << ", " << end.y << ", " << end.z << ")");
  CHECK(norm(end - expected) < 1e-14);
  CHECK(norm(end - Vec3{1.0, 0.896, 0.620}) < 1e-3);

  // Traced back with the reversed end direction it passes the corner again and returns.
  const Vec3 back = normalize(path.points[1].xyz - end);
  const GeodesicPath reverse = trace_straightest(m, path.points.back().point, back, {.length = 1.2});
  CHECK(violations(m, reverse, 1.2) == "");
  CHECK(reverse.points.size() == 3);
  CHECK(norm(reverse.points.back().xyz - Vec3{0.3, 0.6, 1.0}) < 1e-14);
}

TEST_CASE("straightest: traced back from its end with the reversed direction a path returns to its start") {
  // Spot (bundled) stands in for the shared bunny: a closed scan of well-shaped triangles; the
  // wingnut's 0.6 degree triangles are the hard case.
  for (const std::string& file : {test::bundled_mesh("spot_low_resolution.obj"), test::test_mesh("wingnut.obj")}) {
    const Model m = load_model(file);
    const double diag = bbox_diagonal(m), h = compute_stats(m.mesh()).mean_edge_length;
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    double worst = 0.0;
    std::size_t used = 0;
    for (int i = 0; i < 200; ++i) {
      const SurfacePoint p = random_seed(m.mesh(), rng, 2);
      const Vec3 n = m.mesh().face_normal(p.face);
      const Vec3 d = normalize(tangential_part(Vec3{u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5}, n));
      const double length = 0.3 * diag;
      const GeodesicPath path = trace_straightest(m, p, d, {.length = length});
      REQUIRE(path.termination == Termination::length);
      const PathPoint& end = path.points.back();
      const PathPoint& before = path.points[path.points.size() - 2];
      if (norm(end.xyz - before.xyz) < 1e-3 * h) continue;  // too short to read the end direction from
      const GeodesicPath reverse = trace_straightest(m, end.point, normalize(before.xyz - end.xyz), {.length = length});
      CHECK(violations(m, reverse, length) == "");
      CHECK(reverse.points.size() == path.points.size());
      worst = std::max(worst, norm(reverse.points.back().xyz - path.points.front().xyz));
      ++used;
    }
    MESSAGE(std::filesystem::path(file).filename().string() << ", " << used << " paths of length 0.3 x diagonal (" << 0.3 * diag / h
                              << " h): worst return error " << worst << " (diagonal " << diag << ")");
    CHECK(used > 190);
    CHECK(worst < 1e-9 * diag);
  }
}

TEST_CASE("straightest: on the 642-vertex sphere paths from vertices follow great circles within a few 1e-3") {
  const Model m = make_model(make_icosphere(3), {.normals = NormalSource::file});
  const double length = std::sqrt(3.0);
  double mean = 0.0, max = 0.0, end = 0.0;
  std::size_t points = 0, paths = 0;
  for (std::size_t v = 0; v < m.mesh().vertex_count(); v += 8) {
    const SurfacePoint p = at_vertex(m.mesh(), Vertex{std::uint32_t(v)});
    const Vec3 x0 = m.mesh().position(Vertex{std::uint32_t(v)});
    for (int k = 0; k < 6; ++k) {
      const Vec3 t0 = normalize(tangential_part(direction_at_angle(m, p, 60.0 * k + 7.0), x0));
      const GeodesicPath path = trace_straightest(m, p, t0, {.length = length});
      REQUIRE(violations(m, path, length) == "");
      // Distance to the great-circle arc cos(s) x0 + sin(s) t0, s in [0, 1.05 L].
      auto distance = [&](const Vec3& x) {
        const double s = std::clamp(std::atan2(dot(x, t0), dot(x, x0)), 0.0, 1.05 * length);
        return norm(x - (std::cos(s) * x0 + std::sin(s) * t0));
      };
      for (const PathPoint& q : path.points) {
        const double e = distance(q.xyz);
        mean += e;
        max = std::max(max, e);
        ++points;
      }
      end += norm(path.points.back().xyz - (std::cos(length) * x0 + std::sin(length) * t0));
      ++paths;
    }
  }
  mean /= double(points);
  end /= double(paths);
  MESSAGE("sphere 642 V, L = sqrt 3, " << paths << " paths: mean deviation " << mean << ", max " << max
                                       << ", mean end distance " << end
                                       << " (geometry-central: 5.3e-3, 4.5e-2, 1.2e-2)");
  // Measured 6.7e-3, 4.3e-2, 1.3e-2. The figures depend on the path set: every vertex along
  // its first edge gives a mean of 2.8e-3.
  CHECK(mean < 8e-3);
  CHECK(max < 5e-2);
  CHECK(end < 1.6e-2);
}

TEST_CASE("straightest: on a flat Moebius strip a geodesic at height c returns at -c after one loop, on the other side") {
  const Model m = model_of(make_folded_moebius(6));
  REQUIRE(!m.mesh().orientable());
  for (double c : {0.37, -0.61, 0.05}) {
    for (double x : {0.3, 1.1}) {
      const SurfacePoint start = locate(m.mesh(), x, c);
      const GeodesicPath once = trace_straightest(m, start, {1.0, 0.0, 0.0}, {.length = 12.0});
      CHECK(violations(m, once, 12.0) == "");
      REQUIRE(once.termination == Termination::length);
      const Vec3 e1 = once.points.back().xyz;
      const Vec3 d1 = normalize(e1 - once.points[once.points.size() - 2].xyz);
      INFO("height ", c, " at x ", x, ": after one loop (", e1.x, ", ", e1.y, ")");
      CHECK(norm(e1 - Vec3{x, -c, 0.0}) < 1e-12);
      CHECK(norm(d1 - Vec3{1.0, 0.0, 0.0}) < 1e-12);
      // The frame carried once round: the same tangent, on the other side of the paper.
      CHECK(norm(once.end_tangent - Vec3{1.0, 0.0, 0.0}) < 1e-12);
      CHECK(norm(once.start_normal + once.end_normal) < 1e-12);
      const GeodesicPath twice = trace_straightest(m, start, {1.0, 0.0, 0.0}, {.length = 24.0});
      CHECK(violations(m, twice, 24.0) == "");
      CHECK(norm(twice.points.back().xyz - Vec3{x, c, 0.0}) < 1e-12);
      CHECK(norm(twice.start_normal - twice.end_normal) < 1e-12);
    }
  }
}

TEST_CASE("straightest: long paths on Moebius strips and Klein bottles end validly") {
  std::vector<Model> models;
  models.push_back(model_of(make_moebius(40, 0.3)));
  // In place of the shared vcglib strips (GPL, not bundled): 80 triangles with every vertex on
  // the boundary, as moebius.ply, but skinnier; 80 columns of 3 rows, as moebius_big.ply.
  models.push_back(model_of(make_moebius(40, 0.6)));
  models.push_back(model_of(make_moebius(80, 0.6, 3)));
  models.push_back(model_of(make_folded_moebius(5)));
  models.push_back(model_of(make_klein_bottle(24, 12)));
  models.push_back(model_of(make_klein_bottle(9, 5)));
  models.push_back(model_of(make_rp2()));
  models.push_back(load_model(test::test_mesh("moebius.obj")));
  for (const Model& m : models) {
    REQUIRE(!m.mesh().orientable());
    const Tally t = stress(m, 60, 8, 50.0, 50.0, 1.0, 3);
    MESSAGE(m.path() << ": " << t.paths << " paths of length 50: " << t.length << " length, " << t.boundary
                   << " boundary, " << t.max_steps << " max_steps, " << t.points << " points");
    CHECK(t.max_steps == 0);
    if (m.mesh().boundary_loop_count() == 0) CHECK(t.length == t.paths);
  }
}

TEST_CASE("straightest: paths end on the boundary of a disc and of the hand's wrist") {
  const Model disc = model_of(make_disc(6, 20));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const double r = 0.9 * std::sqrt(u(rng)), a = 2 * pi * u(rng), b = 2 * pi * u(rng);
    const Vec3 origin{r * std::cos(a), r * std::sin(a), 0.0}, d{std::cos(b), std::sin(b), 0.0};
    const GeodesicPath path = trace_straightest(disc, locate(disc.mesh(), origin.x, origin.y), d, {.length = 5.0});
    CHECK(violations(disc, path, 5.0) == "");
    CHECK(path.termination == Termination::boundary);
    CHECK(line_distance(path.points.back().xyz, origin, d) < 1e-13);
  }

  const Model hand = load_model(test::test_mesh("hand_lowres.obj"));
  std::size_t boundary = 0, tried = 0;
  for (std::size_t e = 0; e < hand.mesh().edge_count(); ++e) {
    const Edge edge{std::uint32_t(e)};
    if (!hand.mesh().is_boundary(edge)) continue;
    // From the face's centroid towards the boundary edge's midpoint.
    const Halfedge h = HalfedgeMesh::halfedge(edge);
    const SurfacePoint p{hand.mesh().face(h), {1.0 / 3, 1.0 / 3, 1.0 / 3}};
    const Vec3 mid = 0.5 * (hand.mesh().position(hand.mesh().tail(h)) + hand.mesh().position(hand.mesh().tip(h)));
    const Vec3 x = flat_point(hand.mesh(), p);
    const GeodesicPath path = trace_straightest(hand, p, mid - x, {.length = 10.0});
    CHECK(violations(hand, path, 10.0) == "");
    CHECK(path.termination == Termination::boundary);
    CHECK(norm(path.points.back().xyz - mid) < 1e-12);
    boundary += path.termination == Termination::boundary;
    ++tried;
  }
  CHECK(tried == 16);
  const Tally t = stress(hand, 50, 8, 0.01, 10.0, bbox_diagonal(hand), 9);
  MESSAGE("hand: " << boundary << " of " << tried << " aimed paths and " << t.boundary << " of " << t.paths
                   << " random ones end on the wrist");
  CHECK(t.boundary > 0);
}

TEST_CASE("straightest: from a boundary vertex phi in [0, pi] fills the wedge, pointing off the mesh is one point") {
  // A straight boundary vertex of a flat grid is read isometrically.
  const Model grid = model_of(make_grid(10));
  const SurfacePoint p = at_vertex(grid.mesh(), Vertex{5});
  REQUIRE(grid.mesh().position(Vertex{5}) == Vec3{5.0, 0.0, 0.0});
  for (double a : {0.0, 0.3, 1.0, pi / 2, 2.5, pi}) {
    const Vec3 d{std::cos(a), std::sin(a), 0.0};
    const GeodesicPath path = trace_straightest(grid, p, d, {.length = 3.0});
    INFO("angle ", a);
    CHECK(violations(grid, path, 3.0) == "");
    CHECK(path.termination == (a == 0.0 || a == pi ? Termination::boundary : Termination::length));
    if (path.termination == Termination::length)
      CHECK(norm(path.points.back().xyz - (Vec3{5.0, 0.0, 0.0} + 3.0 * d)) < 1e-13);
  }
  const GeodesicPath out = trace_straightest(grid, p, {0.3, -1.0, 0.0}, {.length = 1.0});
  CHECK(out.termination == Termination::boundary);
  CHECK(out.points.size() == 1);

  // A boundary vertex of a 16-gon disc: its wedge is 157.5 degrees, phi scales by theta / pi.
  const Model disc = model_of(make_disc(4, 16));
  Vertex v;
  for (std::size_t i = 0; i < disc.mesh().vertex_count(); ++i)
    if (norm(disc.mesh().position(Vertex{std::uint32_t(i)}) - Vec3{1, 0, 0}) < 1e-12) v = Vertex{std::uint32_t(i)};
  REQUIRE(v.valid());
  const Dart sd = disc.mesh().start_dart(v);
  REQUIRE(!sd.flipped);
  const Vec3 e0 = normalize(disc.mesh().position(disc.mesh().tip(sd.h)) - disc.mesh().position(v)), e1 = cross({0, 0, 1}, e0);
  for (double phi : {0.2, 1.0, 2.0, 3.0}) {
    const GeodesicPath in =
        trace_straightest(disc, at_vertex(disc.mesh(), v), std::cos(phi) * e0 + std::sin(phi) * e1, {.length = 3.0});
    CHECK(violations(disc, in, 3.0) == "");
    CHECK(in.termination == Termination::boundary);
    const double psi = phi * (pi - 2 * pi / 16) / pi;
    CHECK(line_distance(in.points.back().xyz, disc.mesh().position(v), std::cos(psi) * e0 + std::sin(psi) * e1) < 1e-13);
  }

  // On a boundary edge: pointing out ends at once, pointing in crosses the disc.
  const Halfedge h = disc.mesh().halfedge(v);
  SurfacePoint edge_point{disc.mesh().face(h), {0.0, 0.0, 0.0}};
  edge_point.bary[disc.mesh().corner_index(h)] = 0.5;
  edge_point.bary[disc.mesh().corner_index(disc.mesh().next(h))] = 0.5;
  REQUIRE(on_boundary(disc.mesh(), edge_point));
  const Vec3 outward = flat_point(disc.mesh(), edge_point);
  const GeodesicPath off = trace_straightest(disc, edge_point, outward, {.length = 1.0});
  CHECK(off.termination == Termination::boundary);
  CHECK(off.points.size() == 1);
  const GeodesicPath across = trace_straightest(disc, edge_point, -outward, {.length = 3.0});
  CHECK(violations(disc, across, 3.0) == "");
  CHECK(across.termination == Termination::boundary);
  CHECK(across.points.size() > 2);
  CHECK(line_distance(across.points.back().xyz, outward, normalize(outward)) < 1e-13);
}

TEST_CASE("straightest: at a vertex phi = 0 leaves along the projected first outgoing edge") {
  const Model m = load_model(test::bundled_mesh("spot_low_resolution.obj"));
  std::size_t checked = 0;
  for (std::size_t i = 0; i < m.mesh().vertex_count(); i += 7) {
    const Vertex v{std::uint32_t(i)};
    const Dart sd = m.mesh().start_dart(v);
    REQUIRE(!sd.flipped);
    const Vec3 n = m.normals().at(m.mesh().face(sd.h), m.mesh().corner_index(sd.h));
    const Vec3 edge = m.mesh().position(m.mesh().tip(sd.h)) - m.mesh().position(v);
    const Vec3 e0 = normalize(tangential_part(edge, n)), e1 = cross(n, e0);
    const SurfacePoint p = at_vertex(m.mesh(), v);
    // The CLI's angle convention is the same frame.
    CHECK(norm(direction_at_angle(m, p, 0.0) - e0) < 1e-12);
    CHECK(norm(direction_at_angle(m, p, 90.0) - e1) < 1e-12);

    // phi = 0: along the edge to its tip vertex.
    const GeodesicPath along = trace_straightest(m, p, e0, {.length = 2 * norm(edge)});
    CHECK(violations(m, along, 2 * norm(edge)) == "");
    REQUIRE(along.points.size() >= 2);
    CHECK(along.points[1].xyz == m.mesh().position(m.mesh().tip(sd.h)));

    // phi inside the first wedge: the first segment makes the angle phi theta / (2 pi) with
    // the edge, in the start dart's face.
    double theta = 0.0, first = -1.0;
    for (Dart d : m.mesh().faces_around(v)) {
      const Face f = m.mesh().face(d.h);
      const int c = m.mesh().corner_index(d.h);
      const auto& k = m.mesh().corners(f);
      const Vec3 a = m.mesh().position(k[(c + 1) % 3]) - m.mesh().position(v),
                 b = m.mesh().position(k[(c + 2) % 3]) - m.mesh().position(v);
      const double angle = std::atan2(norm(cross(a, b)), dot(a, b));
      if (first < 0) first = angle;
      theta += angle;
    }
    const double phi = 0.6 * first * 2 * pi / theta;
    const GeodesicPath into =
        trace_straightest(m, p, std::cos(phi) * e0 + std::sin(phi) * e1, {.length = 1e-3 * norm(edge)});
    REQUIRE(into.points.size() == 2);
    CHECK(into.points[1].point.face == m.mesh().face(sd.h));
    const Vec3 s = into.points[1].xyz - m.mesh().position(v);
    CHECK(std::atan2(norm(cross(s, edge)), dot(s, edge)) == doctest::Approx(0.6 * first).epsilon(1e-9));
    ++checked;
  }
  CHECK(checked > 100);
}

TEST_CASE("straightest: at Moebius boundary vertices, flipped start darts included, phi turns from e0 towards e1") {
  const Model m = model_of(make_moebius(40, 0.3));
  std::size_t flipped = 0, plain = 0;
  for (std::size_t i = 0; i < m.mesh().vertex_count(); ++i) {
    const Vertex v{std::uint32_t(i)};
    REQUIRE(m.mesh().is_boundary(v));
    const Dart sd = m.mesh().start_dart(v);
    const Vec3 n = m.normals().at(m.mesh().face(sd.h), m.mesh().corner_index(sd.h));
    const Vec3 x = m.mesh().position(v), edge = m.mesh().position(m.mesh().tip(sd.h)) - x;
    const Vec3 e0 = normalize(tangential_part(edge, n)), e1 = cross(n, e0);
    double theta = 0.0, first = -1.0;
    for (Dart d : m.mesh().faces_around(v)) {
      const auto& k = m.mesh().corners(m.mesh().face(d.h));
      const int c = m.mesh().corner_index(d.h);
      const Vec3 a = m.mesh().position(k[(c + 1) % 3]) - x, b = m.mesh().position(k[(c + 2) % 3]) - x;
      const double angle = std::atan2(norm(cross(a, b)), dot(a, b));
      if (first < 0) first = angle;
      theta += angle;
    }
    const SurfacePoint p = at_vertex(m.mesh(), v);
    auto trace_at = [&](double phi) {
      return trace_straightest(m, p, std::cos(phi) * e0 + std::sin(phi) * e1, {.length = 1e-3 * norm(edge)});
    };
    // Half-way into the start dart's face: the angle from its edge is phi theta / pi.
    const double phi = 0.5 * first * pi / theta;
    const GeodesicPath into = trace_at(phi);
    REQUIRE(into.points.size() == 2);
    CHECK(into.points[1].point.face == m.mesh().face(sd.h));
    const Vec3 s = into.points[1].xyz - x;
    CHECK(std::atan2(norm(cross(s, edge)), dot(s, edge)) == doctest::Approx(0.5 * first).epsilon(1e-9));
    // The wedge spans phi in [(first - theta) pi / theta, first pi / theta] (flipped: the start
    // dart's edge lies inside it) or [0, pi].
    const double lo = sd.flipped ? (first - theta) * pi / theta : 0.0, hi = lo + pi;
    CHECK(trace_at(hi + 1e-3).points.size() == 1);
    CHECK(trace_at(lo - 1e-3).points.size() == 1);
    CHECK(trace_at(hi - 1e-3).points.size() == 2);
    CHECK(trace_at(lo + 1e-3).points.size() == 2);
    (sd.flipped ? flipped : plain) += 1;
  }
  CHECK(flipped > 0);
  CHECK(plain > 0);
}

TEST_CASE("straightest: every real mesh, 50 seeds x 8 directions up to 10 diagonals, ends validly") {
  if (test::skip_without_shared_meshes()) return;
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(test::shared_mesh("")))
    if (e.path().extension() == ".obj" || e.path().extension() == ".ply" || e.path().extension() == ".off")
      files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  REQUIRE(files.size() >= 19);
  for (const std::string& file : files) {
    const Model m = load_model(file, {.split_nonmanifold = true});
    const double diag = bbox_diagonal(m);
    const Tally t = stress(m, 50, 8, 0.01, 10.0, diag, 17);
    MESSAGE(std::filesystem::path(file).filename().string()
            << ": " << t.length << " length, " << t.boundary << " boundary, " << t.max_steps << " max_steps of "
            << t.paths << "; " << double(t.points) / double(t.paths) << " points and "
            << 1e6 * t.seconds / double(t.paths) << " us per path, " << 1e9 * t.seconds / double(t.points)
            << " ns per point");
    CHECK(t.max_steps == 0);
    CHECK(t.length + t.boundary == t.paths);
  }
}

TEST_CASE("straightest: paths started along the edges of the skinny wingnut (0.6 degree angles) run on") {
  const Model m = load_model(test::test_mesh("wingnut.obj"));
  const double diag = bbox_diagonal(m);
  std::size_t paths = 0;
  for (std::size_t i = 0; i < m.mesh().vertex_count(); i += 3) {
    const SurfacePoint p = at_vertex(m.mesh(), Vertex{std::uint32_t(i)});
    for (double degrees : {0.0, 1e-7, 180.0, 359.9999999}) {
      const GeodesicPath path = trace_straightest(m, p, direction_at_angle(m, p, degrees), {.length = diag});
      INFO("vertex ", i, " at ", degrees, " degrees");
      CHECK(violations(m, path, diag) == "");
      CHECK(path.termination == Termination::length);
      ++paths;
    }
  }
  CHECK(paths > 4000);
}

TEST_CASE("straightest: the face-visit guard and bad input") {
  const Model m = make_model(make_icosphere(2));
  const SurfacePoint p{Face{0}, {0.2, 0.3, 0.5}};
  const Vec3 n = m.mesh().face_normal(p.face);
  const Vec3 d = normalize(tangential_part({1.0, 0.2, 0.1}, n));
  const GeodesicPath guarded = trace_straightest(m, p, d, {.length = 100.0, .max_steps = 5});
  CHECK(guarded.termination == Termination::max_steps);
  CHECK(guarded.steps == 5);
  CHECK(violations(m, guarded, 100.0) == "");
  // The automatic guard lets a path wind around the sphere many times.
  const GeodesicPath winding = trace_straightest(m, p, d, {.length = 1000.0});
  CHECK(winding.termination == Termination::length);

  CHECK_THROWS_AS(trace_straightest(m, p, d, {.length = 0.0}), InputError);
  CHECK_THROWS_AS(trace_straightest(m, p, d, {.length = -1.0}), InputError);
  CHECK_THROWS_AS(trace_straightest(m, p, d, {.length = std::nan("")}), InputError);
  CHECK_THROWS_AS(trace_straightest(m, p, {std::nan(""), 0.0, 0.0}, {.length = 1.0}), InputError);
  CHECK_THROWS_AS(trace_straightest(m, p, {0.0, 0.0, 0.0}, {.length = 1.0}), InputError);
  CHECK_THROWS_AS(trace_straightest(m, p, n, {.length = 1.0}), InputError);
  const SurfacePoint v = at_vertex(m.mesh(), Vertex{0});
  CHECK_THROWS_AS(trace_straightest(m, v, m.mesh().position(Vertex{0}), {.length = 1.0}), InputError);
  CHECK_THROWS_AS(trace_straightest(m, {Face{9999}, {1.0, 0.0, 0.0}}, d, {.length = 1.0}), InputError);
  CHECK_THROWS_AS(trace_straightest(m, {Face{0}, {0.5, 0.6, 0.0}}, d, {.length = 1.0}), InputError);
}
