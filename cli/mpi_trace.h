// `geotrace trace` under MPI: one batch shared among the ranks, written by rank 0 in path order,
// byte for byte what one process writes. Free of MPI's headers (mpi_trace.cpp holds the MPI).
//
// Work: rank 0 hands out chunks of consecutive jobs on request (each rank's pipeline asks when it
// has room, so the share follows the ranks' speed: path costs differ by orders of magnitude), and
// traces its own share too. Output: every rank formats its chunks (the costly half) and sends
// them to rank 0, which receives them strictly in job order and writes them through the same
// writers as one process. Only what depends on the points of all earlier paths is left to rank 0:
// OBJ polylines' vertex numbers and npy offsets. A rank sends a chunk only when rank 0 asks for
// it, so rank 0 holds one chunk at a time and every rank at most its pipeline's chunks, for any
// number of ranks.
#pragma once

#include <cstddef>
#include <functional>
#include <iosfwd>

#include "geotrace/engine/batch.h"
#include "geotrace/formats/npy_writer.h"
#include "geotrace/formats/path_writer.h"
#include "progress.h"

namespace geotrace::cli {

// What every rank formats, and where rank 0 writes it (the streams and writer exist on rank 0
// only; null elsewhere).
struct ShardedOutput {
  OutputFormat format = OutputFormat::json;  // of the points
  bool points = false, summary = false;      // which outputs the run writes
  OutputInfo info;
  std::ostream* points_out = nullptr;  // json, csv or obj text
  NpyWriter* arrays = nullptr;         // or npy
  std::ostream* summary_out = nullptr;
  Progress* progress = nullptr;
};

// Collective: every rank calls it with the same batch. First agrees to start (mpi_job.h), then
// traces its share; on rank 0 also writes everything, heads and tails included, and finishes the
// npy folder once every rank is done. A failure on any rank aborts the job.
void trace_sharded(const Model& model, std::size_t count, const std::function<BatchJob(std::size_t)>& job,
                   const BatchOptions& options, const ShardedOutput& output);

}  // namespace geotrace::cli
