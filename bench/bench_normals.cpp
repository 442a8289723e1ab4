// Benchmark of the vertex normals (issue 15): M-hat's mean distance from the sampled smooth
// surface over exact, Voronoi and fitted normals on meshes written without normals, the order
// under refinement, the cost of the normals on a million faces, the bare sphere's geodesics, and
// on the real meshes of ../shared/data/meshes how far fitted normals move from Voronoi ones, how
// many vertices fall back and how the traced paths change. Writes JSON (argv[1], default
// bench/results/normals.json); summarize.py tabulates it.
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <string>

#include "geotrace/engine/batch.h"
#include "geotrace/engine/directions.h"
#include "geotrace/engine/model.h"
#include "geotrace/engine/seed.h"
#include "geotrace/mesh/errors.h"
#include "geotrace/mesh/build.h"
#include "geotrace/mesh/generators.h"
#include "geotrace/mesh/io.h"
#include "geotrace/mesh/normal_fit.h"
#include "geotrace/mesh/normals.h"
#include "geotrace/testing/meshes.h"
#include "geotrace/testing/reference_geodesic.h"
#include "geotrace/testing/surface_accuracy.h"
#include "machine.h"

using namespace geotrace;
using nlohmann::json;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}



json fallback_reasons(const CornerNormals& n) {
  json r = json::object();
  for (std::size_t k = 1; k < fit_fallback_reasons; ++k) r[to_string(FitFallback(k))] = n.fit_fallbacks[k];
  return r;
}

json accuracy_rows() {
  struct Case {
    std::string name;
    TriangleSoup soup;
    test::ImplicitSurface surface;
  };
  std::vector<Case> cases = {
      {"icosphere 642 V", make_icosphere(3), test::unit_sphere()},
      {"icosphere 2562 V", make_icosphere(4), test::unit_sphere()},
      {"icosphere 10242 V", make_icosphere(5), test::unit_sphere()},
      {"icosphere 642 V jittered by h/4", test::jittered_icosphere(), test::unit_sphere()},
      {"ellipsoid 760 F (2, 2, 3)", make_ellipsoid(20, 20, 2, 2, 3), test::ellipsoid(2, 2, 3)},
      {"torus 600 F (0.75, 0.25)", make_torus(25, 12, 0.75, 0.25), test::torus(0.75, 0.25)},
      {"hyperboloid 900 F (open)", make_hyperboloid(30, 15, 0.5, 1.0), test::hyperboloid(0.5, 1.0)},
  };
  json rows = json::array();
  for (Case& c : cases) {
    const BuiltMesh b = build_halfedge_mesh(c.soup, {});
    const CornerNormals fitted = compute_corner_normals(b.mesh, {}, NormalSource::fitted, c.name);
    const double exact = test::mean_surface_distance(b.mesh, compute_corner_normals(b.mesh, c.soup.corner_normals, NormalSource::file, ""), c.surface);
    const double voronoi = test::mean_surface_distance(b.mesh, compute_corner_normals(b.mesh, {}, NormalSource::voronoi, ""), c.surface);
    const double fit = test::mean_surface_distance(b.mesh, fitted, c.surface);
    rows.push_back({{"mesh", c.name}, {"faces", b.mesh.face_count()}, {"exact", exact}, {"voronoi", voronoi},
                    {"fitted", fit}, {"voronoi_over_exact", voronoi / exact}, {"fitted_over_exact", fit / exact},
                    {"fit_fallbacks", fitted.fit_fallback_vertices()}});
    std::cout << c.name << ": exact " << exact << ", voronoi " << voronoi << ", fitted " << fit << "\n";
  }
  return rows;
}

// Seconds of compute_corner_normals on `threads` threads, best of 3.
double normals_seconds(const HalfedgeMesh& mesh, NormalSource source, int threads) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  double best = 1e300;
  for (int r = 0; r < 3; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const CornerNormals n = compute_corner_normals(mesh, {}, source, "");
    best = std::min(best, seconds_since(t0));
    if (n.corner_count() != 3 * mesh.face_count()) std::abort();
  }
  return best;
}

json cost() {
  const TriangleSoup soup = make_torus(708, 708, 3.0, 1.0);
  const BuiltMesh b = build_halfedge_mesh(soup, {});
  json j = {{"mesh", "torus 708x708"}, {"faces", b.mesh.face_count()}, {"target_fitted_s_2_threads", 0.3}};
  for (const auto& [name, source] : {std::pair{"voronoi", NormalSource::voronoi}, std::pair{"fitted", NormalSource::fitted}})
    for (int threads : {1, 2}) {
      const double s = normals_seconds(b.mesh, source, threads);
      j[std::string(name) + "_s_" + std::to_string(threads) + (threads == 1 ? "_thread" : "_threads")] = s;
      std::cout << name << " normals, " << threads << " thread(s): " << s << " s\n";
    }
  return j;
}

// Mean distance of the png1 paths' step points from their great circles on the bare 642-vertex
// icosphere (the seed paper's workload: 100 random vertices x 60 directions, L = sqrt 3, h/16).
double sphere_deviation(NormalSource source) {
  TriangleSoup soup = make_icosphere(3);  // with its exact normals as file normals
  if (source != NormalSource::file) soup.corner_normals.clear();
  const Model m = make_model(std::move(soup), LoadOptions{.normals = source});
  std::vector<SurfacePoint> starts;
  for (const std::uint32_t v : random_vertices(m.mesh(), 100, 1)) starts.push_back(vertex_point(m, v));
  const JobGrid jobs(m, starts, DirectionSet{.evenly = 60});
  BatchOptions options;
  options.trace.length = std::sqrt(3.0);
  options.trace.control = StepControl::fixed;  // h/16, as its results were recorded
  double sum = 0.0;
  std::size_t count = 0;
  trace_batch(m, jobs.size(), [&](std::size_t i) { return jobs(i); }, options,
              [&](std::size_t, const BatchJob& job, GeodesicPath&& path) {
                const Vec3 s = m.mesh().position(job.start);
                const Vec3 plane = normalize(cross(s, job.direction));
                for (const PathPoint& p : path.points)
                  if (!p.crossing) sum += std::abs(dot(p.surface_xyz, plane)), ++count;
              });
  return sum / double(count);
}

// On one real mesh: fitted against Voronoi normals, and the same paths traced over both.
json real_mesh(const std::string& folder, const std::string& file) {
  const Model voronoi = load_model(folder + "/" + file, LoadOptions{.normals = NormalSource::voronoi, .normalize = true, .split_nonmanifold = true});
  const Model fitted = load_model(folder + "/" + file, LoadOptions{.normals = NormalSource::fitted, .normalize = true, .split_nonmanifold = true});
  const HalfedgeMesh& mesh = fitted.mesh();
  double sum = 0.0, worst = 0.0;
  std::vector<double> angles;
  for (std::uint32_t f = 0; f < mesh.face_count(); ++f)
    for (int i = 0; i < 3; ++i) {
      const Vec3 &a = fitted.normals().at(Face(f), i), &b = voronoi.normals().at(Face(f), i);
      angles.push_back(std::atan2(norm(cross(a, b)), dot(a, b)) * 180 / std::numbers::pi);
    }
  for (const double a : angles) sum += a, worst = std::max(worst, a);
  std::sort(angles.begin(), angles.end());
  // 20 random vertices x 12 directions, 10 h long, h/16, over both normal fields.
  const std::size_t seeds = std::min<std::size_t>(20, mesh.vertex_count());
  std::vector<SurfacePoint> starts;
  for (const std::uint32_t v : random_vertices(mesh, seeds, 1)) starts.push_back(vertex_point(fitted, v));
  struct Tally {
    std::size_t fallback_steps = 0, degenerate = 0, boundary = 0;
    std::vector<Vec3> ends;
  };
  const auto traced = [&](const Model& m) {
    Tally t;
    const JobGrid jobs(m, starts, DirectionSet{.evenly = 12});
    BatchOptions options;
    options.trace.length = 10 * m.mean_edge_length();
    options.trace.control = StepControl::fixed;  // h/16, as its results were recorded
    trace_batch(m, jobs.size(), [&](std::size_t i) { return jobs(i); }, options,
                [&](std::size_t, const BatchJob&, GeodesicPath&& p) {
                  t.fallback_steps += p.fallback_steps;
                  t.degenerate += p.termination == Termination::degenerate;
                  t.boundary += p.termination == Termination::boundary;
                  t.ends.push_back(p.points.back().xyz);
                });
    return t;
  };
  const Tally tv = traced(voronoi), tf = traced(fitted);
  double end_gap = 0.0;
  for (std::size_t i = 0; i < tv.ends.size(); ++i) end_gap += norm(tv.ends[i] - tf.ends[i]);
  end_gap /= double(tv.ends.size()) * fitted.mean_edge_length();
  json j = {{"mesh", file},
            {"vertices", mesh.vertex_count()},
            {"faces", mesh.face_count()},
            {"angle_mean_deg", sum / double(angles.size())},
            {"angle_p99_deg", angles[angles.size() * 99 / 100]},
            {"angle_max_deg", worst},
            {"fit_fallbacks", fitted.normals().fit_fallback_vertices()},
            {"fit_fallback_reasons", fallback_reasons(fitted.normals())},
            {"paths", tv.ends.size()},
            {"fallback_steps_voronoi", tv.fallback_steps},
            {"fallback_steps_fitted", tf.fallback_steps},
            {"degenerate_voronoi", tv.degenerate},
            {"degenerate_fitted", tf.degenerate},
            {"boundary_voronoi", tv.boundary},
            {"boundary_fitted", tf.boundary},
            {"mean_end_gap_h", end_gap}};
  std::cout << file << ": " << j.dump() << "\n";
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string out = argc > 1 ? argv[1] : "bench/results/normals.json";
  const std::string shared = argc > 2 ? argv[2] : test::shared_mesh_folder();
  json doc = {{"benchmark", "vertex normals: exact, Voronoi, fitted"}, {"machine", bench::machine_json()}};
  doc["accuracy"] = accuracy_rows();
  doc["sphere_h16_deviation"] = {{"exact", sphere_deviation(NormalSource::file)},
                                 {"voronoi", sphere_deviation(NormalSource::voronoi)},
                                 {"fitted", sphere_deviation(NormalSource::fitted)},
                                 {"target_fitted", 3e-5}};
  std::cout << "sphere h/16: " << doc["sphere_h16_deviation"].dump() << "\n";
  doc["cost"] = cost();
  json real = json::array();
  if (std::filesystem::is_directory(shared)) {
    std::vector<std::string> files;
    for (const auto& e : std::filesystem::directory_iterator(shared)) {
      const std::string ext = e.path().extension().string();
      if (e.is_regular_file() && (ext == ".obj" || ext == ".ply" || ext == ".off")) files.push_back(e.path().filename().string());
    }
    std::sort(files.begin(), files.end());
    for (const std::string& f : files) {
      try {
        real.push_back(real_mesh(shared, f));
      } catch (const Error& e) {
        real.push_back({{"mesh", f}, {"error", e.what()}});
      }
    }
  }
  doc["real_meshes"] = real;
  std::ofstream(out) << doc.dump(2) << "\n";
  std::cout << "wrote " << out << "\n";
}
