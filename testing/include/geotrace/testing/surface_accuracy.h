// M-hat against the smooth surface it samples: the measure the normal tests and bench_normals
// share, and the jittered icosphere they both use.
#pragma once

#include "geotrace/mesh/halfedge_mesh.h"
#include "geotrace/mesh/normals.h"
#include "geotrace/mesh/soup.h"
#include "geotrace/testing/reference_geodesic.h"

namespace geotrace::test {

// The mean distance of M-hat (PNG1 over `normals`) from the implicit surface F = 0, |F| / |grad F|
// (first order in the distance, which is below 1e-3 where it is used), at 7 points of every face:
// the centroid, three points towards the corners and the three edge midpoints.
double mean_surface_distance(const HalfedgeMesh& mesh, const CornerNormals& normals, const ImplicitSurface& s);

// The 642-vertex icosphere with every vertex moved by up to h/4 along the sphere in two tangent
// directions (h = 0.1507, a fixed random draw), its exact normals the new positions.
TriangleSoup jittered_icosphere();

}  // namespace geotrace::test
