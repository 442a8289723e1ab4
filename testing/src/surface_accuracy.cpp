#include "geotrace/testing/surface_accuracy.h"

#include <cmath>
#include <random>

#include "geotrace/mesh/generators.h"
#include "geotrace/surface/png1.h"

namespace geotrace::test {

double mean_surface_distance(const HalfedgeMesh& mesh, const CornerNormals& normals, const ImplicitSurface& s) {
  const Png1Surface surface(mesh, normals);
  constexpr double at[7][3] = {{1 / 3., 1 / 3., 1 / 3.}, {0.6, 0.2, 0.2}, {0.2, 0.6, 0.2}, {0.2, 0.2, 0.6},
                               {0.5, 0.5, 0.0},          {0.0, 0.5, 0.5}, {0.5, 0.0, 0.5}};
  double sum = 0.0;
  for (std::uint32_t f = 0; f < mesh.face_count(); ++f)
    for (const auto& b : at) {
      const Vec3 p = surface.position(Face(f), {b[0], b[1], b[2]});
      sum += std::abs(s.F(p)) / norm(s.grad(p));
    }
  return sum / (7.0 * double(mesh.face_count()));
}

TriangleSoup jittered_icosphere() {
  TriangleSoup s = make_icosphere(3);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.25, 0.25);
  constexpr double h = 0.150730;
  for (Vec3& p : s.positions) {
    const Vec3 n = normalize(p);
    const Vec3 e1 = normalize(cross(n, std::abs(n.x) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0})), e2 = cross(n, e1);
    const double a = u(rng), c = u(rng);
    p = normalize(p + h * a * e1 + h * c * e2);
  }
  s.corner_normals.clear();
  for (const auto& t : s.triangles)
    for (const std::uint32_t v : t) s.corner_normals.push_back(s.positions[v]);
  return s;
}

}  // namespace geotrace::test
