#include "polyline.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "chart.h"
#include "geotrace/accel/closest_point.h"
#include "geotrace/engine/straightest.h"
#include "geotrace/mesh/gram.h"

namespace geotrace::png1 {

namespace {

// Barycentric coordinates of point p (in or near the plane of triangle a, b, c).
Bary barycentric(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e1 = b - a, e2 = c - a, d = p - a;
  const auto [u, v] = Gram2(e1, e2).solve(dot(d, e1), dot(d, e2));
  return {1 - u - v, u, v};
}

// The point of face f at its corner v.
SurfacePoint at_corner(const HalfedgeMesh& mesh, Face f, Vertex v) {
  SurfacePoint p{f, {0.0, 0.0, 0.0}};
  p.bary[mesh.corner(f, v)] = 1.0;
  return p;
}

}  // namespace

SurfacePoint PolylineBuilder::project(const SurfacePoint& on_patch, const Vec3& xhat, const Vec3& n, Face across) const {
  if (options_.projection == Projection::parametric) return on_patch;
  const double gap = norm(xhat - mesh_.position(on_patch));
  const double floor = tuning_.reach_floor * (norm(xhat) + 1.0);
  const double reach = tuning_.reach_gap * gap + floor;
  // The seed paper's rule first: a foot in the patch's own face (or the face across the edge it
  // lies on), whose normal is within 60 degrees of n, so the foot is within twice that face
  // plane's distance, which is at most gap (almost every step). Then the one-ring, where n
  // swings across the faces (M-hat folds or tilts there): a foot farther from x-hat than the
  // parametric point is kept only within foot_reach times the distance to the one-ring's
  // nearest point, which is taken instead otherwise, so that the polyline on M never runs out
  // to a foot far off and back (docs/mathematics.md §4.2(iv)). (Up to reach's round-off floor:
  // on a flat patch all these distances are ~0.)
  if (const auto own = foot_in_own_face(on_patch.face, xhat, n, reach)) return *own;
  if (across.valid())
    if (const auto other = foot_in_own_face(across, xhat, n, reach)) return *other;
  std::optional<SurfacePoint> nearest;
  std::optional<SurfacePoint> best = foot_along_rays(on_patch.face, xhat, n, reach);
  if (!best) best = foot_in_one_ring(on_patch.face, xhat, n, reach);
  if (best) {
    const SurfacePoint foot{best->face, clamp_to_face(best->bary)};
    const double d = norm(mesh_.position(foot) - xhat);
    if (d <= gap + floor) return foot;
    nearest = nearest_in_one_ring(on_patch.face, xhat);
    if (!nearest || d <= tuning_.foot_reach * norm(mesh_.position(*nearest) - xhat) + floor) return foot;
  }
  if (!nearest) nearest = nearest_in_one_ring(on_patch.face, xhat);
  if (!nearest) return on_patch;  // x-hat not finite
  return SurfacePoint{nearest->face, clamp_to_face(nearest->bary)};
}

// No foot along the normal (M-hat's normal there turns too far from the faces, or M and M-hat
// part): the point of the one-ring nearest to x-hat. It is never farther from x-hat than the
// parametric point (the patch's own face is in the ring), and near it wherever M-hat runs near M.
std::optional<SurfacePoint> PolylineBuilder::nearest_in_one_ring(Face f, const Vec3& xhat) const {
  std::optional<SurfacePoint> best;
  double best_d2 = std::numeric_limits<double>::infinity();
  for_each_ring_face(f, [&](Face g) {
    const auto& c = mesh_.corners(g);
    const ClosestOnTriangle on = closest_point_on_triangle(xhat, mesh_.position(c[0]), mesh_.position(c[1]), mesh_.position(c[2]));
    if (!(on.distance2 < best_d2)) return;
    best_d2 = on.distance2;
    best = SurfacePoint{g, on.bary};
  });
  return best;
}

std::optional<SurfacePoint> PolylineBuilder::foot_in_own_face(Face f, const Vec3& xhat, const Vec3& n,
                                                              double reach) const {
  const auto& c = mesh_.corners(f);
  const Vec3 a = mesh_.position(c[0]), ng = mesh_.face_normal(f);
  const double denom = dot(n, ng);
  if (!(std::abs(denom) > tuning_.own_face_cos)) return std::nullopt;
  const double t = dot(a - xhat, ng) / denom;
  const Bary l = barycentric(xhat + t * n, a, mesh_.position(c[1]), mesh_.position(c[2]));
  if (!(std::abs(t) <= reach && min_coordinate(l) >= 0.0)) return std::nullopt;
  return SurfacePoint{f, clamp_to_face(l)};
}

// Embree rays from x-hat both ways along n: the nearest hit in a face sharing a vertex with f.
std::optional<SurfacePoint> PolylineBuilder::foot_along_rays(Face f, const Vec3& xhat, const Vec3& n,
                                                             double reach) const {
  std::optional<SurfacePoint> best;
  double best_t = std::numeric_limits<double>::infinity();
  for (double sign : {-1.0, 1.0}) {
    const auto hit = model_.scene().intersect(xhat, sign * n, 0.0, reach);
    if (hit && hit->t < best_t && mesh_.shared_vertices(f, Face{hit->face}).count > 0) {
      best_t = hit->t;
      best = SurfacePoint{Face{hit->face}, hit->bary};
    }
  }
  return best;
}

// The seed paper's local rule: the nearest foot along n inside a face around f's corners.
std::optional<SurfacePoint> PolylineBuilder::foot_in_one_ring(Face f, const Vec3& xhat, const Vec3& n,
                                                              double reach) const {
  std::optional<SurfacePoint> best;
  double best_t = std::numeric_limits<double>::infinity();
  for_each_ring_face(f, [&](Face g) {
    const auto& c = mesh_.corners(g);
    const Vec3 a = mesh_.position(c[0]), ng = mesh_.face_normal(g);
    const double denom = dot(n, ng);
    if (!(std::abs(denom) > tuning_.ray_face_cos)) return;
    const double t = dot(a - xhat, ng) / denom;
    if (!(std::abs(t) <= reach) || std::abs(t) >= best_t) return;
    const Bary l = barycentric(xhat + t * n, a, mesh_.position(c[1]), mesh_.position(c[2]));
    if (min_coordinate(l) < -tuning_.inside) return;
    best_t = std::abs(t);
    best = SurfacePoint{g, clamp_to_face(l)};
  });
  return best;
}

const Leg& PolylineBuilder::connect(const SurfacePoint& from, const SurfacePoint& to, const WalkedStep& step) {
  chain_.clear();
  for (const SurfacePoint& c : step.crossings) chain_.push_back(c.face);
  chain_.push_back(step.end_face);
  leg_.points.clear();
  leg_.length = 0.0;
  if (!lay(from, to, chain_, leg_)) rechain(from, to, step.direction, step.length);
  return leg_;
}

void PolylineBuilder::rechain(const SurfacePoint& from, const SurfacePoint& to, const Vec3& hint, double hint_length) {
  // Straightest lines on M from `from`: along the M-hat step's direction for its length, then
  // along the chord to `to`. The first whose chain lays the line inside wins, else the
  // shortest polyline.
  const Vec3 a = mesh_.position(from), b = mesh_.position(to);
  const Vec3 ng = mesh_.face_normal(from.face);
  const std::pair<Vec3, double> tries[] = {{tangential_part(hint, ng), hint_length},
                                           {tangential_part(b - a, ng), norm(b - a)}};
  for (const auto& [w, reach] : tries) {
    if (!(norm(w) > 0.0) || !(reach > 0.0) || !is_finite(w)) continue;
    if (!rewalk(from, to, w, reach)) continue;
    relaid_.points.clear();
    relaid_.length = 0.0;
    const bool inside = lay(from, to, rewalked_, relaid_);
    if (inside || relaid_.length < leg_.length) std::swap(leg_, relaid_);
    if (inside) break;
  }
}

bool PolylineBuilder::rewalk(const SurfacePoint& from, const SurfacePoint& to, const Vec3& w, double reach) {
  TraceOptions o;
  o.length = reach;
  const GeodesicPath line = trace_straightest(model_, from, w, o);
  // Up to to.face, or else the first face of the line sharing an edge, else a vertex with it.
  const std::size_t none = line.points.size();
  std::size_t cut[3] = {none, none, none};
  for (std::size_t i = 0; i < line.points.size(); ++i) {
    const Face f = line.points[i].point.face;
    const int shared = f == to.face ? 3 : mesh_.shared_vertices(f, to.face).count;
    if (shared > 0 && cut[3 - shared] == none) cut[3 - shared] = i;
    if (shared == 3) break;
  }
  const std::size_t stop = cut[0] != none ? cut[0] : (cut[1] != none ? cut[1] : cut[2]);
  if (stop == none) return false;
  rewalked_.clear();
  for (std::size_t i = 0; i <= stop; ++i)
    if (rewalked_.empty() || rewalked_.back() != line.points[i].point.face) rewalked_.push_back(line.points[i].point.face);
  return true;
}

void PolylineBuilder::add(Leg& leg, const SurfacePoint& p, bool crossing) const {
  if (!leg.points.empty()) leg.length += norm(mesh_.position(p) - mesh_.position(leg.points.back().point));
  leg.points.push_back({p, crossing});
}

bool PolylineBuilder::lay(const SurfacePoint& from, const SurfacePoint& to, std::vector<Face>& faces, Leg& out) {
  trim_chain(faces, from.face, to.face);
  if (faces.size() == 1) {  // within one face (most fixed steps): no edge to cross
    add(out, to, false);
    return true;
  }
  bridge_vertex_joins(faces);
  // Runs of faces joined through shared edges, split where consecutive faces still share only
  // a vertex (the line then passes through that vertex).
  bool inside = true;
  SurfacePoint start = from;
  std::size_t begin = 0;
  for (std::size_t end = 0; end < faces.size(); ++end) {
    const bool chain_ends = end + 1 == faces.size();
    HalfedgeMesh::SharedVertices common;
    if (!chain_ends) {
      common = mesh_.shared_vertices(faces[end], faces[end + 1]);
      if (common.count >= 2) continue;
      if (common.count == 0 && bridge_gap(faces, end)) {
        common = mesh_.shared_vertices(faces[end], faces[end + 1]);
        if (common.count >= 2) continue;
      }
      if (common.count == 0) {
        // Consecutive faces sharing no vertex and no short chain of faces between them: no line
        // on M runs through this chain. The leg is then the end alone, infinitely long, so that
        // any chain rechain() finds replaces it.
        out.points.clear();
        add(out, to, false);
        out.length = std::numeric_limits<double>::infinity();
        return false;
      }
    }
    // faces[begin .. end] are joined by edges; the line runs from `start` to `stop`.
    const SurfacePoint stop = chain_ends ? to : at_corner(mesh_, faces[end], common.vertices[0]);
    unfold(faces, begin, end);
    if (!lay_run(faces, begin, end, start, stop, out)) inside = false;
    if (!chain_ends) {
      add(out, stop, true);
      start = at_corner(mesh_, faces[end + 1], common.vertices[0]);
    }
    begin = end + 1;
  }
  add(out, to, false);
  return inside;
}

void PolylineBuilder::trim_chain(std::vector<Face>& faces, Face first, Face last) {
  const auto from = std::find(faces.rbegin(), faces.rend(), first);
  if (from != faces.rend())
    faces.erase(faces.begin(), from.base() - 1);
  else
    faces.insert(faces.begin(), first);
  const auto to = std::find(faces.begin(), faces.end(), last);
  if (to != faces.end())
    faces.erase(to + 1, faces.end());
  else
    faces.push_back(last);
}

bool PolylineBuilder::bridge_gap(std::vector<Face>& faces, std::size_t j) {
  // Breadth first from faces[j] through faces sharing a vertex, each face once (a linear search
  // of the few faces seen: the gap is a face or two wide), up to faces[j + 1].
  const Face goal = faces[j + 1];
  search_.clear();
  search_.push_back({faces[j], 0});
  for (std::size_t next = 0; next < search_.size() && search_.size() < tuning_.gap_faces; ++next) {
    for (Vertex v : mesh_.corners(search_[next].face))
      for (const Dart d : mesh_.faces_around(v)) {
        const Face g = mesh_.face(d.h);
        if (std::any_of(search_.begin(), search_.end(), [g](const Searched& s) { return s.face == g; })) continue;
        if (g == goal) {
          between_.clear();
          for (std::size_t k = next; k != 0; k = search_[k].parent) between_.push_back(search_[k].face);
          faces.insert(faces.begin() + std::ptrdiff_t(j + 1), between_.rbegin(), between_.rend());
          bridge_vertex_joins(faces);
          return true;
        }
        search_.push_back({g, next});
      }
  }
  return false;
}

void PolylineBuilder::bridge_vertex_joins(std::vector<Face>& faces) {
  for (std::size_t j = 0; j + 1 < faces.size(); ++j) {
    const HalfedgeMesh::SharedVertices common = mesh_.shared_vertices(faces[j], faces[j + 1]);
    if (common.count != 1) continue;
    const Vertex v = common.vertices[0];
    fan_.clear();
    for (const Dart d : mesh_.faces_around(v)) fan_.push_back(mesh_.face(d.h));
    const auto i0 = std::size_t(std::find(fan_.begin(), fan_.end(), faces[j]) - fan_.begin());
    const auto i1 = std::size_t(std::find(fan_.begin(), fan_.end(), faces[j + 1]) - fan_.begin());
    const std::size_t n = fan_.size();
    if (i0 == n || i1 == n || fan_.size() > tuning_.fan_faces) continue;
    // A closed fan can be walked either way; an open one (boundary vertex) only along the fan.
    const bool closed = !mesh_.is_boundary(v);
    const std::size_t forward = (i1 + n - i0) % n, backward = (i0 + n - i1) % n;
    const bool go_forward = closed ? forward <= backward : i1 > i0;
    between_.clear();
    for (std::size_t k = 1; k < (go_forward ? forward : backward); ++k)
      between_.push_back(fan_[go_forward ? (i0 + k) % n : (i0 + n - k) % n]);
    faces.insert(faces.begin() + std::ptrdiff_t(j + 1), between_.begin(), between_.end());
    j += between_.size();
  }
}

void PolylineBuilder::unfold(const std::vector<Face>& faces, std::size_t begin, std::size_t end) {
  placed_.clear();
  const auto& c = mesh_.corners(faces[begin]);
  const Vec3 p0 = mesh_.position(c[0]), e = normalize(mesh_.position(c[1]) - p0);
  const Vec3 nrm = normalize(cross(mesh_.position(c[1]) - p0, mesh_.position(c[2]) - p0)), perp = cross(nrm, e);
  Placed first;
  for (int i = 0; i < 3; ++i) {
    first.x[i] = dot(mesh_.position(c[i]) - p0, e);
    first.y[i] = dot(mesh_.position(c[i]) - p0, perp);
  }
  placed_.push_back(first);
  for (std::size_t j = begin + 1; j <= end; ++j) placed_.push_back(place_across(placed_.back(), faces[j - 1], faces[j]));
}

PolylineBuilder::Placed PolylineBuilder::place_across(const Placed& before, Face previous, Face face) const {
  const HalfedgeMesh::SharedVertices two = mesh_.shared_vertices(previous, face);
  const int iu = mesh_.corner(previous, two.vertices[0]), iw = mesh_.corner(previous, two.vertices[1]);
  const int io = 3 - iu - iw;
  const Vec3 pu = mesh_.position(two.vertices[0]), pw = mesh_.position(two.vertices[1]);
  // Mesh lengths: no overflow or underflow for std::hypot to guard against (and it is slow).
  const double ex = before.x[iw] - before.x[iu], ey = before.y[iw] - before.y[iu], len = std::sqrt(ex * ex + ey * ey);
  const double ux = ex / len, uy = ey / len;
  // The side of the edge the previous face lies on; the new face goes to the other side.
  const double side = (before.x[io] - before.x[iu]) * -uy + (before.y[io] - before.y[iu]) * ux > 0 ? -1.0 : 1.0;
  const auto& c = mesh_.corners(face);
  Placed q;
  for (int i = 0; i < 3; ++i) {
    const Vec3 pz = mesh_.position(c[i]);
    const double du = norm(pz - pu), dw = norm(pz - pw);
    const double along = (du * du - dw * dw + len * len) / (2 * len);
    const double across = side * std::sqrt(std::max(du * du - along * along, 0.0));
    q.x[i] = before.x[iu] + along * ux - across * uy;
    q.y[i] = before.y[iu] + along * uy + across * ux;
  }
  return q;
}

bool PolylineBuilder::lay_run(const std::vector<Face>& faces, std::size_t begin, std::size_t end,
                              const SurfacePoint& start, const SurfacePoint& stop, Leg& out) const {
  // A point of a placed face (its own corner order) in the plane.
  auto planar = [](const Placed& q, const SurfacePoint& p) {
    double x = 0.0, y = 0.0;
    for (int i = 0; i < 3; ++i) x += p.bary[i] * q.x[i], y += p.bary[i] * q.y[i];
    return std::pair{x, y};
  };
  const auto [ax, ay] = planar(placed_.front(), start);
  const auto [bx, by] = planar(placed_.back(), stop);
  bool inside = true;
  for (std::size_t j = begin; j < end; ++j) {
    const HalfedgeMesh::SharedVertices two = mesh_.shared_vertices(faces[j], faces[j + 1]);
    const Placed& q = placed_[j - begin];
    const int iu = mesh_.corner(faces[j], two.vertices[0]), iw = mesh_.corner(faces[j], two.vertices[1]);
    // Line a -> b against edge u -> w: a + lambda (b - a) = u + s (w - u).
    const double dx = bx - ax, dy = by - ay, ex = q.x[iw] - q.x[iu], ey = q.y[iw] - q.y[iu];
    const double det = ex * dy - ey * dx;
    double sparam;
    if (std::abs(det) > tuning_.parallel_sine * std::sqrt((ex * ex + ey * ey) * (dx * dx + dy * dy))) {
      sparam = ((ax - q.x[iu]) * dy - (ay - q.y[iu]) * dx) / det;
    } else {  // the line runs along the edge: cross it where the segment's midpoint projects
      const double mx = 0.5 * (ax + bx) - q.x[iu], my = 0.5 * (ay + by) - q.y[iu];
      sparam = (mx * ex + my * ey) / std::max(ex * ex + ey * ey, 1e-300);
    }
    if (!(sparam >= -tuning_.edge_parameter && sparam <= 1.0 + tuning_.edge_parameter)) inside = false;
    sparam = std::clamp(sparam, 0.0, 1.0);
    SurfacePoint p{faces[j], {0.0, 0.0, 0.0}};
    p.bary[iu] = 1.0 - sparam;
    p.bary[iw] = sparam;
    add(out, p, true);
  }
  return inside;
}

}  // namespace geotrace::png1
