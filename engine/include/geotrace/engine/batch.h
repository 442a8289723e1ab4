// The batch engine: many (seed, direction) pairs traced concurrently over one shared, read-only
// model, delivered in order.
#pragma once

#include <cstddef>
#include <functional>
#include <span>
#include <string>

#include "geotrace/engine/path.h"
#include "geotrace/engine/trace.h"

namespace geotrace {

// One path to trace.
struct BatchJob {
  SurfacePoint start;
  Vec3 direction;
  std::size_t seed = 0;       // caller's labels, passed through to the sink
  std::size_t direction_index = 0;
  double length = 0.0;        // 0: BatchOptions::trace.length; else this path's arc length, checked like it
};

struct BatchOptions {
  Method method = Method::png1;
  TraceOptions trace;
  int threads = 0;  // 0: all cores
};

// Where a path sits in its batch.
struct BatchPosition {
  std::size_t index = 0;        // its job's index
  std::size_t first_point = 0;  // the points of all earlier paths: where its points start in the batch's concatenation
};

// A run of consecutive paths as the serial stage receives them, with the bytes `format` made.
struct BatchChunk {
  std::size_t first = 0;  // index of the first job
  std::span<const BatchJob> jobs;
  std::span<GeodesicPath> paths;  // the caller may move them out
  std::span<std::string> bytes;   // BatchOutput::buffers buffers, filled by `format`
};

// A batch's output made in two halves, so that the costly half runs on every thread.
struct BatchOutput {
  std::size_t buffers = 1;  // byte buffers per chunk (e.g. one per output file)
  // Parallel: appends one path's bytes to its chunk's buffers. A chunk's paths are formatted one
  // after the other on one thread, in job order; different chunks run at once, so `format` must
  // not change shared state. Everything order-dependent is in BatchPosition. May be empty.
  std::function<void(const BatchPosition&, const BatchJob&, const GeodesicPath&, std::span<std::string>)> format;
  // Serial, in job order: one chunk, e.g. its bytes written to files. The buffers are cleared
  // afterwards and reused (their capacity kept), so a batch allocates no buffer per path.
  std::function<void(BatchChunk&)> write;
};

// Traces jobs 0 .. count - 1 (made on demand by `job`, called in order from one thread) on a
// oneTBB parallel pipeline: a serial in-order stage hands out chunks of jobs, a parallel stage
// traces them (dynamically balanced: path costs vary widely), a serial in-order stage numbers
// their points (BatchPosition::first_point), a parallel stage calls output.format for every path
// and a serial in-order stage calls output.write for every chunk in job order. At most a few
// chunks per thread are in flight, so memory stays bounded by threads x path size whatever
// `count` is. Each path depends only on its job, so the output is identical for any thread count.
// An exception from `job`, `format` or `write` (e.g. a write error) cancels the pipeline and is
// rethrown.
void trace_batch(const Model& model, std::size_t count, const std::function<BatchJob(std::size_t)>& job,
                 const BatchOptions& options, const BatchOutput& output);

// A run of consecutive jobs, first .. end - 1; empty when first == end.
struct JobRange {
  std::size_t first = 0, end = 0;
};

// The same pipeline over chunks handed out by `next` (called in order from one thread; an empty
// range ends the batch), each traced as one chunk; their ranges need not be consecutive, so a
// caller can share one batch among processes (geotrace trace under MPI, cli/mpi_trace.cpp). The
// points are numbered within each chunk: BatchPosition::first_point counts the points of the
// chunk's earlier paths only, and the caller adds the points of everything before the chunk.
void trace_batch_chunks(const Model& model, const std::function<JobRange()>& next,
                        const std::function<BatchJob(std::size_t)>& job, const BatchOptions& options,
                        const BatchOutput& output);

// The same with everything done in the serial stage: `sink(index, job, path)` for every path in
// job order.
void trace_batch(const Model& model, std::size_t count, const std::function<BatchJob(std::size_t)>& job,
                 const BatchOptions& options,
                 const std::function<void(std::size_t, const BatchJob&, GeodesicPath&&)>& sink);

}  // namespace geotrace
