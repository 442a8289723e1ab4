#include "geotrace/mesh/soup.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "geotrace/mesh/errors.h"
#include "geotrace/mesh/format.h"

namespace geotrace {

std::string TriangleSoup::where(std::size_t t) const {
  std::ostringstream s;
  s << source << ": ";
  const std::uint32_t polygon = t < triangle_polygon.size() ? triangle_polygon[t] : std::uint32_t(t);
  const std::uint64_t line = polygon < polygon_line.size() ? polygon_line[polygon] : 0;
  if (line > 0)
    s << "line " << line;
  else
    s << "face " << polygon;
  return s.str();
}

void TriangleSoup::add_polygon(std::span<const std::uint32_t> corners, std::span<const Vec3> normals,
                               std::uint64_t line) {
  const auto polygon = static_cast<std::uint32_t>(polygon_line.size());
  polygon_line.push_back(line);
  const bool with_normals = !normals.empty();
  if (with_normals && corner_normals.size() < 3 * triangles.size())
    corner_normals.resize(3 * triangles.size());  // earlier faces had no normals
  for (std::size_t k = 1; k + 1 < corners.size(); ++k) {
    triangles.push_back({corners[0], corners[k], corners[k + 1]});
    triangle_polygon.push_back(polygon);
    if (with_normals) {
      corner_normals.push_back(normals[0]);
      corner_normals.push_back(normals[k]);
      corner_normals.push_back(normals[k + 1]);
    } else if (!corner_normals.empty()) {
      corner_normals.insert(corner_normals.end(), 3, Vec3{});
    }
  }
}

void validate_soup(const TriangleSoup& soup) {
  if (soup.triangles.empty()) throw InputError(soup.source + ": no faces");
  for (std::size_t v = 0; v < soup.positions.size(); ++v)
    if (!is_finite(soup.positions[v]))
      throw InputError(soup.source + ": vertex " + std::to_string(v) + " has a non-finite coordinate " +
                       format_point(soup.positions[v]));
  for (std::size_t t = 0; t < soup.triangles.size(); ++t) {
    const auto& tri = soup.triangles[t];
    for (std::uint32_t i : tri)
      if (i >= soup.positions.size())
        throw InputError(soup.where(t) + ": vertex index " + std::to_string(i) + " out of range (" +
                         std::to_string(soup.positions.size()) + " vertices)");
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0])
      throw InputError(soup.where(t) + ": face uses vertex " +
                       std::to_string(tri[0] == tri[1] || tri[0] == tri[2] ? tri[0] : tri[1]) + " twice");
    const Vec3& a = soup.positions[tri[0]];
    const Vec3& b = soup.positions[tri[1]];
    const Vec3& c = soup.positions[tri[2]];
    // Zero area to rounding: twice the area against the squared longest edge. A needle with a
    // 1e-6 rad angle scores ~1e-6; collinear corners score ~1e-16.
    const double longest2 = std::max({norm2(b - a), norm2(c - b), norm2(a - c)});
    if (!(norm(cross(b - a, c - a)) > 1e-12 * longest2))
      throw InputError(soup.where(t) + ": zero-area face (vertices " + std::to_string(tri[0]) + ", " +
                       std::to_string(tri[1]) + ", " + std::to_string(tri[2]) + " are collinear or coincide)");
  }
  for (std::size_t c = 0; c < soup.corner_normals.size(); ++c)
    if (!is_finite(soup.corner_normals[c]))
      throw InputError(soup.where(c / 3) + ": non-finite normal " + format_point(soup.corner_normals[c]));
}

}  // namespace geotrace
