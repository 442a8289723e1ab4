#include "geotrace/geotrace.h"

namespace geotrace {

Model model_from_arrays(std::span<const Vec3> positions, std::span<const std::array<std::uint32_t, 3>> triangles,
                        std::span<const Vec3> vertex_normals, const LoadOptions& options) {
  TriangleSoup soup;
  soup.source = "arrays";
  soup.positions.assign(positions.begin(), positions.end());
  if (!vertex_normals.empty() && vertex_normals.size() != positions.size())
    throw InputError("arrays: " + std::to_string(vertex_normals.size()) + " normals for " +
                     std::to_string(positions.size()) + " vertices");
  for (const auto& t : triangles) {
    for (std::uint32_t i : t)
      if (i >= positions.size())
        throw InputError("arrays: face " + std::to_string(soup.triangles.size()) + ": vertex index " + std::to_string(i) +
                         " out of range (" + std::to_string(positions.size()) + " vertices)");
    soup.triangles.push_back(t);
    soup.triangle_polygon.push_back(std::uint32_t(soup.polygon_line.size()));
    soup.polygon_line.push_back(0);
    for (std::uint32_t i : t)
      if (!vertex_normals.empty()) soup.corner_normals.push_back(vertex_normals[i]);
  }
  return make_model(std::move(soup), options);
}

}  // namespace geotrace
