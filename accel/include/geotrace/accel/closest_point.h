// Exact (double-precision) closest point on one triangle: the kernel behind TriangleScene's
// closest-point queries and the brute-force oracle that checks them.
#pragma once

#include <array>

#include "geotrace/mesh/vec3.h"

namespace geotrace {

struct ClosestOnTriangle {
  Vec3 point;                    // closest point of triangle (a, b, c) to the query
  std::array<double, 3> bary{};  // weights of a, b, c: each in [0, 1], summing to 1
  double distance2 = 0.0;        // squared distance from the query to `point`
};

// Closest point of the solid triangle (a, b, c) to p. Robust for skinny and degenerate
// (zero-area) triangles: when p projects outside the triangle, or the triangle has no area, the
// answer is the nearest point of the three edges. Vertex-region answers are the vertex itself,
// bit for bit, so faces sharing a vertex report identical distances there. A non-finite p gives
// a non-finite distance2.
inline ClosestOnTriangle closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b,
                                                   const Vec3& c) noexcept;

// ---------------------------------------------------------------------------------------------
// Implementation

namespace closest_point_detail {

struct SegmentPoint {
  Vec3 point;
  double t = 0.0;  // 0 at u, 1 at v
  double distance2 = 0.0;
};

// Nearest point of the segment [u, v] to p; the endpoints come back exactly.
inline SegmentPoint closest_on_segment(const Vec3& p, const Vec3& u, const Vec3& v) noexcept {
  const Vec3 d = v - u;
  const double dd = norm2(d);
  const double s = dd > 0.0 ? dot(p - u, d) / dd : 0.0;
  SegmentPoint out;
  if (s <= 0.0) {
    out.point = u;
  } else if (s >= 1.0) {
    out.point = v;
    out.t = 1.0;
  } else {
    out.point = u + s * d;
    out.t = s;
  }
  out.distance2 = norm2(p - out.point);
  return out;
}

}  // namespace closest_point_detail

inline ClosestOnTriangle closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b,
                                                   const Vec3& c) noexcept {
  using closest_point_detail::closest_on_segment;
  const Vec3 ab = b - a, bc = c - b, ca = a - c;
  const Vec3 n = cross(ab, -ca);
  if (norm2(n) > 0.0) {
    // |n| times twice the signed area that p's projection spans with each edge; each is
    // positive on the triangle's side of its edge. Measuring from an endpoint of the edge (not
    // from p) keeps the rounding error linear, not quadratic, in p's distance.
    const double wa = dot(p - b, cross(n, bc));
    const double wb = dot(p - c, cross(n, ca));
    const double wc = dot(p - a, cross(n, ab));
    const double sum = wa + wb + wc;  // |n|^2 up to rounding
    if (wa >= 0.0 && wb >= 0.0 && wc >= 0.0 && sum > 0.0) {
      ClosestOnTriangle out;
      out.bary = {wa / sum, wb / sum, wc / sum};
      out.point = out.bary[0] * a + out.bary[1] * b + out.bary[2] * c;
      out.distance2 = norm2(p - out.point);
      return out;
    }
  }
  const auto on_ab = closest_on_segment(p, a, b);
  const auto on_bc = closest_on_segment(p, b, c);
  const auto on_ca = closest_on_segment(p, c, a);
  ClosestOnTriangle out{on_ab.point, {1.0 - on_ab.t, on_ab.t, 0.0}, on_ab.distance2};
  if (on_bc.distance2 < out.distance2)
    out = {on_bc.point, {0.0, 1.0 - on_bc.t, on_bc.t}, on_bc.distance2};
  if (on_ca.distance2 < out.distance2)
    out = {on_ca.point, {on_ca.t, 0.0, 1.0 - on_ca.t}, on_ca.distance2};
  return out;
}

}  // namespace geotrace
