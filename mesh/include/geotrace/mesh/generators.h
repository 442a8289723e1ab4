// Meshes sampled from analytic surfaces, with exact unit normals as their file normals, and a
// few combinatorial surfaces (Moebius strip, Klein bottle, RP^2) for topology tests.
#pragma once

#include <cstdint>

#include "geotrace/mesh/soup.h"

namespace geotrace {

// Unit icosphere: the icosahedron subdivided `level` times, vertices projected onto the sphere.
// level 0..4 gives 12, 42, 162, 642, 2562 vertices (h = 0.150730 at level 3).
TriangleSoup make_icosphere(int level);
// Torus ((R + r cos v) cos u, (R + r cos v) sin u, r sin v) on an nu x nv grid. Closed, chi 0.
TriangleSoup make_torus(int nu, int nv, double major_radius, double minor_radius);
// Ellipsoid (a cos u sin v, b sin u sin v, c cos v): nu around, nv rows between the poles.
TriangleSoup make_ellipsoid(int nu, int nv, double a, double b, double c);
// Hyperboloid of one sheet (a cos v sqrt(1+u^2), a sin v sqrt(1+u^2), c u), u in [-1,1]:
// nv around, nu rows along u. Open: two boundary loops.
TriangleSoup make_hyperboloid(int nu, int nv, double a, double c);
// Flat unit disc in the z = 0 plane: a centre vertex, `rings` rings of `sectors` vertices.
TriangleSoup make_disc(int rings, int sectors);
// Moebius strip of half-width w around a circle of radius 1, n columns of `rows` quads across:
// (rows + 1) x n vertices, 2 rows n triangles; the last column joins the first upside down.
TriangleSoup make_moebius(int n, double half_width, int rows = 1);
// Klein bottle, figure-8 immersion on an nu x nv grid, glued (u + 2 pi, v) ~ (u, -v).
TriangleSoup make_klein_bottle(int nu, int nv);
// Real projective plane: the hemi-icosahedron (6 vertices, 10 faces, chi 1).
TriangleSoup make_rp2();

}  // namespace geotrace
