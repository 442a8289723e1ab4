// The smooth surface: interpolation, G1 continuity, convergence to the smooth surface the mesh
// was sampled from, invariance, derivatives.
#include <doctest/doctest.h>

#include <cmath>
#include <functional>
#include <random>
#include <vector>
#include <string>
#include <numbers>

#include "geotrace/engine/model.h"
#include "geotrace/mesh/generators.h"
#include "geotrace/surface/png1.h"
#include "support.h"

using namespace geotrace;

namespace {

using Bary = std::array<double, 3>;

Model model_of(TriangleSoup soup, NormalSource normals = NormalSource::file) {
  return make_model(std::move(soup), {.normals = normals});
}

// Barycentric grid points of a face, corners and edges included.
std::vector<Bary> face_grid(int n) {
  std::vector<Bary> pts;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) pts.push_back({double(n - i - j) / n, double(i) / n, double(j) / n});
  return pts;
}

// Max and mean over dense samples of |F(x)| / |grad F(x)|: the distance to an implicit surface
// to first order, exact to ~err^2 at these error levels. Edges are sampled too; there PN and
// PNG1 share the same boundary cubic, so where the max sits on an edge both report it alike.
struct Distance {
  double max = 0.0, mean = 0.0;
};
Distance distance_to(const Png1Surface& s, const std::function<double(const Vec3&)>& F,
                     const std::function<Vec3(const Vec3&)>& grad) {
  Distance d;
  const auto grid = face_grid(8);
  std::size_t n = 0;
  for (std::size_t f = 0; f < s.face_count(); ++f)
    for (const Bary& l : grid) {
      const Vec3 x = s.position(Face{std::uint32_t(f)}, l);
      const double e = std::abs(F(x)) / norm(grad(x));
      d.max = std::max(d.max, e);
      d.mean += e;
      ++n;
    }
  d.mean /= double(n);
  return d;
}
double max_distance(const Png1Surface& s, const std::function<double(const Vec3&)>& F,
                    const std::function<Vec3(const Vec3&)>& grad) {
  return distance_to(s, F, grad).max;
}

double sphere_error(int level, SurfaceKind kind, EdgeNormal edge_normal = EdgeNormal::corners) {
  const Model m = model_of(make_icosphere(level));
  const Png1Surface s(m.mesh(), m.normals(), {.kind = kind, .edge_normal = edge_normal});
  return max_distance(
      s, [](const Vec3& x) { return norm(x) - 1.0; }, [](const Vec3& x) { return normalize(x); });
}

// Checks G1 along every interior edge: both patches give the same point (crease edges too) and
// parallel normals (opposite across twisted edges; not at creases). Returns the largest normal
// mismatch seen.
double max_edge_normal_jump(const Model& m, const Png1Surface& s, bool expect_g1) {
  const HalfedgeMesh& mesh = m.mesh();
  double worst_jump = 0.0, worst_gap = 0.0;
  for (std::size_t e = 0; e < mesh.edge_count(); ++e) {
    const Halfedge h = HalfedgeMesh::halfedge(Edge{std::uint32_t(e)});
    if (mesh.is_boundary(Edge{std::uint32_t(e)})) continue;
    const Face f = mesh.face(h);
    const int ia = mesh.corner_index(h);
    const int ib = mesh.corner_index(mesh.next(h));
    const int k = ib == (ia + 1) % 3 ? ia : ib;  // the edge's index in f
    const bool crease = s.is_crease(f, k);
    for (double t : {0.0, 1e-7, 0.1, 0.3, 0.5, 0.77, 0.9, 1 - 1e-7, 1.0}) {
      SurfacePoint p{f, {0.0, 0.0, 0.0}};
      p.bary[ia] = 1 - t;
      p.bary[ib] = t;
      const SurfacePoint q = map_across_edge(mesh, h, p);
      const SurfaceSample a = s.eval(p), b = s.eval(q);
      worst_gap = std::max(worst_gap, norm(a.position - b.position));
      if (crease) continue;
      const double sign = mesh.twisted(Edge{std::uint32_t(e)}) ? -1.0 : 1.0;
      worst_jump = std::max(worst_jump, norm(a.normal - sign * b.normal));
    }
  }
  CHECK(worst_gap < 1e-12);  // the boundary curve is shared (C0) for PN and PNG1 alike
  if (expect_g1) CHECK(worst_jump < 1e-10);
  return worst_jump;
}

}  // namespace

TEST_CASE("patches interpolate corner positions and normals") {
  for (const std::string& file :
       {test::bundled_mesh("spot_low_resolution.obj"), test::test_mesh("moebius.obj"), test::test_mesh("bob_small.ply")}) {
    CAPTURE(file);
    const Model m = load_model(file);
    for (SurfaceKind kind : {SurfaceKind::png1, SurfaceKind::pn}) {
      const Png1Surface s(m.mesh(), m.normals(), {.kind = kind});
      CHECK(s.folded_corners() == 0);
      double worst_p = 0.0, worst_n = 0.0;
      for (std::size_t f = 0; f < m.mesh().face_count(); ++f) {
        const Face face{std::uint32_t(f)};
        for (int i = 0; i < 3; ++i) {
          Bary l{0, 0, 0};
          l[i] = 1;
          const SurfaceSample x = s.eval(face, l);
          worst_p = std::max(worst_p, norm(x.position - m.mesh().position(m.mesh().corners(face)[i])));
          worst_n = std::max(worst_n, norm(x.normal - m.normals().at(face, i)));
        }
      }
      CHECK(worst_p < 1e-12);
      CHECK(worst_n < 1e-12);
    }
  }
}

namespace {

// A mesh of the G1 check: how it loads, what its normals as chosen do (corners that fold their PN
// panel, and the crease edges they make: shared curve, no common tangent plane) and how many
// vertices the normal repair changes.
struct G1Case {
  std::string name;
  std::function<Model(const LoadOptions&)> load;
  std::size_t folded = 0, creases = 0, repaired = 0;
};

G1Case file_case(const std::string& path, std::size_t folded = 0, std::size_t creases = 0, std::size_t repaired = 0) {
  return {path, [path](const LoadOptions& o) { return load_model(path, o); }, folded, creases, repaired};
}

G1Case soup_case(const std::string& name, const TriangleSoup& soup, std::size_t folded = 0, std::size_t creases = 0,
                 std::size_t repaired = 0) {
  return {name, [soup](const LoadOptions& o) { return make_model(soup, o); }, folded, creases, repaired};
}

// As chosen, every edge but the folded corners' crease edges is G1. Repaired (the default),
// nothing folds, and the repaired vertices (blended, not split, on these meshes) keep one normal
// each: no crease edge at all, G1 everywhere.
void check_g1(const std::vector<G1Case>& cases) {
  for (const G1Case& c : cases) {
    CAPTURE(c.name);
    const Model raw = c.load({.repair_normals = false});
    CHECK(raw.surface().crease_edges() == c.creases);
    CHECK(raw.surface().folded_corners() == c.folded);
    max_edge_normal_jump(raw, raw.surface(), true);
    const Model m = c.load({});
    CHECK(m.normal_repair().split == 0);
    CHECK(m.surface().crease_edges() == 0);
    CHECK(m.surface().folded_corners() == 0);
    CHECK(m.normal_repair().vertices == c.repaired);
    max_edge_normal_jump(m, m.surface(), true);
  }
}

// Every patch is finite with unit normals on a grid and near its corners and edges, whichever
// normal the edges take.
void check_finite_patches(const std::string& name, const Model& m) {
  for (EdgeNormal en : {EdgeNormal::corners, EdgeNormal::faces}) {
    const Png1Surface s(m.mesh(), m.normals(), {.edge_normal = en});
    MESSAGE(name << ": " << s.folded_corners() << " folded corners, " << s.crease_edges() << " crease edges");
    std::size_t bad = 0;
    std::vector<Bary> pts = face_grid(6);
    for (double eps : {1e-12, 1e-8, 1e-4}) pts.push_back({1 - 2 * eps, eps, eps}), pts.push_back({eps, 1 - eps, 0});
    for (std::size_t f = 0; f < s.face_count(); ++f)
      for (const Bary& l : pts) {
        const SurfaceSample x = s.eval(Face{std::uint32_t(f)}, l);
        const Vec3 dn = s.normal_derivative(Face{std::uint32_t(f)}, l, normalize(x.du));
        bad += !is_finite(x.position) || !is_finite(x.du) || !is_finite(x.dv) || !(std::abs(norm(x.normal) - 1) < 1e-12) ||
               !is_finite(dn);
      }
    CHECK(bad == 0);
  }
}

// The 642-vertex sphere with exact normals, vertex 0's turned 86 degrees about a tangent axis:
// more than 90 degrees from some of its faces, whose corners fold (as in test_normal_repair.cpp).
TriangleSoup sphere_with_a_turned_normal() {
  TriangleSoup soup = make_icosphere(3);
  const Vec3 axis = normalize(cross(soup.positions[0], Vec3{0.3, 0.5, 0.8}));
  const double t = 86.0 * std::numbers::pi / 180.0;
  for (std::size_t c = 0; c < soup.corner_normals.size(); ++c) {
    if (soup.triangles[c / 3][c % 3] != 0) continue;
    const Vec3 n = soup.corner_normals[c];
    soup.corner_normals[c] = std::cos(t) * n + std::sin(t) * cross(axis, n) + (1 - std::cos(t)) * dot(axis, n) * axis;
  }
  return soup;
}

}  // namespace

TEST_CASE("PNG1 patches are G1 across every interior edge, plain PN patches are not") {
  {
    const Model m = model_of(make_icosphere(1));
    const double png1 = max_edge_normal_jump(m, Png1Surface(m.mesh(), m.normals()), true);
    const double pn = max_edge_normal_jump(m, Png1Surface(m.mesh(), m.normals(), {.kind = SurfaceKind::pn}), false);
    MESSAGE("80-face icosphere: normal jump PNG1 " << png1 << ", PN " << pn);
    CHECK(pn > 0.02);  // PN's geometric normal jumps by degrees at this resolution
  }
  // The bundled meshes, a strip of 80 columns of 3 rows (as the shared moebius_big.ply), a torus
  // without file normals (as the shared torus.obj: fitted normals), and a fold made on purpose: as
  // on the shared bunny (checked below), one corner folds and its two edges become creases.
  TriangleSoup torus = make_torus(48, 48, 1.0, 0.4);
  torus.corner_normals.clear();
  check_g1({file_case(test::bundled_mesh("spot_low_resolution.obj"), 0, 0, 1), file_case(test::test_mesh("hand_lowres.obj"), 0, 0, 2),
            file_case(test::test_mesh("moebius.obj")), file_case(test::test_mesh("bob_small.ply")),
            soup_case("make_moebius(80, 0.6, 3)", make_moebius(80, 0.6, 3)), soup_case("torus", torus),
            soup_case("sphere, a turned normal", sphere_with_a_turned_normal(), 1, 2, 1)});
  const Model klein = model_of(make_klein_bottle(60, 24), NormalSource::voronoi);
  const Png1Surface ks(klein.mesh(), klein.normals());
  CHECK(ks.folded_corners() == 0);
  max_edge_normal_jump(klein, ks, true);
}

TEST_CASE("on the shared meshes not bundled PNG1 is G1 but at the bunny's folded corner, and finite over creases") {
  if (test::skip_without_shared_meshes()) return;  // licenses that forbid bundling, or too large
  // As chosen, bunny.obj has one corner whose fitted normal folds its PN panel: its two edges
  // there become creases. Every other edge is G1.
  check_g1({file_case(test::shared_mesh("bunny.obj"), 1, 2, 9), file_case(test::shared_mesh("moebius_big.ply")),
            file_case(test::shared_mesh("torus.obj"))});
  // The CAD part's creases, the teapot's seams and skinny triangles (the wingnut is checked below).
  for (const char* file : {"fandisk.obj", "teapot.obj"})
    check_finite_patches(file, load_model(test::shared_mesh(file), {.split_nonmanifold = true}));
}

TEST_CASE("the boundary curve is shared across a crease edge wherever its crease line points") {
  // Two faces meeting along edge P0 P1 (the y axis), with corner normals at P0 that differ per
  // face: a crease there, whose line cross(n, n') is the x axis, perpendicular to the edge. Each
  // face turns that line toward P1 to place its boundary tangent point; the turn is a tie here.
  // Taken each face's own normal first, the two faces' lines had opposite signs and the edge's
  // curve bent to +x in one face and to -x in the other, 0.27 apart along the edge (the C0 break
  // fuzz_trace found on a PN surface, regressions/trace/issue23_surface_off_crease_line_*).
  TriangleSoup soup;
  soup.positions = {{0, 0, 0}, {0, 1, 0}, {1, 0.5, 0}, {-1, 0.5, 0}};
  const Vec3 up{0, 0, 1}, lean_a = normalize(Vec3{0, 0.5, 1}), lean_b = normalize(Vec3{0, -0.5, 1});
  const std::array<std::uint32_t, 3> a{0, 2, 1}, b{0, 1, 3};
  const std::array<Vec3, 3> na{lean_a, up, up}, nb{lean_b, up, up};
  soup.add_polygon(a, na, 1);
  soup.add_polygon(b, nb, 2);
  for (const SurfaceKind kind : {SurfaceKind::png1, SurfaceKind::pn}) {
    CAPTURE(int(kind));
    const Model m = make_model(soup, {.normals = NormalSource::file, .surface = {.kind = kind}});
    CHECK(m.surface().crease_edges() == 1);
    CHECK(m.surface().folded_corners() == 0);
    max_edge_normal_jump(m, m.surface(), false);
    // The curve of the shared edge, from either face: the same control points, bit for bit.
    const auto curve = [&](Face f) {
      const auto& c = m.mesh().corners(f);
      for (int k = 0; k < 3; ++k)
        if (c[k] == Vertex{0} && c[(k + 1) % 3] == Vertex{1}) return m.surface().edge_curve(f, k);
        else if (c[k] == Vertex{1} && c[(k + 1) % 3] == Vertex{0}) {
          auto r = m.surface().edge_curve(f, k);
          std::swap(r[0], r[3]);
          std::swap(r[1], r[2]);
          return r;
        }
      FAIL("the faces do not share edge 0 1");
      return std::array<Vec3, 4>{};
    };
    const auto from_a = curve(Face{0}), from_b = curve(Face{1});
    for (int i = 0; i < 4; ++i) CHECK(from_a[i] == from_b[i]);
  }
}

TEST_CASE("PNG1 with corner-normal edge planes converges to the sphere at fourth order") {
  // Max radial error at 162 / 642 / 2562 vertices, PNG1-R (corner m_e) against plain PN and
  // face-normal edge planes (docs/mathematics.md §3.3, §6.3).
  const double png1[3] = {sphere_error(2, SurfaceKind::png1), sphere_error(3, SurfaceKind::png1),
                          sphere_error(4, SurfaceKind::png1)};
  const double pn[3] = {sphere_error(2, SurfaceKind::pn), sphere_error(3, SurfaceKind::pn),
                        sphere_error(4, SurfaceKind::pn)};
  const double faces[3] = {sphere_error(2, SurfaceKind::png1, EdgeNormal::faces),
                           sphere_error(3, SurfaceKind::png1, EdgeNormal::faces),
                           sphere_error(4, SurfaceKind::png1, EdgeNormal::faces)};
  MESSAGE("sphere radial error PNG1 " << png1[0] << " " << png1[1] << " " << png1[2]);
  MESSAGE("sphere radial error PN   " << pn[0] << " " << pn[1] << " " << pn[2]);
  MESSAGE("sphere radial error PNG1 with face-normal edge planes " << faces[0] << " " << faces[1] << " " << faces[2]);
  // Measured here (dense sampling): PNG1 2.64e-4, 1.73e-5, 1.09e-6; PN 4.55e-4, 2.98e-5, 1.88e-6.
  // Bounds: the figures + 10%.
  CHECK(png1[0] < 2.9e-4);
  CHECK(png1[1] < 1.9e-5);
  CHECK(png1[2] < 1.2e-6);
  CHECK(pn[2] < 2.1e-6);
  for (int i = 0; i < 2; ++i) {
    CHECK(std::log2(png1[i] / png1[i + 1]) > 3.8);
    CHECK(std::log2(pn[i] / pn[i + 1]) > 3.8);
    CHECK(png1[i] < pn[i]);
  }
  // Face-normal edge planes lose an order or two at fine levels (docs/mathematics.md §3.3).
  CHECK(std::log2(faces[1] / faces[2]) < 3.0);
  CHECK(faces[2] > 5 * png1[2]);
}

namespace {

Distance ellipsoid_error(int n, SurfaceKind kind, EdgeNormal edge_normal = EdgeNormal::corners) {
  const Model m = model_of(make_ellipsoid(n, n, 2, 2, 3));
  const Png1Surface s(m.mesh(), m.normals(), {.kind = kind, .edge_normal = edge_normal});
  return distance_to(
      s, [](const Vec3& x) { return x.x * x.x / 4 + x.y * x.y / 4 + x.z * x.z / 9 - 1; },
      [](const Vec3& x) { return Vec3{x.x / 2, x.y / 2, 2 * x.z / 9}; });
}

Distance torus_error(int n, SurfaceKind kind, EdgeNormal edge_normal = EdgeNormal::corners) {
  const Model m = model_of(make_torus(2 * n, n, 3, 1));
  const Png1Surface s(m.mesh(), m.normals(), {.kind = kind, .edge_normal = edge_normal});
  return distance_to(
      s,
      [](const Vec3& x) {
        const double rho = std::hypot(x.x, x.y);
        return (rho - 3) * (rho - 3) + x.z * x.z - 1;
      },
      [](const Vec3& x) {
        const double rho = std::hypot(x.x, x.y);
        return Vec3{2 * (rho - 3) * x.x / rho, 2 * (rho - 3) * x.y / rho, 2 * x.z};
      });
}

void check_order(const std::string& what, const Distance d[3], double min_order) {
  const double o1 = std::log2(d[0].max / d[1].max), o2 = std::log2(d[1].max / d[2].max);
  const double m1 = std::log2(d[0].mean / d[1].mean), m2 = std::log2(d[1].mean / d[2].mean);
  MESSAGE(what << ": max " << d[0].max << ", " << d[1].max << ", " << d[2].max << " (orders " << o1 << ", " << o2
               << "); mean " << d[0].mean << ", " << d[1].mean << ", " << d[2].mean << " (orders " << m1 << ", " << m2
               << ")");
  CHECK(o1 > min_order);
  CHECK(o2 > min_order);
  CHECK(m2 > min_order);
}

}  // namespace

TEST_CASE("with exact normals the surface converges at fourth order on ellipsoids and tori") {
  for (SurfaceKind kind : {SurfaceKind::png1, SurfaceKind::pn}) {
    const std::string name = kind == SurfaceKind::png1 ? "PNG1" : "PN";
    const Distance e[3] = {ellipsoid_error(10, kind), ellipsoid_error(20, kind), ellipsoid_error(40, kind)};
    const Distance t[3] = {torus_error(6, kind), torus_error(12, kind), torus_error(24, kind)};
    check_order("ellipsoid " + name, e, 3.5);
    check_order("torus " + name, t, 3.5);
  }
  const Distance ef[3] = {ellipsoid_error(10, SurfaceKind::png1, EdgeNormal::faces),
                          ellipsoid_error(20, SurfaceKind::png1, EdgeNormal::faces),
                          ellipsoid_error(40, SurfaceKind::png1, EdgeNormal::faces)};
  check_order("ellipsoid PNG1, face-normal edge planes", ef, 1.5);
}

TEST_CASE("flipping the sign of any file normal does not change the surface at all") {
  TriangleSoup soup = make_icosphere(2);
  for (Vec3& p : soup.positions) p = Vec3{p.x * 1.3, p.y, p.z * 0.8};  // not a sphere
  const Model a = model_of(soup);
  std::mt19937 rng(11);
  for (Vec3& n : soup.corner_normals)
    if (rng() % 2) n = -n;
  const Model b = model_of(soup);
  const Png1Surface sa(a.mesh(), a.normals()), sb(b.mesh(), b.normals());
  for (std::size_t f = 0; f < sa.face_count(); ++f)
    for (const Bary& l : face_grid(4)) {
      const SurfaceSample x = sa.eval(Face{std::uint32_t(f)}, l), y = sb.eval(Face{std::uint32_t(f)}, l);
      CHECK(x.position == y.position);
      CHECK(x.normal == y.normal);
    }
}

TEST_CASE("analytic first derivatives match central differences, the normal derivative matches Richardson") {
  const Model m = load_model(test::bundled_mesh("spot_low_resolution.obj"));
  const Png1Surface s(m.mesh(), m.normals());
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst_d = 0.0, worst_n = 0.0, worst_near = 0.0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Face f{std::uint32_t(rng() % m.mesh().face_count())};
    // Random interior points, some within 1e-3 of an edge or a corner.
    double a = u(rng), b = u(rng);
    if (a + b > 1) a = 1 - a, b = 1 - b;
    if (trial % 4 == 1) b *= 1e-3;
    if (trial % 4 == 2) a *= 1e-3, b *= 1e-3;
    const Bary l{1 - a - b, a, b};
    const SurfaceSample x = s.eval(f, l);
    const double h = 1e-6;
    const Bary up{l[0] - h / 2, l[1] + h / 2, l[2]}, um{l[0] + h / 2, l[1] - h / 2, l[2]};
    const Bary vp{l[0] - h / 2, l[1], l[2] + h / 2}, vm{l[0] + h / 2, l[1], l[2] - h / 2};
    const Vec3 fd_u = (s.position(f, up) - s.position(f, um)) / h, fd_v = (s.position(f, vp) - s.position(f, vm)) / h;
    worst_d = std::max({worst_d, norm(fd_u - x.du) / norm(x.du), norm(fd_v - x.dv) / norm(x.dv)});
    // The normal derivative along a unit tangent, against a Richardson-extrapolated central
    // difference at chart steps 2e-3 and 1e-3 (error ~1e-9 here) along the same chart direction.
    const Vec3 t = normalize(std::cos(6.0 * u(rng)) * normalize(x.du) + std::sin(6.0 * u(rng)) * normalize(cross(x.normal, x.du)));
    const Vec3 dn = s.normal_derivative(f, l, t);
    const double g11 = dot(x.du, x.du), g12 = dot(x.du, x.dv), g22 = dot(x.dv, x.dv);
    const double r1 = dot(x.du, t), r2 = dot(x.dv, t), det = g11 * g22 - g12 * g12;
    const double cu = (g22 * r1 - g12 * r2) / det, cv = (g11 * r2 - g12 * r1) / det;
    auto central = [&](double step) {  // `step` in barycentric units
      const double e = step / (std::abs(cu) + std::abs(cv));
      const Bary p{l[0] - e * (cu + cv), l[1] + e * cu, l[2] + e * cv}, q{l[0] + e * (cu + cv), l[1] - e * cu, l[2] - e * cv};
      return (s.eval(f, p).normal - s.eval(f, q).normal) / (2 * e);
    };
    // Away from the corners, where N is smooth enough for the extrapolation to be exact.
    if (std::min({l[0], l[1], l[2]}) > 0.05) {
      const Vec3 rich = (4.0 * central(1e-3) - central(2e-3)) / 3.0;
      worst_n = std::max(worst_n, norm(dn - rich) / std::max(norm(rich), 1.0));
    } else if (std::min({l[0], l[1], l[2]}) > 1e-5) {
      // Near an edge or a corner, where the normal's higher derivatives grow like 1/r: a stencil
      // a thousand times smaller than the distance to the nearest edge.
      worst_near = std::max(worst_near, norm(dn - central(1e-3 * std::min({l[0], l[1], l[2]}))) / std::max(norm(dn), 1.0));
    }
  }
  MESSAGE("max relative error: first derivatives " << worst_d << ", normal derivative " << worst_n
                                                    << " (near edges and corners " << worst_near << ")");
  CHECK(worst_d < 1e-7);
  CHECK(worst_n < 1e-7);
  CHECK(worst_near < 1e-5);  // measured 1.6e-6
}

TEST_CASE("on the unit sphere with exact normals the normal derivative along T is T (shape operator = id)") {
  const Model m = model_of(make_icosphere(3));
  const Png1Surface s(m.mesh(), m.normals());
  double worst = 0.0;
  for (std::size_t f = 0; f < s.face_count(); f += 7)
    for (const Bary& l : face_grid(5)) {
      const SurfaceSample x = s.eval(Face{std::uint32_t(f)}, l);
      for (double angle : {0.0, 1.0, 2.0, 3.0}) {
        const Vec3 t = std::cos(angle) * normalize(x.du) + std::sin(angle) * normalize(cross(x.normal, x.du));
        worst = std::max(worst, norm(s.normal_derivative(Face{std::uint32_t(f)}, l, t) - t));
      }
    }
  MESSAGE("642-vertex sphere: max |dN(T) - T| = " << worst);
  CHECK(worst < 0.05);
}

TEST_CASE("a point on an edge maps to the neighbouring face, across twisted and untwisted edges") {
  const std::string strip = test::test_mesh("moebius.obj");
  for (const std::string& file : {strip, std::string("icosphere:3")}) {
    const Model m = load_model(file);
    const Png1Surface s(m.mesh(), m.normals());
    std::size_t twisted_seen = 0;
    for (std::size_t e = 0; e < m.mesh().edge_count(); ++e) {
      const Edge edge{std::uint32_t(e)};
      if (m.mesh().is_boundary(edge)) continue;
      const Halfedge h = HalfedgeMesh::halfedge(edge);
      twisted_seen += m.mesh().twisted(edge);
      SurfacePoint p{m.mesh().face(h), {0, 0, 0}};
      p.bary[m.mesh().corner_index(h)] = 0.3;
      p.bary[m.mesh().corner_index(m.mesh().next(h))] = 0.7;
      const SurfacePoint q = map_across_edge(m.mesh(), h, p);
      CHECK(q.face == m.mesh().face(HalfedgeMesh::twin(h)));
      const auto flat = [&](const SurfacePoint& x) {
        const auto& c = m.mesh().corners(x.face);
        return x.bary[0] * m.mesh().position(c[0]) + x.bary[1] * m.mesh().position(c[1]) + x.bary[2] * m.mesh().position(c[2]);
      };
      CHECK(norm(flat(p) - flat(q)) < 1e-14);
      CHECK(norm(s.position(p.face, p.bary) - s.position(q.face, q.bary)) < 1e-14);
      const SurfacePoint back = map_across_edge(m.mesh(), HalfedgeMesh::twin(h), q);
      CHECK(back.face == p.face);
      for (int i = 0; i < 3; ++i) CHECK(back.bary[i] == doctest::Approx(p.bary[i]).epsilon(1e-15));
    }
    if (file == strip) CHECK(twisted_seen > 0);
  }
}

TEST_CASE("creases and skinny triangles: every patch is finite with unit normals, everywhere") {
  // The wingnut's creases and 0.6 degree triangles (the shared fandisk and teapot are checked above).
  check_finite_patches("wingnut.obj", load_model(test::test_mesh("wingnut.obj"), {.split_nonmanifold = true}));
}
