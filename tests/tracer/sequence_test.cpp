// Tests of image sequences: frame-number patterns, frame selection, the
// turntable camera and its fitted distance, keyframed camera paths, and the
// program's frame loop (skipping, --force, numbering, contact sheets,
// interruption, animation metadata, motion blur). Expected values come from
// geometry and hand calculation in this file, never from earlier output.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <embree3/rtcore.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <OpenImageIO/imageio.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "scene/camera.h"
#include "scene/embree_scene.h"
#include "skel/animation.h"
#include "skel/forward_kinematics.h"
#include "skel/skeleton.h"
#include "tests/test_support.h"
#include "tracer/sequence/camera_path.h"
#include "tracer/sequence/frame_pattern.h"
#include "tracer/sequence/sequence.h"

namespace {

namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;

const std::string kData = SKELRAY_DATA_DIR;
const std::string kTestSkel = kData + "/test.skel";
const std::string kWaspSkel = kData + "/wasp.skel";
const std::string kWaspAnim = kData + "/wasp_walk.anim";

struct TempDir : test_support::TempDir {
  TempDir() : test_support::TempDir("skelray_sequence_test_") {}
};

using test_support::file_bytes;
using test_support::read_image;
using test_support::write_bytes;

// ---- running the program ----------------------------------------------------

using test_support::quote;
using test_support::run_skelray;
using test_support::RunResult;

// Modification time of a file in nanoseconds (-1 if missing).
long long mtime_ns(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return -1;
  return (long long)st.st_mtim.tv_sec * 1000000000LL + st.st_mtim.tv_nsec;
}

std::set<std::string> names(const TempDir& d) { return d.entries(); }

// ---- 1. frame_path / has_frame_pattern ---------------------------------------

TEST(FramePattern, HashRunIsZeroPaddedToItsLength) {
  EXPECT_TRUE(tracer::has_frame_pattern("a.####.exr"));
  EXPECT_EQ(tracer::frame_path("a.####.exr", 7), "a.0007.exr");
  EXPECT_EQ(tracer::frame_path("a.####.exr", 1001), "a.1001.exr");
  EXPECT_EQ(tracer::frame_path("a.####.exr", 12345), "a.12345.exr");  // wider than the pattern: all digits kept
  EXPECT_EQ(tracer::frame_path("out/a.##.png", 3), "out/a.03.png");
}

TEST(FramePattern, SingleHashIsUnpadded) {
  EXPECT_TRUE(tracer::has_frame_pattern("a.#.png"));
  EXPECT_EQ(tracer::frame_path("a.#.png", 12), "a.12.png");
  EXPECT_EQ(tracer::frame_path("a.#.png", 0), "a.0.png");
}

TEST(FramePattern, PrintfPatterns) {
  EXPECT_TRUE(tracer::has_frame_pattern("x_%04d.tif"));
  EXPECT_EQ(tracer::frame_path("x_%04d.tif", 3), "x_0003.tif");
  EXPECT_TRUE(tracer::has_frame_pattern("f%d.png"));
  EXPECT_EQ(tracer::frame_path("f%d.png", 3), "f3.png");
  EXPECT_EQ(tracer::frame_path("f%d.png", 120), "f120.png");
  EXPECT_EQ(tracer::frame_path("dir/f.%06d.exr", 42), "dir/f.000042.exr");
}

TEST(FramePattern, NoPatternInsertsFrameBeforeExtension) {
  EXPECT_FALSE(tracer::has_frame_pattern("out.exr"));
  EXPECT_EQ(tracer::frame_path("out.exr", 7), "out.0007.exr");
  EXPECT_EQ(tracer::frame_path("renders/out.png", 7), "renders/out.0007.png");
  EXPECT_FALSE(tracer::has_frame_pattern("a%.png"));  // a lone '%' is no pattern
}

TEST(FramePattern, HashInFolderNameIsNotAPattern) {
  EXPECT_FALSE(tracer::has_frame_pattern("dir#1/a.png"));
  EXPECT_EQ(tracer::frame_path("dir#1/a.png", 7), "dir#1/a.0007.png");
  EXPECT_FALSE(tracer::has_frame_pattern("run%04d/a.png"));
  EXPECT_EQ(tracer::frame_path("run%04d/a.png", 7), "run%04d/a.0007.png");
  // A pattern in the file name still works under such a folder.
  EXPECT_TRUE(tracer::has_frame_pattern("dir#1/a.###.png"));
  EXPECT_EQ(tracer::frame_path("dir#1/a.###.png", 5), "dir#1/a.005.png");
}

// ---- 2. select_frames -----------------------------------------------------------

std::vector<int> numbers(const std::vector<tracer::FrameSpec>& f) {
  std::vector<int> n;
  for (const auto& s : f) n.push_back(s.number);
  return n;
}
std::vector<int> indices(const std::vector<tracer::FrameSpec>& f) {
  std::vector<int> n;
  for (const auto& s : f) n.push_back(s.index);
  return n;
}

TEST(SelectFrames, AllFramesFromZero) {
  std::vector<tracer::FrameSpec> f;
  EXPECT_EQ(tracer::select_frames(4, 0, 1, "", f), "");
  EXPECT_EQ(numbers(f), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(indices(f), (std::vector<int>{0, 1, 2, 3}));
}

TEST(SelectFrames, StartNumberShiftsNumbersNotIndices) {
  std::vector<tracer::FrameSpec> f;
  EXPECT_EQ(tracer::select_frames(3, 1001, 1, "", f), "");
  EXPECT_EQ(numbers(f), (std::vector<int>{1001, 1002, 1003}));
  EXPECT_EQ(indices(f), (std::vector<int>{0, 1, 2}));
}

TEST(SelectFrames, StepAndRangeCombine) {
  std::vector<tracer::FrameSpec> f;
  // 10 frames 1001..1010, every 2nd: 1001, 1003, 1005, 1007, 1009; of those in 1003-1006: 1003, 1005.
  EXPECT_EQ(tracer::select_frames(10, 1001, 2, "1003-1006", f), "");
  EXPECT_EQ(numbers(f), (std::vector<int>{1003, 1005}));
  EXPECT_EQ(indices(f), (std::vector<int>{2, 4}));

  EXPECT_EQ(tracer::select_frames(10, 0, 3, "", f), "");
  EXPECT_EQ(numbers(f), (std::vector<int>{0, 3, 6, 9}));

  EXPECT_EQ(tracer::select_frames(10, 0, 1, "4-4", f), "");
  EXPECT_EQ(numbers(f), (std::vector<int>{4}));

  // A range reaching past the sequence keeps what exists.
  EXPECT_EQ(tracer::select_frames(5, 0, 1, "3-100", f), "");
  EXPECT_EQ(numbers(f), (std::vector<int>{3, 4}));
}

TEST(SelectFrames, NegativeNumbersInRange) {
  std::vector<tracer::FrameSpec> f;
  EXPECT_EQ(tracer::select_frames(6, -3, 1, "-2-0", f), "");
  EXPECT_EQ(numbers(f), (std::vector<int>{-2, -1, 0}));
  EXPECT_EQ(indices(f), (std::vector<int>{1, 2, 3}));
}

TEST(SelectFrames, BadRangeTextIsAnError) {
  std::vector<tracer::FrameSpec> f;
  for (const std::string bad : {"abc", "5", "5-", "-5", "3-x", "6-2", "1-2-3", "1..3"}) {
    const std::string err = tracer::select_frames(10, 0, 1, bad, f);
    EXPECT_FALSE(err.empty()) << "range '" << bad << "' accepted";
    EXPECT_NE(err.find(bad), std::string::npos) << err;  // names what was wrong
    EXPECT_TRUE(f.empty()) << bad;
  }
}

TEST(SelectFrames, EmptySelectionIsAnError) {
  std::vector<tracer::FrameSpec> f;
  EXPECT_FALSE(tracer::select_frames(4, 0, 1, "10-20", f).empty());
  EXPECT_TRUE(f.empty());
  // Step 2 from 1001 gives 1001, 1003: nothing in 1002-1002.
  EXPECT_FALSE(tracer::select_frames(4, 1001, 2, "1002-1002", f).empty());
  EXPECT_TRUE(f.empty());
  EXPECT_FALSE(tracer::select_frames(4, 0, 0, "", f).empty());  // step 0
}

TEST(ParseTimeRange, AcceptsSignedNumbersRejectsReversed) {
  double a = 99, b = 99;
  EXPECT_TRUE(tracer::parse_time_range("0-1", a, b));
  EXPECT_DOUBLE_EQ(a, 0);
  EXPECT_DOUBLE_EQ(b, 1);
  EXPECT_TRUE(tracer::parse_time_range("-1--0.5", a, b));
  EXPECT_DOUBLE_EQ(a, -1);
  EXPECT_DOUBLE_EQ(b, -0.5);
  EXPECT_TRUE(tracer::parse_time_range("0.25-0.25", a, b));
  EXPECT_FALSE(tracer::parse_time_range("2-1", a, b));
  EXPECT_FALSE(tracer::parse_time_range("1", a, b));
  EXPECT_FALSE(tracer::parse_time_range("a-b", a, b));
  EXPECT_FALSE(tracer::parse_time_range("", a, b));
}

// ---- 3. turntable cameras --------------------------------------------------------

TEST(Turntable, CamerasOnTheElevatedCircleLookingAtCentre) {
  const glm::dvec3 centre(0.3, 0.7, -1.2);
  for (int n : {1, 4, 7, 24}) {
    tracer::Turntable t;
    t.frames = n;
    t.elevation_deg = 20;
    t.distance = 3.5;
    t.start_angle_deg = 0;
    const double el = t.elevation_deg * kPi / 180;
    const double ring = t.distance * std::cos(el), height = centre.y + t.distance * std::sin(el);
    for (int i = 0; i <= n; ++i) {
      const scene::Camera c = tracer::turntable_camera(t, centre, i, 40.0);
      const glm::dvec3 d = c.position - centre;
      EXPECT_NEAR(std::hypot(d.x, d.z), ring, 1e-9) << "N " << n << " frame " << i;
      EXPECT_NEAR(c.position.y, height, 1e-9) << "N " << n << " frame " << i;
      EXPECT_NEAR(glm::length(d), t.distance, 1e-9);
      EXPECT_NEAR(glm::length(c.look_at - centre), 0, 1e-12);
      EXPECT_EQ(c.up, glm::dvec3(0, 1, 0));
      EXPECT_DOUBLE_EQ(c.fov_y_deg, 40.0);
      // Azimuth from +z toward +x: frame i at 360·i/N.
      const double az = std::atan2(d.x, d.z) * 180 / kPi;
      double diff = std::fmod(az - 360.0 * i / n, 360.0);
      if (diff > 180) diff -= 360;
      if (diff < -180) diff += 360;
      EXPECT_NEAR(diff, 0, 1e-7) << "N " << n << " frame " << i << " azimuth " << az;
    }
    // Frame N is frame 0 again (a seamless loop).
    const scene::Camera c0 = tracer::turntable_camera(t, centre, 0, 40.0);
    const scene::Camera cn = tracer::turntable_camera(t, centre, n, 40.0);
    EXPECT_NEAR(glm::length(c0.position - cn.position), 0, 1e-9) << "N " << n;
  }
}

TEST(Turntable, FrameZeroIsTheFrontAndStepIsUniform) {
  const glm::dvec3 centre(0, 1, 0);
  tracer::Turntable t;
  t.frames = 8;
  t.elevation_deg = 0;
  t.distance = 2;
  const scene::Camera c0 = tracer::turntable_camera(t, centre, 0, 35);
  // Azimuth 0 is the front: on +z, looking down -z.
  EXPECT_NEAR(glm::length(c0.position - glm::dvec3(0, 1, 2)), 0, 1e-12);
  // Consecutive cameras: chord 2·r·sin(step/2) with step 45°.
  const double chord = 2 * 2 * std::sin(22.5 * kPi / 180);
  for (int i = 0; i < 8; ++i) {
    const scene::Camera a = tracer::turntable_camera(t, centre, i, 35);
    const scene::Camera b = tracer::turntable_camera(t, centre, i + 1, 35);
    EXPECT_NEAR(glm::length(a.position - b.position), chord, 1e-9) << i;
  }
  // Quarter turn: frame 2 at azimuth 90, on +x.
  EXPECT_NEAR(glm::length(tracer::turntable_camera(t, centre, 2, 35).position - glm::dvec3(2, 1, 0)), 0, 1e-9);

  // Start angle and a partial sweep: frame i at start + degrees·i/N.
  t.start_angle_deg = 90;
  t.degrees = 180;
  t.frames = 4;
  EXPECT_NEAR(glm::length(tracer::turntable_camera(t, centre, 0, 35).position - glm::dvec3(2, 1, 0)), 0, 1e-9);
  // Frame 2 at 90 + 180·2/4 = 180: behind, on -z; frame 4 (= N) at 270, on -x.
  EXPECT_NEAR(glm::length(tracer::turntable_camera(t, centre, 2, 35).position - glm::dvec3(0, 1, -2)), 0, 1e-9);
  EXPECT_NEAR(glm::length(tracer::turntable_camera(t, centre, 4, 35).position - glm::dvec3(-2, 1, 0)), 0, 1e-9);
}

// Largest |NDC| coordinate of `points` seen by `c` on a width×height film; +inf if one is behind.
double max_ndc(const scene::Camera& c, const std::vector<glm::dvec3>& points, int width, int height) {
  const glm::dvec3 fwd = glm::normalize(c.look_at - c.position);
  const glm::dvec3 right = glm::normalize(glm::cross(fwd, c.up));
  const glm::dvec3 up = glm::cross(right, fwd);
  const double ty = std::tan(c.fov_y_deg * kPi / 360), tx = ty * width / height;
  double m = 0;
  for (const glm::dvec3& p : points) {
    const glm::dvec3 d = p - c.position;
    const double z = glm::dot(d, fwd);
    if (z <= 0) return std::numeric_limits<double>::infinity();
    m = std::max({m, std::abs(glm::dot(d, right)) / (z * tx), std::abs(glm::dot(d, up)) / (z * ty)});
  }
  return m;
}

TEST(Turntable, FittedDistanceKeepsEveryCornerInFrameAtEveryAngle) {
  std::optional<skel::Skeleton> s = test_support::load_sample("test.skel");
  ASSERT_TRUE(s);
  const std::vector<glm::dvec3> corners = skel::all_box_corners(*s, skel::world_from_joints(*s, skel::rest_pose(*s)));
  skel::Bounds b;
  for (const auto& c : corners) b.extend(c);
  const glm::dvec3 centre = b.center();
  for (const auto& [w, h, el] : std::vector<std::tuple<int, int, double>>{{120, 90, 15}, {64, 96, 35}, {160, 48, -10}}) {
    tracer::Turntable t;
    t.frames = 24;
    t.elevation_deg = el;
    const double fov = 35;
    const double d = tracer::fit_turntable_distance(t, centre, corners, w, h, fov);
    ASSERT_GT(d, 0);
    tracer::Turntable probe = t;
    probe.frames = 36;  // every 10 degrees
    probe.distance = d;
    double worst = 0;
    for (int k = 0; k < 36; ++k) {
      const double m = max_ndc(tracer::turntable_camera(probe, centre, k, fov), corners, w, h);
      EXPECT_LE(m, 1.0) << w << "x" << h << " elevation " << el << " angle " << 10 * k;
      worst = std::max(worst, m);
    }
    // Fitted, not merely far away: the skeleton fills a good part of the frame at its widest.
    EXPECT_GT(worst, 0.75) << w << "x" << h << " elevation " << el << " distance " << d;
  }
}

// ---- 4. camera paths ----------------------------------------------------------------

tracer::CameraKey key(double frame, glm::dvec3 pos, glm::dvec3 look, double fov = 35, glm::dvec3 up = {0, 1, 0}) {
  tracer::CameraKey k;
  k.frame = frame;
  k.camera.position = pos;
  k.camera.look_at = look;
  k.camera.up = up;
  k.camera.fov_y_deg = fov;
  return k;
}

TEST(CameraPath, PassesThroughEveryKeyAtItsFrame) {
  tracer::CameraPath p;
  p.keys = {key(0, {0, 1, 5}, {0, 0, 0}, 30), key(7, {3, 2, 4}, {0.5, 0, 0}, 40),
            key(20, {5, -1, 0}, {1, 1, 0}, 50, {0, 0.8, 0.6}), key(26, {2, 3, -4}, {0, 0, 1}, 45)};
  for (const tracer::CameraKey& k : p.keys) {
    const scene::Camera c = tracer::camera_at(p, k.frame);
    EXPECT_NEAR(glm::length(c.position - k.camera.position), 0, 1e-12) << "frame " << k.frame;
    EXPECT_NEAR(glm::length(c.look_at - k.camera.look_at), 0, 1e-12) << "frame " << k.frame;
    EXPECT_NEAR(glm::length(c.up - k.camera.up), 0, 1e-12) << "frame " << k.frame;
    EXPECT_NEAR(c.fov_y_deg, k.camera.fov_y_deg, 1e-12) << "frame " << k.frame;
  }
}

TEST(CameraPath, ReproducesLinearMotionUniformAndNonUniformKeys) {
  const glm::dvec3 p0(1, 2, 3), v(0.5, -0.25, 0.1), l0(0, 0, 0), lv(-0.1, 0.05, 0.2);
  for (const std::vector<double>& frames : {std::vector<double>{0, 10, 20, 30}, std::vector<double>{0, 4, 15, 30, 31}}) {
    tracer::CameraPath p;
    for (double f : frames) p.keys.push_back(key(f, p0 + v * f, l0 + lv * f));
    for (double f = 0; f <= frames.back(); f += 0.7) {
      const scene::Camera c = tracer::camera_at(p, f);
      EXPECT_NEAR(glm::length(c.position - (p0 + v * f)), 0, 1e-9) << "frame " << f << " keys " << frames.size();
      EXPECT_NEAR(glm::length(c.look_at - (l0 + lv * f)), 0, 1e-9) << "frame " << f;
      // Collinear too: the position lies on the line through p0 along v.
      const glm::dvec3 off = c.position - p0;
      EXPECT_NEAR(glm::length(glm::cross(off, glm::normalize(v))), 0, 1e-9) << "frame " << f;
    }
  }
}

TEST(CameraPath, CurvedSegmentMatchesHandHermite) {
  // Keys P0 = (0,0,0) at 0, P1 = (10,0,0) at 10, P2 = (10,10,0) at 20.
  // Tangents per frame: m0 = (P1-P0)/10 = (1,0,0) (one-sided), m1 = (P2-P0)/20 = (0.5,0.5,0).
  // Mid segment 0 (t = 0.5, span 10): 0.5·P0 + 0.125·10·m0 + 0.5·P1 − 0.125·10·m1 = (5.625, −0.625, 0).
  tracer::CameraPath p;
  p.keys = {key(0, {0, 0, 0}, {0, 0, -1}), key(10, {10, 0, 0}, {0, 0, -1}), key(20, {10, 10, 0}, {0, 0, -1})};
  const scene::Camera c = tracer::camera_at(p, 5);
  EXPECT_NEAR(c.position.x, 5.625, 1e-12);
  EXPECT_NEAR(c.position.y, -0.625, 1e-12);
  EXPECT_NEAR(c.position.z, 0, 1e-12);
  // Mid segment 1: 0.5·P1 + 1.25·m1 + 0.5·P2 − 1.25·m2, m2 = (P2-P1)/10 = (0,1,0): (10.625, 5.625 − 1.25 + ... )
  // = (5 + 0.625 + 5 − 0, 0 + 0.625 + 5 − 1.25, 0) = (10.625, 4.375, 0).
  const scene::Camera d = tracer::camera_at(p, 15);
  EXPECT_NEAR(d.position.x, 10.625, 1e-12);
  EXPECT_NEAR(d.position.y, 4.375, 1e-12);
}

TEST(CameraPath, HeldBeforeFirstAndAfterLastKey) {
  tracer::CameraPath p;
  p.keys = {key(5, {0, 1, 5}, {0, 0, 0}, 30), key(15, {4, 1, 2}, {1, 0, 0}, 60, {0.6, 0.8, 0})};
  for (double f : {-100.0, 0.0, 4.999}) {
    const scene::Camera c = tracer::camera_at(p, f);
    EXPECT_EQ(c.position, p.keys[0].camera.position) << f;
    EXPECT_EQ(c.look_at, p.keys[0].camera.look_at) << f;
    EXPECT_EQ(c.fov_y_deg, 30) << f;
  }
  for (double f : {15.001, 20.0, 1e6}) {
    const scene::Camera c = tracer::camera_at(p, f);
    EXPECT_EQ(c.position, p.keys[1].camera.position) << f;
    EXPECT_EQ(c.look_at, p.keys[1].camera.look_at) << f;
    EXPECT_EQ(c.up, p.keys[1].camera.up) << f;
    EXPECT_EQ(c.fov_y_deg, 60) << f;
  }
}

TEST(CameraPath, FovAndUpInterpolateLinearly) {
  tracer::CameraPath p;
  p.keys = {key(0, {0, 0, 5}, {0, 0, 0}, 30, {0, 1, 0}), key(10, {1, 0, 5}, {0, 0, 0}, 60, {1, 0, 0}),
            key(30, {2, 0, 5}, {0, 0, 0}, 20, {1, 0, 0})};
  EXPECT_NEAR(tracer::camera_at(p, 2.5).fov_y_deg, 37.5, 1e-12);
  EXPECT_NEAR(tracer::camera_at(p, 5).fov_y_deg, 45, 1e-12);
  EXPECT_NEAR(tracer::camera_at(p, 20).fov_y_deg, 40, 1e-12);
  EXPECT_NEAR(tracer::camera_at(p, 25).fov_y_deg, 30, 1e-12);
  const glm::dvec3 up = tracer::camera_at(p, 2.5).up;
  EXPECT_NEAR(up.x, 0.25, 1e-12);
  EXPECT_NEAR(up.y, 0.75, 1e-12);
}

// Writes `text` as a camera path file and loads it.
std::optional<tracer::CameraPath> load_path_text(const TempDir& dir, const std::string& text, double fps,
                                                 skel::Diagnostics& diag) {
  static int n = 0;
  const std::string path = dir.file("path" + std::to_string(n++) + ".json");
  write_bytes(path, text);
  return tracer::load_camera_path(path, fps, diag);
}

TEST(CameraPathFile, ReadsKeysAndOptionalFields) {
  TempDir dir;
  skel::Diagnostics diag;
  auto p = load_path_text(dir,
                          R"({"keys": [
  {"frame": 0, "position": [0, 1, 5], "look_at": [0, 0, 0]},
  {"frame": 12, "position": [5, 1, 0], "look_at": [0, 0.5, 0], "up": [0, 0, 1], "fov": 50}
]})",
                          24, diag);
  ASSERT_TRUE(p) << test_support::all_messages(diag);
  ASSERT_EQ(p->keys.size(), 2u);
  EXPECT_EQ(p->keys[1].frame, 12);
  EXPECT_EQ(p->keys[1].camera.position, glm::dvec3(5, 1, 0));
  EXPECT_EQ(p->keys[1].camera.look_at, glm::dvec3(0, 0.5, 0));
  EXPECT_EQ(p->keys[1].camera.up, glm::dvec3(0, 0, 1));
  EXPECT_EQ(p->keys[1].camera.fov_y_deg, 50);
  EXPECT_EQ(p->keys[0].camera.up, glm::dvec3(0, 1, 0));  // defaults
  EXPECT_EQ(p->keys[0].camera.fov_y_deg, scene::Camera{}.fov_y_deg);

  // The bare array form.
  auto q = load_path_text(dir, R"([{"frame": 3, "position": [1, 2, 3], "look_at": [0, 0, 0]}])", 24, diag);
  ASSERT_TRUE(q) << test_support::all_messages(diag);
  EXPECT_EQ(q->keys.size(), 1u);
}

TEST(CameraPathFile, TimeKeysConvertWithFps) {
  TempDir dir;
  skel::Diagnostics diag;
  auto p = load_path_text(dir,
                          R"({"keys": [
  {"time": 0.5, "position": [0, 1, 5], "look_at": [0, 0, 0]},
  {"time": 1.25, "position": [5, 1, 0], "look_at": [0, 0, 0]},
  {"frame": 40, "position": [5, 1, 1], "look_at": [0, 0, 0]}
]})",
                          24, diag);
  ASSERT_TRUE(p) << test_support::all_messages(diag);
  ASSERT_EQ(p->keys.size(), 3u);
  EXPECT_DOUBLE_EQ(p->keys[0].frame, 12);
  EXPECT_DOUBLE_EQ(p->keys[1].frame, 30);
  EXPECT_DOUBLE_EQ(p->keys[2].frame, 40);

  auto q = load_path_text(dir, R"([{"time": 0.3, "position": [1, 2, 3], "look_at": [0, 0, 0]}])", 10, diag);
  ASSERT_TRUE(q);
  EXPECT_NEAR(q->keys[0].frame, 3, 1e-12);
}

TEST(CameraPathFile, MalformedJsonErrorPointsAtLineAndColumn) {
  TempDir dir;
  skel::Diagnostics diag;
  // Line 3 misses a comma between 0 and 5: the unexpected '5' is at column 35.
  const std::string line3 = R"(  {"frame": 10, "position": [1, 0 5], "look_at": [0, 0, 0]})";
  ASSERT_EQ(line3.find('5') + 1, 35u);
  auto p = load_path_text(dir,
                          "{\"keys\": [\n"
                          "  {\"frame\": 0, \"position\": [0, 0, 5], \"look_at\": [0, 0, 0]},\n" +
                              line3 + "\n]}\n",
                          24, diag);
  EXPECT_FALSE(p);
  ASSERT_EQ(diag.errors.size(), 1u);
  EXPECT_EQ(diag.errors[0].loc.line, 3) << skel::format_diagnostic(diag.errors[0]);
  EXPECT_EQ(diag.errors[0].loc.column, 35) << skel::format_diagnostic(diag.errors[0]);
  EXPECT_NE(skel::format_diagnostic(diag.errors[0]).find(":3:35:"), std::string::npos)
      << skel::format_diagnostic(diag.errors[0]);
}

TEST(CameraPathFile, MissingPositionIsAnError) {
  TempDir dir;
  skel::Diagnostics diag;
  auto p = load_path_text(dir,
                          R"([{"frame": 0, "position": [0, 1, 5], "look_at": [0, 0, 0]},
    {"frame": 5, "look_at": [0, 0, 0]}])",
                          24, diag);
  EXPECT_FALSE(p);
  ASSERT_FALSE(diag.errors.empty());
  EXPECT_NE(diag.errors[0].message.find("position"), std::string::npos) << diag.errors[0].message;
  EXPECT_NE(diag.errors[0].message.find("key 1"), std::string::npos) << diag.errors[0].message;
}

TEST(CameraPathFile, NonIncreasingFramesAreAnError) {
  TempDir dir;
  for (const std::string second : {"5", "3"}) {
    skel::Diagnostics diag;
    auto p = load_path_text(dir,
                            R"([{"frame": 5, "position": [0, 1, 5], "look_at": [0, 0, 0]},
      {"frame": )" + second + R"(, "position": [1, 1, 5], "look_at": [0, 0, 0]}])",
                            24, diag);
    EXPECT_FALSE(p) << second;
    ASSERT_FALSE(diag.errors.empty()) << second;
    EXPECT_NE(diag.errors[0].message.find("increasing"), std::string::npos) << diag.errors[0].message;
  }
}

TEST(CameraPathFile, OtherBadFieldsAreErrors) {
  TempDir dir;
  for (const std::string bad :
       {R"([])", R"({"keys": 3})", R"([{"position": [0,0,5], "look_at": [0,0,0]}])",
        R"([{"frame": 0, "position": [0,0], "look_at": [0,0,0]}])",
        R"([{"frame": 0, "position": [0,0,5], "look_at": [0,0,0], "fov": 200}])",
        R"([{"frame": 0, "position": [0,0,5], "look_at": [0,0,0], "up": "y"}])"}) {
    skel::Diagnostics diag;
    EXPECT_FALSE(load_path_text(dir, bad, 24, diag)) << bad;
    EXPECT_FALSE(diag.errors.empty()) << bad;
  }
}

// Writes `text` as DIR/p.json and loads it; `path` is set to the file's name
// (the name the diagnostics carry).
std::optional<tracer::CameraPath> load_text_at(const TempDir& dir, const std::string& text, double fps,
                                               skel::Diagnostics& diag, std::string& path) {
  static int n = 0;
  path = dir.file("p" + std::to_string(n++) + ".json");
  write_bytes(path, text);
  return tracer::load_camera_path(path, fps, diag);
}

// A number beyond a double (1e400) is a located error (the JSON library's
// own exception escaped before: its text and exit 1).
TEST(CameraPathFile, ANumberBeyondADoubleIsALocatedError) {
  const std::string line2 = R"(  {"frame": 1e400, "position": [1, 0, 5], "look_at": [0, 0, 0]}]})";
  ASSERT_EQ(line2.find("1e400") + 1, 13u);
  TempDir dir;
  skel::Diagnostics diag;
  std::string path;
  const auto p = load_text_at(
      dir, "{\"keys\": [{\"frame\": 0, \"position\": [0, 0, 5], \"look_at\": [0, 0, 0]},\n" + line2 + "\n", 24, diag,
      path);
  EXPECT_TRUE(test_support::single_error_at(p.has_value(), diag, path, 2, 13, {"1e400"}));
}

// Key frames must be finite and within +-1e6 (a sequence has at most 10^6
// frames): 1e300 is refused where it is written, as is a time that makes
// such a frame at the given fps.
TEST(CameraPathFile, FramesBeyondTheBoundAreLocatedErrors) {
  const std::string first = R"([{"frame": 0, "position": [0, 0, 5], "look_at": [0, 0, 0]},)";
  struct Case {
    std::string member;  // the second key's frame or time
    double fps;
    const char* part;
  };
  const Case cases[] = {
      {R"("frame": 1e300)", 24, "1e+300"},
      {R"("frame": -1000001)", 24, "-1000001"},
      {R"("time": 1e308)", 24, "frame inf"},       // 2.4e309: beyond a double
      {R"("time": 50000)", 24, "frame 1200000"},   // 50000 s at 24 fps
  };
  TempDir dir;
  std::string path;
  for (const Case& c : cases) {
    // Line 2 is `  {` then the member: its value starts after `"frame": ` or `"time": `.
    const std::string line2 = "  {" + c.member + R"(, "position": [1, 0, 5], "look_at": [0, 0, 0]}])";
    const int column = int(c.member.find(": ")) + 2 + 4;
    skel::Diagnostics diag;
    const auto p = load_text_at(dir, first + "\n" + line2, c.fps, diag, path);
    EXPECT_TRUE(test_support::single_error_at(p.has_value(), diag, path, 2, column, {"from -1000000 to 1000000", c.part}))
        << c.member;
  }
  // At the bound itself: accepted.
  skel::Diagnostics diag;
  const auto ok =
      load_text_at(dir, first + R"({"frame": 1e6, "position": [1, 0, 5], "look_at": [0, 0, 0]}])", 24, diag, path);
  ASSERT_TRUE(ok) << test_support::all_messages(diag);
  EXPECT_EQ(ok->keys.back().frame, 1e6);
}

// Errors about a key point at what is wrong, not at 1:1.
TEST(CameraPathFile, KeyErrorsPointAtTheValue) {
  struct Case {
    std::string text;
    int line, column;
    const char* part;
  };
  const Case cases[] = {
      // A key without "position": at its opening brace (line 2, column 3).
      {"[{\"frame\": 0, \"position\": [0, 0, 5], \"look_at\": [0, 0, 0]},\n  {\"frame\": 5, \"look_at\": [0, 0, 0]}]",
       2, 3, "camera key 1: expected \"position\" and \"look_at\""},
      // Two numbers for a position: at its '[' (column 28 of line 2).
      {"[\n  {\"frame\": 0, \"position\": [0, 0], \"look_at\": [0, 0, 0]}]", 2, 28, "found 2 numbers"},
      // A frame out of order: at that frame's value.
      {"[{\"frame\": 5, \"position\": [0, 0, 5], \"look_at\": [0, 0, 0]},\n"
       "{\"frame\": 3, \"position\": [0, 0, 5], \"look_at\": [0, 0, 0]}]",
       2, 11, "increasing order, found 3 after 5"},
      // A fov out of range, at its value; a string where a number goes.
      {"[{\"frame\": 0, \"position\": [0, 0, 5], \"look_at\": [0, 0, 0], \"fov\": 200}]", 1, 67, "fov"},
      {"[{\"frame\": \"0\", \"position\": [0, 0, 5], \"look_at\": [0, 0, 0]}]", 1, 12, "found a string"},
      // Something other than an object in the keys array.
      {"{\"keys\": [3]}", 1, 11, "camera key 0: expected an object"},
      {"{\"keys\": []}", 1, 10, "non-empty"},
  };
  TempDir dir;
  for (const Case& c : cases) {
    skel::Diagnostics diag;
    std::string path;
    const bool parsed = load_text_at(dir, c.text, 24, diag, path).has_value();
    EXPECT_TRUE(test_support::single_error_at(parsed, diag, path, c.line, c.column, {c.part})) << c.text;
  }
}

// Members the format does not know are skipped unread, however they nest.
TEST(CameraPathFile, UnknownMembersAreSkipped) {
  TempDir dir;
  skel::Diagnostics diag;
  std::string path;
  const auto p = load_text_at(dir,
                              R"({"comment": {"keys": [1, 2]}, "keys": [{"frame": 2, "note": [[{"frame": "x"}]],
          "position": [1, 2, 3], "look_at": [0, 0, 0], "up": [0, 0, 1]}], "after": null})",
                              24, diag, path);
  ASSERT_TRUE(p) << test_support::all_messages(diag);
  ASSERT_EQ(p->keys.size(), 1u);
  EXPECT_EQ(p->keys[0].frame, 2);
  EXPECT_EQ(p->keys[0].camera.position, glm::dvec3(1, 2, 3));
  EXPECT_EQ(p->keys[0].camera.up, glm::dvec3(0, 0, 1));
}

// A camera path is refused unread when its parse could need more than
// --max-memory (kCameraPathBytesPerByte, 6, per byte): a 600 KB file under
// --max-memory 1M (room for 170 KiB), exit 2, nothing written.
TEST(CameraPathFile, MaxMemoryRefusesATooLargeFile) {
  TempDir dir, logs;
  const std::string path = dir.file("big.json");
  write_bytes(path, R"({"padding": ")" + std::string(600000, 'x') +
                        R"(", "keys": [{"frame": 0, "position": [0, 1, 5], "look_at": [0, 0, 0]}]})");
  const RunResult r = run_skelray({"render", test_support::data_file("test.skel"), "--camera-path", path, "--max-memory",
                                   "1M", "--width", "16", "--height", "9", "--spp", "1", "-o", dir.file("f.####.png")},
                                  logs);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(path + ": error:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--max-memory"), std::string::npos) << r.err;
  EXPECT_EQ(names(dir), std::set<std::string>{"big.json"});
}

// ---- 5. the program: turntable sequences --------------------------------------------

const std::vector<std::string> kSmall = {"--width", "64", "--height", "48", "--spp", "2"};

std::vector<std::string> turntable_args(const std::string& out, std::vector<std::string> extra) {
  std::vector<std::string> a = {"render", kTestSkel, "--turntable", "4", "-o", out};
  a.insert(a.end(), kSmall.begin(), kSmall.end());
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

TEST(ProgramTurntable, WritesSkipsResumesAndForces) {
  TempDir dir, logs;
  const std::string pattern = dir.file("t.####.png");
  const std::vector<std::string> all = {"t.0000.png", "t.0001.png", "t.0002.png", "t.0003.png"};

  RunResult r = run_skelray(turntable_args(pattern, {"-q"}), logs);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(names(dir), std::set<std::string>(all.begin(), all.end()));
  std::map<std::string, std::string> bytes;
  std::map<std::string, long long> mtimes;
  for (const std::string& n : all) {
    bytes[n] = file_bytes(dir.file(n));
    mtimes[n] = mtime_ns(dir.file(n));
    const test_support::Image im = read_image(dir.file(n));
    ASSERT_TRUE(im.ok) << n;
    EXPECT_EQ(im.width, 64);
    EXPECT_EQ(im.height, 48);
  }
  // The orbit turns: the frames differ.
  EXPECT_NE(bytes["t.0000.png"], bytes["t.0001.png"]);

  // Rerun without --force: everything skipped, nothing touched.
  r = run_skelray(turntable_args(pattern, {}), logs);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("skipped"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("0 frames rendered, 4 skipped"), std::string::npos) << r.err;
  EXPECT_EQ(names(dir), std::set<std::string>(all.begin(), all.end()));
  for (const std::string& n : all) {
    EXPECT_EQ(file_bytes(dir.file(n)), bytes[n]) << n;
    EXPECT_EQ(mtime_ns(dir.file(n)), mtimes[n]) << n;
  }

  // Delete one: only it is rendered again.
  fs::remove(dir.file("t.0002.png"));
  r = run_skelray(turntable_args(pattern, {}), logs);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("1 frames rendered, 3 skipped"), std::string::npos) << r.err;
  EXPECT_EQ(names(dir), std::set<std::string>(all.begin(), all.end()));
  for (const std::string& n : all) {
    if (n == "t.0002.png") {
      EXPECT_NE(mtime_ns(dir.file(n)), mtimes[n]);
      EXPECT_TRUE(read_image(dir.file(n)).ok);
    } else {
      EXPECT_EQ(mtime_ns(dir.file(n)), mtimes[n]) << n;
      EXPECT_EQ(file_bytes(dir.file(n)), bytes[n]) << n;
    }
  }
  const long long mtime2 = mtime_ns(dir.file("t.0002.png"));

  // --force re-renders all.
  r = run_skelray(turntable_args(pattern, {"--force", "-q"}), logs);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(names(dir), std::set<std::string>(all.begin(), all.end()));
  for (const std::string& n : all) {
    EXPECT_GT(mtime_ns(dir.file(n)), n == "t.0002.png" ? mtime2 : mtimes[n]) << n;
    EXPECT_TRUE(read_image(dir.file(n)).ok) << n;
  }
}

TEST(ProgramTurntable, StartFrameNumbersAndContactSheet) {
  TempDir dir, logs;
  const RunResult r = run_skelray(
      turntable_args(dir.file("t.####.png"), {"-q", "--start-frame", "1001", "--contact-sheet", dir.file("s.png")}),
      logs);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(names(dir), (std::set<std::string>{"t.1001.png", "t.1002.png", "t.1003.png", "t.1004.png", "s.png"}));
  // 4 frames: a 2x2 grid of 240-wide thumbnails, 240·48/64 = 180 high.
  const test_support::Image sheet = read_image(dir.file("s.png"));
  ASSERT_TRUE(sheet.ok);
  EXPECT_EQ(sheet.width, 2 * 240);
  EXPECT_EQ(sheet.height, 2 * 180);
  // Every cell holds a picture (not the black fill).
  for (int cell = 0; cell < 4; ++cell) {
    const int x0 = (cell % 2) * 240, y0 = (cell / 2) * 180;
    double sum = 0;
    for (int y = y0; y < y0 + 180; y += 4)
      for (int x = x0; x < x0 + 240; x += 4) sum += sheet.at(x, y, 0) + sheet.at(x, y, 1) + sheet.at(x, y, 2);
    EXPECT_GT(sum, 1.0) << "cell " << cell;
  }
}

TEST(ProgramTurntable, FramesRangeRendersOnlyThose) {
  TempDir dir, logs, ref;
  RunResult r =
      run_skelray(turntable_args(dir.file("t.####.png"), {"-q", "--start-frame", "1001", "--frames", "1002-1003"}), logs);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(names(dir), (std::set<std::string>{"t.1002.png", "t.1003.png"}));
  // They are the sequence's 2nd and 3rd views: the same as frames 1 and 2 of the whole sequence.
  r = run_skelray(turntable_args(ref.file("t.####.png"), {"-q"}), logs);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (int i : {1, 2}) {
    const test_support::Image a = read_image(dir.file("t.100" + std::to_string(i + 1) + ".png"));
    const test_support::Image b = read_image(ref.file("t.000" + std::to_string(i) + ".png"));
    ASSERT_TRUE(a.ok && b.ok);
    ASSERT_EQ(a.pixels.size(), b.pixels.size());
    double diff = 0;
    for (size_t k = 0; k < a.pixels.size(); ++k) diff += std::abs(a.pixels[k] - b.pixels[k]);
    EXPECT_LT(diff / a.pixels.size(), 0.01) << "frame index " << i;
  }
  // A range outside the sequence is a usage error.
  r = run_skelray(turntable_args(dir.file("u.####.png"), {"-q", "--frames", "50-60"}), logs);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = run_skelray(turntable_args(dir.file("u.####.png"), {"-q", "--frames", "x"}), logs);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(names(dir), (std::set<std::string>{"t.1002.png", "t.1003.png"}));
}

// ---- 6. the program: interruption ------------------------------------------------------

TEST(ProgramInterrupt, SigintLeavesOnlyWholeFramesAndExits130) {
  TempDir dir, logs;
  std::vector<std::string> args = {SKELRAY_BINARY, "render", kTestSkel, "--turntable", "400", "-o",
                                   dir.file("f.####.png"), "--width", "320", "--height", "240", "--spp", "16", "-q"};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string err_log = logs.file("interrupt.err");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int fd = ::open(err_log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 2);
      ::dup2(fd, 1);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  auto whole_frames = [&] {
    std::vector<std::string> f;
    for (const std::string& n : dir.entries())
      if (!n.empty() && n[0] != '.') f.push_back(n);
    return f;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (whole_frames().empty() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const size_t before = whole_frames().size();
  ASSERT_GE(before, 1u) << "no frame appeared in 30 s";
  ::kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  EXPECT_EQ(WEXITSTATUS(status), 130) << file_bytes(err_log);
  const std::vector<std::string> frames = whole_frames();
  EXPECT_LT(frames.size(), 400u) << "the sequence finished before the interrupt";
  EXPECT_GE(frames.size(), before);
  for (const std::string& n : dir.entries()) EXPECT_NE(n[0], '.') << "temporary file left: " << n;
  // Frames are consecutive from 0, each a whole readable image.
  for (size_t i = 0; i < frames.size(); ++i) {
    char expect[32];
    std::snprintf(expect, sizeof expect, "f.%04zu.png", i);
    EXPECT_EQ(std::count(frames.begin(), frames.end(), std::string(expect)), 1) << expect;
    const test_support::Image im = read_image(dir.file(frames[i]));
    EXPECT_TRUE(im.ok) << frames[i];
    EXPECT_EQ(im.width, 320) << frames[i];
    EXPECT_EQ(im.height, 240) << frames[i];
  }
}

// ---- 7. the program: animation ------------------------------------------------------------

TEST(ProgramAnimation, ExrFramesCarryFrameAndTime) {
  TempDir dir, logs;
  std::vector<std::string> a = {"render", kWaspSkel, "--anim", kWaspAnim, "--fps", "4", "--time-range", "0.5-1.5",
                                "--start-frame", "10", "--aov", "none", "-q", "-o", dir.file("w.####.exr")};
  a.insert(a.end(), kSmall.begin(), kSmall.end());
  const RunResult r = run_skelray(a, logs);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // (1.5 − 0.5)·4 + 1 = 5 frames, numbered 10..14.
  EXPECT_EQ(names(dir), (std::set<std::string>{"w.0010.exr", "w.0011.exr", "w.0012.exr", "w.0013.exr", "w.0014.exr"}));
  for (int i = 0; i < 5; ++i) {
    const std::string path = dir.file("w.00" + std::to_string(10 + i) + ".exr");
    auto in = OIIO::ImageInput::open(path);
    ASSERT_TRUE(in) << path;
    const OIIO::ImageSpec& spec = in->spec();
    EXPECT_FLOAT_EQ(spec.get_float_attribute("skelray/frame", -1), float(10 + i)) << path;
    EXPECT_FLOAT_EQ(spec.get_float_attribute("skelray/time", -1), float(0.5 + i / 4.0)) << path;
    EXPECT_FLOAT_EQ(spec.get_float_attribute("framesPerSecond", -1), 4.0f) << path;
    in->close();
  }
}

TEST(ProgramAnimation, AnimationFramesFromZeroWithDefaultNumbers) {
  TempDir dir, logs;
  std::vector<std::string> a = {"render", kWaspSkel, "--anim", kWaspAnim, "--fps", "4", "--time-range", "0-1",
                                "--aov", "none", "-q", "-o", dir.file("w.####.exr")};
  a.insert(a.end(), kSmall.begin(), kSmall.end());
  const RunResult r = run_skelray(a, logs);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(names(dir), (std::set<std::string>{"w.0000.exr", "w.0001.exr", "w.0002.exr", "w.0003.exr", "w.0004.exr"}));
  for (int i = 0; i < 5; ++i) {
    auto in = OIIO::ImageInput::open(dir.file("w.000" + std::to_string(i) + ".exr"));
    ASSERT_TRUE(in);
    EXPECT_FLOAT_EQ(in->spec().get_float_attribute("skelray/frame", -1), float(i));
    EXPECT_FLOAT_EQ(in->spec().get_float_attribute("skelray/time", -1), float(i / 4.0));
    in->close();
  }
  // The wasp walks: first and last frames differ.
  EXPECT_NE(file_bytes(dir.file("w.0000.exr")), file_bytes(dir.file("w.0004.exr")));
}

// The 16 numbers after "key": [ in `json`, starting the search at `from`.
std::vector<double> json_numbers_after(const std::string& json, const std::string& key, size_t from = 0) {
  std::vector<double> v;
  size_t p = json.find("\"" + key + "\"", from);
  if (p == std::string::npos) return v;
  p = json.find('[', p);
  const size_t end = json.find(']', p);
  const char* s = json.c_str() + p + 1;
  while (s < json.c_str() + end) {
    char* e = nullptr;
    const double x = std::strtod(s, &e);
    if (e == s) {
      ++s;
      continue;
    }
    v.push_back(x);
    s = e;
  }
  return v;
}

TEST(ProgramAnimation, InfoRootTranslationMatchesLibraryChannels) {
  TempDir logs;
  const RunResult r = run_skelray({"info", kWaspSkel, "--anim", kWaspAnim, "--time", "0.5", "--json"}, logs);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<double> world = json_numbers_after(r.out, "world");
  ASSERT_EQ(world.size(), 16u) << r.out.substr(0, 400);
  skel::Diagnostics diag;
  std::optional<skel::Animation> anim = skel::load_animation(kWaspAnim, {}, diag);
  ASSERT_TRUE(anim) << test_support::all_messages(diag);
  const double tx = skel::evaluate_channel(anim->channels[0], 0.5);
  const double ty = skel::evaluate_channel(anim->channels[1], 0.5);
  const double tz = skel::evaluate_channel(anim->channels[2], 0.5);
  EXPECT_NEAR(world[3], tx, 1e-12);
  EXPECT_NEAR(world[7], ty, 1e-12);
  EXPECT_NEAR(world[11], tz, 1e-12);
  // At 0.5 s the z channel is partway between its keys (0.45 at 0, −0.45 at 2): strictly inside.
  EXPECT_LT(tz, 0.45);
  EXPECT_GT(tz, -0.45);
}

TEST(ProgramAnimation, MismatchedAnimationExits2NamingBothCounts) {
  TempDir dir, logs;
  // test.skel has 6 joints: 3 + 3·6 = 21 channels; wasp_walk.anim has 72.
  RunResult r = run_skelray({"render", kTestSkel, "--anim", kWaspAnim, "-q", "-o", dir.file("m.####.png")}, logs);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("72"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("21"), std::string::npos) << r.err;
  EXPECT_TRUE(dir.entries().empty());
  r = run_skelray({"info", kTestSkel, "--anim", kWaspAnim, "--time", "0.5"}, logs);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("72"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("21"), std::string::npos) << r.err;
}

// ---- 8. motion blur ---------------------------------------------------------------------------

const char* kBarSkel = R"(balljoint bar {
  offset 0 0 0
  boxmin 0 -0.05 -0.05
  boxmax 1 0.05 0.05
}
)";

// Root translation constant 0; rotation z from 0 to 1 rad over 1 s (linear); x, y rotation 0.
const char* kBarAnim = R"(animation {
  range 0 1
  numchannels 6
  channel { extrapolate constant constant keys 1 { 0 0 linear linear } }
  channel { extrapolate constant constant keys 1 { 0 0 linear linear } }
  channel { extrapolate constant constant keys 1 { 0 0 linear linear } }
  channel { extrapolate constant constant keys 1 { 0 0 linear linear } }
  channel { extrapolate constant constant keys 1 { 0 0 linear linear } }
  channel { extrapolate constant constant keys 2 { 0 0 linear linear 1 1.0 linear linear } }
}
)";

// Number of pixels with 0.05 < alpha < 0.95.
int fractional_alpha(const test_support::Image& im) {
  int n = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const float a = im.at(x, y, 3);
      if (a > 0.05f && a < 0.95f) ++n;
    }
  return n;
}

TEST(MotionBlur, ShutterSweepsARotatingBar) {
  TempDir dir, logs;
  write_bytes(dir.file("bar.skel"), kBarSkel);
  write_bytes(dir.file("bar.anim"), kBarAnim);
  fs::create_directories(dir.path() / "blur");
  fs::create_directories(dir.path() / "still");
  auto args = [&](const std::string& out, bool shutter) {
    std::vector<std::string> a = {"render", dir.file("bar.skel"), "--anim", dir.file("bar.anim"), "--fps", "1",
                                  "--time-range", "0-0", "--transparent", "--no-ground", "--aov", "none",
                                  "--camera-pos", "0.4,0.4,3", "--look-at", "0.4,0.4,0", "--fov", "35",
                                  "--width", "96", "--height", "72", "--spp", "16", "-q", "-o", out};
    if (shutter) a.insert(a.end(), {"--shutter", "1"});
    return a;
  };
  RunResult r = run_skelray(args(dir.file("blur/mb.#.exr"), true), logs);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_skelray(args(dir.file("still/mb.#.exr"), false), logs);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const test_support::Image blur = read_image(dir.file("blur/mb.0.exr"));
  const test_support::Image still = read_image(dir.file("still/mb.0.exr"));
  ASSERT_TRUE(blur.ok) << test_support::file_bytes(dir.file("blur")) << r.err;
  ASSERT_TRUE(still.ok);
  ASSERT_EQ(blur.channels, 4);
  const int fb = fractional_alpha(blur), fs_ = fractional_alpha(still);
  EXPECT_GT(fb, 4 * std::max(fs_, 1)) << "blurred " << fb << ", still " << fs_;
  RecordProperty("fractional_alpha_blurred", fb);
  RecordProperty("fractional_alpha_still", fs_);

  // Where the swept arc is: project a point of the bar at 0.6 of its length at 0.5 rad.
  // Camera at (0.4, 0.4, 3) looking down -z, fov 35 on 72 rows: pixel = centre + offset / (3·tan 17.5°) · 36.
  const double tan_half = std::tan(17.5 * kPi / 180);
  auto pixel_of = [&](double wx, double wy, int& px, int& py) {
    px = int(std::floor(48 + (wx - 0.4) / (3 * tan_half) * 36));
    py = int(std::floor(36 - (wy - 0.4) / (3 * tan_half) * 36));
  };
  int px, py;
  pixel_of(0.6 * std::cos(0.5), 0.6 * std::sin(0.5), px, py);
  // Off the still bar (which lies along y = 0), partly covered while the shutter is open.
  EXPECT_LT(still.at(px, py, 3), 0.05f);
  EXPECT_GT(blur.at(px, py, 3), 0.05f);
  EXPECT_LT(blur.at(px, py, 3), 0.95f);
  // The still bar at rest along +x: solid at 0.5 of its length.
  pixel_of(0.5, 0.0, px, py);
  EXPECT_GT(still.at(px, py, 3), 0.95f);
}

std::optional<skel::Skeleton> load_skel_text(const TempDir& dir, const std::string& text) {
  write_bytes(dir.file("lib.skel"), text);
  skel::Diagnostics diag;
  std::optional<skel::Skeleton> s = skel::load_skeleton(dir.file("lib.skel"), {}, diag);
  for (const auto& d : diag.errors) ADD_FAILURE() << skel::format_diagnostic(d);
  return s;
}

struct Hit {
  bool hit = false;
  float t = 0;
};

Hit intersect_at(RTCScene s, const glm::dvec3& o, const glm::dvec3& d, float time) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh{};
  rh.ray.org_x = float(o.x);
  rh.ray.org_y = float(o.y);
  rh.ray.org_z = float(o.z);
  rh.ray.dir_x = float(d.x);
  rh.ray.dir_y = float(d.y);
  rh.ray.dir_z = float(d.z);
  rh.ray.tnear = 0;
  rh.ray.tfar = std::numeric_limits<float>::infinity();
  rh.ray.time = time;
  rh.ray.mask = ~0u;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(s, &ctx, &rh);
  return {rh.hit.geomID != RTC_INVALID_GEOMETRY_ID, rh.ray.tfar};
}

TEST(MotionBlur, QuaternionStepsKeepARotatingBoxItsSize) {
  TempDir dir;
  std::optional<skel::Skeleton> s = load_skel_text(dir, kBarSkel);
  ASSERT_TRUE(s);
  ASSERT_EQ(s->joints.size(), 1u);
  scene::PoseSteps steps;
  for (double deg : {0.0, 45.0, 90.0})
    steps.push_back({glm::rotate(glm::dmat4(1), deg * kPi / 180, glm::dvec3(0, 0, 1))});
  scene::EmbreeDevice device;
  scene::SkeletonScene sc;
  scene::SceneOptions opt;
  opt.ground = false;
  opt.time_steps = 3;
  ASSERT_EQ(scene::build_scene(device, *s, steps, opt, sc), "") << device.error();
  ASSERT_EQ(sc.time_steps, 3);

  // Straight down from z = 5 onto the 45° bar's axis at 0.95 and 0.5 of its length: the top face z = 0.05.
  const glm::dvec3 down(0, 0, -1);
  const double c45 = std::cos(kPi / 4);
  for (double along : {0.95, 0.5, 0.1}) {
    const glm::dvec3 o(along * c45, along * c45, 5);
    const Hit h = intersect_at(sc.root.get(), o, down, 0.5f);
    EXPECT_TRUE(h.hit) << "along " << along;
    if (h.hit) {
      EXPECT_NEAR(h.t, 4.95, 1e-4) << "along " << along;
    }
  }
  // Past the end of the bar (1.05 of its length) at 45°: nothing.
  EXPECT_FALSE(intersect_at(sc.root.get(), glm::dvec3(1.05 * c45, 1.05 * c45, 5), down, 0.5f).hit);
  // At time 0.5 the bar is not where it is at 0 or 1.
  EXPECT_FALSE(intersect_at(sc.root.get(), glm::dvec3(0.8, 0, 5), down, 0.5f).hit);
  EXPECT_FALSE(intersect_at(sc.root.get(), glm::dvec3(0, 0.8, 5), down, 0.5f).hit);
  // The end steps: along x at time 0, along y at time 1, full length.
  EXPECT_TRUE(intersect_at(sc.root.get(), glm::dvec3(0.95, 0, 5), down, 0.0f).hit);
  EXPECT_TRUE(intersect_at(sc.root.get(), glm::dvec3(0, 0.95, 5), down, 1.0f).hit);
  // Between steps (time 0.25: 22.5°), the full length too.
  const double a = 22.5 * kPi / 180;
  const Hit q = intersect_at(sc.root.get(), glm::dvec3(0.95 * std::cos(a), 0.95 * std::sin(a), 5), down, 0.25f);
  EXPECT_TRUE(q.hit);
  if (q.hit) {
    EXPECT_NEAR(q.t, 4.95, 1e-4);
  }

  // update_scene moves the steps: 90° → 180°, so at 0.5 the bar points to 135°.
  scene::PoseSteps next;
  for (double deg : {90.0, 135.0, 180.0})
    next.push_back({glm::rotate(glm::dmat4(1), deg * kPi / 180, glm::dvec3(0, 0, 1))});
  ASSERT_EQ(scene::update_scene(device, *s, next, sc), "");
  EXPECT_TRUE(intersect_at(sc.root.get(), glm::dvec3(-0.95 * c45, 0.95 * c45, 5), down, 0.5f).hit);
  EXPECT_FALSE(intersect_at(sc.root.get(), glm::dvec3(0.95 * c45, 0.95 * c45, 5), down, 0.5f).hit);
}

}  // namespace
