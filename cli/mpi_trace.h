// `geotrace trace` under MPI: one batch shared among the ranks, byte for byte what one process
// writes, with no rank serving the others. Free of MPI's headers (mpi_trace.cpp holds the MPI;
// docs/architecture.md, "geotrace trace under MPI", tells the whole design).
//
// Work: every rank claims runs of consecutive jobs from one shared counter in rank 0's memory,
// advanced with MPI_Fetch_and_op (passive target: rank 0 takes no part in a claim), the claims'
// sizes guided by the jobs left and the rank's measured cost per path. Output: every rank
// formats its own paths and writes them with MPI-IO straight into the shared temporaries, at
// offsets that a reduction of the claims' byte and point counts gives every rank, window of
// claims after window, so that a rank holds only the claims of a few windows. Rank 0 receives no
// path: it writes the heads, tails and npy headers, and renames the temporaries into place once
// every rank has closed them.
#pragma once

#include <cstddef>
#include <functional>
#include <string>

#include "geotrace/engine/batch.h"
#include "geotrace/formats/path_writer.h"
#include "progress.h"

namespace geotrace::cli {

// What the run writes (the same on every rank).
struct ShardedOutput {
  OutputFormat format = OutputFormat::json;  // of the points
  bool points = false, summary = false;      // which outputs the run writes
  OutputInfo info;
  std::string points_path;   // --out: a file, or the npy folder; empty: standard output
  std::string summary_path;  // --summary
  Progress* progress = nullptr;  // rank 0's
};

// Collective: every rank calls it with the same batch. Rank 0 first makes the temporaries (a bad
// output path fails there, before any work, like every other check), then all agree to start
// (mpi_job.h), trace their shares and write them; rank 0 completes and renames the outputs once
// every rank is done. A failure on any rank after the start aborts the job.
void trace_sharded(const Model& model, std::size_t count, const std::function<BatchJob(std::size_t)>& job,
                   const BatchOptions& options, const ShardedOutput& output);

}  // namespace geotrace::cli
