// One libFuzzer target: compiled once per entry of fuzz_entries.h, GEOTRACE_FUZZ_ENTRY naming it
// (read_obj, read_ply, read_off or trace). A broken invariant or an exception other than
// geotrace::Error prints what happened and aborts, which libFuzzer reports as a crash.
#include <tbb/global_control.h>

#include <cstdio>
#include <cstdlib>
#include <exception>

#include "fuzz_entries.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // One thread: inputs run in about a millisecond, too short for oneTBB's workers to pay off,
  // and runs stay reproducible.
  static tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    geotrace::fuzz::GEOTRACE_FUZZ_ENTRY({data, size});
  } catch (const geotrace::fuzz::FuzzFailure& e) {
    std::fprintf(stderr, "geotrace fuzz: invariant broken: %s\n", e.what());
    std::abort();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "geotrace fuzz: unexpected exception: %s\n", e.what());
    std::abort();
  }
  return 0;
}
