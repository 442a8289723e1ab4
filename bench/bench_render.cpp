// Timing of `geotrace render`'s work on the main job's workload: a mesh scaled into [-1,1]^3,
// 100 random vertices x 60 directions traced to length sqrt 3 at step h/4 (6000 paths), drawn at
// WIDTH x HEIGHT (default 1920 x 1080, 4 samples per pixel). Prints the time of each stage, the
// render on 1 and 2 threads, and checks that both images are identical. MESH is a file, or
// torus:NxM for the generated N x M torus (R = 1, r = 0.4; 2 N M faces, torus:224x224 has 100,352).
//   bench_render MESH [WIDTH HEIGHT [OUT.png]]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <random>
#include <string>

#include "geotrace/geotrace.h"
#include "geotrace/mesh/generators.h"
#include "geotrace/render/render.h"

using namespace geotrace;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: bench_render MESH [WIDTH HEIGHT [OUT.png]]\n";
    return 2;
  }
  try {
    RenderOptions render_options;
    render_options.width = argc > 3 ? std::stoi(argv[2]) : 1920;
    render_options.height = argc > 3 ? std::stoi(argv[3]) : 1080;
    auto t0 = std::chrono::steady_clock::now();
    const std::string name = argv[1];
    int nu = 0, nv = 0;
    const bool generated = std::sscanf(name.c_str(), "torus:%dx%d", &nu, &nv) == 2;
    const Model model = generated ? make_model(make_torus(nu, nv, 1.0, 0.4), {.normalize = true})
                                  : load_model(name, {.normalize = true});
    const double load = seconds_since(t0);

    std::vector<std::uint32_t> vertices;
    for (std::uint32_t v = 0; v < model.mesh().vertex_count(); ++v)
      if (model.mesh().is_referenced(Vertex{v})) vertices.push_back(v);
    std::mt19937_64 rng(1);
    std::vector<BatchJob> jobs;
    for (std::size_t s = 0; s < 100 && s < vertices.size(); ++s) {
      std::swap(vertices[s], vertices[s + rng() % (vertices.size() - s)]);
      const SurfacePoint p = vertex_point(model, std::uint32_t(vertices[s]));
      for (int k = 0; k < 60; ++k) jobs.push_back({p, direction_at_angle(model, p, 6.0 * k), s, std::size_t(k)});
    }
    BatchOptions options;
    options.threads = 2;
    options.trace.length = std::sqrt(3.0);
    options.trace.step = Step::absolute(0.25 * model.mean_edge_length());
    options.trace.control = StepControl::fixed;
    const double tolerance = polyline_tolerance(model, render_options);
    std::vector<RenderPath> paths;
    std::size_t points = 0, kept = 0;
    t0 = std::chrono::steady_clock::now();
    trace_batch(
        model, jobs.size(), [&](std::size_t i) { return jobs[i]; }, options,
        [&](std::size_t, const BatchJob& j, GeodesicPath&& path) {
          RenderPath& r = paths.emplace_back(RenderPath{{}, j.seed, j.direction_index, 0});
          for (const PathPoint& q : path.points) r.points.push_back(q.xyz);
          points += r.points.size();
          simplify_polyline(r.points, tolerance);
          kept += r.points.size();
        });
    const double trace = seconds_since(t0);

    double render_seconds[3] = {}, cpu_seconds[3] = {};  // wall clock; CPU time of all threads
    Image images[3];
    for (int threads : {1, 2}) {
      render_options.threads = threads;
      t0 = std::chrono::steady_clock::now();
      const std::clock_t c0 = std::clock();
      images[threads] = render(model, paths, render_options);
      render_seconds[threads] = seconds_since(t0);
      cpu_seconds[threads] = double(std::clock() - c0) / CLOCKS_PER_SEC;
    }
    t0 = std::chrono::steady_clock::now();
    if (argc > 4) write_png(argv[4], images[2]);
    const double png = seconds_since(t0);
    std::cout << argv[1] << ": " << model.mesh().face_count() << " faces, " << paths.size() << " paths (" << points
              << " points, " << kept << " after thinning), " << render_options.width << "x" << render_options.height
              << ", " << render_options.samples << " samples per pixel\n"
              << "  load " << load << " s, trace (2 threads) " << trace << " s\n"
              << "  render: 1 thread " << render_seconds[1] << " s (CPU " << cpu_seconds[1] << " s), 2 threads "
              << render_seconds[2] << " s (CPU " << cpu_seconds[2] << " s)"
              << (images[1].rgb == images[2].rgb ? ", identical images" : ", IMAGES DIFFER") << "\n";
    if (argc > 4) std::cout << "  png " << png << " s\n";
    return images[1].rgb == images[2].rgb ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "bench_render: " << e.what() << "\n";
    return 1;
  }
}
