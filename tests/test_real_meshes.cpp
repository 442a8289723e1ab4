// Every real mesh in ../shared/data/meshes loads, passes every half-edge invariant and has the
// topology its README states (counted there with an independent script); so do the copies of a
// few of them bundled in the repository.
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <iterator>
#include <string>

#include "geotrace/engine/model.h"
#include "geotrace/mesh/errors.h"
#include "geotrace/mesh/generators.h"
#include "geotrace/mesh/io.h"
#include "geotrace/mesh/stats.h"
#include "support.h"

using namespace geotrace;

namespace {

struct Asset {
  const char* file;
  std::size_t vertices, triangles;
  long long chi;
  std::size_t boundary_loops;
  bool orientable;
  std::size_t unreferenced = 0;
};

// Triangle counts: as listed, except moebius.obj whose 224 quads become 448 triangles.
const Asset assets[] = {
    {"bunny.obj", 3301, 6598, 2, 0, true},
    {"stanford-bunny.obj", 35947, 69451, -3, 5, true, 1113},
    {"spot_triangulated.obj", 2930, 5856, 2, 0, true},
    {"spot_low_resolution.obj", 829, 1654, 2, 0, true},
    {"bob_tri.obj", 5344, 10688, 0, 0, true},
    {"bob_small.ply", 250, 500, 0, 0, true},
    {"armadillo.obj", 14587, 29170, 2, 0, true},
    {"fandisk.obj", 6475, 12946, 2, 0, true},
    {"elephant.obj", 6034, 12064, 2, 0, true},
    {"wingnut.obj", 3047, 6090, 2, 0, true},
    {"hand_lowres.obj", 810, 1602, 1, 1, true},
    {"demosthenes-low-res.obj", 8394, 16719, 1, 1, true},
    {"plane_holes.obj", 8519, 16747, -25, 27, true},
    {"nefertiti-lowres.obj", 35002, 70000, 2, 0, true},
    {"moebius.obj", 280, 448, 0, 1, false},
    {"moebius.ply", 80, 80, 0, 1, false},
    {"moebius_big.ply", 320, 480, 0, 1, false},
    {"torus.obj", 2304, 4608, 0, 0, true},
    {"sphere.obj", 642, 1280, 2, 0, true},
};

// A mesh's counts and topology against its row of the table.
void check_topology(const Asset& a, const MeshStats& s) {
  CHECK(s.vertices == a.vertices);
  CHECK(s.faces == a.triangles);
  CHECK(s.euler_characteristic == a.chi);
  CHECK(s.boundary_loops == a.boundary_loops);
  CHECK(s.orientable == a.orientable);
  CHECK(s.components.size() == 1);
}

}  // namespace

TEST_CASE("real meshes: counts, Euler characteristic, boundary loops, orientability, invariants, and the teapot once split") {
  if (test::skip_without_shared_meshes()) return;
  for (const Asset& a : assets) {
    CAPTURE(a.file);
    const Model model = load_model(test::shared_mesh(a.file));  // validates every invariant
    const MeshStats s = compute_stats(model.mesh());
    check_topology(a, s);
    CHECK(model.report().unreferenced_vertices == a.unreferenced);
    CHECK(model.report().vertices_split == 0);
    CHECK(model.normals().corner_count() == 3 * s.faces);
    for (std::size_t c = 0; c < 3 * s.faces; ++c)
      CHECK(std::abs(norm(model.normals().at(Face(std::uint32_t(c / 3)), int(c % 3))) - 1.0) < 1e-12);
    if (a.orientable) CHECK(model.mesh().twisted_edge_count() == 0);
  }
  // The teapot's patches touch at single vertices: rejected by default, valid once split.
  const std::string teapot = test::shared_mesh("teapot.obj");
  CHECK_THROWS_WITH_AS(load_model(teapot), doctest::Contains("non-manifold vertex"), TopologyError);
  const Model split = load_model(teapot, {.split_nonmanifold = true});
  const MeshStats s = compute_stats(split.mesh());
  CHECK(split.report().vertices_split > 0);
  CHECK(s.faces == 6320);
  CHECK(s.boundary_loops >= 10);
  CHECK(s.components.size() == 19);  // the README's 19 edge-connected patches
  // The sphere asset is a close cousin of our level-3 icosphere (h = 0.150730, the next test).
  CHECK(compute_stats(load_model(test::shared_mesh("sphere.obj")).mesh()).mean_edge_length ==
        doctest::Approx(0.150084).epsilon(1e-5));
}

TEST_CASE("the meshes bundled in the repository are the shared assets, with their topology") {
  // Byte-for-byte copies (tests/data, examples/data): the same rows of the table hold for them.
  for (const std::string& path : {test::bundled_mesh("spot_low_resolution.obj"), test::test_mesh("hand_lowres.obj"),
                                  test::test_mesh("moebius.obj"), test::test_mesh("wingnut.obj"), test::test_mesh("bob_small.ply")}) {
    CAPTURE(path);
    const std::string file = std::filesystem::path(path).filename().string();
    const Asset* row = std::find_if(std::begin(assets), std::end(assets), [&](const Asset& x) { return file == x.file; });
    REQUIRE(row != std::end(assets));
    const Asset& a = *row;
    check_topology(a, compute_stats(load_model(path).mesh()));
  }
}

TEST_CASE("our level-3 icosphere has the seed paper's h = 0.150730") {
  const BuiltMesh ico = build_halfedge_mesh(make_icosphere(3));
  CHECK(compute_stats(ico.mesh).mean_edge_length == doctest::Approx(0.150730).epsilon(1e-6));
}
