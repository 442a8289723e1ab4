#include "geotrace/engine/batch.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/info.h>
#include <tbb/parallel_pipeline.h>

#include <algorithm>
#include <memory>
#include <mutex>
#include <vector>

#include "arena.h"

namespace geotrace {

namespace {

// A chunk of consecutive jobs travelling through the pipeline together.
struct Chunk {
  std::size_t first = 0;
  std::vector<BatchJob> jobs;
  std::vector<GeodesicPath> paths;
  std::vector<std::size_t> first_points;  // BatchPosition::first_point of each path
  std::vector<std::string> bytes;
};

// The chunks of one batch, reused: the first stage takes one, the last gives it back, so the
// byte buffers keep their capacity from chunk to chunk. Both stages are serial but may run at
// the same time on different threads, hence the lock (taken twice per chunk, not per path).
class ChunkPool {
 public:
  explicit ChunkPool(std::size_t buffers) : buffers_(buffers) {}

  Chunk* take() {
    const std::lock_guard lock(mutex_);
    if (free_.empty()) {
      all_.push_back(std::make_unique<Chunk>());
      all_.back()->bytes.resize(buffers_);
      return all_.back().get();
    }
    Chunk* c = free_.back();
    free_.pop_back();
    return c;
  }

  void give_back(Chunk* c) {
    c->jobs.clear();
    c->paths.clear();
    c->first_points.clear();
    for (std::string& b : c->bytes) b.clear();
    const std::lock_guard lock(mutex_);
    free_.push_back(c);
  }

 private:
  std::size_t buffers_;
  std::mutex mutex_;
  std::vector<std::unique_ptr<Chunk>> all_;  // owns every chunk, also those in flight when a stage throws
  std::vector<Chunk*> free_;
};

// How the pipeline numbers points: across the whole batch, or afresh in every chunk.
enum class PointNumbering { batch, chunk };

// The five stages of trace_batch (batch.h), over the chunks `next` hands out.
void run_pipeline(const Model& model, const std::function<JobRange()>& next,
                  const std::function<BatchJob(std::size_t)>& job, const BatchOptions& options,
                  const BatchOutput& output, PointNumbering numbering) {
  const int threads = thread_count(options.threads);
  // A few chunks per thread in flight keep every core busy.
  const std::size_t live_chunks = std::size_t(threads) * 4;
  ChunkPool pool(output.buffers);
  std::size_t points = 0;
  const auto hand_out = [&](tbb::flow_control& fc) -> Chunk* {
    const JobRange range = next();
    if (range.first >= range.end) {
      fc.stop();
      return nullptr;
    }
    Chunk* c = pool.take();
    c->first = range.first;
    for (std::size_t i = range.first; i < range.end; ++i) c->jobs.push_back(job(i));
    return c;
  };
  // One tracer per worker thread, its scratch reused from path to path (PathTracer).
  tbb::enumerable_thread_specific<std::unique_ptr<PathTracer>> tracers;
  const auto trace_chunk = [&](Chunk* c) {
    std::unique_ptr<PathTracer>& tracer = tracers.local();
    if (!tracer) tracer = std::make_unique<PathTracer>(model, options.method, options.trace);
    for (const BatchJob& j : c->jobs)
      c->paths.push_back(j.length != 0.0 ? tracer->trace(j.start, j.direction, j.length) : tracer->trace(j.start, j.direction));
    return c;
  };
  const auto number_points = [&](Chunk* c) {
    if (numbering == PointNumbering::chunk) points = 0;
    for (const GeodesicPath& p : c->paths) {
      c->first_points.push_back(points);
      points += p.points.size();
    }
    return c;
  };
  const auto format_chunk = [&](Chunk* c) {
    if (output.format)
      for (std::size_t i = 0; i < c->jobs.size(); ++i)
        output.format({c->first + i, c->first_points[i]}, c->jobs[i], c->paths[i], c->bytes);
    return c;
  };
  const auto write_chunk = [&](Chunk* c) {
    BatchChunk chunk{c->first, c->jobs, c->paths, c->bytes};
    output.write(chunk);
    pool.give_back(c);
  };
  using tbb::filter_mode, tbb::make_filter;
  run_on_threads(threads, [&] {
    tbb::parallel_pipeline(live_chunks, make_filter<void, Chunk*>(filter_mode::serial_in_order, hand_out) &
                                            make_filter<Chunk*, Chunk*>(filter_mode::parallel, trace_chunk) &
                                            make_filter<Chunk*, Chunk*>(filter_mode::serial_in_order, number_points) &
                                            make_filter<Chunk*, Chunk*>(filter_mode::parallel, format_chunk) &
                                            make_filter<Chunk*, void>(filter_mode::serial_in_order, write_chunk));
  });
}

}  // namespace

void trace_batch(const Model& model, std::size_t count, const std::function<BatchJob(std::size_t)>& job,
                 const BatchOptions& options, const BatchOutput& output) {
  // Small chunks keep the balance dynamic.
  const std::size_t chunk_size = std::clamp<std::size_t>(count / (std::size_t(thread_count(options.threads)) * 64), 1, 16);
  std::size_t next = 0;
  const auto consecutive = [&] {
    const JobRange range{next, std::min(count, next + chunk_size)};
    next = range.end;
    return range;
  };
  run_pipeline(model, consecutive, job, options, output, PointNumbering::batch);
}

void trace_batch_chunks(const Model& model, const std::function<JobRange()>& next,
                        const std::function<BatchJob(std::size_t)>& job, const BatchOptions& options,
                        const BatchOutput& output) {
  run_pipeline(model, next, job, options, output, PointNumbering::chunk);
}

void trace_batch(const Model& model, std::size_t count, const std::function<BatchJob(std::size_t)>& job,
                 const BatchOptions& options,
                 const std::function<void(std::size_t, const BatchJob&, GeodesicPath&&)>& sink) {
  BatchOutput output;
  output.buffers = 0;
  output.write = [&](BatchChunk& c) {
    for (std::size_t i = 0; i < c.jobs.size(); ++i) sink(c.first + i, c.jobs[i], std::move(c.paths[i]));
  };
  trace_batch(model, count, job, options, output);
}

}  // namespace geotrace
