#include "geotrace/engine/trace.h"

#include <cmath>
#include <numbers>
#include <string>

#include "geotrace/engine/seed.h"
#include "geotrace/engine/straightest.h"
#include "geotrace/mesh/errors.h"
#include "geotrace/mesh/format.h"
#include "png1/tracer.h"

namespace geotrace {

namespace {

// A direction whose tangential part at the seed is shorter than this fraction of it has none
// (docs/mathematics.md §4.2).
constexpr double tangent_tolerance = 1e-9;

bool automatic_steps(Method method, const TraceOptions& options) {
  return method == Method::png1 && options.control == StepControl::automatic;
}

void check_length_value(double length) {
  if (!(length > 0.0) || !std::isfinite(length))
    throw InputError("length must be a positive finite number, got " + format_number(length));
}

// The guard's check: a length within max_requested_steps of the guard's unit, the step or the
// automatic step's guard unit (docs/mathematics.md §4.6).
void check_length_steps(const Model& model, Method method, const TraceOptions& options, double length) {
  const double unit = method != Method::png1         ? model.mean_edge_length()
                      : automatic_steps(method, options) ? png1::Tuning{}.automatic_guard_step * model.mean_edge_length()
                                                         : options.step.length(model.mean_edge_length());
  if (options.max_steps == 0 && !(length <= max_requested_steps * unit))
    throw InputError("length " + format_number(length) + " needs " + format_number(length / unit) + " steps of " +
                     format_number(unit) + ", more than the " + format_number(max_requested_steps) + " a path may take");
}

}  // namespace

void check_trace_length(const Model& model, Method method, const TraceOptions& options, double length) {
  check_length_value(length);
  check_length_steps(model, method, options, length);
}

void check_trace_options(const Model& model, Method method, const TraceOptions& options) {
  check_length_value(options.length);
  const bool automatic = automatic_steps(method, options);
  const double step = options.step.length(model.mean_edge_length());
  if (method == Method::png1 && !automatic && (!(step > 0.0) || !std::isfinite(step)))
    throw InputError("step must be a positive finite number, got " + format_number(step));
  if (automatic) {
    const double tolerance = options.tolerance.length(model.mean_edge_length());
    if (!(tolerance > 0.0) || !std::isfinite(tolerance))
      throw InputError("tolerance must be a positive finite number, got " + format_number(tolerance));
    if (options.adaptive) throw InputError("the adaptive step and the automatic step exclude each other");
  }
  check_length_steps(model, method, options, options.length);
}

namespace {

// The png1 tracer's checks of a path's start and direction (InputError).
void check_png1_start(const Model& model, const SurfacePoint& start, const Vec3& direction) {
  check_surface_point(model.mesh(), start);
  if (!is_finite(direction)) throw InputError("direction is not finite");
  if (!(norm(direction) > 0.0)) throw InputError("direction is zero");
  const SurfaceSample s = model.surface().eval(start);
  const Vec3 t = tangential_part(direction, s.normal);
  if (!(norm(t) > tangent_tolerance * norm(direction)))
    throw InputError("direction is parallel to the surface normal at the seed");
}

}  // namespace

GeodesicPath trace_png1(const Model& model, const SurfacePoint& start, const Vec3& direction, const TraceOptions& options) {
  check_trace_options(model, Method::png1, options);
  check_png1_start(model, start, direction);
  return png1::Tracer(model, options).run(start, direction, options.length);
}

PathTracer::PathTracer(const Model& model, Method method, const TraceOptions& options)
    : model_(model), method_(method), options_(options) {
  check_trace_options(model, method, options);
  if (method == Method::png1) png1_ = std::make_unique<png1::Tracer>(model, options_);
}

PathTracer::~PathTracer() = default;

GeodesicPath PathTracer::trace(const SurfacePoint& start, const Vec3& direction) {
  if (method_ == Method::straightest) return trace_straightest(model_, start, direction, options_);
  check_png1_start(model_, start, direction);
  return png1_->run(start, direction, options_.length);
}

GeodesicPath PathTracer::trace(const SurfacePoint& start, const Vec3& direction, double length) {
  if (length == options_.length) return trace(start, direction);
  check_trace_length(model_, method_, options_, length);
  if (method_ == Method::straightest) {
    TraceOptions options = options_;
    options.length = length;
    return trace_straightest(model_, start, direction, options);
  }
  check_png1_start(model_, start, direction);
  return png1_->run(start, direction, length);
}

GeodesicPath trace(const Model& model, Method method, const SurfacePoint& start, const Vec3& direction,
                   const TraceOptions& options) {
  if (method == Method::straightest) {
    check_trace_options(model, method, options);
    return trace_straightest(model, start, direction, options);
  }
  return trace_png1(model, start, direction, options);
}

Vec3 direction_at_angle(const Model& model, const SurfacePoint& start, double degrees) {
  check_surface_point(model.mesh(), start);
  const HalfedgeMesh& mesh = model.mesh();
  const SurfaceSample s = model.surface().eval(start);
  const auto& c = mesh.corners(start.face);
  Vec3 reference = mesh.position(c[1]) - mesh.position(c[0]);
  for (int i = 0; i < 3; ++i) {
    if (start.bary[i] != 1.0) continue;  // a vertex: its first outgoing edge
    const Halfedge h = mesh.halfedge(c[i]);
    reference = mesh.position(mesh.tip(h)) - mesh.position(mesh.tail(h));
  }
  const Vec3 e0 = normalize(tangential_part(reference, s.normal));
  const Vec3 e1 = cross(s.normal, e0);
  const double a = degrees * std::numbers::pi / 180.0;
  return std::cos(a) * e0 + std::sin(a) * e1;
}

}  // namespace geotrace
