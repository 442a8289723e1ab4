#include "geotrace/engine/check.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include "geotrace/accel/closest_point.h"
#include "geotrace/engine/seed.h"
#include "geotrace/mesh/errors.h"
#include "geotrace/mesh/gram.h"
#include "geotrace/mesh/stats.h"
#include "png1/tuning.h"

namespace geotrace {

namespace {

using Kind = PathViolationKind;
using Bary = std::array<double, 3>;

namespace pc = path_check;

// The bounce check. A turn-back of 120 degrees (cosine -1/2) over two steps of arc delta needs a
// total curvature of 2 pi / 3 there, k delta >= pi / 3, and then each chord is at most
// (2 / k) sin(k delta / 2) <= 0.955 delta: shorter chords may turn back rightly (a step over a
// thin fin, a crease sharper than 60 degrees: fandisk.obj has them). Three such turns in a row
// are a path stuck between two places while its length runs out.
// That bound on k holds only where M-hat bends gently within the step: a rim far sharper than
// the step (a sliver's two faces closed into a needle 0.1 across, fuzz input
// bounce_helix_on_a_needle.bin) turns a path by 180 degrees in a short part of a long straight
// step, and a geodesic winding round it turns its chords back at every step. A geodesic's
// tangent turns no faster than the normal (T' = k_n N and |N'| >= |k_n|), so a turn is judged
// only where M-hat's normal turns by less than 60 degrees over each of its two chords: then the
// tangent turns by less than 120 degrees over both.
constexpr double cos_turn_back = -0.5;
constexpr double cos_normal_turn = 0.5;
constexpr double straight_chord = 0.955;  // times the step delta
constexpr int bounce_turns = 3;

// Gauss-Newton for a point's distance from a patch, from the foot's coordinates: at most 30
// iterations, stopping once the update in the patch parameters falls below 1e-15.
constexpr int patch_iterations = 30;
constexpr double patch_converged = 1e-15;  // |du| + |dv| in the patch parameters

std::string number(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

// The checks that depend on the method's tolerances.
struct Tolerances {
  double bary = 0.0;      // barycentrics in [-bary, 1 + bary]; weights above it carry a point
  double bary_sum = 0.0;  // |sum - 1| below it
  double position = 0.0;  // absolute
  double length = 0.0;    // relative
  // straightest: the point before lies in the point's face (png1: either in the other's face).
  bool one_way = false;
};

// Distance from x to the patch of face f: Gauss-Newton in the patch parameters from l, kept in
// the face.
double patch_distance(const Png1Surface& surface, Face f, Bary l, const Vec3& x) {
  double best = 1e300;
  for (int it = 0; it < patch_iterations; ++it) {
    const SurfaceSample s = surface.eval(f, l);
    const Vec3 r = s.position - x;
    best = std::min(best, norm(r));
    const Gram2 g(s.du, s.dv);
    if (!g.invertible()) break;
    const auto [a, b] = g.solve(dot(s.du, r), dot(s.dv, r));
    const double du = -a, dv = -b;
    if (!(std::abs(du) + std::abs(dv) > patch_converged)) break;
    const Bary next = clamp_to_face({l[0] - du - dv, l[1] + du, l[2] + dv});
    if (next == l) break;  // held at the face's boundary: every further iteration is this one
    l = next;
  }
  return best;
}

class Checker {
 public:
  Checker(const Model& model, const GeodesicPath& path, const PathCheckOptions& options);
  PathCheck run();

 private:
  void fail(Kind kind, const std::string& why);
  std::string at(std::size_t k) const;
  void check_ending();
  bool check_point(std::size_t k);
  void check_png1_point(std::size_t k);
  void check_segment(std::size_t k);
  void check_lengths();
  void check_bounce();
  void check_frames();
  void check_end_point();
  bool lies_in(const SurfacePoint& p, Face g) const;
  bool on_boundary(const SurfacePoint& p) const;
  double ring_gap(Face f, const Vec3& x, double tolerance);
  double twin_gap(const Vec3& x);

  const Model& model_;
  const HalfedgeMesh& mesh_;
  const GeodesicPath& path_;
  const PathCheckOptions& options_;
  const PathRequest& request_;
  bool png1_ = true;
  double length_ = 0.0, diameter_ = 0.0, h_ = 0.0, straightest_scale_ = 1.0;
  Tolerances tol_;
  double polyline_ = 0.0;
  std::array<bool, path_violation_kind_count> seen_{};
  std::optional<GeodesicPath> twin_;
  std::vector<Face> ring_;  // ring_gap's faces so far
  std::vector<std::size_t> twin_index_;  // the twin's step points, sorted by surface_xyz
  PathCheck result_;
};

Checker::Checker(const Model& model, const GeodesicPath& path, const PathCheckOptions& options)
    : model_(model), mesh_(model.mesh()), path_(path), options_(options), request_(options.request) {
  png1_ = request_.method == Method::png1;
  length_ = request_.options.length;
  h_ = model.mean_edge_length();
  diameter_ = options.diameter;
  if (!(diameter_ > 0.0)) {
    const MeshStats s = compute_stats(mesh_);
    diameter_ = norm(s.bbox_max - s.bbox_min);
  }
  if (png1_) {
    tol_ = {pc::png1_bary, pc::png1_bary, pc::png1_position * diameter_, pc::png1_length, false};
  } else {
    // The union of the iterative bounds and round-off: whichever is tighter.
    straightest_scale_ = std::max(1.0, norm(path.points.empty() ? Vec3{} : path.points[0].xyz) + length_);
    tol_ = {0.0, pc::straightest_bary_sum, std::min(pc::png1_position * diameter_, pc::straightest_position * straightest_scale_),
            pc::straightest_length, true};
  }
}

void Checker::fail(Kind kind, const std::string& why) {
  bool& seen = seen_[std::size_t(kind)];
  if (seen) return;
  seen = true;
  result_.violations.push_back({kind, why});
}

std::string Checker::at(std::size_t k) const {
  return "point " + std::to_string(k) + " of " + std::to_string(path_.points.size());
}

PathCheck Checker::run() {
  check_ending();
  if (path_.points.empty()) return std::move(result_);
  for (std::size_t k = 0; k < path_.points.size(); ++k) {
    if (!check_point(k)) continue;
    if (png1_) check_png1_point(k);
    if (k > 0) check_segment(k);
  }
  check_lengths();
  if (png1_) check_bounce();
  check_frames();
  check_end_point();
  const PathPoint& last = path_.points.back();
  if (path_.termination == Termination::boundary && last.point.face.valid() && last.point.face.idx() < mesh_.face_count() &&
      !on_boundary(last.point))
    fail(Kind::boundary_off, "last point, face " + std::to_string(last.point.face.idx()) + " (" + number(last.point.bary[0]) +
                                 ", " + number(last.point.bary[1]) + ", " + number(last.point.bary[2]) + ")");
  return std::move(result_);
}

void Checker::check_ending() {
  const int t = int(path_.termination);
  if (t < 0 || t > int(Termination::degenerate) || (path_.termination == Termination::degenerate && path_.message.empty()))
    fail(Kind::bad_termination, "termination " + std::to_string(t));
  if (path_.termination == Termination::degenerate && !options_.allow_degenerate) fail(Kind::degenerate, path_.message);
  if (path_.points.empty()) fail(Kind::empty, "no points");
  if (path_.termination == Termination::max_steps && request_.options.max_steps > 0 &&
      path_.steps != request_.options.max_steps)
    fail(Kind::max_steps_count,
         std::to_string(path_.steps) + " steps, the guard " + std::to_string(request_.options.max_steps));
  if (!png1_ && path_.steps + 1 != path_.points.size())
    fail(Kind::step_count, std::to_string(path_.steps) + " steps, " + std::to_string(path_.points.size()) + " points");
}

// The checks of one point alone; false if it is not finite or not on a face of the mesh (the
// checks that read its face are then left out).
bool Checker::check_point(std::size_t k) {
  const PathPoint& q = path_.points[k];
  const Bary& b = q.point.bary;
  if (!is_finite(q.xyz) || !is_finite(q.surface_xyz) || !std::all_of(b.begin(), b.end(), [](double x) { return std::isfinite(x); })) {
    fail(Kind::non_finite, at(k));
    return false;
  }
  if (!q.point.face.valid() || q.point.face.idx() >= mesh_.face_count()) {
    fail(Kind::face_range, at(k) + ": face " + std::to_string(q.point.face.idx()));
    return false;
  }
  if (std::min({b[0], b[1], b[2]}) < -tol_.bary || std::max({b[0], b[1], b[2]}) > 1.0 + tol_.bary)
    fail(Kind::bary_range, at(k) + ": " + number(b[0]) + ", " + number(b[1]) + ", " + number(b[2]));
  if (!(std::abs(b[0] + b[1] + b[2] - 1.0) < tol_.bary_sum)) fail(Kind::bary_sum, at(k) + ": sum " + number(b[0] + b[1] + b[2]));
  const double off = norm(q.xyz - mesh_.position(q.point));
  if (!(off <= tol_.position)) fail(Kind::xyz_mismatch, at(k) + ": " + number(off) + " from the flat point of its face and barycentrics");
  if (!png1_ && q.surface_xyz != q.xyz) fail(Kind::surface_mismatch, at(k));
  return true;
}

// png1: the M-hat point on M-hat, the point on M near it. Crossing points and parametric step
// points are the patch of their face at their barycentrics. A step point under the normal
// projection is the M-hat point whose foot on M it is: its distance from the patch of the foot's
// face, by Gauss-Newton from the foot's coordinates, finds it whenever it lies on that patch
// near there; else from the patches of the faces around the foot's face (its patch is a
// neighbour's); else (the patch is folded and the point far from the foot in parameters:
// wingnut.obj) it must be a step point of the parametric twin, exactly. (The twin alone did not
// do for neighbours: where consecutive step points share a foot, one point stands for both,
// and the twin's may stand for another of them than this path's: fuzz regression
// surface_off_point_on_a_neighbour_patch.)
void Checker::check_png1_point(std::size_t k) {
  const PathPoint& q = path_.points[k];
  const Png1Surface& surface = model_.surface();
  const double tolerance = pc::surface * diameter_;
  double gap = norm(q.surface_xyz - surface.position(q.point.face, q.point.bary));
  if (!q.crossing && request_.options.projection == Projection::normal && gap > 0.0) {
    // The twin's lookup before the ring's search: the same verdict, and on a folded surface
    // (most points from the twin) a small part of the cost (fuzz timeouts on tiny folded tori).
    gap = std::min(gap, patch_distance(surface, q.point.face, q.point.bary, q.surface_xyz));
    if (gap > tolerance) gap = std::min(gap, twin_gap(q.surface_xyz));
    if (gap > tolerance) gap = std::min(gap, ring_gap(q.point.face, q.surface_xyz, tolerance));
  }
  result_.max_surface_gap = std::max(result_.max_surface_gap, std::isfinite(gap) ? gap / diameter_ : 0.0);
  if (gap > tolerance)
    fail(Kind::surface_off, at(k) + (std::isfinite(gap) ? ": " + number(gap / diameter_) + " D off M-hat"
                                                         : ": on no patch near its foot and no point of the parametric twin"));
  if (!options_.surface_near_mesh) return;
  const auto& c = mesh_.corners(q.point.face);
  const double longest = std::max({norm(mesh_.position(c[1]) - mesh_.position(c[0])), norm(mesh_.position(c[2]) - mesh_.position(c[1])),
                                   norm(mesh_.position(c[0]) - mesh_.position(c[2]))});
  const double foot = norm(q.surface_xyz - q.xyz);
  if (foot > longest) fail(Kind::foot_far, at(k) + ": " + number(foot / longest) + " edges from its M-hat point");
}

// The distance of x from the patches of the faces around f's corners (Gauss-Newton in each from
// the point of its flat face nearest to x), up to the first within `tolerance`. Every projection
// rule looks for the foot in the one-ring of the M-hat point's patch face (§4.2(iv)), so that
// patch is one of these; it is the foot's face's neighbour where the foot lies across an edge or
// a vertex from it.
double Checker::ring_gap(Face f, const Vec3& x, double tolerance) {
  double best = std::numeric_limits<double>::infinity();
  ring_.clear();
  for (Vertex v : mesh_.corners(f))
    for (const Dart d : mesh_.faces_around(v)) {
      const Face g = mesh_.face(d.h);
      // A face met again (f itself from each corner, its neighbours from two) gives the same
      // distance again: once is enough.
      if (std::find(ring_.begin(), ring_.end(), g) != ring_.end()) continue;
      ring_.push_back(g);
      const auto& c = mesh_.corners(g);
      const ClosestOnTriangle on = closest_point_on_triangle(x, mesh_.position(c[0]), mesh_.position(c[1]), mesh_.position(c[2]));
      best = std::min(best, patch_distance(model_.surface(), g, on.bary, x));
      if (best <= tolerance) return best;
    }
  return best;
}

// The distance of x from M-hat through the parametric twin's step point at x; infinite if the
// twin has none exactly there.
double Checker::twin_gap(const Vec3& x) {
  auto less = [](const Vec3& a, const Vec3& b) {
    return a.x != b.x ? a.x < b.x : a.y != b.y ? a.y < b.y : a.z < b.z;
  };
  if (!twin_) {
    TraceOptions o = request_.options;
    o.projection = Projection::parametric;
    twin_ = trace(model_, request_.method, request_.start, request_.direction, o);
    // The twin's step points by position (the first of equal ones, as a scan in order finds it).
    for (std::size_t i = 0; i < twin_->points.size(); ++i)
      if (!twin_->points[i].crossing && is_finite(twin_->points[i].surface_xyz)) twin_index_.push_back(i);
    std::stable_sort(twin_index_.begin(), twin_index_.end(), [&](std::size_t a, std::size_t b) {
      return less(twin_->points[a].surface_xyz, twin_->points[b].surface_xyz);
    });
  }
  if (!is_finite(x)) return std::numeric_limits<double>::infinity();
  const auto it = std::lower_bound(twin_index_.begin(), twin_index_.end(), x, [&](std::size_t i, const Vec3& v) {
    return less(twin_->points[i].surface_xyz, v);
  });
  if (it == twin_index_.end() || !(twin_->points[*it].surface_xyz == x)) return std::numeric_limits<double>::infinity();
  const PathPoint& r = twin_->points[*it];
  return norm(model_.surface().position(r.point.face, r.point.bary) - x);
}

// The segment from point k - 1 to point k lies in one face of M.
void Checker::check_segment(std::size_t k) {
  const PathPoint& p = path_.points[k - 1];
  const PathPoint& q = path_.points[k];
  polyline_ += norm(q.xyz - p.xyz);
  if (q.xyz == p.xyz) fail(Kind::repeated_point, at(k));
  if (!p.point.face.valid() || p.point.face.idx() >= mesh_.face_count()) return;
  const Face f = p.point.face, g = q.point.face;
  const std::string faces = ": faces " + std::to_string(f.idx()) + " and " + std::to_string(g.idx());
  if (!(lies_in(p.point, g) || (!tol_.one_way && lies_in(q.point, f)))) fail(Kind::no_common_face, at(k) + faces);
  if (mesh_.shared_vertices(f, g).count == 0) fail(Kind::faces_not_adjacent, at(k) + faces);
  const auto& c = mesh_.corners(g);
  const ClosestOnTriangle on = closest_point_on_triangle(p.xyz, mesh_.position(c[0]), mesh_.position(c[1]), mesh_.position(c[2]));
  if (!(std::sqrt(on.distance2) <= tol_.position))
    fail(Kind::off_face, at(k) + ": the point before is " + number(std::sqrt(on.distance2)) + " from face " + std::to_string(g.idx()));
}

// Does p lie in face g: is every corner of p's face that carries weight a corner of g?
bool Checker::lies_in(const SurfacePoint& p, Face g) const {
  if (p.face == g) return true;
  const auto& own = mesh_.corners(p.face);
  const auto& c = mesh_.corners(g);
  int support = 0;
  for (int i = 0; i < 3; ++i) {
    if (!(p.bary[i] > tol_.bary)) continue;
    if (own[i] != c[0] && own[i] != c[1] && own[i] != c[2]) return false;
    ++support;
  }
  return support > 0;
}

// A boundary vertex (its weight within the tolerance of 1: a png1 path may end at a boundary
// vertex through an interior face of its fan, at (1 - 2e-16, 2e-16, 0)), or on a boundary edge
// of its face (the weight opposite at most the tolerance).
bool Checker::on_boundary(const SurfacePoint& p) const {
  const auto& c = mesh_.corners(p.face);
  for (int i = 0; i < 3; ++i)
    if (p.bary[i] >= 1.0 - tol_.bary && mesh_.is_boundary(c[i])) return true;
  for (int i = 0; i < 3; ++i)
    if (p.bary[i] <= tol_.bary && mesh_.is_boundary(HalfedgeMesh::edge(mesh_.opposite_halfedge(p.face, i))))
      return true;
  return false;
}

void Checker::check_lengths() {
  const GeodesicPath& p = path_;
  if (!std::isfinite(p.length_mesh) || !std::isfinite(p.length_surface)) fail(Kind::non_finite, "lengths");
  if (!(p.length_mesh >= 0.0) || !(p.length_surface >= 0.0)) fail(Kind::length_negative, "lengths");
  const std::string of = number(p.length_surface) + " of " + number(length_);
  if (!(p.length_surface <= length_ * (1.0 + tol_.length))) fail(Kind::length_over, of);
  if (p.termination == Termination::length && !(std::abs(p.length_surface - length_) <= tol_.length * length_))
    fail(Kind::length_short, of);
  double slack = pc::png1_length * polyline_ + pc::length_mesh_floor * diameter_;
  if (!png1_) slack = std::min(slack, pc::straightest_position * straightest_scale_ * double(p.points.size()));
  if (!(std::abs(p.length_mesh - polyline_) <= slack))
    fail(Kind::length_mesh, number(p.length_mesh) + " reported, polyline " + number(polyline_));
  if (!png1_ && p.length_surface != p.length_mesh)
    fail(Kind::length_surface, number(p.length_surface) + " on the surface, " + number(p.length_mesh) + " on the mesh");
  if (png1_ && options_.surface_near_mesh && p.termination != Termination::degenerate &&
      !(p.length_mesh <= pc::detour_ratio * p.length_surface + pc::detour_allowance * h_))
    fail(Kind::detour, number(p.length_mesh) + " on M for " + number(p.length_surface) + " on M-hat");
}

// The M-hat curve's step chords (between consecutive non-crossing points) turning back.
void Checker::check_bounce() {
  // The bound on a chord of a turning step holds for chords of at least 0.955 times the longest
  // arc a step may have: the fixed step, or the automatic step's cap (Tuning::automatic_max_step).
  const bool automatic = request_.options.control == StepControl::automatic;
  const double longest = automatic ? png1::Tuning{}.automatic_max_step * h_ : request_.options.step.length(h_);
  const double straight = straight_chord * longest;
  const Vec3* before = nullptr;  // the previous step point's M-hat point
  Vec3 chord;                    // the previous step chord
  Vec3 normal;                   // M-hat's normal at the previous step point (at its foot's parameters)
  bool gentle = false;           // the previous chord's normal turn below 60 degrees
  int chords = 0, turns = 0;     // turns: consecutive chords turning back
  const Png1Surface& surface = model_.surface();
  const std::size_t faces = mesh_.face_count();
  for (std::size_t k = 0; k < path_.points.size() && turns < bounce_turns; ++k) {
    const PathPoint& q = path_.points[k];
    if (q.crossing) continue;
    // (Faces out of range are reported by check_point; such a point's normal is not looked at.)
    const bool valid = q.point.face.valid() && q.point.face.idx() < faces;
    const Vec3 n = valid ? surface.eval(q.point.face, q.point.bary).normal : Vec3{};
    if (before) {
      const Vec3 next = q.surface_xyz - *before;
      const bool gentle_next = valid && dot(n, normal) >= cos_normal_turn;
      const bool back = chords > 0 && gentle && gentle_next && dot(next, chord) < cos_turn_back * norm(next) * norm(chord) &&
                        std::min(norm(next), norm(chord)) >= straight;
      turns = back ? turns + 1 : 0;
      if (turns == bounce_turns) fail(Kind::bounce, at(k) + ": the third step in a row turning back");
      chord = next;
      gentle = gentle_next;
      ++chords;
    }
    before = &q.surface_xyz;
    normal = n;
  }
}

// The end as a start point: a point of the mesh, and on the traced curve's last point (png1: the
// M-hat point of the last step point; straightest: the last point).
void Checker::check_end_point() {
  const SurfacePoint& e = path_.end_surface_point;
  try {
    check_surface_point(mesh_, e);  // what trace() asks of a start
  } catch (const InputError& refused) {
    return fail(Kind::end_point, std::string("refused as a start: ") + refused.what());
  }
  const auto last = std::find_if(path_.points.rbegin(), path_.points.rend(), [](const PathPoint& q) { return !q.crossing; });
  if (last == path_.points.rend()) return;
  const Vec3 x = png1_ ? model_.surface().position(e.face, e.bary) : mesh_.position(e);
  const double gap = norm(x - (png1_ ? last->surface_xyz : last->xyz));
  if (!(gap <= tol_.position))
    fail(Kind::end_point, number(gap) + " from the last step point (face " + std::to_string(e.face.idx()) + ")");
}

// The frames at the ends, unit and orthogonal, and the tangents asked for, one unit vector per point.
void Checker::check_frames() {
  const auto unit = [](const Vec3& v) { return is_finite(v) && std::abs(norm(v) - 1.0) <= pc::frame; };
  const auto frame = [&](const char* end, const Vec3& t, const Vec3& n) {
    if (!unit(t) || !unit(n) || !(std::abs(dot(t, n)) <= pc::frame))
      fail(Kind::frame, std::string(end) + " tangent (" + number(t.x) + ", " + number(t.y) + ", " + number(t.z) +
                            "), normal (" + number(n.x) + ", " + number(n.y) + ", " + number(n.z) + ")");
  };
  frame("start", path_.start_tangent, path_.start_normal);
  frame("end", path_.end_tangent, path_.end_normal);
  if (!request_.options.tangents) {
    if (!path_.tangents.empty()) fail(Kind::frame, std::to_string(path_.tangents.size()) + " tangents, none asked for");
    return;
  }
  if (path_.tangents.size() != path_.points.size())
    return fail(Kind::frame, std::to_string(path_.tangents.size()) + " tangents for " +
                                 std::to_string(path_.points.size()) + " points");
  for (std::size_t k = 0; k < path_.tangents.size(); ++k)
    if (!unit(path_.tangents[k])) return fail(Kind::frame, at(k) + ": its tangent is not a unit vector");
}

}  // namespace

const char* to_string(PathViolationKind kind) noexcept {
  static constexpr std::array<const char*, path_violation_kind_count> names{
      "bad_termination", "degenerate",     "empty",      "non_finite",  "length_negative", "face_range",
      "bary_range",      "bary_sum",       "xyz_mismatch", "surface_mismatch", "repeated_point", "no_common_face",
      "off_face",        "faces_not_adjacent", "surface_off", "foot_far", "length_over",     "length_short",
      "length_mesh",     "length_surface", "detour",     "bounce",      "boundary_off",    "max_steps_count",
      "step_count",      "frame",          "end_point"};
  const auto i = std::size_t(kind);
  return i < names.size() ? names[i] : "unknown";
}

std::string PathCheck::summary() const {
  std::string all;
  for (const PathViolation& v : violations) all += (all.empty() ? "" : "; ") + std::string(to_string(v.kind)) + ": " + v.description;
  return all;
}

PathCheck check_path(const Model& model, const GeodesicPath& path, const PathCheckOptions& options) {
  return Checker(model, path, options).run();
}

}  // namespace geotrace
