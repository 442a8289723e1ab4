// One step of the png1 tracer (docs/mathematics.md §4.2–§4.4): the adaptive rule, the sectional
// step with the tangent integrator and the checks of each attempt, the halving policy, and the
// fallback walk where no attempt passes.
#pragma once

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "geotrace/engine/path.h"
#include "integrator.h"
#include "section.h"
#include "tuning.h"

namespace geotrace::png1 {

// The tracer's state at a step point: the point of M-hat (a patch and its barycentrics), its
// shape sample and the unit tangent there.
struct StepStart {
  SurfacePoint at;
  Png1Surface::ShapeSample shape;
  Vec3 tangent;
};

struct StepResult {
  enum class Kind { ok, boundary, degenerate };
  Kind kind = Kind::ok;
  SurfacePoint end;                    // the M-hat point reached (boundary: on the boundary edge)
  Png1Surface::ShapeSample end_shape;  // its sample (ok)
  Vec3 tangent;                        // the transported unit tangent there (ok)
  double length = 0.0;                 // the arc length of the step (boundary: of the attempt that met it)
  bool walked = false;                 // taken as the fallback walk (GeodesicPath::fallback_steps)
  std::string message;                 // why (degenerate)
  double proposed_length = 0.0;        // the integrator's proposal for the next step (0: none)
  // Automatic steps (§4.6): false when the step's error estimate exceeds the tolerance (it is
  // then retried at proposed_length); `event` when the step ends where the plane leaves the start
  // face (ok: `end` on that edge, in the start face), the next one starting from `across` (the
  // same point in the face across the edge) with its sample `across_shape` and `across_tangent`.
  bool accepted = true;
  double error = 0.0;
  bool event = false;
  SurfacePoint across;
  Png1Surface::ShapeSample across_shape;
  Vec3 across_tangent;
  bool across_twisted = false;  // the edge to `across` is twisted: its patch normal is end's, negated
};

// The chord of a step of arc length `arc` along a normal section of squared curvature `bend2`:
// arc (1 - min(k_n^2 arc^2 / 24, shortening)), exact to O(arc^5) (a chord of `arc` would put
// every point a little ahead, k_n^2 arc^2 / 24 of the way, second order in the step).
inline double section_chord(double arc, double bend2, double shortening) {
  return arc * (1.0 - std::min(bend2 * arc * arc / 24.0, shortening));
}

// The arc length of a step whose chord is `chord` (section_chord inverted by two fixed-point
// iterations, exact to the same order).
inline double section_arc(double chord, double bend2, double shortening) {
  double arc = chord;
  for (int i = 0; i < 2; ++i) arc = chord / (1.0 - std::min(bend2 * arc * arc / 24.0, shortening));
  return arc;
}

class StepSolver {
 public:
  // `mean_edge` is the mesh's mean edge length h (the adaptive rule's tolerance is relative to it).
  StepSolver(const HalfedgeMesh& mesh, const Png1Surface& surface, const TraceOptions& options, const Tuning& tuning,
             const TangentIntegrator& integrator, double mean_edge)
      : sections_(mesh, surface, tuning), surface_(surface), options_(options), tuning_(tuning),
        integrator_(integrator), mean_edge_(mean_edge) {}

  // A step of arc length up to `delta` from `from` (shorter where the adaptive rule or the
  // halving policy shortens it).
  StepResult step(const StepStart& from, double delta);
  // An automatic step (§4.6, with the error-controlled integrator): `wanted` long, or shorter
  // where its error estimate asks for it, or up to the point where the plane leaves the start
  // face when that comes first. proposed_length is the next step's length.
  StepResult step_automatic(const StepStart& from, double wanted);
  // The edge and vertex crossings of the last step's walk on M-hat, a simple walk from its start
  // face to its end face (drop_detours), each labelled with the face it leaves.
  const std::vector<SurfacePoint>& crossings() const { return crossings_; }
  // +1 or -1: the sign that carries the patch normal n_from at the last step's start on
  // continuously to the patch normal n_to at its end, in face `end`. The parity of the twisted
  // edges and twisted fan passages its walk crossed (SectionSolver::twist_sign); where the
  // crossings do not tell (faces not of one fan at a vertex), the sign of n_from . n_to.
  double carried_sign(const Vec3& n_from, const Vec3& n_to, Face end) const {
    if (const std::optional<double> sign = sections_.twist_sign(crossings_, end)) return *sign;
    return dot(n_from, n_to) < 0.0 ? -1.0 : 1.0;
  }
  // An automatic path's start: at a vertex, the point of the fan face whose wedge holds
  // `direction` (so that the first step's event is that face's exit); elsewhere `at`.
  SurfacePoint start_face(const SurfacePoint& at, const Vec3& direction) const;

 private:
  class Samples;
  using Status = SectionSolver::Status;

  // The seed paper's adaptive step (§4.3): the step length to take; `straight` when the surface
  // bends away from the tangent by less than the tolerance over the step.
  double adapt(const StepStart& from, const SectionPlane& plane, const Vec3& bend, double delta, bool& straight) const;
  // One attempt at arc length delta: the section, its checks, the integrator and the transport.
  // ok and boundary fill `out`.
  Status attempt(const StepStart& from, const SectionPlane& plane, const Vec3& bend, double delta, bool straight,
                 bool branch_check, StepResult& out);
  // The rest of an attempt once out.end is found: the checks, the integrator and the transport.
  Status integrate(const StepStart& from, const SectionPlane& plane, const Vec3& bend, double delta, bool straight,
                   bool branch_check, StepResult& out);
  // integrate() once out.end_shape is known too.
  Status integrate_from_end(const StepStart& from, const SectionPlane& plane, const Vec3& bend, double delta,
                            bool straight, bool branch_check, StepResult& out);
  // Automatic steps: adds the distance of the step's end from the geodesic's (which leaves the
  // section's plane) to the integrator's error estimate, rejecting and shortening the step when
  // it exceeds the tolerance.
  void bound_section_error(const SectionPlane& plane, double delta, StepResult& out) const;
  // An automatic step's attempt that ends at `exit` (StepResult::event), arc length `delta`.
  Status attempt_event(const StepStart& from, const SectionPlane& plane, const Vec3& bend, const SurfacePoint& exit,
                       double delta, StepResult& out);
  // The tangent t_next at the end of an attempt, projected into the end's tangent plane into
  // out.tangent; false unless it is finite and within 60 degrees of the section's own tangent
  // there (b x N at the end, which a geodesic's tangent follows to O(delta)).
  bool transport(const Vec3& t_next, const SectionPlane& plane, StepResult& out) const;
  // No attempt passed (the plane meets no patch near x at the chord: a folded patch, a crease it
  // cannot cross, a bend far tighter than the step): the step as a walk along the tangent
  // instead, its tangent carried along the walk.
  StepResult fallback_walk(const StepStart& from, double length);

  SectionSolver sections_;
  const Png1Surface& surface_;
  const TraceOptions& options_;
  const Tuning& tuning_;
  const TangentIntegrator& integrator_;
  double mean_edge_;
  std::vector<SurfacePoint> crossings_;
};

}  // namespace geotrace::png1
