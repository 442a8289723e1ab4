// The png1 tracer (docs/mathematics.md §4): steps on M-hat by the step solver, the tangent by
// the integrator, the path on M by the polyline builder. One tracer traces one path; its
// scratch buffers are reused from step to step.
#pragma once

#include "geotrace/engine/model.h"
#include "geotrace/engine/path.h"
#include "integrator.h"
#include "polyline.h"
#include "step_solver.h"
#include "tuning.h"

namespace geotrace::png1 {

class Tracer {
 public:
  Tracer(const Model& model, const TraceOptions& options, const Tuning& tuning = {})
      : model_(model), options_(options), tuning_(tuning),
        embedded_({options_.tolerance.length(model.mean_edge_length()), tuning_.automatic_safety, tuning_.automatic_growth,
                   tuning_.automatic_shrink}),
        solver_(model.mesh(), model.surface(), options_, tuning_, integrator(), model.mean_edge_length()),
        polyline_(model, options_, tuning_) {}

  // The parts hold references into the tracer.
  Tracer(const Tracer&) = delete;
  Tracer& operator=(const Tracer&) = delete;

  // The path of arc length `length` from `start` along `direction` (projected into the tangent
  // plane there; the caller has checked all three, trace_png1()).
  GeodesicPath run(const SurfacePoint& start, const Vec3& direction, double length);

 private:
  const Model& model_;
  TraceOptions options_;
  Tuning tuning_;
  bool automatic() const { return options_.control == StepControl::automatic; }
  const TangentIntegrator& integrator() const {
    return automatic() ? static_cast<const TangentIntegrator&>(embedded_) : rk4_;
  }

  Rk4Integrator rk4_;
  EmbeddedRk4Integrator embedded_;
  StepSolver solver_;
  PolylineBuilder polyline_;
};

}  // namespace geotrace::png1
