// mpi_trace.h without MPI (GEOTRACE_MPI off): never called, as mpi::active() is false.
#include <stdexcept>

#include "mpi_trace.h"

namespace geotrace::cli {

void trace_sharded(const Model&, std::size_t, const std::function<BatchJob(std::size_t)>&, const BatchOptions&,
                   const ShardedOutput&) {
  throw std::logic_error("trace_sharded: geotrace was built without GEOTRACE_MPI");
}

}  // namespace geotrace::cli
