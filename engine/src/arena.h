// Work on a given number of threads (private to the engine).
#pragma once

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <optional>
#include <utility>

namespace geotrace {

// The threads a call asks for: `requested`, or all cores for 0.
inline int thread_count(int requested) { return requested > 0 ? requested : tbb::info::default_concurrency(); }

// Runs `work` in a oneTBB arena of `threads` threads. More threads than cores are allowed for
// the call (oneTBB would otherwise cap the arena at the cores and print a warning), for users who
// oversubscribe on purpose; the result never depends on the count.
template <class F>
void run_on_threads(int threads, F&& work) {
  std::optional<tbb::global_control> allow;
  if (threads > tbb::info::default_concurrency()) allow.emplace(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
  tbb::task_arena arena(threads);
  arena.execute(std::forward<F>(work));
}

}  // namespace geotrace
