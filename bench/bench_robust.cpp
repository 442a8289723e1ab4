// Numerical robustness at scale (issue 8): random traces on every mesh of the shared folder and on
// generated non-orientable, closed and open ones, with both methods; every path is checked
// against the path contract (check_path, engine/check.h). Prints a table, writes per-mesh,
// per-method counts to JSON and exits 1 if any path failed a check. Without the shared folder it
// skips (exit 77, one line saying why), or fails if GEOTRACE_REQUIRE_SHARED=1 is set; --mesh gen:...
// alone needs no folder.
//
//   bench_robust [--traces N] [--quick] [--threads T] [--max-steps N] [--max-faces N]
//                [--rng-seed S] [--steps LO,HI] [--tolerances LO,HI] [--auto-share P]
//                [--out FILE.json] [--shared DIR]
//                [--mesh NAME]... [--method png1|straightest] [--allow KIND]...
//                [--no-repair-normals]
//   bench_robust --mesh NAME --method M --trace I     one trace: its inputs, its checks and
//                                                      the geotrace command that repeats it
//
// Defaults: 100000 traces per mesh and method, png1 max steps 1000, straightest max faces 20000,
// all cores, rng seed 1, no JSON (written again after every mesh, so a long run that is stopped
// keeps what it finished). --quick (the ctest): 150 traces, max steps 1000, max faces 5000.
// --allow KIND: failures of that kind are counted and printed but do not fail the run.
// --steps LO,HI: the png1 step range in units of h (default 0.015625,2).
// --tolerances LO,HI: the automatic step's tolerance range in units of h (default 1e-9,0.0001);
// --auto-share P: the share of png1 traces with the automatic step (default 0.25).
// --no-repair-normals: every mesh over its normals as chosen, without the repair (for the
// before/after comparison of docs/mathematics.md §3.4).
//
// Meshes: every .obj, .ply and .off of the shared folder (all loaded with split_nonmanifold,
// which changes nothing on a manifold mesh and mends the teapot), then gen:moebius (48 x 2,
// half-width 0.3), gen:klein_bottle (60 x 24), gen:hyperboloid (an open band, 8 x 16) and
// gen:disc (flat, open). make_rp2() is left out: its faces cut through the sphere it comes from,
// so it has no meaningful normals or smooth surface (every png1 path on it is degenerate).
//
// The workload. Trace i of a mesh draws its inputs from an RNG seeded with (rng seed, i) alone,
// so any thread count traces the same paths, and both methods trace the same seeds, directions
// and lengths:
//   seed       a vertex, a point of an edge or a point of a face (probability 1/3 each), uniform
//              over the vertices faces use / the edges, parameter uniform in [0, 1) / the faces,
//              uniform in the triangle; resolved as geotrace's v:, e: and f: seeds are;
//   direction  a uniform angle in [0, 360), through direction_at_angle and projected into
//              M-hat's tangent plane, as `geotrace trace --angle` does;
//   length     uniform in (0, 10 D], D the bounding-box diagonal;
//   step       log-uniform in [h/64, 2h] (--steps), h the mean edge length (png1 only);
//   options    png1 only: parametric projection with probability 1/4 (else the default normal
//              projection), the adaptive step with probability 1/8;
//   control    png1 only, drawn last: the automatic step (StepControl::automatic, no adaptive)
//              with probability 1/4 (--auto-share), its tolerance log-uniform in [1e-9 h, 1e-4 h]
//              (--tolerances), the range the Table 1 benchmark sweeps; its traces are also
//              counted on their own ("automatic" in the JSON, "auto" rows in the table).
// Every trace runs with TraceOptions::max_steps = the cap (max steps for png1, max faces for
// straightest, whose steps are faces crossed), so the run is bounded; a path stopped there ends
// with Termination::max_steps, a valid ending counted apart. Also counted apart: png1's fallback
// steps (GeodesicPath::fallback_steps, walks where no sectional step was found), per mesh and
// method, with the number of traces that took any.
//
// The checks: check_path (engine/check.h lists them, with their tolerances and the reasons), the
// failure kinds named as PathViolationKind's enumerators (bounce, surface_off, ...); and
//   exception          trace() threw: the inputs are valid, so it must not.
// Each failing trace is counted once per kind it fails. The run also reports the largest distance
// of a surface_xyz from M-hat seen (max_surface_gap, relative to D): round-off, at most 3.0e-15
// in results/robustness.json.
#include <tbb/enumerable_thread_specific.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <mutex>
#include <optional>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "geotrace/engine/check.h"
#include "geotrace/geotrace.h"
#include "geotrace/mesh/generators.h"
#include "geotrace/mesh/stats.h"
#include "geotrace/testing/meshes.h"
#include "machine.h"

using namespace geotrace;
using json = nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;
using Bary = std::array<double, 3>;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Kinds of failure: the path contract's (PathViolationKind), then a trace that threw.
constexpr std::size_t exception_thrown = path_violation_kind_count;
constexpr std::size_t kind_count = path_violation_kind_count + 1;

std::string kind_name(std::size_t k) { return k == exception_thrown ? "exception" : to_string(PathViolationKind(k)); }

struct Config {
  std::size_t traces = 100000;
  std::size_t max_steps = 1000, max_faces = 20000;
  std::uint32_t allowed = 0;  // bit per kind that does not fail the run
  std::array<double, 2> step_range{1.0 / 64, 2.0};  // png1 steps, in units of h
  std::array<double, 2> tolerance_range{1e-9, 1e-4};  // automatic steps' tolerances, in units of h
  double auto_share = 0.25;                           // png1 traces with the automatic step
  int threads = 0;
  std::uint64_t rng_seed = 1;
  bool quick = false;
  bool repair_normals = true;  // --no-repair-normals: the normals as chosen, folds and all
  std::string out, shared = test::shared_mesh_folder();
  std::vector<std::string> meshes;  // empty: all
  std::vector<Method> methods{Method::png1, Method::straightest};
  std::optional<std::size_t> single;  // --trace I
  std::size_t keep = 3;               // failing cases kept per mesh, method and kind
};

struct MeshCase {
  std::string name;     // file name, or gen:... for generated meshes
  std::string path;     // the file, empty for generated meshes
  bool split = false;   // loaded with split_nonmanifold (the teapot needs it)
  Model model;
  double diameter = 0.0;  // bounding-box diagonal D
  std::vector<std::uint32_t> vertices;  // the vertices faces use
};

// ---------------------------------------------------------------------------------------------
// The inputs of one trace.

struct Input {
  Seed seed;
  SurfacePoint start;
  double angle = 0.0;
  Vec3 direction;
  TraceOptions options;
};

// Uniform in [0, 1) from 53 random bits (the standard's distributions are not specified bit for bit).
double unit(std::mt19937_64& rng) { return double(rng() >> 11) * 0x1p-53; }

std::string number(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

std::size_t cap(const Config& cfg, Method method) { return method == Method::png1 ? cfg.max_steps : cfg.max_faces; }

Input make_input(const MeshCase& m, const Config& cfg, std::size_t index, Method method) {
  const std::uint64_t rng_seed = cfg.rng_seed;
  std::seed_seq seq{std::uint32_t(rng_seed), std::uint32_t(rng_seed >> 32), std::uint32_t(index), std::uint32_t(index >> 32)};
  std::mt19937_64 rng(seq);
  const HalfedgeMesh& mesh = m.model.mesh();
  Input in;
  switch (rng() % 3) {
    case 0: {
      const std::uint32_t v = m.vertices[rng() % m.vertices.size()];
      in.seed = {Seed::Kind::vertex, "v:" + std::to_string(v), {v, 0}, {}};
      break;
    }
    case 1: {
      const Halfedge h = HalfedgeMesh::halfedge(Edge{std::uint32_t(rng() % mesh.edge_count())});
      const std::uint32_t a = mesh.tail(h).idx(), b = mesh.tip(h).idx();
      const double t = unit(rng);
      in.seed = {Seed::Kind::edge, "e:" + std::to_string(a) + "," + std::to_string(b) + ":" + number(t), {a, b}, {t, 0, 0}};
      break;
    }
    default: {
      const std::uint32_t f = std::uint32_t(rng() % mesh.face_count());
      double u = unit(rng), v = unit(rng);
      if (u + v > 1.0) u = 1.0 - u, v = 1.0 - v;
      const Bary b{1.0 - u - v, u, v};
      in.seed = {Seed::Kind::face, "f:" + std::to_string(f) + ":" + number(b[0]) + "," + number(b[1]) + "," + number(b[2]),
                 {f, 0}, b};
    }
  }
  in.start = resolve_seed(mesh, in.seed);
  in.angle = 360.0 * unit(rng);
  const Vec3 n = m.model.surface().eval(in.start).normal;
  const Vec3 d = direction_at_angle(m.model, in.start, in.angle);
  in.direction = normalize(d - dot(d, n) * n);
  in.options.length = 10.0 * m.diameter * (1.0 - unit(rng));
  const double lo = std::log2(cfg.step_range[0]), hi = std::log2(cfg.step_range[1]);
  in.options.step = Step::absolute(m.model.mean_edge_length() * std::exp2(lo + (hi - lo) * unit(rng)));
  in.options.control = StepControl::fixed;
  in.options.projection = rng() % 4 == 0 ? Projection::parametric : Projection::normal;
  in.options.adaptive = rng() % 8 == 0;
  // Drawn last, so the draws above (and straightest's inputs) are those of the fixed-step mix.
  const double lo_tol = std::log(cfg.tolerance_range[0]), hi_tol = std::log(cfg.tolerance_range[1]);
  const bool automatic = unit(rng) < cfg.auto_share;
  const double tolerance = std::exp(lo_tol + (hi_tol - lo_tol) * unit(rng));
  if (method == Method::png1 && automatic) {
    in.options.control = StepControl::automatic;
    in.options.tolerance = Length::relative(tolerance);
    in.options.adaptive = false;
  }
  in.options.max_steps = cap(cfg, method);
  return in;
}

// ---------------------------------------------------------------------------------------------
// The checks.

struct Verdict {
  std::uint32_t kinds = 0;                      // bit per kind
  std::array<std::string, kind_count> details;  // the first explanation of each kind
  double surface_gap = 0.0;                     // largest M-hat distance seen, relative to D
  void fail(std::size_t k, const std::string& why) {
    if (!(kinds & (1u << k))) details[k] = kind_name(k) + ": " + why;
    kinds |= 1u << k;
  }
  std::string summary() const {
    std::string all;
    for (const std::string& d : details)
      if (!d.empty()) all += (all.empty() ? "" : "; ") + d;
    return all;
  }
};

Verdict check(const MeshCase& m, Method method, const Input& in, const GeodesicPath& path) {
  const PathCheck c = check_path(m.model, path, {.request = {method, in.start, in.direction, in.options}, .diameter = m.diameter});
  Verdict v;
  v.surface_gap = c.max_surface_gap;
  for (const PathViolation& violation : c.violations) v.fail(std::size_t(violation.kind), violation.description);
  return v;
}

// ---------------------------------------------------------------------------------------------
// Counting.

struct Failure {
  std::size_t index = 0;
  std::size_t kind = exception_thrown;
  std::string detail;
};

struct Counts {
  std::size_t traces = 0, steps = 0, points = 0, failed = 0, failing = 0;  // failing: a kind not allowed
  std::size_t fallback_steps = 0, fallback_traces = 0;  // png1 steps taken as walks (GeodesicPath::fallback_steps)
  std::array<std::size_t, 4> terminations{};
  std::array<std::size_t, kind_count> failures{};
  double max_trace_s = 0.0, max_surface_gap = 0.0;
  void add(const Counts& o) {
    traces += o.traces, steps += o.steps, points += o.points, failed += o.failed, failing += o.failing;
    fallback_steps += o.fallback_steps, fallback_traces += o.fallback_traces;
    for (std::size_t i = 0; i < 4; ++i) terminations[i] += o.terminations[i];
    for (std::size_t i = 0; i < kind_count; ++i) failures[i] += o.failures[i];
    max_trace_s = std::max(max_trace_s, o.max_trace_s);
    max_surface_gap = std::max(max_surface_gap, o.max_surface_gap);
  }
  // One trace's path (empty if it threw) and verdict.
  void count(const GeodesicPath& path, const Verdict& v, double seconds, std::uint32_t allowed) {
    max_trace_s = std::max(max_trace_s, seconds);
    ++traces;
    steps += path.steps;
    points += path.points.size();
    fallback_steps += path.fallback_steps;
    fallback_traces += path.fallback_steps > 0;
    if (!(v.kinds & (1u << exception_thrown))) ++terminations[std::size_t(path.termination) & 3];
    max_surface_gap = std::max(max_surface_gap, v.surface_gap);
    if (v.kinds == 0) return;
    ++failed;
    failing += (v.kinds & ~allowed) != 0;
    for (std::size_t k = 0; k < kind_count; ++k) failures[k] += (v.kinds >> k) & 1u;
  }
};

// A mesh and method's counts, and those of its traces with the automatic step (png1 only).
struct Tally {
  Counts all, automatic;
  void add(const Tally& o) { all.add(o.all), automatic.add(o.automatic); }
};

const char* method_name(Method m) { return m == Method::png1 ? "png1" : "straightest"; }

// The geotrace command that traces the same path (the bench's max-steps cap aside).
std::string command_line(const MeshCase& m, Method method, const Input& in) {
  if (m.path.empty()) return "";
  std::string c = "geotrace trace " + m.path + (m.split ? " --split-nonmanifold" : "") + " --seed " + in.seed.text +
                  " --angle " + number(in.angle) + " --length " + number(in.options.length) + " --method " + method_name(method);
  if (method == Method::png1 && in.options.control == StepControl::automatic) {
    c += " --step auto --tolerance " + number(in.options.tolerance.value) + "h";
    if (in.options.projection == Projection::parametric) c += " --projection parametric";
  } else if (method == Method::png1) {
    c += " --step " + number(in.options.step.value);
    if (in.options.projection == Projection::parametric) c += " --projection parametric";
    if (in.options.adaptive) c += " --adaptive";
  }
  return c;
}

json vec_json(const Vec3& v) { return json::array({v.x, v.y, v.z}); }

json failure_json(const MeshCase& m, Method method, const Config& cfg, const Failure& f) {
  const Input in = make_input(m, cfg, f.index, method);
  return {{"mesh", m.name},
          {"method", method_name(method)},
          {"trace", f.index},
          {"kind", kind_name(f.kind)},
          {"detail", f.detail},
          {"seed", in.seed.text},
          {"start_face", in.start.face.idx()},
          {"start_bary", in.start.bary},
          {"angle", in.angle},
          {"direction", vec_json(in.direction)},
          {"length", in.options.length},
          {"step", in.options.step.value},
          {"projection", in.options.projection == Projection::normal ? "normal" : "parametric"},
          {"adaptive", in.options.adaptive},
          {"control", in.options.control == StepControl::automatic ? "automatic" : "fixed"},
          {"tolerance_in_h", in.options.tolerance.value},
          {"repeat", "bench_robust --mesh " + m.name + " --method " + method_name(method) + " --trace " + std::to_string(f.index) +
                         " --rng-seed " + std::to_string(cfg.rng_seed) + " --max-steps " + std::to_string(cfg.max_steps) +
                         " --max-faces " + std::to_string(cfg.max_faces) + " --steps " + number(cfg.step_range[0]) + "," +
                         number(cfg.step_range[1]) +
                         " --tolerances " + number(cfg.tolerance_range[0]) + "," + number(cfg.tolerance_range[1]) +
                         " --auto-share " + number(cfg.auto_share)},
          {"geotrace", command_line(m, method, in)}};
}

// Traces 0 .. n - 1 of one mesh with one method.
Tally run(const MeshCase& m, Method method, const Config& cfg, std::vector<Failure>& kept) {
  tbb::enumerable_thread_specific<Tally> local;
  std::mutex mutex;
  std::array<std::vector<Failure>, kind_count> by_kind;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cfg.traces, 16), [&](const tbb::blocked_range<std::size_t>& r) {
    Tally& c = local.local();
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const Input in = make_input(m, cfg, i, method);
      const auto t0 = Clock::now();
      Verdict v;
      GeodesicPath path;
      try {
        path = trace(m.model, method, in.start, in.direction, in.options);
        v = check(m, method, in, path);
      } catch (const std::exception& e) {
        v.fail(exception_thrown, e.what());
      }
      const double seconds = seconds_since(t0);
      c.all.count(path, v, seconds, cfg.allowed);
      if (in.options.control == StepControl::automatic) c.automatic.count(path, v, seconds, cfg.allowed);
      if (v.kinds == 0) continue;
      std::lock_guard lock(mutex);
      for (std::size_t k = 0; k < kind_count; ++k) {
        if (!(v.kinds & (1u << k))) continue;
        auto& list = by_kind[k];
        list.push_back({i, k, v.details[k]});
        // The smallest indices stay: the same cases whatever the thread count.
        std::sort(list.begin(), list.end(), [](const Failure& a, const Failure& b) { return a.index < b.index; });
        if (list.size() > cfg.keep) list.resize(cfg.keep);
      }
    }
  });
  Tally total;
  for (const Tally& c : local) total.add(c);
  for (const auto& list : by_kind) kept.insert(kept.end(), list.begin(), list.end());
  return total;
}

// ---------------------------------------------------------------------------------------------
// The meshes.

MeshCase prepare(std::string name, std::string path, bool split, Model model) {
  MeshCase m{std::move(name), std::move(path), split, std::move(model), 0.0, {}};
  const MeshStats s = compute_stats(m.model.mesh());
  m.diameter = norm(s.bbox_max - s.bbox_min);
  for (std::uint32_t v = 0; v < m.model.mesh().vertex_count(); ++v)
    if (m.model.mesh().is_referenced(Vertex{v})) m.vertices.push_back(v);
  return m;
}

std::vector<std::string> mesh_names(const Config& cfg) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(cfg.shared)) {
    const std::string ext = e.path().extension().string();
    if (e.is_regular_file() && (ext == ".obj" || ext == ".ply" || ext == ".off")) names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  for (const char* g : {"gen:moebius", "gen:klein_bottle", "gen:hyperboloid", "gen:disc"}) names.push_back(g);
  if (!cfg.meshes.empty())
    names.erase(std::remove_if(names.begin(), names.end(),
                               [&](const std::string& n) { return std::find(cfg.meshes.begin(), cfg.meshes.end(), n) == cfg.meshes.end(); }),
                names.end());
  return names;
}

MeshCase load(const Config& cfg, const std::string& name) {
  const LoadOptions generated{.repair_normals = cfg.repair_normals};
  if (name == "gen:moebius") return prepare(name, "", false, make_model(make_moebius(48, 0.3), generated));
  if (name == "gen:klein_bottle") return prepare(name, "", false, make_model(make_klein_bottle(60, 24), generated));
  if (name == "gen:hyperboloid") return prepare(name, "", false, make_model(make_hyperboloid(8, 16, 2.0, 4.0), generated));
  if (name == "gen:disc") return prepare(name, "", false, make_model(make_disc(8, 24), generated));
  const std::string path = cfg.shared + "/" + name;
  // Splitting changes nothing on a manifold mesh; the teapot has 38 non-manifold vertices.
  return prepare(name, path, true, load_model(path, {.split_nonmanifold = true, .repair_normals = cfg.repair_normals}));
}

using bench::machine_json;

[[noreturn]] void usage(const std::string& why) {
  std::cerr << "bench_robust: " << why
            << "\nusage: bench_robust [--traces N] [--quick] [--threads T] [--max-steps N] [--max-faces N] [--rng-seed S]"
               " [--steps LO,HI] [--tolerances LO,HI] [--auto-share P] [--out FILE.json] [--shared DIR] [--mesh NAME]... [--method png1|straightest] [--allow KIND]..."
               " [--trace I] [--no-repair-normals]\n";
  std::exit(2);
}

// --steps or --tolerances LO,HI: 0 < LO <= HI, in units of h.
std::array<double, 2> range(const std::string& option, const std::string& v) {
  const std::size_t comma = v.find(',');
  std::array<double, 2> r{};
  try {
    r = {std::stod(v.substr(0, comma)), std::stod(v.substr(comma + 1))};
  } catch (const std::exception&) {
    usage(option + " '" + v + "': expected LO,HI in units of h");
  }
  if (comma == std::string::npos || !(r[0] > 0.0) || !(r[1] >= r[0]) || !std::isfinite(r[1]))
    usage(option + " '" + v + "': expected 0 < LO <= HI, in units of h");
  return r;
}

Config parse(int argc, char** argv) {
  Config cfg;
  bool traces_given = false, steps_given = false, faces_given = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    auto count = [&]() -> std::size_t {
      const std::string v = value();
      std::size_t used = 0;
      unsigned long long n = 0;
      try {
        n = std::stoull(v, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != v.size() || v.empty() || v[0] == '-') usage(a + " '" + v + "': expected a count");
      return std::size_t(n);
    };
    if (a == "--traces") cfg.traces = count(), traces_given = true;
    else if (a == "--max-steps") cfg.max_steps = count(), steps_given = true;
    else if (a == "--max-faces") cfg.max_faces = count(), faces_given = true;
    else if (a == "--allow") {
      const std::string name = value();
      std::size_t k = 0;
      while (k < kind_count && kind_name(k) != name) ++k;
      if (k == kind_count) usage("--allow '" + name + "': not a kind of failure");
      cfg.allowed |= 1u << k;
    }
    else if (a == "--threads") cfg.threads = int(count());
    else if (a == "--rng-seed") cfg.rng_seed = count();
    else if (a == "--trace") cfg.single = count();
    else if (a == "--quick") cfg.quick = true;
    else if (a == "--no-repair-normals") cfg.repair_normals = false;
    else if (a == "--steps") cfg.step_range = range(a, value());
    else if (a == "--tolerances") cfg.tolerance_range = range(a, value());
    else if (a == "--auto-share") {
      const std::string v = value();
      try {
        cfg.auto_share = std::stod(v);
      } catch (const std::exception&) {
        cfg.auto_share = -1.0;
      }
      if (!(cfg.auto_share >= 0.0 && cfg.auto_share <= 1.0)) usage("--auto-share '" + v + "': expected a number in [0, 1]");
    }
    else if (a == "--out") cfg.out = value();
    else if (a == "--shared") cfg.shared = value();
    else if (a == "--mesh") cfg.meshes.push_back(value());
    else if (a == "--method") {
      const std::string m = value();
      if (m != "png1" && m != "straightest") usage("--method '" + m + "': expected png1 or straightest");
      cfg.methods = {m == "png1" ? Method::png1 : Method::straightest};
    } else
      usage("unknown option '" + a + "'");
  }
  if (cfg.quick && !traces_given) cfg.traces = 150;
  if (cfg.quick && !steps_given) cfg.max_steps = 1000;
  if (cfg.quick && !faces_given) cfg.max_faces = 5000;
  if (cfg.max_steps == 0 || cfg.max_faces == 0) usage("--max-steps and --max-faces must be positive");
  if (cfg.single && (cfg.meshes.size() != 1 || cfg.methods.size() != 1)) usage("--trace needs one --mesh and one --method");
  return cfg;
}

// --trace I: one trace in full.
int run_single(const Config& cfg) {
  const MeshCase m = load(cfg, cfg.meshes[0]);
  const Method method = cfg.methods[0];
  const Input in = make_input(m, cfg, *cfg.single, method);
  std::cout.precision(17);
  std::cout << "mesh " << m.name << ", " << method_name(method) << ", trace " << *cfg.single << "\n  seed " << in.seed.text
            << " -> face " << in.start.face.idx() << " (" << in.start.bary[0] << ", " << in.start.bary[1] << ", " << in.start.bary[2]
            << ")\n  angle " << in.angle << ", direction (" << in.direction.x << ", " << in.direction.y << ", " << in.direction.z
            << ")\n  length " << in.options.length << ", step " << in.options.step.value << ", projection "
            << (in.options.projection == Projection::normal ? "normal" : "parametric") << (in.options.adaptive ? ", adaptive" : "")
            << (in.options.control == StepControl::automatic ? ", automatic step, tolerance " + number(in.options.tolerance.value) + "h" : "")
            << ", max steps " << in.options.max_steps << "\n";
  if (!m.path.empty()) std::cout << "  " << command_line(m, method, in) << "\n";
  Verdict v;
  try {
    const GeodesicPath path = trace(m.model, method, in.start, in.direction, in.options);
    std::cout << "  " << to_string(path.termination) << ", " << path.steps << " steps, " << path.points.size() << " points, length "
              << path.length_surface << (path.message.empty() ? "" : ": " + path.message)
              << (path.fallback_steps ? ", " + std::to_string(path.fallback_steps) + " fallback steps" : "") << "\n";
    v = check(m, method, in, path);
  } catch (const std::exception& e) {
    v.fail(exception_thrown, e.what());
  }
  std::cout << "  " << (v.kinds == 0 ? std::string("all checks pass") : v.summary()) << "\n";
  return v.kinds == 0 ? 0 : 1;
}

json terminations_json(const Counts& c) {
  return {{"length", c.terminations[0]}, {"boundary", c.terminations[1]}, {"max_steps", c.terminations[2]},
          {"degenerate", c.terminations[3]}};
}

json failures_json(const Counts& c) {
  json fails = json::object();
  for (std::size_t k = 0; k < kind_count; ++k)
    if (c.failures[k]) fails[kind_name(k)] = c.failures[k];
  return fails;
}

json counts_json(const Counts& c) {
  return {{"traces", c.traces},
          {"steps", c.steps},
          {"fallback_steps", c.fallback_steps},
          {"fallback_traces", c.fallback_traces},
          {"points", c.points},
          {"terminations", terminations_json(c)},
          {"failed_traces", c.failed},
          {"failed_traces_not_allowed", c.failing},
          {"failures", failures_json(c)},
          {"max_trace_s", c.max_trace_s},
          {"max_surface_gap", c.max_surface_gap}};
}

// A mesh and method's JSON: all its traces, and (png1) those with the automatic step apart.
json method_json(const Tally& t, Method method, double time) {
  json j = counts_json(t.all);
  j["time_s"] = time;
  if (method == Method::png1) j["automatic"] = counts_json(t.automatic);
  return j;
}

void print_row(const std::string& mesh, const char* method, const Counts& c, double time) {
  std::printf("%-24s %-11s %7zu %10zu %8zu %7zu %8zu %8zu %6zu %6zu %7.1f\n", mesh.c_str(), method, c.traces, c.steps,
              c.fallback_steps, c.terminations[0], c.terminations[1], c.terminations[2], c.terminations[3], c.failed, time);
}

// The whole report, rewritten after every mesh.
void write_report(const Config& cfg, int threads, const Tally& tally, double time, bool complete, const json& meshes,
                  const json& failures) {
  const Counts& grand = tally.all;
  json allowed = json::array();
  for (std::size_t k = 0; k < kind_count; ++k)
    if (cfg.allowed & (1u << k)) allowed.push_back(kind_name(k));
  const json doc = {{"benchmark", "robustness: random traces on every mesh, both methods, every path checked"},
                    {"machine", machine_json()},
                    {"config",
                     {{"traces_per_mesh_and_method", cfg.traces},
                      {"png1_max_steps", cfg.max_steps},
                      {"straightest_max_faces", cfg.max_faces},
                      {"rng_seed", cfg.rng_seed},
                      {"png1_steps_in_h", cfg.step_range},
                      {"png1_automatic_share", cfg.auto_share},
                      {"png1_automatic_tolerances_in_h", cfg.tolerance_range},
                      {"threads", threads},
                      {"quick", cfg.quick},
                      {"repair_normals", cfg.repair_normals},
                      {"allowed", allowed},
                      {"bary_tolerance", path_check::png1_bary},
                      {"surface_tolerance_times_diameter", path_check::surface}}},
                    {"complete", complete},
                    {"totals",
                     {{"traces", grand.traces},
                      {"steps", grand.steps},
                      {"fallback_steps", grand.fallback_steps},
                      {"fallback_traces", grand.fallback_traces},
                      {"failed_traces", grand.failed},
                      {"failed_traces_not_allowed", grand.failing},
                      {"failures", failures_json(grand)},
                      {"terminations", terminations_json(grand)},
                      {"automatic", counts_json(tally.automatic)},
                      {"time_s", time}}},
                    {"meshes", meshes},
                    {"failing_cases", failures}};
  const std::string temp = cfg.out + ".tmp";
  {
    std::ofstream out(temp);
    out << doc.dump(1) << "\n";
    if (!out) {
      std::fprintf(stderr, "bench_robust: %s: cannot write\n", cfg.out.c_str());
      std::exit(1);
    }
  }
  std::filesystem::rename(temp, cfg.out);
}

// Meshes from the shared folder need it: without it one line says why, then the run is skipped
// (exit 77, a ctest skip), or fails when GEOTRACE_REQUIRE_SHARED=1 is set.
void require_shared_folder(const Config& cfg) {
  const bool files = cfg.meshes.empty() ||
                     std::any_of(cfg.meshes.begin(), cfg.meshes.end(), [](const std::string& n) { return n.rfind("gen:", 0) != 0; });
  if (!files || test::shared_meshes_present(cfg.shared)) return;
  const bool required = test::shared_meshes_required();
  std::printf("bench_robust: %s%s\n", required ? "" : "SKIPPED: ", test::missing_shared_meshes(cfg.shared).c_str());
  std::exit(required ? 1 : test::skip_exit_code);
}

}  // namespace

int main(int argc, char** argv) {
  const Config cfg = parse(argc, argv);
  require_shared_folder(cfg);
  if (cfg.single) return run_single(cfg);
  const int threads = cfg.threads > 0 ? cfg.threads : tbb::info::default_concurrency();
  tbb::task_arena arena(threads);
  json meshes = json::array(), failures = json::array();
  Tally grand;
  const auto start = Clock::now();
  std::printf("%-24s %-11s %7s %10s %8s %7s %8s %8s %6s %6s %7s\n", "mesh", "method", "traces", "steps", "fallback", "length",
              "boundary", "maxsteps", "degen", "failed", "time s");
  const std::vector<std::string> names = mesh_names(cfg);
  for (const std::string& name : names) {
    std::optional<MeshCase> loaded;
    try {
      loaded.emplace(load(cfg, name));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_robust: %s: %s\n", name.c_str(), e.what());
      return 1;
    }
    MeshCase& m = *loaded;
    const MeshStats s = compute_stats(m.model.mesh());
    json row = {{"mesh", m.name},
                {"vertices", s.referenced_vertices},
                {"faces", s.faces},
                {"boundary_edges", s.boundary_edges},
                {"orientable", s.orientable},
                {"vertices_split", m.model.report().vertices_split},
                {"crease_edges", m.model.surface().crease_edges()},
                {"folded_corners", m.model.surface().folded_corners()},
                {"h", m.model.mean_edge_length()},
                {"diameter", m.diameter}};
    for (const Method method : cfg.methods) {
      std::vector<Failure> kept;
      const auto t0 = Clock::now();
      Tally c;
      arena.execute([&] { c = run(m, method, cfg, kept); });
      const double time = seconds_since(t0);
      grand.add(c);
      row[method_name(method)] = method_json(c, method, time);
      for (const Failure& f : kept) failures.push_back(failure_json(m, method, cfg, f));
      print_row(m.name, method_name(method), c.all, time);
      if (method == Method::png1) print_row("", "  of it auto", c.automatic, 0.0);
      for (const Failure& f : kept) std::printf("    trace %zu: %s\n", f.index, f.detail.c_str());
      std::fflush(stdout);
    }
    meshes.push_back(std::move(row));
    if (!cfg.out.empty()) write_report(cfg, threads, grand, seconds_since(start), name == names.back(), meshes, failures);
  }
  const Counts& all = grand.all;
  std::printf("total: %zu traces, %zu steps (%zu fallback steps in %zu traces), %zu failed (%zu of a kind not allowed), %.1f s on %d threads\n",
              all.traces, all.steps, all.fallback_steps, all.fallback_traces, all.failed, all.failing, seconds_since(start), threads);
  std::printf("of them png1 with the automatic step: %zu traces, %zu steps, %zu failed (%zu of a kind not allowed)\n",
              grand.automatic.traces, grand.automatic.steps, grand.automatic.failed, grand.automatic.failing);
  return all.failing == 0 ? 0 : 1;
}
