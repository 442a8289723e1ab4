// A loaded mesh with everything later stages read: the half-edge mesh, what building it
// reported, the per-corner normals, the smooth surface M-hat over the mesh and Embree's BVH.
//
// A Model is built once (load_model, make_model, model_from_arrays) and read-only afterwards:
// every accessor is const and nothing is computed lazily, so one const Model may be read by any
// number of threads at once — trace(), trace_batch() and compute_expmap() on it concurrently
// need no locks (tests/test_threads.cpp checks it under ThreadSanitizer).
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "geotrace/accel/embree_scene.h"
#include "geotrace/mesh/build.h"
#include "geotrace/mesh/normals.h"
#include "geotrace/surface/normal_repair.h"
#include "geotrace/surface/png1.h"
#include "geotrace/mesh/soup.h"

namespace geotrace {

struct LoadOptions {
  NormalSource normals = NormalSource::automatic;
  bool normalize = false;          // map into [-1,1]^3 (longest bbox side 2, centred)
  bool split_nonmanifold = false;  // split non-manifold vertices instead of rejecting them
  SurfaceOptions surface;          // the smooth surface built over the mesh
  // Repair the normals that fold M-hat (normal_repair.h, docs/mathematics.md §3.4): true or
  // false, or nullopt (the default) for on unless `normals` is NormalSource::file, whose
  // normals the user asked for as they are. NormalSource::automatic is repaired even where it
  // picks the file's normals.
  std::optional<bool> repair_normals;
  bool repairs_normals() const noexcept { return repair_normals.value_or(normals != NormalSource::file); }
};

class Model {
 public:
  Model(Model&&) noexcept;
  Model& operator=(Model&&) noexcept;
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;
  ~Model();

  const std::string& path() const noexcept { return path_; }  // the file, or "arrays"
  const HalfedgeMesh& mesh() const noexcept { return mesh_; }
  const BuildReport& report() const noexcept { return report_; }
  const CornerNormals& normals() const noexcept { return normals_; }
  const Png1Surface& surface() const noexcept { return surface_; }
  // What the normal repair changed (applied false where LoadOptions turned it off).
  const NormalRepairReport& normal_repair() const noexcept { return repair_; }
  // Embree's BVH over the flat mesh: projection onto M, closest points, rays. Always present.
  const TriangleScene& scene() const noexcept { return *scene_; }
  bool file_has_normals() const noexcept { return file_has_normals_; }  // every face corner had one
  double scale() const noexcept { return scale_; }                        // applied by LoadOptions::normalize
  double mean_edge_length() const noexcept { return mean_edge_length_; }  // h

 private:
  Model();
  friend Model make_model(TriangleSoup soup, const LoadOptions& options);

  std::string path_;
  HalfedgeMesh mesh_;
  BuildReport report_;
  CornerNormals normals_;
  Png1Surface surface_;
  NormalRepairReport repair_;
  std::unique_ptr<TriangleScene> scene_;  // views mesh_'s positions and corners: declared after it, destroyed first
  bool file_has_normals_ = false;
  double scale_ = 1.0;
  double mean_edge_length_ = 0.0;
};

// Reads, validates, optionally normalises, builds, computes normals and the smooth surface. Throws InputError or
// TopologyError with a one-line message.
Model load_model(const std::string& path, const LoadOptions& options = {});
// The same from a soup already in memory (its `source` names it in messages).
Model make_model(TriangleSoup soup, const LoadOptions& options = {});

}  // namespace geotrace
