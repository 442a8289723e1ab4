#include "tracer.h"

#include <algorithm>
#include <cmath>

#include "path_builder.h"

namespace geotrace::png1 {

namespace {

// TraceOptions::max_steps's default guard: four times the steps the length needs, plus a margin.
std::size_t default_max_steps(double length, double delta) { return std::size_t(4 * std::ceil(length / delta)) + 1000; }

// Room for a point per step plus the edge crossings between (about one in three steps at h/16).
std::size_t expected_points(std::size_t max_steps, double length, double delta) {
  return std::min<std::size_t>(max_steps, std::size_t(1.5 * std::ceil(length / delta)) + 16);
}

// The unit vector of the plane normal to the unit normal n nearest to t, or where t is (nearly)
// along n (the boundary point's normal turned a right angle from the step's start: a fold), to
// `chord`, or else any unit vector of the plane. Projected twice: once leaves a residue along n
// of ~1e-16 |t|, which normalising a short tangential part would blow up.
Vec3 in_tangent_plane(const Vec3& t, const Vec3& n, const Vec3& chord) {
  for (const Vec3& v : {t, chord}) {
    const Vec3 p = tangential_part(tangential_part(v, n), n);
    if (is_finite(p) && norm(p) > 1e-6 * norm(v)) return normalize(p);
  }
  const Vec3 axis = std::abs(n.x) < 0.5 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  return normalize(cross(n, axis));
}

}  // namespace

GeodesicPath Tracer::run(const SurfacePoint& start, const Vec3& direction, double length) {
  const Png1Surface& surface = model_.surface();
  const double total = length;
  const double h = model_.mean_edge_length();
  const double delta0 = automatic() ? tuning_.automatic_first_step * h : options_.step.length(h);
  const double guard_step = automatic() ? tuning_.automatic_guard_step * h : delta0;
  const double max_step = tuning_.automatic_max_step * h;
  const std::size_t max_steps = options_.max_steps > 0 ? options_.max_steps : default_max_steps(total, guard_step);

  StepStart here;
  here.at = SurfacePoint{start.face, clamp_to_face(start.bary)};
  const SurfacePoint seed = here.at;
  if (automatic()) here.at = solver_.start_face(here.at, direction);
  here.shape = surface.shape(here.at.face, here.at.bary);
  // The seed's own face where the fan face the direction enters has it along its normal: a
  // folded corner takes its face's normal in that face only, so the direction trace() checked
  // against the seed face's normal can be the neighbour's normal at the vertex.
  if (here.at.face != seed.face &&
      !(norm(tangential_part_accurate(direction, here.shape.sample.normal)) > tuning_.start_tangent * norm(direction))) {
    here.at = seed;
    here.shape = surface.shape(here.at.face, here.at.bary);
  }
  here.tangent = normalize(tangential_part_accurate(direction, here.shape.sample.normal));
  // The end normal is side * here's patch normal: carried continuously from the start, it flips
  // against the patches' normals across every twisted edge (docs/mathematics.md §4.7). Without
  // twisted edges every face's winding agrees with its neighbours' and side stays 1. The start
  // frame's normal is on the side of the start face's winding: an automatic path from a vertex
  // starts in the fan face its direction enters, whose winding may run the other way.
  const bool twisted = model_.mesh().twisted_edge_count() > 0;
  double side = 1.0;
  if (twisted && here.at.face != seed.face && dot(surface.eval(seed).normal, here.shape.sample.normal) < 0.0) side = -1.0;
  PathBuilder path(model_.mesh(), surface,
                   expected_points(max_steps, total, automatic() ? tuning_.automatic_points_step * h : delta0),
                   options_.tangents);
  path.set_start(here.tangent, side * here.shape.sample.normal);
  path.add_step_point(here.at, surface.position(here.at.face, here.at.bary), here.tangent);
  const auto finish = [&](Termination why, double s, std::string message = {}) {
    return path.finish(why, s, here.at, here.tangent, side * here.shape.sample.normal, std::move(message));
  };
  SurfacePoint foot = here.at;  // the last point on M
  double s = 0.0, wanted = delta0;
  while (true) {
    if (path.steps() >= max_steps) return finish(Termination::max_steps, s);
    const double remaining = total - s;
    if (remaining <= tuning_.length_tolerance * total) return finish(Termination::length, s);
    const StepResult step = automatic() ? solver_.step_automatic(here, std::min(wanted, remaining))
                                        : solver_.step(here, std::min(wanted, remaining));
    if (step.walked) path.count_fallback();
    if (step.kind == StepResult::Kind::degenerate) return finish(Termination::degenerate, s, step.message);
    const WalkedStep walked{solver_.crossings(), step.end.face, here.tangent, step.length};
    if (step.kind == StepResult::Kind::boundary) {
      const Vec3 xb = surface.position(step.end.face, step.end.bary);
      // A fixed step's section is the normal section of its start, which leaves the geodesic by
      // O(delta^3): a long one can meet a boundary loop that the geodesic passes by (teapot.obj,
      // docs/mathematics.md §4.5). So the boundary is approached in steps of half the distance
      // to it, each from its own tangent, and the path ends there only once a step no longer
      // than the shortest halving (delta / 2^halvings) still meets it.
      const double reach = norm(xb - here.shape.sample.position);
      if (!automatic() && !step.walked && reach > std::ldexp(delta0, -tuning_.halvings)) {
        wanted = 0.5 * reach;
        continue;
      }
      // The last point is the M-hat boundary point's parametric twin: exactly on the boundary edge.
      // Its tangent: the step's start tangent in the tangent plane there (first order in the step).
      const Vec3 normal = surface.eval(step.end).normal;
      const Vec3 end_tangent = in_tangent_plane(here.tangent, normal, xb - here.shape.sample.position);
      const double end_side = twisted ? side * solver_.carried_sign(here.shape.sample.normal, normal, step.end.face) : 1.0;
      path.add_leg(polyline_.connect(foot, step.end, walked), xb, here.tangent, end_tangent);
      // The arc to the boundary point: the chord, which a sectional step bounds by its length. A
      // walk's last hop can overshoot its length on M-hat (its hops are aimed in the chart), so
      // a walked step counts at most the length it was asked for.
      const double arc = step.walked ? std::min(reach, step.length) : reach;
      return path.finish(Termination::boundary, s + arc, step.end, end_tangent, end_side * normal);
    }
    const SurfacePoint next_foot = polyline_.project(step.end, step.end_shape.sample.position, step.end_shape.sample.normal,
                                                     step.event ? step.across.face : Face{});
    if (twisted) {
      side *= solver_.carried_sign(here.shape.sample.normal, step.end_shape.sample.normal, step.end.face);
      if (step.event && step.across_twisted) side = -side;
    }
    const Vec3& next_tangent = step.event ? step.across_tangent : step.tangent;
    path.add_leg(polyline_.connect(foot, next_foot, walked), step.end_shape.sample.position, here.tangent, next_tangent);
    foot = next_foot;
    s += step.length;
    path.count_step();
    here = step.event ? StepStart{step.across, step.across_shape, step.across_tangent}
                      : StepStart{step.end, step.end_shape, step.tangent};
    // A walk (and a fixed step) proposes nothing: the first step's length again. Automatic steps
    // are at most max_step.
    wanted = step.proposed_length > 0.0 ? (automatic() ? std::min(step.proposed_length, max_step) : step.proposed_length)
                                        : delta0;
  }
}

}  // namespace geotrace::png1
