#include "integrator.h"

#include <algorithm>
#include <cmath>

namespace geotrace::png1 {

namespace {

// The four RK4 stage rates; v4 is returned for the embedded estimate.
struct Rk4Stages {
  Vec3 tangent, v4;
};

std::optional<Rk4Stages> rk4_stages(const StageSamples& samples, const Vec3& t, const Vec3& v1, double delta) {
  const std::optional<Png1Surface::ShapeSample> mid = samples.at(0.5);
  if (!mid) return std::nullopt;
  const Vec3 v2 = tangent_rate(*mid, t + (0.5 * delta) * v1);
  const Vec3 v3 = tangent_rate(*mid, t + (0.5 * delta) * v2);
  const Vec3 v4 = tangent_rate(samples.end(), t + delta * v3);
  return Rk4Stages{t + (delta / 6.0) * (v1 + 2.0 * v2 + 2.0 * v3 + v4), v4};
}

}  // namespace

std::optional<TangentEstimate> Rk4Integrator::integrate(const StageSamples& samples, const Vec3& t, const Vec3& rate,
                                                        double delta) const {
  const std::optional<Rk4Stages> stages = rk4_stages(samples, t, rate, delta);
  if (!stages) return std::nullopt;
  return TangentEstimate{stages->tangent};
}

std::optional<TangentEstimate> EmbeddedRk4Integrator::integrate(const StageSamples& samples, const Vec3& t,
                                                                const Vec3& rate, double delta) const {
  const std::optional<Rk4Stages> stages = rk4_stages(samples, t, rate, delta);
  if (!stages) return std::nullopt;
  const Vec3 v5 = tangent_rate(samples.end(), stages->tangent);
  TangentEstimate out{stages->tangent};
  out.error = delta * (delta / 6.0) * norm(stages->v4 - v5);
  out.accepted = !(out.error > control_.tolerance);
  // delta safety (tol / err)^(1/5), bounded; an error below tol (safety / max_growth)^5 grows the
  // step by the most without the power (most steps: they end on edges long before the tolerance).
  const double ratio = !(out.error > growth_error_) ? control_.max_growth
                                                   : control_.safety * std::pow(control_.tolerance / out.error, 0.2);
  out.proposed_length = delta * std::clamp(ratio, control_.max_shrink, control_.max_growth);
  return out;
}

}  // namespace geotrace::png1
