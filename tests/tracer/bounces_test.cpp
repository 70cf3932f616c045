// Tests of diffuse bounces (--bounces). The furnace test: with every albedo
// 1 and only a uniform sky, light is never lost, so every visible surface
// approaches the sky's radiance as bounces are added, never exceeding it.
// Colour bleeding: a red box reddens the ground beside it only with bounces.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "scene/camera.h"
#include "scene/embree_scene.h"
#include "skel/forward_kinematics.h"
#include "tests/test_support.h"
#include "tracer/render.h"

namespace {

struct Setup {
  skel::Skeleton skeleton;
  scene::EmbreeDevice device;
  scene::SkeletonScene scene;
  tracer::SceneView view;
};

// One big box standing on the ground, seen from the three-quarter view.
std::unique_ptr<Setup> one_box(const glm::vec3& albedo, float ground_albedo) {
  auto s = std::make_unique<Setup>();
  test_support::TempDir dir("skelray_bounces");
  const std::string path = dir.file("box.skel");
  test_support::write_bytes(path, "balljoint box { offset 0 0 0 boxmin -0.5 0 -0.5 boxmax 0.5 1.5 0.5 }\n");
  skel::Diagnostics diag;
  std::optional<skel::Skeleton> sk = skel::load_skeleton(path, {}, diag);
  if (!sk) return nullptr;
  s->skeleton = std::move(*sk);
  const auto world = skel::world_from_joints(s->skeleton);
  EXPECT_EQ(scene::build_scene(s->device, s->skeleton, world, {}, s->scene), "");
  s->view.scene = &s->scene;
  s->view.joint_albedo = {albedo};
  s->view.ground_albedo = ground_albedo;
  scene::Camera cam;
  cam.position = {2.5, 2.0, 3.0};
  cam.look_at = {0, 0.5, 0};
  EXPECT_EQ(scene::make_camera_frame(cam, 96, 64, s->view.camera), "");
  return s;
}

tracer::Film render(const Setup& s, int bounces, int spp, int threads = 0) {
  tracer::RenderSettings st;
  st.width = 96;
  st.height = 64;
  st.spp = spp;
  st.bounces = bounces;
  st.threads = threads;
  st.aovs = true;
  tracer::RenderStats stats;
  return tracer::render(s.view, st, stats);
}

TEST(Bounces, FurnaceApproachesTheSkyAndNeverExceedsIt) {
  auto s = one_box(glm::vec3(1.0f), 1.0f);
  ASSERT_TRUE(s);
  s->view.lighting.sun.irradiance = glm::vec3(0);
  const glm::vec3 sky(0.5f);
  s->view.lighting.sky.radiance = sky;
  double previous = 0;
  for (int bounces = 0; bounces <= 4; ++bounces) {
    const tracer::Film f = render(*s, bounces, 64);
    double sum = 0;
    int n = 0;
    for (size_t i = 0; i < f.rgba.size(); ++i) {
      if (f.joint_id[i] == tracer::kIdBackground) continue;
      sum += f.rgba[i].r;
      ++n;
    }
    const double mean = sum / n;
    EXPECT_LE(mean, sky.r * 1.0001) << bounces << " bounces: light is never created";
    EXPECT_GT(mean, previous) << bounces << " bounces bring back light the last vertex lost";
    previous = mean;
    if (bounces == 4) {
      EXPECT_GT(mean, 0.97 * sky.r) << "four bounces lose little";
    }
  }
}

TEST(Bounces, ARedBoxReddensTheGroundBesideIt) {
  auto s = one_box(glm::vec3(0.9f, 0.05f, 0.05f), 0.8f);
  ASSERT_TRUE(s);
  auto redness = [&](const tracer::Film& f) {
    double r = 0, gb = 0;
    // Ground pixels in the lower half of the frame, near the box.
    for (int y = 40; y < 64; ++y)
      for (int x = 20; x < 76; ++x) {
        const size_t i = f.index(x, y);
        if (f.joint_id[i] != tracer::kIdGround) continue;
        r += f.rgba[i].r;
        gb += 0.5 * (f.rgba[i].g + f.rgba[i].b);
      }
    return r / gb;
  };
  const double without = redness(render(*s, 0, 32)), with = redness(render(*s, 1, 32));
  EXPECT_GT(with, without * 1.03) << "bounced light carries the box's colour";
}

TEST(Bounces, SamePixelsOnOneAndTwoThreads) {
  auto s = one_box(glm::vec3(0.6f, 0.5f, 0.4f), 0.62f);
  ASSERT_TRUE(s);
  const tracer::Film a = render(*s, 2, 8, 1), b = render(*s, 2, 8, 2);
  EXPECT_TRUE(std::equal(a.rgba.begin(), a.rgba.end(), b.rgba.begin()));
}

}  // namespace
