// What a user waits for before the first path: `geotrace info` on a 1M-face torus OBJ, end to
// end (wall time and peak resident memory of the process), and each preprocessing phase alone
// (seconds, the heap it leaves allocated, the peak resident memory while it runs).
//
// The torus is bench_paper's largest preprocessing mesh (708 x 708 vertices, R = 3, r = 1:
// 1,002,528 faces), written as OBJ the way an exporter writes single precision: positions with
// 9 significant digits (`%.9g`, exact for a float), one `f a b c` per triangle: 41.5 MB, the
// issue's 42 MB file. A second file adds `vn` lines and `f a//a b//b c//c` faces (85 MB), what
// files exported with smooth normals hold. Also measured, as bench_paper does: make_model on the
// soup already in memory, on all cores (the "seconds per million faces" figure).
//
//   bench_preprocess [--quick] [--out FILE] [--geotrace PATH] [--dir DIR] [--keep]
//
// FILE defaults to bench/results/preprocess.json; PATH to the `geotrace` next to this program;
// DIR (where the OBJ files are written, then removed unless --keep) to the system's temporary
// folder. --quick
// uses an 89 x 89 torus (15,842 faces) and one run of each: a smoke run of a few seconds.
#include <fcntl.h>
#include <malloc.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "geotrace/engine/model.h"
#include "geotrace/mesh/generators.h"
#include "geotrace/mesh/io.h"
#include "geotrace/mesh/stats.h"
#include "machine.h"

using namespace geotrace;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

struct Config {
  int grid = 708;   // bench_paper's largest preprocessing torus: 1,002,528 faces
  int repeats = 3;  // best of: the machine is shared, single runs vary by up to 20%
  std::string out = "bench/results/preprocess.json";
  std::string geotrace;
  std::string dir = std::filesystem::temp_directory_path().string();
  bool keep = false;  // leave the OBJ files in `dir`
};

// ---------------------------------------------------------------------------------------------
// The OBJ files.

void append_number(std::string& s, double x) {
  char buf[32];
  // 9 significant digits: what `%.9g` prints, enough to round-trip a float.
  const auto end = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, 9).ptr;
  s.append(buf, end);
}

void append_index(std::string& s, std::uint32_t i, bool with_normal) {
  char buf[16];
  const auto end = std::to_chars(buf, buf + sizeof buf, i + 1).ptr;
  s.append(buf, end);
  if (with_normal) s.append("//").append(buf, end);
}

// The soup as OBJ text: `v` lines, with `vn` (one per vertex, the first corner normal seen)
// when `with_normals`, then one `f` per triangle.
std::string obj_text(const TriangleSoup& soup, bool with_normals) {
  std::vector<Vec3> vertex_normal(soup.positions.size());
  for (std::size_t c = 0; c < soup.corner_normals.size(); ++c) vertex_normal[soup.triangles[c / 3][c % 3]] = soup.corner_normals[c];
  std::string s;
  s.reserve(with_normals ? 90 * soup.triangles.size() : 45 * soup.triangles.size());
  s += "# bench_preprocess: " + soup.source + "\n";
  auto line = [&s](const char* key, const Vec3& p) {
    s += key;
    for (double x : {p.x, p.y, p.z}) s += ' ', append_number(s, x);
    s += '\n';
  };
  for (const Vec3& p : soup.positions) line("v", p);
  if (with_normals)
    for (const Vec3& n : vertex_normal) line("vn", n);
  for (const auto& t : soup.triangles) {
    s += 'f';
    for (std::uint32_t i : t) s += ' ', append_index(s, i, with_normals);
    s += '\n';
  }
  return s;
}

std::string write_obj(const Config& cfg, const TriangleSoup& soup, bool with_normals) {
  const std::string path = cfg.dir + "/bench_preprocess_torus" + std::to_string(cfg.grid) +
                           (with_normals ? "_vn" : "") + ".obj";
  const std::string text = obj_text(soup, with_normals);
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path);
  return path;
}

// ---------------------------------------------------------------------------------------------
// Memory.

double heap_bytes() {
  const struct mallinfo2 mi = mallinfo2();
  return double(mi.uordblks + mi.hblkhd);
}

// The kernel's peak resident set (VmHWM) of this process since the last reset_peak_resident().
double peak_resident_bytes() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmHWM:", 0) == 0) return 1024.0 * std::stod(line.substr(6));
  return 0.0;
}

// Writing 5 to clear_refs resets VmHWM to the current resident set (Linux 4.0 and later).
void reset_peak_resident() {
  malloc_trim(0);
  std::ofstream("/proc/self/clear_refs") << "5";
}

// ---------------------------------------------------------------------------------------------
// The phases, as load_model runs them, each alone.

// CPU time of all this process's threads (user + system), in seconds: less sensitive than wall
// time to other programs sharing the cores.
double cpu_seconds() {
  struct rusage u {};
  getrusage(RUSAGE_SELF, &u);
  auto s = [](const timeval& t) { return double(t.tv_sec) + 1e-6 * double(t.tv_usec); };
  return s(u.ru_utime) + s(u.ru_stime);
}

struct PhaseMeter {
  json phases = json::object();
  Clock::time_point t0;
  double heap0 = 0.0, cpu0 = 0.0, resident0 = 0.0;
  // Peaks are reported above the resident set at the start of a pass (what the bench itself
  // holds, the soup it generated, is not the loader's).
  void begin_pass() {
    reset_peak_resident();
    resident0 = peak_resident_bytes();
  }
  void start() {
    reset_peak_resident();
    heap0 = heap_bytes();
    cpu0 = cpu_seconds();
    t0 = Clock::now();
  }
  void stop(const std::string& name) {
    const double s = seconds_since(t0), cpu = cpu_seconds() - cpu0;
    json& p = phases[name];
    if (p.is_null() || s < p["seconds"].get<double>()) p["seconds"] = s;
    if (!p.contains("cpu_seconds") || cpu < p["cpu_seconds"].get<double>()) p["cpu_seconds"] = cpu;
    p["heap_bytes_added"] = heap_bytes() - heap0;
    p["peak_bytes_above_pass_start"] = peak_resident_bytes() - resident0;
  }
};

// One pass over every phase; the meter keeps each phase's best time.
void run_phases(const std::string& path, PhaseMeter& meter) {
  meter.begin_pass();
  meter.start();
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  meter.stop("read");
  meter.start();
  TriangleSoup soup = parse_obj(bytes, path);
  meter.stop("parse");
  std::string().swap(bytes);
  meter.start();
  validate_soup(soup);
  meter.stop("checks");
  meter.start();
  BuiltMesh built = build_halfedge_mesh(soup);
  meter.stop("build");
  meter.start();
  built.mesh.validate();
  const double h = compute_stats(built.mesh).mean_edge_length;
  meter.stop("mesh_checks");
  meter.start();
  const CornerNormals normals = compute_corner_normals(built.mesh, soup.corner_normals, NormalSource::automatic, path);
  meter.stop("normals");
  meter.start();
  const Png1Surface surface(built.mesh, normals);
  meter.stop("surface");
  meter.start();
  std::vector<std::array<std::uint32_t, 3>> triangles(built.mesh.face_count());
  for (std::size_t f = 0; f < triangles.size(); ++f)
    for (int i = 0; i < 3; ++i) triangles[f][i] = built.mesh.corners(Face{std::uint32_t(f)})[i].idx();
  const TriangleScene scene(built.mesh.positions(), triangles);
  meter.stop("bvh");
  if (!(h > 0.0) || surface.face_count() != triangles.size()) throw std::runtime_error("phases: wrong mesh");
}

// ---------------------------------------------------------------------------------------------
// `geotrace info` as a user runs it: a child process, its wall time and peak resident memory.

struct ProcessRun {
  double seconds = 0.0, cpu_seconds = 0.0, max_resident_bytes = 0.0;
};

ProcessRun run_info(const std::string& geotrace, const std::string& path) {
  // The child's ru_maxrss starts at this process's peak resident set (the kernel carries the
  // old mm's high-water mark over exec): reset ours to what we hold now, well below the child's.
  reset_peak_resident();
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  std::string command = geotrace, info = "info", file = path;
  char* args[] = {command.data(), info.data(), file.data(), nullptr};
  const auto t0 = Clock::now();
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, geotrace.c_str(), &actions, nullptr, args, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) throw std::runtime_error("cannot run " + geotrace);
  int status = 0;
  struct rusage usage {};
  if (wait4(pid, &status, 0, &usage) != pid) throw std::runtime_error("wait4 failed");
  const double s = seconds_since(t0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error(geotrace + " info " + path + " failed (status " + std::to_string(status) + ")");
  auto t = [](const timeval& v) { return double(v.tv_sec) + 1e-6 * double(v.tv_usec); };
  return {s, t(usage.ru_utime) + t(usage.ru_stime), 1024.0 * double(usage.ru_maxrss)};
}

json measure_file(const Config& cfg, const std::string& label, const std::string& path) {
  std::vector<double> walls;
  double wall = 1e300, cpu = 1e300, max_rss = 0.0;
  for (int r = 0; r < cfg.repeats; ++r) {
    const ProcessRun run = run_info(cfg.geotrace, path);
    walls.push_back(run.seconds);
    wall = std::min(wall, run.seconds);
    cpu = std::min(cpu, run.cpu_seconds);
    max_rss = std::max(max_rss, run.max_resident_bytes);
  }
  PhaseMeter meter;
  for (int r = 0; r < cfg.repeats; ++r) run_phases(path, meter);
  double sum = 0.0;
  for (const auto& [name, p] : meter.phases.items()) sum += p["seconds"].get<double>();
  std::cout << label << ": geotrace info " << wall << " s (" << cpu << " s CPU), " << max_rss / 1e6
            << " MB peak; phases alone " << sum << " s:";
  for (const auto& [name, p] : meter.phases.items()) std::cout << " " << name << " " << p["seconds"].get<double>();
  std::cout << std::endl;
  return {{"file", label},
          {"bytes", std::filesystem::file_size(path)},
          {"info_wall_s", wall},
          {"info_wall_s_runs", walls},
          {"info_cpu_s", cpu},
          {"info_max_resident_bytes", max_rss},
          {"phases", meter.phases},
          {"phases_sum_s", sum}};
}

// make_model on the soup in memory, all cores: bench_paper's preprocessing figure.
json make_model_row(const Config& cfg, const TriangleSoup& soup) {
  double best = 1e300;
  for (int r = 0; r < cfg.repeats; ++r) {
    const auto t0 = Clock::now();
    { const Model m = make_model(soup); }
    best = std::min(best, seconds_since(t0));
  }
  const double faces = double(soup.triangles.size());
  std::cout << "make_model (soup in memory): " << best << " s, " << best / (faces / 1e6) << " s per million faces"
            << std::endl;
  return {{"make_model_s", best}, {"make_model_s_per_million_faces", best / (faces / 1e6)}};
}

int usage() {
  std::cerr << "usage: bench_preprocess [--quick] [--out FILE] [--geotrace PATH] [--dir DIR] [--keep]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  Config cfg;
  cfg.geotrace = (std::filesystem::absolute(argv[0]).parent_path() / "geotrace").string();
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--quick") {
      cfg.grid = 89;
      cfg.repeats = 1;
    } else if (arg == "--keep") {
      cfg.keep = true;
    } else if ((arg == "--out" || arg == "--geotrace" || arg == "--dir") && i + 1 < argc) {
      (arg == "--out" ? cfg.out : arg == "--geotrace" ? cfg.geotrace : cfg.dir) = argv[++i];
    } else {
      return usage();
    }
  }
  try {
    const TriangleSoup soup = make_torus(cfg.grid, cfg.grid, 3.0, 1.0);
    json files = json::array();
    for (const bool with_normals : {false, true}) {
      const std::string path = write_obj(cfg, soup, with_normals);
      const std::string label = with_normals ? "torus OBJ with vn" : "torus OBJ";
      files.push_back(measure_file(cfg, label, path));
      if (!cfg.keep) std::filesystem::remove(path);
    }
    const json report = {{"benchmark", "preprocessing: geotrace info on a torus OBJ, and each phase alone"},
                         {"machine", bench::machine_json()},
                         {"quick", cfg.repeats == 1},
                         {"mesh", "torus " + std::to_string(cfg.grid) + "x" + std::to_string(cfg.grid) + ", R = 3, r = 1"},
                         {"faces", soup.triangles.size()},
                         {"vertices", soup.positions.size()},
                         {"repeats", cfg.repeats},
                         {"make_model", make_model_row(cfg, soup)},
                         {"files", files},
                         {"target_info_s", 2.0},
                         {"target_info_resident_bytes", 600e6},
                         {"target_make_model_s_per_million_faces", 0.7}};
    std::ofstream(cfg.out) << report.dump(2) << "\n";
    std::cout << "wrote " << cfg.out << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "bench_preprocess: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
