// The batch engine: many (seed, direction) pairs traced concurrently over one shared, read-only
// model, delivered in order.
#pragma once

#include <cstddef>
#include <functional>

#include "geotrace/engine/path.h"
#include "geotrace/engine/trace.h"

namespace geotrace {

// One path to trace.
struct BatchJob {
  SurfacePoint start;
  Vec3 direction;
  std::size_t seed = 0;       // caller's labels, passed through to the sink
  std::size_t direction_index = 0;
};

struct BatchOptions {
  Method method = Method::png1;
  TraceOptions trace;
  int threads = 0;  // 0: all cores
};

// Traces jobs 0 .. count - 1 (made on demand by `job`, called in order from one thread) on a
// oneTBB parallel pipeline: a serial in-order stage hands out chunks of jobs, a parallel stage
// traces them (dynamically balanced: path costs vary widely), and a serial in-order stage calls
// `sink(index, job, path)` for every path in job order. At most a few chunks per thread are in
// flight, so memory stays bounded by threads x path size whatever `count` is. Each path depends
// only on its job, so the output is identical for any thread count. An exception from `job` or
// `sink` (e.g. a write error) cancels the pipeline and is rethrown.
void trace_batch(const Model& model, std::size_t count, const std::function<BatchJob(std::size_t)>& job,
                 const BatchOptions& options,
                 const std::function<void(std::size_t, const BatchJob&, GeodesicPath&&)>& sink);

}  // namespace geotrace
