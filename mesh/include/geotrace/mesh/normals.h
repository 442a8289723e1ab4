// Per-corner vertex normals: fitted to the two-ring (normal_fit.h), mixed-Voronoi-area weighted
// (Meyer, Desbrun, Schroeder, Barr 2003) or the file's, oriented per face corner so that they also
// make sense on non-orientable meshes.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "geotrace/mesh/halfedge_mesh.h"
#include "geotrace/mesh/normal_fit.h"

namespace geotrace {

enum class NormalSource {
  automatic,  // the file's normals when they are vertex normals (every corner has one, all
              // corners of a vertex parallel), else fitted: faceted per-face normals, as some
              // OBJ files carry, would make the smooth surface flat
  file,       // the file's normals; an error if any corner lacks one
  voronoi,    // mixed-Voronoi-area weighted average of the face normals
  fitted,     // a cubic height function fitted to each vertex's two-ring (normal_fit.h): third-order
              // normals, so M-hat is as accurate as over exact ones; voronoi where no fit holds
};

// How errors about NormalSource::file name it; a front end that names the option otherwise
// replaces this text.
inline constexpr std::string_view kFileNormalsOption = "normals = NormalSource::file";

// Its names ("auto", "file", "voronoi", "fitted") and parse_normal_source are in geotrace/engine/names.h.

struct CornerNormals {
  // Unit normals, three per face in the face's input corner order, each oriented to agree with
  // its face's own half-edge winding. All corners of one vertex carry the same normal up to the
  // sign of their face relative to the vertex fan, so the result never depends on the sign of
  // a file normal or on which way a face of a non-orientable surface winds.
  const Vec3& at(Face f, int corner) const noexcept {
    return values[index.empty() ? face_corners[f.idx()][corner].idx() : index[3 * f.idx() + corner]];
  }
  std::size_t corner_count() const noexcept { return index.empty() ? 3 * face_corners.size() : index.size(); }

  NormalSource source = NormalSource::voronoi;  // what was used: file, voronoi or fitted
  // Corners whose vertex normal was degenerate (the fan's weighted normals cancel); they carry
  // their face normal instead.
  std::size_t fallback_corners = 0;
  // fitted: the vertices that kept their Voronoi normal, by FitFallback reason (index 0 unused).
  std::array<std::size_t, fit_fallback_reasons> fit_fallbacks{};
  std::size_t fit_fallback_vertices() const noexcept {
    std::size_t n = 0;
    for (const std::size_t k : fit_fallbacks) n += k;
    return n;
  }

  // The storage: corner 3 * face + i has the normal values[index[3 * face + i]]. values holds one
  // normal per vertex (its first corner's in fan order; unused where no face uses the vertex),
  // then, vertex by vertex, the normals of the corners that differ from it in any bit (the face
  // normal where a fan cancels, the negated normal on faces wound against the fan, a file normal
  // that is not its vertex's). With true vertex normals that is 4 bytes per corner and 24 per
  // vertex instead of 24 per corner: 72 -> 24 MB on a million faces. Where no corner differs,
  // index is empty and corner 3 * face + i reads values[face_corners[face][i]], the mesh's own
  // corners (viewed: the mesh must outlive the normals; the Model declares it first): 24 -> 12 MB.
  std::vector<std::uint32_t> index;
  std::vector<Vec3> values;
  std::span<const std::array<Vertex, 3>> face_corners;
};

// The mixed Voronoi area of each face corner (three per face, input corner order). The areas
// of a face sum to its area.
std::vector<double> mixed_voronoi_corner_areas(const HalfedgeMesh& mesh);

// `file_normals` holds the file's normal of every face corner (empty if it has none; a zero
// vector where a corner has none). `source_name` names the file in error messages.
CornerNormals compute_corner_normals(const HalfedgeMesh& mesh, std::span<const Vec3> file_normals,
                                     NormalSource source, const std::string& source_name);

}  // namespace geotrace
