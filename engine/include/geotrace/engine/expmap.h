// The discrete exponential map: geodesic polar coordinates on a disc around a seed
// (design/algorithm.md §7, the seed paper's Fig. 11).
//
// N rays of length r leave the seed at angles theta_k = 2 pi k / N (direction_at_angle's
// convention: counter-clockwise about the M-hat normal at the seed, from its reference edge).
// Each ray is sampled at arc lengths 0, delta, 2 delta, ... and at its end (delta = the trace
// step; for a fixed png1 step these are its step points, otherwise the step points are
// interpolated linearly in arc length). Sample j of ray k has uv = rho_j (cos theta_k, sin theta_k).
// The sector between rays k and k + 1 (cyclic) is cut into cells by the samples of equal index
// on both rays, the first a triangle at the seed, the others quads split along the diagonal
// k[j] - (k+1)[j+1]; a sector ends where the shorter of its rays ends (a boundary, a degenerate
// step). The cells are built on the rays' points on M (PathPoint::xyz). A mesh vertex is in a
// cell's triangle when its distance from the triangle is at most tol = b + 2 o + 1e-3 d: b the
// bend of M-hat over the cell (the largest height of one corner's M-hat point above another's
// tangent plane, about 4 times the chord plane's sagitta), o the largest distance between a
// corner's point on M and on M-hat (the vertex lies on both surfaces; the corners on M may sit
// that far below), d the cell's diameter (a floor for flat cells). Its uv is interpolated
// linearly in the triangle's barycentrics (of the closest point). The corners' Cartesian uv are
// interpolated, not (rho, theta): this is exact on a plane, and on the unit sphere the error
// between rays spaced dtheta apart is (rho - sin rho)(1 - cos(dtheta / 2)) instead of
// sin(rho)(1 - cos(dtheta / 2)) (the chord's sagitta), 6 times smaller at rho = 1. Hits in several
// cells (near shared edges) must agree to within delta and the nearest one wins; otherwise the
// vertex is covered twice (rays of different sectors crossed) and is `ambiguous`. So is a vertex
// in a folded cell: a cell whose corners do not all turn counter-clockwise about the mean
// M-hat normal (each ray's normals oriented continuously from the seed's, for non-orientable
// meshes) folds where neighbouring rays cross, and every later cell of its sector counts as folded.
#pragma once

#include <array>
#include <cstddef>
#include <iosfwd>
#include <optional>
#include <vector>

#include "geotrace/engine/model.h"
#include "geotrace/engine/trace.h"

namespace geotrace {

struct ExpMapOptions {
  double radius = 0.0;  // geodesic radius r of the disc, > 0
  int directions = 60;  // N radial geodesics at angles 360 k / N (direction_at_angle convention), >= 3
  Method method = Method::png1;
  TraceOptions trace;  // step (also the sample spacing, > 0), adaptive, projection; length is set to radius
};

struct ExpMap {
  SurfacePoint seed;
  double radius = 0.0;
  std::vector<GeodesicPath> rays;                        // ray k at angle 360 k / N
  std::vector<std::optional<std::array<double, 2>>> uv;  // per mesh vertex: rho (cos theta, sin theta), or nullopt
  std::size_t inside = 0;     // vertices given uv
  std::size_t ambiguous = 0;  // vertices found in two or more sectors (rays crossed: beyond the injectivity radius), left without uv
};

// Traces the rays (in parallel; the result does not depend on the thread count) and maps the
// vertices. Throws InputError for radius <= 0 or not finite, directions < 3, a step not positive
// and finite, or a seed outside the mesh.
ExpMap compute_expmap(const Model& model, const SurfacePoint& seed, const ExpMapOptions& options);

// OBJ: every mesh vertex as `v` (the model's positions), one `vt` per vertex with uv (u, v as
// computed, not rescaled), and every face as `f`, with v/vt indices where all three corners have
// uv, plain v indices otherwise. A comment header names the seed, radius, directions, counts.
void write_expmap_obj(std::ostream& out, const Model& model, const ExpMap& map);

}  // namespace geotrace
