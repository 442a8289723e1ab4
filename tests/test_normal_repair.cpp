// The normal repair (surface/normal_repair.h, docs/mathematics.md §3.4): after it no corner
// folds, every patch passes the patch criterion on a grid finer than the repair samples, the
// vertices it did not change keep their normals bit for bit, and the result does not depend on
// the thread count.
#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <numbers>
#include <string>

#include "geotrace/engine/model.h"
#include "geotrace/mesh/generators.h"
#include "geotrace/surface/normal_repair.h"
#include "support.h"

using namespace geotrace;

namespace {

// The worst of every patch on a 16-per-edge grid, corners included: the smallest relative chart
// Jacobian and the largest angle of M-hat's normal from the face's, in degrees.
struct Worst {
  double jacobian = 1.0, degrees = 0.0;
};
Worst worst_patches(const Model& m) {
  Worst w;
  const HalfedgeMesh& mesh = m.mesh();
  constexpr int n = 16;
  for (std::uint32_t fi = 0; fi < mesh.face_count(); ++fi) {
    const Face f{fi};
    const Vec3 nf = mesh.face_normal(f);
    if (norm2(nf) < 0.5) continue;
    const double o = mesh.flipped(f) ? -1.0 : 1.0;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const SurfaceSample s = m.surface().eval(f, {double(n - i - j) / n, double(i) / n, double(j) / n});
        w.jacobian = std::min(w.jacobian, o * dot(cross(s.du, s.dv), nf) / (norm(s.du) * norm(s.dv)));
        w.degrees = std::max(w.degrees, std::acos(std::clamp(dot(s.normal, nf), -1.0, 1.0)) * 180 / std::numbers::pi);
      }
  }
  return w;
}

// Corners whose normal differs in any bit between two models of one mesh, and the vertices
// whose corners all agree although the repair reported them changed (must be none).
std::size_t differing_corners(const Model& a, const Model& b) {
  std::size_t n = 0;
  for (std::uint32_t f = 0; f < a.mesh().face_count(); ++f)
    for (int i = 0; i < 3; ++i) n += !(a.normals().at(Face(f), i) == b.normals().at(Face(f), i));
  return n;
}

}  // namespace

TEST_CASE("a normal turned behind its faces is repaired, and nothing else changes") {
  // The 642-vertex sphere with exact normals, vertex 0's turned 86 degrees about a tangent axis:
  // more than 90 degrees from some of its faces (those corners fold), less from the others (a
  // normal turned further is read with the opposite sign, normals.h).
  TriangleSoup soup = make_icosphere(3);
  const Vec3 p0 = soup.positions[0];
  const Vec3 axis = normalize(cross(p0, Vec3{0.3, 0.5, 0.8}));
  const double t = 86.0 * std::numbers::pi / 180.0;
  for (std::size_t c = 0; c < soup.corner_normals.size(); ++c) {
    if (soup.triangles[c / 3][c % 3] != 0) continue;
    const Vec3 n = soup.corner_normals[c];
    soup.corner_normals[c] = std::cos(t) * n + std::sin(t) * cross(axis, n) + (1 - std::cos(t)) * dot(axis, n) * axis;
  }
  // --normals file keeps them: the corners of vertex 0 fold.
  const Model kept = make_model(soup, {.normals = NormalSource::file});
  CHECK_FALSE(kept.normal_repair().applied);
  CHECK(kept.surface().folded_corners() > 0);
  CHECK(worst_patches(kept).jacobian < 0.0);
  // auto picks the same file normals and repairs them; so does file with repair_normals.
  for (const LoadOptions& options : {LoadOptions{}, LoadOptions{.normals = NormalSource::file, .repair_normals = true}}) {
    const Model m = make_model(soup, options);
    const NormalRepairReport& r = m.normal_repair();
    CHECK(r.applied);
    CHECK(r.folded_corners_before == kept.surface().folded_corners());
    CHECK(m.surface().folded_corners() == 0);
    CHECK(r.reasons[std::size_t(RepairReason::folded_corner)] == 1);
    CHECK(r.invalid_patches_after == 0);
    // Only vertex 0's corners change, and the sphere around it is smooth: a blend suffices.
    CHECK(r.vertices == 1);
    CHECK(r.blended == 1);
    CHECK(r.corners == differing_corners(m, kept));
    CHECK(m.surface().crease_edges() == 0);
    const Worst w = worst_patches(m);
    CHECK(w.jacobian > 0.0);
    // The repair goes only as far as the criteria: the blended normal may still lean far.
    CHECK(w.degrees < 77.0);
    MESSAGE("repaired at level " << (r.blended ? "blend" : "split") << ", worst patch normal " << w.degrees << " degrees");
  }
}

TEST_CASE("on the shared meshes nothing folds after the repair, and patches pass a finer grid") {
  if (test::skip_without_shared_meshes()) return;
  // The meshes whose normals as chosen fold or tilt M-hat (docs/mathematics.md §3.4), and two
  // that need nothing.
  for (const char* file : {"wingnut.obj", "nefertiti-lowres.obj", "demosthenes-low-res.obj", "stanford-bunny.obj",
                           "plane_holes.obj", "teapot.obj", "bunny.obj", "armadillo.obj", "elephant.obj", "torus.obj"}) {
    const std::string name = file;
    CAPTURE(name);
    const Model raw = load_model(test::shared_mesh(file), {.split_nonmanifold = true, .repair_normals = false});
    const Model m = load_model(test::shared_mesh(file), {.split_nonmanifold = true});
    const NormalRepairReport& r = m.normal_repair();
    CHECK(r.applied);
    CHECK(r.folded_corners_before == raw.surface().folded_corners());
    CHECK(m.surface().folded_corners() == 0);
    CHECK(r.invalid_patches_after == 0);
    CHECK(r.corners == differing_corners(m, raw));
    if (name == "elephant.obj" || name == "torus.obj") CHECK(r.vertices == 0);
    // Every patch is an immersion, and its normal stays within the criterion up to what falls
    // between the repair's samples: 75.9 degrees measured at most on a 24 grid (nefertiti); 77
    // allows for it.
    const Worst w = worst_patches(m);
    MESSAGE(name << ": " << r.vertices << " vertices repaired, worst patch normal " << w.degrees
                 << " degrees, least relative Jacobian " << w.jacobian);
    CHECK(w.jacobian > 0.0);
    CHECK(w.degrees < 77.0);
  }
}

TEST_CASE("the normal repair is the same on one thread and on all") {
  const std::string path = test::test_mesh("wingnut.obj");
  const Model all = load_model(path);
  const Model one = [&] {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    return load_model(path);
  }();
  CHECK(all.normal_repair().vertices > 100);
  CHECK(differing_corners(all, one) == 0);
  CHECK(all.normal_repair().patches_checked == one.normal_repair().patches_checked);
}
