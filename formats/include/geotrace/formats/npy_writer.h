// A batch of paths as a folder of NumPy arrays (.npy format 1.0: little-endian, C order), which
// numpy reads without geotrace. Streamed: memory stays bounded whatever the number of paths.
//
// Per point (N = all points of all paths, path after path):
//   points.npy          float64 (N, 3)  the point on the mesh M (JSON's xyz)
//   surface_points.npy  float64 (N, 3)  the point on M-hat (surface_xyz); png1 only
//   faces.npy           uint32  (N,)    its face
//   bary.npy            float64 (N, 3)  its barycentric coordinates in that face
//   crossing.npy        bool    (N,)    an inserted edge or vertex crossing
//   tangents.npy        float64 (N, 3)  the unit tangent there; with OutputInfo::with_tangents only
// Per path (P paths, in job order):
//   offsets.npy         int64   (P + 1,) path i's points are rows offsets[i] : offsets[i + 1]
//   seed.npy, direction.npy  int64 (P,)  the seed's and the direction's index
//   direction_xyz.npy   float64 (P, 3)  the unit tangent it started with
//   termination.npy     uint8   (P,)    how it ended: meta.json's "termination_codes"
//   length_mesh.npy, length_surface.npy  float64 (P,)
//   steps.npy, fallback_steps.npy        int64 (P,)
//   end_tangent.npy, end_normal.npy      float64 (P, 3)  the frame at the last point (GeodesicPath)
//   end_surface_face.npy  uint32 (P,), end_surface_bary.npy  float64 (P, 3)  the end as a start point
//                       (GeodesicPath::end_surface_point: png1's last M-hat point, not its foot on M)
// and messages.jsonl (one {"path": i, "message": ...} line per path that has a message) and
// meta.json (mesh, method, length, step, counts, the termination codes, every array's dtype and
// shape). Together they carry everything the JSON output does.
#pragma once

#include <filesystem>
#include <fstream>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "geotrace/engine/batch.h"
#include "geotrace/formats/atomic_file.h"
#include "geotrace/formats/path_writer.h"

namespace geotrace {

// The rows of one path in the npy files' byte buffers, without a folder: what NpyWriter::format
// makes, also on processes that do not write the folder (geotrace trace under MPI).
class NpyFormatter {
 public:
  explicit NpyFormatter(bool with_surface_points, bool with_tangents = false)
      : with_surface_points_(with_surface_points), with_tangents_(with_tangents) {}
  static std::size_t buffers();  // one per file
  // One path's rows appended to bytes[0 .. buffers()); its offset is at.first_point. Thread-safe.
  void format(std::span<std::string> bytes, const BatchPosition& at, const BatchJob& job, const GeodesicPath& path) const;
  // Adds `points` to every offset in a chunk's buffers: a chunk formatted with its points numbered
  // from 0 (trace_batch_chunks) placed after `points` earlier points.
  static void shift_offsets(std::span<std::string> bytes, std::size_t points);

 private:
  bool with_surface_points_, with_tangents_;
};

class NpyWriter {
 public:
  // Makes the folder's temporary sibling (AtomicFolder: `folder` may be a previous npy output,
  // which is replaced, or an empty folder); throws InputError when it cannot.
  NpyWriter(const std::string& folder, OutputInfo info);
  ~NpyWriter();

  // BatchOutput::buffers: byte buffers a chunk needs, one per file.
  std::size_t buffers() const;
  // BatchOutput::format: one path's rows, appended to bytes[0 .. buffers()). Thread-safe.
  void format(std::span<std::string> bytes, const BatchPosition& at, const BatchJob& job, const GeodesicPath& path) const;
  // BatchOutput::write: a chunk's bytes appended to the files, in path order.
  void write(std::span<const std::string> bytes);
  // The headers with the final shapes and meta.json, then the folder renamed into place.
  void finish();

  // For a writer whose rows are put into the files by others (geotrace trace under MPI: every
  // rank writes its own at offsets, cli/mpi_trace.cpp): the files a run of `info` has in the
  // folder `folder` (the temporary), one per buffer (an empty path where the run has no such
  // file), and where their rows start (after the header)...
  struct FileSlot {
    std::filesystem::path path;
    std::size_t rows_at = 0;
  };
  static std::vector<FileSlot> file_slots(const std::filesystem::path& folder, const OutputInfo& info);
  void finish_written(std::size_t paths, std::size_t points);

 private:
  struct File;
  std::vector<std::size_t> shape(std::size_t slot) const;
  std::string meta() const;  // meta.json

  OutputInfo info_;
  NpyFormatter formatter_;
  AtomicFolder folder_;
  std::vector<std::unique_ptr<File>> files_;  // one per entry of the array table (npy_writer.cpp)
  std::size_t paths_ = 0, points_ = 0;
};

// The folder's arrays, in the table's order (npy_writer.cpp), for writers of the same layout in
// other languages (the Python package's shards, python/geotrace/_npy.py): the file's name without
// ".npy", numpy's type string, its rows ("point", "path" or "path+1") and what it holds.
struct NpyArrayInfo {
  const char *name, *descr, *rows, *meaning;
};
std::vector<NpyArrayInfo> npy_arrays();

// The NPY 1.0 header of a C-order array: magic, version, then the dict padded with spaces to
// `size` bytes (a multiple of 64) ending in '\n'. `descr` is numpy's type string ("<f8").
std::string npy_header(const std::string& descr, const std::vector<std::size_t>& shape, std::size_t size);

}  // namespace geotrace
