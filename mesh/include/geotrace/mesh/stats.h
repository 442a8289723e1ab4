// Topological and metric statistics of a mesh (what `geotrace info` reports).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "geotrace/mesh/halfedge_mesh.h"
#include "geotrace/mesh/soup.h"

namespace geotrace {

struct ComponentStats {
  std::size_t vertices = 0, edges = 0, faces = 0, boundary_loops = 0;
  long long euler_characteristic = 0;  // V - E + F
  bool orientable = true;
  bool closed = true;
  // (2 - chi) / 2 for a closed orientable component; for a closed non-orientable one the
  // non-orientable genus (crosscap number) 2 - chi; empty for components with boundary.
  std::optional<long long> genus;
};

struct MeshStats {
  std::size_t vertices = 0;               // all vertices of the file
  std::size_t referenced_vertices = 0;    // those some face uses
  std::size_t edges = 0, faces = 0, boundary_loops = 0, boundary_edges = 0, twisted_edges = 0;
  long long euler_characteristic = 0;     // over referenced vertices
  bool orientable = true;
  double mean_edge_length = 0.0;          // h
  Vec3 bbox_min, bbox_max;                // of the referenced vertices
  std::vector<ComponentStats> components;
};

MeshStats compute_stats(const HalfedgeMesh& mesh);

// Translates and scales the soup's vertices so that their bounding box (over vertices the
// faces use) is centred at the origin with its longest side 2, i.e. inside [-1,1]^3 (the seed
// paper's convention). Returns the scale applied.
double normalize_to_cube(TriangleSoup& soup);

}  // namespace geotrace
