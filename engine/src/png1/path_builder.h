// The png1 GeodesicPath under construction: its points on M with their M-hat points, its mesh
// length and its counters.
#pragma once

#include <cstddef>
#include <string>
#include <utility>

#include "geotrace/engine/path.h"
#include "geotrace/mesh/halfedge_mesh.h"
#include "geotrace/surface/png1.h"
#include "polyline.h"

namespace geotrace::png1 {

class PathBuilder {
 public:
  // `tangents`: keep the tangent of every point (TraceOptions::tangents).
  PathBuilder(const HalfedgeMesh& mesh, const Png1Surface& surface, std::size_t expected_points, bool tangents)
      : mesh_(mesh), surface_(surface), tangents_(tangents) {
    path_.points.reserve(expected_points);
    if (tangents_) path_.tangents.reserve(expected_points);
  }

  // A step point p of M whose M-hat point is surface_xyz, the curve's tangent there `tangent`.
  void add_step_point(const SurfacePoint& p, const Vec3& surface_xyz, const Vec3& tangent) {
    keep_tangent(add(p, surface_xyz, false), tangent);
  }
  // A leg of the polyline: its crossings (each with the tangent its step started with, `from`),
  // and its end as the step point with M-hat point end_xyz and tangent `to`.
  void add_leg(const Leg& leg, const Vec3& end_xyz, const Vec3& from, const Vec3& to) {
    for (const LaidPoint& q : leg.points) {
      if (q.crossing)
        keep_tangent(add(q.point, Vec3{}, true), from);  // its M-hat point: the patch point at its face coordinates
      else
        add_step_point(q.point, end_xyz, to);
    }
  }

  std::size_t steps() const { return path_.steps; }
  void count_step() { ++path_.steps; }
  void count_fallback() { ++path_.fallback_steps; }

  // The start frame: the unit tangent and the patch normal on the start face's side.
  void set_start(const Vec3& tangent, const Vec3& normal) {
    path_.start_tangent = tangent;
    path_.start_normal = normal;
  }

  // The path, ended at the M-hat point `end` with M-hat's unit tangent `tangent` there and the
  // normal carried to `normal`.
  GeodesicPath finish(Termination why, double length_surface, const SurfacePoint& end, const Vec3& tangent,
                      const Vec3& normal, std::string message = {}) {
    path_.end_surface_point = end;
    path_.end_tangent = tangent;
    path_.end_normal = normal;
    path_.termination = why;
    path_.length_surface = length_surface;
    path_.message = std::move(message);
    return std::move(path_);
  }

 private:
  // What add() did with a point: appended it, made the last point (at the same place) its step
  // point, or nothing (a crossing at the same place again).
  enum class Added { appended, replaced, none };

  Added add(const SurfacePoint& p, const Vec3& surface_xyz, bool crossing) {
    const Vec3 flat = mesh_.position(p);
    auto& points = path_.points;
    if (!points.empty()) {
      // The same point again (a vertex passed, or a step ending exactly on the edge just
      // crossed): one point. A step point coinciding with a crossing makes it a step point (its
      // M-hat point and tangent the step's), in the crossing's face, which the point before shares.
      // A step point whose foot is the last step point's (two M-hat points with one nearest point
      // of M, a vertex: §4.2(iv)) stands for the later M-hat point, so that the last point is the
      // path's end state.
      if (flat == points.back().xyz) {
        if (crossing) return Added::none;
        points.back().crossing = false;
        points.back().surface_xyz = surface_xyz;
        return Added::replaced;
      }
      path_.length_mesh += norm(flat - points.back().xyz);
    }
    points.push_back({p, flat, crossing ? surface_.position(p.face, p.bary) : surface_xyz, crossing});
    return Added::appended;
  }

  // The tangent of the point add() appended or replaced (TraceOptions::tangents).
  void keep_tangent(Added added, const Vec3& tangent) {
    if (!tangents_ || added == Added::none) return;
    if (added == Added::appended)
      path_.tangents.push_back(tangent);
    else
      path_.tangents.back() = tangent;
  }

  const HalfedgeMesh& mesh_;
  const Png1Surface& surface_;
  bool tangents_;
  GeodesicPath path_;
};

}  // namespace geotrace::png1
