// accel/: the exact closest point on a triangle, and TriangleScene's closest-point and ray
// queries, each checked against a brute-force double-precision oracle.
#include <doctest/doctest.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "geotrace/accel/closest_point.h"
#include "geotrace/accel/embree_scene.h"
#include "geotrace/mesh/errors.h"
#include "geotrace/mesh/generators.h"
#include "geotrace/mesh/vec3.h"
#include "support.h"

using geotrace::ClosestOnTriangle;
using geotrace::TriangleScene;
using geotrace::Vec3;

namespace {

using Triangle = std::array<std::uint32_t, 3>;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Soup {
  std::vector<Vec3> positions;
  std::vector<Triangle> triangles;
};

class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(engine_);
  }
  Vec3 in_box(double half) {
    return {uniform(-half, half), uniform(-half, half), uniform(-half, half)};
  }
  Vec3 direction() {
    for (;;) {
      const Vec3 v = in_box(1.0);
      if (const double n = geotrace::norm(v); n > 0.1 && n < 1.0) return v / n;
    }
  }
  std::size_t index(std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(engine_);
  }

 private:
  std::mt19937_64 engine_;
};

// Icosahedron, each face split into four `levels` times, vertices pushed onto the unit sphere.
Soup make_icosphere(int levels) {
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  Soup s;
  s.positions = {{-1, g, 0},  {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
                 {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
  s.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& p : s.positions) p = geotrace::normalize(p);
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoint;
    auto mid = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::minmax(a, b);
      const auto [it, fresh] = midpoint.try_emplace(key, std::uint32_t(s.positions.size()));
      if (fresh) s.positions.push_back(geotrace::normalize(s.positions[a] + s.positions[b]));
      return it->second;
    };
    std::vector<Triangle> finer;
    for (const auto& [a, b, c] : s.triangles) {
      const std::uint32_t ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
      finer.insert(finer.end(), {Triangle{a, ab, ca}, {b, bc, ab}, {c, ca, bc}, {ab, bc, ca}});
    }
    s.triangles = std::move(finer);
  }
  return s;
}

// Just the `v` and `f` lines of an OBJ file (polygons fanned, `a/b/c` corners cut at the slash).
Soup read_obj_vf(const std::string& path) {
  std::ifstream in(path);
  REQUIRE_MESSAGE(in, "cannot open " << path);
  Soup s;
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string tag;
    words >> tag;
    if (tag == "v") {
      Vec3 p;
      words >> p.x >> p.y >> p.z;
      s.positions.push_back(p);
    } else if (tag == "f") {
      std::vector<std::uint32_t> corners;
      for (std::string corner; words >> corner;)
        corners.push_back(std::uint32_t(std::stoul(corner)) - 1);
      for (std::size_t k = 1; k + 1 < corners.size(); ++k)
        s.triangles.push_back({corners[0], corners[k], corners[k + 1]});
    }
  }
  return s;
}

std::array<Vec3, 3> corners(const Soup& s, std::uint32_t face) {
  const Triangle& t = s.triangles[face];
  return {s.positions[t[0]], s.positions[t[1]], s.positions[t[2]]};
}

ClosestOnTriangle closest_on_face(const Soup& s, const Vec3& p, std::uint32_t face) {
  const auto [a, b, c] = corners(s, face);
  return geotrace::closest_point_on_triangle(p, a, b, c);
}

// Brute force: every face, smallest distance, lowest face among equals.
std::pair<std::uint32_t, double> brute_closest(const Soup& s, const Vec3& p) {
  std::pair<std::uint32_t, double> best{0, kInf};
  for (std::uint32_t f = 0; f < s.triangles.size(); ++f)
    if (const double d2 = closest_on_face(s, p, f).distance2; d2 < best.second) best = {f, d2};
  return {best.first, std::sqrt(best.second)};
}

// Möller–Trumbore in double, accepting hits up to `slack` outside the triangle (in bary).
std::optional<double> ray_triangle(const Vec3& o, const Vec3& d, const std::array<Vec3, 3>& tri,
                                   double slack) {
  const Vec3 e1 = tri[1] - tri[0], e2 = tri[2] - tri[0];
  const Vec3 pv = geotrace::cross(d, e2);
  const double det = geotrace::dot(e1, pv);
  if (det == 0.0) return std::nullopt;
  const Vec3 tv = o - tri[0];
  const double u = geotrace::dot(tv, pv) / det;
  const Vec3 qv = geotrace::cross(tv, e1);
  const double v = geotrace::dot(d, qv) / det;
  if (u < -slack || v < -slack || u + v > 1.0 + slack) return std::nullopt;
  return geotrace::dot(e2, qv) / det;
}

// Brute force: the first hit with t in [tmin, tmax] over every face (`slack` as for ray_triangle).
std::optional<std::pair<std::uint32_t, double>> brute_ray(const Soup& s, const Vec3& o,
                                                          const Vec3& d, double tmin, double tmax,
                                                          double slack = 0.0) {
  std::optional<std::pair<std::uint32_t, double>> best;
  for (std::uint32_t f = 0; f < s.triangles.size(); ++f) {
    const auto t = ray_triangle(o, d, corners(s, f), slack);
    if (t && *t >= tmin && *t <= tmax && (!best || *t < best->second)) best = {{f, *t}};
  }
  return best;
}

double bary_sum(const std::array<double, 3>& b) { return b[0] + b[1] + b[2]; }
double bary_min(const std::array<double, 3>& b) { return std::min({b[0], b[1], b[2]}); }
Vec3 from_bary(const std::array<Vec3, 3>& tri, const std::array<double, 3>& b) {
  return b[0] * tri[0] + b[1] * tri[1] + b[2] * tri[2];
}

// Which of the seven Voronoi regions an answer lies in, read from its bary: 0 the face,
// 1 + k the edge opposite corner k, 4 + k corner k.
int region_of(const std::array<double, 3>& b) {
  const int zeros = (b[0] == 0.0) + (b[1] == 0.0) + (b[2] == 0.0);
  if (zeros == 0) return 0;
  for (int k = 0; k < 3; ++k)
    if (zeros == 1 && b[k] == 0.0) return 1 + k;
  for (int k = 0; k < 3; ++k)
    if (b[k] == 1.0) return 4 + k;
  return -1;
}

// Scene answers must match brute force: distance to 1e-12 relative (plus the rounding of the
// coordinates, for points on the surface), and the face unless another face is as close.
void check_closest_against_brute_force(const Soup& soup, const TriangleScene& scene,
                                       const std::vector<Vec3>& points) {
  double extent = 0.0;
  for (const auto& p : soup.positions)
    extent = std::max({extent, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
  int face_differs = 0;
  for (const Vec3& p : points) {
    const auto brute = brute_closest(soup, p);
    const std::uint32_t face = brute.first;
    const double distance = brute.second;
    const auto found = scene.closest_point(p);
    REQUIRE(found);
    INFO("p = (" << p.x << ", " << p.y << ", " << p.z << "), brute face " << face << ", scene face "
                 << found->face);
    const double tolerance = 1e-12 * distance + 1e-15 * extent;
    CHECK(std::abs(found->distance - distance) <= tolerance);
    if (found->face != face) {
      ++face_differs;
      CHECK(std::abs(std::sqrt(closest_on_face(soup, p, found->face).distance2) - distance) <=
            tolerance);
    }
    const auto tri = corners(soup, found->face);
    CHECK(bary_min(found->bary) >= 0.0);
    CHECK(std::abs(bary_sum(found->bary) - 1.0) <= 1e-15);
    CHECK(geotrace::norm(from_bary(tri, found->bary) - found->point) <= 1e-14 * extent);
    CHECK(std::abs(geotrace::norm(p - found->point) - found->distance) <= tolerance);
  }
  MESSAGE(face_differs << " of " << points.size() << " points had an equidistant face");
}

// Points around the unit icosphere: near the surface, inside, far out, at vertices, near edges.
std::vector<Vec3> sphere_queries(const Soup& sphere, std::uint64_t seed) {
  Random random(seed);
  std::vector<Vec3> points;
  for (int i = 0; i < 500; ++i)
    points.push_back(random.direction() * (1.0 + random.uniform(-1e-2, 1e-2)));
  for (int i = 0; i < 500; ++i) points.push_back(random.direction() * random.uniform(0.0, 1.5));
  for (int i = 0; i < 500; ++i) points.push_back(random.direction() * random.uniform(2.0, 100.0));
  for (int i = 0; i < 250; ++i)
    points.push_back(sphere.positions[random.index(sphere.positions.size())]);
  for (int i = 0; i < 250; ++i) {
    const auto tri = corners(sphere, std::uint32_t(random.index(sphere.triangles.size())));
    points.push_back(0.5 * (tri[0] + tri[1]) * random.uniform(0.9, 1.1));
  }
  return points;
}

}  // namespace

TEST_CASE(
    "closest_point_on_triangle matches a dense sampling oracle in all seven Voronoi regions, "
    "skinny triangles included") {
  Random random(7);
  struct Case {
    std::string kind;
    std::array<Vec3, 3> tri;
  };
  std::vector<Case> cases;
  for (int i = 0; i < 8; ++i)
    cases.push_back({"random", {random.in_box(1), random.in_box(1), random.in_box(1)}});
  for (const double height : {1e-2, 1e-4, 1e-6}) {
    // A needle (apex far beyond a short base) and a sliver (apex almost on the long base).
    const Vec3 a = random.in_box(1), b = a + random.direction() * 2.0;
    const Vec3 off = geotrace::normalize(geotrace::cross(b - a, random.direction())) * height;
    cases.push_back({"needle", {a, a + off * 2.0 + random.direction() * height, b}});
    cases.push_back({"sliver", {a, b, 0.4 * a + 0.6 * b + off}});
  }

  const int n = 300;  // oracle grid: n + 1 samples along each edge, (n + 1)(n + 2) / 2 in all
  for (const Case& test : cases) {
    const std::array<Vec3, 3>& tri = test.tri;
    const auto& [a, b, c] = tri;
    CAPTURE(test.kind);
    // Rounding in the corner differences tilts a skinny triangle's computed plane by about
    // eps * extent / height; answers may be off by that much times the distance.
    const double extent = std::max({geotrace::norm(a), geotrace::norm(b), geotrace::norm(c)});
    const Vec3 normal = geotrace::normalize(geotrace::cross(b - a, c - a));
    const double longest =
        std::max({geotrace::norm(b - a), geotrace::norm(c - b), geotrace::norm(a - c)});
    const double conditioning = extent * longest / geotrace::norm(geotrace::cross(b - a, c - a));
    std::vector<Vec3> samples;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j)
        samples.push_back(from_bary(tri, {double(n - i - j) / n, double(i) / n, double(j) / n}));

    // Points built to lie in a known region: 0 face, 1 + k edge opposite corner k, 4 + k corner k.
    std::vector<std::pair<Vec3, int>> queries;
    for (int q = 0; q < 40; ++q) {
      const double h = random.uniform(-1, 1), r = random.uniform(0.01, 1);
      const double u = random.uniform(0.05, 0.9), v = random.uniform(0.05, 0.95 - u);
      queries.push_back({from_bary(tri, {1 - u - v, u, v}) + h * normal, 0});
      for (int k = 0; k < 3; ++k) {
        const Vec3 &p0 = tri[(k + 1) % 3], &p1 = tri[(k + 2) % 3], &opposite = tri[k];
        Vec3 out = geotrace::normalize(geotrace::cross(p1 - p0, normal));
        if (geotrace::dot(opposite - p0, out) > 0) out = -out;
        queries.push_back(
            {p0 + random.uniform(0.05, 0.95) * (p1 - p0) + r * out + h * normal, 1 + k});
        const Vec3 away =
            -(geotrace::normalize(p0 - opposite) + geotrace::normalize(p1 - opposite));
        queries.push_back({opposite + r * geotrace::normalize(away) + h * normal, 4 + k});
      }
    }
    for (int q = 0; q < 40; ++q) queries.push_back({random.in_box(2), -1});

    std::array<int, 7> hits{};
    for (const auto& query : queries) {
      const Vec3& p = query.first;
      const int expected = query.second;
      const ClosestOnTriangle got = geotrace::closest_point_on_triangle(p, a, b, c);
      CAPTURE(expected);
      const int region = region_of(got.bary);
      REQUIRE(region >= 0);
      ++hits[region];
      if (expected >= 0) CHECK(region == expected);
      CHECK(bary_min(got.bary) >= 0.0);
      CHECK(std::abs(bary_sum(got.bary) - 1.0) <= 1e-15);
      CHECK(geotrace::norm(from_bary(tri, got.bary) - got.point) <= 4e-15);
      CHECK(got.distance2 == geotrace::norm2(p - got.point));
      // Exact optimality: p - x makes a non-acute angle with every corner seen from x.
      const double tolerance =
          1e-12 + 1e-15 * conditioning * longest * (1 + std::sqrt(got.distance2));
      for (const Vec3& corner : tri)
        CHECK(geotrace::dot(p - got.point, corner - got.point) <= tolerance);
      double oracle = kInf;
      for (const Vec3& s : samples) oracle = std::min(oracle, geotrace::norm2(p - s));
      const double distance = std::sqrt(got.distance2);
      CHECK(distance <= std::sqrt(oracle) + 1e-12);
      CHECK(std::sqrt(oracle) - distance <= longest / n);
    }
    for (int region = 0; region < 7; ++region) CHECK_MESSAGE(hits[region] > 0, "region " << region);
  }
}

TEST_CASE("closest_point_on_triangle treats zero-area triangles as their segment or point") {
  const Vec3 a{0, 0, 0}, b{2, 0, 0}, mid{1, 0, 0};
  for (const auto& [u, v, w] : {std::array<Vec3, 3>{a, b, mid}, {a, a, b}, {a, a, a}}) {
    const Vec3 p{0.5, 1, 1};
    const ClosestOnTriangle got = geotrace::closest_point_on_triangle(p, u, v, w);
    const bool point_triangle = u == w;
    CHECK(got.point == (point_triangle ? a : Vec3{0.5, 0, 0}));
    CHECK(got.distance2 == doctest::Approx(point_triangle ? 2.25 : 2.0));
    CHECK(bary_min(got.bary) >= 0.0);
    CHECK(bary_sum(got.bary) == doctest::Approx(1.0));
  }
}

TEST_CASE("closest_point_on_triangle returns corners exactly in vertex regions") {
  const Vec3 a{0.1, 0.2, 0.3}, b{1.7, 0.1, -0.3}, c{0.3, 1.9, 0.7};
  const auto got = geotrace::closest_point_on_triangle(b + Vec3{3, -1, 0}, a, b, c);
  CHECK(got.point == b);
  CHECK(got.bary == std::array<double, 3>{0.0, 1.0, 0.0});
}

TEST_CASE("TriangleScene::closest_point equals brute force on an icosphere, near and far") {
  const Soup sphere = make_icosphere(3);
  const TriangleScene scene(sphere.positions, sphere.triangles);
  CHECK(scene.face_count() == sphere.triangles.size());
  check_closest_against_brute_force(sphere, scene, sphere_queries(sphere, 11));
}

TEST_CASE(
    "TriangleScene::closest_point stays exact on an icosphere far from the origin, where float "
    "rounding is coarse") {
  const Vec3 offset{1e5, -7e4, 3e4};  // float spacing there is about 1e-2
  Soup sphere = make_icosphere(3);
  std::vector<Vec3> points = sphere_queries(sphere, 41);
  for (auto& p : sphere.positions) p += offset;
  for (auto& p : points) p += offset;
  const TriangleScene scene(sphere.positions, sphere.triangles);
  check_closest_against_brute_force(sphere, scene, points);
}

TEST_CASE("TriangleScene::closest_point equals brute force on spot, near and far") {
  // Spot (bundled, 1654 faces) spans about the same box as the shared bunny it replaces.
  const Soup spot = read_obj_vf(geotrace::test::bundled_mesh("spot_low_resolution.obj"));
  REQUIRE(spot.triangles.size() == 1654);
  const TriangleScene scene(spot.positions, spot.triangles);
  Random random(13);
  std::vector<Vec3> points;
  for (int i = 0; i < 800; ++i)
    points.push_back(spot.positions[random.index(spot.positions.size())] +
                     random.direction() * std::pow(10.0, random.uniform(-6, -1)));
  for (int i = 0; i < 800; ++i) points.push_back(random.in_box(1.5));
  for (int i = 0; i < 400; ++i)
    points.push_back(random.direction() * std::pow(10.0, random.uniform(1, 3)));
  for (std::size_t i = 0; i < 200; ++i) {  // some exactly on the surface
    const double u = random.uniform(0, 1), v = random.uniform(0, 1 - u);
    points[i] = from_bary(corners(spot, std::uint32_t(random.index(spot.triangles.size()))),
                          {1 - u - v, u, v});
  }
  check_closest_against_brute_force(spot, scene, points);
}

TEST_CASE(
    "TriangleScene::closest_point keeps a face exactly at the search radius and nothing beyond") {
  const Soup sphere = make_icosphere(2);
  const TriangleScene scene(sphere.positions, sphere.triangles);
  Random random(43);
  for (int i = 0; i < 200; ++i) {
    const Vec3 p = random.direction() * random.uniform(0.5, 3.0);
    const auto unbounded = scene.closest_point(p);
    REQUIRE(unbounded);
    const double below = std::nextafter(unbounded->distance, 0.0);
    CHECK(scene.closest_point(p, below) == std::nullopt);
    const auto at_radius = scene.closest_point(p, unbounded->distance);
    REQUIRE(at_radius);
    CHECK(at_radius->face == unbounded->face);
    CHECK(at_radius->distance == unbounded->distance);
  }
  const Vec3 p{0.3, 2.5, -0.4};
  CHECK(scene.closest_point(p, 0.0) == std::nullopt);
  CHECK(scene.closest_point(p, -1.0) == std::nullopt);
}

TEST_CASE("TriangleScene queries return nullopt for an empty mesh and for NaN or infinite input") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const TriangleScene empty({}, {});
  CHECK(empty.face_count() == 0);
  CHECK(empty.closest_point({0, 0, 0}) == std::nullopt);
  CHECK(empty.intersect({0, 0, 5}, {0, 0, -1}, 0, kInf) == std::nullopt);
  CHECK(empty.intersect_fast({0, 0, 5}, {0, 0, -1}, 0, kInf) == std::nullopt);

  const Soup sphere = make_icosphere(1);
  const TriangleScene scene(sphere.positions, sphere.triangles);
  CHECK(scene.closest_point({nan, 0, 0}) == std::nullopt);
  CHECK(scene.closest_point({0, kInf, 0}) == std::nullopt);
  CHECK(scene.closest_point({0, 0, 2}, nan) == std::nullopt);
  for (const auto& [o, d] : {std::pair<Vec3, Vec3>{{nan, 0, 5}, {0, 0, -1}},
                             {{0, 0, 5}, {0, nan, -1}},
                             {{0, 0, 5}, {0, 0, 0}},
                             {{0, 0, kInf}, {0, 0, -1}}}) {
    CHECK(scene.intersect(o, d, 0, kInf) == std::nullopt);
    CHECK(scene.intersect_fast(o, d, 0, kInf) == std::nullopt);
  }
  CHECK(scene.intersect({0, 0, 5}, {0, 0, -1}, nan, kInf) == std::nullopt);
  CHECK(scene.intersect({0, 0, 5}, {0, 0, -1}, 3, 2) == std::nullopt);
}

TEST_CASE("TriangleScene rejects bad vertices and indices with InputError, naming the element") {
  const std::vector<Vec3> positions{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const std::vector<Triangle> out_of_range{{0, 1, 3}};
  CHECK_THROWS_WITH_AS(TriangleScene(positions, out_of_range), doctest::Contains("triangle 0"),
                       geotrace::InputError);
  std::vector<Vec3> nan_vertex = positions;
  nan_vertex[2].y = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Triangle> one{{0, 1, 2}};
  CHECK_THROWS_WITH_AS(TriangleScene(nan_vertex, one), doctest::Contains("vertex 2"),
                       geotrace::InputError);
  std::vector<Vec3> huge = positions;
  huge[1].x = 1e30;
  CHECK_THROWS_AS(TriangleScene(huge, one), geotrace::InputError);
}

TEST_CASE("EmbreeDevice creation failure throws geotrace::Error naming the config") {
  CHECK_THROWS_WITH_AS(geotrace::EmbreeDevice("threads=abc"), doctest::Contains("threads=abc"),
                       geotrace::Error);
  const geotrace::EmbreeDevice device;
  CHECK(device.handle() != nullptr);
  CHECK_NOTHROW(device.check("nothing"));
}

TEST_CASE("TriangleScene and EmbreeDevice are move-only and a moved scene still answers") {
  static_assert(!std::is_copy_constructible_v<TriangleScene> &&
                std::is_nothrow_move_constructible_v<TriangleScene>);
  static_assert(!std::is_copy_constructible_v<geotrace::EmbreeDevice> &&
                std::is_nothrow_move_constructible_v<geotrace::EmbreeDevice>);
  const Soup sphere = make_icosphere(2);
  TriangleScene first(sphere.positions, sphere.triangles);
  const auto before = first.closest_point({0, 0, 3});
  TriangleScene moved(std::move(first));
  TriangleScene assigned({}, {});
  assigned = std::move(moved);
  const auto after = assigned.closest_point({0, 0, 3});
  REQUIRE(before);
  REQUIRE(after);
  CHECK(after->face == before->face);
  CHECK(after->distance == before->distance);
  CHECK(assigned.intersect({0, 0, 3}, {0, 0, -1}, 0, kInf));
}

TEST_CASE("TriangleScene::intersect hits an icosphere from outside like a brute-force ray oracle") {
  const Soup sphere = make_icosphere(4);
  const TriangleScene scene(sphere.positions, sphere.triangles);
  double inradius = 1.0;  // the flat mesh lies between this and the unit sphere
  for (std::uint32_t f = 0; f < sphere.triangles.size(); ++f) {
    const auto [a, b, c] = corners(sphere, f);
    inradius = std::min(
        inradius, std::abs(geotrace::dot(a, geotrace::normalize(geotrace::cross(b - a, c - a)))));
  }
  Random random(17);
  int face_differs = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 origin = random.direction() * random.uniform(1.5, 10.0);
    const Vec3 dir = -origin * random.uniform(0.1, 3.0);  // toward the centre, not unit length
    const double length = geotrace::norm(dir), r = geotrace::norm(origin);
    const auto hit = scene.intersect(origin, dir, 0.0, kInf);
    const auto oracle = brute_ray(sphere, origin, dir, 0.0, kInf);
    REQUIRE(hit);
    REQUIRE(oracle);
    CHECK(hit->t * length >= r - 1.0 - 1e-12);
    CHECK(hit->t * length <= r - inradius + 1e-12);
    CHECK(std::abs(hit->t - oracle->second) <= 1e-12 * oracle->second);
    if (hit->face != oracle->first) {
      ++face_differs;  // the ray crosses a shared edge: the scene's face must be hit there too
      const auto t = ray_triangle(origin, dir, corners(sphere, hit->face), 1e-9);
      REQUIRE(t);
      CHECK(std::abs(*t - oracle->second) <= 1e-12 * oracle->second);
    }
    const auto tri = corners(sphere, hit->face);
    CHECK(std::abs(bary_sum(hit->bary) - 1.0) <= 1e-15);
    CHECK(bary_min(hit->bary) >= -1e-9);
    CHECK(geotrace::norm(hit->point - (origin + hit->t * dir)) <= 1e-14 * r);
    CHECK(geotrace::norm(from_bary(tri, hit->bary) - hit->point) <= 1e-12);

    const auto fast = scene.intersect_fast(origin, dir, 0.0, kInf);
    REQUIRE(fast);
    CHECK(std::abs(fast->t - hit->t) <= 1e-5 * hit->t);
    CHECK(geotrace::norm(fast->point - hit->point) <= 1e-5 * r);
    CHECK(std::abs(bary_sum(fast->bary) - 1.0) <= 1e-6);
    CHECK(geotrace::norm(from_bary(corners(sphere, fast->face), fast->bary) - fast->point) <= 1e-5);
  }
  CHECK(face_differs <= 2);
}

TEST_CASE(
    "TriangleScene::intersect gives valid double hits for rays aimed exactly at vertices and "
    "edge midpoints") {
  const Soup sphere = make_icosphere(3);
  const TriangleScene scene(sphere.positions, sphere.triangles);
  Random random(19);
  for (int i = 0; i < 1000; ++i) {
    const auto tri = corners(sphere, std::uint32_t(random.index(sphere.triangles.size())));
    const Vec3 target = i % 2 ? tri[0] : 0.5 * (tri[0] + tri[1]);
    const Vec3 origin = target * 3.0 + random.direction() * 0.5;
    const Vec3 dir = target - origin;
    const auto hit = scene.intersect(origin, dir, 0.0, kInf);
    const auto oracle = brute_ray(sphere, origin, dir, 0.0, kInf, 1e-12);  // watertight at vertices
    REQUIRE(hit);
    REQUIRE(oracle);
    CHECK(std::abs(hit->t - oracle->second) <= 1e-12);
    CHECK(std::abs(hit->t - 1.0) <= 1e-12);
    CHECK(bary_min(hit->bary) >= 0.0);
    CHECK(ray_triangle(origin, dir, corners(sphere, hit->face), 1e-9));
  }
}

TEST_CASE(
    "TriangleScene::intersect returns the face hit in double when a ray passes within float "
    "rounding of an edge") {
  const Soup sphere = make_icosphere(3);
  const TriangleScene scene(sphere.positions, sphere.triangles);
  Random random(37);
  int float_face_wrong = 0;
  for (int i = 0; i < 2000; ++i) {
    // Aim 1e-11 .. 1e-7 to either side of an edge: Embree's float test cannot tell the sides apart.
    const auto tri = corners(sphere, std::uint32_t(random.index(sphere.triangles.size())));
    const Vec3 edge = tri[1] - tri[0];
    Vec3 inward = geotrace::cross(geotrace::cross(edge, tri[2] - tri[0]), edge);
    inward = geotrace::normalize(inward) * (i % 2 ? 1.0 : -1.0) *
             std::pow(10.0, random.uniform(-11, -7));
    const Vec3 target = tri[0] + random.uniform(0.1, 0.9) * edge + inward;
    const Vec3 origin = target * 3.0 + random.direction() * 0.5;
    const Vec3 dir = target - origin;
    const auto hit = scene.intersect(origin, dir, 0.0, kInf);
    const auto oracle = brute_ray(sphere, origin, dir, 0.0, kInf);
    REQUIRE(hit);
    REQUIRE(oracle);
    CHECK(hit->face == oracle->first);
    CHECK(std::abs(hit->t - oracle->second) <= 1e-12);
    CHECK(bary_min(hit->bary) >= 0.0);
    float_face_wrong += scene.intersect_fast(origin, dir, 0.0, kInf)->face != oracle->first;
  }
  MESSAGE("Embree's float face differed from the double one for " << float_face_wrong
                                                                  << " of 2000 rays");
  CHECK(float_face_wrong > 0);
}

TEST_CASE("TriangleScene::intersect respects tmin and tmax and misses rays pointing away") {
  const Soup sphere = make_icosphere(3);
  const TriangleScene scene(sphere.positions, sphere.triangles);
  Random random(23);
  for (int i = 0; i < 200; ++i) {
    const Vec3 origin = random.direction() * 4.0;
    const Vec3 dir = -origin / 4.0;  // unit length, so t is a distance
    const auto near_side = scene.intersect(origin, dir, 0.0, kInf);
    REQUIRE(near_side);
    CHECK(scene.intersect(origin, -dir, 0.0, kInf) == std::nullopt);
    CHECK(scene.intersect_fast(origin, -dir, 0.0, kInf) == std::nullopt);
    CHECK(scene.intersect(origin, dir, 0.0, near_side->t * 0.999) == std::nullopt);
    CHECK(scene.intersect_fast(origin, dir, 0.0, near_side->t * 0.999) == std::nullopt);
    const double tmin = near_side->t + 0.1;
    const auto far_side = scene.intersect(origin, dir, tmin, kInf);
    const auto oracle = brute_ray(sphere, origin, dir, tmin, kInf);
    REQUIRE(far_side);
    REQUIRE(oracle);
    CHECK(far_side->t >= 4.0 + 0.99);
    CHECK(far_side->t <= 5.0 + 1e-12);
    CHECK(std::abs(far_side->t - oracle->second) <= 1e-12 * oracle->second);
    const auto fast_far = scene.intersect_fast(origin, dir, tmin, kInf);
    REQUIRE(fast_far);
    CHECK(std::abs(fast_far->t - far_side->t) <= 1e-5);
    CHECK(scene.intersect(origin, dir, tmin, far_side->t * 0.999) == std::nullopt);
    const auto both = scene.intersect(origin, dir, near_side->t, near_side->t);
    REQUIRE(both);  // a one-point range holding the hit
    CHECK(both->t == near_side->t);
  }
}

TEST_CASE("TriangleScene::intersect matches a brute-force ray oracle on spot") {
  const Soup spot = read_obj_vf(geotrace::test::bundled_mesh("spot_low_resolution.obj"));
  const TriangleScene scene(spot.positions, spot.triangles);
  Random random(29);
  int hits = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 origin = random.direction() * 3.0;
    const Vec3 dir = random.in_box(0.6) - origin;
    const auto hit = scene.intersect(origin, dir, 0.0, kInf);
    const auto oracle = brute_ray(spot, origin, dir, 0.0, kInf);
    REQUIRE(hit.has_value() == oracle.has_value());
    if (!hit) continue;
    ++hits;
    CHECK(std::abs(hit->t - oracle->second) <= 1e-12 * oracle->second);
    if (hit->face != oracle->first)
      CHECK(ray_triangle(origin, dir, corners(spot, hit->face), 1e-9));
    CHECK(bary_min(hit->bary) >= 0.0);
  }
  CHECK(hits > 500);  // measured 1233 on spot: most rays meet the oracle on a hit
}

TEST_CASE("TriangleScene queries from many threads equal the sequential answers") {
  const Soup spot = read_obj_vf(geotrace::test::bundled_mesh("spot_low_resolution.obj"));
  const TriangleScene scene(spot.positions, spot.triangles);
  Random random(31);
  std::vector<Vec3> points(20000);
  for (auto& p : points) p = random.in_box(1.5);
  std::vector<TriangleScene::Closest> sequential(points.size()), parallel(points.size());
  std::vector<std::optional<TriangleScene::Hit>> rays_sequential(points.size()),
      rays_parallel(points.size());
  const Vec3 eye{0, 0, 4};
  for (std::size_t i = 0; i < points.size(); ++i) {
    sequential[i] = *scene.closest_point(points[i]);
    rays_sequential[i] = scene.intersect(eye, points[i] - eye, 0.0, kInf);
  }
  // Eight threads even on a small machine; count the ones that took part.
  const tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism, 8);
  tbb::task_arena arena(8);
  tbb::enumerable_thread_specific<int> chunks_per_thread(0);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 16),
                      [&](const auto& range) {
                        ++chunks_per_thread.local();
                        for (std::size_t i = range.begin(); i != range.end(); ++i) {
                          parallel[i] = *scene.closest_point(points[i]);
                          rays_parallel[i] = scene.intersect(eye, points[i] - eye, 0.0, kInf);
                        }
                      });
  });
  MESSAGE(chunks_per_thread.size() << " threads answered queries");
  CHECK(chunks_per_thread.size() > 1);
  int differences = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    differences += parallel[i].face != sequential[i].face ||
                   parallel[i].distance != sequential[i].distance ||
                   parallel[i].point != sequential[i].point;
    differences += rays_parallel[i].has_value() != rays_sequential[i].has_value() ||
                   (rays_parallel[i] && (rays_parallel[i]->face != rays_sequential[i]->face ||
                                         rays_parallel[i]->t != rays_sequential[i]->t));
  }
  CHECK(differences == 0);
}

TEST_CASE("TriangleScene::viewing a half-edge mesh's own arrays answers exactly like a copying scene") {
  const geotrace::TriangleSoup soup = geotrace::make_torus(24, 12, 1.0, 0.4);
  const geotrace::BuiltMesh built = geotrace::test::build_checked(soup);
  const auto& corners = built.mesh.face_corners();
  std::vector<Triangle> triangles;
  for (const auto& c : corners) triangles.push_back({c[0].idx(), c[1].idx(), c[2].idx()});
  const TriangleScene copied(built.mesh.positions(), triangles);
  const TriangleScene viewing = TriangleScene::viewing(built.mesh.positions(), corners);
  REQUIRE(viewing.face_count() == built.mesh.face_count());
  Random random(11);
  for (int i = 0; i < 200; ++i) {
    const Vec3 p = random.in_box(2.0), dir = random.direction();
    const auto a = copied.closest_point(p), b = viewing.closest_point(p);
    REQUIRE(a);
    REQUIRE(b);
    CHECK(b->face == a->face);
    CHECK(b->point == a->point);
    const auto ra = copied.intersect(p, dir, 0.0, kInf), rb = viewing.intersect(p, dir, 0.0, kInf);
    REQUIRE(ra.has_value() == rb.has_value());
    if (ra) CHECK((rb->face == ra->face && rb->t == ra->t && rb->bary == ra->bary));
  }
  // The view checks its input like the copy: a corner out of range is named.
  const std::vector<std::array<geotrace::Vertex, 3>> bad{{geotrace::Vertex(0), geotrace::Vertex(1), geotrace::Vertex(7)}};
  const std::vector<Vec3> three{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  CHECK_THROWS_WITH_AS(TriangleScene::viewing(three, bad), doctest::Contains("triangle 0"), geotrace::InputError);
}
