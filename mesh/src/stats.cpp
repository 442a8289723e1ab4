#include "geotrace/mesh/stats.h"

#include <algorithm>
#include <limits>

namespace geotrace {

MeshStats compute_stats(const HalfedgeMesh& mesh) {
  MeshStats s;
  s.vertices = mesh.vertex_count();
  s.edges = mesh.edge_count();
  s.faces = mesh.face_count();
  s.boundary_loops = mesh.boundary_loop_count();
  s.twisted_edges = mesh.twisted_edge_count();
  s.orientable = mesh.orientable();
  s.components.resize(mesh.component_count());

  constexpr double inf = std::numeric_limits<double>::infinity();
  s.bbox_min = {inf, inf, inf};
  s.bbox_max = {-inf, -inf, -inf};
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    const Vertex vv{std::uint32_t(v)};
    if (!mesh.is_referenced(vv)) continue;
    ++s.referenced_vertices;
    ++s.components[mesh.component(mesh.face(mesh.halfedge(vv)))].vertices;
    const Vec3& p = mesh.position(vv);
    s.bbox_min = {std::min(s.bbox_min.x, p.x), std::min(s.bbox_min.y, p.y), std::min(s.bbox_min.z, p.z)};
    s.bbox_max = {std::max(s.bbox_max.x, p.x), std::max(s.bbox_max.y, p.y), std::max(s.bbox_max.z, p.z)};
  }
  double length_sum = 0.0;
  for (std::size_t e = 0; e < mesh.edge_count(); ++e) {
    const Halfedge h = HalfedgeMesh::halfedge(Edge(std::uint32_t(e)));
    length_sum += norm(mesh.position(mesh.tip(h)) - mesh.position(mesh.tail(h)));
    ComponentStats& c = s.components[mesh.component(mesh.face(h))];
    ++c.edges;
    if (mesh.is_boundary(Edge(std::uint32_t(e)))) {
      ++s.boundary_edges;
      c.closed = false;
    }
  }
  s.mean_edge_length = s.edges > 0 ? length_sum / double(s.edges) : 0.0;
  for (std::size_t f = 0; f < mesh.face_count(); ++f) ++s.components[mesh.component(Face(std::uint32_t(f)))].faces;
  for (std::size_t i = 0; i < mesh.boundary_loop_count(); ++i)
    ++s.components[mesh.component(mesh.face(HalfedgeMesh::twin(mesh.halfedge_of_loop(i))))].boundary_loops;
  for (std::size_t c = 0; c < s.components.size(); ++c) {
    ComponentStats& cs = s.components[c];
    cs.orientable = mesh.component_orientable(c);
    cs.euler_characteristic = (long long)cs.vertices - (long long)cs.edges + (long long)cs.faces;
    if (cs.closed) cs.genus = cs.orientable ? (2 - cs.euler_characteristic) / 2 : 2 - cs.euler_characteristic;
  }
  s.euler_characteristic = (long long)s.referenced_vertices - (long long)s.edges + (long long)s.faces;
  return s;
}

double normalize_to_cube(TriangleSoup& soup) {
  std::vector<std::uint8_t> used(soup.positions.size(), 0);
  for (const auto& t : soup.triangles)
    for (std::uint32_t i : t) used[i] = 1;
  constexpr double inf = std::numeric_limits<double>::infinity();
  Vec3 lo{inf, inf, inf}, hi{-inf, -inf, -inf};
  for (std::size_t v = 0; v < soup.positions.size(); ++v) {
    if (!used[v]) continue;
    const Vec3& p = soup.positions[v];
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  const double longest = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  if (!(longest > 0.0)) return 1.0;
  const double scale = 2.0 / longest;
  const Vec3 centre = 0.5 * (lo + hi);
  for (Vec3& p : soup.positions) p = (p - centre) * scale;
  return scale;
}

}  // namespace geotrace
