// Normals that do not fold M-hat (docs/mathematics.md §3.4).
//
// Vertex normals from any source can lean far from the faces they serve: a fitted or averaged
// normal on a sharp machined edge, a thin ridge or a noisy scan, or a file's normals. A corner
// normal behind its face folds the corner's PN panel; one that grazes the face (more than
// repair_corner_max_degrees from it) or a patch whose own normal turns that far from the face
// somewhere inside makes the normal projection onto M ill-posed, and a patch whose chart
// Jacobian changes sign inside is no immersion at all. No tracer can be right on such a surface.
//
// repair_normals() checks every corner and every patch at risk, and changes the normals of the
// vertices at fault, one vertex at a time and only as far as needed, in levels:
//   1-4  blend the vertex normal toward the axis of the narrowest cone about its fan's face
//        normals (a quarter of the way, half, three quarters, all of it);
//   5-7  split the vertex's normal per crease sector: the fan is cut at the edges whose faces
//        meet at more than 60 degrees (level 5), 30 degrees (6), or at every edge (7: each
//        corner takes its face's own normal, a flat corner). Each sector's normal is its faces'
//        average made perpendicular to the cut edges that bound it, so the crease line between
//        two sectors (the cross product of their normals) runs along the cut edge.
// A vertex takes the first level at which all of its corners pass the corner criterion; then the
// patches are rebuilt and checked, and a face that still fails raises the level of its worst
// corner's vertex. Level 7 at all three corners gives the flat triangle, which always passes, so
// the repair ends; on the shared meshes it ends within a few rounds. Vertices that pass are left
// exactly as they were (bit for bit), so where nothing folds M-hat does not change.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "geotrace/mesh/halfedge_mesh.h"
#include "geotrace/mesh/normals.h"
#include "geotrace/surface/png1.h"

namespace geotrace {

// Why a vertex's normals were repaired: the first criterion one of its corners or patches failed.
enum class RepairReason : std::uint8_t {
  folded_corner,   // a corner normal on the back of its face (the PN corner panel folds)
  grazing_corner,  // a corner normal more than repair_corner_max_degrees from its face's normal
  folded_patch,    // a patch whose chart Jacobian is not positive at a sample (not an immersion)
  tilted_patch,    // a patch whose normal turns more than repair_patch_max_degrees from its face's
};
inline constexpr std::size_t repair_reasons = 4;
// "folded_corner", "grazing_corner", "folded_patch", "tilted_patch".
const char* to_string(RepairReason why) noexcept;

// The corner criterion: every corner normal within this angle of its face's normal. A normal at
// 75 degrees meets the face plane at a slant of 3.7 (tan 75): the normal projection of a point
// a gap d above the face lands 3.7 d to the side, still within an edge where d is small; beyond
// it the slant grows without bound (90 degrees: the panel folds).
inline constexpr double repair_corner_max_degrees = 75.0;
// The patch criterion: M-hat's normal within this angle of the face's normal at every sample,
// for the same reason, and a positive chart Jacobian there.
inline constexpr double repair_patch_max_degrees = 75.0;
// Patches are sampled only where an edge is a crease or the risk r = sin(the largest angle of a
// corner normal from the face's normal) x (the longest edge / the altitude on it) exceeds this:
// r bounds the slope of the patch's control net over the face plane up to a constant, so a tilt
// is dangerous on a sliver that is harmless on a fat triangle. Calibrated on the shared meshes
// with every patch sampled on a 24-per-edge grid before any repair: no patch with r below 1.13
// fails the patch criterion (plane_holes.obj), and r > 0.6 leaves 0-20 % of a real mesh's
// patches to sample (none of a fine smooth one, where the normals barely tilt).
inline constexpr double repair_sample_above_risk = 0.6;
// The levels of repair_normals().
inline constexpr int repair_blend_levels = 4, repair_max_level = 7;

struct NormalRepairReport {
  bool applied = false;                // the repair ran (LoadOptions::repair_normals)
  std::size_t folded_corners_before = 0;  // folded corners of M-hat over the normals as chosen
  std::size_t invalid_patches_before = 0;  // patches failing the patch criterion, before
  std::size_t vertices = 0;            // vertices whose normals changed
  std::size_t corners = 0;             // corners whose normal changed
  std::array<std::size_t, repair_reasons> reasons{};  // the changed vertices, by RepairReason
  std::size_t blended = 0;             // changed vertices at a blend level (1-4)
  std::size_t split = 0;               // changed vertices split per crease sector (levels 5-7)
  std::size_t patches_checked = 0;     // patches sampled (the others are at no risk)
  std::size_t rounds = 0;              // rebuild-and-check rounds after the first build
  std::size_t invalid_patches_after = 0;  // patches failing after the repair (0; degenerate faces aside)
};

// The patch criterion on face f of `surface`: true where its patch is at no risk or passes at
// every sample; else false with `why` set (folded_patch or tilted_patch). Faces of zero area
// pass (they have no normal to measure against).
bool patch_is_valid(const HalfedgeMesh& mesh, const CornerNormals& normals, const Png1Surface& surface, Face f,
                    RepairReason& why, bool& sampled);

// Repairs `normals` in place as above and returns M-hat over the result; `report` says what
// changed. Deterministic for any thread count.
Png1Surface repair_normals(const HalfedgeMesh& mesh, CornerNormals& normals, const SurfaceOptions& options,
                           NormalRepairReport& report);

}  // namespace geotrace
