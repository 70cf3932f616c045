// One ray through an Embree scene, for the tests that check geometry
// against their own expectations.
#ifndef SKELRAY_TESTS_EMBREE_SUPPORT_H_
#define SKELRAY_TESTS_EMBREE_SUPPORT_H_

#include <cmath>

#include <embree3/rtcore.h>
#include <glm/vec3.hpp>

namespace test_support {

// The first hit of a ray: whether there is one, its distance, and the
// geometry, primitive and instance (joint) hit.
struct RayHit {
  bool hit = false;
  double t = 0;
  unsigned geom = RTC_INVALID_GEOMETRY_ID;
  unsigned inst = RTC_INVALID_GEOMETRY_ID;
  unsigned prim = RTC_INVALID_GEOMETRY_ID;
};

// Intersects one ray (from `org` along `dir`, beyond `tnear`, at shutter
// `time`, seeing the geometries `mask` allows) with rtcIntersect1.
inline RayHit cast_ray(RTCScene s, const glm::vec3& org, const glm::vec3& dir, float tnear = 0.0f, float time = 0.0f,
                       unsigned mask = ~0u) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh{};
  rh.ray.org_x = org.x;
  rh.ray.org_y = org.y;
  rh.ray.org_z = org.z;
  rh.ray.dir_x = dir.x;
  rh.ray.dir_y = dir.y;
  rh.ray.dir_z = dir.z;
  rh.ray.tnear = tnear;
  rh.ray.tfar = INFINITY;
  rh.ray.time = time;
  rh.ray.mask = mask;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(s, &ctx, &rh);
  RayHit h;
  h.hit = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
  h.t = rh.ray.tfar;
  h.geom = rh.hit.geomID;
  h.inst = rh.hit.instID[0];
  h.prim = rh.hit.primID;
  return h;
}

}  // namespace test_support

#endif  // SKELRAY_TESTS_EMBREE_SUPPORT_H_
