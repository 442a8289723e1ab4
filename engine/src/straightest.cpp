#include "geotrace/engine/straightest.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "geotrace/engine/seed.h"
#include "geotrace/engine/trace.h"
#include "geotrace/mesh/errors.h"

namespace geotrace {

namespace {

using Bary = std::array<double, 3>;

// An edge crossing within this fraction of the edge's length from an end passes through that
// vertex: far above the ~1e-16 noise of barycentric coordinates, far below any mesh feature.
constexpr double vertex_snap = 1e-9;
// A direction whose tangential part is shorter than this fraction of it has none.
constexpr double tangent_tolerance = 1e-9;
// Starting at a boundary vertex, a direction this far (radians of the fan) outside the wedge
// still counts as inside it: a direction along a boundary edge is not rounded off the mesh.
constexpr double wedge_tolerance = 1e-12;
constexpr double pi = std::numbers::pi;

// The unit vector along the part of v perpendicular to the unit vector u. Projected twice: once
// leaves a parallel residue of ~1e-16 |v|, which next to the short perpendicular of a sliver
// (v nearly along u) would tilt the result by 1e-16 |v| / |perpendicular|.
Vec3 perpendicular(const Vec3& v, const Vec3& u) {
  const Vec3 r = tangential_part(v, u);
  return normalize(tangential_part(r, u));
}

Bary unit_bary(int corner) {
  Bary l{0.0, 0.0, 0.0};
  l[corner] = 1.0;
  return l;
}

// One face's corner at a vertex v, as the fan walks it: from its first edge (v, a) to its
// second edge (v, b). Built from positions alone, so it does not depend on orientation.
struct Wedge {
  Face face;
  int corner = 0;  // v's corner in the face
  Vec3 first;      // unit vector along (v, a)
  Vec3 across;     // unit vector in the face's plane, perpendicular to `first`, towards b
  double angle = 0.0;
  bool flipped = false;  // the dart's: the face's winding runs against the fan's walk

  double angle_of(const Vec3& u) const { return std::atan2(dot(u, across), dot(u, first)); }
  Vec3 direction(double psi) const { return std::cos(psi) * first + std::sin(psi) * across; }
};

Wedge wedge(const HalfedgeMesh& mesh, Dart d) {
  Wedge w;
  w.face = mesh.face(d.h);
  w.corner = mesh.corner_index(d.h);
  w.flipped = d.flipped;
  const int tip = mesh.corner_index(mesh.next(d.h));
  const int other = 3 - w.corner - tip;
  const auto& k = mesh.corners(w.face);
  const Vec3& v = mesh.position(k[w.corner]);
  // An unflipped dart walks from its own edge to the face's other edge at v.
  const Vec3 ua = mesh.position(k[d.flipped ? other : tip]) - v;
  const Vec3 ub = mesh.position(k[d.flipped ? tip : other]) - v;
  w.first = normalize(ua);
  w.across = perpendicular(ub, w.first);
  w.angle = w.angle_of(ub);
  return w;
}

class Tracer {
 public:
  Tracer(const Model& model, const TraceOptions& options) : model_(model), mesh_(model.mesh()), options_(options) {}

  GeodesicPath run(const SurfacePoint& start, const Vec3& direction);

 private:
  Vec3 point(Face f, const Bary& l) const {
    const auto& c = mesh_.corners(f);
    return l[0] * mesh_.position(c[0]) + l[1] * mesh_.position(c[1]) + l[2] * mesh_.position(c[2]);
  }
  // d(barycentrics)/ds moving at unit speed along dir_ in face_.
  Bary rate() const;
  void append(const Bary& l, const Vec3& x) {
    path_.points.push_back({{face_, l}, x, x});
    if (options_.tangents) path_.tangents.push_back(dir_);
  }
  // Sets up the start at vertex v; false if the direction leaves a boundary vertex's wedge.
  bool start_at_vertex(Vertex v, const Vec3& direction);
  // Leaves v at fan position `position` (radians from the fan's first edge, in dart order), from
  // a face of its fan whose dart is `from_flipped`.
  void leave(Vertex v, double position, bool from_flipped);
  // Continues through interior vertex v, reached in face_ moving along dir_; false if face_ is
  // not in v's fan (a broken mesh).
  bool through_vertex(Vertex v);
  // Moves across the edge opposite corner k of face_ at barycentrics q; false on the boundary.
  bool cross_edge(int k, const Bary& q);
  // The guard for options.max_steps == 0 (trace_straightest()).
  std::size_t default_max_steps() const;
  // Sets the walker off from the start: at a vertex, or along the direction in the start face.
  // False (the path finished) if the direction leaves a boundary vertex's wedge.
  bool start_moving(const Vec3& direction);
  // Walks to the face's exit (across its edge or through its vertex), or to the path's end
  // when `remaining` runs out first. False once the path has finished.
  bool segment(double& remaining);
  // Ends the path; false, for `return finish(...)` from the walk's steps.
  bool finish(Termination why, std::string message = {}) {
    path_.end_surface_point = path_.points.back().point;
    path_.end_tangent = dir_;
    path_.end_normal = side_ * mesh_.face_normal(face_);
    path_.termination = why;
    path_.message = std::move(message);
    return false;
  }

  const Model& model_;
  const HalfedgeMesh& mesh_;
  const TraceOptions& options_;
  GeodesicPath path_;
  // The walker: face, barycentrics and 3D point, unit direction in the face's plane, and the
  // corners whose opposite edges may be exits (bit c; not the edges it has just come through).
  Face face_;
  Bary bary_{};
  Vec3 x_, dir_;
  unsigned exits_ = 7;
  // The frame's normal is side_ times face_'s: carried continuously from the start face's, it
  // flips against the faces' windings across every twisted edge and twisted fan.
  double side_ = 1.0;
};

Bary Tracer::rate() const {
  const auto& c = mesh_.corners(face_);
  const Vec3 p[3] = {mesh_.position(c[0]), mesh_.position(c[1]), mesh_.position(c[2])};
  const Vec3 n = cross(p[1] - p[0], p[2] - p[0]);
  const double area2 = norm(n);
  const Vec3 u = n / area2;
  // grad l_k = (u x (p_{k+2} - p_{k+1})) / (2 area): no linear solve, well conditioned on slivers.
  Bary r;
  for (int k = 0; k < 3; ++k) r[k] = dot(cross(u, p[(k + 2) % 3] - p[(k + 1) % 3]), dir_) / area2;
  return r;
}

bool Tracer::start_at_vertex(Vertex v, const Vec3& direction) {
  const Dart sd = mesh_.start_dart(v);
  const Vec3 n = model_.normals().at(mesh_.face(sd.h), mesh_.corner_index(sd.h));
  const Vec3 t = tangential_part(direction, n);
  if (!(norm(t) > tangent_tolerance * norm(direction)))
    throw InputError("direction has no component in the tangent plane at vertex " + std::to_string(v.idx()));
  // Where the path does not leave (outside a boundary vertex's wedge): the direction it would
  // have gone in, in the start face's plane where it has a part there.
  const Vec3 in_face = normalize(tangential_part(t, mesh_.face_normal(face_)));
  dir_ = is_finite(in_face) && norm2(in_face) > 0.0 ? in_face : normalize(t);
  const Vec3 e0 = normalize(tangential_part(mesh_.position(mesh_.tip(sd.h)) - mesh_.position(v), n));
  const Vec3 e1 = cross(n, e0);
  const double phi = std::atan2(dot(t, e1), dot(t, e0));
  double theta = 0.0, first = -1.0;
  bool start_flipped = false, start_found = false;
  for (Dart d : mesh_.faces_around(v)) {
    const Wedge w = wedge(mesh_, d);
    if (first < 0.0) first = w.angle;
    if (!start_found && w.face == face_) start_flipped = w.flipped, start_found = true;
    theta += w.angle;
  }
  const bool boundary = mesh_.is_boundary(v);
  const double psi = phi * theta / (boundary ? pi : 2.0 * pi);
  // e1 points along the dart order from an unflipped start dart, against it from a flipped one
  // (whose own edge is the first wedge's second edge).
  double position = sd.flipped ? first - psi : psi;
  if (boundary) {
    if (position < -wedge_tolerance || position > theta + wedge_tolerance) return false;
    position = std::clamp(position, 0.0, theta);
  } else {
    position = std::fmod(position, theta);
    if (position < 0.0) position += theta;
  }
  leave(v, position, start_flipped);
  return true;
}

void Tracer::leave(Vertex v, double position, bool from_flipped) {
  Wedge w;
  double before = 0.0, end = 0.0;
  for (Dart d : mesh_.faces_around(v)) {
    w = wedge(mesh_, d);
    before = end;
    end += w.angle;
    if (position < end) break;
  }
  face_ = w.face;
  bary_ = unit_bary(w.corner);
  dir_ = w.direction(std::clamp(position - before, 0.0, w.angle));
  exits_ = 1u << w.corner;
  if (w.flipped != from_flipped) side_ = -side_;
}

bool Tracer::through_vertex(Vertex v) {
  double theta = 0.0, incoming = -1.0;
  bool incoming_flipped = false;
  for (Dart d : mesh_.faces_around(v)) {
    const Wedge w = wedge(mesh_, d);
    if (w.face == face_) incoming = theta + std::clamp(w.angle_of(-dir_), 0.0, w.angle), incoming_flipped = w.flipped;
    theta += w.angle;
  }
  if (incoming < 0.0) return false;
  double out = incoming + 0.5 * theta;
  if (out >= theta) out -= theta;
  leave(v, out, incoming_flipped);
  return true;
}

bool Tracer::cross_edge(int k, const Bary& q) {
  const Halfedge h = mesh_.opposite_halfedge(face_, k);
  const Halfedge t = HalfedgeMesh::twin(h);
  if (mesh_.is_exterior(t)) return false;
  const Face g = mesh_.face(t);
  const auto& cf = mesh_.corners(face_);
  const auto& cg = mesh_.corners(g);
  const int i = (k + 1) % 3, j = (k + 2) % 3;
  const int gi = mesh_.corner_index(t), gj = mesh_.corner_index(mesh_.next(t)), gk = 3 - gi - gj;
  // Corners are matched by vertex, which is all a twisted edge changes.
  const bool same = cf[i] == cg[gi];
  Bary l{0.0, 0.0, 0.0};
  l[gi] = same ? q[i] : q[j];
  l[gj] = same ? q[j] : q[i];
  // Unfold: rotate about the edge, taking the side of face_ to the side of g.
  const Vec3& o = mesh_.position(cf[i]);
  const Vec3 e = normalize(mesh_.position(cf[j]) - o);
  const Vec3 mf = perpendicular(mesh_.position(cf[k]) - o, e);
  const Vec3 mg = perpendicular(mesh_.position(cg[gk]) - o, e);
  dir_ = normalize(dot(dir_, e) * e - dot(dir_, mf) * mg);
  if (mesh_.twisted(HalfedgeMesh::edge(h))) side_ = -side_;
  face_ = g;
  bary_ = l;
  exits_ = 7u & ~(1u << gk);
  return true;
}

GeodesicPath Tracer::run(const SurfacePoint& start, const Vec3& direction) {
  face_ = start.face;
  bary_ = start.bary;
  x_ = point(face_, bary_);
  append(bary_, x_);
  const std::size_t max_steps = options_.max_steps > 0 ? options_.max_steps : default_max_steps();
  const bool moving = start_moving(direction);
  path_.start_tangent = dir_;
  path_.start_normal = side_ * mesh_.face_normal(face_);
  if (options_.tangents) path_.tangents.front() = dir_;
  if (moving) {
    double remaining = options_.length;
    while (true) {
      if (path_.steps >= max_steps) {
        finish(Termination::max_steps);
        break;
      }
      if (!segment(remaining)) break;
    }
  }
  path_.length_surface = path_.length_mesh;
  return std::move(path_);
}

std::size_t Tracer::default_max_steps() const {
  const auto& sc = mesh_.corners(face_);
  const Vec3 p0 = mesh_.position(sc[0]), p1 = mesh_.position(sc[1]), p2 = mesh_.position(sc[2]);
  const double ratio = (norm(p1 - p0) + norm(p2 - p1) + norm(p0 - p2)) / (0.5 * norm(cross(p1 - p0, p2 - p0)));
  return 1000 + 4 * mesh_.face_count() + std::size_t(std::min(10.0 * options_.length * ratio, 1e15));
}

bool Tracer::start_moving(const Vec3& direction) {
  const auto vertex = std::find(bary_.begin(), bary_.end(), 1.0);
  if (vertex != bary_.end()) {
    if (start_at_vertex(mesh_.corners(face_)[vertex - bary_.begin()], direction)) return true;
    return finish(Termination::boundary);
  }
  const Vec3 t = tangential_part_accurate(direction, mesh_.face_normal(face_));
  if (!(norm(t) > tangent_tolerance * norm(direction)))
    throw InputError("direction has no component in the plane of face " + std::to_string(face_.idx()));
  dir_ = normalize(t);
  return true;
}

bool Tracer::segment(double& remaining) {
  const Bary r = rate();
  int k = -1;
  double t = std::numeric_limits<double>::infinity();
  for (int c = 0; c < 3; ++c) {
    if ((exits_ >> c & 1u) == 0 || !(r[c] < 0.0)) continue;
    const double tc = bary_[c] / -r[c];
    if (tc < t) {
      t = tc;
      k = c;
    }
  }
  if (k < 0 || !std::isfinite(t)) return finish(Termination::degenerate, "no exit from face " + std::to_string(face_.idx()));
  Bary q = clamp_to_face({bary_[0] + t * r[0], bary_[1] + t * r[1], bary_[2] + t * r[2]}, k);
  const int i = (k + 1) % 3, j = (k + 2) % 3;
  const int at_vertex = q[i] <= vertex_snap ? j : (q[j] <= vertex_snap ? i : -1);
  if (at_vertex >= 0) q = unit_bary(at_vertex);
  const Vec3 xq = point(face_, q);
  const double length = norm(xq - x_);
  if (length >= remaining) {
    // Along the segment actually taken (which snapping may have bent), so the end stays in the face.
    const double f = remaining / length;
    const Bary end =
        clamp_to_face({bary_[0] + f * (q[0] - bary_[0]), bary_[1] + f * (q[1] - bary_[1]), bary_[2] + f * (q[2] - bary_[2])});
    const Vec3 xe = point(face_, end);
    append(end, xe);
    path_.length_mesh += norm(xe - x_);
    ++path_.steps;
    return finish(Termination::length);
  }
  if (length > 0.0) {
    append(q, xq);
    path_.length_mesh += length;
    remaining -= length;
    ++path_.steps;
    x_ = xq;
  }
  if (at_vertex < 0) return cross_edge(k, q) || finish(Termination::boundary);
  const Vertex v = mesh_.corners(face_)[at_vertex];
  if (mesh_.is_boundary(v)) return finish(Termination::boundary);
  if (!through_vertex(v))
    return finish(Termination::degenerate,
                  "face " + std::to_string(face_.idx()) + " is not in the fan of vertex " + std::to_string(v.idx()));
  return true;
}

}  // namespace

GeodesicPath trace_straightest(const Model& model, const SurfacePoint& start, const Vec3& direction,
                               const TraceOptions& options) {
  check_trace_options(model, Method::straightest, options);
  check_surface_point(model.mesh(), start);
  if (!is_finite(direction)) throw InputError("direction is not finite");
  if (!(norm(direction) > 0.0)) throw InputError("direction is zero");
  return Tracer(model, options).run({start.face, clamp_to_face(start.bary)}, direction);
}

}  // namespace geotrace
