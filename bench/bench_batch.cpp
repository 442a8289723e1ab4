// Benchmark of the batch engine on the seed paper's workload (100 random source vertices x 60
// evenly spaced directions, length sqrt 3, meshes scaled into [-1,1]^3): paths/s and RK4 steps/s
// on 1 and 2 threads; and the peak memory of batches of 10 thousand and 1 million paths (it must
// not grow with the batch size). Writes a JSON report (argv[1], default bench/results/batch.json).
//
// `bench_batch --output [OUT.json] [--quick]`: instead, the output's scaling (issue 13): the
// sphere's workload traced and written as geotrace trace writes it (every path formatted on the
// workers, the bytes written in order to a file in the temp folder), as csv, json and npy, on 1
// and 2 threads, best of 3: seconds, the 2-thread speedup, bytes per path; and a check that both
// thread counts wrote the same bytes (exit 1 otherwise). --quick: 10 seeds, one run each (smoke).
#include <sys/resource.h>
#include <unistd.h>
#include <tbb/info.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "geotrace/formats/npy_writer.h"
#include "geotrace/formats/path_writer.h"
#include "geotrace/geotrace.h"
#include "geotrace/mesh/generators.h"
#include "geotrace/mesh/io.h"
#include "geotrace/testing/meshes.h"

using namespace geotrace;

namespace {

double peak_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;
}

// The paper's workload on one model: `seeds` (100) distinct random vertices (fixed seed) x 60 directions.
std::vector<BatchJob> paper_jobs(const Model& m, std::size_t seeds = 100) {
  std::vector<std::uint32_t> vertices;
  for (std::uint32_t v = 0; v < m.mesh().vertex_count(); ++v)
    if (m.mesh().is_referenced(Vertex{v})) vertices.push_back(v);
  std::mt19937_64 rng(1);
  std::vector<BatchJob> jobs;
  for (std::size_t s = 0; s < seeds && s < vertices.size(); ++s) {
    std::swap(vertices[s], vertices[s + rng() % (vertices.size() - s)]);
    const SurfacePoint p = vertex_point(m, std::uint32_t(vertices[s]));
    for (int k = 0; k < 60; ++k) jobs.push_back({p, direction_at_angle(m, p, 6.0 * k), s, std::size_t(k)});
  }
  return jobs;
}

nlohmann::json run_paper_workload(const std::string& name, const Model& m, double step_in_h) {
  const std::vector<BatchJob> jobs = paper_jobs(m);
  nlohmann::json row = {{"mesh", name}, {"faces", m.mesh().face_count()}, {"h", m.mean_edge_length()}, {"paths", jobs.size()},
                        {"step", "h/" + std::to_string(int(std::lround(1 / step_in_h)))}};
  double seconds[3] = {};
  for (int threads : {1, 2}) {
    BatchOptions options;
    options.threads = threads;
    options.trace.length = std::sqrt(3.0);
    options.trace.step = Step::absolute(step_in_h * m.mean_edge_length());
    options.trace.control = StepControl::fixed;
    std::size_t steps = 0;
    const auto t0 = std::chrono::steady_clock::now();
    trace_batch(
        m, jobs.size(), [&](std::size_t i) { return jobs[i]; }, options,
        [&](std::size_t, const BatchJob&, GeodesicPath&& p) { steps += p.steps; });
    seconds[threads] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::string t = std::to_string(threads) + "_thread" + (threads > 1 ? "s" : "");
    row["time_s_" + t] = seconds[threads];
    row["paths_per_second_" + t] = double(jobs.size()) / seconds[threads];
    row["steps_per_second_" + t] = double(steps) / seconds[threads];
    row["steps"] = steps;
  }
  row["speedup_2_threads"] = seconds[1] / seconds[2];
  std::cout << name << ": " << jobs.size() << " paths, " << row["steps"] << " steps; 1 thread "
            << row["time_s_1_thread"].get<double>() << " s (" << row["steps_per_second_1_thread"].get<double>() / 1e6
            << " M steps/s), 2 threads " << row["time_s_2_threads"].get<double>() << " s, speedup x"
            << row["speedup_2_threads"].get<double>() << "\n";
  return row;
}

// Peak resident memory after streaming `count` short paths through a summary writer.
double batch_peak(const Model& m, std::size_t count) {
  BatchOptions options;
  options.trace.length = 0.05;
  options.trace.step = Step::absolute(m.mean_edge_length() / 2);
  options.trace.control = StepControl::fixed;
  std::ofstream sink("/dev/null");
  SummaryWriter summary(sink);
  trace_batch(
      m, count,
      [&](std::size_t i) {
        const SurfacePoint p{Face{std::uint32_t(i % m.mesh().face_count())}, {0.2, 0.3, 0.5}};
        return BatchJob{p, direction_at_angle(m, p, double(i % 360)), i, 0};
      },
      options, [&](std::size_t, const BatchJob& j, GeodesicPath&& p) { summary.write({j.seed, 0, j.direction, std::move(p)}); });
  return peak_rss_mib();
}

// FNV-1a of a file's bytes, chained: whether two runs wrote the same bytes.
std::uint64_t hash_file(const std::filesystem::path& path, std::uint64_t h = 14695981039346656037ull) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> block(1 << 20);
  while (in.read(block.data(), std::streamsize(block.size())) || in.gcount() > 0)
    for (std::streamsize i = 0; i < in.gcount(); ++i) h = (h ^ std::uint8_t(block[std::size_t(i)])) * 1099511628211ull;
  return h;
}

struct Written {
  double seconds = 0.0;
  double format_seconds = 0.0;  // in BatchOutput::format, summed over the threads
  double write_seconds = 0.0;   // in BatchOutput::write: the serial stage's own work
  std::uintmax_t bytes = 0;
  std::uint64_t hash = 0;
};

// One batch traced and written as `geotrace trace --out` writes it (cli/trace.cpp): a text file
// through PathFormatter, or an npy folder through NpyWriter.
Written trace_and_write(const Model& m, const std::vector<BatchJob>& jobs, const BatchOptions& options,
                        OutputFormat format, const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  const OutputInfo info{m.path(), "png1", options.trace.length, options.trace.step.length(m.mean_edge_length()), true};
  using clock = std::chrono::steady_clock;
  const auto job = [&](std::size_t i) { return jobs[i]; };
  std::atomic<std::int64_t> format_ns{0};
  std::int64_t write_ns = 0;
  const auto timed = [](auto&& f, auto& total_ns) {
    const auto t = clock::now();
    f();
    total_ns += std::chrono::duration_cast<std::chrono::nanoseconds>(clock::now() - t).count();
  };
  const auto t0 = clock::now();
  if (format == OutputFormat::npy) {
    NpyWriter arrays(path.string(), info);
    BatchOutput output;
    output.buffers = arrays.buffers();
    output.format = [&](const BatchPosition& at, const BatchJob& j, const GeodesicPath& p, std::span<std::string> b) {
      timed([&] { arrays.format(b, at, j, p); }, format_ns);
    };
    output.write = [&](BatchChunk& c) { timed([&] { arrays.write(c.bytes); }, write_ns); };
    trace_batch(m, jobs.size(), job, options, output);
    arrays.finish();
  } else {
    std::ofstream out(path, std::ios::binary);
    const PathFormatter formatter(format, info);
    out << formatter.head();
    BatchOutput output;
    output.format = [&](const BatchPosition& at, const BatchJob& j, const GeodesicPath& p, std::span<std::string> b) {
      timed([&] { formatter.append(b[0], at, j, p); }, format_ns);
    };
    output.write = [&](BatchChunk& c) {
      timed([&] { out.write(c.bytes[0].data(), std::streamsize(c.bytes[0].size())); }, write_ns);
    };
    trace_batch(m, jobs.size(), job, options, output);
    out << formatter.tail();
  }
  Written w;
  w.seconds = std::chrono::duration<double>(clock::now() - t0).count();
  w.format_seconds = double(format_ns.load()) * 1e-9;
  w.write_seconds = double(write_ns) * 1e-9;
  std::vector<fs::path> files{path};
  if (fs::is_directory(path)) {
    files.clear();
    for (const auto& e : fs::directory_iterator(path)) files.push_back(e.path());
    std::sort(files.begin(), files.end());
  }
  w.hash = 14695981039346656037ull;
  for (const fs::path& f : files) {
    w.bytes += fs::file_size(f);
    w.hash = hash_file(f, w.hash);
  }
  return w;
}

// The 1-minute load average (Linux), beside the timings: the speedup only means something when it
// is well under the core count, other work sharing the cores.
double load_average() {
  double load = -1.0;
  std::ifstream("/proc/loadavg") >> load;
  return load;
}

// The output's scaling on the sphere's workload (see the top of the file).
int run_output_benchmark(const std::string& out_path, bool quick) {
  namespace fs = std::filesystem;
  LoadOptions exact;
  exact.normals = NormalSource::file;
  const Model m = make_model(make_icosphere(3), exact);
  const std::vector<BatchJob> jobs = paper_jobs(m, quick ? 10 : 100);
  const int runs = quick ? 1 : 3;  // best of: the machine may be shared
  const double load_before = load_average();
  const fs::path dir = fs::temp_directory_path() / ("geotrace-bench-output-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  nlohmann::json rows = nlohmann::json::array();
  bool identical = true;
  for (const OutputFormat format : {OutputFormat::csv, OutputFormat::json, OutputFormat::npy}) {
    nlohmann::json row = {{"format", enum_name(format)}, {"paths", jobs.size()}};
    double best[3] = {1e300, 1e300, 1e300}, format_s[3] = {}, write_s[3] = {};
    std::uint64_t hashes[3] = {};
    for (int run = 0; run < runs; ++run)
      for (int threads : {1, 2}) {
        BatchOptions options;
        options.threads = threads;
        options.trace.length = std::sqrt(3.0);
        options.trace.control = StepControl::fixed;  // h/16, the fixed step's default (the seed paper's workload)
        const Written w = trace_and_write(m, jobs, options, format, dir / ("paths." + std::string(enum_name(format))));
        if (w.seconds < best[threads]) {
          best[threads] = w.seconds;
          format_s[threads] = w.format_seconds;
          write_s[threads] = w.write_seconds;
        }
        hashes[threads] = w.hash;
        row["bytes"] = w.bytes;
        row["bytes_per_path"] = double(w.bytes) / double(jobs.size());
        fs::remove_all(dir / ("paths." + std::string(enum_name(format))));
      }
    identical &= hashes[1] == hashes[2];
    row["same_bytes_on_1_and_2_threads"] = hashes[1] == hashes[2];
    row["time_s_1_thread"] = best[1];
    row["time_s_2_threads"] = best[2];
    row["speedup_2_threads"] = best[1] / best[2];
    // Where the best runs spent their time: formatting (parallel, summed over the threads) and
    // the serial stage's writes, which bound the speedup when they approach the wall time.
    row["format_s_1_thread"] = format_s[1];
    row["format_s_2_threads"] = format_s[2];
    row["serial_write_s_1_thread"] = write_s[1];
    row["serial_write_s_2_threads"] = write_s[2];
    row["megabytes_per_second_2_threads"] = row["bytes"].get<double>() / best[2] / 1e6;
    std::cout << enum_name(format) << ": " << jobs.size() << " paths, " << row["bytes"].get<std::uintmax_t>() / 1e6
              << " MB (" << row["bytes_per_path"].get<double>() << " bytes/path); 1 thread " << best[1] << " s, 2 threads "
              << best[2] << " s, speedup x" << best[1] / best[2] << "; formatting " << format_s[1] << " s, serial writes "
              << write_s[2] << " s" << (hashes[1] == hashes[2] ? "" : "  DIFFERENT BYTES")
              << "\n";
    rows.push_back(row);
  }
  fs::remove_all(dir);
  std::ofstream(out_path) << nlohmann::json{{"benchmark", "output scaling: trace and write, sphere 642 V (exact normals), "
                                                          "h/16, L = sqrt 3, to the temp folder"},
                                            {"cores", tbb::info::default_concurrency()},
                                            {"load_average_before", load_before},
                                            {"load_average_after", load_average()},
                                            {"best_of", runs},
                                            {"rows", rows}}
                                 .dump(2)
                          << "\n";
  std::cout << "wrote " << out_path << "\n";
  return identical ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "--output") {
    const std::string out = argc > 2 && std::string(argv[2]) != "--quick" ? argv[2] : "bench/results/output.json";
    return run_output_benchmark(out, std::string(argv[argc - 1]) == "--quick");
  }
  const std::string out_path = argc > 1 ? argv[1] : "bench/results/batch.json";
  const std::string shared = argc > 2 ? argv[2] : test::shared_mesh_folder();
  nlohmann::json rows = nlohmann::json::array();
  LoadOptions exact;
  exact.normals = NormalSource::file;
  rows.push_back(run_paper_workload("sphere 642 V (exact normals)", make_model(make_icosphere(3), exact), 1.0 / 16));
  LoadOptions normalized;
  normalized.normalize = true;
  for (const char* file : {"spot_low_resolution.obj", "bunny.obj"})
    rows.push_back(run_paper_workload(file, load_model(shared + "/" + file, normalized), 1.0 / 16));

  const Model spot = load_model(shared + "/spot_low_resolution.obj", normalized);
  const double base = peak_rss_mib();
  const double small = batch_peak(spot, 10000), large = batch_peak(spot, 1000000);
  std::cout << "peak memory: " << base << " MiB before, " << small << " MiB after 10k paths, " << large
            << " MiB after 1M paths\n";
  const nlohmann::json memory = {{"peak_rss_mib_before", base}, {"peak_rss_mib_after_10k_paths", small},
                                 {"peak_rss_mib_after_1m_paths", large}};
  std::ofstream(out_path) << nlohmann::json{{"benchmark", "batch engine, seed paper workload"},
                                            {"cores", tbb::info::default_concurrency()},
                                            {"rows", rows},
                                            {"memory", memory}}
                                 .dump(2)
                          << "\n";
  std::cout << "wrote " << out_path << "\n";
  return 0;
}
