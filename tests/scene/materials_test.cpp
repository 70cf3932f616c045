// Tests of scene/materials: sides from names and from rest-pose placement,
// the side palette's hue bands (hue worked out here from RGB), and the
// limits material's closeness against hand-computed poses.
#include "scene/materials.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <string>

#include "scene/camera.h"
#include "scene/embree_scene.h"
#include "skel/forward_kinematics.h"
#include "skel/skeleton.h"
#include "tests/test_support.h"
#include "tracer/kernel/render.h"

namespace {

using scene::Side;

std::optional<skel::Skeleton> load_text(const std::string& text) {
  test_support::TempDir dir("skelray_materials");
  const std::string path = dir.file("m.skel");
  test_support::write_bytes(path, text);
  skel::Diagnostics diag;
  std::optional<skel::Skeleton> s = skel::load_skeleton(path, {}, diag);
  EXPECT_TRUE(s) << test_support::all_messages(diag);
  return s;
}

int index_of(const skel::Skeleton& s, const std::string& name) {
  for (size_t i = 0; i < s.joints.size(); ++i)
    if (s.joints[i].name == name) return int(i);
  ADD_FAILURE() << "no joint " << name;
  return 0;
}

// Hue in turns of a linear RGB colour (the ordering of channels decides it;
// the 2.2 gamma of the palette does not move which channel is largest).
double hue(const glm::vec3& c) {
  const double r = c.r, g = c.g, b = c.b;
  const double mx = std::max({r, g, b}), mn = std::min({r, g, b});
  if (mx - mn < 1e-9) return -1;
  double h;
  if (mx == r) h = std::fmod((g - b) / (mx - mn), 6.0);
  else if (mx == g) h = (b - r) / (mx - mn) + 2;
  else h = (r - g) / (mx - mn) + 4;
  h /= 6;
  return h < 0 ? h + 1 : h;
}

TEST(JointSides, NamesDecide) {
  auto s = load_text(
      "balljoint hips {\n"
      "  balljoint l_thigh { offset -0.2 0 0 balljoint knee { } }\n"  // named left, though placed at -x
      "  balljoint RightArm { offset 0.3 0 0 }\n"
      "  balljoint arm.L { }\n"
      "  balljoint spine { offset 0 1 0 balljoint lhand { offset 0 0.5 0 } }\n"
      "}\n");
  ASSERT_TRUE(s);
  const auto side = scene::joint_sides(*s);
  EXPECT_EQ(side[size_t(index_of(*s, "hips"))], Side::kCentre);
  EXPECT_EQ(side[size_t(index_of(*s, "l_thigh"))], Side::kLeft);
  EXPECT_EQ(side[size_t(index_of(*s, "knee"))], Side::kLeft) << "inherits its parent's side";
  EXPECT_EQ(side[size_t(index_of(*s, "RightArm"))], Side::kRight);
  EXPECT_EQ(side[size_t(index_of(*s, "arm.L"))], Side::kLeft);
  EXPECT_EQ(side[size_t(index_of(*s, "spine"))], Side::kCentre);
  EXPECT_EQ(side[size_t(index_of(*s, "lhand"))], Side::kCentre) << "'lhand' is one word, not l + hand";
}

TEST(JointSides, PlacementDecidesInTheRestPose) {
  // Neutral names; legs at ±x. The spine is bent 0.5 rad about z, which
  // swings the head off the axis in the posed skeleton but not at rest.
  auto s = load_text(
      "balljoint root { boxmin -0.2 -0.2 -0.2 boxmax 0.2 0.2 0.2\n"
      "  balljoint a { offset 0.15 -0.2 0 boxmin -0.05 -1 -0.05 boxmax 0.05 0 0.05 }\n"
      "  balljoint b { offset -0.15 -0.2 0 boxmin -0.05 -1 -0.05 boxmax 0.05 0 0.05 }\n"
      "  balljoint c { offset 0 0.2 0 pose 0 0 0.5 boxmin -0.1 0 -0.1 boxmax 0.1 1 0.1\n"
      "    balljoint d { offset 0 1 0 boxmin -0.1 0 -0.1 boxmax 0.1 0.3 0.1 } }\n"
      "}\n");
  ASSERT_TRUE(s);
  const auto side = scene::joint_sides(*s);
  EXPECT_EQ(side[1], Side::kLeft) << "+x is the character's left";
  EXPECT_EQ(side[2], Side::kRight);
  EXPECT_EQ(side[3], Side::kCentre);
  EXPECT_EQ(side[4], Side::kCentre) << "the bent spine's head stays centre";
}

TEST(SidePalette, LeftWarmRightCoolCentreMuted) {
  auto s = test_support::load_sample("wasp.skel");
  ASSERT_TRUE(s);
  const auto side = scene::joint_sides(*s);
  const auto albedo = scene::joint_albedos(*s, scene::ColorMode::kSide);
  int counts[3] = {0, 0, 0};
  for (size_t i = 0; i < side.size(); ++i) {
    const glm::vec3 c = albedo[i];
    const double h = hue(c);
    ++counts[int(side[i]) + 1];
    if (side[i] == Side::kLeft) {
      EXPECT_TRUE(h > 0.9 || h < 0.12) << "left joint " << i << " hue " << h;
    }
    if (side[i] == Side::kRight) {
      EXPECT_TRUE(h > 0.48 && h < 0.7) << "right joint " << i << " hue " << h;
    }
    if (side[i] == Side::kCentre) {
      const float mx = std::max({c.r, c.g, c.b}), mn = std::min({c.r, c.g, c.b});
      EXPECT_LT((mx - mn) / mx, 0.5f) << "centre joint " << i << " is muted";
    }
  }
  EXPECT_GT(counts[0], 0);
  EXPECT_GT(counts[2], 0);
  EXPECT_EQ(counts[0], counts[2]) << "the wasp is symmetric";
}

TEST(LimitCloseness, MatchesHandValues) {
  auto s = load_text(
      "balljoint a { rotxlimit -1 1 pose 0.5 0 0 }\n"            // |0.5 - 0| / 1
      "balljoint b { rotxlimit 0 2 rotylimit -1 1 pose 2 0 0 }\n"  // at rotx's max: 1
      "balljoint c { }\n"                                           // no limits
      "balljoint d { rotzlimit 0.3 0.3 }\n"                         // locked: 1
      "balljoint e { rotylimit -2 2 pose 0 -0.5 0 }\n");            // 0.25
  ASSERT_TRUE(s);
  const skel::Pose rest = skel::rest_pose(*s);
  const auto t = scene::limit_closeness(*s, rest);
  ASSERT_EQ(t.size(), 5u);
  EXPECT_NEAR(t[0], 0.5, 1e-12);
  EXPECT_NEAR(t[1], 1.0, 1e-12);
  EXPECT_EQ(t[2], -1.0);
  EXPECT_NEAR(t[3], 1.0, 1e-12);
  EXPECT_NEAR(t[4], 0.25, 1e-12);
  const auto a = scene::limit_albedos(*s, rest);
  EXPECT_GT(a[1].r, 2 * a[1].g) << "at a limit: red";
  EXPECT_GT(a[4].g, a[4].r) << "a quarter of the way: still green";
  EXPECT_EQ(a[2].r, a[2].g) << "no limits: grey";
  EXPECT_EQ(a[2].g, a[2].b);
}

TEST(LimitCloseness, ReadsThePoseNotTheFile) {
  auto s = load_text("balljoint a { rotxlimit -1 1 pose 0.5 0 0 }\n");
  ASSERT_TRUE(s);
  skel::Pose p = skel::rest_pose(*s);
  skel::set_dof(p, *s, 0, skel::kRotX, -0.25);  // |-0.25 - 0| / 1
  EXPECT_NEAR(scene::limit_closeness(*s, p)[0], 0.25, 1e-12);
  skel::set_dof(p, *s, 0, skel::kRotX, 0);  // the middle
  EXPECT_EQ(scene::limit_closeness(*s, p)[0], 0.0);
  EXPECT_NEAR(scene::limit_closeness(*s, skel::rest_pose(*s))[0], 0.5, 1e-12);
}

// Where a pixel and its neighbours all see one face (same joint, same data
// normal), every sample of the normals material is 0.5 + 0.5·n of it.
TEST(Materials, NormalsMaterialShowsTheWorldNormal) {
  auto s = test_support::load_sample("test.skel");
  ASSERT_TRUE(s);
  const auto world = skel::world_from_joints(*s, skel::rest_pose(*s));
  scene::EmbreeDevice device;
  scene::SkeletonScene sc;
  ASSERT_EQ(scene::build_scene(device, *s, world, {}, sc), "");
  tracer::SceneView view;
  view.scene = &sc;
  view.normals_only = true;
  view.joint_albedo.assign(s->joints.size(), glm::vec3(0.5f));
  const int w = 160, h = 120;
  ASSERT_EQ(scene::make_camera_frame(scene::frame_points(skel::all_box_corners(*s, world), scene::View::kThreeQuarter, w, h),
                                     w, h, view.camera),
            "");
  tracer::RenderSettings st;
  st.width = w;
  st.height = h;
  st.spp = 4;
  st.aovs = true;
  tracer::RenderStats stats;
  const tracer::Film film = tracer::render(view, st, stats);
  EXPECT_EQ(stats.shadow_rays + stats.sky_rays, 0u) << "unlit: no light rays";
  int checked = 0;
  for (int y = 1; y + 1 < h; ++y) {
    for (int x = 1; x + 1 < w; ++x) {
      const size_t i = film.index(x, y);
      bool flat = film.joint_id[i] != tracer::kIdBackground;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const size_t j = film.index(x + dx, y + dy);
          flat &= film.joint_id[j] == film.joint_id[i] && film.normal[j] == film.normal[i];
        }
      if (!flat) continue;
      ++checked;
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(film.rgba[i][c], 0.5f + 0.5f * film.normal[i][c], 1e-5f) << x << "," << y;
    }
  }
  EXPECT_GT(checked, 200);
}

TEST(Materials, NamesParse) {
  scene::Material m;
  EXPECT_TRUE(scene::parse_material("clay", m) && m == scene::Material::kClay);
  EXPECT_TRUE(scene::parse_material("color", m) && m == scene::Material::kColour);
  EXPECT_TRUE(scene::parse_material("normals", m) && m == scene::Material::kNormals);
  EXPECT_TRUE(scene::parse_material("limits", m) && m == scene::Material::kLimits);
  EXPECT_FALSE(scene::parse_material("chrome", m));
  scene::ColorMode c;
  EXPECT_TRUE(scene::parse_color_mode("side", c) && c == scene::ColorMode::kSide);
}

}  // namespace
