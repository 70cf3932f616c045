// Embree scenes for tests: a built, viewable scene of a skeleton, and one
// ray through a scene for the tests that check geometry against their own
// expectations.
#ifndef SKELRAY_TESTS_EMBREE_SUPPORT_H_
#define SKELRAY_TESTS_EMBREE_SUPPORT_H_

#include <cmath>
#include <memory>
#include <utility>

#include <embree3/rtcore.h>
#include <glm/vec3.hpp>
#include <gtest/gtest.h>

#include "scene/embree_scene.h"
#include "skel/forward_kinematics.h"
#include "tracer/render.h"

namespace test_support {

// A skeleton, its committed scene and a view of it, kept together (the
// view points into the scene, the scene into the device).
struct RenderScene {
  skel::Skeleton skeleton;
  scene::EmbreeDevice device;
  scene::SkeletonScene scene;
  tracer::SceneView view;
};

// Builds the scene of `skeleton` as posed (default scene options) and
// points the view at it; the camera, lights and albedos are the caller's.
inline std::unique_ptr<RenderScene> make_render_scene(skel::Skeleton skeleton) {
  auto s = std::make_unique<RenderScene>();
  s->skeleton = std::move(skeleton);
  EXPECT_EQ(scene::build_scene(s->device, s->skeleton, skel::world_from_joints(s->skeleton), {}, s->scene), "");
  s->view.scene = &s->scene;
  return s;
}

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
