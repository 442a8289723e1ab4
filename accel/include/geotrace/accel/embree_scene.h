// Thin, move-only RAII layer over Embree 3: a device, and a triangle scene that answers exact
// closest-point queries and ray casts. Embree works in float; the scene keeps a double copy of
// the mesh and uses Embree's BVH only to find candidates, so closest points (and refined ray
// hits) are exact in double precision.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "geotrace/mesh/handles.h"
#include "geotrace/mesh/vec3.h"

// Embree's opaque device (RTCDevice is RTCDeviceTy*), declared so this header needs no Embree
// include: accel links Embree privately.
struct RTCDeviceTy;

namespace geotrace {

// An Embree device whose error callback is installed at creation. Setup code calls check()
// after Embree calls to turn a recorded error into an exception; hot-path queries never check.
class EmbreeDevice {
 public:
  // `config` is Embree's configuration string (e.g. "threads=4"); empty means Embree's defaults.
  // \throw Error naming the config and Embree's error code when Embree refuses to create it.
  explicit EmbreeDevice(const std::string& config = {});
  ~EmbreeDevice();
  EmbreeDevice(EmbreeDevice&&) noexcept;
  EmbreeDevice& operator=(EmbreeDevice&&) noexcept;

  RTCDeviceTy* handle() const noexcept;  // nullptr once moved from

  // \throw Error naming `operation`, Embree's error code and the callback's message when an
  // Embree call on this thread has failed since the last check. Not on a moved-from device.
  void check(std::string_view operation) const;

 private:
  struct State;  // on the heap: its address is the error callback's user pointer
  std::unique_ptr<State> state_;
};

// One Embree triangle geometry over a triangle list; primID == index into `triangles`.
// Built once (robust scene flag, medium build quality, on its own EmbreeDevice), then read-only:
// every query may run concurrently from any number of threads. A moved-from scene may only be
// assigned to or destroyed.
class TriangleScene {
 public:
  // Copies the mesh. An empty triangle list is allowed (every query then misses).
  // \throw InputError for a non-finite vertex, a coordinate beyond Embree's float range (1e18)
  //        or a triangle index out of range; Error when Embree fails to build the BVH.
  TriangleScene(std::span<const Vec3> positions,
                std::span<const std::array<std::uint32_t, 3>> triangles);
  // The same over arrays the caller keeps alive and unchanged for the scene's whole life (a
  // HalfedgeMesh's positions and face corners): no copy, 24 bytes per vertex and 12 per face
  // less (24 MB on the 1M-face torus).
  static TriangleScene viewing(std::span<const Vec3> positions, std::span<const std::array<Vertex, 3>> triangles);
  ~TriangleScene();
  TriangleScene(TriangleScene&&) noexcept;
  TriangleScene& operator=(TriangleScene&&) noexcept;

  struct Closest {
    std::uint32_t face = 0;
    Vec3 point;
    std::array<double, 3> bary{};  // weights of the face's corners in the given order
    double distance = 0.0;
  };
  // The exact closest point of the mesh to p within `radius` (inclusive). Nullopt when no face
  // is that close, p is not finite or beyond 1e18, or radius is negative or NaN. Among
  // equidistant faces the lowest index wins, so the answer does not depend on BVH traversal.
  std::optional<Closest> closest_point(
      const Vec3& p, double radius = std::numeric_limits<double>::infinity()) const;

  struct Hit {
    std::uint32_t face = 0;
    double t = 0.0;  // hit point = origin + t * dir (dir need not be unit length)
    Vec3 point;
    std::array<double, 3> bary{};  // weights of the face's corners in the given order
  };
  // First hit of origin + t * dir for t in [tmin, tmax] (tmin < 0 counts as 0). Embree finds
  // the hit in float; t and the point are then recomputed in double on the face's exact plane.
  // If the ray misses that face in double (it crossed a neighbour within float rounding of their
  // shared edge), every triangle around the hit is tested exactly and the first double hit wins,
  // so the face and bary (in [0, 1]) are those of the double-precision hit. Only surfaces closer
  // along the ray than float rounding (~1e-7 of the mesh size) can be taken in the wrong order.
  // Nullopt on a miss, a zero or non-finite direction, a non-finite origin or an empty range.
  std::optional<Hit> intersect(const Vec3& origin, const Vec3& dir, double tmin, double tmax) const;

  // For rendering: the same ray, answered with Embree's float result as is (t, and u, v turned
  // into bary = {1 - u - v, u, v}) without double refinement. Bary may stray outside [0, 1] by
  // float rounding.
  std::optional<Hit> intersect_fast(const Vec3& origin, const Vec3& dir, double tmin,
                                    double tmax) const;

  std::size_t face_count() const noexcept;

 private:
  struct Impl;
  explicit TriangleScene(std::unique_ptr<Impl> impl);  // checks the input, builds the BVH
  static std::unique_ptr<Impl> copied(std::span<const Vec3> positions,
                                      std::span<const std::array<std::uint32_t, 3>> triangles);
  std::unique_ptr<const Impl> impl_;
};

}  // namespace geotrace
