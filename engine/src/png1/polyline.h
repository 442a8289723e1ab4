// The png1 path's polyline on the flat mesh M (docs/mathematics.md §4.2(iv), (v)): each M-hat
// step point projected onto M, and consecutive points joined straight through the chain of
// faces the M-hat step walked, with a point at every edge and vertex the line crosses.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "geotrace/engine/model.h"
#include "geotrace/engine/path.h"
#include "tuning.h"

namespace geotrace::png1 {

// A point of a leg: an edge or vertex the line crosses, or the leg's end.
struct LaidPoint {
  SurfacePoint point;
  bool crossing;
};

// One step's stretch of the polyline on M: its points after the start and its length.
struct Leg {
  std::vector<LaidPoint> points;
  double length = 0.0;
};

// The M-hat step a leg follows: the faces it walked through (the faces its crossings leave, then
// `end_face`), its start direction and its length.
struct WalkedStep {
  const std::vector<SurfacePoint>& crossings;
  Face end_face;
  Vec3 direction;
  double length;
};

class PolylineBuilder {
 public:
  PolylineBuilder(const Model& model, const TraceOptions& options, const Tuning& tuning)
      : model_(model), mesh_(model.mesh()), options_(options), tuning_(tuning) {}

  // The point of M for the M-hat point x-hat with unit normal n, which lies on the patch of
  // `on_patch`: the foot along the normal in the patch's own face when it lies inside it (the
  // seed paper's rule), else the nearest foot among the faces of that face's one-ring (Embree
  // rays both ways, then a direct search of the one-ring), else the parametric point. A point on
  // an edge (an automatic step's event) passes the face across it as `across`, whose own foot is
  // tried second: the foot lies in one of the two faces unless M and M-hat part there.
  SurfacePoint project(const SurfacePoint& on_patch, const Vec3& xhat, const Vec3& n, Face across = Face{}) const;

  // The leg of the polyline on M from `from` (the last point so far) to `to`: straight in the
  // unfolded chain of faces the step walked (from.face ... to.face, consecutive faces sharing an
  // edge or a vertex), with a point at every edge crossed (clamped to a vertex where the line
  // leaves the chain) and at every vertex the chain passes through; its last point is `to`.
  // When the line leaves the chain (the M-hat walk's faces are not the faces the line on M
  // crosses: Newton's iterates wandered, or M and M-hat part at a crease), the chain is walked
  // again on M by straightest lines from `from`: along the step's direction for its length, then
  // towards `to`; the first chain holding the line is kept, else the shorter polyline.
  // The leg is valid until the next call.
  const Leg& connect(const SurfacePoint& from, const SurfacePoint& to, const WalkedStep& step);

 private:
  // A face of an unfolded chain: the places of its corners (in corner order) in the plane.
  struct Placed {
    double x[3], y[3];
  };

  std::optional<SurfacePoint> foot_in_own_face(Face f, const Vec3& xhat, const Vec3& n, double reach) const;
  std::optional<SurfacePoint> foot_along_rays(Face f, const Vec3& xhat, const Vec3& n, double reach) const;
  std::optional<SurfacePoint> foot_in_one_ring(Face f, const Vec3& xhat, const Vec3& n, double reach) const;
  std::optional<SurfacePoint> nearest_in_one_ring(Face f, const Vec3& xhat) const;
  // visit(g) for every face g around f's corners (a face once per corner it shares with f).
  template <class Visit>
  void for_each_ring_face(Face f, Visit&& visit) const {
    for (Vertex v : mesh_.corners(f))
      for (const Dart d : mesh_.faces_around(v)) visit(mesh_.face(d.h));
  }

  // The leg laid in the chain `faces` into `out`; false if the line left the chain anywhere (a
  // crossing clamped to an end of its edge).
  bool lay(const SurfacePoint& from, const SurfacePoint& to, std::vector<Face>& faces, Leg& out);
  // Makes the chain run from face `first` to face `last`.
  static void trim_chain(std::vector<Face>& faces, Face first, Face last);
  // Where consecutive faces share only a vertex, puts the faces of that vertex's fan between
  // them (the shorter way round), so that the chain is joined by edges and can be unfolded.
  void bridge_vertex_joins(std::vector<Face>& faces);
  // Where faces[j] and faces[j + 1] share no vertex (a foot in the one-ring of the patch before
  // an edge event, the step's walk starting across the edge), puts the shortest chain of faces
  // sharing vertices between them, its vertex joins bridged; false if none is near.
  bool bridge_gap(std::vector<Face>& faces, std::size_t j);
  // faces[begin .. end] (joined by edges) unfolded into placed_: the first face in its own
  // plane, each next one rotated about the edge it shares with the one before.
  void unfold(const std::vector<Face>& faces, std::size_t begin, std::size_t end);
  Placed place_across(const Placed& before, Face previous, Face face) const;
  // The line from `start` (in faces[begin]) to `stop` (in faces[end]) through the unfolded
  // faces: a crossing at every edge between them, into `out`; false if it leaves the chain.
  bool lay_run(const std::vector<Face>& faces, std::size_t begin, std::size_t end, const SurfacePoint& start,
               const SurfacePoint& stop, Leg& out) const;
  // connect()'s second chance: the leg laid in the chains of straightest lines from `from`.
  void rechain(const SurfacePoint& from, const SurfacePoint& to, const Vec3& hint, double hint_length);
  // The faces of the straightest line from `from` along w for `reach`, up to to.face (or else
  // the first face sharing an edge, else a vertex, with it), into rewalked_; false if none does.
  bool rewalk(const SurfacePoint& from, const SurfacePoint& to, const Vec3& w, double reach);
  void add(Leg& leg, const SurfacePoint& p, bool crossing) const;

  const Model& model_;
  const HalfedgeMesh& mesh_;
  const TraceOptions& options_;
  const Tuning& tuning_;
  // Scratch, kept across steps so that a step allocates nothing.
  std::vector<Face> chain_, fan_, between_, rewalked_;
  std::vector<Placed> placed_;
  struct Searched {
    Face face;
    std::size_t parent;
  };
  std::vector<Searched> search_;
  Leg leg_, relaid_;
};

}  // namespace geotrace::png1
