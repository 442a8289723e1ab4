// Vertex normals fitted to the mesh: the surface near a vertex as a height function over a tangent
// plane, a polynomial of degree 3 fitted by least squares to the vertex's two-ring (an osculating
// jet, Cazals & Pouget 2003; docs/mathematics.md §2.3). Its gradient at the vertex gives the
// normal, with an error of third order in the edge length where the Voronoi average's is second,
// so that M-hat over them is fourth-order accurate like M-hat over exact normals.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "geotrace/mesh/halfedge_mesh.h"

namespace geotrace {

// Why a vertex keeps its Voronoi normal.
enum class FitFallback : std::uint8_t {
  none,
  crease,      // two faces of the fan meet at a dihedral angle beyond normal_fit_crease_degrees
  folded,      // the two-ring is no height function over the tangent plane (a slope beyond 45 degrees)
  too_few,     // fewer neighbours than the quadratic fit needs (an isolated or tiny fan)
  degenerate,  // the least-squares system is singular (collinear or coincident neighbours)
  deviates,    // the fitted normal leaves the Voronoi one by more than normal_fit_max_turn_degrees
};
inline constexpr std::size_t fit_fallback_reasons = 6;
// "none", "crease", "folded", "too_few", "degenerate", "deviates".
const char* to_string(FitFallback why) noexcept;

// Dihedral angle between consecutive faces of a fan (their normals' angle) above which the
// vertex lies on a crease: one height function cannot follow both sides. Sampled smooth surfaces
// stay far below it where the fit is meant to work (the 642-vertex icosphere: 12 degrees).
inline constexpr double normal_fit_crease_degrees = 60.0;
// The largest turn of the fitted normal away from the Voronoi one that is trusted: a larger one
// means a fit gone wild (noise, a sliver ring), not a better normal. On the jittered icosphere the
// turns stay below 5 degrees (4.7).
inline constexpr double normal_fit_max_turn_degrees = 20.0;

// Every vertex's one-ring neighbours (the other corners of its faces), each once, in fan order:
// the adjacency a fit walks for its two-ring. Built in parallel; 8 bytes per half-edge.
class VertexRings {
 public:
  explicit VertexRings(const HalfedgeMesh& mesh);
  std::span<const std::uint32_t> of(Vertex v) const noexcept {
    return {neighbours_.data() + offsets_[v.idx()], neighbours_.data() + offsets_[v.idx() + 1]};
  }

 private:
  std::vector<std::uint32_t> offsets_, neighbours_;
};

// Fits vertex normals one vertex at a time with reused scratch; one per thread.
class NormalFitter {
 public:
  NormalFitter(const HalfedgeMesh& mesh, const VertexRings& rings);

  // The fitted unit normal of v, on the side of `reference` (the fan's Voronoi normal, which is
  // also the first tangent plane), or nullopt with `why` set when the Voronoi normal must stay.
  std::optional<Vec3> fit(Vertex v, const Vec3& reference, FitFallback& why);

 private:
  // The neighbours of v (its one- and two-ring vertices) into points_; false if a crease in the
  // fan or too few neighbours rule the fit out.
  bool gather(Vertex v, FitFallback& why);
  // The normal of the least-squares height function over the plane normal to `normal`; nullopt
  // (why set) where the ring folds over that plane or does not determine the polynomial.
  std::optional<Vec3> solve(const Vec3& origin, const Vec3& normal, FitFallback& why) const;
  template <int Terms>
  std::optional<Vec3> solve_with(const Vec3& origin, const Vec3& normal, FitFallback& why) const;

  const HalfedgeMesh& mesh_;
  const VertexRings& rings_;
  std::vector<std::uint32_t> stamp_;  // per vertex: the fit that last collected it
  std::uint32_t tick_ = 0;
  std::vector<Vertex> ring_;  // the neighbours gathered
  std::vector<Vec3> points_;  // and their positions
};

}  // namespace geotrace
