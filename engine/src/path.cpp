#include "geotrace/engine/path.h"

namespace geotrace {

Vec3 transport(const GeodesicPath& path, const Vec3& v) noexcept {
  const Vec3 b0 = cross(path.start_normal, path.start_tangent), b1 = cross(path.end_normal, path.end_tangent);
  return dot(v, path.start_tangent) * path.end_tangent + dot(v, b0) * b1 + dot(v, path.start_normal) * path.end_normal;
}

}  // namespace geotrace
