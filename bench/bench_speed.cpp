// A profiling harness for the tracer's hot loop: the seed paper's sphere workload (642-vertex unit
// icosphere with exact normals, 100 random vertices x 60 directions, length sqrt 3) on one thread,
// with the time, steps per second and the mean distance of the M-hat points from the great circle.
//
//   bench_speed [--div D | --auto T] [--length L] [--adaptive] [--parametric] [--straightest] [--repeat R] [--level L] [--paths N] [--reference]
//   bench_speed --evals      the cost of one patch evaluation (position, eval, shape)
//   bench_speed --build F    preprocessing of a torus of about F faces, by stage
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "geotrace/geotrace.h"
#include "geotrace/mesh/build.h"
#include "geotrace/mesh/generators.h"
#include "geotrace/mesh/normals.h"
#include "geotrace/surface/png1.h"

using namespace geotrace;

int main(int argc, char** argv) {
  double div = 16, tolerance = 0.0, length = std::sqrt(3.0);  // tolerance > 0: --step auto with that tolerance (a multiple of h)
  bool adaptive = false, parametric = false, straightest = false, evals = false, reference = false;
  int repeat = 1, level = 3;
  std::size_t max_paths = 6000, build_faces = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--div" && i + 1 < argc) div = std::stod(argv[++i]);
    else if (a == "--adaptive") adaptive = true;
    else if (a == "--auto" && i + 1 < argc) tolerance = std::stod(argv[++i]);
    else if (a == "--length" && i + 1 < argc) length = std::stod(argv[++i]);
    else if (a == "--parametric") parametric = true;
    else if (a == "--straightest") straightest = true;
    else if (a == "--evals") evals = true;
    else if (a == "--reference") reference = true;
    else if (a == "--paths" && i + 1 < argc) max_paths = std::stoul(argv[++i]);
    else if (a == "--build" && i + 1 < argc) build_faces = std::stoul(argv[++i]);
    else if (a == "--repeat" && i + 1 < argc) repeat = std::stoi(argv[++i]);
    else if (a == "--level" && i + 1 < argc) level = std::stoi(argv[++i]);
    else {
      std::fprintf(stderr, "usage: bench_speed [--div D] [--auto TOL] [--length L] [--adaptive] [--parametric] [--straightest] [--repeat R] [--level L] [--paths N] [--evals] [--build FACES] [--reference]\n");
      return 2;
    }
  }
  if (build_faces) {  // preprocessing of a torus with about that many faces, stage by stage
    const int n = int(std::sqrt(double(build_faces) / 2.0));
    const TriangleSoup soup = make_torus(n, n, 3.0, 1.0);
    for (int r = 0; r < repeat; ++r) {
      auto t0 = std::chrono::steady_clock::now();
      auto lap = [&] {
        const auto t1 = std::chrono::steady_clock::now();
        const double s = std::chrono::duration<double>(t1 - t0).count();
        t0 = t1;
        return s;
      };
      { const Model m = make_model(soup); }
      const double total = lap();
      BuiltMesh built = build_halfedge_mesh(soup);
      const double mesh_s = lap();
      const CornerNormals normals = compute_corner_normals(built.mesh, soup.corner_normals, NormalSource::automatic, soup.source);
      const double normals_s = lap();
      { const Png1Surface surface(built.mesh, normals); }
      const double surface_s = lap();
      std::printf("faces %zu  make_model %.3f s  (mesh %.3f, normals %.3f, surface %.3f)\n", soup.triangles.size(), total,
                  mesh_s, normals_s, surface_s);
    }
    return 0;
  }
  LoadOptions load;
  load.normals = NormalSource::file;
  const Model model = make_model(make_icosphere(level), load);
  if (evals) {  // the cost of one patch evaluation of each kind, at random interior points
    std::mt19937_64 prng(7);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const std::size_t n = std::size_t(1) << (std::getenv("GEOTRACE_SMALL") ? 14 : 20);
    std::vector<std::pair<Face, std::array<double, 3>>> at(n);
    for (auto& [f, l] : at) {
      f = Face{std::uint32_t(prng() % model.mesh().face_count())};
      double u = unit(prng), v = unit(prng);
      if (u + v > 1) u = 1 - u, v = 1 - v;
      l = {1 - u - v, u, v};
    }
    auto time = [&](const char* name, auto&& f) {
      double sink = 0.0;
      const auto t0 = std::chrono::steady_clock::now();
      for (int r = 0; r < 4; ++r)
        for (const auto& [face, l] : at) sink += f(face, l);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("%-10s %6.1f ns  (%g)\n", name, s / (4.0 * n) * 1e9, sink);
    };
    time("position", [&](Face f, const std::array<double, 3>& l) { return model.surface().position(f, l).x; });
    time("eval", [&](Face f, const std::array<double, 3>& l) { return model.surface().eval(f, l).normal.x; });
    time("shape", [&](Face f, const std::array<double, 3>& l) { return model.surface().shape(f, l).normal_u.x; });
    // Per point, each paired with the next (an automatic step's end and the same point across).
    std::size_t next = 0;
    time("shape_pair", [&](Face f, const std::array<double, 3>& l) {
      Png1Surface::ShapeSample a, b;
      next = (next + 1) % n;
      model.surface().shape_pair(f, l, at[next].first, at[next].second, a, b);
      return a.normal_u.x + b.normal_u.x;
    });
    return 0;
  }
  std::vector<std::uint32_t> vertices(model.mesh().vertex_count());
  for (std::uint32_t v = 0; v < vertices.size(); ++v) vertices[v] = v;
  std::mt19937_64 rng(1);
  const std::size_t count = std::min<std::size_t>(100, vertices.size());
  for (std::size_t s = 0; s < count; ++s) std::swap(vertices[s], vertices[s + rng() % (vertices.size() - s)]);
  vertices.resize(count);
  std::vector<BatchJob> jobs;
  for (const std::uint32_t v : vertices) {
    const SurfacePoint p = vertex_point(model, std::uint32_t(v));
    for (int k = 0; k < 60; ++k) jobs.push_back({p, direction_at_angle(model, p, 6.0 * k), v, std::size_t(k)});
  }
  if (jobs.size() > max_paths) jobs.resize(max_paths);
  BatchOptions options;
  options.method = straightest ? Method::straightest : Method::png1;
  options.threads = 1;
  options.trace.length = length;
  options.trace.step = Step::absolute(model.mean_edge_length() / div);
  options.trace.control = StepControl::fixed;
  options.trace.adaptive = adaptive;
  if (tolerance > 0.0) {
    options.trace.control = StepControl::automatic;
    options.trace.tolerance = Length::relative(tolerance);
  }
  options.trace.projection = parametric ? Projection::parametric : Projection::normal;
  double best = 1e300;
  std::size_t steps = 0, points = 0, not_length = 0;
  double deviation = 0.0, max_deviation = 0.0, delta_l = 0.0;
  for (int r = 0; r < repeat; ++r) {
    steps = points = not_length = 0;
    deviation = max_deviation = delta_l = 0.0;
    const auto t0 = std::chrono::steady_clock::now();
    trace_batch(model, jobs.size(), [&](std::size_t i) { return jobs[i]; }, options,
                [&](std::size_t, const BatchJob& job, GeodesicPath&& path) {
                  steps += path.steps;
                  not_length += path.termination != Termination::length;
                  delta_l += std::abs(path.length_mesh - path.length_surface);
                  const Vec3 o = model.surface().eval(job.start).position;
                  const Vec3 n = normalize(cross(o, job.direction));
                  for (const PathPoint& q : path.points) {
                    if (q.crossing) continue;
                    const Vec3 x = straightest ? q.xyz : q.surface_xyz;
                    const double off = dot(x, n), in = norm(x - off * n) - 1.0;
                    const double d = std::sqrt(off * off + in * in);
                    deviation += d;
                    max_deviation = std::max(max_deviation, d);
                    ++points;
                  }
                });
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  if (reference) {  // the tracer's own error: end points against the same paths at step h/128
    TraceOptions fine = options.trace;
    fine.step = Step::absolute(model.mean_edge_length() / 128);
    fine.control = StepControl::fixed;
    fine.adaptive = false;
    double sum = 0.0, worst = 0.0;
    std::size_t n = 0;
    for (const BatchJob& job : jobs) {
      const GeodesicPath a = trace(model, options.method, job.start, job.direction, options.trace);
      const GeodesicPath r = trace(model, options.method, job.start, job.direction, fine);
      if (a.termination != Termination::length || r.termination != Termination::length) continue;
      const double d = norm(a.points.back().surface_xyz - r.points.back().surface_xyz);
      sum += d;
      worst = std::max(worst, d);
      ++n;
    }
    std::printf("end point error against h/128: mean %.3e max %.3e over %zu paths\n", sum / double(n), worst, n);
  }
  std::printf("faces %zu  h %.6f  step h/%g%s  paths %zu  time %.3f s  steps %zu (%.3f M/s)  %.2f us/path\n",
              model.mesh().face_count(), model.mean_edge_length(), div,
              tolerance > 0.0 ? (" auto, tolerance " + std::to_string(tolerance) + "h").c_str() : adaptive ? " adaptive" : "",
              jobs.size(), best,
              steps, steps / best * 1e-6, best / jobs.size() * 1e6);
  std::printf("deviation mean %.3e max %.3e  delta_L %.3e  not length %zu\n", deviation / double(points),
              max_deviation, delta_l / double(jobs.size()), not_length);
  return 0;
}
