// Fitted vertex normals (--normals fitted, and auto without file normals): M-hat over them is as
// close to the sampled smooth surface as M-hat over the exact normals, at fourth order, and the
// fit steps aside (Voronoi normals, counted) at creases, folds and tiny rings. The values in the
// comments were measured with these meshes; bounds leave room of about 1.5x.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "geotrace/mesh/generators.h"
#include "geotrace/mesh/normal_fit.h"
#include "geotrace/mesh/normals.h"
#include "geotrace/surface/png1.h"
#include "geotrace/testing/reference_geodesic.h"
#include "geotrace/testing/surface_accuracy.h"
#include "support.h"

using namespace geotrace;
using geotrace::test::build_checked;

namespace {


struct Distances {
  double exact, voronoi, fitted;
  std::size_t fallbacks;
};

Distances distances(const TriangleSoup& soup, const test::ImplicitSurface& s) {
  const BuiltMesh b = build_checked(soup);
  const CornerNormals fitted = compute_corner_normals(b.mesh, {}, NormalSource::fitted, "");
  return {test::mean_surface_distance(b.mesh, compute_corner_normals(b.mesh, soup.corner_normals, NormalSource::file, ""), s),
          test::mean_surface_distance(b.mesh, compute_corner_normals(b.mesh, {}, NormalSource::voronoi, ""), s),
          test::mean_surface_distance(b.mesh, fitted, s), fitted.fit_fallback_vertices()};
}


}  // namespace

TEST_CASE("M-hat over fitted normals is within 3x (measured at most 1.16x) of M-hat over exact normals") {
  struct Case {
    std::string name;
    TriangleSoup soup;
    test::ImplicitSurface surface;
    double measured_ratio;
  };
  // Measured mean distances (exact, Voronoi, fitted normals): icosphere 642 V 1.06e-5, 9.62e-5,
  // 1.02e-5; jittered 1.48e-5, 6.36e-4, 1.67e-5; Table 1's ellipsoid (760 F) 1.89e-4, 3.53e-4,
  // 1.76e-4; its torus (600 F) 3.29e-4, 3.52e-4, 3.82e-4; its hyperboloid (open: two boundary
  // loops, one-sided rings there) 2.49e-4, 2.59e-4, 2.57e-4.
  const Case cases[] = {
      {"icosphere 642", make_icosphere(3), test::unit_sphere(), 0.963},
      {"jittered icosphere 642", test::jittered_icosphere(), test::unit_sphere(), 1.13},
      {"ellipsoid 760 F", make_ellipsoid(20, 20, 2, 2, 3), test::ellipsoid(2, 2, 3), 0.93},
      {"torus 600 F", make_torus(25, 12, 0.75, 0.25), test::torus(0.75, 0.25), 1.16},
      {"hyperboloid", make_hyperboloid(30, 15, 0.5, 1.0), test::hyperboloid(0.5, 1.0), 1.03},
  };
  for (const Case& c : cases) {
    CAPTURE(c.name);
    const Distances d = distances(c.soup, c.surface);
    MESSAGE(c.name << ": exact " << d.exact << ", voronoi " << d.voronoi << ", fitted " << d.fitted);
    CHECK(d.fallbacks == 0);
    CHECK(d.fitted < 3.0 * d.exact);
    CHECK(d.fitted / d.exact < 1.5 * c.measured_ratio);
  }
}

TEST_CASE("fitted normals make M-hat fourth-order accurate under refinement (measured 3.99, 3.98)") {
  double previous = 0.0;
  for (int level = 3; level <= 5; ++level) {
    const Distances d = distances(make_icosphere(level), test::unit_sphere());
    CHECK(d.fitted < 3.0 * d.exact);
    if (previous > 0.0) {
      const double order = std::log2(previous / d.fitted);
      CAPTURE(level);
      CHECK(order > 3.5);
    }
    previous = d.fitted;
  }
}

TEST_CASE("fitted normals on non-orientable meshes agree with their faces and up to sign at each vertex") {
  for (const TriangleSoup& soup : {make_moebius(48, 0.25), make_klein_bottle(60, 24)}) {
    CAPTURE(soup.source);
    const BuiltMesh b = build_checked(soup);
    const HalfedgeMesh& m = b.mesh;
    const CornerNormals n = compute_corner_normals(m, {}, NormalSource::fitted, soup.source);
    const CornerNormals v = compute_corner_normals(m, {}, NormalSource::voronoi, soup.source);
    CHECK(n.source == NormalSource::fitted);
    for (std::uint32_t f = 0; f < m.face_count(); ++f)
      for (int i = 0; i < 3; ++i) {
        CHECK(dot(n.at(Face(f), i), m.face_normal(Face(f))) > 0.5);
        CHECK(dot(n.at(Face(f), i), v.at(Face(f), i)) > std::cos(normal_fit_max_turn_degrees * std::numbers::pi / 180));
      }
    for (std::uint32_t vi = 0; vi < m.vertex_count(); ++vi) {
      const Dart first = m.start_dart(Vertex(vi));
      const Vec3 n0 = n.at(m.face(first.h), m.corner_index(first.h));
      for (const Dart d : m.faces_around(Vertex(vi)))
        CHECK(norm(n.at(m.face(d.h), m.corner_index(d.h)) - (d.flipped != first.flipped ? -1.0 : 1.0) * n0) < 1e-14);
    }
  }
}

TEST_CASE("the fit steps aside at creases and tiny rings: Voronoi normals there, counted by reason") {
  // A cube, each face split in two: every vertex is a corner with three 90-degree creases.
  TriangleSoup cube;
  cube.source = "cube";
  for (int i = 0; i < 8; ++i) cube.positions.push_back({double(i & 1), double((i >> 1) & 1), double((i >> 2) & 1)});
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    cube.triangles.push_back({std::uint32_t(q[0]), std::uint32_t(q[1]), std::uint32_t(q[2])});
    cube.triangles.push_back({std::uint32_t(q[0]), std::uint32_t(q[2]), std::uint32_t(q[3])});
  }
  for (std::size_t t = 0; t < cube.triangles.size(); ++t) {
    cube.triangle_polygon.push_back(std::uint32_t(t));
    cube.polygon_line.push_back(std::uint32_t(t + 1));
  }
  const BuiltMesh b = build_checked(cube);
  const CornerNormals fitted = compute_corner_normals(b.mesh, {}, NormalSource::fitted, "cube");
  const CornerNormals voronoi = compute_corner_normals(b.mesh, {}, NormalSource::voronoi, "cube");
  CHECK(fitted.fit_fallbacks[std::size_t(FitFallback::crease)] == 8);
  CHECK(fitted.fit_fallback_vertices() == 8);
  for (std::uint32_t f = 0; f < b.mesh.face_count(); ++f)
    for (int i = 0; i < 3; ++i) CHECK(fitted.at(Face(f), i) == voronoi.at(Face(f), i));

  // A lone triangle: two neighbours per vertex, too few for any fit.
  TriangleSoup one;
  one.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  one.triangles = {{0, 1, 2}};
  one.triangle_polygon = {0};
  one.polygon_line = {1};
  const BuiltMesh t = build_checked(one);
  CHECK(compute_corner_normals(t.mesh, {}, NormalSource::fitted, "").fit_fallbacks[std::size_t(FitFallback::too_few)] == 3);
}

TEST_CASE("auto means fitted normals where the file has none") {
  const TriangleSoup soup = make_icosphere(2);
  const BuiltMesh b = build_checked(soup);
  CHECK(compute_corner_normals(b.mesh, {}, NormalSource::automatic, "x").source == NormalSource::fitted);
  CHECK(compute_corner_normals(b.mesh, soup.corner_normals, NormalSource::automatic, "x").source == NormalSource::file);
  CHECK(std::string(to_string(FitFallback::too_few)) == "too_few");
}
