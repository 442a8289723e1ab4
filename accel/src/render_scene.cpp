#include "geotrace/accel/render_scene.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "geotrace/accel/embree_scene.h"
#include "geotrace/mesh/errors.h"
#include "embree_ray.h"

namespace geotrace {

namespace {

constexpr unsigned kTriangleGeometry = 0, kTubeGeometry = 1;

struct SceneRelease {
  void operator()(RTCScene scene) const noexcept { rtcReleaseScene(scene); }
};
struct GeometryRelease {
  void operator()(RTCGeometry geometry) const noexcept { rtcReleaseGeometry(geometry); }
};
using ScenePtr = std::unique_ptr<RTCSceneTy, SceneRelease>;
using GeometryPtr = std::unique_ptr<RTCGeometryTy, GeometryRelease>;

// Throws InputError for sizes that disagree and indices out of range.
void check_indices(std::size_t positions, std::span<const std::array<std::uint32_t, 3>> triangles, std::size_t tube_points,
                   std::size_t tube_radii, std::span<const std::uint32_t> segments) {
  if (tube_radii != tube_points)
    throw InputError("RenderScene: " + std::to_string(tube_radii) + " radii for " + std::to_string(tube_points) +
                     " tube points");
  for (std::size_t t = 0; t < triangles.size(); ++t)
    for (const std::uint32_t v : triangles[t])
      if (v >= positions)
        throw InputError("RenderScene: triangle " + std::to_string(t) + " uses vertex " + std::to_string(v) + " of " +
                         std::to_string(positions));
  for (std::size_t k = 0; k < segments.size(); ++k)
    if (std::size_t(segments[k]) + 1 >= tube_points)
      throw InputError("RenderScene: tube segment " + std::to_string(k) + " starts at point " +
                       std::to_string(segments[k]) + " of " + std::to_string(tube_points));
}

// The centre of the bounding box of every point; throws InputError for a point that is not
// finite or a tube radius that is not positive and finite.
Vec3 checked_centre(std::span<const Vec3> positions, std::span<const Vec3> tube_points, std::span<const double> tube_radii) {
  Vec3 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::infinity()};
  Vec3 hi = -lo;
  auto extend = [&](const Vec3& p, const char* what, std::size_t i) {
    if (!is_finite(p)) throw InputError(std::string("RenderScene: ") + what + " " + std::to_string(i) + " is not finite");
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  };
  for (std::size_t v = 0; v < positions.size(); ++v) extend(positions[v], "vertex", v);
  for (std::size_t v = 0; v < tube_points.size(); ++v) {
    extend(tube_points[v], "tube point", v);
    if (!(tube_radii[v] > 0.0) || !std::isfinite(tube_radii[v]))
      throw InputError("RenderScene: tube radius " + std::to_string(v) + " is not positive and finite");
  }
  return positions.empty() && tube_points.empty() ? Vec3{} : 0.5 * (lo + hi);
}

// A buffer Embree reads in place.
struct SharedBuffer {
  RTCFormat format;
  void* data;
  std::size_t stride, count;
};

// Attaches a geometry of `type` over shared vertex and index buffers to `scene` as geometry `id`.
void attach(const EmbreeDevice& device, RTCScene scene, RTCGeometryType type, unsigned id, const SharedBuffer& vertices,
            const SharedBuffer& indices, const char* what) {
  const GeometryPtr geometry(rtcNewGeometry(device.handle(), type));
  rtcSetSharedGeometryBuffer(geometry.get(), RTC_BUFFER_TYPE_VERTEX, 0, vertices.format, vertices.data, 0,
                             vertices.stride, vertices.count);
  rtcSetSharedGeometryBuffer(geometry.get(), RTC_BUFFER_TYPE_INDEX, 0, indices.format, indices.data, 0, indices.stride,
                             indices.count);
  rtcCommitGeometry(geometry.get());
  rtcAttachGeometryByID(scene, geometry.get(), id);
  device.check(what);
}

}  // namespace

struct RenderScene::Impl {
  EmbreeDevice device;
  Vec3 centre;  // Embree sees everything translated by -centre, so float rounding scales with the size
  std::vector<float> vertices;  // x, y, z per mesh vertex, plus padding for Embree's 16-byte loads
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<std::array<float, 4>> tube_vertices;  // x, y, z, radius
  std::vector<std::uint32_t> segments;
  ScenePtr scene;
};

RenderScene::RenderScene(std::span<const Vec3> positions, std::span<const std::array<std::uint32_t, 3>> triangles,
                         std::span<const Vec3> tube_points, std::span<const double> tube_radii,
                         std::span<const std::uint32_t> segments) {
  auto impl = std::make_unique<Impl>();
  check_indices(positions.size(), triangles, tube_points.size(), tube_radii.size(), segments);
  impl->centre = checked_centre(positions, tube_points, tube_radii);
  impl->vertices.reserve(3 * positions.size() + 1);
  for (const Vec3& p : positions) {
    const Vec3 local = p - impl->centre;
    for (const double x : {local.x, local.y, local.z}) impl->vertices.push_back(static_cast<float>(x));
  }
  impl->vertices.push_back(0.0f);
  impl->triangles.assign(triangles.begin(), triangles.end());
  impl->tube_vertices.reserve(tube_points.size());
  for (std::size_t v = 0; v < tube_points.size(); ++v) {
    const Vec3 local = tube_points[v] - impl->centre;
    impl->tube_vertices.push_back(
        {static_cast<float>(local.x), static_cast<float>(local.y), static_cast<float>(local.z), static_cast<float>(tube_radii[v])});
  }
  impl->segments.assign(segments.begin(), segments.end());

  impl->scene.reset(rtcNewScene(impl->device.handle()));
  RTCScene scene = impl->scene.get();
  // Robust traversal is watertight: a ray through a shared edge or vertex hits one of its faces
  // (the default mode lets such rays through, speckling the picture with background).
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_MEDIUM);
  if (!triangles.empty())
    attach(impl->device, scene, RTC_GEOMETRY_TYPE_TRIANGLE, kTriangleGeometry,
           {RTC_FORMAT_FLOAT3, impl->vertices.data(), 3 * sizeof(float), positions.size()},
           {RTC_FORMAT_UINT3, impl->triangles.data(), sizeof(std::array<std::uint32_t, 3>), triangles.size()},
           "building the render triangles");
  if (!segments.empty())
    attach(impl->device, scene, RTC_GEOMETRY_TYPE_ROUND_LINEAR_CURVE, kTubeGeometry,
           {RTC_FORMAT_FLOAT4, impl->tube_vertices.data(), sizeof(std::array<float, 4>), tube_points.size()},
           {RTC_FORMAT_UINT, impl->segments.data(), sizeof(std::uint32_t), segments.size()}, "building the render tubes");
  rtcCommitScene(scene);
  impl->device.check("committing the render scene");
  impl_ = std::move(impl);
}

RenderScene::~RenderScene() = default;
RenderScene::RenderScene(RenderScene&&) noexcept = default;
RenderScene& RenderScene::operator=(RenderScene&&) noexcept = default;

RenderScene::Hit RenderScene::intersect(const Vec3& origin, const Vec3& dir, float tfar) const noexcept {
  const Vec3 local = origin - impl_->centre;
  const RTCRayHit rayhit = intersect_ray(impl_->scene.get(), local, dir, 0.0f, tfar);
  Hit hit;
  if (rayhit.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
  hit.kind = rayhit.hit.geomID == kTriangleGeometry ? Hit::Kind::triangle : Hit::Kind::tube;
  hit.primitive = rayhit.hit.primID;
  hit.t = rayhit.ray.tfar;
  hit.u = rayhit.hit.u;
  hit.v = rayhit.hit.v;
  hit.normal = {rayhit.hit.Ng_x, rayhit.hit.Ng_y, rayhit.hit.Ng_z};
  return hit;
}

}  // namespace geotrace
