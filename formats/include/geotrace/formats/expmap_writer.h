// Many seeds' exponential maps written as they come, in seed order, with memory bounded whatever
// the number of seeds (compute_expmaps' sink): a folder of NumPy arrays or one CSV table.
//
// npy folder (.npy format 1.0, little-endian, C order; numpy reads it without geotrace), S seeds,
// K (seed, vertex) pairs in all:
//   offsets.npy  int64   (S + 1,)   seed i's vertices are rows offsets[i] : offsets[i + 1]
//   vertex.npy   uint32  (K,)       the vertex, ascending within a seed
//   uv.npy       float64 (K, 2)     rho (cos theta, sin theta), its geodesic polar coordinates
//   frame.npy    float64 (S, 3, 3)  seed i's e_u, e_v and normal in 3D (rows): uv (u, v) is the
//                                   direction u e_u + v e_v at the seed
//   unmapped.npy int64   (S,)       vertices certainly within the radius left without uv
//   ray_count.npy int64  (S,)       rays traced from the seed (the automatic count adds some
//                                   where neighbouring rays spread apart)
//   meta.json    the seeds as given, radius, rays, method, step, the convention of theta, the
//                counts, every array's dtype and shape
// CSV: a header `seed,vertex,u,v`, then one row per (seed, vertex) pair in the same order.
#pragma once

#include <cstddef>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "geotrace/engine/expmap.h"
#include "geotrace/formats/atomic_file.h"

namespace geotrace {

// What meta.json says about the batch.
struct ExpMapInfo {
  std::string mesh;                // the model's path ("" for a generated mesh)
  std::vector<std::string> seeds;  // as given, one per seed
  double radius = 0.0;
  int rays = 0;                    // per seed as asked (the automatic count's before refinement)
  std::string method;
  double step = 0.0;               // the sample spacing (and a fixed step's length)
  double tolerance = 0.0;          // > 0: the automatic step's tolerance
};

// Totals of a batch, for the summary line.
struct ExpMapCounts {
  std::size_t seeds = 0, mapped = 0, unmapped = 0, rays = 0;
  void add(const SeedExpMap& map) {
    ++seeds;
    mapped += map.vertex.size();
    unmapped += map.unmapped;
    rays += std::size_t(map.directions);
  }
};

class ExpMapNpyWriter {
 public:
  // Makes the folder's temporary sibling (AtomicFolder: `folder` may be a previous expmap npy
  // output, which is replaced, or an empty folder); throws InputError when it cannot.
  ExpMapNpyWriter(const std::string& folder, ExpMapInfo info);
  ~ExpMapNpyWriter();
  void write(const SeedExpMap& map);  // the next seed's rows
  // The headers with the final shapes and meta.json, then the folder renamed into place.
  void finish();
  const ExpMapCounts& counts() const { return counts_; }

 private:
  struct File;
  std::vector<std::vector<std::size_t>> shapes() const;  // every file's, in the order of the files
  std::string meta() const;
  ExpMapInfo info_;
  AtomicFolder folder_;
  std::vector<std::unique_ptr<File>> files_;
  std::vector<std::size_t> unmapped_;  // per seed, for meta.json
  std::string bytes_;                  // reused per seed
  ExpMapCounts counts_;
};

class ExpMapCsvWriter {
 public:
  explicit ExpMapCsvWriter(std::ostream& out);  // writes the header
  void write(const SeedExpMap& map);
  const ExpMapCounts& counts() const { return counts_; }

 private:
  std::ostream& out_;
  std::string bytes_;
  ExpMapCounts counts_;
};

}  // namespace geotrace
