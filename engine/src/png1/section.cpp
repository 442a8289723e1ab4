#include "section.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

namespace geotrace::png1 {

void drop_detours(std::vector<SurfacePoint>& c, std::size_t first, Face last) {
  for (std::size_t i = first; i < c.size(); ++i) {
    if (c[i].face == last) {
      c.erase(c.begin() + std::ptrdiff_t(i), c.end());
      return;
    }
    for (std::size_t j = c.size(); j-- > i + 1;)
      if (c[j].face == c[i].face) {
        c.erase(c.begin() + std::ptrdiff_t(i), c.begin() + std::ptrdiff_t(j));
        break;
      }
  }
}

SectionSolver::Status SectionSolver::section(SurfacePoint& at, const SurfaceSample& start, const SectionPlane& plane,
                                             const Vec3& bend, double chord, std::vector<SurfacePoint>* crossings,
                                             bool branch_check) const {
  const std::size_t first_crossing = crossings ? crossings->size() : 0;
  // Initial guess: walk the tangent displacement chord * t across the patches, a chart step at
  // a time (each hop aims at x + chord t + chord^2 / 2 bend from where the last one stopped, the
  // bend's term held to chord * tuning.bend_fraction). Where the hops cycle, or Newton fails from
  // their guess, start again from the walk of chord along t.
  const SurfacePoint origin = at;
  const double bent = 0.5 * chord * chord * norm(bend);
  Vec3 aim = plane.x + chord * plane.t +
             (0.5 * chord * chord * std::min(1.0, tuning_.bend_fraction * chord / std::max(bent, 1e-300))) * bend;
  if (plane.offset != 0.0) aim += plane.offset * plane.b;
  const Guess guess = first_guess(at, start, plane, aim, chord, crossings, first_crossing);
  if (guess == Guess::boundary) return Status::boundary;
  const Vec3 expect = aim - plane.x;
  const Vec3* check = branch_check ? &expect : nullptr;
  const Status solved = newton(at, plane, check, chord, crossings, first_crossing);
  if (solved != Status::failed || guess == Guess::walked) return solved;
  walk_guess(at, origin, start, plane, chord, crossings, first_crossing);
  return newton(at, plane, check, chord, crossings, first_crossing);
}

SectionSolver::Guess SectionSolver::first_guess(SurfacePoint& at, const SurfaceSample& start, const SectionPlane& plane,
                                                const Vec3& aim, double chord, std::vector<SurfacePoint>* crossings,
                                                std::size_t first_crossing) const {
  const SurfacePoint origin = at;
  for (int hop = 0; hop < tuning_.guess_hops; ++hop) {
    const SurfaceSample s = hop == 0 ? start : surface_.eval(at);
    const Bary d = chart_displacement(s, tangential_part(aim - s.position, s.normal));
    const Bary target{at.bary[0] + d[0], at.bary[1] + d[1], at.bary[2] + d[2]};
    const bool stays = min_coordinate(target) >= -tuning_.inside;
    if (!advance(at, target, crossings)) return Guess::boundary;
    if (stays) return Guess::settled;
  }
  walk_guess(at, origin, start, plane, chord, crossings, first_crossing);
  return Guess::walked;
}

void SectionSolver::walk_guess(SurfacePoint& at, const SurfacePoint& origin, const SurfaceSample& start,
                               const SectionPlane& plane, double chord, std::vector<SurfacePoint>* crossings,
                               std::size_t first_crossing) const {
  at = origin;
  if (crossings) crossings->resize(first_crossing);
  SurfaceSample s = start;
  Vec3 w = plane.t;
  bool left = false;
  walk(at, s, w, chord, crossings, left);
}

SectionSolver::Status SectionSolver::newton(SurfacePoint& at, const SectionPlane& plane, const Vec3* expect,
                                            double chord, std::vector<SurfacePoint>* crossings,
                                            std::size_t first_crossing) const {
  const double branch = tuning_.branch_radius * tuning_.branch_radius;
  auto on_branch = [&](const Vec3& r) { return !expect || norm2(r - *expect) <= branch * chord * chord; };
  const Vec3& x = plane.x;
  int boundary_hits = 0;
  // Newton's first iteration in a face evaluates the patch with its derivatives; later ones in
  // the same face only its position, keeping that Jacobian (the chord method): the iterates move
  // by ~1e-4 delta after the first, so the frozen Jacobian is off by that relative amount and
  // each further iteration still gains four orders of magnitude, at a third of the cost.
  SurfaceSample s;
  Face jacobian_face;
  // An iteration is a function of its state alone: `at`, boundary_hits and, with the Jacobian
  // kept, the point it was evaluated at. Where a state repeats exactly, the iterates cycle for
  // ever (a point on an edge whose two faces each send it across to the other, a corner whose fan
  // sends it back into the same face) and would fail once the iterations run out: they fail now,
  // with the same result at a small part of the cost.
  // (Compared bit for bit: 0 and -0 are not the same state.)
  struct State {
    SurfacePoint at, jacobian_at;
    int boundary_hits = 0;
    bool operator==(const State& o) const {
      return at.face == o.at.face && jacobian_at.face == o.jacobian_at.face && boundary_hits == o.boundary_hits &&
             std::memcmp(at.bary.data(), o.at.bary.data(), sizeof at.bary) == 0 &&
             std::memcmp(jacobian_at.bary.data(), o.jacobian_at.bary.data(), sizeof at.bary) == 0;
    }
  };
  // Watched from the fifth iteration on (a cycle goes on repeating its states): a healthy solve
  // has converged by then and pays nothing for the watch.
  constexpr int cycle_watch = 4;
  std::array<State, 4> seen;
  std::size_t seen_count = 0;
  SurfacePoint jacobian_at;
  for (int iteration = 0; iteration < tuning_.newton_iterations; ++iteration) {
    const bool kept = at.face == jacobian_face;
    if (iteration >= cycle_watch) {
      const State state{at, kept ? jacobian_at : SurfacePoint{}, boundary_hits};
      for (std::size_t k = 0; k < std::min(seen_count, seen.size()); ++k)
        if (seen[k] == state) return Status::failed;
      seen[seen_count++ % seen.size()] = state;
    }
    if (kept) {
      s.position = surface_.position(at.face, at.bary);
    } else {
      jacobian_at = at;
      s = surface_.eval(at);
      jacobian_face = at.face;
    }
    const Vec3 r = s.position - x;
    const double f1 = dot(r, plane.b) - plane.offset, f2 = dot(r, r) - chord * chord;
    const double scale = norm(x) + chord;  // converged to round-off (Tuning::plane_residual)
    if (std::abs(f1) <= tuning_.plane_residual * scale && std::abs(f2) <= tuning_.distance_residual * scale * chord) {
      if (!(dot(r, plane.t) > 0.0) || !on_branch(r)) return Status::failed;
      if (crossings) drop_detours(*crossings, first_crossing, at.face);
      return Status::ok;
    }
    const double j11 = dot(s.du, plane.b), j12 = dot(s.dv, plane.b), j21 = 2 * dot(r, s.du), j22 = 2 * dot(r, s.dv);
    const double det = j11 * j22 - j12 * j21;
    if (!(std::abs(det) > 0.0) || !std::isfinite(det)) return Status::failed;
    double du = -(j22 * f1 - j12 * f2) / det, dv = -(j11 * f2 - j21 * f1) / det;
    const double move = std::abs(du) + std::abs(dv);  // damped to half a face
    if (move > tuning_.newton_move) du *= tuning_.newton_move / move, dv *= tuning_.newton_move / move;
    const Bary target{at.bary[0] - du - dv, at.bary[1] + du, at.bary[2] + dv};
    // A correction this small leaves a residual far below round-off: take it without evaluating.
    if (std::abs(du) + std::abs(dv) < tuning_.settled_move && min_coordinate(target) >= 0.0 && dot(r, plane.t) > 0.0 &&
        on_branch(r)) {
      at.bary = target;
      if (crossings) drop_detours(*crossings, first_crossing, at.face);
      return Status::ok;
    }
    const SurfacePoint before = at;
    if (!advance(at, target, crossings)) {
      // Pushed against the boundary again (or not moved): the plane leaves the mesh there.
      if (++boundary_hits >= tuning_.boundary_pushes || before.bary == at.bary) {
        onto_plane_along_edge(at, plane);
        if (crossings) drop_detours(*crossings, first_crossing, at.face);
        return Status::boundary;
      }
    } else {
      boundary_hits = 0;
    }
    if (crossings && crossings->size() - first_crossing > tuning_.crossings) return Status::failed;
  }
  return Status::failed;
}

bool SectionSolver::midpoint_in_face(const SurfacePoint& from, const SurfaceSample& start, const Vec3& t,
                                     const SurfacePoint& to, const SurfaceSample& end, const Vec3& b, double delta,
                                     SurfacePoint& middle, double offset) const {
  if (to.face != from.face) return false;
  Vec3 t1 = cross(b, end.normal);
  if (dot(t1, end.position - start.position) < 0.0) t1 = -t1;
  t1 = normalize(t1);
  if (offset != 0.0) t1 = normalize(t1 + (3.0 * offset / delta) * b);  // y' = 3 offset / delta at the end
  const Bary c0 = chart_displacement(start, t), c1 = chart_displacement(end, t1);
  middle.face = from.face;
  for (int k = 0; k < 3; ++k) {
    middle.bary[k] = 0.5 * (from.bary[k] + to.bary[k]) + (delta / 8.0) * (c0[k] - c1[k]);
    if (!(middle.bary[k] >= 0.0)) return false;
  }
  return true;
}

namespace {

// The roots in [0, 1] of the cubic with Bernstein coefficients b (ascending t), into `roots`;
// returns how many. Monotone pieces between the critical points, each bracketed root polished by
// Newton steps kept inside the bracket (bisection where one would leave it).
int cubic_roots(const double b[4], double roots[3]) {
  if ((b[0] > 0 && b[1] > 0 && b[2] > 0 && b[3] > 0) || (b[0] < 0 && b[1] < 0 && b[2] < 0 && b[3] < 0)) return 0;
  const double c0 = b[0], c1 = 3 * (b[1] - b[0]), c2 = 3 * (b[0] - 2 * b[1] + b[2]), c3 = b[3] - 3 * b[2] + 3 * b[1] - b[0];
  auto p = [&](double t) { return c0 + t * (c1 + t * (c2 + t * c3)); };
  auto dp = [&](double t) { return c1 + t * (2 * c2 + t * 3 * c3); };
  double cuts[4] = {0.0, 1.0, 1.0, 1.0};
  int n = 1;
  // The critical points: roots of 3 c3 t^2 + 2 c2 t + c1 inside (0, 1).
  const double qa = 3 * c3, qb = 2 * c2, disc = qb * qb - 4 * qa * c1;
  if (qa != 0.0 && disc > 0.0) {
    const double r = std::sqrt(disc), q = -0.5 * (qb + std::copysign(r, qb));
    double t1 = q / qa, t2 = q != 0.0 ? c1 / q : t1;
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > 0.0 && t1 < 1.0) cuts[n++] = t1;
    if (t2 > 0.0 && t2 < 1.0) cuts[n++] = t2;
  } else if (qa == 0.0 && qb != 0.0) {
    const double t1 = -c1 / qb;
    if (t1 > 0.0 && t1 < 1.0) cuts[n++] = t1;
  }
  cuts[n] = 1.0;
  int found = 0;
  for (int k = 0; k < n; ++k) {
    double lo = cuts[k], hi = cuts[k + 1], plo = p(lo), phi = p(hi);
    if (plo == 0.0) {
      if (found == 0 || roots[found - 1] != lo) roots[found++] = lo;
      continue;
    }
    if (k + 1 == n && phi == 0.0) {
      roots[found++] = hi;
      continue;
    }
    if ((plo > 0) == (phi > 0)) continue;
    // Newton from the chord's root (regula falsi): the boundary curves are nearly straight, so it
    // starts close and converges in a few steps; the bracket's middle if it rounds onto an end.
    double t = lo + (hi - lo) * (plo / (plo - phi));
    if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
    for (int it = 0; it < 60 && hi - lo > 1e-16; ++it) {
      const double pt = p(t);
      if (pt == 0.0) break;
      if ((pt > 0) == (plo > 0)) lo = t, plo = pt;
      else hi = t;
      const double d = dp(t), next = d != 0.0 ? t - pt / d : 0.5 * (lo + hi);
      const double step = std::abs(next - t);
      t = next > lo && next < hi ? next : 0.5 * (lo + hi);
      if (step < 1e-16) break;
    }
    roots[found++] = t;
  }
  return found;
}

}  // namespace

bool SectionSolver::exit_point(const SurfacePoint& at, const SectionPlane& plane, SurfacePoint& exit,
                               Vec3& position) const {
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    const int i = k, j = (k + 1) % 3, o = (k + 2) % 3;
    if (at.bary[o] == 0.0) continue;  // `at` lies on this edge: the step starts from it
    // On the edge from corner i to corner j the patch is the cubic Bezier curve of the boundary
    // (§3.2), so (S - x) . b is a cubic whose Bernstein coefficients are its control points'.
    const std::array<Vec3, 4> q = surface_.edge_curve(at.face, k);
    double bern[4];
    for (int m = 0; m < 4; ++m) bern[m] = dot(q[m] - plane.x, plane.b) - plane.offset;
    double roots[3];
    const int n = cubic_roots(bern, roots);
    for (int r = 0; r < n; ++r) {
      const double t = roots[r], s = 1.0 - t;
      const Vec3 p = (s * s * s) * q[0] + (3 * s * s * t) * q[1] + (3 * s * t * t) * q[2] + (t * t * t) * q[3];
      Bary l{0.0, 0.0, 0.0};
      l[i] = s;
      l[j] = t;
      const double d = norm2(p - plane.x);
      if (!(dot(p - plane.x, plane.t) > 0.0) || !(d < best)) continue;
      best = d;
      exit = SurfacePoint{at.face, l};
      position = p;
    }
  }
  if (!(best < std::numeric_limits<double>::infinity())) return false;
  for (int k = 0; k < 3; ++k)
    if (exit.bary[k] > 1.0 - tuning_.vertex) return false;
  return true;
}

std::optional<double> SectionSolver::fan_sign(Vertex v, Face a, Face b) const {
  if (a == b) return 1.0;
  std::optional<bool> flipped_a, flipped_b;
  for (const Dart d : mesh_.faces_around(v)) {
    const Face f = mesh_.face(d.h);
    if (f == a && !flipped_a) flipped_a = d.flipped;
    if (f == b && !flipped_b) flipped_b = d.flipped;
  }
  if (!flipped_a || !flipped_b) return std::nullopt;
  return *flipped_a == *flipped_b ? 1.0 : -1.0;
}

bool SectionSolver::plausible_turn(const std::vector<SurfacePoint>& crossings, const Vec3& n, const Vec3& n_end) const {
  const std::optional<double> sign = twist_sign(crossings);
  return !sign || *sign * dot(n, n_end) >= tuning_.normal_turn_cos;
}

void SectionSolver::onto_plane_along_edge(SurfacePoint& at, const SectionPlane& plane) const {
  int zero = -1;
  for (int k = 0; k < 3; ++k)
    if (at.bary[k] <= 0.0) zero = k;
  if (zero < 0) return;
  const int i0 = (zero + 1) % 3, i1 = (zero + 2) % 3;
  if (at.bary[i0] <= 0.0 || at.bary[i1] <= 0.0) return;  // at a vertex: nothing to slide
  const Bary along = corner_to_corner(i0, i1);
  double t = at.bary[i1];
  for (int it = 0; it < tuning_.slide_iterations; ++it) {
    Bary l{0.0, 0.0, 0.0};
    l[i0] = 1 - t;
    l[i1] = t;
    const SurfaceSample s = surface_.eval(at.face, l);
    const double f = dot(s.position - plane.x, plane.b) - plane.offset, df = dot(chart_vector(s, along), plane.b);
    if (!(std::abs(df) > 0.0)) break;
    const double next = std::clamp(t - f / df, 0.0, 1.0);
    if (std::abs(next - t) < tuning_.slide_tolerance) break;
    t = next;
  }
  at.bary = {0.0, 0.0, 0.0};
  at.bary[i0] = 1 - t;
  at.bary[i1] = t;
}

bool SectionSolver::enter_fan(Vertex v, const Vec3& w, SurfacePoint& at) const {
  double best_score = -1e300;
  SurfacePoint best;
  for (const Dart d : mesh_.faces_around(v)) {
    const Face g = mesh_.face(d.h);
    const int c = mesh_.corner_index(d.h);
    Bary corner{0.0, 0.0, 0.0};
    corner[c] = 1.0;
    const SurfaceSample s = surface_.eval(g, corner);
    // The wedge's edge directions at the corner, toward the face's two other corners;
    // w = alpha e1 + beta e2 in the tangent plane.
    const Vec3 e1 = chart_vector(s, corner_to_corner(c, (c + 1) % 3)), e2 = chart_vector(s, corner_to_corner(c, (c + 2) % 3));
    const Gram2 gram(e1, e2);
    if (!gram.invertible()) continue;
    const auto [alpha, beta] = gram.solve(dot(e1, w), dot(e2, w));
    const double score = std::min(alpha, beta) / std::max(std::abs(alpha) + std::abs(beta), 1e-300);
    if (score > best_score) {
      best_score = score;
      best = SurfacePoint{g, corner};
    }
  }
  if (!best.face.valid()) return false;
  // A direction outside every wedge leaves the mesh there (a boundary vertex); inside, numerical
  // gaps between wedges are closed by taking the best-fitting face.
  if (best_score < -tuning_.wedge && mesh_.is_boundary(v)) return false;
  at = best;
  return true;
}

bool SectionSolver::advance(SurfacePoint& at, const Bary& target, std::vector<SurfacePoint>* crossings) const {
  if (min_coordinate(target) >= -tuning_.inside) {
    at.bary = clamp_to_face(target);
    return true;
  }
  // First exit along the segment at.bary -> target.
  double t_exit = 1.0;
  int k_exit = -1;
  for (int k = 0; k < 3; ++k) {
    if (target[k] >= -tuning_.inside) continue;
    const double tk = at.bary[k] <= 0.0 ? 0.0 : at.bary[k] / (at.bary[k] - target[k]);
    if (tk < t_exit || k_exit < 0) t_exit = tk, k_exit = k;
  }
  Bary q;
  for (int k = 0; k < 3; ++k) q[k] = at.bary[k] + t_exit * (target[k] - at.bary[k]);
  q = clamp_to_face(q, k_exit);
  const Face f = at.face;
  // Through a vertex?
  for (int c = 0; c < 3; ++c) {
    if (q[(c + 1) % 3] > tuning_.vertex || q[(c + 2) % 3] > tuning_.vertex) continue;
    // q is at corner c (its other two coordinates are ~0): the fan face is chosen by the 3D
    // direction of travel there (the patch is evaluated only for this, not at an edge crossing).
    const Vec3 w = chart_vector(surface_.eval(f, q), {target[0] - q[0], target[1] - q[1], target[2] - q[2]});
    SurfacePoint next;
    at = SurfacePoint{f, {0.0, 0.0, 0.0}};
    at.bary[c] = 1.0;
    if (!enter_fan(mesh_.corners(f)[c], w, next)) return false;
    if (crossings) crossings->push_back(at);
    at = next;
    return true;
  }
  // Through the edge opposite corner k_exit.
  const Halfedge h = mesh_.opposite_halfedge(f, k_exit);
  at.bary = q;
  if (mesh_.is_exterior(HalfedgeMesh::twin(h))) return false;
  if (crossings) crossings->push_back(at);
  at = map_across_edge(mesh_, h, at);
  return true;
}

double SectionSolver::walk(SurfacePoint& at, SurfaceSample& s, Vec3& w, double length,
                           std::vector<SurfacePoint>* crossings, bool& left) const {
  left = false;
  double walked = 0.0;
  int cuts = 0;
  for (int hop = 0; hop < tuning_.walk_hops && walked < length; ++hop) {
    turn_into_wedge(at, s, w);
    const double remaining = length - walked;
    const Bary d = walk_displacement(at, s, w, remaining);
    const Vec3 before = s.position;
    const Face from = at.face;
    const SurfacePoint start = at;
    const std::size_t recorded = crossings ? crossings->size() : 0;
    // The hop along the chart's straight line, cut to `fraction` of d: it moves `at` (within the
    // face, or to the first edge or vertex and across) and returns its chord on M-hat.
    bool stays = false;
    auto hop_by = [&](double fraction) {
      at = start;
      if (crossings) crossings->resize(recorded);
      const Bary target{at.bary[0] + fraction * d[0], at.bary[1] + fraction * d[1], at.bary[2] + fraction * d[2]};
      stays = min_coordinate(target) >= -tuning_.inside;
      left = !advance(at, target, crossings);
      return norm(surface_.position(at.face, at.bary) - before);
    };
    const double chord = hop_by(1.0);
    // The chart is linear only to first order: near a fold of the patch (a near-singular chart)
    // its straight line runs far longer on M-hat than asked, 13 times in a fuzz input, and the
    // path jumps there and back. Such a hop is cut, by bisection on its fraction, to a chord of
    // at most the length left, and the walk goes on from where it stops.
    // A walk makes at most walk_cuts such cuts, each leaving at most a third of what was left; where
    // the bisection finds no chord of that window (the chord leaps within its last fraction), the
    // walk takes the shorter hop and ends, short, rather than crawl on at a bounded but high cost.
    // (Only where the overshoot is above round-off: a walk of a length near round-off, the
    // first guess of a section that short, has chords of round-off, and cutting those took a
    // path 5e-9 D off M-hat in a fuzz input, surface_off_walk_cut_at_round_off.bin.)
    bool cut = false, last = false;
    if (chord > tuning_.walk_overshoot * remaining + tuning_.plane_residual * (norm(before) + length)) {
      double lo = 0.0, hi = 1.0, c = 0.0;
      for (int it = 0; it < tuning_.walk_cut_iterations; ++it) {
        const double mid = 0.5 * (lo + hi);
        const double m = hop_by(mid);
        if (m > remaining) {
          hi = mid;
        } else {
          lo = mid, c = m;
          if (m >= remaining / tuning_.walk_overshoot) break;
        }
      }
      if (!(lo > 0.0)) break;  // no cut of the hop stays within the length: the walk ends here
      hop_by(lo);
      cut = true;
      last = ++cuts >= tuning_.walk_cuts || c < remaining / tuning_.walk_overshoot;
    }
    const SurfaceSample next = surface_.eval(at);
    walked += norm(next.position - before);
    const Vec3 carried = carry(w, at, next, from);
    if (is_finite(carried) && norm(carried) > 0.0) w = normalize(carried);
    s = next;
    if (left || last || (stays && !cut)) break;
  }
  return std::min(walked, length);
}

void SectionSolver::turn_into_wedge(const SurfacePoint& at, const SurfaceSample& s, Vec3& w) const {
  for (int c = 0; c < 3; ++c) {
    if (!(at.bary[c] == 1.0)) continue;
    const Vec3 e1 = chart_vector(s, corner_to_corner(c, (c + 1) % 3)), e2 = chart_vector(s, corner_to_corner(c, (c + 2) % 3));
    const Bary in = chart_displacement(s, w);  // w = in[c + 1] e1 + in[c + 2] e2
    if (in[(c + 1) % 3] >= 0.0 && in[(c + 2) % 3] >= 0.0) break;
    const Vec3 inside = normalize(std::max(in[(c + 1) % 3], 0.0) * e1 + std::max(in[(c + 2) % 3], 0.0) * e2);
    w = norm(inside) > 0.0 ? inside : normalize(normalize(e1) + normalize(e2));
  }
}

Bary SectionSolver::walk_displacement(const SurfacePoint& at, const SurfaceSample& s, const Vec3& w, double length) const {
  const Bary d = chart_displacement(s, length * w);
  if (!(d[1] == 0.0 && d[2] == 0.0)) return d;
  const auto& c = mesh_.corners(at.face);
  SurfaceSample flat = s;
  flat.du = mesh_.position(c[1]) - mesh_.position(c[0]);
  flat.dv = mesh_.position(c[2]) - mesh_.position(c[0]);
  return chart_displacement(flat, length * normalize(tangential_part(w, mesh_.face_normal(at.face))));
}

Vec3 SectionSolver::carry(const Vec3& w, const SurfacePoint& at, const SurfaceSample& next, Face from) const {
  int zeros = 0, k = 0;
  for (int i = 0; i < 3; ++i)
    if (at.bary[i] <= 0.0) ++zeros, k = i;
  if (at.face == from || zeros != 1) return tangential_part(w, next.normal);
  // Across the edge opposite corner k: unfold about the edge curve.
  const Vec3 e = normalize(chart_vector(next, corner_to_corner((k + 1) % 3, (k + 2) % 3)));
  Vec3 m = normalize(cross(next.normal, e));
  if (chart_displacement(next, m)[k] < 0.0) m = -m;  // into the new face
  const double a = std::clamp(dot(w, e), -1.0, 1.0);
  return a * e + std::sqrt(1.0 - a * a) * m;
}

}  // namespace geotrace::png1
