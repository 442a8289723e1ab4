// A traced geodesic: its points on the flat mesh M (and on the smooth surface M-hat), how it
// ended and its lengths. Shared by every tracing method.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "geotrace/mesh/surface_point.h"
#include "geotrace/mesh/vec3.h"

namespace geotrace {

// Why a path ended. Every path ends with exactly one of these; none loops forever.
enum class Termination {
  length,     // the requested arc length was reached (the last step lands exactly on it)
  boundary,   // the path reached the mesh boundary; its last point lies on a boundary edge
  max_steps,  // the step / face-visit guard was hit
  degenerate, // the step could not be computed (see GeodesicPath::message)
};
const char* to_string(Termination t) noexcept;

struct PathPoint {
  SurfacePoint point;  // face and barycentrics (input corner order) on M
  Vec3 xyz;            // the point on the flat mesh M
  // The corresponding point on M-hat (equal to xyz for flat methods). For a crossing point of
  // the png1 polyline (inserted where the path on M crosses an edge or passes a vertex) it is
  // the patch point at the same face coordinates, not a point of the traced M-hat curve.
  Vec3 surface_xyz;
  bool crossing = false;  // an inserted edge or vertex crossing, not a step of the method
};

struct GeodesicPath {
  // A polyline on M: consecutive points lie in one common face (every edge crossing and vertex
  // passage is a point of its own), so every segment lies on the mesh.
  std::vector<PathPoint> points;
  Termination termination = Termination::length;
  std::string message;          // why, for Termination::degenerate
  double length_mesh = 0.0;     // length of the polyline on M
  double length_surface = 0.0;  // arc length travelled on M-hat (length_mesh for flat methods)
  std::size_t steps = 0;        // integration steps (png1) or faces crossed (straightest)
  // png1: steps taken as a walk along the tangent because the sectional plane met no patch
  // near the step's end (folded patches, creases the plane cannot cross); 0 on regular surfaces.
  std::size_t fallback_steps = 0;

  // The frame at the two ends (docs/mathematics.md §4.7). The tangent is the unit tangent of the
  // traced curve, the normal the unit normal of the surface the method traces on (png1: M-hat;
  // straightest: the flat face), so (tangent, normal, normal x tangent) is orthonormal and, along
  // a geodesic, parallel-transported. start_normal is that normal at the start on the side of the
  // start face's winding; end_normal is it carried continuously along the path, so across a
  // twisted edge of a non-orientable mesh it may be opposite to the end face's winding and stored
  // normals. start_tangent is the direction the path set off in, in that plane. A path that ends
  // at the boundary or degenerates has the end state of its last point: png1's boundary point
  // carries the last step's tangent projected into its tangent plane.
  Vec3 start_tangent, start_normal;
  Vec3 end_tangent, end_normal;
  // The end as a start point: a path traced from here along end_tangent continues this one (the
  // two together trace the path of their summed length, to within the step's error). png1: the
  // last M-hat point's patch face and barycentrics, which name the traced curve's point exactly
  // where the last point on M (points.back().point, its foot) names another point of M-hat;
  // straightest: the last point's.
  SurfacePoint end_surface_point;
  // With TraceOptions::tangents, the unit tangent at every point (tangents[i] at points[i]): at a
  // step point the traced curve's; at a crossing point (png1's inserted edge and vertex crossings)
  // the tangent of the step point before it, the one its step started with. straightest: the
  // direction of travel in the point's face (the start: the direction it sets off in). Empty
  // otherwise.
  std::vector<Vec3> tangents;
};

// A vector of the start's tangent space carried to the end along `path`: its components in the
// start frame (start_tangent, start_normal x start_tangent, start_normal) put on the end frame
// (end_tangent, end_normal x end_tangent, end_normal). Along a geodesic this is parallel
// transport: a tangent vector keeps its angle to the curve's tangent, and its length.
Vec3 transport(const GeodesicPath& path, const Vec3& v) noexcept;

enum class Projection {
  normal,      // foot of the M-hat point along the M-hat normal (Embree ray, then the one-ring)
  parametric,  // the flat point with the same face and barycentrics
};

// A length on a mesh: a multiple of the mesh's mean edge length h (`Length::relative(1.0 / 16)`,
// the CLI's "0.0625h") or an absolute length (`Length::absolute(0.01)`, the CLI's "0.01").
struct Length {
  enum class Unit { mean_edge, absolute };
  Unit unit = Unit::mean_edge;
  double value = 1.0 / 16;

  static constexpr Length relative(double multiple_of_h) noexcept { return {Unit::mean_edge, multiple_of_h}; }
  static constexpr Length absolute(double length) noexcept { return {Unit::absolute, length}; }
  // The length on a mesh of mean edge length h.
  constexpr double length(double h) const noexcept { return unit == Unit::mean_edge ? value * h : value; }
};
// The fixed step delta on M-hat.
using Step = Length;

// How png1 chooses its step lengths (docs/mathematics.md §4.6).
enum class StepControl {
  fixed,      // every step TraceOptions::step long (shorter only where its checks fail, or `adaptive`)
  automatic,  // error-controlled: each step as long as TraceOptions::tolerance allows, ending on patch edges
};

// The automatic step's default local error tolerance: on the seed paper's Table 1 surfaces it
// matches the deviation of h/16 steps (docs/mathematics.md §4.6).
inline constexpr Length default_tolerance = Length::relative(1e-4);

// Valid as constructed: with only `length` set, png1 takes error-controlled steps at the default
// tolerance (the program's and the Python module's default too) and projects along the normal.
// A fixed step is asked for with control = StepControl::fixed and `step`.
struct TraceOptions {
  double length = 1.0;                           // arc length L to trace, > 0
  Step step = Step::relative(1.0 / 16);          // fixed steps: delta on M-hat, > 0; unused by straightest
  StepControl control = StepControl::automatic;  // png1: error-controlled steps or fixed ones
  Length tolerance = default_tolerance;          // automatic: the local error bound of a step, > 0
  bool adaptive = false;                         // the seed paper's adaptive step (§6.3)
  std::size_t max_steps = 0;                     // guard; 0 = 4 ceil(L / delta) + 1000 (straightest: faces visited)
  Projection projection = Projection::normal;    // png1: how M-hat points map onto M
  bool tangents = false;                         // fill GeodesicPath::tangents
};

}  // namespace geotrace
