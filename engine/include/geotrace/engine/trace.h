// The tracer: the seed paper's Algorithm 1 on the smooth PNG1 surface, made precise
// (design/algorithm.md §4), and the entry point that dispatches between methods.
#pragma once

#include "geotrace/engine/model.h"
#include "geotrace/engine/path.h"

namespace geotrace {

enum class Method {
  png1,         // RK4 on dT/ds = -((dN/ds).T) N while stepping on M-hat (the seed paper)
  straightest,  // Polthier-Schmies straightest geodesics on the flat mesh (baseline)
};

// Traces from `start` in tangent direction `direction` (a 3D vector, projected into the tangent
// plane at the start). Throws InputError for a bad direction (not finite, parallel to the normal)
// or bad options (length or step not positive and finite); every other outcome is a path with a
// Termination.
//
// Each png1 step of length delta: (i) the next point of M-hat in the sectional plane through the
// current point spanned by T and N, at chord distance delta ahead, by Newton in the patch
// parameters, moving into the neighbouring patch whenever an iterate leaves the face (through a
// vertex: into the fan face whose tangent wedge holds the direction); (iii) RK4 on the tangent
// ODE with its stages at the points the same plane reaches at delta/2 and delta, each stage
// tangent projected into its point's tangent plane; (iv) transport to the new point by projecting
// onto its tangent plane and normalising. (ii) Points on M correspond parametrically (same face and
// barycentrics), with a point inserted at every edge the step crossed.
GeodesicPath trace(const Model& model, Method method, const SurfacePoint& start, const Vec3& direction,
                   const TraceOptions& options);

GeodesicPath trace_png1(const Model& model, const SurfacePoint& start, const Vec3& direction,
                        const TraceOptions& options);

// The tangent direction at `start` with polar angle `degrees` in the tangent plane of M-hat,
// counter-clockwise about the normal (oriented like the start face's winding), measured from a
// reference direction: at a vertex the projection of its first outgoing edge (the start dart's
// halfedge); elsewhere the projection of the start face's first edge (corner 0 to corner 1).
Vec3 direction_at_angle(const Model& model, const SurfacePoint& start, double degrees);

}  // namespace geotrace
