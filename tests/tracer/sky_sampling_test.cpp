// Tests of the sky rays' sampling. Directions that surely meet the ground
// are mirrored above it and reweighted (ground_twin_weight in render.cpp):
// the estimate must keep its expectation, which a quadrature over the
// hemisphere written here gives independently, and lose the noise of the
// half-sky the ground hides from a vertical face.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <optional>
#include <string>

#include "scene/camera.h"
#include "scene/embree_scene.h"
#include "tests/embree_support.h"
#include "tests/test_support.h"
#include "tracer/kernel/render.h"

namespace {

using Scene = test_support::RenderScene;

// One box standing on the ground, turned about z by `rot_z` radians.
std::unique_ptr<Scene> one_box(double rot_z) {
  test_support::TempDir dir("skelray_sky_sampling");
  const std::string path = dir.file("box.skel");
  test_support::write_bytes(path,
                            "balljoint box { offset 0 0 0 boxmin -0.5 0 "
                            "-0.5 boxmax 0.5 1.5 0.5 pose 0 0 " +
                                std::to_string(rot_z) + " }\n");
  skel::Diagnostics diag;
  std::optional<skel::Skeleton> sk = skel::load_skeleton(path, {}, diag);
  if (!sk) return nullptr;
  auto s = test_support::make_render_scene(std::move(*sk));
  s->view.joint_albedo = {glm::vec3(0.5f)};
  s->view.lighting.sun.irradiance = glm::vec3(0);  // sky only
  return s;
}

tracer::Film render(Scene &s, const glm::dvec3 &eye, const glm::dvec3 &at, int spp, uint32_t seed) {
  scene::Camera cam;
  cam.position = eye;
  cam.look_at = at;
  EXPECT_EQ(scene::make_camera_frame(cam, 64, 64, s.view.camera), "");
  tracer::RenderSettings st;
  st.width = 64;
  st.height = 64;
  st.spp = spp;
  st.seed = seed;
  st.aovs = true;
  tracer::RenderStats stats;
  return tracer::render(s.view, st, stats);
}

// The cosine-weighted fraction of the hemisphere about n that the sky
// reaches from p, where the only occluder is the ground's square: the
// midpoint rule in (theta, phi) about n, each direction tested against the
// square by intersecting its plane.
double open_sky(const scene::SkeletonScene &sc, const glm::dvec3 &p, const glm::dvec3 &n) {
  const glm::dvec3 helper = std::abs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  const glm::dvec3 t = glm::normalize(glm::cross(helper, n)), b = glm::cross(n, t);
  constexpr int kTheta = 600, kPhi = 1200;
  constexpr double kPi = 3.14159265358979323846;
  double open = 0;
  for (int i = 0; i < kTheta; ++i) {
    const double theta = (i + 0.5) / kTheta * 0.5 * kPi;
    const double w = std::cos(theta) * std::sin(theta) * (0.5 * kPi / kTheta) * (2 * kPi / kPhi);
    for (int j = 0; j < kPhi; ++j) {
      const double phi = (j + 0.5) / kPhi * 2 * kPi;
      const glm::dvec3 d = std::sin(theta) * (std::cos(phi) * t + std::sin(phi) * b) + std::cos(theta) * n;
      bool blocked = false;
      if (d.y < 0 && p.y > sc.ground_y) {
        const double s = (p.y - sc.ground_y) / -d.y;
        blocked = std::abs(p.x + s * d.x - sc.ground_x) < sc.ground_half &&
                  std::abs(p.z + s * d.z - sc.ground_z) < sc.ground_half;
      }
      if (!blocked) open += w;
    }
  }
  return open / kPi;
}

struct FaceStats {
  int pixels = 0;
  int at_half = 0;  // AO exactly 1/2
  double sum = 0;
  double min = 1e9, max = -1e9;
};

// The AO layer over the inside of the box's face whose normal is n: the
// pixels whose every neighbour the filter reaches (2 pixels, the tent's
// radius and a margin) shows that face, so no sample lands elsewhere.
FaceStats face_ao(const tracer::Film &f, const glm::vec3 &n) {
  const auto on_face = [&](int x, int y) {
    if (x < 0 || y < 0 || x >= f.width || y >= f.height) return false;
    const size_t i = f.index(x, y);
    return f.joint_id[i] == 0.0f && glm::dot(f.normal[i], n) > 0.9999f;
  };
  FaceStats st;
  for (int y = 0; y < f.height; ++y) {
    for (int x = 0; x < f.width; ++x) {
      bool inside = true;
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) inside = inside && on_face(x + dx, y + dy);
      if (!inside) continue;
      const double ao = f.occlusion[f.index(x, y)];
      ++st.pixels;
      st.at_half += ao == 0.5;
      st.sum += ao;
      st.min = std::min(st.min, ao);
      st.max = std::max(st.max, ao);
    }
  }
  return st;
}

// A vertical face open to the sky: half the cosine lobe is ground. Every
// sample has weight 1/2 (but near the horizon, where the mirror image
// passes the square's edge), so the AO is 1/2 in nearly every pixel after
// 4 samples; cosine sampling alone, with half the rays blocked, gives a
// binomial 0, 1/4, ... 1 with only 3 in 8 pixels at 1/2.
TEST(SkySampling, OpenVerticalFaceIsNoiseless) {
  auto s = one_box(0.0);
  ASSERT_TRUE(s);
  const tracer::Film f = render(*s, {0.0, 0.75, 4.0}, {0.0, 0.75, 0.0}, 4, 1);
  const FaceStats st = face_ao(f, {0, 0, 1});
  ASSERT_GT(st.pixels, 200) << "the +z face fills much of the frame";
  // About 1 % of samples lie where the mirror image passes the square's
  // edge (within half a degree of the horizon) and keep weight 1.
  EXPECT_GE(st.at_half, int(0.9 * st.pixels)) << "min " << st.min << " max " << st.max;
  EXPECT_GE(st.min, 0.5);
  EXPECT_LE(st.max, 1.0);
  const double expected = open_sky(s->scene, {0.0, 0.75, 0.5}, {0, 0, 1});
  EXPECT_NEAR(expected, 0.5, 0.01) << "the square is wide: little passes its edge";
  EXPECT_NEAR(st.sum / st.pixels, expected, 0.002) << "quadrature " << expected;
  std::printf("open vertical face: AO %.5f, quadrature %.5f, %d of %d pixels at 1/2\n", st.sum / st.pixels, expected,
              st.at_half, st.pixels);
}

// Tilted faces keep the expectation the quadrature gives: the one turned
// up sees (1 + sin 30°)/2 = 3/4 of its cosine lobe open, the one turned
// down 1/4, where mirrored samples carry weights between 0 and 1.
TEST(SkySampling, TiltedFacesKeepTheirExpectation) {
  constexpr double kAngle = 0.5235987755982988;  // 30°
  auto s = one_box(kAngle);
  ASSERT_TRUE(s);
  const double c = std::cos(kAngle), sn = std::sin(kAngle);
  struct Case {
    glm::dvec3 normal, centre, eye;
    double infinite_ground;
  };
  // Face centres: the +x and -x faces' centres (±0.5, 0.75, 0) turned by 30°.
  const Case cases[] = {
      {{c, sn, 0}, {0.5 * c - 0.75 * sn, 0.5 * sn + 0.75 * c, 0}, {4.0, 2.5, 1.5}, 0.75},
      {{-c, -sn, 0}, {-0.5 * c - 0.75 * sn, -0.5 * sn + 0.75 * c, 0}, {-4.0, 0.0, 1.5}, 0.25},
  };
  for (const Case &k : cases) {
    const tracer::Film f = render(*s, k.eye, k.centre, 64, 2);
    const FaceStats st = face_ao(f, glm::vec3(k.normal));
    ASSERT_GT(st.pixels, 100) << "normal " << k.normal.x << "," << k.normal.y;
    const double expected = open_sky(s->scene, k.centre, k.normal);
    EXPECT_NEAR(expected, k.infinite_ground, 0.01);
    EXPECT_NEAR(st.sum / st.pixels, expected, 0.01) << "normal " << k.normal.x << "," << k.normal.y;
  }
}

// Without a ground nothing is mirrored: a face's whole lobe is open sky.
TEST(SkySampling, NoGroundLeavesTheSkyOpen) {
  test_support::TempDir dir("skelray_sky_sampling");
  const std::string path = dir.file("box.skel");
  test_support::write_bytes(path, "balljoint box { offset 0 0 0 boxmin -0.5 0 -0.5 boxmax 0.5 1.5 0.5 }\n");
  skel::Diagnostics diag;
  std::optional<skel::Skeleton> sk = skel::load_skeleton(path, {}, diag);
  ASSERT_TRUE(sk);
  Scene s;
  s.skeleton = std::move(*sk);
  scene::SceneOptions options;
  options.ground = false;
  ASSERT_EQ(scene::build_scene(s.device, s.skeleton, skel::world_from_joints(s.skeleton, skel::rest_pose(s.skeleton)), options, s.scene), "");
  s.view.scene = &s.scene;
  s.view.joint_albedo = {glm::vec3(0.5f)};
  s.view.lighting.sun.irradiance = glm::vec3(0);
  const tracer::Film f = render(s, {0.0, 0.75, 4.0}, {0.0, 0.75, 0.0}, 4, 1);
  const FaceStats st = face_ao(f, {0, 0, 1});
  ASSERT_GT(st.pixels, 200);
  EXPECT_EQ(st.min, 1.0);
  EXPECT_EQ(st.max, 1.0);
}

}  // namespace
