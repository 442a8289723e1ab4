// The sectional solve on M-hat (docs/mathematics.md §4.2(i), §4.4): the point of the patches in
// a step's plane at a given chord from the step's start, by Newton in the patch parameters
// across patches, and the moves it is made of (across edges, through vertices, along the
// boundary), plus the walk that cannot fail short of the boundary.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "geotrace/mesh/halfedge_mesh.h"
#include "geotrace/surface/png1.h"
#include "chart.h"
#include "tuning.h"

namespace geotrace::png1 {

// The plane of a step's normal section: through x (the step's start on M-hat) with normal
// b = t x N, the side of t ahead. An automatic step (§4.6) shifts it by `offset` along b, the
// geodesic's predicted distance from the normal section's plane at the step's end: the plane
// is then {p : (p - x) . b = offset}.
struct SectionPlane {
  Vec3 x, t, b;
  double offset = 0.0;
};

// Crossing i is labelled with the face the walk left there, so the faces visited are
// c[first].face, c[first + 1].face, ..., then `last`. Where a face is visited twice, the
// crossings in between are a detour of the Newton iterates: drop them, so that the recorded
// crossings form a simple walk from the start face to the end face.
void drop_detours(std::vector<SurfacePoint>& c, std::size_t first, Face last);

class SectionSolver {
 public:
  enum class Status { ok, boundary, failed };

  SectionSolver(const HalfedgeMesh& mesh, const Png1Surface& surface, const Tuning& tuning)
      : mesh_(mesh), surface_(surface), tuning_(tuning) {}

  const HalfedgeMesh& mesh() const { return mesh_; }

  // The face of v's fan whose tangent wedge at v holds direction w, as a surface point at v.
  // False if none does (w leaves the mesh through a boundary vertex).
  bool enter_fan(Vertex v, const Vec3& w, SurfacePoint& at) const;

  // The point of M-hat in `plane` at chord distance `chord` from plane.x, on the side of plane.t,
  // found by Newton from `at`. Returns it in `at`. Records the edge and vertex crossings between
  // the start and the solution in `crossings` when given.
  // `bend` is the curve's curvature vector at x (k_n N): the first guess aims at
  // x + chord t + chord^2 / 2 bend, a second-order prediction of the geodesic.
  // `start` is the sample at `at` (the step's start point, already evaluated).
  // `branch_check`: newton()'s check of the solution against the prediction; off for the last
  // try of a step, at the shortest length, where a bend tighter than delta / 32 turns the chord
  // away from it.
  Status section(SurfacePoint& at, const SurfaceSample& start, const SectionPlane& plane, const Vec3& bend,
                 double chord, std::vector<SurfacePoint>* crossings, bool branch_check = true) const;

  // The middle of a step that stays in one face, without a Newton solve: the cubic Hermite curve
  // in the face's chart from the start (chart velocity of t) to the end (chart velocity of the
  // normal section's tangent there, b x N, which the end sample gives exactly), at half the arc
  // length delta: O(delta^4) from the section's own midpoint, as accurate as RK4 needs. False
  // (the caller solves the half step) when the step leaves the face or the middle would.
  // `offset`: the end's shift along b (an automatic step's plane), whose cubic y = offset (s / delta)^3
  // the end tangent then carries.
  bool midpoint_in_face(const SurfacePoint& from, const SurfaceSample& start, const Vec3& t, const SurfacePoint& to,
                        const SurfaceSample& end, const Vec3& b, double delta, SurfacePoint& middle,
                        double offset = 0.0) const;

  // Where the plane leaves the face of `at` ahead (the event of an automatic step, §4.6): the
  // point of the face's boundary curves in `plane` ahead of plane.x (along plane.t) nearest to
  // it, on an edge `at` does not lie on, as a point of the face with its position. False if there
  // is none, or it lies within Tuning::vertex of a corner (the step then passes the vertex).
  bool exit_point(const SurfacePoint& at, const SectionPlane& plane, SurfacePoint& exit, Vec3& position) const;

  // False if the normal turns by more than 120 degrees from n to n_end over a step whose walk
  // crossed `crossings` (their twisted edges flip the normal's sign): the section's point is on
  // another sheet within the chord (the far side of a wing thinner than the step, where the
  // chord |p - x| = delta is met at a point a long way round), or the step is too long for a
  // bend or a crease that sharp. Walks through a vertex are not judged.
  bool plausible_turn(const std::vector<SurfacePoint>& crossings, const Vec3& n, const Vec3& n_end) const;
  // The sign relating the patch normals of a walk's two ends (they flip across each twisted edge
  // crossed): -1 for an odd number of twisted edges, else +1. A crossing at a vertex relates the
  // face it leaves to the next one (the next crossing's, else `last`, the walk's end face) by
  // their windings about the vertex (fan_sign); nullopt where it cannot: `last` not given, or
  // faces not of one fan.
  std::optional<double> twist_sign(const std::vector<SurfacePoint>& crossings, Face last = Face{}) const {
    double sign = 1.0;
    for (std::size_t i = 0; i < crossings.size(); ++i) {
      const SurfacePoint& c = crossings[i];
      int zero = -1, zeros = 0, one = -1;
      for (int k = 0; k < 3; ++k) {
        if (c.bary[k] == 0.0) zero = k, ++zeros;
        if (c.bary[k] == 1.0) one = k;
      }
      if (zeros == 1) {
        if (mesh_.twisted(HalfedgeMesh::edge(mesh_.opposite_halfedge(c.face, zero)))) sign = -sign;
        continue;
      }
      const Face next = i + 1 < crossings.size() ? crossings[i + 1].face : last;
      if (zeros != 2 || one < 0 || !next.valid()) return std::nullopt;
      const std::optional<double> fan = fan_sign(mesh_.corners(c.face)[one], c.face, next);
      if (!fan) return std::nullopt;
      sign *= *fan;
    }
    return sign;
  }
  // -1 where faces a and b of v's fan wind differently about v (their patch normals then point to
  // opposite sides), +1 where alike; nullopt if either is not in the fan.
  std::optional<double> fan_sign(Vertex v, Face a, Face b) const;

  // A walk on M-hat that cannot fail short of the boundary: from `at` (sample `s`) for a 3D
  // length `length` in the unit tangent direction `w`, straight in each patch's chart, the
  // direction carried across each edge by unfolding about it (its angle with the shared edge
  // curve kept, which on a crease is the straightest continuation) and projected into the tangent
  // plane at vertices. Updates at, s and w; returns the length walked (the sum of the hops'
  // chords); `left` tells that the walk stopped on the boundary. The first guess of a section
  // where the chart hops cycle, and the step where no section is found (a folded patch, a crease
  // the plane cannot cross): see GeodesicPath::fallback_steps.
  double walk(SurfacePoint& at, SurfaceSample& s, Vec3& w, double length, std::vector<SurfacePoint>* crossings,
              bool& left) const;

 private:
  enum class Guess { settled, walked, boundary };
  // section()'s first guess: chart hops from `at` toward `aim`, re-aimed from each new face;
  // after tuning.guess_hops hops, the walk of `chord` along plane.t instead. `boundary` when a hop
  // would leave the mesh (`at` then lies on the boundary).
  Guess first_guess(SurfacePoint& at, const SurfaceSample& start, const SectionPlane& plane, const Vec3& aim,
                    double chord, std::vector<SurfacePoint>* crossings, std::size_t first_crossing) const;
  // The walk of `chord` along plane.t from `origin`, into `at`, its crossings after first_crossing.
  void walk_guess(SurfacePoint& at, const SurfacePoint& origin, const SurfaceSample& start, const SectionPlane& plane,
                  double chord, std::vector<SurfacePoint>* crossings, std::size_t first_crossing) const;

  // Newton's iteration for section() from its first guess `at`.
  // A solution farther than chord / 2 (Tuning::branch_radius) from the prediction x + *expect
  // (when given) is another branch of the plane's section (a fold of M-hat, the other side of a
  // thin tube) or a step far too long for the curvature there: it fails, and the caller halves
  // the step.
  Status newton(SurfacePoint& at, const SectionPlane& plane, const Vec3* expect, double chord,
                std::vector<SurfacePoint>* crossings, std::size_t first_crossing) const;

  // Moves `at` towards `target` (barycentrics of at.face). Stops at the first edge crossed and
  // moves into the neighbouring face there (through a vertex: into the fan face whose wedge holds
  // the 3D direction of travel). Returns false when the move would leave the mesh (the point
  // then lies on the boundary edge or vertex it would leave through).
  bool advance(SurfacePoint& at, const Bary& target, std::vector<SurfacePoint>* crossings) const;

  // Slides a point on an edge of its face along that edge into the plane.
  void onto_plane_along_edge(SurfacePoint& at, const SectionPlane& plane) const;


  // walk(): at a corner, w turned into the face's wedge there if it points outside (it would
  // leave at once, to a fan that sends it back: a vertex where the wedges' tangent planes disagree).
  void turn_into_wedge(const SurfacePoint& at, const SurfaceSample& s, Vec3& w) const;
  // walk(): the chart displacement of `length` along w from `at` (the flat face's chart where
  // the patch's is degenerate, a fold line of the patch).
  Bary walk_displacement(const SurfacePoint& at, const SurfaceSample& s, const Vec3& w, double length) const;
  // walk(): w carried to `next` (at `at`), after a hop that started in face `from`: across an
  // edge, unfolded about the edge curve; elsewhere projected into the tangent plane.
  Vec3 carry(const Vec3& w, const SurfacePoint& at, const SurfaceSample& next, Face from) const;

  const HalfedgeMesh& mesh_;
  const Png1Surface& surface_;
  const Tuning& tuning_;
};

}  // namespace geotrace::png1
