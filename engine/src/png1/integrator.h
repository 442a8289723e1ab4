// The tangent integrator of the png1 tracer: the new tangent T' at the end of a step from the
// tangent ODE dT/ds = -((dN/ds).T) N sampled along the step (docs/mathematics.md §4.1, §4.2(ii)).
// The step solver finds the step's end and checks and transports T' (§4.2(iii), §4.4); the
// integrator only asks for the samples it needs and returns T'. Classical RK4 serves fixed steps;
// the automatic step (§4.6) uses the same four stages plus the end's rate at T' (which the next
// step needs anyway), an embedded third-order pair, to estimate the step's error, reject a step
// that is too long and propose the next step's length.
#pragma once

#include <cmath>
#include <optional>

#include "geotrace/mesh/vec3.h"
#include "geotrace/surface/png1.h"

namespace geotrace::png1 {

// The right-hand side of the tangent ODE at a stage point: -(dN(V^).V^) N, with V^ the stage
// tangent v projected into the point's tangent plane and normalised. At the step's start with
// v = T it is also the normal section's curvature vector k_n N, which the sectional step needs.
inline Vec3 tangent_rate(const Png1Surface::ShapeSample& shape, const Vec3& v) {
  const Vec3 n = shape.sample.normal;
  const Vec3 tp = normalize(tangential_part(v, n));
  return -dot(shape.normal_derivative(tp), tp) * n;
}

// The samples of M-hat along one attempted step that an integrator may ask for: points of the
// step's normal section, by the fraction of the step's arc length (0 the start, 1 the end).
class StageSamples {
 public:
  virtual const Png1Surface::ShapeSample& start() const = 0;
  virtual const Png1Surface::ShapeSample& end() const = 0;
  // The sample at arc length fraction * delta along the section, 0 < fraction < 1, or nothing
  // when no such point is found (the attempt then fails and the step solver halves the step).
  // The midpoint of a step that stays in one face is the chart Hermite point, written for
  // fraction 1/2 only (§4.2(ii)); every other point is the section at chord c(fraction * delta).
  virtual std::optional<Png1Surface::ShapeSample> at(double fraction) const = 0;

 protected:
  ~StageSamples() = default;
};

struct TangentEstimate {
  Vec3 tangent;          // T' at the end of the step, before its transport into the end's tangent plane
  double error = 0.0;    // an estimate of the local error of T' (0: the integrator makes none)
  bool accepted = true;  // false: the step is too long for the integrator's tolerance; it is tried shorter
  // The length the integrator proposes for the next step (0: none, the tracer's own step).
  double proposed_length = 0.0;
};

class TangentIntegrator {
 public:
  virtual ~TangentIntegrator() = default;
  // T' for a step of arc length delta from tangent t. `rate` is tangent_rate(samples.start(), t),
  // which the step solver has computed already. Empty when a stage point was not found.
  virtual std::optional<TangentEstimate> integrate(const StageSamples& samples, const Vec3& t, const Vec3& rate,
                                                   double delta) const = 0;
};

// Classical RK4 with its stages at the start, the middle and the end of the step; each stage
// tangent is projected into its point's tangent plane by tangent_rate.
class Rk4Integrator final : public TangentIntegrator {
 public:
  std::optional<TangentEstimate> integrate(const StageSamples& samples, const Vec3& t, const Vec3& rate,
                                           double delta) const override;
};

// RK4 with the embedded third-order solution of the same stages plus v5 = rate(end, T') (first
// the same as last: v5 is the next step's v1): T3 = t + delta (v1 + 2 v2 + 2 v3 + v5) / 6, so
// T' - T3 = delta (v4 - v5) / 6, the local error of the third-order solution and a bound on that
// of RK4 (§4.6). The step's error is the length by which it would displace the path one step
// on, delta |T' - T3|, O(delta^5); it is accepted when that is at most the tolerance, and the
// next step is proposed by the usual controller delta (safety (tol / err))^(1/5), its growth and
// shrinking bounded.
class EmbeddedRk4Integrator final : public TangentIntegrator {
 public:
  struct Control {
    double tolerance;   // the bound of a step's error, a length
    double safety;      // the controller aims at this fraction of the tolerance (Tuning::automatic_safety)
    double max_growth;  // the next step at most this many times longer
    double max_shrink;  // a rejected step retried at least this fraction as long
  };
  explicit EmbeddedRk4Integrator(const Control& control)
      : control_(control), growth_error_(control.tolerance * std::pow(control.safety / control.max_growth, 5)) {}
  std::optional<TangentEstimate> integrate(const StageSamples& samples, const Vec3& t, const Vec3& rate,
                                           double delta) const override;

 private:
  Control control_;
  double growth_error_;  // errors up to this grow the step by max_growth
};

}  // namespace geotrace::png1
