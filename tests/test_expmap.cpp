// The discrete exponential map against the exact geodesic polar coordinates of the unit sphere,
// beyond the injectivity radius, on meshes with boundary, and its OBJ output.
#include <doctest/doctest.h>

#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <numbers>
#include <sstream>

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
  // Measured: max 7.40e-4, mean 2.09e-4. The max is the interpolation error between rays 6 degrees
  // apart at rho = 1, (1 - sin 1 cos 1)(1 - cos 3 deg) = 7.48e-4; no vertex exceeds its
  // interpolation_error(rho) by more than 1.8e-5 (the rays' distance from the great circles is
  // 1.6e-5 at most; the rays' flat points lie up to 1.1e-3 below the sphere, but along the normal,
  // which the projection onto the cell discards: the normal and parametric projections give the
  // same errors to 1e-6).
  CHECK(map.ambiguous == 0);
  CHECK(e.max < 8.5e-4);
  CHECK(e.mean < 2.6e-4);
  CHECK(e.excess < 6e-5);
  CHECK(e.min_rho_unmapped > 0.95);  // every vertex inside the disc has uv ...
  CHECK(e.max_rho_mapped < 1.05);    // ... and none far outside
}

TEST_CASE("the default expmap (automatic steps, samples h/16 apart) matches the exact map as fixed h/8 steps do") {
  const Model m = exact(make_icosphere(4));
  const ExpMapOptions options{.radius = 1.0, .directions = 60};
  REQUIRE(options.trace.control == StepControl::automatic);
  const ExpMap map = compute_expmap(m, vertex_seed(m, 100), options);
  const SphereError e = sphere_error(m, 100, map);
  std::size_t steps = 0;
  for (const GeodesicPath& ray : map.rays) steps += ray.steps;
  MESSAGE("2562 V, r 1, 60 directions, automatic step: " << steps / map.rays.size() << " steps per ray, " << map.inside
                                                          << " vertices with uv, " << map.ambiguous << " ambiguous; uv error max "
                                                          << e.max << ", mean " << e.mean << ", beyond the interpolation bound "
                                                          << e.excess);
  // Measured (2026-12-22): 30 steps per ray; max 7.53e-4, mean 2.07e-4, beyond the bound 1.7e-5:
  // fixed h/8 steps' figures (the test above), with the same bounds. Interpolated linearly between
  // the automatic step's points, as fixed steps are, the excess was 1.1e-4 and the mean 2.7e-4.
  CHECK(map.ambiguous == 0);
  CHECK(e.max < 8.5e-4);
  CHECK(e.mean < 2.6e-4);
  CHECK(e.excess < 6e-5);
}

TEST_CASE("the expmap error falls as the square of the ray spacing and with the mesh size") {
  const Model fine = exact(make_icosphere(4)), coarse = exact(make_icosphere(3));
  auto error = [](const Model& m, int directions) {
    return sphere_error(m, 100, expmap(m, vertex_seed(m, 100), 1.0, directions, mean_edge(m) / 8));
  };
  const SphereError d60 = error(fine, 60), d120 = error(fine, 120);
  MESSAGE("2562 V: 60 -> 120 directions: max " << d60.max << " -> " << d120.max << ", mean " << d60.mean << " -> "
                                               << d120.mean);
  // The interpolation error is second order in the ray spacing (measured factors 3.8 and 3.6).
  CHECK(d60.max / d120.max > 3.0);
  CHECK(d60.mean / d120.mean > 3.0);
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
  // Measured: 2478 with uv, 84 ambiguous, farthest 2.775, nearest without 2.783, max error 4.3e-3
  // (the interpolation error at rho = 2.78), excess 3.1e-5.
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
  if (test::skip_without_shared_meshes()) return;
  // The hand's wrist cut is its boundary; the Moebius strip is non-orientable (the normals flip
  // across its twisted edges). A vertex mapped to uv lies within r of the seed along the surface,
  // so within |uv| in space.
  const Model hand = load_model(test::shared_mesh("hand_lowres.obj"));
  const Model strip = load_model(test::shared_mesh("moebius.obj"));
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
