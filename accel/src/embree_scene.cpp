#include "geotrace/accel/embree_scene.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <span>
#include <type_traits>
#include <string>
#include <utility>
#include <vector>

#include "geotrace/accel/closest_point.h"
#include "geotrace/mesh/errors.h"
#include "embree_ray.h"

namespace geotrace {

namespace {

const char* error_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "RTC_ERROR_NONE";
    case RTC_ERROR_UNKNOWN: return "RTC_ERROR_UNKNOWN";
    case RTC_ERROR_INVALID_ARGUMENT: return "RTC_ERROR_INVALID_ARGUMENT";
    case RTC_ERROR_INVALID_OPERATION: return "RTC_ERROR_INVALID_OPERATION";
    case RTC_ERROR_OUT_OF_MEMORY: return "RTC_ERROR_OUT_OF_MEMORY";
    case RTC_ERROR_UNSUPPORTED_CPU: return "RTC_ERROR_UNSUPPORTED_CPU";
    case RTC_ERROR_CANCELLED: return "RTC_ERROR_CANCELLED";
  }
  return "unknown RTCError";
}

using Triangle = std::array<std::uint32_t, 3>;
using Corners = std::array<Vertex, 3>;
// Embree reads the corners as its index buffer: three 32-bit indices per triangle, 12 bytes apart.
static_assert(sizeof(Corners) == sizeof(Triangle) && std::is_standard_layout_v<Corners>);

constexpr std::uint32_t kNoFace = RTC_INVALID_GEOMETRY_ID;

// Embree treats vertices beyond about 1.8e18 (its FLT_LARGE) as invalid; we stop well before.
constexpr double kMaxCoordinate = 1e18;

// Relative slack on every distance handed to Embree's float BVH: many times the 2^-24 rounding
// of vertices and query points to float and of Embree's box tests, so that the BVH never culls
// what the exact double computation would keep.
constexpr double kFloatSlack = 0x1p-16;

// From this many triangles on, the BVH is built compact (RTC_SCENE_FLAG_COMPACT): on the 1M-face
// torus it saves 27 bytes per face of the process's peak memory (795 -> 768 MB for `geotrace
// info`) and builds no slower, but its rays take about 1.4x as long (1.1 -> 1.6 us), closest
// points the same (3.6 us). Small meshes, where memory does not matter, keep the faster rays.
constexpr std::size_t kCompactSceneTriangles = std::size_t(1) << 18;

// Relative tolerance for a double-precision ray hit point to count as on its triangle.
constexpr double kExactSlack = 0x1p-44;

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr float kFloatMax = std::numeric_limits<float>::max();
constexpr float kFloatInf = std::numeric_limits<float>::infinity();

double max_abs(const Vec3& v) { return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)}); }

// The smallest float >= x, for x >= 0; +inf beyond float's range.
float float_up(double x) {
  if (!(x <= double(kFloatMax))) return kFloatInf;
  const float f = static_cast<float>(x);
  return double(f) < x ? std::nextafter(f, kFloatInf) : f;
}

// The largest float <= x, for x >= 0.
float float_down(double x) {
  if (x >= double(kFloatMax)) return kFloatMax;
  const float f = static_cast<float>(x);
  return double(f) > x ? std::nextafter(f, 0.0f) : f;
}

struct SceneRelease {
  void operator()(RTCScene scene) const noexcept { rtcReleaseScene(scene); }
};
struct GeometryRelease {
  void operator()(RTCGeometry geometry) const noexcept { rtcReleaseGeometry(geometry); }
};
using ScenePtr = std::unique_ptr<RTCSceneTy, SceneRelease>;
using GeometryPtr = std::unique_ptr<RTCGeometryTy, GeometryRelease>;

// The exact double mesh that the float BVH indexes. Embree sees it translated by -centre, so
// float rounding scales with the mesh's size rather than with its distance from the origin.
struct Mesh {
  std::span<const Vec3> positions;
  std::span<const Corners> triangles;  // shared with Embree as its index buffer
  Vec3 centre;                      // of the bounding box
  double extent = 0.0;              // largest |coordinate - centre|
  double magnitude = 0.0;           // largest |coordinate|: scales double rounding

  std::array<Vec3, 3> corners(std::uint32_t face) const {
    const Corners& t = triangles[face];
    return {positions[t[0].idx()], positions[t[1].idx()], positions[t[2].idx()]};
  }
  // Absolute float slack for a query at p reaching out to distance d.
  double float_slack(const Vec3& p, double d) const {
    return kFloatSlack * (extent + max_abs(p - centre) + d);
  }
};

// A point query at p (in the mesh's frame) for Embree (in the centred frame).
RTCPointQuery point_query(const Mesh& mesh, const Vec3& p, float radius) {
  const Vec3 local = p - mesh.centre;
  RTCPointQuery query;
  query.x = static_cast<float>(local.x);
  query.y = static_cast<float>(local.y);
  query.z = static_cast<float>(local.z);
  query.time = 0.0f;
  query.radius = radius;
  return query;
}

void run_point_query(RTCScene scene, RTCPointQuery& query, RTCPointQueryFunction visit,
                     void* search) {
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  rtcPointQuery(scene, &query, &context, visit, search);
}

// ---- closest point ----

struct ClosestSearch {
  const Mesh* mesh = nullptr;
  Vec3 p;
  double best_distance2 = 0.0;  // starts at squared_within(radius); a face there is kept
  std::uint32_t face = kNoFace;
  ClosestOnTriangle best;
};

// The largest squared distance whose square root (the distance we report) is at most radius.
double squared_within(double radius) {
  if (std::isinf(radius)) return radius;
  double r2 = radius * radius;
  while (std::sqrt(r2) > radius) r2 = std::nextafter(r2, 0.0);
  while (std::sqrt(std::nextafter(r2, kInfinity)) <= radius) r2 = std::nextafter(r2, kInfinity);
  return r2;
}

// The float radius Embree may cull with when the exact answer is at distance d from p.
float culling_radius(const Mesh& mesh, const Vec3& p, double d) {
  return float_up(d + mesh.float_slack(p, d));
}

// Embree calls this for every triangle in the BVH leaves that the query sphere reaches.
bool visit_closest(RTCPointQueryFunctionArguments* args) {
  auto& search = *static_cast<ClosestSearch*>(args->userPtr);
  const std::uint32_t face = args->primID;
  const auto [a, b, c] = search.mesh->corners(face);
  const ClosestOnTriangle on = closest_point_on_triangle(search.p, a, b, c);
  const bool better = on.distance2 < search.best_distance2 ||
                      (on.distance2 == search.best_distance2 && face < search.face);
  if (!better) return false;
  search.best = on;
  search.best_distance2 = on.distance2;
  search.face = face;
  const float radius = culling_radius(*search.mesh, search.p, std::sqrt(on.distance2));
  if (radius >= args->query->radius) return false;
  args->query->radius = radius;
  return true;  // the query radius shrank
}

// ---- rays ----

struct Ray {
  Vec3 origin, dir;
  double tmin = 0.0, tmax = 0.0;
  double length = 0.0;  // |dir|; Embree traces the unit direction, so its t is ours * length
};

// The ray if Embree can trace it: finite, in float range, non-zero direction, non-empty range
// (clipped to t >= 0, as Embree traces forward only).
std::optional<Ray> make_ray(const Vec3& origin, const Vec3& dir, double tmin, double tmax) {
  Ray ray{origin, dir, std::max(tmin, 0.0), tmax, norm(dir)};
  if (!is_finite(origin) || max_abs(origin) > kMaxCoordinate || !is_finite(dir) ||
      !(ray.length > 0.0) || !std::isfinite(ray.length) || !(ray.tmin <= ray.tmax))
    return std::nullopt;
  return ray;
}

struct FloatHit {
  std::uint32_t face = 0;
  float t = 0.0f;  // along the unit direction
  float u = 0.0f, v = 0.0f;
};

std::optional<FloatHit> trace(RTCScene scene, const Mesh& mesh, const Ray& ray, float tnear,
                              float tfar) {
  const Vec3 local = ray.origin - mesh.centre;
  const Vec3 unit = ray.dir / ray.length;
  const RTCRayHit rayhit = intersect_ray(scene, local, unit, tnear, tfar);
  if (rayhit.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  return FloatHit{rayhit.hit.primID, rayhit.ray.tfar, rayhit.hit.u, rayhit.hit.v};
}

// The ray's double-precision hit with `face`: t where it meets the face's exact plane, if that t
// is in range and the point lies on the triangle (up to double rounding). Bary are those of the
// nearest point of the triangle, so they are in [0, 1] even when rounding puts the point a hair
// outside.
std::optional<TriangleScene::Hit> exact_hit(const Mesh& mesh, const Ray& ray, std::uint32_t face) {
  const auto [a, b, c] = mesh.corners(face);
  const Vec3 n = cross(b - a, c - a);
  const double t = dot(n, a - ray.origin) / dot(n, ray.dir);
  if (!(t >= ray.tmin && t <= ray.tmax)) return std::nullopt;  // also rejects NaN
  const Vec3 point = ray.origin + t * ray.dir;
  const ClosestOnTriangle on = closest_point_on_triangle(point, a, b, c);
  const double tolerance = kExactSlack * (mesh.magnitude + max_abs(point));
  if (!(on.distance2 <= tolerance * tolerance)) return std::nullopt;
  return TriangleScene::Hit{face, t, point, on.bary};
}

struct NearbyHitSearch {
  const Mesh* mesh = nullptr;
  const Ray* ray = nullptr;
  std::optional<TriangleScene::Hit> best;
};

// Tests every triangle near Embree's hit exactly; keeps the smallest t (then the lowest face).
bool visit_nearby_hit(RTCPointQueryFunctionArguments* args) {
  auto& search = *static_cast<NearbyHitSearch*>(args->userPtr);
  const auto hit = exact_hit(*search.mesh, *search.ray, args->primID);
  if (hit && (!search.best || hit->t < search.best->t ||
              (hit->t == search.best->t && hit->face < search.best->face)))
    search.best = hit;
  return false;
}

}  // namespace

struct EmbreeDevice::State {
  RTCDevice device = nullptr;
  std::mutex mutex;     // Embree may report errors from several threads
  std::string message;  // first message since the last check()

  ~State() {
    if (device) rtcReleaseDevice(device);
  }

  static void record_error(void* user, RTCError, const char* message) {
    auto& state = *static_cast<State*>(user);
    const std::lock_guard lock(state.mutex);
    if (state.message.empty() && message) state.message = message;
  }
};

EmbreeDevice::EmbreeDevice(const std::string& config) : state_(std::make_unique<State>()) {
  state_->device = rtcNewDevice(config.c_str());
  if (!state_->device)  // Embree 3 keeps only the error code of a failed creation, no message
    throw Error("Embree could not create a device with config \"" + config +
                "\": " + error_name(rtcGetDeviceError(nullptr)));
  rtcSetDeviceErrorFunction(state_->device, &State::record_error, state_.get());
}

EmbreeDevice::~EmbreeDevice() = default;
EmbreeDevice::EmbreeDevice(EmbreeDevice&&) noexcept = default;
EmbreeDevice& EmbreeDevice::operator=(EmbreeDevice&&) noexcept = default;

RTCDeviceTy* EmbreeDevice::handle() const noexcept { return state_ ? state_->device : nullptr; }

void EmbreeDevice::check(std::string_view operation) const {
  const RTCError code = rtcGetDeviceError(state_->device);
  if (code == RTC_ERROR_NONE) return;
  std::string message;
  {
    const std::lock_guard lock(state_->mutex);
    message.swap(state_->message);
  }
  throw Error("Embree: " + std::string(operation) + " failed: " + error_name(code) +
              (message.empty() ? std::string() : " (" + message + ")"));
}

struct TriangleScene::Impl {
  EmbreeDevice device;
  std::vector<Vec3> own_positions;     // the copies `mesh` views, unless the caller keeps the arrays
  std::vector<Corners> own_triangles;
  Mesh mesh;
  std::vector<float> vertices;  // centred x, y, z per vertex, plus the padding for 16-byte loads
  ScenePtr scene;
};

namespace {

// Rejects what Embree cannot index or represent: too many triangles, corners out of range,
// non-finite or huge vertices.
void check_input(std::span<const Vec3> positions, std::span<const Corners> triangles) {
  if (triangles.size() >= kNoFace)
    throw InputError("TriangleScene: " + std::to_string(triangles.size()) +
                     " triangles exceed Embree's 32-bit primitive ids");
  for (std::size_t t = 0; t < triangles.size(); ++t)
    for (const Vertex v : triangles[t])
      if (v.idx() >= positions.size())
        throw InputError("TriangleScene: triangle " + std::to_string(t) + " uses vertex " +
                         std::to_string(v.idx()) + " of " + std::to_string(positions.size()));
  for (std::size_t v = 0; v < positions.size(); ++v) {
    if (!is_finite(positions[v]))
      throw InputError("TriangleScene: vertex " + std::to_string(v) + " is not finite");
    if (max_abs(positions[v]) > kMaxCoordinate)
      throw InputError("TriangleScene: vertex " + std::to_string(v) +
                       " has a coordinate beyond Embree's range (1e18)");
  }
}

// The mesh's frame (bounding-box centre, extent, magnitude) and Embree's centred float copy of
// its vertices.
void place_vertices(Mesh& mesh, std::vector<float>& vertices) {
  const std::span<const Vec3> positions = mesh.positions;
  Vec3 lo = positions.empty() ? Vec3{} : positions[0], hi = lo;
  for (const Vec3& p : positions) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    mesh.magnitude = std::max(mesh.magnitude, max_abs(p));
  }
  mesh.centre = 0.5 * (lo + hi);
  vertices.reserve(3 * positions.size() + 1);
  for (const Vec3& p : positions) {
    const Vec3 local = p - mesh.centre;
    mesh.extent = std::max(mesh.extent, max_abs(local));
    for (const double x : {local.x, local.y, local.z}) vertices.push_back(static_cast<float>(x));
  }
  vertices.push_back(0.0f);
}

// Embree's BVH over the mesh (not empty), reading `vertices` and the mesh's corners in place.
ScenePtr build_bvh(const EmbreeDevice& device, const Mesh& mesh, const std::vector<float>& vertices);

}  // namespace

TriangleScene::TriangleScene(std::span<const Vec3> positions, std::span<const Triangle> triangles)
    : TriangleScene(copied(positions, triangles)) {}

std::unique_ptr<TriangleScene::Impl> TriangleScene::copied(std::span<const Vec3> positions,
                                                           std::span<const Triangle> triangles) {
  auto impl = std::make_unique<Impl>();
  impl->own_positions.assign(positions.begin(), positions.end());
  impl->own_triangles.reserve(triangles.size());
  for (const Triangle& t : triangles) impl->own_triangles.push_back({Vertex(t[0]), Vertex(t[1]), Vertex(t[2])});
  impl->mesh.positions = impl->own_positions;
  impl->mesh.triangles = impl->own_triangles;
  return impl;
}

TriangleScene TriangleScene::viewing(std::span<const Vec3> positions, std::span<const Corners> triangles) {
  auto impl = std::make_unique<Impl>();
  impl->mesh.positions = positions;
  impl->mesh.triangles = triangles;
  return TriangleScene(std::move(impl));
}

TriangleScene::TriangleScene(std::unique_ptr<Impl> impl) {
  check_input(impl->mesh.positions, impl->mesh.triangles);
  place_vertices(impl->mesh, impl->vertices);
  if (!impl->mesh.triangles.empty()) impl->scene = build_bvh(impl->device, impl->mesh, impl->vertices);
  impl_ = std::move(impl);
}

namespace {

ScenePtr build_bvh(const EmbreeDevice& embree, const Mesh& mesh, const std::vector<float>& vertices) {
  const RTCDevice device = embree.handle();
  ScenePtr owned(rtcNewScene(device));
  RTCScene scene = owned.get();
  rtcSetSceneFlags(scene, mesh.triangles.size() >= kCompactSceneTriangles
                              ? RTCSceneFlags(RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_COMPACT)
                              : RTC_SCENE_FLAG_ROBUST);
  // HIGH (spatial splits) measured no faster for closest points or rays on the bunny and
  // nefertiti, and would hand the same triangle to the point-query callback more than once.
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_MEDIUM);
  const GeometryPtr geometry(rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE));
  rtcSetSharedGeometryBuffer(geometry.get(), RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                             vertices.data(), 0, 3 * sizeof(float), mesh.positions.size());
  rtcSetSharedGeometryBuffer(geometry.get(), RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                             mesh.triangles.data(), 0, sizeof(Corners), mesh.triangles.size());
  rtcCommitGeometry(geometry.get());
  rtcAttachGeometryByID(scene, geometry.get(), 0);
  embree.check("building the triangle geometry");
  rtcCommitScene(scene);
  embree.check("committing the triangle scene");
  return owned;
}

}  // namespace

TriangleScene::~TriangleScene() = default;
TriangleScene::TriangleScene(TriangleScene&&) noexcept = default;
TriangleScene& TriangleScene::operator=(TriangleScene&&) noexcept = default;

std::size_t TriangleScene::face_count() const noexcept { return impl_->mesh.triangles.size(); }

std::optional<TriangleScene::Closest> TriangleScene::closest_point(const Vec3& p,
                                                                   double radius) const {
  const Mesh& mesh = impl_->mesh;
  if (face_count() == 0 || !is_finite(p) || max_abs(p) > kMaxCoordinate || !(radius >= 0.0))
    return std::nullopt;
  ClosestSearch search{&mesh, p, squared_within(radius), kNoFace, {}};
  RTCPointQuery query = point_query(mesh, p, culling_radius(mesh, p, radius));
  run_point_query(impl_->scene.get(), query, &visit_closest, &search);
  if (search.face == kNoFace) return std::nullopt;
  return Closest{search.face, search.best.point, search.best.bary,
                 std::sqrt(search.best.distance2)};
}

std::optional<TriangleScene::Hit> TriangleScene::intersect(const Vec3& origin, const Vec3& dir,
                                                           double tmin, double tmax) const {
  const auto ray = make_ray(origin, dir, tmin, tmax);
  if (face_count() == 0 || !ray) return std::nullopt;
  const Mesh& mesh = impl_->mesh;
  RTCScene scene = impl_->scene.get();
  // Embree's window is widened by the float slack; hits outside [tmin, tmax] are then rejected
  // exactly, in double.
  const double slack = mesh.float_slack(origin, 0.0);
  float tnear = float_down(std::max(0.0, ray->tmin * ray->length * (1.0 - kFloatSlack) - slack));
  const float tfar = float_up(ray->tmax * ray->length * (1.0 + kFloatSlack) + slack);
  while (const auto found = trace(scene, mesh, *ray, tnear, tfar)) {
    if (auto hit = exact_hit(mesh, *ray, found->face)) return hit;
    // In double the ray misses Embree's face (it crosses a neighbour near a shared edge, or the
    // hit is just outside [tmin, tmax]): test every triangle around the float hit exactly.
    const double t = double(found->t) / ray->length;
    NearbyHitSearch search{&mesh, &*ray, std::nullopt};
    RTCPointQuery query =
        point_query(mesh, ray->origin + t * ray->dir, float_up(mesh.float_slack(origin, found->t)));
    run_point_query(scene, query, &visit_nearby_hit, &search);
    if (search.best) return search.best;
    // Nothing there in double (a grazing ray, or a hit before tmin): look further along.
    tnear = std::nextafter(found->t, kFloatInf);
  }
  return std::nullopt;
}

std::optional<TriangleScene::Hit> TriangleScene::intersect_fast(const Vec3& origin, const Vec3& dir,
                                                                double tmin, double tmax) const {
  const auto ray = make_ray(origin, dir, tmin, tmax);
  if (face_count() == 0 || !ray) return std::nullopt;
  const auto found = trace(impl_->scene.get(), impl_->mesh, *ray,
                           float_down(ray->tmin * ray->length), float_up(ray->tmax * ray->length));
  if (!found) return std::nullopt;
  const double t = double(found->t) / ray->length;
  const double u = found->u, v = found->v;
  return Hit{found->face, t, ray->origin + t * ray->dir, {1.0 - u - v, u, v}};
}

}  // namespace geotrace
