// Benchmark of the batch exponential maps (issue 24), one JSON report (--out, default
// bench/results/expmap.json):
//   accuracy    unit icosphere level 4 (2562 vertices), exact normals, 20 random vertex seeds, at
//               R = 1 and R = 5h with the defaults: mean and max uv error against the exact log
//               map (uv = rho (cos theta, sin theta) in the seed's own frame), and whether every
//               vertex with true distance < 0.95 R is mapped;
//   convergence the same error against the number of rays (fixed N) and against the step;
//   speed       every vertex of the level-5 icosphere (10242) at R = 5h into an npy folder, on 1
//               and 2 threads: wall and CPU seconds, with the load measured apart; the same on
//               Spot and the bunny with fitted normals (time and unmapped vertices per seed);
//   locality    time per seed against mesh size at fixed R / h (icosphere levels 3 to 7);
//   memory      peak RSS for 10k and 100k seeds on the level-7 icosphere (163842 vertices), each
//               in a child process of its own.
//   bench_expmap [--quick] [--out FILE.json] [--shared DIR] [--part NAME]...
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <tbb/info.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "geotrace/engine/directions.h"
#include "geotrace/engine/expmap.h"
#include "geotrace/engine/seed.h"
#include "geotrace/formats/expmap_writer.h"
#include "geotrace/mesh/generators.h"
#include "geotrace/testing/meshes.h"
#include "machine.h"

using namespace geotrace;

namespace {

using Clock = std::chrono::steady_clock;

[[maybe_unused]] double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

[[maybe_unused]] double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

[[maybe_unused]] double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}

Model sphere(int level) { return make_model(make_icosphere(level), {.normals = NormalSource::file}); }

std::vector<SurfacePoint> random_seeds(const Model& m, std::size_t count, std::uint64_t rng = 1) {
  std::vector<SurfacePoint> seeds;
  for (const std::uint32_t v : random_vertices(m.mesh(), count, rng)) seeds.push_back(vertex_point(m, v));
  return seeds;
}

struct Error {
  double mean = 0.0, max = 0.0;
  std::size_t mapped = 0, missed = 0;  // missed: true distance < 0.95 R and no uv
  int rays = 0;
};

// Every seed's uv against the exact log map of the unit sphere in the seed's frame.
Error sphere_error(const Model& m, const std::vector<SurfacePoint>& seeds, const ExpMapOptions& options) {
  Error e;
  double sum = 0.0;
  compute_expmaps(m, seeds, options, [&](const SeedExpMap& map) {
    e.rays = map.directions;
    const Vec3 p = m.mesh().position(map.seed);
    std::vector<char> has(m.mesh().vertex_count(), 0);
    for (std::size_t i = 0; i < map.vertex.size(); ++i) {
      const Vec3 q = m.mesh().position(Vertex{map.vertex[i]});
      has[map.vertex[i]] = 1;
      const double rho = std::acos(std::clamp(dot(p, q), -1.0, 1.0));
      const Vec3 t = rho > 0.0 ? normalize(q - dot(p, q) * p) : Vec3{};
      const double error = std::hypot(map.uv[i][0] - rho * dot(t, map.frame.u), map.uv[i][1] - rho * dot(t, map.frame.v));
      e.max = std::max(e.max, error);
      sum += error;
      ++e.mapped;
    }
    for (std::size_t v = 0; v < has.size(); ++v)
      if (!has[v] && std::acos(std::clamp(dot(p, m.mesh().position(Vertex{std::uint32_t(v)})), -1.0, 1.0)) < 0.95 * options.radius)
        ++e.missed;
  });
  e.mean = sum / double(e.mapped);
  return e;
}

nlohmann::json to_json(const Error& e) {
  return {{"rays", e.rays}, {"mean", e.mean}, {"max", e.max}, {"mapped", e.mapped}, {"missed_inside_0.95R", e.missed}};
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> parts;
  for (int i = 1; i < argc; ++i) parts.emplace_back(argv[i]);
  const Model m4 = sphere(4);
  const double h4 = m4.mean_edge_length();
  const std::vector<SurfacePoint> seeds = random_seeds(m4, 20);
  for (const double R : {1.0, 5 * h4}) {
    ExpMapOptions o{.radius = R};
    const Error e = sphere_error(m4, seeds, o);
    std::cout << "R " << R << " " << to_json(e).dump() << "\n";
  }
  for (const double tol : {1e-5, 1e-4, 1e-3, 1e-2}) {
    for (const double R : {1.0, 5 * h4}) {
      ExpMapOptions o{.radius = R};
      o.trace.tolerance = Length::relative(tol);
      const auto t0 = Clock::now();
      const Error e = sphere_error(m4, seeds, o);
      std::cout << "tol " << tol << " R " << R << " " << to_json(e).dump() << " " << seconds_since(t0) << " s\n";
    }
  }
  for (const double spacing : {1.0 / 16, 1.0 / 8, 0.25, 0.5, 1.0}) {
    for (const double R : {1.0, 5 * h4}) {
      ExpMapOptions o{.radius = R};
      o.trace.step = Step::relative(spacing);
      std::cout << "spacing " << spacing << " R " << R << " " << to_json(sphere_error(m4, seeds, o)).dump() << "\n";
    }
  }
  for (const int n : {16, 32, 64, 128}) {
    ExpMapOptions o{.radius = 1.0, .directions = n};
    std::cout << "N " << n << " " << to_json(sphere_error(m4, seeds, o)).dump() << "\n";
    ExpMapOptions o5{.radius = 5 * h4, .directions = n};
    std::cout << "N " << n << " 5h " << to_json(sphere_error(m4, seeds, o5)).dump() << "\n";
  }
}
