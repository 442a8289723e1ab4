// The seed paper's experiments (its Table 1, Figs. 8, 13 and 16; docs/mathematics.md §6) beside
// the straightest-geodesic baseline, plus tracing throughput and preprocessing at scale.
//
//   bench_paper [--quick] [--out DIR] [--shared DIR]   measure; writes table1.json, fig8.json,
//                                                      fig13.json, fig16.json, throughput.json,
//                                                      costs.json
//
// It only measures: bench/summarize.py writes summary.md and the plot tables from the JSON files.
// --quick is a smoke run of a few seconds: tiny workloads, every surface and every output.
// Everything goes through the public API; timings exclude preprocessing. One-thread timings use
// trace_batch with threads = 1; everything else runs on all cores.
#include <malloc.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "geotrace/geotrace.h"
#include "geotrace/mesh/generators.h"
#include "geotrace/mesh/stats.h"
#include "geotrace/testing/meshes.h"
#include "geotrace/testing/reference_geodesic.h"
#include "machine.h"

using namespace geotrace;
using json = nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

const double paper_length = std::sqrt(3.0);
constexpr double reference_step = 1e-4;

// Workload sizes: the paper's (full) or a smoke run (quick).
struct Config {
  bool quick = false;
  std::string out = "bench/results";
  std::string shared = test::shared_mesh_folder();
  std::size_t table1_seeds = 100, table1_directions = 60;
  int timing_runs = 2;                 // one-thread times: the faster of two runs
  std::size_t deviation_stride = 3;    // deviation on every third direction (20 of 60): bench/README.md, "Workloads"
  std::size_t step_error_stride = 30;  // the h/128 comparison on every 30th direction (2 of 60)
  std::size_t fig8_seeds = 100, fig8_directions = 6;
  std::vector<std::string> fig8_meshes = {
      "spot_low_resolution.obj", "hand_lowres.obj", "bunny.obj", "fandisk.obj", "elephant.obj", "armadillo.obj"};
  int fig13_levels = 4;
  std::size_t fig13_seeds = 10, fig13_directions = 60, fig13_deviation_stride = 10;
  std::size_t fig16_geodesics = 4;
  double fig16_length = 3.0;
  std::vector<int> scale_grids = {22, 45, 89, 179, 358, 708};  // tori n x n: 968 .. 1,002,528 faces

  void make_quick() {
    quick = true;
    table1_seeds = 3, table1_directions = 4, deviation_stride = 1, step_error_stride = 2, timing_runs = 1;
    fig8_seeds = 2, fig8_directions = 2;
    fig8_meshes = {"spot_low_resolution.obj", "hand_lowres.obj"};
    fig13_levels = 2;
    fig13_seeds = 2, fig13_directions = 4, fig13_deviation_stride = 2;
    fig16_geodesics = 1;
    fig16_length = 1.0;
    scale_grids = {22, 45};
  }
};

// ---------------------------------------------------------------------------------------------
// The machine and the date, recorded with every measurement (bench/machine.h).

using bench::machine_json;

// ---------------------------------------------------------------------------------------------
// Surfaces with exact normals and their implicit forms (the ground truth).

struct Surface {
  std::string name;
  Model model;
  test::ImplicitSurface implicit;
};

Model exact_model(TriangleSoup soup) {
  LoadOptions options;
  options.normals = NormalSource::file;
  return make_model(std::move(soup), options);
}

// The hyperboloid (2 cos v sqrt(1+u^2), 2 sin v sqrt(1+u^2), 4u) on the paper's 30 x 15 grid
// (465 V / 900 F) has h = 0.745409 unscaled; the paper's h = 0.132355 implies this scale (1/4,
// the [-1,1]^3 box, would give h = 0.186353).
const double hyperboloid_scale = 0.132355 / 0.745409;

// The paper's parabolic cylinder (2v^2, 4v, 6u), u, v in [-1,1], scaled by 1/6 into [-1,1]^3:
// (v^2/3, 2v/3, u), i.e. x = (3/4) y^2, on an n x n grid with exact normals.
TriangleSoup make_parabolic_cylinder(int n) {
  TriangleSoup s;
  s.source = "parabolic cylinder(" + std::to_string(n) + "x" + std::to_string(n) + ")";
  std::vector<Vec3> normals;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      const double u = -1.0 + 2.0 * i / n, v = -1.0 + 2.0 * j / n;
      s.positions.push_back({v * v / 3.0, 2.0 * v / 3.0, u});
      normals.push_back(normalize(Vec3{-1.0, v, 0.0}));
    }
  auto at = [n](int i, int j) { return std::uint32_t(i * (n + 1) + j); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const std::uint32_t quad[4] = {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)};
      const Vec3 quad_normals[4] = {normals[quad[0]], normals[quad[1]], normals[quad[2]], normals[quad[3]]};
      s.add_polygon(quad, quad_normals, 0);
    }
  return s;
}

test::ImplicitSurface parabolic_cylinder(double k) {  // x = k y^2
  return {[=](const Vec3& x) { return x.x - k * x.y * x.y; },
          [=](const Vec3& x) {
            return Vec3{1.0, -2.0 * k * x.y, 0.0};
          },
          [=](const Vec3&, const Vec3& v) { return -2.0 * k * v.y * v.y; }};
}

// A surface at refinement level 0, 1, ... (level 0 is the Table 1 mesh where there is one).
struct SurfaceFamily {
  std::string name;
  std::function<TriangleSoup(int)> soup;
  test::ImplicitSurface implicit;
};

std::vector<SurfaceFamily> surface_families() {
  const double hs = hyperboloid_scale;
  return {
      {"sphere", [](int l) { return make_icosphere(3 + l); }, test::unit_sphere()},
      {"ellipsoid", [](int l) { return make_ellipsoid(20 << l, 20 << l, 2, 2, 3); }, test::ellipsoid(2, 2, 3)},
      {"parabolic_cylinder", [](int l) { return make_parabolic_cylinder(8 << l); }, parabolic_cylinder(0.75)},
      {"hyperboloid", [hs](int l) { return make_hyperboloid(30 << l, 15 << l, 2 * hs, 4 * hs); },
       test::hyperboloid(2 * hs, 4 * hs)},
      {"torus", [](int l) { return make_torus(25 << l, 12 << l, 0.75, 0.25); }, test::torus(0.75, 0.25)},
  };
}

// ---------------------------------------------------------------------------------------------
// Workloads.

// `count` distinct random interior vertices (fixed seed; on a closed mesh the same as
// bench_batch's choice). Boundary vertices are left out: half their directions leave the mesh.
std::vector<std::uint32_t> random_vertices(const Model& m, std::size_t count) {
  std::vector<std::uint32_t> vertices;
  for (std::uint32_t v = 0; v < m.mesh().vertex_count(); ++v)
    if (m.mesh().is_referenced(Vertex{v}) && !m.mesh().is_boundary(Vertex{v})) vertices.push_back(v);
  std::mt19937_64 rng(1);
  count = std::min(count, vertices.size());
  for (std::size_t s = 0; s < count; ++s) std::swap(vertices[s], vertices[s + rng() % (vertices.size() - s)]);
  vertices.resize(count);
  return vertices;
}

// Every vertex with `directions` evenly spaced angles 0, 360/directions, ... (degrees); the job's
// seed label is the vertex id.
std::vector<BatchJob> make_jobs(const Model& m, const std::vector<std::uint32_t>& vertices, std::size_t directions) {
  std::vector<BatchJob> jobs;
  for (const std::uint32_t v : vertices) {
    const SurfacePoint p = vertex_point(m, std::uint32_t(v));
    for (std::size_t k = 0; k < directions; ++k)
      jobs.push_back({p, direction_at_angle(m, p, 360.0 * double(k) / double(directions)), v, k});
  }
  return jobs;
}

std::vector<BatchJob> every_nth_direction(const std::vector<BatchJob>& jobs, std::size_t stride) {
  std::vector<BatchJob> out;
  for (const BatchJob& j : jobs)
    if (j.direction_index % stride == 0) out.push_back(j);
  return out;
}

BatchOptions batch_options(Method method, double length, double step, bool adaptive, int threads) {
  BatchOptions o;
  o.method = method;
  o.threads = threads;
  o.trace.length = length;
  o.trace.step = Step::absolute(step);
  o.trace.control = StepControl::fixed;
  o.trace.adaptive = adaptive;
  return o;
}

void run_batch(const Model& m, const std::vector<BatchJob>& jobs, const BatchOptions& options,
               const std::function<void(std::size_t, GeodesicPath&&)>& sink) {
  trace_batch(
      m, jobs.size(), [&](std::size_t i) { return jobs[i]; }, options,
      [&](std::size_t i, const BatchJob&, GeodesicPath&& p) { sink(i, std::move(p)); });
}

struct Totals {
  std::size_t paths = 0, steps = 0, not_length = 0;
  double delta_L = 0.0;  // sum of |len(gamma) - len(gamma-hat)|
  double seconds = 0.0;
};

// Traces the jobs with the cheapest possible sink, timed.
Totals timed_batch(const Model& m, const std::vector<BatchJob>& jobs, const BatchOptions& options) {
  Totals t;
  const auto t0 = Clock::now();
  run_batch(m, jobs, options, [&](std::size_t, GeodesicPath&& p) {
    ++t.paths;
    t.steps += p.steps;
    t.not_length += p.termination != Termination::length;
    t.delta_L += std::abs(p.length_mesh - p.length_surface);
  });
  t.seconds = seconds_since(t0);
  return t;
}

// The same, run `runs` times; the fastest run's time (the machine may be shared), all recorded.
Totals best_timed_batch(const Model& m, const std::vector<BatchJob>& jobs, const BatchOptions& options, int runs,
                        std::vector<double>& times) {
  Totals best;
  for (int r = 0; r < runs; ++r) {
    const Totals t = timed_batch(m, jobs, options);
    times.push_back(t.seconds);
    if (r == 0 || t.seconds < best.seconds) best = t;
  }
  return best;
}

// ---------------------------------------------------------------------------------------------
// Metrics (docs/mathematics.md §6.2).

double point_segment_distance(const Vec3& x, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double t = std::clamp(dot(x - a, d) / std::max(dot(d, d), 1e-300), 0.0, 1.0);
  return norm(x - (a + t * d));
}

// The points a method computed, without inserted crossings: on M-hat for png1 (and their feet
// on M), on M for straightest (where both are the same).
struct Curve {
  std::vector<Vec3> traced, flat;
};

Curve step_points(const GeodesicPath& p, Method method) {
  Curve c;
  for (const PathPoint& q : p.points) {
    if (q.crossing) continue;
    c.traced.push_back(method == Method::png1 ? q.surface_xyz : q.xyz);
    c.flat.push_back(q.xyz);
  }
  return c;
}

struct DeviationSum {
  double sum = 0.0, max = 0.0, end_sum = 0.0, flat_sum = 0.0;
  std::size_t points = 0, paths = 0;
  void add(const DeviationSum& o) {
    sum += o.sum, max = std::max(max, o.max), end_sum += o.end_sum, flat_sum += o.flat_sum;
    points += o.points, paths += o.paths;
  }
  double mean() const { return sum / double(std::max<std::size_t>(points, 1)); }
  double flat_mean() const { return flat_sum / double(std::max<std::size_t>(points, 1)); }
  double end_mean() const { return end_sum / double(std::max<std::size_t>(paths, 1)); }
};

// Distance of every computed point from a reference polyline of uniform spacing (the true
// geodesic, or a finely stepped path), each compared near its arc length along the traced curve
// (as tests/test_trace.cpp does).
DeviationSum deviation(const std::vector<Vec3>& ref, double spacing, const Curve& c) {
  DeviationSum d;
  double arc = 0.0, e = 0.0;
  for (std::size_t k = 0; k < c.traced.size(); ++k) {
    if (k > 0) arc += norm(c.traced[k] - c.traced[k - 1]);
    e = test::distance_to_reference(ref, spacing, c.traced[k], arc);
    d.sum += e;
    d.max = std::max(d.max, e);
    d.flat_sum += test::distance_to_reference(ref, spacing, c.flat[k], arc);
    ++d.points;
  }
  d.end_sum = e;
  d.paths = 1;
  return d;
}

// The gap between gamma (the polyline on M) and gamma-hat (the M-hat curve, its step points
// joined by chords): sum over the segments of gamma of |segment| x the mean distance of its two
// ends from gamma-hat (each end compared with the chords next to its place along the path).
double gap_area(const GeodesicPath& p) {
  std::vector<Vec3> hat;
  std::vector<std::size_t> place(p.points.size());
  for (std::size_t k = 0; k < p.points.size(); ++k) {
    if (!p.points[k].crossing) hat.push_back(p.points[k].surface_xyz);
    place[k] = hat.empty() ? 0 : hat.size() - 1;
  }
  auto distance = [&](std::size_t k) {
    const Vec3& x = p.points[k].xyz;
    if (hat.size() < 2) return norm(x - hat.front());
    const std::size_t lo = place[k] < 2 ? 0 : place[k] - 2, hi = std::min(place[k] + 2, hat.size() - 2);
    double best = 1e300;
    for (std::size_t s = lo; s <= hi; ++s) best = std::min(best, point_segment_distance(x, hat[s], hat[s + 1]));
    return best;
  };
  double area = 0.0, previous = distance(0);
  for (std::size_t k = 1; k < p.points.size(); ++k) {
    const double d = distance(k);
    area += norm(p.points[k].xyz - p.points[k - 1].xyz) * 0.5 * (previous + d);
    previous = d;
  }
  return area;
}

// Largest and mean distance of M-hat from the smooth surface, sampled at 28 points per patch
// (first-order distance |F| / |grad F|, exact to O(distance^2)).
std::pair<double, double> surface_distance(const Model& m, const test::ImplicitSurface& s) {
  std::vector<double> face_max(m.mesh().face_count()), face_sum(m.mesh().face_count());
  tbb::parallel_for(std::size_t(0), m.mesh().face_count(), [&](std::size_t f) {
    constexpr int n = 6;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const std::array<double, 3> l{double(i) / n, double(j) / n, double(n - i - j) / n};
        const Vec3 x = m.surface().position(Face{std::uint32_t(f)}, l);
        const double d = std::abs(s.F(x)) / norm(s.grad(x));
        face_max[f] = std::max(face_max[f], d);
        face_sum[f] += d;
      }
  });
  double sum = 0.0;
  for (const double v : face_sum) sum += v;
  return {*std::max_element(face_max.begin(), face_max.end()), sum / (28.0 * double(face_sum.size()))};
}

// Least-squares slope of log y against log x (the order of convergence, or a growth exponent).
double fitted_slope(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!(x[i] > 0 && y[i] > 0)) continue;
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly, ++n;
  }
  if (n < 2) return 0.0;
  return (double(n) * sxy - sx * sy) / (double(n) * sxx - sx * sx);
}

// ---------------------------------------------------------------------------------------------
// Table 1, and beside it the automatic step at a sweep of tolerances: with the fixed steps, the
// adaptive rule and straightest, the Pareto front of deviation against time per path.

// A png1 variant: a fixed step (in units of h), the paper's adaptive rule from a base step, or
// the automatic step (StepControl::automatic) at a tolerance in units of h.
struct StepSpec {
  std::string name;
  double in_h = 0.0;  // the fixed step, or the adaptive rule's base step
  bool adaptive = false;
  double tolerance_in_h = 0.0;  // > 0: the automatic step with this tolerance
  bool automatic() const { return tolerance_in_h > 0.0; }
};
const std::vector<StepSpec> paper_steps = {
    {"h/2", 0.5}, {"h/4", 0.25}, {"h/8", 0.125}, {"h/16", 0.0625}, {"adaptive", 0.5, true}};

// "auto 1e-6h", "auto 2.5e-7h": the automatic step's row name at a tolerance.
std::string automatic_name(double tolerance_in_h) {
  const int exponent = int(std::floor(std::log10(tolerance_in_h) + 1e-9));
  char text[48];
  std::snprintf(text, sizeof text, "auto %ge%dh", tolerance_in_h / std::pow(10.0, exponent), exponent);
  return text;
}

// The tolerances swept (1e-4 h .. 1e-9 h, the range issue 13 asks for), with the library's
// default among them: the targets are read at the default.
static_assert(default_tolerance.unit == Length::Unit::mean_edge, "the sweep is in units of h");
std::vector<StepSpec> automatic_steps() {
  std::vector<double> tolerances = {1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9};
  if (std::find(tolerances.begin(), tolerances.end(), default_tolerance.value) == tolerances.end()) {
    tolerances.push_back(default_tolerance.value);
    std::sort(tolerances.rbegin(), tolerances.rend());
  }
  std::vector<StepSpec> specs;
  for (const double t : tolerances) specs.push_back({automatic_name(t), 0.0, false, t});
  return specs;
}

// Table 1's png1 variants: the paper's five, then the automatic step at each tolerance.
std::vector<StepSpec> table1_steps() {
  std::vector<StepSpec> steps = paper_steps;
  for (const StepSpec& s : automatic_steps()) steps.push_back(s);
  return steps;
}

BatchOptions step_options(const StepSpec& step, double length, double h, int threads) {
  BatchOptions o = batch_options(Method::png1, length, step.in_h * h, step.adaptive, threads);
  if (step.automatic()) {
    o.trace.step = TraceOptions{}.step;  // unused by the automatic step
    o.trace.control = StepControl::automatic;
    o.trace.tolerance = Length::relative(step.tolerance_in_h);
  }
  return o;
}

// The paper's Table 1: its meshes and its (delta_L, time) at h/2, h/4, h/8, h/16 and adaptive.
struct PaperRow {
  const char* surface;
  std::size_t vertices, faces;
  double h;
  std::array<double, 5> delta_L, time_s;
};

// clang-format off
const std::array<PaperRow, 4> paper_table1 = {{
    {"sphere", 642, 1280, 0.150730, {0.023123, 0.011562, 0.009730, 0.001264, 0.002584},
                                    {0.190147, 0.327172, 0.636252, 1.299852, 0.277009}},
    {"ellipsoid", 382, 760, 0.467991, {0.040078, 0.019068, 0.018068, 0.004623, 0.004917},
                                      {0.161148, 0.260773, 0.485002, 1.005054, 0.244246}},
    {"hyperboloid", 465, 900, 0.132355, {0.031381, 0.015646, 0.007801, 0.003913, 0.005089},
                                        {0.229931, 0.258773, 0.460958, 0.958326, 0.248684}},
    {"torus", 300, 600, 0.182588, {0.057618, 0.030948, 0.012446, 0.005751, 0.006547},
                                  {0.139749, 0.206672, 0.425581, 0.888576, 0.213495}},
}};
// clang-format on
constexpr std::size_t paper_workload_paths = 6000;

const PaperRow& paper_row(const std::string& surface) {
  return *std::find_if(paper_table1.begin(), paper_table1.end(),
                       [&](const PaperRow& r) { return r.surface == surface; });
}

// Sums over the deviation paths for each png1 variant (`truth` has straightest last).
struct Table1Deviations {
  std::vector<DeviationSum> truth;      // from the true geodesic
  std::vector<DeviationSum> fine_step;  // png1 from its own path at step h/128 on M-hat
  // Sums of |len(gamma) - len(gamma-hat)| over the same paths, with the normal projection (the
  // default) and the parametric one.
  std::vector<double> delta_L_normal, delta_L_parametric;
  explicit Table1Deviations(std::size_t variants)
      : truth(variants + 1), fine_step(variants), delta_L_normal(variants), delta_L_parametric(variants) {}
};

constexpr double fine_step_in_h = 1.0 / 128;

// Deviations of the png1 variants and the straightest baseline over `jobs`, each reference
// geodesic computed once and shared by all, in chunks so that memory stays small; and, on the
// jobs whose direction index is a multiple of `fine_stride`, the png1 variants' distance from the
// png1 path at step h/128 (the tracer's own error in the step, without M-hat's error).
Table1Deviations table1_deviations(const Surface& s, const std::vector<StepSpec>& steps,
                                   const std::vector<BatchJob>& jobs, std::size_t fine_stride) {
  const Model& m = s.model;
  const double h = m.mean_edge_length();
  const std::size_t png1 = steps.size();
  Table1Deviations totals(png1);
  constexpr std::size_t chunk = 600;
  for (std::size_t base = 0; base < jobs.size(); base += chunk) {
    const std::vector<BatchJob> part(jobs.begin() + std::ptrdiff_t(base),
                                     jobs.begin() + std::ptrdiff_t(std::min(jobs.size(), base + chunk)));
    std::vector<std::vector<Curve>> curves(png1 + 1, std::vector<Curve>(part.size()));
    for (std::size_t v = 0; v <= png1; ++v) {
      const Method method = v < png1 ? Method::png1 : Method::straightest;
      const BatchOptions options = v < png1 ? step_options(steps[v], paper_length, h, 0)
                                            : batch_options(method, paper_length, h, false, 0);
      run_batch(m, part, options, [&](std::size_t i, GeodesicPath&& p) {
        if (v < png1) totals.delta_L_normal[v] += std::abs(p.length_mesh - p.length_surface);
        curves[v][i] = step_points(p, method);
      });
      if (v == png1) continue;
      BatchOptions parametric = options;
      parametric.trace.projection = Projection::parametric;
      run_batch(m, part, parametric, [&](std::size_t, GeodesicPath&& p) {
        totals.delta_L_parametric[v] += std::abs(p.length_mesh - p.length_surface);
      });
    }
    std::vector<BatchJob> fine_jobs;
    std::vector<std::size_t> fine_slot(part.size(), part.size());
    for (std::size_t i = 0; i < part.size(); ++i)
      if (part[i].direction_index % fine_stride == 0) {
        fine_slot[i] = fine_jobs.size();
        fine_jobs.push_back(part[i]);
      }
    std::vector<Curve> fine(fine_jobs.size());
    run_batch(m, fine_jobs, batch_options(Method::png1, paper_length, fine_step_in_h * h, false, 0),
              [&](std::size_t i, GeodesicPath&& p) { fine[i] = step_points(p, Method::png1); });
    std::vector<Table1Deviations> per_job(part.size(), Table1Deviations(png1));
    tbb::parallel_for(std::size_t(0), part.size(), [&](std::size_t i) {
      const Vec3 x0 = m.mesh().position(Vertex{std::uint32_t(part[i].seed)});
      const std::vector<Vec3> ref =
          test::reference_geodesic(s.implicit, x0, part[i].direction, 1.1 * paper_length, reference_step);
      for (std::size_t v = 0; v <= png1; ++v) per_job[i].truth[v] = deviation(ref, reference_step, curves[v][i]);
      if (fine_slot[i] < part.size())
        for (std::size_t v = 0; v < png1; ++v)
          per_job[i].fine_step[v] = deviation(fine[fine_slot[i]].traced, fine_step_in_h * h, curves[v][i]);
    });
    for (const Table1Deviations& d : per_job) {
      for (std::size_t v = 0; v <= png1; ++v) totals.truth[v].add(d.truth[v]);
      for (std::size_t v = 0; v < png1; ++v) totals.fine_step[v].add(d.fine_step[v]);
    }
  }
  return totals;
}

// Table 1's row of png1 variant v (timed on one thread; deviations from `d`).
json png1_row(const Config& cfg, const Model& m, const std::vector<BatchJob>& jobs, const std::vector<StepSpec>& steps,
              std::size_t v, const Table1Deviations& d, std::size_t deviation_paths) {
  const StepSpec& step = steps[v];
  const double h = m.mean_edge_length();
  std::vector<double> runs;
  const Totals t = best_timed_batch(m, jobs, step_options(step, paper_length, h, 1), cfg.timing_runs, runs);
  json row = {{"method", "png1"},
              {"step", step.name},
              {"control", step.automatic() ? "automatic" : "fixed"},
              {"adaptive", step.adaptive},
              {"steps", t.steps},
              {"steps_per_path", double(t.steps) / double(t.paths)},
              {"paths_not_length", t.not_length},
              {"delta_L", t.delta_L / double(t.paths)},
              {"time_s", t.seconds},
              {"time_s_runs", runs},
              {"us_per_path", t.seconds / double(t.paths) * 1e6},
              {"steps_per_second", double(t.steps) / t.seconds},
              {"paths_per_second", double(t.paths) / t.seconds},
              {"deviation", d.truth[v].mean()},
              {"deviation_max", d.truth[v].max},
              {"deviation_end", d.truth[v].end_mean()},
              {"deviation_flat", d.truth[v].flat_mean()},
              {"delta_L_deviation_paths", d.delta_L_normal[v] / double(deviation_paths)},
              {"delta_L_parametric", d.delta_L_parametric[v] / double(deviation_paths)},
              {"step_error", d.fine_step[v].mean()},
              {"step_error_paths", d.fine_step[v].paths}};
  if (step.automatic()) {
    row["tolerance_in_h"] = step.tolerance_in_h;
    row["tolerance"] = step.tolerance_in_h * h;
  } else {
    row["step_length"] = step.in_h * h;
  }
  if (step.adaptive) row["base_step"] = "h/2";
  std::cout << "table1 " << m.mesh().face_count() << " F " << step.name << ": " << t.seconds << " s, "
            << row["steps_per_path"].get<double>() << " steps/path, deviation " << d.truth[v].mean() << std::endl;
  return row;
}

json straightest_row(const Config& cfg, const Model& m, const std::vector<BatchJob>& jobs, const DeviationSum& d) {
  std::vector<double> runs;
  const Totals t = best_timed_batch(m, jobs, batch_options(Method::straightest, paper_length, m.mean_edge_length(), false, 1),
                                    cfg.timing_runs, runs);
  std::cout << "table1 " << m.mesh().face_count() << " F straightest: " << t.seconds << " s, deviation " << d.mean()
            << std::endl;
  return {{"method", "straightest"},
          {"step", "none"},
          {"faces_crossed", t.steps},
          {"steps_per_path", double(t.steps) / double(t.paths)},
          {"paths_not_length", t.not_length},
          {"time_s", t.seconds},
          {"time_s_runs", runs},
          {"us_per_path", t.seconds / double(t.paths) * 1e6},
          {"faces_crossed_per_second", double(t.steps) / t.seconds},
          {"paths_per_second", double(t.paths) / t.seconds},
          {"deviation", d.mean()},
          {"deviation_max", d.max},
          {"deviation_end", d.end_mean()}};
}

const json& table1_row(const json& rows, const std::string& surface, const std::string& step) {
  for (const json& r : rows)
    if (r["surface"] == surface && r["step"] == step) return r;
  throw std::runtime_error("table1: no row " + surface + " " + step);
}

// The sphere at h/16 on one thread before issue 13's changes: 320 us per path (the figure the
// issue's targets start from, bench_speed on the machine of bench/README.md); the target is 3x.
constexpr double baseline_h16_sphere_us_per_path = 320.0;

// The ratios the automatic step's targets need, from this run's rows (bench/summarize.py marks
// them met or not; bench/README.md, "The automatic step", gives the targets and their reasons).
json automatic_step_targets(const json& rows) {
  const std::string chosen = automatic_name(default_tolerance.value);
  json surfaces = json::object();
  for (const PaperRow& paper : paper_table1) {
    const json &a = table1_row(rows, paper.surface, chosen), &fine = table1_row(rows, paper.surface, "h/16"),
               &flat = table1_row(rows, paper.surface, "none");
    json by_tolerance = json::object();
    for (const json& r : rows)
      if (r["surface"] == paper.surface && r.value("control", "") == "automatic")
        by_tolerance[r["step"].get<std::string>()] = r["deviation"].get<double>() / fine["deviation"].get<double>();
    surfaces[paper.surface] = {
        {"deviation", a["deviation"]},
        {"deviation_h16", fine["deviation"]},
        {"deviation_over_h16", a["deviation"].get<double>() / fine["deviation"].get<double>()},
        {"us_per_path", a["us_per_path"]},
        {"us_per_path_h16", fine["us_per_path"]},
        {"us_per_path_straightest", flat["us_per_path"]},
        {"time_over_h16", a["time_s"].get<double>() / fine["time_s"].get<double>()},
        {"time_over_straightest", a["time_s"].get<double>() / flat["time_s"].get<double>()},
        {"steps_per_path", a["steps_per_path"]},
        {"steps_per_path_h16", fine["steps_per_path"]},
        {"deviation_over_h16_by_tolerance", by_tolerance}};
  }
  const json& sphere = surfaces["sphere"];
  const double h16_us = table1_row(rows, "sphere", "h/16")["us_per_path"].get<double>();
  const double paper_us = paper_row("sphere").time_s[3] / double(paper_workload_paths) * 1e6;
  return {{"default_tolerance", chosen},
          {"surfaces", surfaces},
          {"sphere_deviation", sphere["deviation"]},
          {"sphere_deviation_target", 2e-5},
          {"sphere_time_over_straightest", sphere["time_over_straightest"]},
          {"sphere_time_over_straightest_target", 10.0},
          {"torus_deviation_over_h16", surfaces["torus"]["deviation_over_h16"]},
          {"torus_deviation_over_h16_target", 1.5},
          {"h16_sphere",
           {{"us_per_path", h16_us},
            {"time_s_paper_workload", h16_us * double(paper_workload_paths) * 1e-6},
            {"paper_us_per_path", paper_us},
            {"paper_time_s", paper_row("sphere").time_s[3]},
            {"speed_vs_paper", paper_us / h16_us},
            {"baseline_us_per_path", baseline_h16_sphere_us_per_path},
            {"speedup_vs_baseline", baseline_h16_sphere_us_per_path / h16_us},
            {"speedup_vs_baseline_target", 3.0}}}};
}

json table1(const Config& cfg) {
  json rows = json::array();
  const std::vector<StepSpec> steps = table1_steps();
  for (const SurfaceFamily& family : surface_families()) {
    if (family.name == "parabolic_cylinder") continue;
    const Surface s{family.name, exact_model(family.soup(0)), family.implicit};
    const Model& m = s.model;
    const PaperRow& paper = paper_row(s.name);
    const std::vector<BatchJob> jobs = make_jobs(m, random_vertices(m, cfg.table1_seeds), cfg.table1_directions);
    const std::vector<BatchJob> deviation_jobs = every_nth_direction(jobs, cfg.deviation_stride);
    const auto t0 = Clock::now();
    const Table1Deviations deviations = table1_deviations(s, steps, deviation_jobs, cfg.step_error_stride);
    const double deviation_seconds = seconds_since(t0);
    const json common = {{"surface", s.name},
                         {"vertices", m.mesh().vertex_count()},
                         {"faces", m.mesh().face_count()},
                         {"h", m.mean_edge_length()},
                         {"length", paper_length},
                         {"paths", jobs.size()},
                         {"deviation_paths", deviation_jobs.size()},
                         {"deviation_directions_per_seed", cfg.table1_directions / cfg.deviation_stride},
                         {"paper_vertices", paper.vertices},
                         {"paper_faces", paper.faces},
                         {"paper_h", paper.h}};
    for (std::size_t v = 0; v < steps.size(); ++v) {
      json row = common;
      row.update(png1_row(cfg, m, jobs, steps, v, deviations, deviation_jobs.size()));
      if (v < paper_steps.size()) row.update({{"paper_delta_L", paper.delta_L[v]}, {"paper_time_s", paper.time_s[v]}});
      rows.push_back(row);
    }
    json row = common;
    row.update(straightest_row(cfg, m, jobs, deviations.truth.back()));
    row["deviation_pass_seconds"] = deviation_seconds;
    rows.push_back(row);
  }
  return {{"benchmark", "seed paper Table 1: fixed and adaptive steps on four surfaces with exact normals, and the "
                        "automatic step at tolerances 1e-4 h .. 1e-9 h"},
          {"workload",
           {{"seeds", cfg.table1_seeds},
            {"directions", cfg.table1_directions},
            {"length", paper_length},
            {"deviation_directions_per_seed", cfg.table1_directions / cfg.deviation_stride},
            {"reference_step", reference_step},
            {"step_error_directions_per_seed", cfg.table1_directions / cfg.step_error_stride},
            {"step_error_reference", "png1 at step h/128"},
            {"timing_runs", cfg.timing_runs},
            {"quick", cfg.quick}}},
          {"machine", machine_json()},
          {"rows", rows},
          {"automatic_step", automatic_step_targets(rows)}};
}

// ---------------------------------------------------------------------------------------------
// Fig. 8: time against step length on real meshes.

json fig8(const Config& cfg) {
  json rows = json::array(), exponents = json::object();
  LoadOptions normalized;
  normalized.normalize = true;
  for (const std::string& file : cfg.fig8_meshes) {
    const Model m = load_model(cfg.shared + "/" + file, normalized);
    const std::vector<BatchJob> jobs = make_jobs(m, random_vertices(m, cfg.fig8_seeds), cfg.fig8_directions);
    std::vector<double> steps, times;
    for (std::size_t v = 0; v < 4; ++v) {
      const StepSpec& step = paper_steps[v];
      std::vector<double> runs;
      const Totals t =
          best_timed_batch(m, jobs, batch_options(Method::png1, paper_length, step.in_h * m.mean_edge_length(), false, 1),
                           cfg.timing_runs, runs);
      rows.push_back({{"mesh", file},
                      {"vertices", m.mesh().vertex_count()},
                      {"faces", m.mesh().face_count()},
                      {"h", m.mean_edge_length()},
                      {"step", step.name},
                      {"step_length", step.in_h * m.mean_edge_length()},
                      {"paths", t.paths},
                      {"paths_not_length", t.not_length},
                      {"steps", t.steps},
                      {"time_s", t.seconds},
                      {"time_s_runs", runs},
                      {"time_s_per_6000_paths", t.seconds * 6000.0 / double(t.paths)},
                      {"steps_per_second", double(t.steps) / t.seconds}});
      std::cout << "fig8 " << file << " " << step.name << ": " << t.seconds << " s for " << t.paths << " paths"
                << std::endl;
      steps.push_back(step.in_h * m.mean_edge_length());
      times.push_back(t.seconds);
    }
    exponents[file] = fitted_slope(steps, times);
  }
  return {{"benchmark", "seed paper Fig. 8: one-thread time against step length on real meshes in [-1,1]^3"},
          {"workload",
           {{"seeds", cfg.fig8_seeds},
            {"directions", cfg.fig8_directions},
            {"length", paper_length},
            {"timing_runs", cfg.timing_runs},
            {"quick", cfg.quick}}},
          {"machine", machine_json()},
          {"rows", rows},
          {"time_exponent_in_step", exponents}};
}

// ---------------------------------------------------------------------------------------------
// Fig. 13: convergence under refinement.

json fig13(const Config& cfg) {
  json rows = json::array(), orders = json::object();
  for (const SurfaceFamily& family : surface_families()) {
    std::vector<double> hs, gaps, delta_ls, surface_max, deviations, straightest;
    for (int level = 0; level < cfg.fig13_levels; ++level) {
      const Model m = exact_model(family.soup(level));
      const double h = m.mean_edge_length();
      const std::vector<BatchJob> jobs = make_jobs(m, random_vertices(m, cfg.fig13_seeds), cfg.fig13_directions);
      std::vector<std::size_t> deviation_slot(jobs.size(), jobs.size());
      std::vector<BatchJob> deviation_jobs;
      for (std::size_t i = 0; i < jobs.size(); ++i)
        if (jobs[i].direction_index % cfg.fig13_deviation_stride == 0) {
          deviation_slot[i] = deviation_jobs.size();
          deviation_jobs.push_back(jobs[i]);
        }
      std::vector<Curve> png1_curves(deviation_jobs.size()), straightest_curves(deviation_jobs.size());
      double gap = 0.0, delta_l = 0.0;
      std::size_t not_length = 0;
      run_batch(m, jobs, batch_options(Method::png1, paper_length, h / 16, false, 0),
                [&](std::size_t i, GeodesicPath&& p) {
                  gap += gap_area(p);
                  delta_l += std::abs(p.length_mesh - p.length_surface);
                  not_length += p.termination != Termination::length;
                  if (deviation_slot[i] < jobs.size()) png1_curves[deviation_slot[i]] = step_points(p, Method::png1);
                });
      run_batch(m, deviation_jobs, batch_options(Method::straightest, paper_length, h, false, 0),
                [&](std::size_t i, GeodesicPath&& p) { straightest_curves[i] = step_points(p, Method::straightest); });
      std::vector<DeviationSum> png1_dev(deviation_jobs.size()), straightest_dev(deviation_jobs.size());
      tbb::parallel_for(std::size_t(0), deviation_jobs.size(), [&](std::size_t i) {
        const Vec3 x0 = m.mesh().position(Vertex{std::uint32_t(deviation_jobs[i].seed)});
        const std::vector<Vec3> ref = test::reference_geodesic(family.implicit, x0, deviation_jobs[i].direction,
                                                               1.1 * paper_length, reference_step);
        png1_dev[i] = deviation(ref, reference_step, png1_curves[i]);
        straightest_dev[i] = deviation(ref, reference_step, straightest_curves[i]);
      });
      DeviationSum png1_total, straightest_total;
      for (std::size_t i = 0; i < deviation_jobs.size(); ++i) {
        png1_total.add(png1_dev[i]);
        straightest_total.add(straightest_dev[i]);
      }
      const auto [distance_max, distance_mean] = surface_distance(m, family.implicit);
      const double paths = double(jobs.size());
      rows.push_back({{"surface", family.name},
                      {"level", level},
                      {"vertices", m.mesh().vertex_count()},
                      {"faces", m.mesh().face_count()},
                      {"h", h},
                      {"step", "h/16"},
                      {"paths", jobs.size()},
                      {"paths_not_length", not_length},
                      {"gap_area", gap / paths},
                      {"delta_L", delta_l / paths},
                      {"surface_distance_max", distance_max},
                      {"surface_distance_mean", distance_mean},
                      {"deviation_paths", deviation_jobs.size()},
                      {"deviation", png1_total.mean()},
                      {"deviation_flat", png1_total.flat_mean()},
                      {"deviation_straightest", straightest_total.mean()}});
      std::cout << "fig13 " << family.name << " level " << level << " (" << m.mesh().face_count() << " F, h " << h
                << "): gap " << gap / paths << ", delta_L " << delta_l / paths << ", deviation " << png1_total.mean()
                << std::endl;
      hs.push_back(h);
      gaps.push_back(gap / paths);
      delta_ls.push_back(delta_l / paths);
      surface_max.push_back(distance_max);
      deviations.push_back(png1_total.mean());
      straightest.push_back(straightest_total.mean());
    }
    orders[family.name] = {{"gap_area", fitted_slope(hs, gaps)},
                           {"delta_L", fitted_slope(hs, delta_ls)},
                           {"surface_distance_max", fitted_slope(hs, surface_max)},
                           {"deviation", fitted_slope(hs, deviations)},
                           {"deviation_straightest", fitted_slope(hs, straightest)}};
  }
  return {{"benchmark", "seed paper Fig. 13: convergence of gamma (on M) to gamma-hat (on M-hat) under refinement"},
          {"workload",
           {{"seeds", cfg.fig13_seeds},
            {"directions", cfg.fig13_directions},
            {"deviation_directions_per_seed", cfg.fig13_directions / cfg.fig13_deviation_stride},
            {"length", paper_length},
            {"step", "h/16"},
            {"quick", cfg.quick}}},
          {"machine", machine_json()},
          {"rows", rows},
          {"orders", orders}};
}

// ---------------------------------------------------------------------------------------------
// Fig. 16: PNG1 at h/2 .. h/16 against straightest and the true geodesic on the 600-face torus.

// Cumulative gap area between a curve and the reference against arc length along the curve,
// sampled at about 100 arc lengths.
json gap_profile(const std::vector<Vec3>& curve, const std::vector<Vec3>& ref, double length) {
  json samples = json::array();
  double arc = 0.0, area = 0.0, previous = test::distance_to_reference(ref, reference_step, curve.front(), 0.0);
  double next_sample = 0.0, end_distance = previous;
  samples.push_back({0.0, 0.0});
  for (std::size_t k = 1; k < curve.size(); ++k) {
    const double seg = norm(curve[k] - curve[k - 1]);
    arc += seg;
    const double d = test::distance_to_reference(ref, reference_step, curve[k], arc);
    area += seg * 0.5 * (previous + d);
    previous = end_distance = d;
    if (arc >= next_sample || k + 1 == curve.size()) {
      samples.push_back({arc, area});
      next_sample = arc + length / 100.0;
    }
  }
  return {{"length", arc},
          {"gap_area", area},
          {"mean_distance", area / std::max(arc, 1e-300)},
          {"end_distance", end_distance},
          {"profile", samples}};
}

json fig16(const Config& cfg) {
  const Model m = exact_model(make_torus(25, 12, 0.75, 0.25));
  const test::ImplicitSurface torus = test::torus(0.75, 0.25);
  const double h = m.mean_edge_length();
  // Start vertices (grid (i, j) is vertex 12 i + j; j = 0 the outer equator, 3 the top, 6 the
  // inner equator, 9 the bottom) and angles from the vertex's first edge.
  const std::array<std::pair<std::uint32_t, double>, 4> starts = {
      {{0, 30.0}, {12 * 6 + 3, 45.0}, {12 * 12 + 6, 60.0}, {12 * 18 + 9, 80.0}}};
  json geodesics = json::array();
  for (std::size_t g = 0; g < cfg.fig16_geodesics; ++g) {
    const SurfacePoint p = vertex_point(m, std::uint32_t(starts[g].first));
    const BatchJob job{p, direction_at_angle(m, p, starts[g].second), starts[g].first, 0};
    const std::vector<Vec3> ref = test::reference_geodesic(torus, m.mesh().position(Vertex{starts[g].first}),
                                                           job.direction, 1.1 * cfg.fig16_length, reference_step);
    json curves = json::array();
    for (std::size_t v = 0; v < 4; ++v) {
      run_batch(m, {job}, batch_options(Method::png1, cfg.fig16_length, paper_steps[v].in_h * h, false, 0),
                [&](std::size_t, GeodesicPath&& path) {
                  std::vector<Vec3> on_m;
                  for (const PathPoint& q : path.points) on_m.push_back(q.xyz);
                  json c = gap_profile(on_m, ref, cfg.fig16_length);
                  c.update({{"method", "png1"}, {"step", paper_steps[v].name}, {"on", "M"}});
                  curves.push_back(c);
                  json hat = gap_profile(step_points(path, Method::png1).traced, ref, cfg.fig16_length);
                  hat.update({{"method", "png1"}, {"step", paper_steps[v].name}, {"on", "M-hat"}});
                  curves.push_back(hat);
                });
    }
    run_batch(m, {job}, batch_options(Method::straightest, cfg.fig16_length, h, false, 0),
              [&](std::size_t, GeodesicPath&& path) {
                json c = gap_profile(step_points(path, Method::straightest).traced, ref, cfg.fig16_length);
                c.update({{"method", "straightest"}, {"step", "none"}, {"on", "M"}});
                curves.push_back(c);
              });
    std::cout << "fig16 geodesic " << g << ": gap png1 h/16 on M " << curves[6]["gap_area"].get<double>()
              << ", straightest " << curves[8]["gap_area"].get<double>() << std::endl;
    geodesics.push_back({{"vertex", starts[g].first}, {"angle_degrees", starts[g].second}, {"curves", curves}});
  }
  return {
      {"benchmark", "seed paper Fig. 16: gap area to the true geodesic on the 600-face torus"},
      {"mesh", {{"surface", "torus"}, {"vertices", m.mesh().vertex_count()}, {"faces", m.mesh().face_count()}, {"h", h}}},
      {"length", cfg.fig16_length},
      {"machine", machine_json()},
      {"geodesics", geodesics}};
}

// ---------------------------------------------------------------------------------------------
// Throughput and preprocessing at scale.

double heap_bytes() {
  const struct mallinfo2 mi = mallinfo2();
  return double(mi.uordblks + mi.hblkhd);
}

double resident_bytes() {
  long pages = 0, resident = 0;
  std::ifstream("/proc/self/statm") >> pages >> resident;
  return double(resident) * double(sysconf(_SC_PAGESIZE));
}

json preprocessing_row(int n) {
  const TriangleSoup soup = make_torus(n, n, 3.0, 1.0);
  const std::size_t faces = soup.triangles.size();
  const int repeats = faces > 300000 ? 2 : 3;
  // Best of `repeats`: make_model, then the stages it runs (it overlaps the BVH with normals and
  // surface), each alone.
  std::array<double, 5> best;
  best.fill(1e300);
  double mean_edge = 0.0;
  for (int r = 0; r < repeats; ++r) {
    auto t0 = Clock::now();
    { const Model m = make_model(soup); }
    best[0] = std::min(best[0], seconds_since(t0));
    t0 = Clock::now();
    validate_soup(soup);
    BuiltMesh built = build_halfedge_mesh(soup);
    built.mesh.validate();
    mean_edge = compute_stats(built.mesh).mean_edge_length;
    best[1] = std::min(best[1], seconds_since(t0));
    t0 = Clock::now();
    const CornerNormals normals =
        compute_corner_normals(built.mesh, soup.corner_normals, NormalSource::automatic, soup.source);
    best[2] = std::min(best[2], seconds_since(t0));
    t0 = Clock::now();
    { const Png1Surface surface(built.mesh, normals); }
    best[3] = std::min(best[3], seconds_since(t0));
    t0 = Clock::now();
    std::vector<std::array<std::uint32_t, 3>> triangles(built.mesh.face_count());
    for (std::size_t f = 0; f < triangles.size(); ++f)
      for (int i = 0; i < 3; ++i) triangles[f][i] = built.mesh.corners(Face{std::uint32_t(f)})[i].idx();
    { const TriangleScene scene(built.mesh.positions(), triangles); }
    best[4] = std::min(best[4], seconds_since(t0));
  }
  // Memory: resident and heap growth while one model is alive.
  malloc_trim(0);
  const double heap0 = heap_bytes(), rss0 = resident_bytes();
  const Model m = make_model(soup);
  malloc_trim(0);
  const double heap1 = heap_bytes(), rss1 = resident_bytes();
  std::cout << "preprocessing torus " << n << "x" << n << " (" << faces << " F): make_model " << best[0] << " s, "
            << (rss1 - rss0) / double(faces) << " B/face resident" << std::endl;
  return {{"mesh", "torus " + std::to_string(n) + "x" + std::to_string(n)},
          {"faces", faces},
          {"vertices", m.mesh().vertex_count()},
          {"h", mean_edge},
          {"make_model_s", best[0]},
          {"make_model_s_per_million_faces", best[0] / (double(faces) / 1e6)},
          {"mesh_s", best[1]},
          {"normals_s", best[2]},
          {"surface_s", best[3]},
          {"bvh_s", best[4]},
          {"repeats", repeats},
          {"bytes_per_face", (rss1 - rss0) / double(faces)},
          {"heap_bytes_per_face", (heap1 - heap0) / double(faces)},
          {"surface_bytes_per_face", Png1Surface::bytes_per_face()}};
}

// What one patch evaluation costs (one thread, random interior points of the 642-vertex sphere,
// best of three passes): its position; with its tangent plane (Newton iterations, the projection's
// normal); with the shape operator (each RK4 stage point). An RK4 step needs the shape operator
// at two new points (the half step and the step's end; the start's is the last step's end), so
// 1 / (2 shape) bounds the steps per second this tracer can reach, whatever else it does.
json evaluation_costs(const Model& m, std::size_t count) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<std::pair<Face, std::array<double, 3>>> at(count);
  for (auto& [f, l] : at) {
    f = Face{std::uint32_t(rng() % m.mesh().face_count())};
    double u = unit(rng), v = unit(rng);
    if (u + v > 1) u = 1 - u, v = 1 - v;
    l = {1 - u - v, u, v};
  }
  double sink = 0.0;
  auto time = [&](auto&& evaluate) {
    double best = 1e300;
    for (int pass = 0; pass < 3; ++pass) {
      const auto t0 = Clock::now();
      for (const auto& [f, l] : at) sink += evaluate(f, l);
      best = std::min(best, seconds_since(t0) / double(count) * 1e9);
    }
    return best;
  };
  const double position_ns = time([&](Face f, const std::array<double, 3>& l) { return m.surface().position(f, l).x; });
  const double eval_ns = time([&](Face f, const std::array<double, 3>& l) { return m.surface().eval(f, l).normal.x; });
  const double shape_ns = time([&](Face f, const std::array<double, 3>& l) { return m.surface().shape(f, l).normal_u.x; });
  if (!std::isfinite(sink)) throw std::runtime_error("evaluation costs: non-finite patch values");
  return {{"points", count},
          {"position_ns", position_ns},
          {"eval_ns", eval_ns},
          {"shape_ns", shape_ns},
          {"steps_per_second_bound", 1e9 / (2 * shape_ns)}};
}

json throughput(const Config& cfg, const json& table1_json) {
  json sphere;
  double table1_steps = 0.0, table1_seconds = 0.0;
  for (const json& row : table1_json["rows"]) {
    if (row["method"] != "png1" || row["control"] != "fixed") continue;
    table1_steps += row["steps"].get<double>();
    table1_seconds += row["time_s"].get<double>();
    if (row["surface"] == "sphere" && row["step"] == "h/16") sphere = row;
  }
  const Model m = exact_model(make_icosphere(3));
  const std::vector<BatchJob> jobs = make_jobs(m, random_vertices(m, cfg.table1_seeds), cfg.table1_directions);
  std::vector<double> runs;
  const Totals two = best_timed_batch(
      m, jobs, batch_options(Method::png1, paper_length, m.mean_edge_length() / 16, false, 2), cfg.timing_runs, runs);
  // The paper timed 6000 paths; a smaller (quick) workload is compared per path.
  const double one_s = sphere["time_s"].get<double>(), paper_s = sphere["paper_time_s"].get<double>();
  const double per_paper_workload = 6000.0 / double(two.paths);
  const json tracing = {{"mesh", "sphere 642 V (exact normals)"},
                        {"step", "h/16"},
                        {"paths", two.paths},
                        {"steps", two.steps},
                        {"time_s_1_thread", one_s},
                        {"time_s_2_threads", two.seconds},
                        {"time_s_2_threads_runs", runs},
                        {"paths_per_second_1_thread", double(two.paths) / one_s},
                        {"paths_per_second_2_threads", double(two.paths) / two.seconds},
                        {"speedup_2_threads", one_s / two.seconds},
                        {"steps_per_second_per_core", double(two.steps) / one_s},
                        {"steps_per_second_per_core_all_table1_rows", table1_steps / table1_seconds},
                        {"paper_time_s", paper_s},
                        {"paper_steps_per_second", double(two.steps) * per_paper_workload / paper_s},
                        {"speed_vs_paper_per_core", paper_s / (one_s * per_paper_workload)},
                        {"target_speed_vs_paper_per_core", 10.0}};
  std::cout << "throughput: " << double(two.steps) / one_s / 1e6 << " M steps/s per core, "
            << double(two.paths) / two.seconds << " paths/s on 2 threads" << std::endl;
  json rows = json::array();
  // Growth exponents over the meshes of 10k faces and more (below, fixed costs dominate; the
  // quick run fits what it has).
  std::vector<double> faces, seconds, bytes;
  for (const int n : cfg.scale_grids) {
    rows.push_back(preprocessing_row(n));
    const json& row = rows.back();
    if (row["faces"].get<double>() < 1e4 && !cfg.quick) continue;
    faces.push_back(row["faces"].get<double>());
    seconds.push_back(row["make_model_s"].get<double>());
    bytes.push_back(row["bytes_per_face"].get<double>() * faces.back());
  }
  const json growth = {{"time_exponent", fitted_slope(faces, seconds)},
                       {"memory_exponent", fitted_slope(faces, bytes)},
                       {"fitted_from_faces", faces.front()}};
  return {{"benchmark", "tracing throughput and preprocessing at scale"},
          {"machine", machine_json()},
          {"quick", cfg.quick},
          {"tracing", tracing},
          {"preprocessing", {{"rows", rows}, {"growth", growth}, {"target_s_per_million_faces", 1.0}}}};
}

// ---------------------------------------------------------------------------------------------
// What each part of tracing costs, on the sphere of Table 1 with its 6000 paths on one thread:
// the patch evaluations in isolation, the per-path set-up (a path of length 1e-9: the set-up, one
// tiny step and the path's output), and per step or face crossed the rest of a whole path's time
// (time per path less the set-up, over its steps). The normal projection's cost is the
// difference from the same paths with the parametric one (the flat point at the same face
// coordinates, which costs next to nothing). Differences of times need the times taken together:
// every workload here is timed in each of the rounds in turn, and each keeps its fastest round.

constexpr double setup_length = 1e-9;

struct CostRun {
  BatchOptions options;
  double length;
  double us_per_path = 1e300, steps_per_path = 0.0;  // the fastest round's
};

void time_rounds(const Model& m, const std::vector<BatchJob>& jobs, std::vector<CostRun>& runs, int rounds) {
  for (int r = 0; r < rounds; ++r)
    for (CostRun& run : runs) {
      BatchOptions o = run.options;
      o.threads = 1;
      o.trace.length = run.length;
      const Totals t = timed_batch(m, jobs, o);
      if (t.seconds / double(t.paths) * 1e6 >= run.us_per_path) continue;
      run.us_per_path = t.seconds / double(t.paths) * 1e6;
      run.steps_per_path = double(t.steps) / double(t.paths);
    }
}

json part_costs(const Config& cfg) {
  const Model m = exact_model(make_icosphere(3));
  const double h = m.mean_edge_length();
  const std::vector<BatchJob> jobs = make_jobs(m, random_vertices(m, cfg.table1_seeds), cfg.table1_directions);
  const StepSpec automatic{automatic_name(default_tolerance.value), 0.0, false, default_tolerance.value};
  const BatchOptions h2 = step_options(paper_steps[0], paper_length, h, 1), h16 = step_options(paper_steps[3], paper_length, h, 1),
                     chosen = step_options(automatic, paper_length, h, 1),
                     flat = batch_options(Method::straightest, paper_length, h, false, 1);
  BatchOptions parametric = h16;
  parametric.trace.projection = Projection::parametric;
  enum { setup_png1, setup_automatic, setup_straightest, path_h2, path_h16, path_parametric, path_automatic, path_flat };
  std::vector<CostRun> runs = {{h16, setup_length}, {chosen, setup_length}, {flat, setup_length},
                               {h2, paper_length},  {h16, paper_length},    {parametric, paper_length},
                               {chosen, paper_length}, {flat, paper_length}};
  time_rounds(m, jobs, runs, cfg.quick ? 1 : 3);
  auto per_step_ns = [&](int path, int setup) {
    return (runs[path].us_per_path - runs[setup].us_per_path) / runs[path].steps_per_path * 1e3;
  };
  const json patch = evaluation_costs(m, cfg.quick ? 1 << 12 : 1 << 20);
  auto part = [](const std::string& name, double ns, const std::string& per, const std::string& how) {
    return json{{"part", name}, {"ns", ns}, {"per", per}, {"how", how}};
  };
  const std::string less_setup = "(time per path - set-up) / steps per path";
  const json parts = json::array({
      part("patch position", patch["position_ns"], "call", "Png1Surface::position at random points"),
      part("patch eval (position, tangent plane)", patch["eval_ns"], "call", "Png1Surface::eval at random points"),
      part("patch shape (with the shape operator)", patch["shape_ns"], "call", "Png1Surface::shape at random points"),
      part("png1 path set-up", runs[setup_png1].us_per_path * 1e3, "path", "a path of length 1e-9 at step h/16"),
      part("png1 path set-up, automatic step", runs[setup_automatic].us_per_path * 1e3, "path",
           "a path of length 1e-9, --step auto"),
      part("straightest path set-up", runs[setup_straightest].us_per_path * 1e3, "path", "a path of length 1e-9"),
      part("png1 step at h/2", per_step_ns(path_h2, setup_png1), "step", less_setup),
      part("png1 step at h/16", per_step_ns(path_h16, setup_png1), "step", less_setup),
      part("png1 automatic step (" + automatic.name + ")", per_step_ns(path_automatic, setup_automatic), "step", less_setup),
      part("normal projection at h/16",
           (runs[path_h16].us_per_path - runs[path_parametric].us_per_path) / runs[path_h16].steps_per_path * 1e3, "step",
           "h/16 time per path less the same with the parametric projection, / steps per path"),
      part("straightest face crossed", per_step_ns(path_flat, setup_straightest), "face", less_setup),
  });
  std::cout << "costs: png1 set-up " << runs[setup_png1].us_per_path << " us/path, step at h/16 "
            << per_step_ns(path_h16, setup_png1) << " ns" << std::endl;
  return {{"benchmark", "what each part of tracing costs (ns), one thread"},
          {"mesh", "sphere 642 V (exact normals), Table 1's jobs"},
          {"paths", jobs.size()},
          {"rounds", cfg.quick ? 1 : 3},
          {"machine", machine_json()},
          {"quick", cfg.quick},
          {"patch", patch},
          {"setup_length", setup_length},
          {"us_per_path",
           {{"h/2", runs[path_h2].us_per_path},
            {"h/16", runs[path_h16].us_per_path},
            {"h/16 parametric", runs[path_parametric].us_per_path},
            {automatic.name, runs[path_automatic].us_per_path},
            {"straightest", runs[path_flat].us_per_path}}},
          {"parts", parts}};
}

// ---------------------------------------------------------------------------------------------
// Writing results.

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path);
}

void write_json(const std::string& path, const json& j) {
  write_file(path, j.dump(2) + "\n");
  std::cout << "wrote " << path << std::endl;
}

int usage() {
  std::cerr << "usage: bench_paper [--quick] [--out DIR] [--shared DIR]\n";
  return 2;
}

// Fig. 8 reads real meshes from the shared folder: without it one line says why, then the run is
// skipped (exit 77, a ctest skip), or fails when GEOTRACE_REQUIRE_SHARED=1 is set.
void require_shared_folder(const Config& cfg) {
  if (test::shared_meshes_present(cfg.shared)) return;
  const bool required = test::shared_meshes_required();
  std::cout << "bench_paper: " << (required ? "" : "SKIPPED: ") << test::missing_shared_meshes(cfg.shared) << std::endl;
  std::exit(required ? 1 : test::skip_exit_code);
}

}  // namespace

int main(int argc, char** argv) {
  Config cfg;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--quick") {
      cfg.make_quick();
    } else if ((arg == "--out" || arg == "--shared") && i + 1 < argc) {
      (arg == "--out" ? cfg.out : cfg.shared) = argv[++i];
    } else {
      return usage();
    }
  }
  require_shared_folder(cfg);
  try {
    std::filesystem::create_directories(cfg.out);
    const auto t0 = Clock::now();
    const json t1 = table1(cfg);
    write_json(cfg.out + "/table1.json", t1);
    write_json(cfg.out + "/fig8.json", fig8(cfg));
    write_json(cfg.out + "/fig13.json", fig13(cfg));
    write_json(cfg.out + "/fig16.json", fig16(cfg));
    write_json(cfg.out + "/throughput.json", throughput(cfg, t1));
    write_json(cfg.out + "/costs.json", part_costs(cfg));
    std::cout << "bench_paper: " << seconds_since(t0) << " s" << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "bench_paper: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
