// Tests of skel/bvh_parser and skel/bvh_import: hand-written BVH snippets
// whose joint positions are worked out by hand here from 90° turns (mixed
// ZXY, ZYX and XYZ orders on one chain, where the wrong order would put
// every joint elsewhere; position channels on a non-root joint and a root
// with one position channel; End Sites), the same file under CRLF, bare CR
// and tabs, interpolation between frames, every error at its line:col, the
// warnings, the --scale and --up-axis conversions, and the three real files
// (counts from grep and awk over them, not from the parser).
#include "skel/bvh_import.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "skel/drawn_shape.h"
#include "skel/forward_kinematics.h"
#include "tests/test_support.h"

namespace skel {
namespace {

using test_support::data_file;

constexpr double kRad = 3.14159265358979323846 / 180.0;

std::optional<MotionCapture> load_text(const std::string& text, Diagnostics& diag, const BvhImport& import = {}) {
  std::optional<BvhFile> file = parse_bvh(text, "t.bvh", diag);
  if (!file) return std::nullopt;
  return build_motion_capture(*file, import);
}

MotionCapture must_load(const std::string& text, const BvhImport& import = {}) {
  Diagnostics diag;
  std::optional<MotionCapture> m = load_text(text, diag, import);
  EXPECT_TRUE(m.has_value()) << (diag.errors.empty() ? "" : format_diagnostic(diag.errors[0]));
  EXPECT_TRUE(diag.warnings.empty()) << format_diagnostic(diag.warnings[0]);
  return m ? *m : MotionCapture{};
}

// The first error, formatted.
std::string first_error(const std::string& text) {
  Diagnostics diag;
  EXPECT_FALSE(load_text(text, diag).has_value()) << text;
  return diag.errors.empty() ? "" : format_diagnostic(diag.errors[0]);
}

std::vector<glm::dmat4> world_at(const MotionCapture& m, double t) {
  Pose pose = rest_pose(m.skeleton);
  sample_animation(m.animation, t, m.skeleton, pose);
  EXPECT_EQ(validate(m.skeleton, pose), "");
  return world_from_joints(m.skeleton, pose);
}

glm::dvec3 pivot(const glm::dmat4& w) { return glm::dvec3(w[3]); }
glm::dvec3 point(const glm::dmat4& w, const glm::dvec3& p) { return glm::dvec3(w * glm::dvec4(p, 1.0)); }

void expect_near(const glm::dvec3& got, const glm::dvec3& want, const char* what) {
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(got[a], want[a], 1e-12) << what << " axis " << a;
}

// A chain hips → a → b → End Site, each joint its own rotation order.
// Frame 0 turns one axis per joint, frame 1 two, so the order matters.
const std::string kChain =
    "HIERARCHY\n"
    "ROOT hips\n"
    "{\n"
    "  OFFSET 1 2 3\n"
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  JOINT a\n"
    "  {\n"
    "    OFFSET 0 1 0\n"
    "    CHANNELS 3 Zrotation Yrotation Xrotation\n"
    "    JOINT b\n"
    "    {\n"
    "      OFFSET 1 0 0\n"
    "      CHANNELS 3 Xrotation Yrotation Zrotation\n"
    "      End Site\n"
    "      {\n"
    "        OFFSET 0 0 2\n"
    "      }\n"
    "    }\n"
    "  }\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.5\n"
    "10 20 30 90 0 0 0 0 90 0 90 0\n"
    "-1 5 0 90 90 0 90 90 0 90 90 0\n";

TEST(BvhImport, MixedRotationOrdersComposeAsListed) {
  const MotionCapture m = must_load(kChain);
  ASSERT_EQ(m.skeleton.joints.size(), 3u);
  EXPECT_EQ(m.skeleton.joints[0].rotation_order, RotationOrder::kZXY);
  EXPECT_EQ(m.skeleton.joints[1].rotation_order, RotationOrder::kZYX);
  EXPECT_EQ(m.skeleton.joints[2].rotation_order, RotationOrder::kXYZ);
  EXPECT_EQ(m.skeleton.joints[0].type, JointType::kFree);
  EXPECT_EQ(m.skeleton.joints[1].type, JointType::kBall);
  EXPECT_EQ(m.skeleton.shape, JointShape::kBones);
  ASSERT_TRUE(m.skeleton.joints[2].end_site.has_value());
  EXPECT_EQ(*m.skeleton.joints[2].end_site, glm::dvec3(0, 0, 2));
  EXPECT_EQ(m.animation.range_end, 0.5);

  // Rz90: (x,y,z) → (−y,x,z); Rx90: → (x,−z,y); Ry90: → (z,y,−x).
  // Frame 0: hips at its position channels (10,20,30), the OFFSET (1,2,3)
  // replaced; R_hips = Rz90, R_a = Rx90, R_b = Ry90.
  // a = hips + Rz90·(0,1,0) = (9,20,30); b = a + Rz90·Rx90·(1,0,0) = a + (0,1,0);
  // the End Site = b + Rz90·Rx90·Ry90·(0,0,2) = b + (0,2,0).
  std::vector<glm::dmat4> w = world_at(m, 0.0);
  expect_near(pivot(w[0]), {10, 20, 30}, "hips, frame 0");
  expect_near(pivot(w[1]), {9, 20, 30}, "a, frame 0");
  expect_near(pivot(w[2]), {9, 21, 30}, "b, frame 0");
  expect_near(point(w[2], {0, 0, 2}), {9, 23, 30}, "end site, frame 0");

  // Frame 1: hips (−1,5,0), R_hips = Rz90·Rx90 (ZXY), R_a = Rz90·Ry90
  // (ZYX), R_b = Rx90·Ry90 (XYZ).
  // a = hips + Rz90·Rx90·(0,1,0) = hips + Rz90·(0,0,1) = (−1,5,1)
  //   (Rx90·Rz90 would give (−1,0,0));
  // b = a + R_hips·R_a·(1,0,0): R_a·(1,0,0) = Rz90·(0,0,−1) = (0,0,−1),
  //   R_hips·(0,0,−1) = Rz90·(0,1,0) = (−1,0,0): b = (−2,5,1);
  // end = b + R_hips·R_a·R_b·(0,0,2): R_b·(0,0,2) = Rx90·(2,0,0) = (2,0,0),
  //   R_a·(2,0,0) = (0,0,−2), R_hips·(0,0,−2) = (−2,0,0): end = (−4,5,1).
  w = world_at(m, 0.5);
  expect_near(pivot(w[0]), {-1, 5, 0}, "hips, frame 1");
  expect_near(pivot(w[1]), {-1, 5, 1}, "a, frame 1");
  expect_near(pivot(w[2]), {-2, 5, 1}, "b, frame 1");
  expect_near(point(w[2], {0, 0, 2}), {-4, 5, 1}, "end site, frame 1");
}

TEST(BvhImport, TheSameFileUnderCrlfBareCrAndTabsGivesTheSamePoses) {
  const MotionCapture lf = must_load(kChain);
  auto replaced = [](std::string s, const std::string& from, const std::string& to) {
    for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
    return s;
  };
  for (const std::string& text : {replaced(kChain, "\n", "\r\n"), replaced(kChain, "\n", "\r"),
                                  replaced(replaced(kChain, " ", "\t"), "\n", " \t\r\n")}) {
    const MotionCapture other = must_load(text);
    for (double t : {0.0, 0.25, 0.5}) {
      const std::vector<glm::dmat4> a = world_at(lf, t), b = world_at(other, t);
      ASSERT_EQ(a.size(), b.size());
      for (size_t j = 0; j < a.size(); ++j) EXPECT_EQ(a[j], b[j]) << "joint " << j << " at " << t;
    }
  }
}

TEST(BvhImport, PositionChannelsReplaceTheOffsetOnTheirAxesOnAnyJoint) {
  // The root moves on y only: its OFFSET's x and z still count. Joint c
  // lists a rotation between two positions: x and z replace its OFFSET's,
  // y (6) stays. c = r + (2,6,3); its End Site = c + Ry90·(1,0,0) = c + (0,0,−1).
  const MotionCapture m = must_load(
      "HIERARCHY\nROOT r\n{\n OFFSET 1 2 3\n CHANNELS 1 Yposition\n"
      " JOINT c\n {\n  OFFSET 5 6 7\n  CHANNELS 3 Zposition Yrotation Xposition\n"
      "  End Site\n  {\n   OFFSET 1 0 0\n  }\n }\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.04\n10 3 90 2\n");
  const std::vector<glm::dmat4> w = world_at(m, 0.0);
  expect_near(pivot(w[0]), {1, 10, 3}, "r");
  expect_near(pivot(w[1]), {3, 16, 6}, "c");
  expect_near(point(w[1], {1, 0, 0}), {3, 16, 5}, "c's end site");
  EXPECT_EQ(m.skeleton.joints[1].type, JointType::kFree);
  EXPECT_TRUE(m.skeleton.joints[1].offset_replaced[0] && !m.skeleton.joints[1].offset_replaced[1] &&
              m.skeleton.joints[1].offset_replaced[2]);
  // Unlimited: nothing is clamped however far it goes.
  EXPECT_TRUE(std::isinf(m.skeleton.joints[1].dofs[kTransX].max));
}

TEST(BvhImport, EndSitesAreTheLeavesBonesNotJoints) {
  const MotionCapture m = must_load(kChain);
  const DrawnShape shape(m.skeleton);
  // hips → a and a → b bones, and b's bone to its End Site: no tip cube.
  EXPECT_EQ(shape.piece_count(), 3u);
  ASSERT_EQ(shape.first_piece(2) + 1, shape.first_piece(3));
  const BoxPiece bone = shape.piece(shape.first_piece(2));
  EXPECT_DOUBLE_EQ(bone.box_max.y, 2.0);  // the End Site's length along the bone
  // At rest its far end is b's pivot + (0,0,2).
  const glm::dmat4 rest_b = world_from_joints(m.skeleton, rest_pose(m.skeleton))[2];
  const glm::dvec3 tip = point(rest_b, bone.orient * glm::dvec3(0, bone.box_max.y, 0));
  expect_near(tip, pivot(rest_b) + glm::dvec3(0, 0, 2), "bone tip");
}

TEST(BvhImport, FramesArePlayedAtTheFrameTimeAndInterpolatedTheShortWayRound) {
  const MotionCapture m = must_load(
      "HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 2 Xposition Yrotation\n End Site\n {\n  OFFSET 0 1 0\n }\n}\n"
      "MOTION\nFrames: 3\nFrame Time: 0.1\n0 170\n10 -170\n12.5 33\n");
  auto at = [&](double t) {
    Pose pose = rest_pose(m.skeleton);
    sample_animation(m.animation, t, m.skeleton, pose);
    return pose.dofs[0];
  };
  // At each frame's time exactly the frame's values (0.1 · 2 is not 0.2 in
  // binary: within kFrameSnap of a frame counts as the frame).
  EXPECT_EQ(at(0.0)[kRotY], 170 * kRad);
  EXPECT_EQ(at(0.1)[kTransX], 10.0);
  EXPECT_EQ(at(0.1)[kRotY], -170 * kRad);
  EXPECT_EQ(at(0.1 + 0.1)[kRotY], 33 * kRad);
  EXPECT_EQ(at(0.1 + 0.1)[kTransX], 12.5);
  // Half-way from 170° to −170°: 180° (20° the short way), not 0°.
  EXPECT_NEAR(std::remainder(at(0.05)[kRotY] - 180 * kRad, 2 * M_PI), 0.0, 1e-12);
  EXPECT_NEAR(at(0.05)[kTransX], 5.0, 1e-12);
  EXPECT_NEAR(at(0.175)[kTransX], 11.875, 1e-12);
  // Outside the frames: the first and the last.
  EXPECT_EQ(at(-5)[kTransX], 0.0);
  EXPECT_EQ(at(1e9)[kTransX], 12.5);
  EXPECT_EQ(at(std::nan(""))[kTransX], 0.0);
  EXPECT_DOUBLE_EQ(m.animation.range_end, 0.2);
}

TEST(BvhImport, ScaleAndZUpAreAChangeOfBasisOfTheWholeFile) {
  // Z up: (x, y, z) → (x, z, −y). A joint up the file's z ends up the y axis,
  // and a turn about the file's z is a turn about y.
  const std::string text =
      "HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      " JOINT c\n {\n  OFFSET 1 0 0\n  CHANNELS 0\n  End Site\n  {\n   OFFSET 0 0 1\n  }\n }\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 1\n1 2 3 90 0 0\n";
  const MotionCapture y_up = must_load(text);
  // File frame: r at (1,2,3), Rz90 turns c's offset (1,0,0) to (0,1,0).
  std::vector<glm::dmat4> w = world_at(y_up, 0);
  expect_near(pivot(w[1]), {1, 3, 3}, "c, as written");
  const MotionCapture z_up = must_load(text, {0.01, UpAxis::kZ});
  w = world_at(z_up, 0);
  // (1,3,3) turned to y up, (1, 3, −3), and scaled by 0.01.
  expect_near(pivot(w[0]), {0.01, 0.03, -0.02}, "r, z up");
  expect_near(pivot(w[1]), {0.01, 0.03, -0.03}, "c, z up");
  expect_near(point(w[1], *z_up.skeleton.joints[1].end_site), {0.01, 0.04, -0.03}, "end site, z up");
}

TEST(BvhImport, ChannelsAndJointsMayBeAbsentAndTheFramesFew) {
  const MotionCapture m = must_load(
      "HIERARCHY\nROOT r\n{\n OFFSET 0 1 0\n CHANNELS 0\n JOINT c\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\n"
      "Frames: 1\nFrame Time: 0.0333\n");
  EXPECT_EQ(m.skeleton.joints[0].type, JointType::kFixed);
  expect_near(pivot(world_at(m, 3)[1]), {0, 2, 0}, "c at rest");
  // Glued header numbers read too.
  const MotionCapture g = must_load(
      "HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 1 Zrotation\n}\nMOTION\nFrames:2\nFrame Time:0.5\n1\n2\n");
  EXPECT_EQ(g.animation.sampled->frame_count, 2u);
  EXPECT_EQ(g.animation.range_end, 0.5);
}

TEST(BvhImport, ReadableQuirksAreLocatedWarnings) {
  Diagnostics diag;
  std::optional<MotionCapture> m = load_text(
      "HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 1 Zrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0.5\n1\n2\n3\n",
      diag);
  ASSERT_TRUE(m.has_value());
  ASSERT_EQ(diag.warnings.size(), 1u);
  EXPECT_EQ(format_diagnostic(diag.warnings[0]),
            "t.bvh:11:1: warning: 2 lines after the 1 frames 'Frames:' declares (at 8:1); ignored");
  EXPECT_EQ(m->animation.sampled->frame_count, 1u);
  diag = {};
  m = load_text("HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 1 Zrotation\n}\nMOTION\nFrames: 0\nFrame Time: 0.5\n",
                diag);
  ASSERT_TRUE(m.has_value());
  ASSERT_EQ(diag.warnings.size(), 1u);
  EXPECT_EQ(format_diagnostic(diag.warnings[0]),
            "t.bvh:8:9: warning: 'Frames: 0': no motion; the skeleton stands at its OFFSETs");
}

const std::string kHead = "HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zrotation\n}\nMOTION\n";

TEST(BvhParser, AFrameOfTooFewOrTooManyNumbersIsAnErrorAtItsLine) {
  EXPECT_EQ(first_error(kHead + "Frames: 2\nFrame Time: 0.1\n1 2 3\n  4 5\n"),
            "t.bvh:11:3: error: expected 3 numbers in frame 1 (line 11), found 2");
  EXPECT_EQ(first_error(kHead + "Frames: 2\nFrame Time: 0.1\n1 2 3 4\n5 6 7\n"),
            "t.bvh:10:7: error: expected 3 numbers in frame 0 (line 10), found 4");
  EXPECT_EQ(first_error(kHead + "Frames: 2\r\nFrame Time: 0.1\r\n1 2 3\r\n4\t5 6 7 8\r\n"),
            "t.bvh:11:7: error: expected 3 numbers in frame 1 (line 11), found 5");
}

TEST(BvhParser, FewerFrameLinesThanFramesSaysIsAnError) {
  EXPECT_EQ(first_error(kHead + "Frames: 3\nFrame Time: 0.1\n1 2 3\n4 5 6\n"),
            "t.bvh:12:1: error: expected 3 frames ('Frames:' at 8:1), found 2: the file ends");
  // An absurd count: refused the same way, nothing allocated for it.
  EXPECT_EQ(first_error(kHead + "Frames: 1000000000000\nFrame Time: 0.1\n1 2 3\n"),
            "t.bvh:11:1: error: expected 1000000000000 frames ('Frames:' at 8:1), found 1: the file ends");
  const std::string huge = first_error(kHead + "Frames: 1e300\nFrame Time: 0.1\n1 2 3\n");
  EXPECT_EQ(huge.substr(0, 30), "t.bvh:11:1: error: expected 1e");
  EXPECT_NE(huge.find("frames ('Frames:' at 8:1), found 1: the file ends"), std::string::npos) << huge;
}

TEST(BvhParser, BadChannelsAreErrorsAtTheirWord) {
  auto with_channels = [](const std::string& line) {
    return "HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS " + line + "\n}\nMOTION\nFrames: 0\nFrame Time: 1\n";
  };
  EXPECT_EQ(first_error(with_channels("2 Xposition Wrotation")),
            "t.bvh:5:23: error: expected a channel name (Xposition, Yposition, Zposition, Xrotation, Yrotation or "
            "Zrotation) as channel 2 of 2 of joint 'r', found 'Wrotation'");
  EXPECT_EQ(first_error(with_channels("1000000 Xposition")),
            "t.bvh:5:11: error: expected a channel count from 0 to 6 after 'CHANNELS', found '1000000'");
  EXPECT_EQ(first_error(with_channels("7 Xposition")),
            "t.bvh:5:11: error: expected a channel count from 0 to 6 after 'CHANNELS', found '7'");
  EXPECT_EQ(first_error(with_channels("2.5 Xposition")),
            "t.bvh:5:11: error: expected a channel count from 0 to 6 after 'CHANNELS', found '2.5'");
  EXPECT_EQ(first_error(with_channels("2 Xrotation Xrotation")),
            "t.bvh:5:23: error: expected each channel once in joint 'r', found 'Xrotation' again (first at 5:13)");
  EXPECT_EQ(first_error(with_channels("3 Xrotation Yrotation\n}")),
            "t.bvh:6:1: error: expected a channel name (Xposition, Yposition, Zposition, Xrotation, Yrotation or "
            "Zrotation) as channel 3 of 3 of joint 'r', found '}'");
}

TEST(BvhParser, NonFiniteNumbersAreErrors) {
  EXPECT_EQ(first_error(kHead + "Frames: 1\nFrame Time: 0.1\n1 nan 3\n"),
            "t.bvh:10:3: error: expected a finite number as value 2 of frame 0, found 'nan' (NaN, infinity and "
            "overflowing values are not allowed)");
  EXPECT_EQ(first_error(kHead + "Frames: 1\nFrame Time: 0.1\n1 1e999 3\n"),
            "t.bvh:10:3: error: expected a finite number as value 2 of frame 0, found '1e999' (NaN, infinity and "
            "overflowing values are not allowed)");
  EXPECT_EQ(first_error(kHead + "Frames: 1\nFrame Time: 0.1\n1 x 3\n"),
            "t.bvh:10:3: error: expected a number as value 2 of frame 0, found 'x'");
  EXPECT_EQ(first_error("HIERARCHY\nROOT r\n{\n OFFSET 0 inf 0\n}\nMOTION\nFrames: 0\nFrame Time: 1\n"),
            "t.bvh:4:11: error: expected a finite number as the second value of 'OFFSET' (X Y Z), found 'inf' (NaN, "
            "infinity and overflowing values are not allowed)");
}

TEST(BvhParser, AMalformedHierarchyIsAnErrorAtItsPlace) {
  EXPECT_EQ(first_error("HIERARCHY\nROOT r\n{\n CHANNELS 0\n}\nMOTION\nFrames: 0\nFrame Time: 1\n"),
            "t.bvh:5:1: error: expected 'OFFSET X Y Z' in joint 'r' opened at 2:1, found '}'");
  EXPECT_EQ(first_error("HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n End Site\n {\n }\n}\nMOTION\n"),
            "t.bvh:7:2: error: expected 'OFFSET X Y Z' in the End Site opened at 5:2, found '}'");
  EXPECT_EQ(first_error("HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n JOINT c\n {\n  OFFSET 1 0 0\n }\n"),
            "t.bvh:9:1: error: expected '}' to close joint 'r' opened at 2:1, found end of file");
  EXPECT_EQ(first_error("HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n ROTATION 1 2 3\n}\n"),
            "t.bvh:5:2: error: expected 'OFFSET', 'CHANNELS', 'JOINT', 'End Site' or '}' in joint 'r' opened at 2:1, "
            "found 'ROTATION'");
  EXPECT_EQ(first_error("HIERARCHY\nROOT\n{\n OFFSET 0 0 0\n}\n"),
            "t.bvh:3:1: error: expected a joint name after 'ROOT', found '{'");
  EXPECT_EQ(first_error("HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n}\n"),
            "t.bvh:6:1: error: expected 'MOTION' after the hierarchy, found end of file");
  EXPECT_EQ(first_error("HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n}\nMOTION\nFrames: 1\nFrame Time: 0\n"),
            "t.bvh:8:13: error: expected a positive frame time (seconds) after 'Frame Time:', found '0'");
  EXPECT_EQ(first_error("HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n}\nMOTION\nFrame Time: 0.1\n"),
            "t.bvh:7:1: error: expected 'Frames: N' after 'MOTION', found 'Frame'");
  EXPECT_EQ(first_error("HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n}\nMOTION\nFrames: -1\n"),
            "t.bvh:7:9: error: expected a whole number of frames after 'Frames:', found '-1'");
  EXPECT_EQ(first_error("HIERARCHY\nMOTION\n"), "t.bvh:2:1: error: expected 'ROOT NAME {' before 'MOTION', found 'MOTION'");
  EXPECT_EQ(first_error("HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n OFFSET 0 0 0\n}\n"),
            "t.bvh:5:2: error: expected one OFFSET in joint 'r', found a second (the first at 4:2)");
}

TEST(BvhImport, TheRealFilesLoad) {
  struct Real {
    const char* name;
    size_t joints, channels, frames;
    double frame_time;
  };
  // Counts from grep and awk over the files: ROOT/JOINT lines, the sum of
  // CHANNELS counts, the lines after 'Frame Time:'.
  for (const Real& r : {Real{"walk01.bvh", 19, 60, 101, 0.0416667}, Real{"bvh_test2.bvh", 23, 72, 61, 0.008333},
                        Real{"test_simple.bvh", 2, 9, 2, 0.033333333}}) {
    Diagnostics diag;
    std::optional<MotionCapture> m = load_motion_capture(data_file(r.name), {}, {}, diag);
    ASSERT_TRUE(m.has_value()) << r.name << ": " << (diag.errors.empty() ? "" : format_diagnostic(diag.errors[0]));
    EXPECT_TRUE(diag.warnings.empty()) << format_diagnostic(diag.warnings[0]);
    EXPECT_EQ(m->skeleton.joints.size(), r.joints) << r.name;
    EXPECT_EQ(m->animation.sampled->targets.size(), r.channels) << r.name;
    EXPECT_EQ(m->animation.sampled->frame_count, r.frames) << r.name;
    EXPECT_EQ(m->animation.sampled->frame_time, r.frame_time) << r.name;
    EXPECT_EQ(m->skeleton.shape, JointShape::kBones) << r.name;
    EXPECT_NE(m->skeleton.source_hash, 0u);
  }
  // walk01's root: position channels replace its OFFSET (0 103.511 0), so
  // frame 0 stands at its first three numbers, not 103.511 higher.
  Diagnostics diag;
  const MotionCapture walk = *load_motion_capture(data_file("walk01.bvh"), {}, {}, diag);
  const glm::dvec3 hips = pivot(world_at(walk, 0)[0]);
  EXPECT_NEAR(hips.x, -9.23872e-007, 1e-15);
  EXPECT_DOUBLE_EQ(hips.y, 103.511);
  EXPECT_EQ(walk.skeleton.joints[0].rotation_order, RotationOrder::kZXY);
  const MotionCapture test2 = *load_motion_capture(data_file("bvh_test2.bvh"), {}, {}, diag);
  EXPECT_EQ(test2.skeleton.joints[1].rotation_order, RotationOrder::kYXZ);
  EXPECT_EQ(test2.skeleton.joints[1].name, "Chest");
}

}  // namespace
}  // namespace skel
