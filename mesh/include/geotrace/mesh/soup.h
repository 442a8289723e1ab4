// A triangle soup: what the readers produce and the half-edge builder consumes.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "geotrace/mesh/vec3.h"

namespace geotrace {

struct TriangleSoup {
  std::string source;                                  // file path (or a label), for messages
  std::vector<Vec3> positions;                         // every vertex of the file, used or not
  std::vector<std::array<std::uint32_t, 3>> triangles; // corner order as in the file
  // File normals, one per triangle corner (3 * triangles.size()), as read (not normalised).
  // Empty when the file has none; a corner whose file gave no normal holds the zero vector.
  std::vector<Vec3> corner_normals;
  // Where each triangle came from: the polygon it was cut from (polygons with n corners become
  // n - 2 consecutive triangles, a fan from the polygon's first corner) and the 1-based line of
  // that polygon in the file (0 where the format has no lines, e.g. binary PLY).
  std::vector<std::uint32_t> triangle_polygon;
  std::vector<std::uint64_t> polygon_line;

  // "file.obj: line 12" or "file.ply: face 7": where triangle t came from.
  std::string where(std::size_t t) const;

  // Append polygon `corners` (indices already validated), fan-triangulated from corners[0].
  // `normals` is empty or holds one normal per corner.
  void add_polygon(std::span<const std::uint32_t> corners, std::span<const Vec3> normals,
                   std::uint64_t line);
};

// Checks what every reader's output must satisfy before the half-edge builder sees it:
// at least one face, finite coordinates, no repeated index in a face, no zero-area face,
// finite normals. Throws InputError naming the file and line (or face).
void validate_soup(const TriangleSoup& soup);

}  // namespace geotrace
