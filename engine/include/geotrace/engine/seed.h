// Seeds: where a geodesic starts, as users write them on the command line and in seed files.
//   v:IDX              a vertex
//   f:FACE:B0,B1,B2    a point of a face, barycentrics in the face's input corner order
//   e:V0,V1:T          the point (1 - T) V0 + T V1 of the edge between vertices V0 and V1
//   p:X,Y,Z            the point of the mesh closest to (X, Y, Z)
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "geotrace/engine/model.h"
#include "geotrace/mesh/halfedge_mesh.h"
#include "geotrace/mesh/surface_point.h"

namespace geotrace {

struct Seed {
  enum class Kind { vertex, face, edge, point } kind = Kind::vertex;
  std::string text;                 // as written, for messages
  std::array<std::int64_t, 2> ids{};  // vertex; face; edge end vertices
  std::array<double, 3> values{};   // barycentrics; edge parameter in values[0]; point
};

// Parses one seed. Throws InputError naming the seed for bad syntax or non-finite numbers.
Seed parse_seed(const std::string& text);

// The seed as a point on the mesh, for vertex, face and edge seeds (point seeds need the
// closest-point query of accel/). Checks ranges: ids within the mesh, barycentrics >= -1e-9
// and summing to 1 within 1e-9, edge parameter in [0, 1], the edge existing. A vertex seed
// lands in the first face of the vertex's fan. Throws InputError with a one-line message.
SurfacePoint resolve_seed(const HalfedgeMesh& mesh, const Seed& seed);
// The same for every kind of seed: point seeds land on the closest point of the model's mesh.
SurfacePoint resolve_seed(const Model& model, const Seed& seed);

// Throws InputError unless `p` is a point of the mesh: a face of it, barycentrics finite,
// >= -1e-9 and summing to 1 within 1e-9 (the checks resolve_seed applies to face seeds). The
// tracers call it on their start points.
void check_surface_point(const HalfedgeMesh& mesh, const SurfacePoint& p);

}  // namespace geotrace
