// The path contract, checked in one place: what every path trace() returns must satisfy,
// whatever the mesh. The tests, the fuzz targets and bench_robust all call check_path().
//
// The contract (path.h, docs/formats.md, "Paths out"):
//   ending      one of the four Terminations; degenerate only with a message (and, unless
//               allowed, not at all: on valid input every step is found or walked); length:
//               exactly the requested length; boundary: the last point on a boundary edge or a
//               boundary vertex; max_steps: exactly the guard's count of steps (when it was set)
//   points      at least one; every coordinate finite; the face a face of the mesh; barycentrics
//               in range and summing to 1; xyz the flat point of (face, bary)
//   polyline    consecutive points in one common face, so that every segment lies on M: the
//               support of one (the corners carrying weight) among the other's face's corners,
//               the faces at least sharing a vertex, and the previous point geometrically on the
//               point's face; no point repeated
//   lengths     finite, not negative; length_mesh the length of the polyline; length_surface at
//               most the requested length
//   png1        every surface_xyz on M-hat; every point on M within an edge of its M-hat point;
//               the polyline on M no detour around the M-hat curve; the M-hat curve not bouncing
//   straightest surface_xyz == xyz, length_surface == length_mesh, one point per step
//   frames      the start and end tangent and normal finite, unit and orthogonal; with
//               TraceOptions::tangents one unit tangent per point, without it none; the end
//               as a start point (end_surface_point) a point of the mesh at the last step point
//               (png1: its M-hat point) within the position tolerance
//
// Tolerances. png1 is iterative (Newton in the patch parameters, projections onto M, crossings
// found by 2x2 solves) and sums lengths over up to ~1e5 steps, so it is held to 1e-9:
//   barycentrics   in [-1e-9, 1 + 1e-9], |sum - 1| < 1e-9; a corner with weight above 1e-9
//                  carries the point, a weight at or below it puts the point on the opposite edge,
//                  a weight within it of 1 on the corner
//   positions      xyz within 1e-9 D of the flat point of (face, bary), the previous point within
//                  1e-9 D of the point's face (D the bounding-box diagonal)
//   lengths        relative 1e-9 (length_surface <= L (1 + 1e-9); Termination::length within
//                  1e-9 L of L); length_mesh within 1e-9 of the polyline plus 1e-12 D
//   M-hat          1e-12 D: the distance of a surface_xyz from its patch is round-off, at most
//                  3.0e-15 D over the 2.4 M traces of bench/results/robustness.json
//                  (max_surface_gap); over two orders of margin, and still a point off by Newton's
//                  own residual tolerance (1e-14 |x|) or more is caught
//   detour         length_mesh <= 1.2 length_surface + 2 h (h the mean edge length): the feet on
//                  M follow the M-hat curve, measured ratios stay within 1 +- 0.05
//   bounce         three step chords in a row each turning back by more than 120 degrees while
//                  at least 0.955 delta long, delta the longest step: the fixed step, or the
//                  automatic step's cap of h, and while M-hat's normal turns by less than 60
//                  degrees over each chord (a geodesic winding round a rim far sharper than the
//                  step turns its chords back rightly; see check.cpp)
//   frames         1e-9 for unit length and orthogonality: each is normalised or projected once
//                  from vectors computed in double, a few ulps off
// straightest is closed form in each face (a line in the unfolded faces), so it is held to
// round-off, at the scale S = max(1, |x0| + L) (x0 the first point, L the length):
//   barycentrics   exactly in [0, 1] (the tracer clamps), |sum - 1| < 1e-12; a corner with any
//                  weight carries the point, and the support is among the next point's face's
//                  corners (each point is labelled with a face the segment before it lies in)
//   positions      1e-12 S; length_mesh within 1e-12 S per point; lengths relative 1e-10
// Every path kept all of it (2026-12-17): the test suite's, bench_robust's on every mesh (20 000
// straightest and 1 500 png1 traces per mesh; one check was loosened to get there, a boundary
// vertex's weight within 1e-9 of 1: see on_boundary in check.cpp) and 8 minutes of fuzz_trace
// (without the checks of M-hat near M: a foot 5e11 edges of its sliver face away was found).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "geotrace/engine/model.h"
#include "geotrace/engine/path.h"
#include "geotrace/engine/trace.h"

namespace geotrace {

// The tolerances above, by name.
namespace path_check {
inline constexpr double png1_bary = 1e-9;          // barycentric slack, sum and support threshold
inline constexpr double png1_position = 1e-9;      // times D
inline constexpr double png1_length = 1e-9;        // relative
inline constexpr double length_mesh_floor = 1e-12;  // times D, beside png1_length times the polyline
inline constexpr double surface = 1e-12;           // times D
inline constexpr double detour_ratio = 1.2;        // times length_surface ...
inline constexpr double detour_allowance = 2.0;    // ... plus this times h
inline constexpr double straightest_bary_sum = 1e-12;
inline constexpr double straightest_position = 1e-12;  // times S; per point for length_mesh
inline constexpr double straightest_length = 1e-10;    // relative
inline constexpr double frame = 1e-9;  // unit length and orthogonality of the frames and tangents
}  // namespace path_check

enum class PathViolationKind {
  bad_termination,     // not one of the four Terminations, or degenerate without a message
  degenerate,          // Termination::degenerate (unless PathCheckOptions::allow_degenerate)
  empty,               // no points
  non_finite,          // a coordinate of xyz, surface_xyz or bary, or a length, not finite
  length_negative,     // length_mesh or length_surface below 0
  face_range,          // a face id not a face of the mesh
  bary_range,          // a barycentric out of range
  bary_sum,            // barycentrics not summing to 1
  xyz_mismatch,        // xyz not the flat point of (face, bary)
  surface_mismatch,    // straightest: surface_xyz other than xyz
  repeated_point,      // two consecutive points at the same place
  no_common_face,      // consecutive points whose supports lie in neither one's face
  off_face,            // the point before farther from the point's face than the tolerance
  faces_not_adjacent,  // consecutive points' faces sharing not even a vertex
  surface_off,         // png1: a surface_xyz off M-hat
  foot_far,            // png1: a point on M farther from its M-hat point than its face's longest edge
  length_over,         // length_surface beyond the requested length
  length_short,        // Termination::length short of the length
  length_mesh,         // length_mesh not the length of the polyline
  length_surface,      // straightest: length_surface other than length_mesh
  detour,              // png1: the polyline on M much longer than the M-hat curve
  bounce,              // png1: the M-hat curve going back and forth
  boundary_off,        // Termination::boundary, the last point neither on a boundary edge nor vertex
  max_steps_count,     // Termination::max_steps, steps not the cap TraceOptions::max_steps
  step_count,          // straightest: not one point more than steps
  frame,               // a start or end frame not unit and orthogonal; tangents not one unit vector per point as asked
  end_point,           // end_surface_point not a point of the mesh, or not at the last step point
};
inline constexpr std::size_t path_violation_kind_count = std::size_t(PathViolationKind::end_point) + 1;
const char* to_string(PathViolationKind kind) noexcept;  // the enumerator's name

struct PathViolation {
  PathViolationKind kind = PathViolationKind::empty;
  std::string description;  // one line, naming the point at fault ("point 7 of 40: ...")
};

// What was traced: trace(model, method, start, direction, options).
struct PathRequest {
  Method method = Method::png1;
  SurfacePoint start;
  Vec3 direction;
  TraceOptions options;
};

struct PathCheckOptions {
  PathRequest request;
  // D, the bounding-box diagonal of the mesh; 0: computed here, a pass over the mesh per call
  // (callers checking many paths pass it).
  double diameter = 0.0;
  // Accept Termination::degenerate (with a message): the fuzz target's meshes are degenerate
  // input on purpose.
  bool allow_degenerate = false;
  // png1: M-hat lies near M, so the polyline on M makes no detour around the M-hat curve and
  // every point on M lies within an edge of its M-hat point (foot_far, detour). Off for meshes
  // degenerate on purpose (the fuzz target's coincident and collinear corners and slivers), where
  // M and M-hat lie far apart and the feet on M legitimately wander.
  bool surface_near_mesh = true;
};

struct PathCheck {
  // The first violation of each kind found, in the order of PathViolationKind; empty if the
  // path keeps the contract.
  std::vector<PathViolation> violations;
  // png1: the largest distance of a surface_xyz from M-hat seen, relative to D.
  double max_surface_gap = 0.0;

  bool ok() const noexcept { return violations.empty(); }
  // "kind: description; kind: description" ("" when ok).
  std::string summary() const;
};

// Checks `path` against the contract above. A png1 step point under the normal projection that
// lies on no patch near its foot on M is looked up in the parametric twin (the same request
// traced again with Projection::parametric: the same M-hat curve, each step point named by its
// patch face and coordinates), so the check may trace once more.
PathCheck check_path(const Model& model, const GeodesicPath& path, const PathCheckOptions& options);

}  // namespace geotrace
