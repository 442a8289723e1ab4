#include "step_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace geotrace::png1 {

// The stage points an integrator asks for during one attempt: the start, the solved end, and
// points in between by section (or, for the midpoint of a step within one face, the chart
// Hermite point).
class StepSolver::Samples final : public StageSamples {
 public:
  Samples(const StepSolver& solver, const StepStart& from, const SectionPlane& plane, const Vec3& bend, double delta,
          const SurfacePoint& end, const Png1Surface::ShapeSample& end_shape, bool branch_check)
      : solver_(solver), from_(from), plane_(plane), bend_(bend), delta_(delta), end_(end), end_shape_(end_shape),
        branch_check_(branch_check) {}

  const Png1Surface::ShapeSample& start() const override { return from_.shape; }
  const Png1Surface::ShapeSample& end() const override { return end_shape_; }
  std::optional<Png1Surface::ShapeSample> at(double fraction) const override {
    const SectionSolver& sections = solver_.sections_;
    SurfacePoint point;
    bool found = fraction == 0.5 && sections.midpoint_in_face(from_.at, from_.shape.sample, plane_.t, end_,
                                                              end_shape_.sample, plane_.b, delta_, point, plane_.offset);
    if (!found) {
      point = from_.at;
      const double chord = section_chord(fraction * delta_, norm2(bend_), solver_.tuning_.chord_shortening);
      SectionPlane plane = plane_;  // an automatic step's shift grows as the cube of the arc length
      if (plane.offset != 0.0) plane.offset *= fraction * fraction * fraction;
      found = sections.section(point, from_.shape.sample, plane, bend_, chord, nullptr, branch_check_) == Status::ok;
    }
    if (!found) return std::nullopt;
    return solver_.surface_.shape(point.face, point.bary);
  }

 private:
  const StepSolver& solver_;
  const StepStart& from_;
  const SectionPlane& plane_;
  const Vec3& bend_;
  double delta_;
  const SurfacePoint& end_;
  const Png1Surface::ShapeSample& end_shape_;
  bool branch_check_;
};

StepResult StepSolver::step(const StepStart& from, double delta) {
  const Vec3 n = from.shape.sample.normal;
  const SectionPlane plane{from.shape.sample.position, from.tangent, cross(from.tangent, n)};
  const Vec3 bend = tangent_rate(from.shape, from.tangent);  // the curvature vector k_n N, RK4's first stage
  bool straight = false;
  if (options_.adaptive) delta = adapt(from, plane, bend, delta, straight);
  // Halving: delta, delta / 2, ... with the branch check, then once more at the shortest length
  // without it (a genuine bend that tight turns the chord away from the prediction).
  const double full_length = delta;
  StepResult result;
  for (int tries = 0; tries <= tuning_.halvings + 1; ++tries) {
    const bool branch_check = tries <= tuning_.halvings;
    if (attempt(from, plane, bend, delta, straight, branch_check, result) != Status::failed) return result;
    if (tries < tuning_.halvings) delta *= 0.5;
  }
  return fallback_walk(from, full_length);
}


StepResult StepSolver::step_automatic(const StepStart& from, double wanted) {
  const Vec3 n = from.shape.sample.normal;
  const SectionPlane plane{from.shape.sample.position, from.tangent, cross(from.tangent, n)};
  const Vec3 bend = tangent_rate(from.shape, from.tangent);
  // The geodesic leaves the plane of the normal section as y(s) = lift s^3 along b (§4.6):
  // lift = k_n (dN(T) . b) / 6, both from the start's shape operator.
  const double lift = dot(bend, n) * dot(from.shape.normal_derivative(from.tangent), plane.b) / 6.0;
  // Near a corner, where the patch is only C1 and its curvature grows without bound, the
  // prediction is not to be trusted: a shift above lift_fraction of the step is not made. Nor is
  // one far below the tolerance, which buys nothing (a path along an edge of the sphere has a
  // shift of round-off, which pulls its sections off the edge curve they follow).
  const double negligible = tuning_.lift_negligible * options_.tolerance.length(mean_edge_);
  auto shifted = [&](double arc) {
    SectionPlane p = plane;
    const double offset = lift * arc * arc * arc;
    if (std::abs(offset) <= tuning_.lift_fraction * arc && std::abs(offset) > negligible) p.offset = offset;
    return p;
  };
  // The event: where the (shifted) plane leaves the face. A step that would pass it ends there
  // instead, so that every step's stages lie on one patch, where M-hat is smooth (§4.6).
  SurfacePoint exit;
  Vec3 exit_position;
  double exit_arc = std::numeric_limits<double>::infinity();
  if (sections_.exit_point(from.at, plane, exit, exit_position)) {
    exit_arc = section_arc(norm(exit_position - plane.x), norm2(bend), tuning_.chord_shortening);
    // Once more in the plane shifted for that length (its shift changes the exit at fourth order).
    // Every edge is searched again: near a corner the shifted plane may leave by another edge
    // first (searching the unshifted exit's edge first doubled the torus's end error at 1e-7 h in
    // bench_paper, 1.45e-6 -> 2.71e-6).
    const SectionPlane exit_plane = shifted(exit_arc);
    if (exit_plane.offset != 0.0 && sections_.exit_point(from.at, exit_plane, exit, exit_position))
      exit_arc = section_arc(norm(exit_position - plane.x), norm2(bend), tuning_.chord_shortening);
  }
  // An exit within round-off of the start (a step that ended just short of the edge) is still an
  // event, however short: crossing an edge from on it sends Newton's iterates to and fro across it.
  double delta = wanted;
  StepResult result;
  for (int tries = 0; tries < tuning_.automatic_tries; ++tries) {
    const bool event = exit_arc <= delta;
    const double length = event ? exit_arc : delta;  // this attempt's arc length
    const SectionPlane step_plane = shifted(length);
    const Status status = event ? attempt_event(from, step_plane, bend, exit, length, result)
                                : attempt(from, step_plane, bend, length, false, true, result);
    if (status == Status::boundary) return result;
    if (status == Status::ok) bound_section_error(step_plane, length, result);
    if (status == Status::ok && result.accepted) {
      // After an event the next step may be as long as this one was meant to be.
      if (event) result.proposed_length = std::max(result.proposed_length, wanted);
      return result;
    }
    // Rejected: retry at the controller's (shorter) length; failed checks: halve, like fixed steps.
    delta = status == Status::ok ? result.proposed_length : 0.5 * length;
  }
  return fallback_walk(from, wanted);
}

void StepSolver::bound_section_error(const SectionPlane& plane, double delta, StepResult& out) const {
  // The step's end lies in the plane shifted by the predicted y(delta) = lift delta^3 (§4.6). The
  // geodesic's own shift is the integral of T . b, whose end value T' carries: (delta / 3) T' . b
  // to the same order. Their difference is the prediction's error, O(delta^4).
  const double section_error = std::abs((delta / 3.0) * dot(out.tangent, plane.b) - plane.offset);
  if (!(section_error > out.error)) return;
  const double tolerance = options_.tolerance.length(mean_edge_);
  out.error = section_error;
  out.accepted = !(section_error > tolerance);
  // This error is O(delta^4): its own controller exponent (no root where the step grows by the most).
  const double growth = tuning_.automatic_growth, safety = tuning_.automatic_safety;
  if (!(section_error * growth * growth * growth * growth > tolerance * safety * safety * safety * safety)) return;
  const double ratio = safety * std::sqrt(std::sqrt(tolerance / section_error));
  out.proposed_length = std::min(out.proposed_length, delta * std::max(ratio, tuning_.automatic_shrink));
}

SurfacePoint StepSolver::start_face(const SurfacePoint& at, const Vec3& direction) const {
  for (int c = 0; c < 3; ++c) {
    if (at.bary[c] != 1.0) continue;
    const Vec3 w = tangential_part(direction, surface_.eval(at).normal);
    SurfacePoint fan;
    if (sections_.enter_fan(sections_.mesh().corners(at.face)[c], w, fan)) return fan;
  }
  return at;
}

StepSolver::Status StepSolver::attempt_event(const StepStart& from, const SectionPlane& plane, const Vec3& bend,
                                             const SurfacePoint& exit, double delta, StepResult& out) {
  crossings_.clear();
  out.end = exit;
  int edge_corner = 0;  // the corner opposite the exit's edge
  for (int k = 0; k < 3; ++k)
    if (exit.bary[k] == 0.0) edge_corner = k;
  const Halfedge h = sections_.mesh().opposite_halfedge(exit.face, edge_corner);
  if (sections_.mesh().is_exterior(HalfedgeMesh::twin(h))) {
    const Status status = integrate(from, plane, bend, delta, false, true, out);
    if (status != Status::ok || !out.accepted) return status;
    out.kind = StepResult::Kind::boundary;
    return Status::boundary;
  }
  // The end and the same point in the face across the edge, where the next step starts: both
  // shape samples in one evaluation (Png1Surface::shape_pair).
  out.across = map_across_edge(sections_.mesh(), h, exit);
  out.across_twisted = sections_.mesh().twisted(HalfedgeMesh::edge(h));
  surface_.shape_pair(out.end.face, out.end.bary, out.across.face, out.across.bary, out.end_shape, out.across_shape);
  const Status status = integrate_from_end(from, plane, bend, delta, false, true, out);
  if (status != Status::ok || !out.accepted) return status;
  out.event = true;
  // The tangent planes agree across the edge (G1) up to round-off, and differ at a crease.
  out.across_tangent = normalize(tangential_part(out.tangent, out.across_shape.sample.normal));
  if (!is_finite(out.across_tangent) || norm2(out.across_tangent) == 0.0) return Status::failed;
  return Status::ok;
}

double StepSolver::adapt(const StepStart& from, const SectionPlane& plane, const Vec3& bend, double delta,
                         bool& straight) const {
  // The paper leaves |dN| undefined; tol is a length, so we read |dN| as delta |N(s + delta) - N(s)|,
  // the distance by which the surface bends away from the tangent over the step (~ k delta^2).
  // (Read as the bare normal change it would shrink every step on a unit sphere to ~h/70.)
  SurfacePoint trial = from.at;
  if (sections_.section(trial, from.shape.sample, plane, bend, delta, nullptr) != Status::ok) return delta;
  const Vec3 n = from.shape.sample.normal, n1 = surface_.eval(trial).normal;
  const double dn = delta * std::min(norm(n1 - n), norm(n1 + n));  // normals may flip across a twist
  const double tol = mean_edge_ * tuning_.adaptive_tolerance;
  if (dn < tol) {
    straight = true;
    return delta;
  }
  return std::max(delta * tuning_.adaptive_shrink, tuning_.adaptive_safety * delta * tol / dn);
}

StepSolver::Status StepSolver::attempt(const StepStart& from, const SectionPlane& plane, const Vec3& bend, double delta,
                                       bool straight, bool branch_check, StepResult& out) {
  crossings_.clear();
  out.end = from.at;
  const double chord = section_chord(delta, norm2(bend), tuning_.chord_shortening);
  Status status = sections_.section(out.end, from.shape.sample, plane, bend, chord, &crossings_, branch_check);
  // A boundary point beyond the chord delta is not where the plane leaves the mesh (its curve
  // passes chord delta first): the iteration went astray, retry like a failure.
  if (status == Status::boundary && norm(surface_.position(out.end.face, out.end.bary) - plane.x) > delta)
    status = Status::failed;
  if (status == Status::boundary) {
    out.kind = StepResult::Kind::boundary;
    out.length = delta;
    return status;
  }
  if (status != Status::ok) return status;
  return integrate(from, plane, bend, delta, straight, branch_check, out);
}

StepSolver::Status StepSolver::integrate(const StepStart& from, const SectionPlane& plane, const Vec3& bend,
                                         double delta, bool straight, bool branch_check, StepResult& out) {
  out.end_shape = surface_.shape(out.end.face, out.end.bary);
  return integrate_from_end(from, plane, bend, delta, straight, branch_check, out);
}

StepSolver::Status StepSolver::integrate_from_end(const StepStart& from, const SectionPlane& plane, const Vec3& bend,
                                                  double delta, bool straight, bool branch_check, StepResult& out) {
  out.accepted = true;
  out.error = 0.0;
  out.event = false;
  if (!sections_.plausible_turn(crossings_, from.shape.sample.normal, out.end_shape.sample.normal)) return Status::failed;
  // The adaptive rule's straight step keeps the tangent (and needs no stage point).
  Vec3 t_next = from.tangent;
  double proposed = 0.0;
  if (!straight) {
    const Samples samples(*this, from, plane, bend, delta, out.end, out.end_shape, branch_check);
    const std::optional<TangentEstimate> estimate = integrator_.integrate(samples, from.tangent, bend, delta);
    if (!estimate) return Status::failed;
    t_next = estimate->tangent;
    proposed = estimate->proposed_length;
    out.accepted = estimate->accepted;
    out.error = estimate->error;
  }
  if (!transport(t_next, plane, out)) return Status::failed;
  out.kind = StepResult::Kind::ok;
  out.length = delta;
  out.proposed_length = proposed;
  return Status::ok;
}

bool StepSolver::transport(const Vec3& t_next, const SectionPlane& plane, StepResult& out) const {
  const SurfaceSample& end = out.end_shape.sample;
  out.tangent = normalize(tangential_part(t_next, end.normal));
  if (!is_finite(out.tangent) || norm2(out.tangent) == 0.0) return false;
  Vec3 along = cross(plane.b, end.normal);
  if (dot(along, end.position - plane.x) < 0.0) along = -along;
  return !(dot(out.tangent, normalize(along)) < tuning_.tangent_turn_cos);
}

StepResult StepSolver::fallback_walk(const StepStart& from, double length) {
  StepResult r;
  r.walked = true;
  crossings_.clear();
  r.end = from.at;
  SurfaceSample s = from.shape.sample;
  Vec3 w = from.tangent;
  bool left = false;
  r.length = sections_.walk(r.end, s, w, length, &crossings_, left);
  drop_detours(crossings_, 0, r.end.face);
  if (left) {
    r.kind = StepResult::Kind::boundary;
    return r;
  }
  r.kind = StepResult::Kind::degenerate;
  if (!(r.length > tuning_.walk_fraction * length)) {
    r.message = "no step of the surface at length " + std::to_string(length) + " from face " + std::to_string(from.at.face.idx());
    return r;
  }
  r.end_shape = surface_.shape(r.end.face, r.end.bary);
  r.tangent = normalize(tangential_part(w, r.end_shape.sample.normal));
  if (!is_finite(r.tangent) || norm2(r.tangent) == 0.0) {
    r.message = "the tangent vanished near face " + std::to_string(r.end.face.idx());
    return r;
  }
  r.kind = StepResult::Kind::ok;
  return r;
}

}  // namespace geotrace::png1
