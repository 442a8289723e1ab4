// One ray against an Embree scene, shared by the projection scene and the render scene: the
// RTCRayHit filled in (origin relative to the scene's centre, float precision) and intersected.
#pragma once

#include <embree3/rtcore.h>

#include "geotrace/mesh/vec3.h"

namespace geotrace {

// The first hit of the ray origin + t dir, tnear <= t <= tfar, in `scene` (origin and dir in the
// scene's own, centred frame). hit.geomID is RTC_INVALID_GEOMETRY_ID where nothing is hit.
inline RTCRayHit intersect_ray(RTCScene scene, const Vec3& origin, const Vec3& dir, float tnear, float tfar) {
  RTCRayHit rayhit;
  rayhit.ray.org_x = static_cast<float>(origin.x);
  rayhit.ray.org_y = static_cast<float>(origin.y);
  rayhit.ray.org_z = static_cast<float>(origin.z);
  rayhit.ray.tnear = tnear;
  rayhit.ray.dir_x = static_cast<float>(dir.x);
  rayhit.ray.dir_y = static_cast<float>(dir.y);
  rayhit.ray.dir_z = static_cast<float>(dir.z);
  rayhit.ray.time = 0.0f;
  rayhit.ray.tfar = tfar;
  rayhit.ray.mask = ~0u;
  rayhit.ray.id = 0;
  rayhit.ray.flags = 0;
  rayhit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rayhit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  rtcIntersect1(scene, &context, &rayhit);
  return rayhit;
}

}  // namespace geotrace
