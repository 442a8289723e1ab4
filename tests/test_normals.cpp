// Mixed-Voronoi corner normals and file normals: areas, accuracy against exact normals, and
// independence from normal signs and face winding.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "geotrace/engine/names.h"
#include "geotrace/mesh/errors.h"
#include "geotrace/mesh/generators.h"
#include "geotrace/mesh/normals.h"
#include "support.h"

using namespace geotrace;
using geotrace::test::build_checked;

namespace {

double max_angle_to_exact(const HalfedgeMesh& m, const CornerNormals& n, const std::vector<Vec3>& exact) {
  double worst = 0.0;
  for (std::size_t f = 0; f < m.face_count(); ++f)
    for (int i = 0; i < 3; ++i) {
      const Vec3& got = n.at(Face(std::uint32_t(f)), i);
      const Vec3& want = exact[m.corners(Face(std::uint32_t(f)))[i].idx()];
      worst = std::max(worst, std::atan2(norm(cross(got, want)), dot(got, want)));
    }
  return worst;
}

// An icosphere whose vertices are jittered tangentially (still on the sphere), so that its
// triangles are irregular and some are obtuse.
TriangleSoup jittered_sphere(int level, double amount, unsigned seed) {
  TriangleSoup s = make_icosphere(level);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-amount, amount);
  for (Vec3& p : s.positions) p = normalize(p + Vec3{u(rng), u(rng), u(rng)});
  s.corner_normals.clear();
  for (const auto& t : s.triangles)
    for (std::uint32_t v : t) s.corner_normals.push_back(s.positions[v]);
  return s;
}

}  // namespace

TEST_CASE("mixed Voronoi corner areas of every face sum to its area, obtuse faces included") {
  const TriangleSoup soup = jittered_sphere(2, 0.08, 1);
  const BuiltMesh b = build_checked(soup);
  const std::vector<double> areas = mixed_voronoi_corner_areas(b.mesh);
  int obtuse = 0;
  for (std::size_t f = 0; f < b.mesh.face_count(); ++f) {
    const Face face{std::uint32_t(f)};
    CHECK(areas[3 * f] + areas[3 * f + 1] + areas[3 * f + 2] == doctest::Approx(b.mesh.face_area(face)).epsilon(1e-12));
    for (int i = 0; i < 3; ++i) CHECK(areas[3 * f + i] > 0.0);
    const auto& c = b.mesh.corners(face);
    for (int i = 0; i < 3; ++i)
      obtuse += dot(b.mesh.position(c[(i + 1) % 3]) - b.mesh.position(c[i]),
                    b.mesh.position(c[(i + 2) % 3]) - b.mesh.position(c[i])) < 0.0;
  }
  CHECK(obtuse > 0);  // the jitter really produced obtuse triangles
}

TEST_CASE("Voronoi normals converge to the sphere's exact normals at first order in the max norm") {
  // Measured max angle to the exact normal (rad), levels 2, 3, 4:
  //   icosphere            0.0217, 0.0109, 0.00544  (worst at asymmetric valence-6 stars; plain
  //                        area weights give 0.0236, 0.0118, 0.00591, angle weights 0.0104, ...)
  //   jittered icosphere   0.141, 0.0776, 0.0426    (jitter ~0.3 h: irregular at every scale)
  // Any face-normal average is only first-order accurate where the one-ring is not symmetric;
  // that is why the accuracy tests of the smooth surface use exact normals.
  double previous_regular = 0.0, previous_jittered = 0.0;
  for (int level = 2; level <= 4; ++level) {
    const TriangleSoup regular = make_icosphere(level);
    const TriangleSoup jittered = jittered_sphere(level, 0.3 * std::pow(0.5, level), 2);
    const BuiltMesh br = build_checked(regular), bj = build_checked(jittered);
    const double er = max_angle_to_exact(br.mesh, compute_corner_normals(br.mesh, {}, NormalSource::voronoi, ""), regular.positions);
    const double ej = max_angle_to_exact(bj.mesh, compute_corner_normals(bj.mesh, {}, NormalSource::voronoi, ""), jittered.positions);
    CHECK(er < 0.025 / (1 << (level - 2)));  // the measured values with ~15% margin
    if (level > 2) {
      CHECK(previous_regular / er > 1.9);  // 2x per halving of h
      CHECK(previous_jittered / ej > 1.6);
    }
    previous_regular = er;
    previous_jittered = ej;
  }
}

TEST_CASE("on a regular icosphere the Voronoi normal is the exact normal to round-off at symmetric vertices") {
  const TriangleSoup soup = make_icosphere(0);
  const BuiltMesh b = build_checked(soup);
  const CornerNormals n = compute_corner_normals(b.mesh, {}, NormalSource::voronoi, soup.source);
  CHECK(max_angle_to_exact(b.mesh, n, soup.positions) < 1e-14);
}

TEST_CASE("corner normals do not depend on the signs of the file's normals or on face winding") {
  TriangleSoup soup = jittered_sphere(2, 0.05, 4);
  const BuiltMesh b0 = build_checked(soup);
  const CornerNormals reference = compute_corner_normals(b0.mesh, soup.corner_normals, NormalSource::file, soup.source);
  CHECK(reference.source == NormalSource::file);
  std::mt19937 rng(5);
  TriangleSoup messy = soup;
  for (Vec3& n : messy.corner_normals)
    if (rng() % 2) n = -n;
  for (std::size_t f = 0; f < messy.triangles.size(); f += 7) {  // reverse some faces' winding
    std::swap(messy.triangles[f][1], messy.triangles[f][2]);
    std::swap(messy.corner_normals[3 * f + 1], messy.corner_normals[3 * f + 2]);
  }
  const BuiltMesh b1 = build_checked(messy);
  CHECK(b1.report.faces_flipped > 0);
  const CornerNormals got = compute_corner_normals(b1.mesh, messy.corner_normals, NormalSource::file, soup.source);
  for (std::size_t f = 0; f < soup.triangles.size(); ++f) {
    const bool swapped = f % 7 == 0;
    for (int i = 0; i < 3; ++i) {
      const int j = swapped && i > 0 ? 3 - i : i;  // corners 1 and 2 traded places
      CHECK(got.at(Face(std::uint32_t(f)), j) == reference.at(Face(std::uint32_t(f)), i));
    }
  }
  // Voronoi normals are just as indifferent to the reversed windings.
  const CornerNormals v0 = compute_corner_normals(b0.mesh, {}, NormalSource::voronoi, soup.source);
  const CornerNormals v1 = compute_corner_normals(b1.mesh, {}, NormalSource::voronoi, soup.source);
  for (std::size_t f = 0; f < soup.triangles.size(); ++f)
    for (int i = 0; i < 3; ++i) {
      const int j = f % 7 == 0 && i > 0 ? 3 - i : i;
      CHECK(norm(v1.at(Face(std::uint32_t(f)), j) - v0.at(Face(std::uint32_t(f)), i)) < 1e-15);
    }
}

TEST_CASE("on a Moebius strip each corner normal agrees with its own face, and a vertex's normals agree up to sign") {
  const TriangleSoup soup = make_moebius(48, 0.25);
  const BuiltMesh b = build_checked(soup);
  const HalfedgeMesh& m = b.mesh;
  const CornerNormals n = compute_corner_normals(m, {}, NormalSource::voronoi, soup.source);
  CHECK(n.fallback_corners == 0);
  for (std::size_t f = 0; f < m.face_count(); ++f)
    for (int i = 0; i < 3; ++i) CHECK(dot(n.at(Face(std::uint32_t(f)), i), m.face_normal(Face(std::uint32_t(f)))) > 0.9);
  for (std::size_t v = 0; v < m.vertex_count(); ++v) {
    const Dart first = m.start_dart(Vertex(std::uint32_t(v)));
    const Vec3 n0 = n.at(m.face(first.h), m.corner_index(first.h));
    for (const Dart d : m.faces_around(Vertex(std::uint32_t(v)))) {
      const Vec3& nd = n.at(m.face(d.h), m.corner_index(d.h));
      CHECK(norm(nd - (d.flipped != first.flipped ? -1.0 : 1.0) * n0) < 1e-14);
    }
  }
}

TEST_CASE("--normals auto takes complete file normals, else fitted ones, --normals file without them is an error") {
  const TriangleSoup soup = make_icosphere(1);
  const BuiltMesh b = build_checked(soup);
  CHECK(compute_corner_normals(b.mesh, soup.corner_normals, NormalSource::automatic, "x").source == NormalSource::file);
  CHECK(compute_corner_normals(b.mesh, {}, NormalSource::automatic, "x").source == NormalSource::fitted);
  std::vector<Vec3> partial = soup.corner_normals;
  partial[4] = Vec3{};
  CHECK(compute_corner_normals(b.mesh, partial, NormalSource::automatic, "x").source == NormalSource::fitted);
  // Faceted normals (one per face, as in bunny.obj) are not vertex normals: auto ignores them.
  std::vector<Vec3> faceted;
  for (std::size_t f = 0; f < b.mesh.face_count(); ++f)
    for (int i = 0; i < 3; ++i) faceted.push_back(b.mesh.face_normal(Face{std::uint32_t(f)}));
  CHECK(compute_corner_normals(b.mesh, faceted, NormalSource::automatic, "x").source == NormalSource::fitted);
  CHECK(compute_corner_normals(b.mesh, faceted, NormalSource::file, "x").source == NormalSource::file);
  CHECK_THROWS_WITH_AS(compute_corner_normals(b.mesh, {}, NormalSource::file, "x.obj"),
                       "x.obj: normals = NormalSource::file, but the file has no normals", InputError);
  CHECK_THROWS_WITH_AS(compute_corner_normals(b.mesh, partial, NormalSource::file, "x.obj"),
                       doctest::Contains("face 1 corner 1"), InputError);
  CHECK_THROWS_AS(parse_normal_source("smooth"), InputError);
}

TEST_CASE("corner normals are stored once per vertex where all its corners agree, apart where they differ") {
  // A closed oriented torus: every corner carries its vertex's normal, one entry per vertex.
  const TriangleSoup torus = make_torus(32, 16, 1.0, 0.4);
  const BuiltMesh t = build_checked(torus);
  const CornerNormals tn = compute_corner_normals(t.mesh, {}, NormalSource::voronoi, torus.source);
  CHECK(tn.corner_count() == 3 * t.mesh.face_count());
  CHECK(tn.values.size() == t.mesh.vertex_count());
  // A Moebius strip: corners wound against their fan carry the negated normal, stored apart;
  // each corner still reads the sign its face needs (the Moebius test above checks the signs).
  const TriangleSoup strip = make_moebius(48, 0.25);
  const BuiltMesh s = build_checked(strip);
  const CornerNormals sn = compute_corner_normals(s.mesh, {}, NormalSource::voronoi, strip.source);
  CHECK(sn.values.size() > s.mesh.vertex_count());
  for (std::size_t f = 0; f < s.mesh.face_count(); ++f)
    for (int i = 0; i < 3; ++i) {
      const Face face{std::uint32_t(f)};
      const Vec3& vertex_entry = sn.values[s.mesh.corners(face)[i].idx()];
      const Vec3& n = sn.at(face, i);
      CHECK((n == vertex_entry || n == -vertex_entry));
    }
  // File normals that differ per corner (faceted: each face's own normal) are kept per corner.
  TriangleSoup faceted = make_icosphere(1);
  faceted.corner_normals.clear();
  for (const auto& tri : faceted.triangles) {
    const Vec3 n = normalize(cross(faceted.positions[tri[1]] - faceted.positions[tri[0]],
                                   faceted.positions[tri[2]] - faceted.positions[tri[0]]));
    for (int i = 0; i < 3; ++i) faceted.corner_normals.push_back(n);
  }
  const BuiltMesh fb = build_checked(faceted);
  const CornerNormals fn = compute_corner_normals(fb.mesh, faceted.corner_normals, NormalSource::file, faceted.source);
  for (std::size_t c = 0; c < fn.corner_count(); ++c)
    CHECK(norm(fn.at(Face(std::uint32_t(c / 3)), int(c % 3)) - faceted.corner_normals[c]) < 1e-15);
}
