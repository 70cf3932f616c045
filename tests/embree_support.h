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

#include "scene/camera.h"
#include "scene/embree_scene.h"
#include "scene/materials.h"
#include "skel/forward_kinematics.h"
#include "tracer/kernel/render.h"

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
  EXPECT_EQ(scene::build_scene(s->device, s->skeleton, skel::world_from_joints(s->skeleton, skel::rest_pose(s->skeleton)), {}, s->scene), "");
  s->view.scene = &s->scene;
  return s;
}

// The same, with the render's side colours, seen from the three-quarter
// view fitted to its boxes at w × h (as `skelray render` frames a still).
inline std::unique_ptr<RenderScene> make_three_quarter_scene(skel::Skeleton skeleton, int w, int h) {
  auto s = make_render_scene(std::move(skeleton));
  const auto world = skel::world_from_joints(s->skeleton, skel::rest_pose(s->skeleton));
  s->view.joint_albedo = scene::joint_albedos(s->skeleton, scene::ColorMode::kSide);
  EXPECT_EQ(scene::make_camera_frame(
                scene::frame_points(skel::all_box_corners(s->skeleton, world), scene::View::kThreeQuarter, w, h), w, h,
                s->view.camera),
            "");
  return s;
}

// One ray through a scene (scene/embree_scene.h).
using scene::RayHit;
using scene::cast_ray;

}  // namespace test_support

#endif  // SKELRAY_TESTS_EMBREE_SUPPORT_H_
