// The discrete exponential map: geodesic polar coordinates on a disc around a seed, for one seed
// (dense) or a batch of seeds (sparse, one map per seed in seed order) (docs/mathematics.md §7,
// the seed paper's Fig. 11).
//
// N rays of length r leave the seed at angles theta_k (direction_at_angle's convention:
// counter-clockwise about the M-hat normal at the seed): 2 pi k / N for a given N; the automatic
// count starts from rays kExpMapRaySpacing h apart at r and bisects where neighbouring rays drift
// farther apart. Each ray is sampled at arc lengths 0, delta, 2 delta, ... and at its end: for a
// fixed png1 step delta is the step and the samples its step points; straightest paths are
// interpolated linearly in arc length at the step; png1's automatic steps (the default, about an
// edge long) are sampled every ExpMapOptions::samples (h/4) along the cubic Hermite curve of their
// points and tangents, their arc lengths measured from chords and tangents. Sample j of ray k has
// uv = rho_j (cos theta_k, sin theta_k). The sector between neighbouring rays is cut into cells by
// equal sample indices on both, on the rays' curve points (on M-hat, which interpolates the
// vertices): a triangle at the seed, then quads; a sector ends where the shorter of its rays ends
// (boundary, degenerate step), with a fan of triangles past the shorter ray's end. A vertex is in
// a cell when it lies within tol = b + 2 o + 1e-3 d of the cell's two triangles (b the bend of
// M-hat over the cell; o the largest distance between a corner's foot on M and the M-hat point at
// the foot's face coordinates; d the cell's diameter) and its projection onto the cell's best-fit
// plane inverts the bilinear map to (s, t) within 5% of the unit square; the boundary's vertices
// may also lie in the caps past a sector that ends at a boundary. Its uv blends the corners'
// Cartesian uv bilinearly, pushed out along its radius by the bulge term (the geodesic circle's
// bulge between the rays against the uv circle's), which takes the blend's O(dtheta^2) error out.
// Hits in several cells must agree to within delta and the nearest wins; otherwise rays of
// different sectors have crossed over the vertex and it is `ambiguous`. So is a vertex in a folded
// cell: one whose corners do not all turn counter-clockwise about the mean M-hat normal (each ray's
// normals oriented continuously from the seed's, so that non-orientable meshes work), where
// neighbouring rays cross; every later cell of that sector counts as folded too.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "geotrace/engine/model.h"
#include "geotrace/engine/trace.h"

namespace geotrace {

// The automatic ray count (ExpMapOptions::directions = 0) keeps neighbouring rays at most this
// multiple of the mean edge length h apart at radius r, as the plane measures it: N = ceil(2 pi r /
// (kExpMapRaySpacing h)), at least 8; then every gap where neighbouring rays drift farther apart
// than that (negative curvature, ridges, along a boundary) is bisected (docs/mathematics.md §7).
// With the bulge term the error between rays falls at least with the square of their spacing;
// 3/2 h keeps the unit sphere's mean uv error at r = 5 h under 1e-5 (9.7e-6 measured with the 21
// rays it gives on 2562 vertices; 2.1e-5 with 16, 2.9e-6 with 32).
inline constexpr double kExpMapRaySpacing = 1.5;
// The rays auto_directions() gives a disc of radius `radius` on `model`; throws InputError for a
// radius not positive and finite, or more than 1e6 rays.
int auto_directions(const Model& model, double radius);

struct ExpMapOptions {
  double radius = 0.0;  // geodesic radius r of the disc, > 0
  // N radial geodesics at angles 360 k / N (direction_at_angle convention), >= 3; 0 (the default):
  // auto_directions(model, radius).
  int directions = 0;
  Method method = Method::png1;
  TraceOptions trace;  // control (automatic unless set), step (also the sample spacing, > 0), adaptive, projection; length is set to radius
  // png1's automatic steps (about an edge long): the spacing of the samples along a ray, > 0. A
  // fixed step and the straightest rays are sampled at the step.
  Length samples = Length::relative(0.25);
  int threads = 0;     // 0: all cores; the result is the same for any count
};

// A seed's tangent frame in 3D: uv = rho (cos theta, sin theta) is the direction
// cos theta u + sin theta v at the seed. u is direction_at_angle(seed, 0), v the one at 90
// degrees (normal x u), normal the unit M-hat normal there.
struct ExpMapFrame {
  Vec3 u, v, normal;
};

struct ExpMap {
  SurfacePoint seed;
  double radius = 0.0;  // r, as asked
  ExpMapFrame frame;
  std::vector<GeodesicPath> rays;                        // ray k at angle 360 k / N (with tangents, for automatic steps)
  std::vector<std::optional<std::array<double, 2>>> uv;  // per mesh vertex: rho (cos theta, sin theta), or nullopt
  std::size_t inside = 0;     // vertices given uv
  // Vertices left without uv because rays crossed over them (beyond the injectivity radius):
  // found in cells of two or more sectors with different uv, or in a folded cell.
  std::size_t ambiguous = 0;
  std::size_t unmapped = 0;  // SeedExpMap::unmapped
};

// One seed's map in sparse form, as compute_expmaps() delivers it.
struct SeedExpMap {
  std::size_t index = 0;  // the seed's index in the batch
  SurfacePoint seed;
  ExpMapFrame frame;
  int directions = 0;                        // rays traced
  std::vector<std::uint32_t> vertex;         // the vertices given uv, ascending
  std::vector<std::array<double, 2>> uv;     // theirs: rho (cos theta, sin theta)
  std::size_t ambiguous = 0;                 // ExpMap::ambiguous
  // Vertices certainly within r that got no uv: the ambiguous ones, and those at most 0.9 r from
  // the seed along mesh edges (a path on M, so no shorter than the geodesic but for the chords'
  // O(h^2): 10 % is room for edges that bend by up to 90 degrees) that no cell covers, e.g.
  // behind a boundary the rays end at.
  std::size_t unmapped = 0;
};

// Traces the rays (in parallel; the result does not depend on the thread count) and maps the
// vertices. Throws InputError for radius <= 0 or not finite, directions < 3 (other than 0), a step
// not positive and finite, or a seed outside the mesh.
ExpMap compute_expmap(const Model& model, const SurfacePoint& seed, const ExpMapOptions& options);

// The maps of many seeds, one at a time per thread (on options.threads threads, its rays traced in
// parallel), handed to `sink` in seed order from one thread at a time. Only the vertices near a
// seed are looked at (those reached from it along edges within about r), so a seed's cost does
// not grow with the mesh, and at most a few maps per thread are in memory whatever the number of
// seeds. Checks everything compute_expmap() does before the first seed (a seed outside the mesh:
// InputError naming its index); an exception from `sink` cancels the batch and is rethrown.
void compute_expmaps(const Model& model, std::span<const SurfacePoint> seeds, const ExpMapOptions& options,
                     const std::function<void(SeedExpMap&)>& sink);

}  // namespace geotrace
