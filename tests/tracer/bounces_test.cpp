// Tests of diffuse bounces (--bounces). The furnace test: with every albedo
// 1 and only a uniform sky, light is never lost, so every visible surface
// approaches the sky's radiance as bounces are added, never exceeding it.
// Colour bleeding: a red box reddens the ground beside it only with bounces.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <OpenImageIO/imageio.h>
#include <optional>
#include <string>
#include <vector>

#include "scene/camera.h"
#include "scene/embree_scene.h"
#include "scene/lights.h"
#include "skel/forward_kinematics.h"
#include "tests/embree_support.h"
#include "tests/test_support.h"
#include "tracer/kernel/render.h"
#include "tracer/kernel/texture.h"

namespace {

using Setup = test_support::RenderScene;

// One big box standing on the ground, seen from the three-quarter view.
std::unique_ptr<Setup> one_box(const glm::vec3& albedo, float ground_albedo) {
  std::optional<skel::Skeleton> sk =
      test_support::skeleton_from_text("balljoint box { offset 0 0 0 boxmin -0.5 0 -0.5 boxmax 0.5 1.5 0.5 }\n");
  if (!sk) return nullptr;
  auto s = test_support::make_render_scene(std::move(*sk));
  s->view.joint_albedo = {albedo};
  s->view.ground_albedo = ground_albedo;
  scene::Camera cam;
  cam.position = {2.5, 2.0, 3.0};
  cam.look_at = {0, 0.5, 0};
  EXPECT_EQ(scene::make_camera_frame(cam, 96, 64, s->view.camera), "");
  return s;
}

tracer::Film render(const Setup& s, int bounces, int spp, int threads = 0, bool env_importance = true) {
  tracer::RenderSettings st;
  st.width = 96;
  st.height = 64;
  st.spp = spp;
  st.bounces = bounces;
  st.threads = threads;
  st.aovs = true;
  st.env_importance = env_importance;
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


namespace lights_tests {

// Open ground, far from the box: every light and the whole sky are seen,
// so each pixel is albedo · (Σ E_i max(cos θ_i, 0) / π + L_sky), whichever
// light each sample picked.
TEST(Lights, SeveralLightsAddUpOnOpenGround) {
  auto s = one_box(glm::vec3(0.5f), 0.5f);
  ASSERT_TRUE(s);
  scene::Camera cam;
  cam.position = {20, 3, 20};
  cam.look_at = {20, 0, 14};  // the ground well away from the box, which is behind the camera
  ASSERT_EQ(scene::make_camera_frame(cam, 64, 32, s->view.camera), "");
  scene::Lighting& l = s->view.lighting;
  l.sun.angle_deg = 0.5f;
  l.sun.direction = {0, 1, 0};
  l.sun.irradiance = glm::vec3(2.0f);
  scene::Sun fill = l.sun, rim = l.sun, below = l.sun;
  fill.direction = {1, 1, 0};  // 45° up
  fill.irradiance = glm::vec3(1.0f);
  rim.direction = {0, 0.5f, -1};
  rim.irradiance = glm::vec3(0.5f);
  below.direction = {0, -1, 0.2f};  // under the horizon: lights nothing here
  l.extra = {fill, rim};
  const double pi = 3.14159265358979323846;
  const double cos_fill = 1 / std::sqrt(2.0), cos_rim = 0.5 / std::sqrt(1.25);
  const double want = 0.5 * ((2.0 * 1 + 1.0 * cos_fill + 0.5 * cos_rim) / pi + l.sky.radiance.r);
  tracer::RenderSettings st;
  st.width = 64;
  st.height = 32;
  st.spp = 64;
  tracer::RenderStats stats;
  const tracer::Film f = tracer::render(s->view, st, stats);
  double sum = 0;
  for (const glm::vec4& p : f.rgba) sum += p.r;
  EXPECT_NEAR(sum / double(f.rgba.size()), want, 0.01 * want);
  // A light below the horizon adds nothing, though it takes its share of
  // the samples: the others' weights make up for it (no bias).
  l.extra = {fill, below};
  const double want_g = 0.5 * ((2.0 * 1 + 1.0 * cos_fill) / pi + l.sky.radiance.r);
  const tracer::Film g = tracer::render(s->view, st, stats);
  double sum_g = 0;
  for (const glm::vec4& p : g.rgba) sum_g += p.r;
  EXPECT_NEAR(sum_g / double(g.rgba.size()), want_g, 0.01 * want_g);
}

TEST(Lights, ThreePointPresetFollowsTheCamera) {
  scene::Lighting base;
  const scene::Lighting a = scene::three_point({0, 0, -1}, base);
  ASSERT_EQ(a.extra.size(), 2u);
  // The camera looks down -z, so it stands at +z: the key is on the camera's
  // side (+z), the rim behind the subject (-z), all above the horizon.
  EXPECT_GT(a.sun.direction.z, 0.3f);
  EXPECT_LT(a.extra[1].direction.z, -0.3f);
  for (const scene::Sun& s : {a.sun, a.extra[0], a.extra[1]}) EXPECT_GT(s.direction.y, 0.2f);
  // Turning the camera 90° turns the lights with it.
  const scene::Lighting b = scene::three_point({1, 0, 0}, base);
  EXPECT_NEAR(b.sun.direction.x, -a.sun.direction.z, 1e-5);
  EXPECT_NEAR(b.sun.direction.y, a.sun.direction.y, 1e-5);
}

TEST(Environment, LatlongMapping) {
  auto near = [](glm::vec2 a, glm::vec2 b) { return std::abs(a.x - b.x) < 1e-6f && std::abs(a.y - b.y) < 1e-6f; };
  EXPECT_NEAR(tracer::latlong_uv({0, 1, 0}).y, 1.0f, 1e-6f) << "zenith: top row";
  EXPECT_NEAR(tracer::latlong_uv({0, -1, 0}).y, 0.0f, 1e-6f) << "nadir: bottom row";
  EXPECT_TRUE(near(tracer::latlong_uv({0, 0, -1}), {0.5f, 0.5f})) << "the front camera's view: the middle";
  EXPECT_TRUE(near(tracer::latlong_uv({1, 0, 0}), {0.75f, 0.5f}));
  EXPECT_TRUE(near(tracer::latlong_uv({-1, 0, 0}), {0.25f, 0.5f}));
  EXPECT_NEAR(tracer::latlong_uv({0, 0.5f, -std::sqrt(0.75f)}).y, 0.5f + 1.0f / 6.0f, 1e-6f) << "30 degrees up";
}

// A constant map is the uniform sky: surfaces get the same light, and the
// background shows the map's colour. Pixel for pixel with the cosine sky
// rays alone, which both draw alike (the map's own rays, which the uniform
// sky has not, are checked on average in env_sampling_test).
TEST(Environment, AConstantMapIsTheUniformSky) {
  auto s = one_box(glm::vec3(0.7f, 0.5f, 0.3f), 0.6f);
  ASSERT_TRUE(s);
  const glm::vec3 colour(0.25f, 0.5f, 0.75f);
  const tracer::Texture env(2, 1, {colour, colour});
  s->view.lighting.sky.radiance = colour;
  s->view.lighting.sun.irradiance = glm::vec3(1.5f);
  scene::Camera cam;
  cam.position = {2.5, 1.0, 3.0};  // low, so the sky shows behind the box
  cam.look_at = {0, 0.8, 0};
  ASSERT_EQ(scene::make_camera_frame(cam, 96, 64, s->view.camera), "");
  const tracer::Film plain = render(*s, 0, 16);
  s->view.environment = &env;
  const tracer::Film mapped = render(*s, 0, 16, 0, false);
  int background = 0;
  for (size_t i = 0; i < plain.rgba.size(); ++i) {
    // Only pixels whose 5×5 neighbourhood sees one surface (or only sky):
    // the filter spreads each pixel's samples over about a pixel around it.
    bool edge = false;
    const int x = int(i % 96), y = int(i / 96);
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx) {
        const int xx = std::clamp(x + dx, 0, 95), yy = std::clamp(y + dy, 0, 63);
        edge |= plain.joint_id[size_t(yy * 96 + xx)] != plain.joint_id[i];
      }
    if (edge) continue;
    if (plain.joint_id[i] == tracer::kIdBackground) {
      ++background;
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(mapped.rgba[i][c], colour[c], 1e-5) << "background " << i;
    } else {
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(mapped.rgba[i][c], plain.rgba[i][c], 1e-5) << "surface " << i;
    }
  }
  EXPECT_GT(background, 100) << "the sky is in the frame";
}

TEST(Environment, TheProgramRendersWithAMapAndRefusesAMissingOne) {
  test_support::TempDir dir("skelray_env");
  const std::string env = dir.file("env.exr"), out = dir.file("o.png"), bad_out = dir.file("bad.png");
  {
    const float px[] = {0.3f, 0.5f, 1.0f, 0.3f, 0.5f, 1.0f, 0.1f, 0.05f, 0.02f, 0.1f, 0.05f, 0.02f};
    auto o = OIIO::ImageOutput::create(env);
    ASSERT_TRUE(o && o->open(env, OIIO::ImageSpec(2, 2, 3, OIIO::TypeDesc::FLOAT)));
    ASSERT_TRUE(o->write_image(OIIO::TypeDesc::FLOAT, px));
    o->close();
  }
  const std::string skel = test_support::data_file("test.skel");
  const auto r = test_support::run_skelray({"render", skel, "--env", env, "--sun-strength", "0", "--width", "32",
                                            "--height", "24", "--spp", "2", "-o", out, "-q"},
                                           dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(out));
  const auto bad = test_support::run_skelray({"render", skel, "--env", dir.file("none.exr"), "-o", bad_out}, dir);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--env"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(bad_out));
}

}  // namespace lights_tests

}  // namespace
