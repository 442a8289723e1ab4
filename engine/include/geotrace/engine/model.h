// A loaded mesh with everything later stages read: the half-edge mesh, what building it
// reported, and the per-corner normals.
#pragma once

#include <optional>
#include <string>

#include "geotrace/accel/embree_scene.h"
#include "geotrace/mesh/build.h"
#include "geotrace/mesh/normals.h"
#include "geotrace/mesh/png1.h"
#include "geotrace/mesh/soup.h"

namespace geotrace {

struct LoadOptions {
  NormalSource normals = NormalSource::automatic;
  bool normalize = false;          // map into [-1,1]^3 (longest bbox side 2, centred)
  bool split_nonmanifold = false;  // split non-manifold vertices instead of rejecting them
  SurfaceOptions surface;          // the smooth surface built over the mesh
};

struct Model {
  std::string path;
  HalfedgeMesh mesh;
  BuildReport report;
  CornerNormals normals;
  Png1Surface surface;
  // Embree's BVH over the flat mesh: projection onto M, closest points for p: seeds, rays.
  std::optional<TriangleScene> scene;
  bool file_has_normals = false;  // every face corner had a normal in the file
  double scale = 1.0;             // applied by LoadOptions::normalize
  double mean_edge_length = 0.0;  // h
};

// Reads, validates, optionally normalises, builds, computes normals and the smooth surface. Throws InputError or
// TopologyError with a one-line message.
Model load_model(const std::string& path, const LoadOptions& options = {});
// The same from a soup already in memory (its `source` names it in messages).
Model make_model(TriangleSoup soup, const LoadOptions& options = {});

}  // namespace geotrace
