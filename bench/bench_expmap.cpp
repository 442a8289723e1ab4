// Benchmark of the batch exponential maps (issue 24). One JSON report (--out, default
// bench/results/expmap.json), every figure measured in this one run:
//   accuracy     unit icosphere level 4 (2562 vertices), exact normals, 20 random vertex seeds, at
//                R = 1 and R = 5h with the defaults: mean and max uv error against the exact log
//                map (uv = rho (cos theta, sin theta) in the seed's own frame), the vertices mapped
//                and those with true distance < 0.95 R left without uv;
//   convergence  the same error against the number of rays (N fixed) and against the step;
//   speed        every vertex of the level-5 icosphere (10242) at R = 5h, written as the npy
//                folder, on 1 and 2 threads: load and maps measured apart, wall and CPU (user +
//                system) seconds; and `geotrace expmap` end to end when --geotrace is given;
//   meshes       Spot (bundled) and the bunny (../shared) with fitted normals at R = 5h: time per
//                seed, rays, mapped and unmapped vertices per seed;
//   locality     time per seed against mesh size at R = 5h (icosphere levels 3 to 7);
//   memory       peak RSS of 10k and 100k seeds on the level-7 icosphere (163842 vertices), npy
//                output, each in a child process of its own.
//
//   bench_expmap [--quick] [--out FILE.json] [--geotrace BINARY] [--shared DIR]
// --quick: small workloads (the ctest smoke run).
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "geotrace/engine/directions.h"
#include "geotrace/engine/expmap.h"
#include "geotrace/engine/seed.h"
#include "geotrace/formats/expmap_writer.h"
#include "geotrace/mesh/io.h"
#include "geotrace/testing/meshes.h"
#include "machine.h"

using namespace geotrace;
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

double cpu_seconds(int who = RUSAGE_SELF) {
  rusage u{};
  getrusage(who, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}

Model sphere(int level) { return load_model("icosphere:" + std::to_string(level), {.normals = NormalSource::file}); }

std::vector<SurfacePoint> random_seeds(const Model& m, std::size_t count, std::uint64_t rng = 1) {
  std::vector<SurfacePoint> seeds;
  for (const std::uint32_t v : random_vertices(m.mesh(), std::min(count, m.mesh().vertex_count()), rng))
    seeds.push_back(vertex_point(m, v));
  return seeds;
}

std::vector<SurfacePoint> all_vertices(const Model& m) {
  std::vector<SurfacePoint> seeds;
  for (std::uint32_t v = 0; v < m.mesh().vertex_count(); ++v)
    if (m.mesh().is_referenced(Vertex{v})) seeds.push_back(vertex_point(m, v));
  return seeds;
}

// Every seed's uv against the exact log map of the unit sphere in the seed's frame.
nlohmann::json sphere_error(const Model& m, const std::vector<SurfacePoint>& seeds, const ExpMapOptions& options) {
  double sum = 0.0, max = 0.0;
  std::size_t mapped = 0, missed = 0, rays = 0, unmapped = 0;
  const auto start = Clock::now();
  compute_expmaps(m, seeds, options, [&](const SeedExpMap& map) {
    rays += std::size_t(map.directions);
    unmapped += map.unmapped;
    const Vec3 p = m.mesh().position(map.seed);
    std::vector<char> has(m.mesh().vertex_count(), 0);
    for (std::size_t i = 0; i < map.vertex.size(); ++i) {
      const Vec3 q = m.mesh().position(Vertex{map.vertex[i]});
      has[map.vertex[i]] = 1;
      const double rho = std::acos(std::clamp(dot(p, q), -1.0, 1.0));
      const Vec3 t = rho > 0.0 ? normalize(q - dot(p, q) * p) : Vec3{};
      const double error = std::hypot(map.uv[i][0] - rho * dot(t, map.frame.u), map.uv[i][1] - rho * dot(t, map.frame.v));
      max = std::max(max, error);
      sum += error;
      ++mapped;
    }
    for (std::size_t v = 0; v < has.size(); ++v)
      if (!has[v] && std::acos(std::clamp(dot(p, m.mesh().position(Vertex{std::uint32_t(v)})), -1.0, 1.0)) < 0.95 * options.radius)
        ++missed;
  });
  return {{"radius", options.radius},
          {"radius_in_h", options.radius / m.mean_edge_length()},
          {"rays_per_seed", double(rays) / double(seeds.size())},
          {"mean_error", sum / double(std::max<std::size_t>(mapped, 1))},
          {"max_error", max},
          {"mapped_per_seed", double(mapped) / double(seeds.size())},
          {"unmapped_per_seed", double(unmapped) / double(seeds.size())},
          {"missed_within_0.95R", missed},
          {"seconds", seconds_since(start)}};
}

// The maps of `seeds` written as the npy folder into a temporary folder; wall and CPU seconds.
nlohmann::json timed_npy(const Model& m, const std::vector<SurfacePoint>& seeds, ExpMapOptions options, int threads) {
  options.threads = threads;
  const fs::path folder = fs::temp_directory_path() / ("bench_expmap_" + std::to_string(::getpid()));
  fs::remove_all(folder);
  ExpMapInfo info{m.path(), std::vector<std::string>(seeds.size(), "seed"), options.radius, 0, "png1",
                  m.mean_edge_length() / 4};
  const double cpu0 = cpu_seconds();
  const auto start = Clock::now();
  std::size_t rays = 0, unmapped = 0;
  {
    ExpMapNpyWriter writer(folder.string(), info);
    compute_expmaps(m, seeds, options, [&](const SeedExpMap& map) {
      writer.write(map);
      rays += std::size_t(map.directions);
      unmapped += map.unmapped;
    });
    writer.finish();
  }
  const double wall = seconds_since(start), cpu = cpu_seconds() - cpu0;
  std::uintmax_t bytes = 0;
  for (const auto& e : fs::directory_iterator(folder)) bytes += e.file_size();
  std::size_t mapped = 0;
  {
    std::ifstream meta(folder / "meta.json");
    mapped = nlohmann::json::parse(meta)["mapped"].get<std::size_t>();
  }
  fs::remove_all(folder);
  const double n = double(seeds.size());
  return {{"threads", threads},
          {"seeds", seeds.size()},
          {"wall_seconds", wall},
          {"cpu_seconds", cpu},
          {"ms_per_seed_wall", 1e3 * wall / n},
          {"ms_per_seed_cpu", 1e3 * cpu / n},
          {"rays_per_seed", double(rays) / n},
          {"mapped_per_seed", double(mapped) / n},
          {"unmapped_per_seed", double(unmapped) / n},
          {"output_bytes", bytes}};
}

// `geotrace expmap ARGS` run as a child: wall and CPU (children's user + system) seconds.
nlohmann::json run_program(const std::string& binary, const std::string& args) {
  const double cpu0 = cpu_seconds(RUSAGE_CHILDREN);
  const auto start = Clock::now();
  const int status = std::system((binary + " " + args + " --quiet").c_str());
  return {{"command", "geotrace " + args},
          {"exit", WEXITSTATUS(status)},
          {"wall_seconds", seconds_since(start)},
          {"cpu_seconds", cpu_seconds(RUSAGE_CHILDREN) - cpu0}};
}

// Peak RSS of `work` run in a child process of its own (MiB), and its wall seconds.
nlohmann::json in_child(const std::function<void()>& work) {
  int pipe_fd[2];
  if (pipe(pipe_fd) != 0) return {{"error", "pipe"}};
  const auto start = Clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    close(pipe_fd[0]);
    work();
    const double rss = peak_rss_mib();
    if (write(pipe_fd[1], &rss, sizeof rss) != sizeof rss) _exit(2);
    _exit(0);
  }
  close(pipe_fd[1]);
  double rss = 0.0;
  const bool got = read(pipe_fd[0], &rss, sizeof rss) == sizeof rss;
  close(pipe_fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return {{"peak_rss_mib", got ? rss : -1.0}, {"wall_seconds", seconds_since(start)}, {"exit", WEXITSTATUS(status)}};
}

[[noreturn]] void usage(const std::string& why) {
  std::cerr << "bench_expmap: " << why << "\nusage: bench_expmap [--quick] [--out FILE.json] [--geotrace BINARY] [--shared DIR]\n";
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  std::string out = "bench/results/expmap.json", binary, shared = test::shared_mesh_folder();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    if (a == "--quick") quick = true;
    else if (a == "--out") out = value();
    else if (a == "--geotrace") binary = value();
    else if (a == "--shared") shared = value();
    else usage("unknown argument " + a);
  }
  nlohmann::json report = {{"machine", bench::machine_json()}, {"quick", quick}};
  const auto log = [](const std::string& what, const nlohmann::json& j) { std::cerr << what << ": " << j.dump() << "\n"; };

  // Accuracy and convergence on the 2562-vertex sphere.
  {
    const Model m4 = sphere(quick ? 3 : 4);
    const double h = m4.mean_edge_length();
    const std::vector<SurfacePoint> seeds = random_seeds(m4, quick ? 4 : 20);
    nlohmann::json accuracy = nlohmann::json::array();
    for (const double R : {1.0, 5 * h}) {
      accuracy.push_back(sphere_error(m4, seeds, {.radius = R}));
      log("accuracy", accuracy.back());
    }
    report["accuracy"] = {{"mesh", "icosphere level " + std::to_string(quick ? 3 : 4) + ", exact normals"},
                          {"vertices", m4.mesh().vertex_count()},
                          {"h", h},
                          {"seeds", seeds.size()},
                          {"targets", {{"mean_R1", 2e-4}, {"max_R1", 1e-3}, {"mean_R5h", 2e-5}}},
                          {"rows", accuracy}};
    nlohmann::json rays = nlohmann::json::array(), steps = nlohmann::json::array();
    for (const double R : {1.0, 5 * h})
      for (const int n : {8, 16, 32, 64, 128, 256}) {
        nlohmann::json row = sphere_error(m4, seeds, {.radius = R, .directions = n});
        row["directions"] = n;
        rays.push_back(row);
        log("rays", row);
      }
    for (const double R : {1.0, 5 * h}) {
      for (const double step : {0.5, 0.25, 0.125, 0.0625}) {
        ExpMapOptions o{.radius = R, .directions = 256};
        o.trace.control = StepControl::fixed;
        o.trace.step = Step::relative(step);
        nlohmann::json row = sphere_error(m4, seeds, o);
        row["step_in_h"] = step;
        steps.push_back(row);
        log("steps", row);
      }
      nlohmann::json row = sphere_error(m4, seeds, {.radius = R, .directions = 256});
      row["step_in_h"] = "auto";
      steps.push_back(row);
      log("steps", row);
    }
    report["convergence"] = {{"rays", rays}, {"steps_at_256_rays", steps}};
    nlohmann::json meshes = nlohmann::json::array();
    for (const int level : quick ? std::vector<int>{2, 3} : std::vector<int>{3, 4, 5}) {
      const Model m = sphere(level);
      nlohmann::json row = sphere_error(m, random_seeds(m, seeds.size()), {.radius = 1.0});
      row["level"] = level;
      row["vertices"] = m.mesh().vertex_count();
      meshes.push_back(row);
      log("mesh", row);
    }
    report["convergence"]["mesh_at_R1"] = meshes;
  }

  // Speed: every vertex of the level-5 sphere at R = 5h into the npy folder.
  {
    const int level = quick ? 3 : 5;
    const auto load_start = Clock::now();
    const double load_cpu0 = cpu_seconds();
    const Model m5 = sphere(level);
    const double load_wall = seconds_since(load_start), load_cpu = cpu_seconds() - load_cpu0;
    const std::vector<SurfacePoint> seeds = all_vertices(m5);
    const ExpMapOptions o{.radius = 5 * m5.mean_edge_length()};
    nlohmann::json runs = nlohmann::json::array();
    for (const int threads : {1, 2}) {
      runs.push_back(timed_npy(m5, seeds, o, threads));
      log("speed", runs.back());
    }
    const double t1 = runs[0]["wall_seconds"], t2 = runs[1]["wall_seconds"];
    report["speed"] = {{"mesh", "icosphere level " + std::to_string(level) + ", exact normals"},
                       {"vertices", m5.mesh().vertex_count()},
                       {"radius", o.radius},
                       {"radius_in_h", 5},
                       {"load_wall_seconds", load_wall},
                       {"load_cpu_seconds", load_cpu},
                       {"runs", runs},
                       {"speedup_2_threads", t1 / t2},
                       {"total_2_threads_with_load", t2 + load_wall},
                       {"targets", {{"total_2_threads_with_load", 3.0}, {"speedup_2_threads", 1.8}}}};
    if (!binary.empty()) {
      const fs::path folder = fs::temp_directory_path() / ("bench_expmap_cli_" + std::to_string(::getpid()));
      nlohmann::json cli = nlohmann::json::array();
      for (const int threads : {1, 2}) {
        cli.push_back(run_program(binary, "expmap icosphere:" + std::to_string(level) +
                                              " --normals file --all-vertices --radius 5h --threads " +
                                              std::to_string(threads) + " --out " + folder.string()));
        log("cli", cli.back());
      }
      fs::remove_all(folder);
      report["speed"]["program"] = cli;
    }
  }

  // Real meshes with fitted normals.
  {
    nlohmann::json rows = nlohmann::json::array();
    const std::vector<std::pair<std::string, std::string>> meshes{
        {"spot_low_resolution.obj", test::bundled_mesh("spot_low_resolution.obj")}, {"bunny.obj", shared + "/bunny.obj"}};
    for (const auto& [name, path] : meshes) {
      if (!fs::exists(path)) continue;
      const Model m = load_model(path, {.normals = NormalSource::fitted});
      const std::vector<SurfacePoint> seeds = random_seeds(m, quick ? 50 : 1000);
      nlohmann::json row = timed_npy(m, seeds, {.radius = 5 * m.mean_edge_length()}, 2);
      row["mesh"] = name;
      row["vertices"] = m.mesh().vertex_count();
      row["normals"] = "fitted";
      rows.push_back(row);
      log("mesh", row);
    }
    report["meshes_R5h"] = rows;
  }

  // Locality: time per seed against mesh size at fixed R / h.
  {
    nlohmann::json rows = nlohmann::json::array();
    for (const int level : quick ? std::vector<int>{2, 3, 4} : std::vector<int>{3, 4, 5, 6, 7}) {
      const Model m = sphere(level);
      nlohmann::json row = timed_npy(m, random_seeds(m, quick ? 50 : 500), {.radius = 5 * m.mean_edge_length()}, 1);
      row["level"] = level;
      row["vertices"] = m.mesh().vertex_count();
      rows.push_back(row);
      log("locality", row);
    }
    report["locality_R5h_1_thread"] = rows;
  }

  // Memory: 10k and 100k seeds on the level-7 sphere, each in a child process.
  {
    const int level = quick ? 4 : 7;
    nlohmann::json rows = nlohmann::json::array();
    for (const std::size_t count : quick ? std::vector<std::size_t>{100, 1000} : std::vector<std::size_t>{10000, 100000}) {
      nlohmann::json row = in_child([&] {
        const Model m = sphere(level);
        std::vector<SurfacePoint> seeds;
        seeds.reserve(count);
        const std::vector<SurfacePoint> all = all_vertices(m);
        for (std::size_t i = 0; i < count; ++i) seeds.push_back(all[(i * 7919) % all.size()]);
        timed_npy(m, seeds, {.radius = 5 * m.mean_edge_length()}, 2);
      });
      row["seeds"] = count;
      rows.push_back(row);
      log("memory", row);
    }
    // The model alone, for comparison.
    nlohmann::json model_only = in_child([&] { const Model m = sphere(level); });
    report["memory"] = {{"mesh", "icosphere level " + std::to_string(level)}, {"runs", rows}, {"model_only", model_only}};
    log("memory", report["memory"]);
  }

  fs::create_directories(fs::path(out).parent_path().empty() ? fs::path(".") : fs::path(out).parent_path());
  std::ofstream(out) << report.dump(2) << "\n";
  std::cerr << "bench_expmap: wrote " << out << "\n";
}
