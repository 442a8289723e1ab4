// Tracing from many threads at once on one shared model, for ThreadSanitizer (.ci/run).
//
// Every stage after the model build reads it without locks (design/style.md: "built once, then
// read concurrently"), so any hidden write to shared state — a cache, a counter, scratch space —
// is a data race. The threads here are std::threads, each tracing (both methods, point seeds
// through Embree's closest-point query) what trace_batch's workers trace: Debian's libtbb is not
// instrumented, so TSan cannot see the synchronisation inside its scheduler and reports every
// hand-over between oneTBB's workers (the batch engine's and the expmap's threads) as a race.
#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <string>
#include <thread>
#include <vector>

#include "geotrace/engine/seed.h"
#include "geotrace/engine/trace.h"
#include "support.h"

using namespace geotrace;

namespace {

// A fingerprint of everything the jobs of one thread compute.
std::vector<double> run_jobs(const Model& m, int first, int count) {
  std::vector<double> out;
  TraceOptions options;
  options.length = 10 * m.mean_edge_length();
  options.step = Step::absolute(m.mean_edge_length() / 4);
  options.control = StepControl::fixed;
  for (int i = first; i < first + count; ++i) {
    const Face f{std::uint32_t(37 * i) % std::uint32_t(m.mesh().face_count())};
    // Point seeds go through Embree's closest-point query.
    const SurfacePoint start = i % 2 ? SurfacePoint{f, {0.2, 0.3, 0.5}}
                                     : closest_point(m, Vec3{0.01 * i, 0.1, 0.2}).value();
    for (const Method method : {Method::png1, Method::straightest}) {
      const GeodesicPath p = trace(m, method, start, direction_at_angle(m, start, 17.0 * i), options);
      out.push_back(p.length_mesh);
      out.push_back(p.points.back().xyz.x);
    }
    TraceOptions automatic = options;  // and the automatic step, through a reused tracer
    automatic.control = StepControl::automatic;
    PathTracer tracer(m, Method::png1, automatic);
    const GeodesicPath p = tracer.trace(start, direction_at_angle(m, start, 17.0 * i));
    out.push_back(p.length_mesh);
    out.push_back(p.points.back().xyz.x);
  }
  return out;
}

}  // namespace

TEST_CASE("threads tracing on one shared model at once get the results of one thread") {
  // The model is built on one thread (its parallel passes are oneTBB's), then only read.
  const Model m = [] {
    const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
    return load_model(test::bundled_mesh("spot_low_resolution.obj"), {.normalize = true});
  }();
  constexpr int threads = 4, jobs = 10;
  std::vector<std::vector<double>> expected(threads), got(threads);
  for (int k = 0; k < threads; ++k) expected[k] = run_jobs(m, k * jobs, jobs);
  std::vector<std::thread> pool;
  for (int k = 0; k < threads; ++k) pool.emplace_back([&, k] { got[k] = run_jobs(m, k * jobs, jobs); });
  for (std::thread& t : pool) t.join();
  for (int k = 0; k < threads; ++k) CHECK(got[k] == expected[k]);
}
