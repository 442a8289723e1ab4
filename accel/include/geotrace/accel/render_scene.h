// An Embree scene for drawing pictures: the mesh's triangles and round tubes (Embree round linear
// curves) in one BVH, so that one ray finds whichever is nearer and tubes are hidden exactly where
// the surface or another tube is in front of them. Everything is float, as a renderer needs:
// unlike TriangleScene there is no double refinement.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>

#include "geotrace/mesh/vec3.h"

namespace geotrace {

class RenderScene {
 public:
  // Tubes: segment k joins tube_points[segments[k]] and tube_points[segments[k] + 1], with radii
  // tube_radii at those points (so a polyline of n points is n - 1 consecutive segments, and runs
  // of points that no segment joins are separate tubes). Triangles keep their index:
  // primitive == index into `triangles`, and (u, v) are the weights of corners 1 and 2.
  // \throw InputError for a non-finite point or radius, a radius not positive, or an index out of
  //        range; Error when Embree fails to build the BVH.
  RenderScene(std::span<const Vec3> positions, std::span<const std::array<std::uint32_t, 3>> triangles,
              std::span<const Vec3> tube_points, std::span<const double> tube_radii,
              std::span<const std::uint32_t> segments);
  ~RenderScene();
  RenderScene(RenderScene&&) noexcept;
  RenderScene& operator=(RenderScene&&) noexcept;

  struct Hit {
    enum class Kind : std::uint8_t { none, triangle, tube } kind = Kind::none;
    std::uint32_t primitive = 0;  // face, or segment index
    float t = 0.0f;               // along the unit direction
    float u = 0.0f, v = 0.0f;     // triangle: weights of corners 1 and 2; tube: position along the segment
    Vec3 normal;                  // geometric normal, not unit (for tubes, of the tube's surface)
  };
  // The nearest hit of origin + t * dir, t in [0, tfar], dir a unit vector. Safe to call from any
  // number of threads at once.
  Hit intersect(const Vec3& origin, const Vec3& dir, float tfar) const noexcept;

 private:
  struct Impl;
  std::unique_ptr<const Impl> impl_;
};

}  // namespace geotrace
