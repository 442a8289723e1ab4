// The discrete exponential map against the exact geodesic polar coordinates of the unit sphere,
// beyond the injectivity radius, on meshes with boundary, and its OBJ output.
#include <doctest/doctest.h>

#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "geotrace/engine/directions.h"
#include "geotrace/engine/expmap.h"
#include "geotrace/engine/seed.h"
#include "geotrace/formats/expmap_obj.h"
#include "geotrace/mesh/errors.h"
#include "geotrace/mesh/generators.h"
#include "geotrace/mesh/stats.h"
#include "support.h"

using namespace geotrace;

namespace {

Model exact(TriangleSoup soup) { return make_model(std::move(soup), {.normals = NormalSource::file}); }

double mean_edge(const Model& m) { return compute_stats(m.mesh()).mean_edge_length; }

SurfacePoint vertex_seed(const Model& m, std::size_t v) {
  return vertex_point(m, std::uint32_t(v));
}

ExpMap expmap(const Model& m, const SurfacePoint& seed, double radius, int directions, double step) {
  ExpMapOptions options{.radius = radius, .directions = directions};
  options.trace.step = Step::absolute(step);
  options.trace.control = StepControl::fixed;
  return compute_expmap(m, seed, options);
}

// Bilinear interpolation between rays dtheta apart puts a point of the geodesic circle of radius
// rho on the chord between the rays: mid-sector, the unit sphere's circle bulges out of its chord
// by sin(rho) cos(rho) (1 - cos(dtheta / 2)) along the surface, the uv circle by rho (1 - cos(dtheta / 2)).
double interpolation_error(double rho, int directions) {
  return (rho - std::sin(rho) * std::cos(rho)) * (1.0 - std::cos(std::numbers::pi / directions));
}

struct SphereError {
  double max = 0.0, mean = 0.0;
  double excess = 0.0;             // largest error beyond interpolation_error(rho)
  double max_rho_mapped = 0.0;     // largest geodesic distance of a vertex with uv
  double min_rho_unmapped = 1e9;   // smallest of a vertex without
};

// Compares every uv with the exact map of the unit sphere: q at geodesic distance rho = acos(p.q)
// in direction theta (in the seed's frame e0, e1) has uv = rho (cos theta, sin theta).
SphereError sphere_error(const Model& m, std::size_t seed_vertex, const ExpMap& map) {
  const SurfacePoint seed = vertex_seed(m, seed_vertex);
  const Vec3 e0 = direction_at_angle(m, seed, 0.0), e1 = direction_at_angle(m, seed, 90.0);
  const Vec3 p = m.mesh().position(Vertex{std::uint32_t(seed_vertex)});
  SphereError e;
  for (std::size_t v = 0; v < m.mesh().vertex_count(); ++v) {
    const Vec3 q = m.mesh().position(Vertex{std::uint32_t(v)});
    const double rho = std::acos(std::clamp(dot(p, q), -1.0, 1.0));
    if (!map.uv[v]) {
      e.min_rho_unmapped = std::min(e.min_rho_unmapped, rho);
      continue;
    }
    e.max_rho_mapped = std::max(e.max_rho_mapped, rho);
    const Vec3 t = normalize(q - dot(p, q) * p);
    const double error = std::hypot((*map.uv[v])[0] - rho * dot(t, e0), (*map.uv[v])[1] - rho * dot(t, e1));
    e.max = std::max(e.max, error);
    e.mean += error;
    e.excess = std::max(e.excess, error - interpolation_error(rho, int(map.rays.size())));
  }
  e.mean /= double(map.inside);
  return e;
}

}  // namespace

TEST_CASE("on the unit sphere the expmap matches the exact geodesic polar coordinates to the interpolation bound") {
  const Model m = exact(make_icosphere(4));
  const ExpMap map = expmap(m, vertex_seed(m, 100), 1.0, 60, mean_edge(m) / 8);
  const SphereError e = sphere_error(m, 100, map);
  MESSAGE("2562 V, r 1, 60 directions, step h/8: " << map.inside << " vertices with uv, " << map.ambiguous
                                                   << " ambiguous; uv error max " << e.max << ", mean " << e.mean
                                                   << ", beyond the interpolation bound " << e.excess);
  // Measured (2026-12-23): max 2.06e-5, mean 6.98e-6. The bilinear blend between rays 6 degrees
  // apart alone would be off by up to interpolation_error(1, 60) = 7.48e-4 (7.40e-4 measured before
  // the bulge term, docs/mathematics.md §7); the bulge term takes 97 % of it out, leaving the rays'
  // own error and the mesh's (see the convergence test below).
  CHECK(map.ambiguous == 0);
  CHECK(e.max < 4e-5);
  CHECK(e.mean < 1.4e-5);
  CHECK(e.max < 0.1 * interpolation_error(1.0, 60));
  CHECK(e.min_rho_unmapped > 0.95);  // every vertex inside the disc has uv ...
  CHECK(e.max_rho_mapped < 1.05);    // ... and none far outside
}

TEST_CASE("the default expmap (automatic steps, samples h/4 apart) matches the exact map as fixed h/8 steps do") {
  const Model m = exact(make_icosphere(4));
  const ExpMapOptions options{.radius = 1.0, .directions = 60};
  REQUIRE(options.trace.control == StepControl::automatic);
  const ExpMap map = compute_expmap(m, vertex_seed(m, 100), options);
  const SphereError e = sphere_error(m, 100, map);
  std::size_t steps = 0;
  for (const GeodesicPath& ray : map.rays) steps += ray.steps;
  MESSAGE("2562 V, r 1, 60 directions, automatic step: " << steps / map.rays.size() << " steps per ray, " << map.inside
                                                          << " vertices with uv, " << map.ambiguous << " ambiguous; uv error max "
                                                          << e.max << ", mean " << e.mean);
  // Measured (2026-12-23): 30 steps per ray; max 2.05e-5, mean 6.47e-6, as fixed h/8 steps (the
  // test above). The samples between the step points follow the Hermite cubic of their points and
  // tangents; interpolated linearly instead, the mean was 2.7e-4 (before the bulge term).
  CHECK(map.ambiguous == 0);
  CHECK(e.max < 4e-5);
  CHECK(e.mean < 1.4e-5);
}

TEST_CASE("the expmap error falls as the square of the ray spacing and with the mesh size") {
  const Model fine = exact(make_icosphere(4)), coarse = exact(make_icosphere(3));
  auto error = [](const Model& m, int directions) {
    return sphere_error(m, 100, expmap(m, vertex_seed(m, 100), 1.0, directions, mean_edge(m) / 8));
  };
  const SphereError d16 = error(fine, 16), d32 = error(fine, 32);
  MESSAGE("2562 V: 16 -> 32 directions: max " << d16.max << " -> " << d32.max << ", mean " << d16.mean << " -> "
                                              << d32.mean);
  // Between rays the error is at least second order in their spacing while it is above the rays'
  // and the mesh's own (measured 2026-12-23: factors 8.1 and 8.1; with 60 and more rays it nears
  // the floor below, 7.0e-6 at 60).
  CHECK(d16.max / d32.max > 4.0);
  CHECK(d16.mean / d32.mean > 4.0);
  // With 480 directions the interpolation error is at most 1.2e-5 and the mesh's share shows:
  // measured max 7.8e-5 -> 2.0e-5, mean 3.0e-5 -> 6.9e-6 from 642 to 2562 vertices.
  const SphereError c480 = error(coarse, 480), f480 = error(fine, 480);
  MESSAGE("480 directions: 642 -> 2562 V: max " << c480.max << " -> " << f480.max << ", mean " << c480.mean << " -> "
                                                 << f480.mean);
  CHECK(c480.max / f480.max > 2.5);
  CHECK(c480.mean / f480.mean > 2.5);
  CHECK(f480.max < 3e-5);
}

TEST_CASE("beyond the injectivity radius the expmap leaves vertices under crossed rays ambiguous instead of folding") {
  const Model m = exact(make_icosphere(4));
  const double h = mean_edge(m);
  // r = 3.5 > pi: the rays cross at the antipode and cover again every point farther than
  // 2 pi - 3.5 = 2.783 from the seed.
  const ExpMap map = expmap(m, vertex_seed(m, 100), 3.5, 60, h / 8);
  const SphereError e = sphere_error(m, 100, map);
  MESSAGE("r 3.5: " << map.inside << " with uv, " << map.ambiguous << " ambiguous; uv error max " << e.max
                    << ", beyond the bound " << e.excess << "; farthest with uv " << e.max_rho_mapped
                    << ", nearest without " << e.min_rho_unmapped);
  // Measured: 2478 with uv, 84 ambiguous, farthest 2.775, nearest without 2.783, max error 7.2e-5
  // (2026-12-23; 4.3e-3 before the bulge term, the interpolation error at rho = 2.78).
  CHECK(map.ambiguous > 50);
  CHECK(map.inside + map.ambiguous == m.mesh().vertex_count());
  CHECK(e.max_rho_mapped < 2.0 * std::numbers::pi - 3.5);
  CHECK(e.min_rho_unmapped > 2.7);
  CHECK(e.excess < 6e-5);
  // Just short of pi, where the rays converge, nothing is covered twice yet and the bound still holds.
  const ExpMap near = expmap(m, vertex_seed(m, 100), 3.05, 60, h / 8);
  const SphereError n = sphere_error(m, 100, near);
  MESSAGE("r 3.05: " << near.inside << " with uv, " << near.ambiguous << " ambiguous; uv error max " << n.max
                     << ", beyond the bound " << n.excess);
  CHECK(near.ambiguous == 0);
  CHECK(n.min_rho_unmapped > 3.0);
  CHECK(n.excess < 6e-5);
}

TEST_CASE("on a flat disc the expmap is exact, and rays cut by the boundary end their sectors there") {
  // Seed at (0.5, 0) of the unit disc, r = 1: rays towards the near side leave the disc.
  const Model m = make_model(make_disc(12, 48));
  const std::size_t seed_vertex = 1 + 5 * 48;
  const Vec3 p = m.mesh().position(Vertex{std::uint32_t(seed_vertex)});
  REQUIRE(std::abs(p.x - 0.5) < 1e-12);
  const SurfacePoint seed = vertex_seed(m, seed_vertex);
  const Vec3 e0 = direction_at_angle(m, seed, 0.0), e1 = direction_at_angle(m, seed, 90.0);
  for (const Method method : {Method::png1, Method::straightest}) {
    ExpMapOptions options{.radius = 1.0, .directions = 60, .method = method};
    options.trace.step = Step::absolute(mean_edge(m) / 4);
    options.trace.control = StepControl::fixed;
    const ExpMap map = compute_expmap(m, seed, options);
    std::size_t cut = 0, missed = 0;
    for (const GeodesicPath& ray : map.rays) {
      if (ray.termination != Termination::boundary) continue;
      ++cut;
      CHECK(norm(ray.points.back().xyz) > std::cos(std::numbers::pi / 48) - 1e-9);
    }
    double error = 0.0;
    for (std::size_t v = 0; v < m.mesh().vertex_count(); ++v) {
      const Vec3 q = m.mesh().position(Vertex{std::uint32_t(v)});
      if (!map.uv[v]) {
        // Inside the disc of radius r and away from the boundary, where neighbouring rays end
        // up to ~0.06 apart, every vertex is mapped.
        missed += norm(q - p) < 0.95 && norm(q) < 0.9;
        continue;
      }
      error = std::max(error, std::hypot((*map.uv[v])[0] - dot(q - p, e0), (*map.uv[v])[1] - dot(q - p, e1)));
    }
    MESSAGE(std::string(method == Method::png1 ? "png1" : "straightest") << ": " << cut << " rays cut by the boundary, "
            << map.inside << " vertices with uv, max error " << error);
    CHECK(cut > 20);
    CHECK(map.ambiguous == 0);
    CHECK(missed == 0);
    CHECK(error < 1e-9);  // the plane is its own exponential map, and the bilinear cells reproduce it
  }
}

TEST_CASE("on meshes with boundary every expmap uv is a geodesic distance within r, no shorter than the straight one") {
  // The hand's wrist cut is its boundary; the Moebius strip is non-orientable (the normals flip
  // across its twisted edges). A vertex mapped to uv lies within r of the seed along the surface,
  // so within |uv| in space.
  const Model hand = load_model(test::test_mesh("hand_lowres.obj"));
  const Model strip = load_model(test::test_mesh("moebius.obj"));
  for (const Model* m : {&hand, &strip}) {
    const double h = mean_edge(*m);
    const MeshStats stats = compute_stats(m->mesh());
    const double r = (m == &hand ? 0.2 : 0.6) * norm(stats.bbox_max - stats.bbox_min);
    std::size_t on_boundary = 0;
    while (!m->mesh().is_boundary(Vertex{std::uint32_t(on_boundary)})) ++on_boundary;
    // The other seed: an interior vertex on a twisted edge if there is one, else next to the boundary.
    std::size_t inner = on_boundary;
    for (const Dart d : m->mesh().outgoing(Vertex{std::uint32_t(on_boundary)}))
      if (!m->mesh().is_boundary(m->mesh().tip(d.h))) inner = m->mesh().tip(d.h).idx();
    for (std::uint32_t e = 0; e < m->mesh().edge_count(); ++e) {
      const Vertex tail = m->mesh().tail(HalfedgeMesh::halfedge(Edge{e}));
      if (m->mesh().twisted(Edge{e}) && !m->mesh().is_boundary(tail)) {
        inner = tail.idx();
        break;
      }
    }
    REQUIRE(!m->mesh().is_boundary(Vertex{std::uint32_t(inner)}));
    for (const std::size_t v : {on_boundary, inner}) {
      const ExpMap map = expmap(*m, vertex_seed(*m, v), r, 60, h / 8);
      const Vec3 p = m->mesh().position(Vertex{std::uint32_t(v)});
      std::size_t cut = 0, too_far = 0, missed = 0;
      for (const GeodesicPath& ray : map.rays) cut += ray.termination == Termination::boundary;
      for (std::size_t w = 0; w < m->mesh().vertex_count(); ++w) {
        const Vertex x{std::uint32_t(w)};
        const double distance = norm(m->mesh().position(x) - p);
        if (!map.uv[w]) {
          // Near the seed the surface is one sheet here: every interior vertex is mapped.
          // (Boundary vertices lie beyond the ends of the rays that reach the boundary.)
          missed += distance < 0.5 * r && !m->mesh().is_boundary(x);
          continue;
        }
        const double rho = std::hypot((*map.uv[w])[0], (*map.uv[w])[1]);
        too_far += rho > 1.01 * r || distance > rho + 0.01 * h;
      }
      MESSAGE(std::string(m == &hand ? "hand" : "moebius")
              << " seed v:" << v << std::string(v == on_boundary ? " (boundary)" : "")
              << ", r " << r << " = " << r / h << " h: " << cut << " rays cut, " << map.inside << " with uv, "
              << map.ambiguous << " ambiguous");
      CHECK(cut > 0);
      CHECK(map.inside > 20);
      CHECK(too_far == 0);
      CHECK(missed == 0);
      CHECK(map.uv[v]);
    }
  }
}

TEST_CASE("the expmap does not depend on the thread count") {
  const Model m = exact(make_icosphere(3));
  auto run = [&](int threads) {
    tbb::task_arena arena(threads);
    return arena.execute([&] { return expmap(m, vertex_seed(m, 7), 2.0, 60, mean_edge(m) / 8); });
  };
  const ExpMap one = run(1), many = run(std::max(2, tbb::info::default_concurrency()));
  CHECK(one.uv == many.uv);
  CHECK(one.inside == many.inside);
  CHECK(one.ambiguous == many.ambiguous);
}

TEST_CASE("the expmap OBJ has every vertex and face, and texture coordinates exactly where all corners have uv") {
  const Model m = exact(make_icosphere(2));
  const ExpMap map = expmap(m, vertex_seed(m, 3), 1.2, 24, mean_edge(m) / 4);
  std::ostringstream out;
  write_expmap_obj(out, m, map);
  std::istringstream in(out.str());
  std::size_t v = 0, vt = 0, textured = 0, plain = 0, bad = 0;
  bool header = false;
  std::vector<std::array<double, 2>> texture;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string tag;
    words >> tag;
    if (tag == "#") header = header || line.find("radius 1.2") != std::string::npos;
    if (tag == "v") ++v;
    if (tag == "vt") {
      ++vt;
      std::array<double, 2> uv{};
      words >> uv[0] >> uv[1];
      texture.push_back(uv);
    }
    if (tag != "f") continue;
    const std::size_t face = textured + plain;
    const auto& c = m.mesh().corners(Face{std::uint32_t(face)});
    const bool all = map.uv[c[0].idx()] && map.uv[c[1].idx()] && map.uv[c[2].idx()];
    std::string corner;
    std::size_t k = 0, with_vt = 0;
    for (; words >> corner; ++k) {
      const std::size_t slash = corner.find('/');
      bad += std::stoul(corner.substr(0, slash)) != c[k].idx() + 1;
      if (slash == std::string::npos) continue;
      ++with_vt;
      const std::size_t t = std::stoul(corner.substr(slash + 1));
      bad += t == 0 || t > texture.size() || texture[t - 1] != *map.uv[c[k].idx()];
    }
    bad += k != 3 || with_vt != (all ? 3u : 0u);
    ++(all ? textured : plain);
  }
  MESSAGE(v << " v, " << vt << " vt, " << textured << " textured and " << plain << " plain faces");
  CHECK(header);
  CHECK(v == m.mesh().vertex_count());
  CHECK(vt == map.inside);
  CHECK(textured + plain == m.mesh().face_count());
  CHECK(textured > 0);
  CHECK(plain > 0);
  CHECK(bad == 0);
}

TEST_CASE("bad expmap options are input errors") {
  const Model m = exact(make_icosphere(1));
  const SurfacePoint seed = vertex_seed(m, 0);
  const double nan = std::nan("");
  for (const double radius : {0.0, -1.0, nan, HUGE_VAL})
    CHECK_THROWS_AS(expmap(m, seed, radius, 60, 0.05), InputError);
  CHECK_THROWS_WITH_AS(expmap(m, seed, 1.0, 2, 0.05), doctest::Contains("directions"), InputError);
  CHECK_THROWS_AS(expmap(m, seed, 1.0, 60, 0.0), InputError);
  CHECK_THROWS_AS(expmap(m, seed, 1.0, 60, nan), InputError);
  const ExpMapOptions options{.radius = 1.0, .trace = {.step = Step::absolute(0.05), .control = StepControl::fixed}};
  CHECK_THROWS_AS(compute_expmap(m, SurfacePoint{Face{999}, {1, 0, 0}}, options), InputError);
}

namespace {

// Every seed's sparse map of a batch, in delivery order.
std::vector<SeedExpMap> batch(const Model& m, const std::vector<SurfacePoint>& seeds, ExpMapOptions options, int threads) {
  options.threads = threads;
  std::vector<SeedExpMap> maps;
  compute_expmaps(m, seeds, options, [&](const SeedExpMap& map) { maps.push_back(map); });
  return maps;
}

// A cylinder of radius 1 around the z axis, z in [-2, 2], `around` x `along` quads cut in two,
// with its exact normals (x, y, 0).
TriangleSoup cylinder(int around, int along) {
  TriangleSoup soup;
  soup.source = "cylinder";
  for (int j = 0; j <= along; ++j)
    for (int i = 0; i < around; ++i) {
      const double phi = 2.0 * std::numbers::pi * i / around;
      soup.positions.push_back({std::cos(phi), std::sin(phi), -2.0 + 4.0 * j / along});
    }
  auto id = [&](int i, int j) { return std::uint32_t(j * around + (i % around)); };
  for (int j = 0; j < along; ++j)
    for (int i = 0; i < around; ++i) {
      soup.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      soup.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  for (const auto& t : soup.triangles)
    for (const std::uint32_t v : t) soup.corner_normals.push_back({soup.positions[v].x, soup.positions[v].y, 0.0});
  return soup;
}

}  // namespace

TEST_CASE("a batch maps every seed as compute_expmap does, in seed order, the same on any number of threads") {
  const Model m = exact(make_icosphere(3));
  std::vector<SurfacePoint> seeds;
  for (const std::uint32_t v : {0u, 17u, 200u, 641u, 5u, 333u}) seeds.push_back(vertex_seed(m, v));
  seeds.push_back(face_point(m, 12, {0.2, 0.3, 0.5}));
  seeds.push_back(edge_point(m, m.mesh().corners(Face{40})[0].idx(), m.mesh().corners(Face{40})[1].idx(), 0.25));
  const ExpMapOptions options{.radius = 0.7};
  const std::vector<SeedExpMap> one = batch(m, seeds, options, 1);
  REQUIRE(one.size() == seeds.size());
  for (const int threads : {2, 3}) {
    const std::vector<SeedExpMap> other = batch(m, seeds, options, threads);
    REQUIRE(other.size() == one.size());
    for (std::size_t i = 0; i < one.size(); ++i) {
      CHECK(other[i].index == i);
      CHECK(other[i].vertex == one[i].vertex);
      CHECK(other[i].uv == one[i].uv);  // bit for bit
      CHECK(other[i].unmapped == one[i].unmapped);
    }
  }
  for (std::size_t i = 0; i < one.size(); ++i) {
    const ExpMap dense = compute_expmap(m, seeds[i], options);
    std::size_t with_uv = 0;
    for (std::size_t k = 0; k < one[i].vertex.size(); ++k) CHECK(dense.uv[one[i].vertex[k]] == one[i].uv[k]);
    for (const auto& uv : dense.uv) with_uv += uv.has_value();
    CHECK(with_uv == one[i].vertex.size());
    CHECK(std::is_sorted(one[i].vertex.begin(), one[i].vertex.end()));
    CHECK(one[i].directions == auto_directions(m, 0.7));
    // The frame: e_u and e_v unit, tangent, e_v = normal x e_u.
    const ExpMapFrame& f = one[i].frame;
    CHECK(std::abs(norm(f.u) - 1.0) < 1e-12);
    CHECK(std::abs(dot(f.u, f.normal)) < 1e-12);
    CHECK(norm(f.v - cross(f.normal, f.u)) < 1e-9);
    CHECK(one[i].unmapped == 0);
  }
}

TEST_CASE("the automatic ray count keeps neighbouring rays at most 3/2 h apart at the radius") {
  const Model m = exact(make_icosphere(4));
  const double h = mean_edge(m);
  CHECK(auto_directions(m, 5 * h) == 21);  // ceil(2 pi 5 2/3)
  CHECK(auto_directions(m, 1.0) == int(std::ceil(2.0 * std::numbers::pi / (1.5 * h))));
  CHECK(auto_directions(m, 0.01 * h) == 8);
  CHECK_THROWS_AS(auto_directions(m, 0.0), InputError);
  CHECK_THROWS_WITH_AS(auto_directions(m, 1e7 * h), doctest::Contains("more than 1e6 rays"), InputError);
}

TEST_CASE("on a flat disc every seed's batch map is the plane's coordinates in its frame") {
  const Model m = make_model(make_disc(12, 48));
  std::vector<SurfacePoint> seeds;
  for (const std::uint32_t v : random_vertices(m.mesh(), 40, 3)) seeds.push_back(vertex_point(m, v));
  double error = 0.0;
  std::size_t missed = 0, rim_missed = 0, mapped = 0, unmapped = 0;
  compute_expmaps(m, seeds, {.radius = 0.6}, [&](const SeedExpMap& map) {
    const Vec3 p = m.mesh().position(map.seed);
    std::vector<char> has(m.mesh().vertex_count(), 0);
    for (std::size_t k = 0; k < map.vertex.size(); ++k) {
      const Vec3 q = m.mesh().position(Vertex{map.vertex[k]});
      has[map.vertex[k]] = 1;
      error = std::max(error, std::hypot(map.uv[k][0] - dot(q - p, map.frame.u), map.uv[k][1] - dot(q - p, map.frame.v)));
    }
    mapped += map.vertex.size();
    // The disc is convex: every vertex within r of the seed is reached; those on the rim in the
    // caps between the rays' ends and the boundary, but for some next to seeds near the rim,
    // between the rim and a ray that leaves it at a grazing angle.
    for (std::size_t v = 0; v < has.size(); ++v) {
      const Vec3 q = m.mesh().position(Vertex{std::uint32_t(v)});
      if (has[v] || !(norm(q - p) < 0.95 * 0.6)) continue;
      ++(m.mesh().is_boundary(Vertex{std::uint32_t(v)}) ? rim_missed : missed);
    }
    unmapped += map.unmapped;
  });
  MESSAGE("40 seeds, r 0.6: " << mapped << " vertices mapped, " << unmapped << " unmapped, " << rim_missed
                                 << " rim vertices within r missed; max error " << error);
  // Measured (2026-12-23): 7738 mapped (7567 before the caps and open sides), 42 rim vertices
  // within 0.95 r missed, 37 of them within 0.9 r along edges and counted as unmapped.
  CHECK(error < 1e-9);
  CHECK(missed == 0);
  CHECK(rim_missed < 60);
  CHECK(unmapped <= rim_missed);  // nothing counted that was mapped or far
}

TEST_CASE("on a cylinder the map is the unrolled plane's coordinates") {
  // Developable: the exponential map at p is the plane the cylinder unrolls onto, (phi - phi_p,
  // z - z_p) in the frame of the tangents t_phi and t_z. r = 1.2 < pi, short of where the rays
  // meet behind the cylinder.
  const Model m = exact(cylinder(64, 40));
  const double h = mean_edge(m);
  std::vector<SurfacePoint> seeds;
  for (const std::uint32_t v : {20u * 64 + 3, 20u * 64 + 40, 18u * 64 + 11}) seeds.push_back(vertex_point(m, v));
  double max = 0.0, sum = 0.0;
  std::size_t mapped = 0, missed = 0;
  compute_expmaps(m, seeds, {.radius = 1.2}, [&](const SeedExpMap& map) {
    const Vec3 p = m.mesh().position(map.seed);
    const double phi_p = std::atan2(p.y, p.x);
    const Vec3 t_phi{-std::sin(phi_p), std::cos(phi_p), 0.0}, t_z{0.0, 0.0, 1.0};
    std::vector<char> has(m.mesh().vertex_count(), 0);
    for (std::size_t k = 0; k < map.vertex.size(); ++k) {
      const Vec3 q = m.mesh().position(Vertex{map.vertex[k]});
      has[map.vertex[k]] = 1;
      const double x = std::remainder(std::atan2(q.y, q.x) - phi_p, 2.0 * std::numbers::pi), z = q.z - p.z;
      const Vec3 d = x * t_phi + z * t_z;  // the unrolled offset, as a tangent vector at p
      const double error = std::hypot(map.uv[k][0] - dot(d, map.frame.u), map.uv[k][1] - dot(d, map.frame.v));
      max = std::max(max, error);
      sum += error;
      ++mapped;
    }
    for (std::size_t v = 0; v < has.size(); ++v) {
      const Vec3 q = m.mesh().position(Vertex{std::uint32_t(v)});
      const double x = std::remainder(std::atan2(q.y, q.x) - phi_p, 2.0 * std::numbers::pi);
      missed += !has[v] && std::hypot(x, q.z - p.z) < 0.95 * 1.2;
    }
  });
  MESSAGE("cylinder 64 x 40 (h " << h << "), r 1.2: " << mapped << " mapped, uv error max " << max << ", mean "
                                 << sum / double(mapped));
  // Measured (2026-12-23): max 3.1e-5, mean 5.2e-6, the rays' and M-hat's distance from the
  // cylinder (M-hat with exact normals deviates from the circle by O(h^4)).
  CHECK(missed == 0);
  CHECK(max < 7e-5);
  CHECK(sum / double(mapped) < 1.2e-5);
}

TEST_CASE("on a Moebius strip theta stays continuous along the rays across the twisted seam") {
  // Where the strip's faces flip orientation, the rays carry their normals on continuously, so
  // uv of neighbouring vertices are as far apart as the vertices (a flip of theta across the seam
  // would mirror one side: jumps of the order of rho).
  const Model m = make_model(make_moebius(64, 0.4, 6));
  const HalfedgeMesh& mesh = m.mesh();
  const double h = mean_edge(m);
  REQUIRE(mesh.twisted_edge_count() > 0);
  std::uint32_t seed_vertex = 0;  // an interior vertex on a twisted edge
  for (std::uint32_t e = 0; e < mesh.edge_count() && seed_vertex == 0; ++e)
    for (const Vertex v : {mesh.tail(HalfedgeMesh::halfedge(Edge{e})), mesh.tip(HalfedgeMesh::halfedge(Edge{e}))})
      if (mesh.twisted(Edge{e}) && !mesh.is_boundary(v) && seed_vertex == 0) seed_vertex = v.idx();
  REQUIRE(!mesh.is_boundary(Vertex{seed_vertex}));
  const std::vector<SeedExpMap> maps = batch(m, {vertex_point(m, seed_vertex)}, {.radius = 3 * h}, 2);
  const SeedExpMap& map = maps.at(0);
  std::vector<std::optional<std::array<double, 2>>> uv(mesh.vertex_count());
  for (std::size_t k = 0; k < map.vertex.size(); ++k) uv[map.vertex[k]] = map.uv[k];
  std::size_t edges = 0, twisted = 0, jumps = 0;
  double worst = 0.0;
  for (std::uint32_t e = 0; e < mesh.edge_count(); ++e) {
    const Halfedge he = HalfedgeMesh::halfedge(Edge{e});
    const Vertex a = mesh.tail(he), b = mesh.tip(he);
    if (!uv[a.idx()] || !uv[b.idx()]) continue;
    ++edges;
    twisted += mesh.twisted(Edge{e});
    const double d = std::hypot((*uv[a.idx()])[0] - (*uv[b.idx()])[0], (*uv[a.idx()])[1] - (*uv[b.idx()])[1]);
    const double length = norm(mesh.position(a) - mesh.position(b));
    worst = std::max(worst, d / length);
    jumps += d > 1.2 * length;
  }
  MESSAGE("moebius seed v:" << seed_vertex << ", r 3h: " << map.vertex.size() << " mapped, " << edges << " edges with both ends, "
                            << twisted << " of them twisted; largest |duv| / length " << worst);
  // Measured (2026-12-23): largest ratio 1.02 (the strip bends little over 3 h).
  CHECK(twisted >= 3);
  CHECK(jumps == 0);
}

TEST_CASE("unmapped counts the vertices certainly within r that got no uv") {
  const Model m = exact(make_icosphere(4));
  const std::vector<SurfacePoint> seeds{vertex_seed(m, 100)};
  // Within the injectivity radius nothing is left out; beyond it the vertices under crossed rays are.
  const std::vector<SeedExpMap> inside = batch(m, seeds, {.radius = 1.0, .directions = 60}, 2);
  CHECK(inside.at(0).unmapped == 0);
  const std::vector<SeedExpMap> beyond = batch(m, seeds, {.radius = 3.5, .directions = 60}, 2);
  CHECK(beyond.at(0).ambiguous > 50);
  CHECK(beyond.at(0).unmapped >= beyond.at(0).ambiguous);
  CHECK(beyond.at(0).vertex.size() + beyond.at(0).unmapped == m.mesh().vertex_count());
  // A seed that is not a point of the mesh is refused before anything is mapped, naming its index.
  std::size_t calls = 0;
  CHECK_THROWS_WITH_AS(compute_expmaps(m, std::vector<SurfacePoint>{seeds[0], SurfacePoint{Face{99999}, {1, 0, 0}}},
                                       {.radius = 1.0}, [&](const SeedExpMap&) { ++calls; }),
                       doctest::Contains("seed 1"), InputError);
  CHECK(calls == 0);
}
