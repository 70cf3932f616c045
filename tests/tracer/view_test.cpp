// End-to-end tests of `skelray view` in a real window: each runs the
// program under Xvfb (xvfb-run) with Mesa's software OpenGL, drives it with
// --script and checks what it saved: the window's pixels read back from
// OpenGL, and PNG/EXR saves, against geometry worked out here and against
// `skelray render` given the camera the view printed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "skel/forward_kinematics.h"
#include "tests/test_support.h"

namespace {

using test_support::data_file;
using test_support::Exr;
using test_support::read_exr;
using test_support::read_image;
using test_support::RunResult;
using test_support::TempDir;
using test_support::write_bytes;

bool have_xvfb() { return std::system("command -v xvfb-run > /dev/null 2>&1") == 0; }

// Runs `skelray view ARGS` in a 1280×1024 virtual screen.
RunResult run_view(const std::vector<std::string>& args, const TempDir& dir) {
  std::vector<std::string> a = {"-a", "-s", "-screen 0 1280x1024x24", SKELRAY_BINARY, "view"};
  a.insert(a.end(), args.begin(), args.end());
  return test_support::run_program("xvfb-run", a, dir);
}

// The same, stopped after `seconds` (exit 124: it hung).
RunResult run_view_within(int seconds, const std::vector<std::string>& args, const TempDir& dir) {
  std::vector<std::string> a = {std::to_string(seconds), "xvfb-run", "-a", "-s", "-screen 0 1280x1024x24",
                                SKELRAY_BINARY, "view"};
  a.insert(a.end(), args.begin(), args.end());
  return test_support::run_program("timeout", a, dir);
}

#define REQUIRE_XVFB() \
  if (!have_xvfb()) GTEST_SKIP() << "xvfb-run is not installed (scripts/bootstrap.sh installs it)"

struct Camera {
  glm::dvec3 position, look_at, up;
  double fov = 0;
  std::vector<std::string> options;  // as printed
};

// The camera line the `camera` command prints on stdout.
Camera printed_camera(const std::string& out) {
  Camera c;
  const size_t at = out.find("--camera-pos ");
  EXPECT_NE(at, std::string::npos) << out;
  if (at == std::string::npos) return c;
  std::string line = out.substr(at, out.find('\n', at) - at);
  size_t a = 0;
  while (a < line.size()) {
    size_t b = line.find(' ', a);
    if (b == std::string::npos) b = line.size();
    c.options.push_back(line.substr(a, b - a));
    a = b + 1;
  }
  EXPECT_EQ(c.options.size(), 8u) << line;
  auto vec = [](const std::string& s) {
    glm::dvec3 v;
    std::sscanf(s.c_str(), "%lf,%lf,%lf", &v.x, &v.y, &v.z);
    return v;
  };
  c.position = vec(c.options[1]);
  c.look_at = vec(c.options[3]);
  c.up = vec(c.options[5]);
  c.fov = std::stod(c.options[7]);
  return c;
}

// The pixel where a world point is seen, by the pinhole model.
glm::dvec2 project(const Camera& c, int w, int h, const glm::dvec3& p) {
  const glm::dvec3 fwd = glm::normalize(c.look_at - c.position);
  const glm::dvec3 right = glm::normalize(glm::cross(fwd, c.up));
  const glm::dvec3 up = glm::cross(right, fwd);
  const glm::dvec3 d = p - c.position;
  const double t = std::tan(c.fov * M_PI / 360.0), z = glm::dot(d, fwd);
  return {(glm::dot(d, right) / (z * t * double(w) / h) + 1) * 0.5 * w, (1 - glm::dot(d, up) / (z * t)) * 0.5 * h};
}

glm::dvec3 box_centre(const skel::Joint& j, const glm::dmat4& world) {
  return glm::dvec3(world * glm::dvec4(0.5 * (j.box_min + j.box_max), 1.0));
}

// The 8-bit colour of a pixel of a PNG read back as float.
glm::ivec3 rgb8(const test_support::Image& img, int x, int y) {
  return {int(std::lround(img.at(x, y, 0) * 255)), int(std::lround(img.at(x, y, 1) * 255)),
          int(std::lround(img.at(x, y, 2) * 255))};
}

TEST(View, TheScreenshotShowsTheSkeletonAsRenderDrawsIt) {
  REQUIRE_XVFB();
  TempDir dir("view_shot");
  write_bytes(dir.file("cam.txt"), "camera\n");
  const std::string shot = dir.file("shot.png");
  const RunResult r = run_view({data_file("test.skel"), "--no-ui", "--width", "320", "--height", "240", "--spp", "4",
                                "--colors", "joint", "--script", dir.file("cam.txt"), "--screenshot", shot, "--after",
                                "4"},
                               dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const test_support::Image img = read_image(shot);
  ASSERT_TRUE(img.ok);
  ASSERT_EQ(img.width, 320);
  ASSERT_EQ(img.height, 240);
  const Camera cam = printed_camera(r.out);

  // Every joint's box centre is inside the frame and shows a joint colour,
  // not the sky's (the top row's).
  auto skeleton = test_support::load_sample("test.skel");
  const auto world = skel::world_from_joints(*skeleton, skel::rest_pose(*skeleton));
  const glm::ivec3 sky = rgb8(img, 160, 1);
  for (size_t j = 0; j < skeleton->joints.size(); ++j) {
    const glm::dvec2 px = project(cam, 320, 240, box_centre(skeleton->joints[j], world[j]));
    ASSERT_TRUE(px.x > 0 && px.x < 320 && px.y > 0 && px.y < 240) << skeleton->joints[j].name;
    const glm::ivec3 c = rgb8(img, int(px.x), int(px.y));
    const glm::ivec3 d = glm::abs(c - sky);
    EXPECT_GT(std::max({d.x, d.y, d.z}), 20) << skeleton->joints[j].name << " looks like the sky";
  }

  // The window's pixels are what `skelray render` writes for that camera,
  // but for the PNG's ±1 level dither and the view's tabulated curve.
  std::vector<std::string> args = {"render", data_file("test.skel"), "-o", dir.file("still.png"), "--width", "320",
                                   "--height", "240", "--spp", "4", "--colors", "joint", "-q"};
  args.insert(args.end(), cam.options.begin(), cam.options.end());
  const RunResult still = test_support::run_skelray(args, dir);
  ASSERT_EQ(still.exit_code, 0) << still.err;
  const test_support::Image ref = read_image(dir.file("still.png"));
  ASSERT_TRUE(ref.ok);
  int worst = 0;
  for (int y = 0; y < 240; ++y)
    for (int x = 0; x < 320; ++x) {
      const glm::ivec3 d = glm::abs(rgb8(img, x, y) - rgb8(ref, x, y));
      worst = std::max({worst, d.x, d.y, d.z});
    }
  EXPECT_LE(worst, 2) << "levels";
}

// The pixels of joint `id` in an EXR's jointId layer: their count and centroid.
struct Coverage {
  int count = 0;
  glm::dvec2 centroid = {0, 0};
  std::set<int> pixels;
};

Coverage coverage(const Exr& e, int id) {
  Coverage c;
  for (int y = 0; y < e.height; ++y)
    for (int x = 0; x < e.width; ++x)
      if (e.at(x, y, "jointId.X") == float(id)) {
        ++c.count;
        c.centroid += glm::dvec2(x + 0.5, y + 0.5);
        c.pixels.insert(y * e.width + x);
      }
  if (c.count) c.centroid /= double(c.count);
  return c;
}

TEST(View, ADofSetInTheViewMovesThatJointAndNoOther) {
  REQUIRE_XVFB();
  TempDir dir("view_dof");
  write_bytes(dir.file("s.txt"),
              "view left\nwait 1\ncamera\nsave " + dir.file("before") + "\ndof knee_l rotx -1.0\nwait 1\nsave " +
                  dir.file("after") + "\nquit\n");
  const RunResult r = run_view({data_file("test.skel"), "--width", "320", "--height", "240", "--spp", "2", "--script",
                                dir.file("s.txt")},
                               dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Camera cam = printed_camera(r.out);
  const Exr before = read_exr(dir.file("before.exr")), after = read_exr(dir.file("after.exr"));
  ASSERT_TRUE(before.ok && after.ok);
  EXPECT_TRUE(std::filesystem::exists(dir.file("after.png")));

  // Where the shin's box centre goes, by forward kinematics of the two poses.
  auto skeleton = test_support::load_sample("test.skel");
  const int knee = 3;
  ASSERT_EQ(skeleton->joints[knee].name, "knee_l");
  skel::Pose pose = skel::rest_pose(*skeleton);
  const glm::dvec2 was = project(cam, 320, 240, box_centre(skeleton->joints[knee], skel::world_from_joints(*skeleton, pose)[knee]));
  skel::set_dof(pose, *skeleton, knee, skel::kRotX, -1.0);
  const glm::dvec2 now = project(cam, 320, 240, box_centre(skeleton->joints[knee], skel::world_from_joints(*skeleton, pose)[knee]));
  ASSERT_GT(glm::length(now - was), 8.0) << "the test needs a visible move";

  const Coverage a = coverage(before, knee), b = coverage(after, knee);
  ASSERT_GT(a.count, 20);
  ASSERT_GT(b.count, 20);
  // A box's pixels are centred near its projected centre (perspective moves
  // the centroid a little).
  EXPECT_LT(glm::length(a.centroid - was), 3.0);
  EXPECT_LT(glm::length(b.centroid - now), 3.0);
  // The root and head, above the knee, are where they were.
  for (int j : {0, 1}) EXPECT_EQ(coverage(before, j).pixels, coverage(after, j).pixels) << skeleton->joints[size_t(j)].name;
}

TEST(View, TheSavedExrIsWhatRenderGivesForThePrintedCameraAndPose) {
  REQUIRE_XVFB();
  TempDir dir("view_save");
  write_bytes(dir.file("s.txt"), "orbit 35 12\nzoom 1.3\npan 0.05 0\ndof knee_l rotx 0.7\nwait 1\ncamera\nsave " +
                                     dir.file("v") + "\nquit\n");
  const RunResult r = run_view({data_file("test.skel"), "--width", "200", "--height", "150", "--spp", "4", "--seed", "7",
                                "--script", dir.file("s.txt")},
                               dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Camera cam = printed_camera(r.out);
  std::vector<std::string> args = {"render", data_file("test.skel"), "-o", dir.file("r.exr"), "--width", "200",
                                   "--height", "150", "--spp", "4", "--seed", "7", "-q", "--pose", "knee_l.rotx=0.7"};
  args.insert(args.end(), cam.options.begin(), cam.options.end());
  const RunResult still = test_support::run_skelray(args, dir);
  ASSERT_EQ(still.exit_code, 0) << still.err;
  const Exr v = read_exr(dir.file("v.exr")), ref = read_exr(dir.file("r.exr"));
  ASSERT_TRUE(v.ok && ref.ok);
  ASSERT_EQ(v.spec.nchannels, ref.spec.nchannels);
  EXPECT_EQ(v.pixels, ref.pixels) << "every channel of every pixel";
  EXPECT_NE(v.string_attr("skelray/commandLine").find("--pose knee_l.rotx=0.69999999999999996"), std::string::npos)
      << v.string_attr("skelray/commandLine");
}

TEST(View, ClickingSelectsTheJointUnderThePointer) {
  REQUIRE_XVFB();
  TempDir dir("view_click");
  write_bytes(dir.file("cam.txt"), "camera\nquit\n");
  const RunResult first = run_view({data_file("test.skel"), "--width", "320", "--height", "240", "--no-ui", "--script",
                                    dir.file("cam.txt")},
                                   dir);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const Camera cam = printed_camera(first.out);
  auto skeleton = test_support::load_sample("test.skel");
  const auto world = skel::world_from_joints(*skeleton, skel::rest_pose(*skeleton));
  const glm::dvec2 head = project(cam, 320, 240, box_centre(skeleton->joints[1], world[1]));
  char script[128];
  std::snprintf(script, sizeof script, "click %.3f %.3f\nclick 2 2\nquit\n", head.x, head.y);
  write_bytes(dir.file("click.txt"), script);
  const RunResult r = run_view({data_file("test.skel"), "--width", "320", "--height", "240", "--no-ui", "--script",
                                dir.file("click.txt")},
                               dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("selected head #1\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("selected nothing\n"), std::string::npos) << "the sky in the corner" << r.out;
}

TEST(View, ALoadThatFailsShowsItsDiagnosticAndKeepsTheSkeleton) {
  REQUIRE_XVFB();
  TempDir dir("view_bad_load");
  const std::string bad = dir.file("bad.skel");
  write_bytes(bad, "balljoint a {\n  offset 1 2\n}\n");
  write_bytes(dir.file("s.txt"), "load " + bad + "\nwait 1\nscreenshot " + dir.file("shot.png") + "\nsave " +
                                     dir.file("kept") + "\nquit\n");
  const RunResult r = run_view({data_file("test.skel"), "--width", "480", "--height", "320", "--colors", "single",
                                "--script", dir.file("s.txt")},
                               dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find(bad + ":3:1: error"), std::string::npos) << r.err;
  const Exr kept = read_exr(dir.file("kept.exr"));
  ASSERT_TRUE(kept.ok);
  EXPECT_EQ(kept.string_attr("skelray/input"), data_file("test.skel"));
  std::set<float> ids;
  for (int y = 0; y < kept.height; ++y)
    for (int x = 0; x < kept.width; ++x) ids.insert(kept.at(x, y, "jointId.X"));
  EXPECT_TRUE(ids.count(5.0f)) << "test.skel's sixth joint is still drawn";
  // The panel (top left) shows the diagnostic in red; the scene itself, in
  // one grey colour, has no red.
  const test_support::Image shot = read_image(dir.file("shot.png"));
  ASSERT_TRUE(shot.ok);
  int red = 0;
  for (int y = 0; y < shot.height; ++y)
    for (int x = 0; x < shot.width; ++x) {
      const glm::ivec3 c = rgb8(shot, x, y);
      red += c.x > 180 && c.y < 140 && c.z < 140;
    }
  EXPECT_GT(red, 30) << "red text pixels";
}

// Two 320x240 screenshots of test.skel in the view, with the panel hidden:
// after `wait` passes, then after `change` (a script line), and the camera
// they were taken from.
struct BeforeAndAfter {
  bool ok = false;
  Camera cam;
  test_support::Image before, after;
};

BeforeAndAfter view_before_and_after(const TempDir& dir, int spp, const std::string& change) {
  BeforeAndAfter shots;
  write_bytes(dir.file("s.txt"), "ui off\nwait " + std::to_string(spp) + "\ncamera\nscreenshot " +
                                     dir.file("before.png") + "\n" + change + "\nscreenshot " + dir.file("after.png") +
                                     "\nquit\n");
  const RunResult r = run_view({data_file("test.skel"), "--width", "320", "--height", "240", "--spp",
                                std::to_string(spp), "--script", dir.file("s.txt")},
                               dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  if (r.exit_code != 0) return shots;
  shots.cam = printed_camera(r.out);
  shots.before = read_image(dir.file("before.png"));
  shots.after = read_image(dir.file("after.png"));
  shots.ok = shots.before.ok && shots.after.ok;
  return shots;
}

TEST(View, LabelsDrawJointNamesAtTheirPivots) {
  REQUIRE_XVFB();
  TempDir dir("view_labels");
  const BeforeAndAfter shots = view_before_and_after(dir, 1, "labels on");
  ASSERT_TRUE(shots.ok);
  const Camera& cam = shots.cam;
  const test_support::Image &plain = shots.before, &labels = shots.after;
  auto skeleton = test_support::load_sample("test.skel");
  const auto world = skel::world_from_joints(*skeleton, skel::rest_pose(*skeleton));
  std::vector<glm::dvec2> pivots;
  for (const auto& m : world) pivots.push_back(project(cam, 320, 240, glm::dvec3(m[3])));
  int changed = 0, stray = 0;
  for (int y = 0; y < 240; ++y)
    for (int x = 0; x < 320; ++x) {
      if (rgb8(plain, x, y) == rgb8(labels, x, y)) continue;
      ++changed;
      // A label: a dot on the pivot and the name to its right, one line high.
      bool near = false;
      for (const glm::dvec2& p : pivots) near |= x >= p.x - 4 && x <= p.x + 60 && y >= p.y - 10 && y <= p.y + 10;
      stray += !near;
    }
  EXPECT_GT(changed, 50);
  EXPECT_EQ(stray, 0);
}

TEST(View, TheSelectedJointIsMarkedInTheImageAndNothingElse) {
  REQUIRE_XVFB();
  TempDir dir("view_highlight");
  // spp 2: both screenshots show the converged image, so only the
  // selection can tell them apart.
  const BeforeAndAfter shots = view_before_and_after(dir, 2, "select knee_l");
  ASSERT_TRUE(shots.ok);
  const Camera& cam = shots.cam;
  const test_support::Image &plain = shots.before, &sel = shots.after;
  auto skeleton = test_support::load_sample("test.skel");
  const int knee = 3;
  ASSERT_EQ(skeleton->joints[knee].name, "knee_l");
  const skel::Joint& j = skeleton->joints[knee];
  const glm::dmat4 world = skel::world_from_joints(*skeleton, skel::rest_pose(*skeleton))[knee];
  // The shin's box on screen: the rectangle round its eight corners.
  glm::dvec2 lo(1e9), hi(-1e9);
  for (int c = 0; c < 8; ++c) {
    const glm::dvec3 local((c & 1) ? j.box_max.x : j.box_min.x, (c & 2) ? j.box_max.y : j.box_min.y,
                           (c & 4) ? j.box_max.z : j.box_min.z);
    const glm::dvec2 px = project(cam, 320, 240, glm::dvec3(world * glm::dvec4(local, 1.0)));
    lo = glm::min(lo, px);
    hi = glm::max(hi, px);
  }
  ASSERT_GT(hi.x - lo.x, 6.0);
  ASSERT_GT(hi.y - lo.y, 12.0);
  // The label: a dot on the pivot and the name to its right, one line high.
  const glm::dvec2 pivot = project(cam, 320, 240, glm::dvec3(world[3]));
  auto in_label = [&](int x, int y) { return x >= pivot.x - 4 && x <= pivot.x + 60 && y >= pivot.y - 10 && y <= pivot.y + 10; };
  int changed = 0, stray = 0;
  for (int y = 0; y < 240; ++y)
    for (int x = 0; x < 320; ++x) {
      if (in_label(x, y) || rgb8(plain, x, y) == rgb8(sel, x, y)) continue;
      ++changed;
      // The box's pixels and a one-pixel ring round them (one more for
      // the pixel centres at the rectangle's edge).
      stray += x < lo.x - 2 || x > hi.x + 2 || y < lo.y - 2 || y > hi.y + 2;
    }
  EXPECT_EQ(stray, 0) << "pixels changed away from the selected joint";
  EXPECT_GT(changed, int(0.5 * (hi.x - lo.x) * (hi.y - lo.y))) << "the shin is marked over most of its rectangle";
  // Inside the box each colour is moved 40 % of the way to (255, 220, 80).
  const glm::dvec3 highlight(255, 220, 80);
  const glm::dvec2 centre = project(cam, 320, 240, box_centre(j, world));
  int checked = 0;
  for (int y = int(centre.y) - 2; y <= int(centre.y) + 2; ++y)
    for (int x = int(centre.x) - 2; x <= int(centre.x) + 2; ++x) {
      if (in_label(x, y)) continue;
      const glm::dvec3 seen(rgb8(plain, x, y)), want = seen + 0.4 * (highlight - seen);
      const glm::dvec3 got(rgb8(sel, x, y));
      EXPECT_LE(glm::length(got - want), 1.8) << x << "," << y;
      ++checked;
    }
  EXPECT_GT(checked, 10);
}

TEST(View, AtASmallWindowThePanelCoversLessThanAThird) {
  REQUIRE_XVFB();
  TempDir dir("view_panel");
  // A selected joint gives the panel its tallest content (the DOF sliders).
  // spp 2: both screenshots show the same converged image.
  write_bytes(dir.file("s.txt"), "select #40\nui off\nwait 2\nscreenshot " + dir.file("off.png") +
                                     "\nui on\nwait 0\nscreenshot " + dir.file("on.png") + "\nquit\n");
  const RunResult r = run_view({data_file("dragon.skel"), "--width", "640", "--height", "360", "--spp", "2",
                                "--script", dir.file("s.txt")},
                               dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const test_support::Image off = read_image(dir.file("off.png")), on = read_image(dir.file("on.png"));
  ASSERT_TRUE(off.ok && on.ok);
  int x0 = 640, y0 = 360, x1 = -1, y1 = -1;
  for (int y = 0; y < 360; ++y)
    for (int x = 0; x < 640; ++x)
      if (rgb8(off, x, y) != rgb8(on, x, y)) x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
  ASSERT_GE(x1, 0) << "the panel shows";
  // The panel (all the pixels it changed) at the top left, 16 lines of
  // 13 pixels wide, no more than a third of the window, the right half free.
  EXPECT_GE(x0, 7);
  EXPECT_GE(y0, 7);
  EXPECT_LE(x1, 8 + 208);
  EXPECT_LE(double(x1 - x0 + 1) * (y1 - y0 + 1), 640.0 * 360 / 3) << x0 << "," << y0 << " to " << x1 << "," << y1;
}

TEST(View, AnimationTimeInTheViewPosesAsARenderedFrame) {
  REQUIRE_XVFB();
  TempDir dir("view_anim");
  write_bytes(dir.file("s.txt"), "time 0.5\nwait 1\ncamera\nsave " + dir.file("half") + "\ntime 1\nwait 1\nsave " +
                                     dir.file("one") + "\nquit\n");
  const RunResult r = run_view({data_file("wasp.skel"), "--anim", data_file("wasp_walk.anim"), "--width", "160",
                                "--height", "120", "--spp", "1", "--script", dir.file("s.txt")},
                               dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Camera cam = printed_camera(r.out);
  const Exr half = read_exr(dir.file("half.exr")), one = read_exr(dir.file("one.exr"));
  ASSERT_TRUE(half.ok && one.ok);
  // Frame 1 of a 2-fps sequence is the animation at 0.5 s (from its start at 0).
  std::vector<std::string> args = {"render", data_file("wasp.skel"), "--anim", data_file("wasp_walk.anim"), "--fps", "2",
                                   "--frames", "1-1", "-o", dir.file("seq_####.exr"), "--width", "160", "--height",
                                   "120", "--spp", "1", "-q"};
  args.insert(args.end(), cam.options.begin(), cam.options.end());
  const RunResult seq = test_support::run_skelray(args, dir);
  ASSERT_EQ(seq.exit_code, 0) << seq.err;
  const Exr frame = read_exr(dir.file("seq_0001.exr"));
  ASSERT_TRUE(frame.ok);
  int same = 0, differ = 0, joints = 0;
  for (int y = 0; y < 120; ++y)
    for (int x = 0; x < 160; ++x) {
      const float id = frame.at(x, y, "jointId.X");
      joints += id >= 0;
      same += id >= 0 && half.at(x, y, "jointId.X") == id;
      differ += half.at(x, y, "jointId.X") != one.at(x, y, "jointId.X");
    }
  ASSERT_GT(joints, 100);
  EXPECT_EQ(same, joints) << "every joint pixel of the rendered frame names the same joint in the view's save";
  EXPECT_GT(differ, 20) << "0.5 s later the wasp has moved";
}

TEST(View, TakesTheViewOptionRenderTakes) {
  REQUIRE_XVFB();
  TempDir dir("view_left");
  write_bytes(dir.file("s.txt"), "camera\nquit\n");
  const RunResult r = run_view({data_file("test.skel"), "--view", "left", "--width", "160", "--height", "120",
                                "--script", dir.file("s.txt")},
                               dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Camera cam = printed_camera(r.out);
  // `left` looks from the -x side, 12° above the horizon.
  const glm::dvec3 back = glm::normalize(cam.position - cam.look_at);
  EXPECT_NEAR(back.x, -std::cos(12 * M_PI / 180), 1e-9);
  EXPECT_NEAR(back.y, std::sin(12 * M_PI / 180), 1e-9);
  EXPECT_NEAR(back.z, 0, 1e-9);
}

// The --time a saved view's EXR records in its command line (NaN if none).
double saved_time(const Exr& e) {
  const std::string cmd = e.string_attr("skelray/commandLine");
  const size_t at = cmd.find(" --time ");
  return at == std::string::npos ? std::nan("") : std::stod(cmd.substr(at + 8));
}

TEST(View, WaitCountsPassesWhilePlaying) {
  REQUIRE_XVFB();
  TempDir dir("view_play_wait");
  for (const bool skin : {false, true}) {
    SCOPED_TRACE(skin ? "skin" : "boxes");
    write_bytes(dir.file("s.txt"), "play\nwait 2\npause\nsave " + dir.file("p") + "\nquit\n");
    std::vector<std::string> args = {data_file("wasp.skel"), "--anim", data_file("wasp_walk.anim"), "--width", "160",
                                     "--height", "120", "--spp", "4", "--script", dir.file("s.txt")};
    if (skin) args.insert(args.end(), {"--skin", data_file("wasp.skin")});
    const RunResult r = run_view_within(60, args, dir);
    ASSERT_NE(r.exit_code, 124) << "play, then wait 2, never returned";
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Exr e = read_exr(dir.file("p.exr"));
    ASSERT_TRUE(e.ok);
    // The first pass shows time 0; the clock then moves on by the time that
    // pass took, so the pose paused on is later than the start (and inside
    // wasp_walk's 0..1 s range, where playing wraps).
    const double t = saved_time(e);
    EXPECT_GT(t, 0.0) << e.string_attr("skelray/commandLine");
    EXPECT_LE(t, 1.0);
  }
}

// The aligned 4×4 blocks of `img` with more than one colour. The preview
// (--preview-scale 4) is enlarged by pixel repetition, so it has none; a
// pass at full size has them wherever an outline or a shadow crosses one.
int mixed_blocks(const test_support::Image& img) {
  EXPECT_TRUE(img.ok);
  int mixed = 0;
  for (int by = 0; by + 4 <= img.height; by += 4)
    for (int bx = 0; bx + 4 <= img.width; bx += 4) {
      bool uniform = true;
      for (int y = by; y < by + 4; ++y)
        for (int x = bx; x < bx + 4; ++x) uniform &= rgb8(img, x, y) == rgb8(img, bx, by);
      mixed += !uniform;
    }
  return mixed;
}

TEST(View, AScreenshotAfterPauseIsARenderedPassNotThePreview) {
  REQUIRE_XVFB();
  TempDir dir("view_play_shot");
  write_bytes(dir.file("s.txt"), "ui off\nplay\nwait 0\npause\nscreenshot " + dir.file("shot.png") + "\nquit\n");
  const RunResult r = run_view_within(60, {data_file("wasp.skel"), "--anim", data_file("wasp_walk.anim"), "--width",
                                           "320", "--height", "240", "--preview-scale", "4", "--script",
                                           dir.file("s.txt")},
                                      dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GT(mixed_blocks(read_image(dir.file("shot.png"))), 40) << "blocks with more than one colour";
  // So does --screenshot with --after 0 (the first full pass).
  const RunResult first = run_view_within(60, {data_file("wasp.skel"), "--width", "320", "--height", "240", "--no-ui",
                                               "--screenshot", dir.file("first.png"), "--after", "0"},
                                          dir);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_GT(mixed_blocks(read_image(dir.file("first.png"))), 40) << "blocks with more than one colour";
}

TEST(View, BadInputIsRefusedBeforeAWindowOpens) {
  TempDir dir("view_errors");
  write_bytes(dir.file("bad.txt"), "orbit 10 20\nzoom far\n");
  RunResult r = test_support::run_skelray({"view", data_file("test.skel"), "--script", dir.file("bad.txt")}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(dir.file("bad.txt") + ":2:6: error: expected a number"), std::string::npos) << r.err;
  write_bytes(dir.file("broken.skel"), "balljoint {\n  boxmin 1 2 x\n}\n");
  r = test_support::run_skelray({"view", dir.file("broken.skel")}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(dir.file("broken.skel") + ":2:"), std::string::npos) << r.err;
  r = test_support::run_skelray({"view", data_file("test.skel"), "--screenshot", dir.file("x.exr")}, dir);
  EXPECT_EQ(r.exit_code, 2);
  r = test_support::run_skelray({"view", data_file("test.skel"), "--view", "sideways"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--view expects front, back, left, right, top or three-quarter, found 'sideways'"),
            std::string::npos)
      << r.err;
  r = test_support::run_skelray({"view", data_file("test.skel"), "--material", "chrome"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("'chrome'"), std::string::npos);
  // No display at all: a clear message, no crash.
  r = test_support::run_program("env", {"-u", "DISPLAY", "-u", "WAYLAND_DISPLAY", SKELRAY_BINARY, "view",
                                        data_file("test.skel"), "--screenshot", dir.file("y.png")},
                                dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("cannot open a window"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("y.png")));
}

}  // namespace
