#include "geotrace/engine/batch.h"

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <memory>
#include <vector>

namespace geotrace {

namespace {

// A chunk of consecutive jobs travelling through the pipeline together.
struct Chunk {
  std::size_t first = 0;
  std::vector<BatchJob> jobs;
  std::vector<GeodesicPath> paths;
};

}  // namespace

void trace_batch(const Model& model, std::size_t count, const std::function<BatchJob(std::size_t)>& job,
                 const BatchOptions& options,
                 const std::function<void(std::size_t, const BatchJob&, GeodesicPath&&)>& sink) {
  const int threads = options.threads > 0 ? options.threads : tbb::info::default_concurrency();
  // Small chunks keep the balance dynamic; a few per thread in flight keep every core busy.
  const std::size_t chunk_size = std::clamp<std::size_t>(count / (std::size_t(threads) * 64), 1, 16);
  const std::size_t live_chunks = std::size_t(threads) * 4;
  std::size_t next = 0;
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_pipeline(
        live_chunks,
        tbb::make_filter<void, std::shared_ptr<Chunk>>(tbb::filter_mode::serial_in_order,
                                                       [&](tbb::flow_control& fc) -> std::shared_ptr<Chunk> {
                                                         if (next >= count) {
                                                           fc.stop();
                                                           return nullptr;
                                                         }
                                                         auto c = std::make_shared<Chunk>();
                                                         c->first = next;
                                                         const std::size_t end = std::min(count, next + chunk_size);
                                                         for (; next < end; ++next) c->jobs.push_back(job(next));
                                                         return c;
                                                       }) &
            tbb::make_filter<std::shared_ptr<Chunk>, std::shared_ptr<Chunk>>(
                tbb::filter_mode::parallel,
                [&](std::shared_ptr<Chunk> c) {
                  c->paths.reserve(c->jobs.size());
                  for (const BatchJob& j : c->jobs)
                    c->paths.push_back(trace(model, options.method, j.start, j.direction, options.trace));
                  return c;
                }) &
            tbb::make_filter<std::shared_ptr<Chunk>, void>(tbb::filter_mode::serial_in_order, [&](std::shared_ptr<Chunk> c) {
              for (std::size_t i = 0; i < c->jobs.size(); ++i) sink(c->first + i, c->jobs[i], std::move(c->paths[i]));
            }));
  });
}

}  // namespace geotrace
