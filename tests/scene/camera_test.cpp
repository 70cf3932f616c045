// Tests of scene/camera: the pinhole camera frame against plain trigonometry,
// its error cases, view names, orbit directions, auto-framing checked with
// this file's own pinhole projection of every box corner, fits worked out by
// hand, and fits of large clouds against an exhaustive search written here.
#include "scene/camera.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <ostream>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "skel/forward_kinematics.h"
#include "skel/skeleton.h"
#include "tests/test_support.h"

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kAngleTol = 1e-5;  // radians; the frame is single precision

double angle_between(const glm::dvec3& a, const glm::dvec3& b) {
  // atan2 of |a×b| and a·b stays accurate near 0 and π, unlike acos.
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

glm::dvec3 d3(const glm::vec3& v) { return glm::dvec3(v); }

double deg(double degrees) { return degrees * kPi / 180.0; }

// A camera that looks along no axis, so no component is trivially 0 or 1.
scene::Camera oblique_camera(double fov_y_deg) {
  scene::Camera c;
  c.position = {1.0, 2.0, 3.0};
  c.look_at = {-1.0, 0.5, -2.0};
  c.up = {0.0, 1.0, 0.0};
  c.fov_y_deg = fov_y_deg;
  return c;
}

using test_support::load_sample;

std::vector<glm::dvec3> sample_corners(const std::string& name) {
  const std::optional<skel::Skeleton> s = load_sample(name);
  if (!s) return {};
  return skel::all_box_corners(*s, skel::world_from_joints(*s, skel::rest_pose(*s)));
}

// This test's own pinhole camera: the image position, in pixels from the
// top-left corner, of a point seen by `cam` on a width×height film.
struct Pinhole {
  Pinhole(const scene::Camera& cam, int w, int h) : position(cam.position), width(w), height(h) {
    forward = glm::normalize(cam.look_at - cam.position);
    right = glm::normalize(glm::cross(forward, cam.up));
    up = glm::cross(right, forward);
    tan_y = std::tan(deg(cam.fov_y_deg) / 2);
    tan_x = tan_y * double(w) / double(h);
  }
  double depth(const glm::dvec3& p) const { return glm::dot(p - position, forward); }
  glm::dvec2 project(const glm::dvec3& p) const {
    const glm::dvec3 d = p - position;
    const double z = glm::dot(d, forward);
    return {(1.0 + glm::dot(d, right) / (z * tan_x)) * width / 2, (1.0 - glm::dot(d, up) / (z * tan_y)) * height / 2};
  }
  glm::dvec3 position, forward, right, up;
  double tan_x = 0, tan_y = 0;
  int width, height;
};

constexpr scene::View kAllViews[] = {scene::View::kFront, scene::View::kBack, scene::View::kLeft,
                                     scene::View::kRight, scene::View::kTop,  scene::View::kThreeQuarter};

const char* view_name(scene::View v) {
  switch (v) {
    case scene::View::kFront: return "front";
    case scene::View::kBack: return "back";
    case scene::View::kLeft: return "left";
    case scene::View::kRight: return "right";
    case scene::View::kTop: return "top";
    case scene::View::kThreeQuarter: return "three-quarter";
  }
  return "?";
}

// ---------------------------------------------------------------------------
// make_camera_frame and CameraFrame::direction

TEST(CameraFrame, BasisIsOrthonormalAndLooksAtTheTarget) {
  const scene::Camera cam = oblique_camera(40);
  scene::CameraFrame f;
  ASSERT_EQ(scene::make_camera_frame(cam, 640, 360, f), "");
  const glm::dvec3 expected_forward = glm::normalize(cam.look_at - cam.position);
  EXPECT_LT(angle_between(d3(f.forward), expected_forward), kAngleTol);
  EXPECT_LT(glm::length(d3(f.origin) - cam.position), 1e-6);
  for (const glm::vec3& v : {f.forward, f.right, f.up}) EXPECT_NEAR(glm::length(d3(v)), 1.0, 1e-6);
  EXPECT_NEAR(glm::dot(f.forward, f.right), 0.0, 1e-6);
  EXPECT_NEAR(glm::dot(f.forward, f.up), 0.0, 1e-6);
  EXPECT_NEAR(glm::dot(f.right, f.up), 0.0, 1e-6);
  // Right is horizontal (perpendicular to the world up), up leans toward it,
  // and right × up points back at the viewer (a right-handed frame).
  EXPECT_NEAR(glm::dot(d3(f.right), cam.up), 0.0, 1e-6);
  EXPECT_GT(glm::dot(d3(f.up), cam.up), 0.0);
  EXPECT_LT(glm::length(glm::cross(d3(f.right), d3(f.up)) + d3(f.forward)), 1e-5);
  EXPECT_EQ(f.width, 640);
  EXPECT_EQ(f.height, 360);
}

TEST(CameraFrame, CentreOfTheFilmLooksStraightAhead) {
  scene::CameraFrame f;
  ASSERT_EQ(scene::make_camera_frame(oblique_camera(40), 640, 360, f), "");
  EXPECT_LT(angle_between(d3(f.direction(320, 180)), d3(f.forward)), kAngleTol);
  EXPECT_NEAR(glm::length(d3(f.direction(320, 180))), 1.0, 1e-6);
}

// The left and right edges of the film, halfway down, lie atan(tan(fov/2)·aspect)
// from straight ahead, in the horizontal plane of the camera.
TEST(CameraFrame, SideEdgesAreAtTheHorizontalHalfAngle) {
  for (const double fov : {20.0, 40.0, 90.0}) {
    for (const auto& [w, h] : {std::pair{640, 360}, std::pair{300, 600}, std::pair{512, 512}}) {
      SCOPED_TRACE("fov " + std::to_string(fov) + ", " + std::to_string(w) + "x" + std::to_string(h));
      scene::CameraFrame f;
      ASSERT_EQ(scene::make_camera_frame(oblique_camera(fov), w, h, f), "");
      const double half_x = std::atan(std::tan(deg(fov) / 2) * double(w) / double(h));
      const glm::dvec3 left = d3(f.direction(0, h / 2.0f)), right = d3(f.direction(float(w), h / 2.0f));
      EXPECT_NEAR(angle_between(left, d3(f.forward)), half_x, kAngleTol);
      EXPECT_NEAR(angle_between(right, d3(f.forward)), half_x, kAngleTol);
      EXPECT_NEAR(glm::dot(left, d3(f.up)), 0.0, 1e-6);
      EXPECT_NEAR(glm::dot(right, d3(f.up)), 0.0, 1e-6);
      EXPECT_LT(glm::dot(left, d3(f.right)), 0.0);  // x = 0 is the left of the image
      EXPECT_GT(glm::dot(right, d3(f.right)), 0.0);
    }
  }
}

// The top and bottom edges, halfway across, lie half the vertical field of view
// from straight ahead; y = 0 is the top of the image.
TEST(CameraFrame, TopAndBottomEdgesAreAtHalfTheVerticalFov) {
  for (const double fov : {20.0, 40.0, 90.0}) {
    SCOPED_TRACE("fov " + std::to_string(fov));
    scene::CameraFrame f;
    ASSERT_EQ(scene::make_camera_frame(oblique_camera(fov), 640, 360, f), "");
    const glm::dvec3 top = d3(f.direction(320, 0)), bottom = d3(f.direction(320, 360));
    EXPECT_NEAR(angle_between(top, d3(f.forward)), deg(fov) / 2, kAngleTol);
    EXPECT_NEAR(angle_between(bottom, d3(f.forward)), deg(fov) / 2, kAngleTol);
    EXPECT_NEAR(glm::dot(top, d3(f.right)), 0.0, 1e-6);
    EXPECT_GT(glm::dot(top, d3(f.up)), 0.0);
    EXPECT_LT(glm::dot(bottom, d3(f.up)), 0.0);
  }
}

// A film corner is where both half-angles meet: its tangent from the axis
// is the hypotenuse of the two edge tangents.
TEST(CameraFrame, CornersCombineBothHalfAngles) {
  const double fov = 50.0;
  scene::CameraFrame f;
  ASSERT_EQ(scene::make_camera_frame(oblique_camera(fov), 800, 600, f), "");
  const double ty = std::tan(deg(fov) / 2), tx = ty * 800.0 / 600.0;
  const double expected = std::atan(std::hypot(tx, ty));
  for (const glm::vec2 px : {glm::vec2(0, 0), glm::vec2(800, 0), glm::vec2(0, 600), glm::vec2(800, 600)}) {
    EXPECT_NEAR(angle_between(d3(f.direction(px.x, px.y)), d3(f.forward)), expected, kAngleTol);
  }
}

TEST(CameraFrame, RejectsZeroLengthView) {
  scene::Camera cam = oblique_camera(40);
  cam.look_at = cam.position;
  scene::CameraFrame f;
  EXPECT_NE(scene::make_camera_frame(cam, 640, 480, f), "");
}

TEST(CameraFrame, RejectsUpParallelToTheView) {
  scene::CameraFrame f;
  scene::Camera cam = oblique_camera(40);
  const glm::dvec3 view = cam.look_at - cam.position;
  for (const glm::dvec3& up : {view, -view, 3.0 * view, glm::dvec3(0)}) {
    cam.up = up;
    EXPECT_NE(scene::make_camera_frame(cam, 640, 480, f), "") << "up (" << up.x << ", " << up.y << ", " << up.z << ")";
  }
  // Straight down with the usual y up is the classic case.
  scene::Camera down;
  down.position = {0, 5, 0};
  down.look_at = {0, 0, 0};
  down.up = {0, 1, 0};
  EXPECT_NE(scene::make_camera_frame(down, 640, 480, f), "");
  // An up vector merely leaning toward the view is fine.
  cam.up = glm::normalize(view) + glm::dvec3(0, 0.1, 0);
  EXPECT_EQ(scene::make_camera_frame(cam, 640, 480, f), "");
}

TEST(CameraFrame, RejectsFieldOfViewOutOfRange) {
  scene::CameraFrame f;
  for (const double fov : {0.0, -10.0, 180.0, 200.0, std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::infinity()}) {
    EXPECT_NE(scene::make_camera_frame(oblique_camera(fov), 640, 480, f), "") << "fov " << fov;
  }
  for (const double fov : {0.5, 179.0}) {
    EXPECT_EQ(scene::make_camera_frame(oblique_camera(fov), 640, 480, f), "") << "fov " << fov;
  }
}

// Embree asserts on rays from beyond about 1.8e18: a camera is refused past
// kMaxCoordinate (1e15) on any axis, or when not finite.
TEST(CameraFrame, RejectsCamerasBeyondTheCoordinateBound) {
  scene::CameraFrame f;
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  for (const glm::dvec3& p : {glm::dvec3(1e19, 1, 5), glm::dvec3(0, -2e15, 5), glm::dvec3(inf, 0, 5),
                              glm::dvec3(0, nan, 5)}) {
    scene::Camera cam = oblique_camera(40);
    cam.position = p;
    const std::string err = scene::make_camera_frame(cam, 640, 480, f);
    EXPECT_NE(err.find("expected a camera position within +-1e+15 of the origin"), std::string::npos)
        << "position (" << p.x << ", " << p.y << ", " << p.z << "): " << err;
    EXPECT_EQ(scene::check_camera(cam), err);
  }
  scene::Camera far_target = oblique_camera(40);
  far_target.look_at = {1e300, 0, 0};
  EXPECT_NE(scene::make_camera_frame(far_target, 640, 480, f).find("look-at point within"), std::string::npos);
  scene::Camera bad_up = oblique_camera(40);
  bad_up.up = {0, inf, 0};
  EXPECT_NE(scene::make_camera_frame(bad_up, 640, 480, f), "");
  // 1e-30 degrees would auto-frame from 1e30 away.
  EXPECT_NE(scene::make_camera_frame(oblique_camera(1e-30), 640, 480, f).find("field of view"), std::string::npos);
  // Within the bound, and at the narrowest field of view, it is a camera.
  scene::Camera near_bound = oblique_camera(scene::kMinFovDeg);
  near_bound.position = {9e14, 1, 5};
  EXPECT_EQ(scene::make_camera_frame(near_bound, 640, 480, f), "");
  EXPECT_NEAR(f.origin.x, 9e14, 9e14 * 1e-7);
}

// An up vector whose length overflows still gives the frame it points to.
TEST(CameraFrame, HugeUpVectorsKeepTheirDirection) {
  scene::Camera cam;
  cam.position = {0, 0, 5};
  cam.look_at = {0, 0, 0};
  cam.up = {1e308, 1e308, 0};
  scene::CameraFrame f;
  ASSERT_EQ(scene::make_camera_frame(cam, 64, 64, f), "");
  // forward (0, 0, -1) × up (1, 1, 0)/√2 = (1, -1, 0)/√2; up = right × forward = (1, 1, 0)/√2.
  const double s = std::sqrt(0.5);
  EXPECT_LT(glm::length(d3(f.right) - glm::dvec3(s, -s, 0)), 1e-6);
  EXPECT_LT(glm::length(d3(f.up) - glm::dvec3(s, s, 0)), 1e-6);
}

TEST(CameraFrame, RejectsEmptyImage) {
  scene::CameraFrame f;
  EXPECT_NE(scene::make_camera_frame(oblique_camera(40), 0, 480, f), "");
  EXPECT_NE(scene::make_camera_frame(oblique_camera(40), 640, 0, f), "");
  EXPECT_NE(scene::make_camera_frame(oblique_camera(40), -640, 480, f), "");
}

// ---------------------------------------------------------------------------
// parse_view

TEST(ParseView, AcceptsTheSixViewNames) {
  for (const scene::View v : kAllViews) {
    scene::View out = v == scene::View::kFront ? scene::View::kTop : scene::View::kFront;
    ASSERT_TRUE(scene::parse_view(view_name(v), out)) << view_name(v);
    EXPECT_EQ(out, v) << view_name(v);
  }
}

TEST(ParseView, RejectsOtherNames) {
  for (const char* name : {"", "Front", "FRONT", "front ", " front", "three_quarter", "threequarter", "3/4",
                           "side", "bottom", "fron", "frontx"}) {
    scene::View out = scene::View::kBack;
    EXPECT_FALSE(scene::parse_view(name, out)) << "'" << name << "'";
  }
}

// ---------------------------------------------------------------------------
// frame_points

// For one view and several films, every corner is in front of the camera
// and projects inside the image; the picture fills 80–100 % of the width or
// the height, and its centre is within 5 % of the image centre (the library
// leaves an 8 % margin, so a centred picture is well inside that).
void check_framing(const std::string& sample, scene::View view, double fov) {
  const std::vector<glm::dvec3> corners = sample_corners(sample);
  ASSERT_FALSE(corners.empty());
  for (const auto& [w, h] : {std::pair{640, 480}, std::pair{1280, 720}, std::pair{400, 800}}) {
    SCOPED_TRACE(sample + " " + view_name(view) + " " + std::to_string(w) + "x" + std::to_string(h) + " fov " +
                 std::to_string(fov));
    const scene::Camera cam = scene::frame_points(corners, view, w, h, fov);
    EXPECT_EQ(cam.fov_y_deg, fov);
    scene::CameraFrame frame;
    ASSERT_EQ(scene::make_camera_frame(cam, w, h, frame), "");
    const Pinhole pin(cam, w, h);
    double lo_x = 1e300, hi_x = -1e300, lo_y = 1e300, hi_y = -1e300;
    int outside = 0;
    for (const glm::dvec3& c : corners) {
      ASSERT_GT(pin.depth(c), 0.0) << "a corner is behind the camera";
      const glm::dvec2 p = pin.project(c);
      outside += p.x < 0 || p.x > w || p.y < 0 || p.y > h;
      lo_x = std::min(lo_x, p.x);
      hi_x = std::max(hi_x, p.x);
      lo_y = std::min(lo_y, p.y);
      hi_y = std::max(hi_y, p.y);
    }
    const std::string extent = "picture spans x [" + std::to_string(lo_x) + ", " + std::to_string(hi_x) + "] y [" +
                               std::to_string(lo_y) + ", " + std::to_string(hi_y) + "]";
    EXPECT_EQ(outside, 0) << extent;
    const double fill = std::max((hi_x - lo_x) / w, (hi_y - lo_y) / h);
    EXPECT_GE(fill, 0.80) << extent;
    EXPECT_LE(fill, 1.00) << extent;
    EXPECT_NEAR(0.5 * (lo_x + hi_x), w / 2.0, 0.05 * w) << "not centred across; " << extent;
    EXPECT_NEAR(0.5 * (lo_y + hi_y), h / 2.0, 0.05 * h) << "not centred down; " << extent;
  }
}

}  // namespace

// Lets GoogleTest print a View parameter by name.
namespace scene {
void PrintTo(View v, std::ostream* os) { *os << view_name(v); }
}  // namespace scene

namespace {

class FramePointsView : public ::testing::TestWithParam<scene::View> {};

TEST_P(FramePointsView, FitsAndCentresTestSkel) { check_framing("test.skel", GetParam(), 35.0); }

TEST_P(FramePointsView, FitsAndCentresTestSkelWithAWideLens) { check_framing("test.skel", GetParam(), 70.0); }

TEST_P(FramePointsView, FitsAndCentresTheDragon) { check_framing("dragon.skel", GetParam(), 35.0); }

// Test names such as FitsAndCentresTestSkel/three_quarter.
std::string view_test_name(const ::testing::TestParamInfo<scene::View>& view) {
  std::string name = view_name(view.param);
  std::replace(name.begin(), name.end(), '-', '_');
  return name;
}

INSTANTIATE_TEST_SUITE_P(AllViews, FramePointsView, ::testing::ValuesIn(kAllViews), view_test_name);

// The film position this test's pinhole gives a corner is where the
// library's camera frame sends its ray: the two cameras agree.
TEST(FramePoints, RayThroughAProjectedCornerPointsAtIt) {
  const std::vector<glm::dvec3> corners = sample_corners("test.skel");
  ASSERT_FALSE(corners.empty());
  for (const scene::View view : kAllViews) {
    SCOPED_TRACE(view_name(view));
    const scene::Camera cam = scene::frame_points(corners, view, 800, 600);
    scene::CameraFrame frame;
    ASSERT_EQ(scene::make_camera_frame(cam, 800, 600, frame), "");
    const Pinhole pin(cam, 800, 600);
    for (const glm::dvec3& c : corners) {
      const glm::dvec2 p = pin.project(c);
      EXPECT_LT(angle_between(d3(frame.direction(float(p.x), float(p.y))), c - cam.position), 1e-5);
    }
  }
}

// The front camera stands on the +z side looking toward -z, with y up:
// world +x is to the right of the picture and +y toward its top.
TEST(FramePoints, FrontViewLooksDownMinusZWithYUp) {
  const std::vector<glm::dvec3> corners = sample_corners("test.skel");
  ASSERT_FALSE(corners.empty());
  const scene::Camera cam = scene::frame_points(corners, scene::View::kFront, 640, 480);
  EXPECT_GT(cam.position.z, cam.look_at.z);
  scene::CameraFrame f;
  ASSERT_EQ(scene::make_camera_frame(cam, 640, 480, f), "");
  // Mostly along -z: slightly raised at most.
  EXPECT_GT(-f.forward.z, std::cos(deg(30)));
  EXPECT_NEAR(f.forward.x, 0.0, 1e-6);
  EXPECT_GT(f.right.x, 0.999);
  EXPECT_GT(f.up.y, std::cos(deg(30)));
}

// The back camera stands on the -z side, the top camera above looking down.
TEST(FramePoints, BackAndTopViewsLookFromBehindAndFromAbove) {
  const std::vector<glm::dvec3> corners = sample_corners("test.skel");
  ASSERT_FALSE(corners.empty());
  const scene::Camera back = scene::frame_points(corners, scene::View::kBack, 640, 480);
  EXPECT_LT(back.position.z, back.look_at.z);
  const scene::Camera top = scene::frame_points(corners, scene::View::kTop, 640, 480);
  scene::CameraFrame f;
  ASSERT_EQ(scene::make_camera_frame(top, 640, 480, f), "");
  EXPECT_GT(top.position.y, top.look_at.y);
  EXPECT_LT(f.forward.y, -0.999);
}

// ---------------------------------------------------------------------------
// orbit_direction

TEST(OrbitDirection, AzimuthTurnsFromPlusZTowardPlusXAndElevationRaises) {
  const auto near = [](const glm::dvec3& a, const glm::dvec3& b) { return glm::length(a - b) < 1e-15; };
  EXPECT_TRUE(near(scene::orbit_direction(0, 0), {0, 0, 1}));
  EXPECT_TRUE(near(scene::orbit_direction(90, 0), {1, 0, 0}));
  EXPECT_TRUE(near(scene::orbit_direction(-90, 0), {-1, 0, 0}));
  EXPECT_TRUE(near(scene::orbit_direction(180, 0), {0, 0, -1}));
  // 30° up behind: height sin 30 = 1/2, the rest cos 30 along -z.
  EXPECT_TRUE(near(scene::orbit_direction(180, 30), {0, 0.5, -std::sqrt(3.0) / 2}));
  EXPECT_NEAR(glm::length(scene::orbit_direction(37, -12)), 1.0, 1e-15);
}

// ---------------------------------------------------------------------------
// Fits worked out by hand

// A 90° lens on a square film sees tan 45° · 0.92 = 0.92 of the distance to
// either side at the fitted margin. From +z toward the origin, a point at
// (0.5, 0, 1) is 0.5 to the side at depth D - 1, so D = 1 + 0.5 / 0.92; the
// points at (±1, 0, 0) need only 1 / 0.92, and (0, 0, 0.5) only 0.5.
TEST(FitOrbitDistance, TheFarthestNeedWinsAsWorkedOut) {
  const std::vector<glm::dvec3> points = {{1, 0, 0}, {-1, 0, 0}, {0, 0, 0.5}, {0.5, 0, 1}};
  const double margin = 0.92 * std::tan(kPi / 4);
  const std::vector<glm::dvec3> front = {{0, 0, 1}};
  EXPECT_NEAR(scene::fit_orbit_distance(points, {0, 0, 0}, front, {0, 1, 0}, 64, 64, 90, 0), 1 + 0.5 / margin, 1e-12);
  // The same from +x: (1, 0, 0) is then nearest, depth D - 1 and 0 to the
  // side; (0.5, 0, 1) is 1 to the side at depth D - 0.5: D = 0.5 + 1 / 0.92.
  const std::vector<glm::dvec3> side = {{1, 0, 0}};
  EXPECT_NEAR(scene::fit_orbit_distance(points, {0, 0, 0}, side, {0, 1, 0}, 64, 64, 90, 0), 0.5 + 1 / margin, 1e-12);
  // Both directions: the larger.
  const std::vector<glm::dvec3> both = {{0, 0, 1}, {1, 0, 0}};
  EXPECT_NEAR(scene::fit_orbit_distance(points, {0, 0, 0}, both, {0, 1, 0}, 64, 64, 90, 0), 0.5 + 1 / margin, 1e-12);
  // A film twice as wide halves the sideways need from the front: 1 + 0.25 / 0.92.
  EXPECT_NEAR(scene::fit_orbit_distance(points, {0, 0, 0}, front, {0, 1, 0}, 128, 64, 90, 0), 1 + 0.25 / margin,
              1e-12);
  // Never nearer than asked, and with no points exactly that.
  EXPECT_EQ(scene::fit_orbit_distance(points, {0, 0, 0}, front, {0, 1, 0}, 64, 64, 90, 7.5), 7.5);
  EXPECT_EQ(scene::fit_orbit_distance({}, {0, 0, 0}, front, {0, 1, 0}, 64, 64, 90, 2.0), 2.0);
}

// From the top (looking down -y, +x to the right, -z up the picture) a
// 90° lens on a film twice as wide as high: the square x, z in [-1, 1] at
// y = 0 fixes the height H = 1 / 0.92 by its depth-wise extent. Across, the
// point (1, 0.5, 0) stands nearer the camera, so the picture is centred
// where (1 - c) / (H - 0.5) = (1 + c) / H: c = 0.5 / (2H - 0.5).
TEST(FramePoints, TheTopViewOfASquareAndAPostIsAsWorkedOut) {
  const std::vector<glm::dvec3> points = {{-1, 0, -1}, {1, 0, -1}, {-1, 0, 1}, {1, 0, 1}, {1, 0.5, 0}};
  const scene::Camera cam = scene::frame_points(points, scene::View::kTop, 128, 64, 90);
  const double h = 1 / (0.92 * std::tan(kPi / 4)), c = 0.5 / (2 * h - 0.5);
  EXPECT_NEAR(cam.position.x, c, 1e-12);
  EXPECT_NEAR(cam.position.y, h, 1e-12);
  EXPECT_NEAR(cam.position.z, 0, 1e-12);
  // Looking straight down at the height of the bounds' centre.
  EXPECT_NEAR(glm::length(cam.look_at - glm::dvec3(c, 0.25, 0)), 0, 1e-12);
  EXPECT_EQ(cam.up, glm::dvec3(0, 0, -1));
}

// ---------------------------------------------------------------------------
// Large clouds: the fits skip runs of points, and must give what a visit of
// every point gives, bit for bit. The exhaustive fits below are written out
// plainly, as the fits were before they learned to skip.

scene::Camera exhaustive_frame_points(const std::vector<glm::dvec3>& points, scene::View view, int width, int height,
                                      double fov_y_deg) {
  glm::dvec3 back(0, 0, 1), up(0, 1, 0);
  switch (view) {
    case scene::View::kFront: back = scene::orbit_direction(0, 12); break;
    case scene::View::kBack: back = scene::orbit_direction(180, 12); break;
    case scene::View::kLeft: back = scene::orbit_direction(-90, 12); break;
    case scene::View::kRight: back = scene::orbit_direction(90, 12); break;
    case scene::View::kThreeQuarter: back = scene::orbit_direction(40, 25); break;
    case scene::View::kTop: back = {0, 1, 0}, up = {0, 0, -1}; break;
  }
  skel::Bounds b;
  for (const glm::dvec3& p : points) b.extend(p);
  const glm::dvec3 fwd = -back, right = glm::normalize(glm::cross(fwd, up)), cam_up = glm::cross(right, fwd);
  const double ty = std::tan(fov_y_deg * M_PI / 360.0) * scene::kFrameMargin, tx = ty * double(width) / double(height);
  double a1 = -1e300, a2 = -1e300, a3 = -1e300, a4 = -1e300;
  for (const glm::dvec3& p : points) {
    const double pr = glm::dot(p, right), pu = glm::dot(p, cam_up), pf = glm::dot(p, fwd);
    a1 = std::max(a1, pr - tx * pf);
    a2 = std::max(a2, -pr - tx * pf);
    a3 = std::max(a3, pu - ty * pf);
    a4 = std::max(a4, -pu - ty * pf);
  }
  const double cf = std::min(-(a1 + a2) / (2 * tx), -(a3 + a4) / (2 * ty));
  double c_r = (a1 - a2) / 2, c_u = (a3 - a4) / 2;
  const double span = std::max(glm::length(b.extent()), 1e-9);
  for (const auto& [axis, c_axis] : {std::pair{right, &c_r}, std::pair{cam_up, &c_u}}) {
    double lo = *c_axis - span, hi = *c_axis + span;
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      double least = 1e300, most = -1e300;
      for (const glm::dvec3& p : points) {
        const double v = (glm::dot(p, axis) - mid) / (glm::dot(p, fwd) - cf);
        least = std::min(least, v);
        most = std::max(most, v);
      }
      (least + most > 0 ? lo : hi) = mid;
    }
    *c_axis = 0.5 * (lo + hi);
  }
  scene::Camera cam;
  cam.fov_y_deg = fov_y_deg;
  cam.up = up;
  cam.position = right * c_r + cam_up * c_u + fwd * cf;
  cam.look_at = cam.position + fwd * std::max(glm::dot(b.center() - cam.position, fwd), 1e-9);
  return cam;
}

double exhaustive_orbit_distance(const std::vector<glm::dvec3>& points, const glm::dvec3& centre,
                                 const std::vector<glm::dvec3>& backs, int width, int height, double fov_y_deg) {
  const double ty = std::tan(fov_y_deg * M_PI / 360.0) * scene::kFrameMargin, tx = ty * double(width) / double(height);
  double dist = 0;
  for (const glm::dvec3& back : backs) {
    const glm::dvec3 fwd = -back, right = glm::normalize(glm::cross(fwd, glm::dvec3(0, 1, 0)));
    const glm::dvec3 up = glm::cross(right, fwd);
    for (const glm::dvec3& p : points) {
      const glm::dvec3 d = p - centre;
      const double z = glm::dot(d, fwd);
      dist = std::max(dist, std::abs(glm::dot(d, right)) / tx - z);
      dist = std::max(dist, std::abs(glm::dot(d, up)) / ty - z);
    }
  }
  return dist;
}

// Clouds a fit may meet: a skeleton-like walk of small boxes (each point
// near the last, as corners come joint by joint), the same shuffled, a
// ball's inside with its surface, and a box whose faces carry many points
// exactly on one plane (ties everywhere), far from the origin.
std::vector<std::vector<glm::dvec3>> clouds() {
  std::mt19937_64 rng(16);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<std::vector<glm::dvec3>> out(4);
  glm::dvec3 at(0);
  for (int j = 0; j < 6000; ++j) {
    at += glm::dvec3(u(rng), u(rng) + 0.3, u(rng)) * 0.1;
    for (int c = 0; c < 8; ++c) out[0].push_back(at + glm::dvec3(c & 1 ? 0.03 : -0.03, c & 2 ? 0.1 : 0, c & 4 ? 0.03 : -0.03));
  }
  out[1] = out[0];
  std::shuffle(out[1].begin(), out[1].end(), rng);
  for (int i = 0; i < 30000; ++i) {
    glm::dvec3 p(u(rng), u(rng), u(rng));
    if (glm::length(p) > 1) continue;
    out[2].push_back(i % 3 == 0 ? glm::normalize(p) * 2.0 : p);
  }
  for (int i = 0; i < 30000; ++i) {
    glm::dvec3 p(std::round(u(rng) * 8) / 8, std::round(u(rng) * 8) / 8, std::round(u(rng) * 8) / 8);
    p[i % 3] = i % 2 ? 1 : -1;  // on a face
    out[3].push_back(p * 3.0 + glm::dvec3(1000, -20, 5));
  }
  return out;
}

TEST(FramePoints, LargeCloudsGiveTheExhaustiveCameraBitForBit) {
  const auto all = clouds();
  for (size_t k = 0; k < all.size(); ++k) {
    for (const scene::View view : kAllViews) {
      for (const auto& [w, h, fov] : {std::tuple{320, 180, 35.0}, std::tuple{90, 160, 120.0}, std::tuple{64, 64, 0.5}}) {
        SCOPED_TRACE("cloud " + std::to_string(k) + " " + view_name(view) + " " + std::to_string(w) + "x" +
                     std::to_string(h) + " fov " + std::to_string(fov));
        const scene::Camera want = exhaustive_frame_points(all[k], view, w, h, fov);
        const scene::Camera got = scene::frame_points(all[k], view, w, h, fov);
        EXPECT_EQ(got.position, want.position);
        EXPECT_EQ(got.look_at, want.look_at);
        EXPECT_EQ(got.up, want.up);
      }
    }
  }
}

TEST(FitOrbitDistance, LargeCloudsGiveTheExhaustiveDistanceBitForBit) {
  const auto all = clouds();
  for (size_t k = 0; k < all.size(); ++k) {
    skel::Bounds b;
    for (const glm::dvec3& p : all[k]) b.extend(p);
    for (const double elevation : {15.0, -40.0, 80.0}) {
      std::vector<glm::dvec3> backs;
      for (int a = 0; a < 72; ++a) backs.push_back(scene::orbit_direction(5.0 * a + 1, elevation));
      for (const auto& [w, h, fov] : {std::tuple{320, 180, 35.0}, std::tuple{90, 160, 120.0}}) {
        SCOPED_TRACE("cloud " + std::to_string(k) + " elevation " + std::to_string(elevation) + " " +
                     std::to_string(w) + "x" + std::to_string(h));
        const double want = exhaustive_orbit_distance(all[k], b.center(), backs, w, h, fov);
        EXPECT_EQ(scene::fit_orbit_distance(all[k], b.center(), backs, {0, 1, 0}, w, h, fov, 0), want);
      }
    }
  }
}

}  // namespace
