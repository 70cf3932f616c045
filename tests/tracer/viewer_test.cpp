// Tests of the view's state without a window (tracer/viewer.h): camera
// moves against hand-worked geometry, standard views, picking at projected
// box centres, DOF clamping, reload with the last good skeleton kept, the
// progressive bands against the still render, and the --pose settings that
// carry a view's pose to `skelray render`. Scripts: view_script_test.cpp.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <OpenImageIO/imageio.h>

#include "scene/camera.h"
#include "skel/forward_kinematics.h"
#include "tests/embree_support.h"
#include "tests/test_support.h"
#include "tests/tracer/plate_fixture.h"
#include "tests/tracer/view_support.h"
#include "tracer/cli/commands.h"
#include "tracer/kernel/render.h"
#include "tracer/view/viewer.h"

namespace {

using view_support::project;

using test_support::data_file;
using test_support::TempDir;
using test_support::write_bytes;

// ---- camera moves -------------------------------------------------------------------

scene::Camera looking_down_z() {
  scene::Camera c;
  c.position = {0, 0, 5};
  c.look_at = {0, 0, 0};
  c.up = {0, 1, 0};
  c.fov_y_deg = 90;
  return c;
}

void expect_near(const glm::dvec3& a, const glm::dvec3& b, double tol = 1e-12) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

bool same_camera(const scene::Camera& a, const scene::Camera& b) {
  return a.position == b.position && a.look_at == b.look_at && a.up == b.up && a.fov_y_deg == b.fov_y_deg;
}

TEST(viewer_camera, MovesThatWouldLeaveTheCoordinateBoundLeaveTheCamera) {
  const scene::Camera c = looking_down_z();
  // zoom 1e-20 would put the camera 5e20 away, pan 1e20 (fov 90 at
  // distance 5: 10 units a view) at x = 1e21: both beyond 1e15.
  EXPECT_TRUE(same_camera(tracer::zoom_camera(c, 1e-20), c));
  EXPECT_TRUE(same_camera(tracer::pan_camera(c, 1e20, 0), c));
  EXPECT_TRUE(same_camera(tracer::pan_camera(c, 0, 1e300), c));
  // Within the bound they still move: a zoom of 1e-14 puts it 5e14 away.
  EXPECT_NEAR(tracer::zoom_camera(c, 1e-14).position.z, 5e14, 1.0);
  EXPECT_NEAR(tracer::pan_camera(c, 0.5, 0).position.x, 5.0, 1e-12);
  // An orbit keeps the distance, so it stays usable.
  EXPECT_EQ(scene::check_camera(tracer::orbit_camera(c, 1e300, 0)), "");
}


TEST(ViewCamera, OrbitTurnsAboutTheTargetAtTheSameDistance) {
  // From +z, a quarter turn of yaw puts the camera on +x (azimuth measured
  // from +z toward +x); 30° of pitch raises it to y = 5 sin 30° = 2.5.
  const scene::Camera c = looking_down_z();
  expect_near(tracer::orbit_camera(c, 90, 0).position, {5, 0, 0});
  const scene::Camera up = tracer::orbit_camera(c, 0, 30);
  expect_near(up.position, {0, 2.5, 5 * std::cos(M_PI / 6)});
  expect_near(up.look_at, c.look_at);
  // Any orbit keeps the distance.
  const scene::Camera any = tracer::orbit_camera(tracer::orbit_camera(c, 37, -12), -101, 44);
  EXPECT_NEAR(glm::length(any.position - any.look_at), 5.0, 1e-12);
}

TEST(ViewCamera, PitchStopsShortOfThePoles) {
  const scene::Camera over = tracer::orbit_camera(looking_down_z(), 0, 200);
  const double elevation = std::asin(over.position.y / 5.0) * 180 / M_PI;
  EXPECT_NEAR(elevation, 89.0, 1e-9);
  scene::CameraFrame f;
  EXPECT_EQ(scene::make_camera_frame(over, 64, 64, f), "") << "the up vector must stay usable";
}

TEST(ViewCamera, PanMovesCameraAndTargetTogether) {
  // fov 90° at distance 5: the view spans 2·5·tan 45° = 10 units, so half a
  // view to the right is 5 units along +x (the camera's right).
  const scene::Camera p = tracer::pan_camera(looking_down_z(), 0.5, -0.25);
  expect_near(p.position, {5, -2.5, 5});
  expect_near(p.look_at, {5, -2.5, 0});
}

TEST(ViewCamera, ZoomDividesTheDistance) {
  const scene::Camera z = tracer::zoom_camera(looking_down_z(), 2);
  expect_near(z.position, {0, 0, 2.5});
  expect_near(tracer::zoom_camera(looking_down_z(), -1).position, {0, 0, 5});  // a bad factor changes nothing
}

TEST(ViewCamera, CameraOptionsReadBackExactly) {
  scene::Camera c;
  c.position = {0.1, -2.0 / 3.0, 1e-7};
  c.look_at = {M_PI, 2, -1.0 / 7.0};
  c.up = {0, 1, 0};
  c.fov_y_deg = 27.123456789;
  const std::string text = tracer::camera_options(c);
  // "--camera-pos X,Y,Z --look-at X,Y,Z --up X,Y,Z --fov F"
  std::vector<std::string> words;
  size_t a = 0;
  while (a < text.size()) {
    size_t b = text.find(' ', a);
    if (b == std::string::npos) b = text.size();
    words.push_back(text.substr(a, b - a));
    a = b + 1;
  }
  ASSERT_EQ(words.size(), 8u) << text;
  EXPECT_EQ(words[0], "--camera-pos");
  EXPECT_EQ(words[2], "--look-at");
  EXPECT_EQ(words[4], "--up");
  EXPECT_EQ(words[6], "--fov");
  glm::dvec3 pos, look, up;
  ASSERT_TRUE(tracer::parse_vec3(words[1], pos));
  ASSERT_TRUE(tracer::parse_vec3(words[3], look));
  ASSERT_TRUE(tracer::parse_vec3(words[5], up));
  EXPECT_EQ(pos, c.position);
  EXPECT_EQ(look, c.look_at);
  EXPECT_EQ(up, c.up);
  EXPECT_EQ(std::stod(words[7]), c.fov_y_deg);
}

// ---- the session --------------------------------------------------------------------

tracer::ViewSettings small(int spp = 8) {
  tracer::ViewSettings s;
  s.width = 96;
  s.height = 64;
  s.spp = spp;
  s.threads = 2;
  return s;
}

// Three boxes side by side, well apart: a centre joint and one a unit to
// each side, so that every box centre is seen unoccluded from the front.
constexpr const char* kThreeBoxes =
    "balljoint middle {\n"
    "  boxmin -0.2 -0.2 -0.2\n  boxmax 0.2 0.2 0.2\n"
    "  balljoint left { offset -1 0 0 boxmin -0.2 -0.2 -0.2 boxmax 0.2 0.2 0.2 }\n"
    "  balljoint right { offset 1 0 0 boxmin -0.2 -0.2 -0.2 boxmax 0.2 0.2 0.2 rotzlimit -0.5 0.5 }\n"
    "}\n";

TEST(ViewSession, StandardViewsFrameTheSkeletonAsRenderDoes) {
  tracer::ViewSession s(small());
  ASSERT_TRUE(s.load(data_file("test.skel"))) << s.error();
  const auto corners = skel::all_box_corners(s.skeleton(), skel::world_from_joints(s.skeleton(), s.pose()));
  for (scene::View v : {scene::View::kFront, scene::View::kTop, scene::View::kThreeQuarter}) {
    s.set_view(v);
    const scene::Camera want = scene::frame_points(corners, v, 96, 64, 35.0);
    EXPECT_EQ(s.camera().position, want.position);
    EXPECT_EQ(s.camera().look_at, want.look_at);
  }
}

TEST(ViewSession, TheViewSettingOpensInThatStandardViewAsRenderTakesIt) {
  tracer::ViewSettings settings = small();
  settings.view = "left";
  tracer::ViewSession s(settings);
  ASSERT_EQ(s.check_settings(), "");
  ASSERT_TRUE(s.load(data_file("test.skel"))) << s.error();
  const auto corners = skel::all_box_corners(s.skeleton(), skel::world_from_joints(s.skeleton(), s.pose()));
  const scene::Camera want = scene::frame_points(corners, scene::View::kLeft, 96, 64, 35.0);
  EXPECT_EQ(s.camera().position, want.position);
  EXPECT_EQ(s.camera().look_at, want.look_at);
  // Left: from the -x side, 12° up.
  const glm::dvec3 back = glm::normalize(s.camera().position - s.camera().look_at);
  expect_near(back, {-std::cos(12 * M_PI / 180), std::sin(12 * M_PI / 180), 0}, 1e-9);
  // Every name render takes is taken; others are refused naming the option.
  for (const char* name : {"front", "back", "left", "right", "top", "three-quarter"}) {
    settings.view = name;
    EXPECT_EQ(tracer::ViewSession(settings).check_settings(), "") << name;
  }
  settings.view = "sideways";
  EXPECT_EQ(tracer::ViewSession(settings).check_settings(),
            "--view expects front, back, left, right, top or three-quarter, found 'sideways'");
}

TEST(ViewSession, FrameKeepsTheDirectionAndFitsEveryCorner) {
  tracer::ViewSession s(small());
  ASSERT_TRUE(s.load(data_file("dragon.skel"))) << s.error();
  s.orbit(40, 20);
  s.zoom(8);  // far too close: parts are out of the frame
  const glm::dvec3 dir = glm::normalize(s.camera().position - s.camera().look_at);
  s.frame();
  EXPECT_NEAR(glm::dot(glm::normalize(s.camera().position - s.camera().look_at), dir), 1.0, 1e-9);
  view_support::expect_every_corner_in_view(s, 96, 64);
}


TEST(ViewSession, ClickingABoxCentreSelectsItsJoint) {
  TempDir dir("viewer_pick");
  const std::string path = dir.file("three.skel");
  write_bytes(path, kThreeBoxes);
  tracer::ViewSession s(small());
  ASSERT_TRUE(s.load(path)) << s.error();
  const auto world = skel::world_from_joints(s.skeleton(), s.pose());
  for (int j = 0; j < 3; ++j) {
    const glm::dvec2 px = project(s.camera(), 96, 64, glm::dvec3(world[size_t(j)][3]));
    EXPECT_EQ(s.pick(px.x, px.y), j) << s.skeleton().joints[size_t(j)].name;
  }
  // Between the boxes and above them only the sky (or the ground) is seen.
  const glm::dvec2 gap = project(s.camera(), 96, 64, {0.5, 0.6, 0});
  EXPECT_EQ(s.pick(gap.x, gap.y), -1);
  EXPECT_EQ(s.pick(0.5, 0.5), -1);
}

TEST(ViewSession, DofEditsAreClampedToTheLimits) {
  TempDir dir("viewer_dof");
  const std::string path = dir.file("three.skel");
  write_bytes(path, kThreeBoxes);
  tracer::ViewSession s(small());
  ASSERT_TRUE(s.load(path));
  const int right = s.find_joint("right");
  ASSERT_EQ(right, 2);
  const skel::Skeleton loaded = s.skeleton();
  s.set_dof(right, skel::kRotZ, 2.0);
  EXPECT_EQ(s.pose().dofs[2][skel::kRotZ], 0.5);
  s.set_dof(right, skel::kRotZ, -0.25);
  EXPECT_EQ(s.pose().dofs[2][skel::kRotZ], -0.25);
  s.set_dof(right, skel::kTransX, 3.0);  // a ball joint does not slide
  EXPECT_EQ(s.pose().dofs[2][skel::kTransX], 0.0);
  // The edits are the pose's: the skeleton is still the file's.
  EXPECT_EQ(skel::rest_pose(s.skeleton()), skel::rest_pose(loaded));
  EXPECT_EQ(skel::rest_pose(s.skeleton()).dofs[2][skel::kRotZ], 0.0);
  EXPECT_EQ(s.find_joint("#1"), 1);
  EXPECT_EQ(s.find_joint("#3"), -1);
  EXPECT_EQ(s.find_joint("nobody"), -1);
}

TEST(ViewSession, TimeMovesWhatTheAnimationDrivesAndKeepsTheOtherEdits) {
  TempDir dir("viewer_time");
  const std::string skel_path = dir.file("arm.skel"), anim_path = dir.file("arm.anim");
  // A free root (its slides are not animated) and a ball joint arm.
  write_bytes(skel_path, "freejoint root { balljoint arm { offset 1 0 0 } }\n");
  // Nine channels, channel c rising in a straight line from 0 at t = 0 to
  // 0.1·(c + 1) at t = 1: the arm's z (channel 3 + 3 + 2 = 8) reaches 0.9.
  std::string anim = "animation {\n  range 0 1\n  numchannels 9\n";
  for (int c = 0; c < 9; ++c)
    anim += "  channel " + std::to_string(c) + " {\n    extrapolate constant constant\n    keys 2 {\n" +
            "      0 0 linear linear\n      1 " + std::to_string(0.1 * (c + 1)) + " linear linear\n    }\n  }\n";
  write_bytes(anim_path, anim + "}\n");
  tracer::ViewSettings st = small();
  st.anim = anim_path;
  tracer::ViewSession s(st);
  ASSERT_TRUE(s.load(skel_path)) << s.error();
  ASSERT_TRUE(s.has_animation());
  s.set_dof(0, skel::kTransY, 0.5);  // no channel drives it
  s.set_dof(1, skel::kRotZ, 0.25);   // channel 8 does
  EXPECT_EQ(tracer::pose_setting_texts(s.skeleton(), s.pose_edits()), (std::vector<std::string>{"root.transy=0.5", "arm.rotz=0.25"}));
  s.set_time(1.0);
  EXPECT_NEAR(s.pose().dofs[1][skel::kRotZ], 0.9, 1e-12) << "the animation's value replaces the edit";
  EXPECT_EQ(s.pose().dofs[0][skel::kTransY], 0.5) << "an edit the animation does not touch stays";
  EXPECT_NEAR(s.pose().root_offset.y, 0.2, 1e-12);  // channel 1
  EXPECT_EQ(tracer::pose_setting_texts(s.skeleton(), s.pose_edits()), (std::vector<std::string>{"root.transy=0.5"}));
  // The skeleton is the file's throughout.
  EXPECT_EQ(s.skeleton().joints[0].offset, glm::dvec3(0));
  EXPECT_EQ(skel::rest_pose(s.skeleton()).dofs[0][skel::kTransY], 0.0);
  EXPECT_EQ(skel::rest_pose(s.skeleton()).dofs[1][skel::kRotZ], 0.0);
}

TEST(ViewSession, ABvhFilePlaysItsOwnMotionAndItsCommandSaysNoAnim) {
  // test_simple.bvh: every channel 0 at frame 0, 1 at frame 1 (0.033333333 s).
  tracer::ViewSettings st = small();
  st.scale = 0.01;
  tracer::ViewSession s(st);
  ASSERT_TRUE(s.load(data_file("test_simple.bvh"))) << s.error();
  ASSERT_TRUE(s.has_animation());
  EXPECT_DOUBLE_EQ(s.time_end(), 0.033333333);
  s.set_time(0.033333333);
  EXPECT_DOUBLE_EQ(s.pose().dofs[0][skel::kTransX], 0.01) << "Xposition 1, times --scale";
  EXPECT_DOUBLE_EQ(s.pose().dofs[1][skel::kRotZ], 3.14159265358979323846 / 180);
  const std::string cmd = s.render_command("x.png");
  EXPECT_EQ(cmd.find("--anim"), std::string::npos) << cmd;
  EXPECT_NE(cmd.find(" --scale 0.01"), std::string::npos) << cmd;
  EXPECT_NE(cmd.find(" --time 0.033333333"), std::string::npos) << cmd;
}

TEST(ViewSession, LabelsSitOnTheProjectedPivots) {
  TempDir dir("viewer_labels");
  const std::string path = dir.file("three.skel");
  write_bytes(path, kThreeBoxes);
  tracer::ViewSession s(small());
  ASSERT_TRUE(s.load(path));
  const auto labels = s.labels();
  ASSERT_EQ(labels.size(), 3u);
  const auto world = skel::world_from_joints(s.skeleton(), s.pose());
  for (const tracer::JointLabel& l : labels) {
    const glm::dvec2 px = project(s.camera(), 96, 64, glm::dvec3(world[size_t(l.joint)][3]));
    EXPECT_NEAR(l.pixel.x, px.x, 1e-3);
    EXPECT_NEAR(l.pixel.y, px.y, 1e-3);
  }
}

bool overlap(const tracer::LabelBox& a, const tracer::LabelBox& b) {
  return a.min.x < b.max.x && b.min.x < a.max.x && a.min.y < b.max.y && b.min.y < a.max.y;
}

// Dragon's 81 labels as the window lays them out: a 7-pixel-wide character,
// 13 pixels high, right of the pivot.
std::vector<tracer::LabelBox> label_boxes(const tracer::ViewSession& s) {
  std::vector<tracer::LabelBox> boxes;
  for (const tracer::JointLabel& l : s.labels()) {
    const float w = 7.0f * float(s.skeleton().joints[size_t(l.joint)].name.size());
    boxes.push_back({l.joint, {l.pixel.x - 3, l.pixel.y - 8}, {l.pixel.x + 5 + w, l.pixel.y + 6}, l.depth});
  }
  return boxes;
}

TEST(ViewLabels, CrowdedLabelsAreThinnedSoThatNoneOverlaps) {
  tracer::ViewSettings settings = small();
  settings.width = 640;
  settings.height = 360;
  tracer::ViewSession s(settings);
  ASSERT_TRUE(s.load(data_file("dragon.skel"))) << s.error();
  const std::vector<tracer::LabelBox> boxes = label_boxes(s);
  ASSERT_EQ(boxes.size(), 81u);
  // The label depth is the pivot's distance along the view axis.
  const auto world = skel::world_from_joints(s.skeleton(), s.pose());
  const glm::dvec3 fwd = glm::normalize(s.camera().look_at - s.camera().position);
  for (const tracer::LabelBox& b : boxes)
    EXPECT_NEAR(b.depth, glm::dot(glm::dvec3(world[size_t(b.joint)][3]) - s.camera().position, fwd), 1e-3);
  int crowded = 0;  // labels that overlap some other one
  for (size_t a = 0; a < boxes.size(); ++a)
    for (size_t b = 0; b < boxes.size(); ++b)
      if (a != b && overlap(boxes[a], boxes[b])) {
        ++crowded;
        break;
      }
  ASSERT_GT(crowded, 40) << "the test needs a clump";

  // The selected joint: the one whose label the most others cover.
  int selected = -1, most = -1;
  for (size_t a = 0; a < boxes.size(); ++a) {
    int n = 0;
    for (size_t b = 0; b < boxes.size(); ++b) n += a != b && overlap(boxes[a], boxes[b]);
    if (n > most) most = n, selected = boxes[a].joint;
  }
  for (int sel : {-1, selected}) {
    SCOPED_TRACE(sel);
    const std::vector<int> drawn = tracer::place_labels(boxes, sel);
    std::vector<bool> is_drawn(boxes.size(), false);
    for (int i : drawn) is_drawn[size_t(i)] = true;
    for (size_t a = 0; a < drawn.size(); ++a)
      for (size_t b = a + 1; b < drawn.size(); ++b)
        EXPECT_FALSE(overlap(boxes[size_t(drawn[a])], boxes[size_t(drawn[b])]))
            << boxes[size_t(drawn[a])].joint << " and " << boxes[size_t(drawn[b])].joint;
    if (sel >= 0) {
      bool has = false;
      for (int i : drawn) has |= boxes[size_t(i)].joint == sel;
      EXPECT_TRUE(has) << "the selected joint is always named";
    }
    // Each label left out is covered by one drawn that comes before it:
    // the selected one, or one nearer.
    for (size_t a = 0; a < boxes.size(); ++a) {
      if (is_drawn[a]) continue;
      bool reason = false;
      for (int i : drawn)
        reason |= overlap(boxes[a], boxes[size_t(i)]) &&
                  (boxes[size_t(i)].joint == sel || boxes[size_t(i)].depth <= boxes[a].depth);
      EXPECT_TRUE(reason) << "joint " << boxes[a].joint << " was left out for nothing";
    }
    EXPECT_GT(drawn.size(), 8u);
    EXPECT_LT(drawn.size(), boxes.size());
  }
}

TEST(ViewPanel, ThePanelLeavesMostOfTheWindowToTheImage) {
  // 640×360 with the 13-pixel font: 30 % of 640 is 192, under the 16 lines'
  // 208, so 208 wide; 360 - 2·8 = 344 high, under 640·360 / (3·208) = 369.
  tracer::PanelLayout p = tracer::panel_layout(640, 360, 13);
  EXPECT_FLOAT_EQ(p.width, 208);
  EXPECT_FLOAT_EQ(p.max_height, 344);
  EXPECT_FLOAT_EQ(p.x, 8);
  EXPECT_FLOAT_EQ(p.y, 8);
  // 1920×1080: 576 is over 26 lines (338).
  EXPECT_FLOAT_EQ(tracer::panel_layout(1920, 1080, 13).width, 338);
  // 320×180: at most half the width, 160; then a third of the area is 120 high.
  p = tracer::panel_layout(320, 180, 13);
  EXPECT_FLOAT_EQ(p.width, 160);
  EXPECT_FLOAT_EQ(p.max_height, 120);
  for (int w : {320, 480, 640, 960, 1280, 1920, 3840})
    for (int h : {180, 240, 360, 540, 720, 1080, 2160}) {
      p = tracer::panel_layout(w, h, 13);
      EXPECT_LE(p.width * p.max_height, double(w) * h / 3 * (1 + 1e-6)) << w << "x" << h;
      EXPECT_LE(p.width, 0.5 * w) << w << "x" << h;
      EXPECT_LE(p.y + p.max_height, h) << w << "x" << h;
    }
}

// Gives `path` a modification time `seconds` after its current one, so a
// rewrite is seen as a change whatever the file system's clock resolution.
void bump_mtime(const std::string& path, int seconds) {
  std::filesystem::last_write_time(path, std::filesystem::last_write_time(path) + std::chrono::seconds(seconds));
}

TEST(ViewSession, ABrokenReloadKeepsTheLastGoodSkeletonAndSaysWhere) {
  TempDir dir("viewer_reload");
  const std::string path = dir.file("edit.skel");
  write_bytes(path, kThreeBoxes);
  tracer::ViewSession s(small());
  ASSERT_TRUE(s.load(path));
  EXPECT_FALSE(s.reload_if_changed()) << "nothing changed yet";
  const scene::Camera camera = s.camera();

  // Line 2 loses a number: boxmin needs three.
  write_bytes(path, "balljoint middle {\n  boxmin -0.2 -0.2 }\n");
  bump_mtime(path, 1);
  EXPECT_TRUE(s.reload_if_changed());
  EXPECT_NE(s.error().find(path + ":2:"), std::string::npos) << s.error();
  EXPECT_NE(s.error().find("error"), std::string::npos);
  ASSERT_TRUE(s.loaded());
  EXPECT_EQ(s.skeleton().joints.size(), 3u) << "the last good skeleton stays";
  EXPECT_TRUE(s.step()) << "and is still rendered";

  // Fixed, with a fourth joint: it reloads, keeping the camera.
  std::string fixed = kThreeBoxes;
  fixed.insert(fixed.rfind('}'), "  balljoint top { offset 0 1 0 }\n");
  write_bytes(path, fixed);
  bump_mtime(path, 2);
  EXPECT_TRUE(s.reload_if_changed());
  EXPECT_EQ(s.error(), "");
  EXPECT_EQ(s.skeleton().joints.size(), 4u);
  EXPECT_EQ(s.camera().position, camera.position) << "an edit of the same file keeps the view";
}

TEST(ViewSession, LoadingAnotherFileThatFailsKeepsTheShownOne) {
  TempDir dir("viewer_load");
  const std::string bad = dir.file("bad.skel");
  write_bytes(bad, "balljoint a { offset 1 2 }\n");
  tracer::ViewSession s(small());
  ASSERT_TRUE(s.load(data_file("test.skel")));
  EXPECT_FALSE(s.load(bad));
  EXPECT_EQ(s.error().rfind(bad + ":1:", 0), 0u) << s.error();
  EXPECT_EQ(s.path(), data_file("test.skel")) << "what is shown still comes from test.skel";
  EXPECT_EQ(s.watched_path(), bad) << "the broken file is watched, to reload once fixed";
  EXPECT_EQ(s.render_command("x.exr").rfind("skelray render " + data_file("test.skel") + " -o x.exr ", 0), 0u);
}

TEST(ViewSession, AResizeRestartsAtTheNewSizeWithTheSameVerticalView) {
  tracer::ViewSession s(small(2));
  ASSERT_TRUE(s.load(data_file("test.skel")));
  while (s.step()) {
  }
  const scene::Camera camera = s.camera();
  s.resize(128, 48);
  EXPECT_FALSE(s.converged());
  EXPECT_EQ(s.display().size(), size_t(128 * 48 * 4));
  while (s.step()) {
  }
  EXPECT_EQ(s.samples(), 2);
  EXPECT_EQ(s.linear().size(), size_t(128 * 48));
  EXPECT_EQ(s.camera().position, camera.position);
  EXPECT_EQ(s.camera().fov_y_deg, camera.fov_y_deg);
  // Labels are placed in the new frame.
  const auto world = skel::world_from_joints(s.skeleton(), s.pose());
  for (const tracer::JointLabel& l : s.labels()) {
    const glm::dvec2 px = project(s.camera(), 128, 48, glm::dvec3(world[size_t(l.joint)][3]));
    EXPECT_NEAR(l.pixel.x, px.x, 1e-3);
    EXPECT_NEAR(l.pixel.y, px.y, 1e-3);
  }
}

TEST(ViewSession, TooLargeToParseIsALocatedError) {
  // 48 bytes of memory a byte of text: a 4096-byte file needs ~192 KiB.
  TempDir dir("viewer_large");
  const std::string path = dir.file("big.skel");
  write_bytes(path, std::string(4096, ' '));
  EXPECT_EQ(tracer::too_large_to_parse(path, 4096 * 48), "");
  const std::string err = tracer::too_large_to_parse(path, 4096 * 47);
  EXPECT_EQ(err.rfind(path + ": error: expected a file of at most", 0), 0u) << err;
}

// ---- progressive rendering ----------------------------------------------------------

// test.skel from +z, one grey albedo, for renders of `width`×`height`.
std::unique_ptr<test_support::RenderScene> grey_test_skel(int width, int height) {
  auto rs = test_support::make_render_scene(*test_support::load_sample("test.skel"));
  EXPECT_EQ(scene::make_camera_frame(looking_down_z(), width, height, rs->view.camera), "");
  rs->view.joint_albedo.assign(rs->skeleton.joints.size(), glm::vec3(0.6f));
  return rs;
}

TEST(ViewRender, SampleRangesAddUpToTheFullRender) {
  auto rs = grey_test_skel(48, 32);
  tracer::RenderSettings st;
  st.width = 48;
  st.height = 32;
  st.spp = 8;
  tracer::RenderStats stats;
  const tracer::Film full = tracer::render(rs->view, st, stats);
  st.first_sample = 0;
  st.sample_count = 3;
  const tracer::Film a = tracer::render(rs->view, st, stats);
  st.first_sample = 3;
  st.sample_count = 5;
  const tracer::Film b = tracer::render(rs->view, st, stats);
  for (size_t i = 0; i < full.rgba.size(); ++i)
    for (int ch = 0; ch < 4; ++ch)
      ASSERT_NEAR((a.rgba[i][ch] * 3 + b.rgba[i][ch] * 5) / 8, full.rgba[i][ch], 1e-5f) << "pixel " << i;
}

TEST(ViewRender, ABandRendersOnlyItsRowsAndThoseExactly) {
  auto rs = grey_test_skel(40, 48);
  tracer::RenderSettings st;
  st.width = 40;
  st.height = 48;
  st.spp = 4;
  tracer::RenderStats stats;
  const tracer::Film full = tracer::render(rs->view, st, stats);
  st.row_begin = 16;
  st.row_end = 32;
  const tracer::Film band = tracer::render(rs->view, st, stats);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 40; ++x) {
      const bool inside = y >= 16 && y < 32;
      ASSERT_EQ(band.at(x, y), inside ? full.at(x, y) : glm::vec4(0)) << x << "," << y;
    }
}

// Renders `settings` progressively to convergence after an orbit, saves it
// through run_render, and compares: linear pixels to the EXR, 8-bit to the PNG.
void expect_converges_to_saved_still(const tracer::ViewSettings& settings) {
  TempDir dir("viewer_progressive");
  tracer::ViewSession s(settings);
  ASSERT_TRUE(s.load(data_file("test.skel")));
  s.orbit(25, 10);
  int steps = 0;
  while (s.step()) ++steps;
  EXPECT_TRUE(s.converged());
  EXPECT_EQ(s.samples(), settings.spp);
  EXPECT_GE(steps, 4) << "a preview, then samples 1, 1, ... in passes";
  // The still renderer, through the code `skelray render` runs, with the
  // options the view gives it.
  const std::string base = dir.file("still");
  ASSERT_EQ(s.save(base), "");
  const test_support::Image still = test_support::read_image(base + ".exr");
  ASSERT_TRUE(still.ok);
  ASSERT_EQ(still.width, 96);
  const std::vector<glm::vec3> view = s.linear();
  ASSERT_EQ(view.size(), size_t(96 * 64));
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 96; ++x)
      for (int ch = 0; ch < 3; ++ch) {
        const float want = still.at(x, y, ch), got = view[size_t(y) * 96 + size_t(x)][ch];
        // The EXR holds half floats (11 bits): 2^-10 relative, and the
        // passes' sums are added in another order.
        ASSERT_NEAR(got, want, 1e-3f * std::max(1.0f, want)) << x << "," << y << " channel " << ch;
      }
  const test_support::Image png = test_support::read_image(base + ".png");
  ASSERT_TRUE(png.ok);
  // The window's 8-bit pixels are the PNG's but for its ±1 level dither
  // and the view's tabulated tone curve (half a level).
  int worst = 0;
  double total = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 96; ++x)
      for (int ch = 0; ch < 3; ++ch) {
        const int d = std::abs(int(s.display()[(size_t(y) * 96 + size_t(x)) * 4 + size_t(ch)]) -
                               int(std::lround(png.at(x, y, ch) * 255)));
        worst = std::max(worst, d);
        total += d;
      }
  EXPECT_LE(worst, 2);
  EXPECT_LT(total / (96 * 64 * 3), 0.6) << "mean difference in levels";
}

TEST(ViewRender, TheProgressiveImageConvergesToTheSavedStill) { expect_converges_to_saved_still(small(8)); }

// The mean absolute difference, in 8-bit levels, of two displays' colour.
double display_difference(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  double total = 0;
  for (size_t i = 0; i < a.size(); ++i)
    if (i % 4 != 3) total += std::abs(int(a[i]) - int(b[i]));
  return total / double(a.size() / 4 * 3);
}

TEST(ViewRender, WithDenoiseEachSweepShowsTheFilteredImageCloserToTheConvergedOne) {
  tracer::ViewSettings converged_settings = small(256);
  tracer::ViewSession converged(converged_settings);
  ASSERT_TRUE(converged.load(data_file("dragon.skel")));
  while (converged.step()) {
  }
  std::vector<uint8_t> shown[2];
  for (int d = 0; d < 2; ++d) {
    tracer::ViewSettings st = small(64);
    st.denoise = d == 1;
    tracer::ViewSession s(st);
    ASSERT_TRUE(s.load(data_file("dragon.skel")));
    while (s.samples() < 4 && s.step()) {
    }
    ASSERT_EQ(s.samples(), 4);
    shown[d] = s.display();
    // The raw mean is kept (what save and linear() give) whichever is shown.
    EXPECT_EQ(s.linear().size(), size_t(96 * 64));
  }
  const double raw = display_difference(shown[0], converged.display()),
               denoised = display_difference(shown[1], converged.display());
  EXPECT_NE(shown[0], shown[1]) << "the filtered sweep is shown";
  EXPECT_LT(denoised, raw) << "raw " << raw << " levels off, denoised " << denoised;
}

TEST(ViewRender, TheStudioLookConvergesToTheSavedStillToo) {
  // Three-point lights follow the camera (the orbit turns them), one bounce.
  tracer::ViewSettings st = small(4);
  st.lights = "three-point";
  st.bounces = 1;
  st.sun_angle = 5;
  expect_converges_to_saved_still(st);
}

TEST(ViewRender, TheSameViewGivesTheSamePixelsOnOneThreadOrTwo) {
  tracer::ViewSettings one = small(4), two = small(4);
  one.threads = 1;
  tracer::ViewSession a(one), b(two);
  ASSERT_TRUE(a.load(data_file("test.skel")));
  ASSERT_TRUE(b.load(data_file("test.skel")));
  while (a.step()) {
  }
  while (b.step()) {
  }
  EXPECT_EQ(a.display(), b.display());
}

TEST(ViewRender, AnEnvironmentToneAndExposureConvergeToTheSavedStillToo) {
  // A 4×2 latitude-longitude map: a bright upper half and a dark ground.
  TempDir dir("viewer_env");
  const std::string env = dir.file("env.exr");
  {
    std::vector<float> px;
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 4; ++x)
        for (float c : y == 0 ? std::vector<float>{1.2f, 1.1f, 0.9f} : std::vector<float>{0.1f, 0.08f, 0.05f})
          px.push_back(c);
    auto o = OIIO::ImageOutput::create(env);
    ASSERT_TRUE(o && o->open(env, OIIO::ImageSpec(4, 2, 3, OIIO::TypeDesc::FLOAT)));
    ASSERT_TRUE(o->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    o->close();
  }
  tracer::ViewSettings st = small(4);
  st.env = env;
  st.env_strength = 0.8;
  st.sun_strength = 0.5;
  st.tonemap = "filmic";
  st.exposure = 0.7;
  st.material = "clay";
  expect_converges_to_saved_still(st);
}

TEST(ViewRender, AFilterAndOneColourConvergeToTheSavedStillToo) {
  // The view takes render's look options (LookOptions), --filter and
  // --color among them; the saved still gets them on its command line.
  tracer::ViewSettings st = small(4);
  st.filter = "blackman-harris";
  st.filter_width = 1.5;
  st.color = "0.2,0.4,0.8";
  expect_converges_to_saved_still(st);
  tracer::ViewSession s(st);
  ASSERT_TRUE(s.load(data_file("test.skel")));
  const std::string cmd = s.render_command("out.exr");
  EXPECT_NE(cmd.find(" --filter blackman-harris --filter-width 1.5"), std::string::npos) << cmd;
  EXPECT_NE(cmd.find(" --color 0.2,0.4,0.8"), std::string::npos) << cmd;
  while (s.step()) {
  }
  // Every joint is the one colour: bluest where a box is hit.
  const std::vector<glm::vec3> px = s.linear();
  const glm::vec3 centre = px[size_t(32) * 96 + 48];
  EXPECT_GT(centre.b, 1.5f * centre.r) << centre.r << "," << centre.g << "," << centre.b;
}

TEST(ViewRender, BadLookSettingsAreRefused) {
  tracer::ViewSettings st = small();
  st.tonemap = "sepia";
  EXPECT_NE(tracer::ViewSession(st).check_settings().find("'sepia'"), std::string::npos);
  st = small();
  st.filter = "lanczos";
  EXPECT_NE(tracer::ViewSession(st).check_settings().find("'lanczos'"), std::string::npos);
  st = small();
  st.color = "blue";
  EXPECT_NE(tracer::ViewSession(st).check_settings().find("--color"), std::string::npos);
  st = small();
  st.lights = "four-point";
  EXPECT_NE(tracer::ViewSession(st).check_settings().find("'four-point'"), std::string::npos);
  st = small();
  st.bounces = 5;
  EXPECT_NE(tracer::ViewSession(st).check_settings().find("--bounces"), std::string::npos);
  st = small();
  st.env = "/nonexistent/env.exr";
  tracer::ViewSession s(st);
  EXPECT_FALSE(s.load(data_file("test.skel")));
  EXPECT_NE(s.error().find("--env"), std::string::npos) << s.error();
}

// ---- the pose, as render options ----------------------------------------------------

TEST(PoseSettings, ReadBackExactlyAndNameDuplicatesByIndex) {
  auto sk = test_support::load_sample("dragon.skel");
  ASSERT_TRUE(sk);
  const skel::Pose rest = skel::rest_pose(*sk);
  skel::Pose posed = rest;
  // dragon.skel repeats names: find a joint whose name another one shares.
  int dup = -1;
  for (size_t i = 0; i < sk->joints.size() && dup < 0; ++i)
    for (size_t k = 0; k < i; ++k)
      if (sk->joints[k].name == sk->joints[i].name) dup = int(i);
  ASSERT_GE(dup, 0);
  const skel::DofState& y = sk->joints[size_t(dup)].dofs[1];
  skel::set_dof(posed, *sk, 0, skel::kRotX, 0.1 + rest.dofs[0][0] * 0.5);
  skel::set_dof(posed, *sk, dup, skel::kRotY, y.min * 0.3 + y.max * 0.7);
  const std::vector<std::string> settings = tracer::pose_setting_texts(*sk, tracer::pose_edits(*sk, rest, posed));
  ASSERT_FALSE(settings.empty());
  skel::Pose again = rest;
  for (const std::string& text : settings) {
    tracer::PoseSetting p;
    ASSERT_EQ(tracer::parse_pose_setting(text, *sk, p), "") << text;
    skel::set_dof(again, *sk, p.joint, p.dof, p.value);
  }
  EXPECT_EQ(again, posed);
  EXPECT_TRUE(tracer::pose_edits(*sk, rest, rest).empty());
  bool by_index = false;
  for (const std::string& t : settings) by_index |= t.rfind("#" + std::to_string(dup) + ".", 0) == 0;
  EXPECT_TRUE(by_index) << "a shared name is ambiguous: the index is written";
}

TEST(PoseSettings, WrongSettingsSayWhatIsWrong) {
  auto sk = test_support::load_sample("test.skel");
  ASSERT_TRUE(sk);
  tracer::PoseSetting p;
  EXPECT_NE(tracer::parse_pose_setting("knee_r", *sk, p).find("JOINT.DOF=VALUE"), std::string::npos);
  EXPECT_NE(tracer::parse_pose_setting("knee_r.rotw=1", *sk, p).find("'rotw'"), std::string::npos);
  EXPECT_NE(tracer::parse_pose_setting("knee_r.rotx=abc", *sk, p).find("'abc'"), std::string::npos);
  EXPECT_NE(tracer::parse_pose_setting("elbow.rotx=1", *sk, p).find("no joint named 'elbow'"), std::string::npos);
  EXPECT_NE(tracer::parse_pose_setting("knee_r.transx=1", *sk, p).find("no free transx"), std::string::npos);
  EXPECT_NE(tracer::parse_pose_setting("#6.rotx=1", *sk, p).find("no joint #6"), std::string::npos);
  ASSERT_EQ(tracer::parse_pose_setting("#5.RotX=-0.5", *sk, p), "");
  EXPECT_EQ(p.joint, 5);
  EXPECT_EQ(p.dof, skel::kRotX);
  EXPECT_EQ(p.value, -0.5);
}

TEST(PoseSettings, RenderPoseIsClampedLikeTheFile) {
  // test.skel's knee_r has rotx limits [-2, 0]: -5 renders as -2, and -1
  // differently.
  TempDir dir("viewer_pose_cli");
  auto render = [&](const std::string& pose, const std::string& name) {
    const std::string out = dir.file(name);
    const auto r = test_support::run_skelray({"render", data_file("test.skel"), "-o", out, "--width", "48", "--height",
                                              "32", "--spp", "2", "-q", "--aov", "none", "--pose", pose},
                                             dir);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return test_support::read_image(out).pixels;
  };
  const auto clamped = render("knee_r.rotx=-5", "a.exr"), limit = render("knee_r.rotx=-2", "b.exr"),
             other = render("knee_r.rotx=-1", "c.exr");
  EXPECT_EQ(clamped, limit);
  EXPECT_NE(clamped, other);
  const auto bad = test_support::run_skelray(
      {"render", data_file("test.skel"), "-o", dir.file("d.png"), "--pose", "knee_q.rotx=1"}, dir);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("no joint named 'knee_q'"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("d.png")));
}

}  // namespace

namespace {

TEST(ViewRender, ATexturedSkinShowsItsTextureAsASaveWritesIt) {
  // The view loads its files as `render` does, texture included: the
  // plate's left half is red and its right half blue in the window, not the
  // skin's plain colour (which is redder than blue on both sides).
  Plate p;
  write_plate(p, true);
  tracer::ViewSettings st = small(4);
  st.skin = p.skin;
  tracer::ViewSession s(st);
  ASSERT_TRUE(s.load(p.skel)) << s.error();
  EXPECT_TRUE(s.warnings().empty()) << s.warnings().front();
  while (s.step()) {
  }
  const std::vector<glm::vec3> px = s.linear();
  ASSERT_EQ(px.size(), size_t(96 * 64));
  // The front view centres the plate: a quarter of the way in from each side
  // of the centre lies well inside each half of the texture.
  const glm::vec3 left = px[size_t(32) * 96 + 48 - 12], right = px[size_t(32) * 96 + 48 + 12];
  EXPECT_GT(left.r, 4.0f * left.b) << left.r << "," << left.g << "," << left.b;
  EXPECT_GT(right.b, 4.0f * right.r) << right.r << "," << right.g << "," << right.b;
}

}  // namespace
