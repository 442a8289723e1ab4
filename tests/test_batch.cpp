// The batch engine: ordered streaming, bounded memory, identical results for any thread count.
#include <doctest/doctest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>

#include "geotrace/engine/batch.h"
#include "geotrace/formats/path_writer.h"
#include "geotrace/engine/seed.h"
#include "support.h"

using namespace geotrace;

namespace {

// All directions from `seeds` vertices of the model, written as JSON with `threads` threads.
std::string batch_json(const Model& m, int threads, std::size_t seeds, int dirs, Method method) {
  BatchOptions options;
  options.method = method;
  options.threads = threads;
  options.trace.length = 0.5 * m.mean_edge_length() * 20;
  options.trace.step = Step::absolute(m.mean_edge_length() / 4);
  options.trace.control = StepControl::fixed;
  std::ostringstream out;
  PathWriter writer(out, OutputFormat::json, {m.path(), "png1", options.trace.length, options.trace.step.value, true});
  const std::size_t stride = m.mesh().vertex_count() / seeds;
  trace_batch(
      m, seeds * std::size_t(dirs),
      [&](std::size_t i) {
        BatchJob j;
        j.seed = i / dirs;
        j.direction_index = i % dirs;
        j.start = vertex_point(m, std::uint32_t(j.seed * stride));
        j.direction = direction_at_angle(m, j.start, 360.0 * double(j.direction_index) / dirs);
        return j;
      },
      options,
      [&](std::size_t, const BatchJob& j, GeodesicPath&& p) { writer.write({j.seed, j.direction_index, j.direction, std::move(p)}); });
  writer.finish();
  return out.str();
}

}  // namespace

TEST_CASE("batch output is byte-identical on 1, 2 and 4 threads, for both methods, on real meshes") {
  // Spot (closed), the Moebius strip (non-orientable, a boundary) and the skinny wingnut.
  for (const std::string& file : {test::bundled_mesh("spot_low_resolution.obj"), test::test_mesh("moebius.obj"),
                                  test::test_mesh("wingnut.obj")}) {
    CAPTURE(file);
    const Model m = load_model(file);
    for (Method method : {Method::png1, Method::straightest}) {
      const std::string one = batch_json(m, 1, 12, 10, method);
      CHECK(batch_json(m, 2, 12, 10, method) == one);
      CHECK(batch_json(m, 4, 12, 10, method) == one);
      const auto j = nlohmann::json::parse(one);
      CHECK(j["paths"].size() == 120);
    }
  }
}

TEST_CASE("paths reach the sink in job order, and only a bounded number of jobs is in flight") {
  const Model m = load_model(test::bundled_mesh("spot_low_resolution.obj"));
  BatchOptions options;
  options.threads = 2;
  options.trace.length = 0.3;
  options.trace.step = Step::absolute(m.mean_edge_length() / 2);
  options.trace.control = StepControl::fixed;
  const std::size_t count = 20000;
  std::size_t made = 0, sunk = 0, most_in_flight = 0;
  bool in_order = true;
  trace_batch(
      m, count,
      [&](std::size_t i) {
        CHECK(i == made);
        ++made;
        most_in_flight = std::max(most_in_flight, made - sunk);
        BatchJob j;
        j.start = SurfacePoint{Face{std::uint32_t(i % m.mesh().face_count())}, {0.2, 0.3, 0.5}};
        j.direction = direction_at_angle(m, j.start, double(i % 360));
        return j;
      },
      options,
      [&](std::size_t i, const BatchJob&, GeodesicPath&& p) {
        in_order &= i == sunk;
        ++sunk;
        CHECK(p.termination == Termination::length);
      });
  CHECK(in_order);
  CHECK(sunk == count);
  MESSAGE("at most " << most_in_flight << " of " << count << " jobs in flight");
  CHECK(most_in_flight <= 4 * 2 * 16);  // live chunks x chunk size, whatever the batch size
}

TEST_CASE("an error while writing stops the batch and reaches the caller") {
  const Model m = load_model(test::bundled_mesh("spot_low_resolution.obj"));
  BatchOptions options;
  options.trace.length = 0.3;
  options.trace.step = Step::absolute(m.mean_edge_length() / 2);
  options.trace.control = StepControl::fixed;
  std::size_t sunk = 0;
  CHECK_THROWS_WITH(trace_batch(
                        m, 100000,
                        [&](std::size_t i) {
                          return BatchJob{SurfacePoint{Face{std::uint32_t(i % 100)}, {0.2, 0.3, 0.5}}, Vec3{1, 0, 0}, 0, 0};
                        },
                        options,
                        [&](std::size_t, const BatchJob&, GeodesicPath&&) {
                          if (++sunk == 50) throw std::runtime_error("disk full");
                        }),
                    "disk full");
  CHECK(sunk == 50);
}
