// The smooth surface M-hat over a triangle mesh: one curved cubic patch per face.
//
// PNG1-R (docs/mathematics.md §3.2): each face's patch interpolates its corner positions and
// normals like a PN triangle (Vlachos et al. 2001); its boundary curves depend only on the edge's
// two end points and normals, so neighbours share them, and its first row of control points
// blends, per edge, two cubic sub-patches shaped like the edge's two corner panels (the
// construction of Fuenfzig, Mueller, Hansford, Farin 2008, as reconstructed from its abstract and
// the one public implementation). Along every edge both patches then have the same tangent plane
// (G1); at a vertex all patches share the vertex tangent plane. The edge-plane normal is
// normalize(N_a + N_b) of the edge's corner normals (§3.3: fourth-order accurate), or optionally
// the average of the two flat face normals (second order at fine levels).
//
// Plain PN triangles are kept for comparison (SurfaceKind::pn): C0 only, normals jump at edges.
//
// Conventions: barycentric coordinates l = (l0, l1, l2) refer to the face's corners in input
// order. Derivatives are taken in the chart (u, v) = (l1, l2), l0 = 1 - u - v:
// du = dS/du = dS/dl1 - dS/dl0, dv = dS/dv = dS/dl2 - dS/dl0. Normals are unit and oriented like
// the face's own half-edge winding (so they flip across a twisted edge of a non-orientable mesh).
//
// Sharp features: where a vertex carries different normals in different faces (file normals split
// at a crease), an edge whose two faces disagree at an end point is a crease edge. Its boundary
// curve is still shared (its end tangents follow the crease line, the cross product of the two
// normals), but each side keeps its own tangent plane: creases stay sharp (C0, not G1). With
// one normal per vertex (Voronoi normals, or smooth file normals) there are no crease edges and
// sharp mesh features are rounded over by the smooth patches.
//
// Degenerate normal data: a corner whose PN corner panel folds (the tangent points leave the
// corner on the wrong side of the normal) uses its face's flat normal instead, in that face only;
// such corners are counted in folded_corners().
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <span>
#include <vector>

#include "geotrace/mesh/halfedge_mesh.h"
#include "geotrace/mesh/normals.h"
#include "geotrace/mesh/surface_point.h"

namespace geotrace {

enum class SurfaceKind { png1, pn };
enum class EdgeNormal {
  corners,  // m_e = normalize(N_a + N_b), the corner normals of the edge
  faces,    // m_e = normalize(n_f + s n_g), the two flat face normals (s = -1 across a twist)
};

struct SurfaceOptions {
  SurfaceKind kind = SurfaceKind::png1;
  EdgeNormal edge_normal = EdgeNormal::corners;
};

// Position, first derivatives in the (u, v) chart and unit normal of a patch at one point.
struct SurfaceSample {
  Vec3 position, du, dv, normal;
};

class Png1Surface {
 public:
  Png1Surface() = default;
  // Builds every patch in parallel (oneTBB); O(F). The surface views the mesh's positions and
  // corners: `mesh` must outlive it.
  Png1Surface(const HalfedgeMesh& mesh, const CornerNormals& normals, const SurfaceOptions& options = {});

  // The patch of face f at barycentrics l (l may leave the face by round-off; finite always).
  SurfaceSample eval(Face f, const std::array<double, 3>& l) const noexcept;
  Vec3 position(Face f, const std::array<double, 3>& l) const noexcept;
  SurfaceSample eval(const SurfacePoint& p) const noexcept { return eval(p.face, p.bary); }

  // The sample plus the chart partials of the unit normal, N_u and N_v: enough to apply the
  // shape operator to any tangent vector at that point.
  struct ShapeSample {
    SurfaceSample sample;
    Vec3 normal_u, normal_v;
    // The dual basis of (du, dv) in the tangent plane: the chart coordinates of a vector t by
    // least squares are (chart_u . t, chart_v . t); zero where du, dv are (nearly) parallel.
    Vec3 chart_u, chart_v;
    // dN(t) = cu N_u + cv N_v, (cu, cv) the chart coordinates of t.
    Vec3 normal_derivative(const Vec3& t) const noexcept { return dot(chart_u, t) * normal_u + dot(chart_v, t) * normal_v; }
  };
  // N_u, N_v are analytic: from the second partials of the patch (its rational blends
  // differentiated twice). At a corner, where the patch is only C1 and second derivatives depend
  // on the direction of approach, they are central differences of the analytic unit normal at a
  // chart step of 1e-5 along two of the face's edge directions, one-sided (second order) where a
  // central stencil would leave the face: truncation ~1e-10 times the normal's third derivative.
  ShapeSample shape(Face f, const std::array<double, 3>& l) const noexcept;
  // shape() at two points (l in face f, m in face g) at once, in the two lanes of one SIMD
  // evaluation: the same numbers as two calls, for about the cost of one (two calls where either
  // point is a corner). An automatic step's end on an edge and the same point across it.
  void shape_pair(Face f, const std::array<double, 3>& l, Face g, const std::array<double, 3>& m, ShapeSample& at_f,
                  ShapeSample& at_g) const noexcept;
  // The derivative of the unit normal along tangent vector t at (f, l): the shape operator
  // applied to t, dN/ds in the tangent ODE.
  Vec3 normal_derivative(Face f, const std::array<double, 3>& l, const Vec3& t) const noexcept;

  // The Bezier control points of the boundary curve of face f from corner k to corner k + 1:
  // the patch restricted to that edge is exactly this cubic (its rational blends are constant
  // there), and the face across the edge has the same curve (§3.2).
  std::array<Vec3, 4> edge_curve(Face f, int k) const noexcept {
    // The patch's tangent points at l_v = 0, v the corner opposite the edge: edge 0 -> 1 has
    // t_01 = B[2][2], t_10 = A[1][0]; edge 1 -> 2 has t_12 = B[0][2], t_21 = A[2][0]; edge 2 -> 0
    // has t_20 = B[1][2], t_02 = A[0][0].
    const Patch& p = patches_[f.idx()];
    const int next = (k + 1) % 3, after = (k + 2) % 3;
    return {corner_point(f, k), p.b[after][2], p.a[next][0], corner_point(f, next)};
  }

  // Builds the patches of `faces` again over changed normals (normal_repair.h): the list must
  // hold every face with a corner at a vertex whose normals changed (a face's creases depend on
  // its neighbours' normals at their shared vertices, so those neighbours are in it too); the
  // counts are taken again over all faces. O(F) for the counts, serial.
  void rebuild(const HalfedgeMesh& mesh, const CornerNormals& normals, std::span<const Face> faces,
               const SurfaceOptions& options = {});

  SurfaceKind kind() const noexcept { return kind_; }
  std::size_t face_count() const noexcept { return face_count_; }
  std::size_t folded_corners() const noexcept { return folded_corners_; }
  std::size_t crease_edges() const noexcept { return crease_edges_; }
  // True if edge k of face f (from corner k to corner k + 1) is a crease: the tangent planes of
  // the two sides differ there (the tracer projects the tangent when it crosses one).
  bool is_crease(Face f, int k) const noexcept { return (flags_[f.idx()] >> k) & 1u; }
  // The patch and the face's flags byte; the corner points are the mesh's own positions.
  static constexpr std::size_t bytes_per_face() noexcept { return sizeof(Patch) + sizeof(std::uint8_t); }

 private:
  // Per edge k (corners a = k, b = k + 1, c = k + 2): the first rows of the two sub-patches,
  // A shaped like corner a, B like corner b. A[0] is the PN tangent point t_ac, B[2] is t_bc,
  // A[1] and B[1] are the sub-patches' interior points. For plain PN, A == B. The patch's
  // corners are the mesh's positions (corner_point) and its orientation and creases are in
  // flags_: 432 bytes per face instead of 520 with them inside (on a million faces, 88 MB less
  // memory to hold and to fault in).
  struct Patch {
    std::array<std::array<Vec3, 3>, 3> a, b;
  };
  // Per face: bit k (k < 3) edge k (corners k, k + 1) is a crease edge; kFlipped, the input
  // corner order runs against the face's winding; kFoldedCorner << i, corner i's PN panel folds
  // (the patch uses the face's flat normal there). The fold bits live here rather than in an
  // array of their own for the build: 3 MB less at the peak of a million faces.
  static constexpr std::uint8_t kFlipped = 1u << 3, kFoldedCorner = 1u << 4;
  // Raw storage, constructed patch by patch inside the parallel build (a value-initialised
  // vector would zero 432 B per face serially first), its pages faulted in by one madvise
  // (allocate_patches). On a million faces the page faults of the fresh 433 MB cost about as
  // much as the build itself.
  struct FreePatches {
    void operator()(Patch* p) const noexcept;
  };
  static Patch* allocate_patches(std::size_t n);
  // Constructs face f's patch in patches_ and sets its crease bits (corners whose PN panel
  // folds, flagged in flags_, use their face's flat normal).
  void build_patch(const HalfedgeMesh& mesh, const CornerNormals& normals, Face f, const SurfaceOptions& options);
  // folded_corners_ and crease_edges_ from the flags (each crease edge is flagged by both faces).
  void count_flags() noexcept;
  ShapeSample shape_by_differences(Face f, const std::array<double, 3>& l) const noexcept;
  // The unit normal for the tangent vectors du, dv at l: their cross product n, or where they are
  // parallel (a cusp: the corner of a folded panel whose two edges are creases along one line,
  // or a fold line of a patch over wild normals) its limit from inside the face, approached
  // toward the centroid, else the flat face's normal. Never zero.
  Vec3 unit_normal(Face f, const std::array<double, 3>& l, const Vec3& du, const Vec3& dv, const Vec3& n) const noexcept;
  // unit_normal() where n is too short against du, dv (or they cannot be squared).
  Vec3 degenerate_normal(Face f, const std::array<double, 3>& l, const Vec3& du, const Vec3& dv) const noexcept;
  // Corner k of face f: the mesh's position, which the patch interpolates.
  const Vec3& corner_point(Face f, int k) const noexcept { return positions_[face_corners_[f.idx()][k].idx()]; }
  // Where the three are, which the patch kernel reads in place (PatchJet).
  std::array<const Vec3*, 3> corner_addresses(Face f) const noexcept {
    const auto& c = face_corners_[f.idx()];
    return {&positions_[c[0].idx()], &positions_[c[1].idx()], &positions_[c[2].idx()]};
  }
  std::array<Vec3, 3> corner_points(Face f) const noexcept {
    const auto& c = face_corners_[f.idx()];
    return {positions_[c[0].idx()], positions_[c[1].idx()], positions_[c[2].idx()]};
  }
  // +1, or -1 where the input corner order runs against the face's winding.
  double orientation(Face f) const noexcept { return flags_[f.idx()] & kFlipped ? -1.0 : 1.0; }
  std::unique_ptr<Patch[], FreePatches> patches_;
  std::vector<std::uint8_t> flags_;
  // The mesh's positions and face corners, viewed: the mesh must outlive the surface (Model
  // declares it first). Spans of the vectors' storage stay valid when the mesh is moved.
  std::span<const Vec3> positions_;
  std::span<const std::array<Vertex, 3>> face_corners_;
  std::size_t face_count_ = 0;
  SurfaceKind kind_ = SurfaceKind::png1;
  std::size_t folded_corners_ = 0, crease_edges_ = 0;
};

// A point on the edge of face(h) from tail(h) to tip(h) (its third barycentric is 0), expressed
// in the face across that edge, which holds the same two vertices: each vertex keeps its weight,
// whichever way the neighbour walks the edge (t -> 1 - t across an untwisted edge, t -> t across
// a twisted one). h must be interior and not a boundary edge.
SurfacePoint map_across_edge(const HalfedgeMesh& mesh, Halfedge h, const SurfacePoint& p);

}  // namespace geotrace
