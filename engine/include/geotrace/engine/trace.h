// The tracer: the seed paper's Algorithm 1 on the smooth PNG1 surface, made precise
// (docs/mathematics.md §4), and the entry point that dispatches between methods.
#pragma once

#include <memory>

#include "geotrace/engine/model.h"
#include "geotrace/engine/path.h"

namespace geotrace {

namespace png1 {
class Tracer;
}

enum class Method {
  png1,         // RK4 on dT/ds = -((dN/ds).T) N while stepping on M-hat (the seed paper)
  straightest,  // Polthier-Schmies straightest geodesics on the flat mesh (baseline)
};

// Traces from `start` in tangent direction `direction` (a 3D vector, projected into the tangent
// plane at the start). Throws InputError for a start that is not a point of the mesh
// (check_surface_point), a bad direction (zero, not finite, parallel to the normal) or bad options
// (check_trace_options); every other outcome is a path with a Termination.
//
// Each png1 step of length delta: (i) the next point of M-hat in the sectional plane through the
// current point spanned by T and N, at arc length delta ahead along that normal section (chord
// delta (1 - k_n^2 delta^2 / 24)), by Newton in the patch parameters, moving into the neighbouring
// patch whenever an iterate leaves the face (through a vertex: into the fan face whose tangent
// wedge holds the direction); (iii) RK4 on the tangent ODE with its stages at the step's middle
// (a chart Hermite point within one face, else the section at delta/2) and end, each stage
// tangent projected into its point's tangent plane; (iv) transport to the new point by projecting
// onto its tangent plane and normalising. (ii) Points on M: the foot along the normal (the
// patch's own face first, else its one-ring), or the same face and barycentrics with
// Projection::parametric; a point is inserted at every edge the polyline on M crosses.
GeodesicPath trace(const Model& model, Method method, const SurfacePoint& start, const Vec3& direction,
                   const TraceOptions& options);

GeodesicPath trace_png1(const Model& model, const SurfacePoint& start, const Vec3& direction,
                        const TraceOptions& options);

// Traces many paths on one model with one method and options, like trace(), reusing its scratch
// buffers from path to path, so that a path allocates only its own points (the batch engine keeps
// one per thread). The options are checked once, by the constructor; each path's start and
// direction by trace(). Not thread-safe: one per thread.
class PathTracer {
 public:
  PathTracer(const Model& model, Method method, const TraceOptions& options);
  ~PathTracer();
  PathTracer(const PathTracer&) = delete;
  PathTracer& operator=(const PathTracer&) = delete;

  GeodesicPath trace(const SurfacePoint& start, const Vec3& direction);
  // The same to arc length `length` instead of the options' (a batch's per-job lengths); throws
  // InputError for a length check_trace_length() rejects.
  GeodesicPath trace(const SurfacePoint& start, const Vec3& direction, double length);

 private:
  const Model& model_;
  Method method_;
  TraceOptions options_;
  std::unique_ptr<png1::Tracer> png1_;
};

// The most steps a path may be asked for under the default guard (options.max_steps == 0):
// length / step for png1, length / h (the mean edge length) for straightest.
inline constexpr double max_requested_steps = 1e7;

// Throws InputError for options trace() rejects: length not positive and finite, a png1 step not
// positive and finite, or (with the default guard) more than max_requested_steps steps, a
// request that could only end as a hang or out of memory.
void check_trace_options(const Model& model, Method method, const TraceOptions& options);
// The length checks of check_trace_options() for a path of arc length `length` traced with
// `options` otherwise: positive and finite, and within max_requested_steps steps.
void check_trace_length(const Model& model, Method method, const TraceOptions& options, double length);

// The tangent direction at `start` with polar angle `degrees` in the tangent plane of M-hat,
// counter-clockwise about the normal (oriented like the start face's winding), measured from a
// reference direction: at a vertex the projection of its first outgoing edge (the start dart's
// halfedge); elsewhere the projection of the start face's first edge (corner 0 to corner 1).
// Throws InputError if `start` is not a point of the mesh (check_surface_point).
Vec3 direction_at_angle(const Model& model, const SurfacePoint& start, double degrees);

}  // namespace geotrace
