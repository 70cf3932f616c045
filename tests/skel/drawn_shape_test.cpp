// Tests of skel/drawn_shape and the `orient` keyword: orient parsed row by
// row and turning only the box (corners worked by hand under a known parent
// transform), a matrix that is not a rotation or is a reflection warned at
// its location and left out, the bones a box-less file draws (one per
// child, along its offset; a tip cube on a leaf; none for a zero offset),
// `auto` choosing between them, and the rotation that turns +y onto a bone.
#include "skel/drawn_shape.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <tuple>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include "skel/forward_kinematics.h"
#include "skel/skel_parser.h"
#include "tests/test_support.h"

namespace skel {
namespace {

using test_support::all_messages;

std::optional<Skeleton> build_text(std::string_view text, Diagnostics& diag) {
  const std::optional<SkelFile> file = parse_skel(text, "in.skel", diag);
  if (!file) return std::nullopt;
  return build_skeleton(*file, diag);
}

// The axis-aligned bounds of eight corners.
Bounds bounds_of(const std::array<glm::dvec3, 8>& corners) {
  Bounds b;
  for (const glm::dvec3& c : corners) b.extend(c);
  return b;
}

void expect_bounds(const Bounds& b, glm::dvec3 lo, glm::dvec3 hi, const std::string& what) {
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(b.min[a], lo[a], 1e-12) << what << " min axis " << a;
    EXPECT_NEAR(b.max[a], hi[a], 1e-12) << what << " max axis " << a;
  }
}

// A root at (1, 2, 3) turned a quarter about z; its child 0.5 up the root's
// y, drawn as a thin box 0.4 long on its own y, turned by orient a quarter
// about z (rows 0 -1 0 / 1 0 0 / 0 0 1: x' = -y, y' = x); a grandchild at
// the end of that box's unturned y.
constexpr std::string_view kOrientRig =
    "balljoint root {\n"
    "  offset 1 2 3\n"
    "  pose 0 0 1.5707963267948966\n"
    "  boxmin -0.05 -0.05 -0.05 boxmax 0.05 0.05 0.05\n"
    "  balljoint arm {\n"
    "    offset 0 0.5 0\n"
    "    boxmin -0.01 0 -0.01\n"
    "    boxmax 0.01 0.4 0.01\n"
    "    orient 0 -1 0 1 0 0 0 0 1\n"
    "    balljoint hand { offset 0 0.4 0 }\n"
    "  }\n"
    "}\n";

TEST(Orient, IsReadRowByRowWithNoWarning) {
  Diagnostics diag;
  const std::optional<Skeleton> s = build_text(kOrientRig, diag);
  ASSERT_TRUE(s) << all_messages(diag);
  EXPECT_TRUE(diag.warnings.empty()) << all_messages(diag);
  const glm::dmat3& o = s->joints[1].orient;  // o[column][row]
  EXPECT_EQ(o[0][0], 0);
  EXPECT_EQ(o[1][0], -1);  // row 1: 0 -1 0
  EXPECT_EQ(o[0][1], 1);   // row 2: 1 0 0
  EXPECT_EQ(o[2][2], 1);
  EXPECT_EQ(s->joints[0].orient, glm::dmat3(1.0));
}

TEST(Orient, TurnsTheBoxAboutThePivotByHandWorkedCorners) {
  Diagnostics diag;
  const std::optional<Skeleton> s = build_text(kOrientRig, diag);
  ASSERT_TRUE(s) << all_messages(diag);
  const std::vector<glm::dmat4> w = world_from_joints(*s, rest_pose(*s));
  // Local p = (x, y, z): orient gives (-y, x, z); the offset (-y, x + 0.5, z);
  // the root's quarter turn (-(x + 0.5), -y, z); its offset (0.5 - x, 2 - y, 3 + z).
  const std::array<glm::dvec3, 8> c = box_corners_world(s->joints[1], w[1]);
  for (int k = 0; k < 8; ++k) {
    const glm::dvec3 local((k & 1) ? 0.01 : -0.01, (k & 2) ? 0.4 : 0.0, (k & 4) ? 0.01 : -0.01);
    const glm::dvec3 expected(0.5 - local.x, 2 - local.y, 3 + local.z);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(c[size_t(k)][a], expected[a], 1e-12) << "corner " << k << " axis " << a;
  }
  // The same through the drawn shape and the skeleton's bounds.
  const DrawnShape shape(*s);
  ASSERT_EQ(shape.piece_count(), 3u);
  EXPECT_EQ(piece_corners_world(shape.piece(1), w[1]), c);
  // Nothing else turns: the hand's pivot is the root's turn of (0, 0.9, 0).
  EXPECT_NEAR(w[2][3].x, 1 - 0.9, 1e-12);
  EXPECT_NEAR(w[2][3].y, 2, 1e-12);
  EXPECT_NEAR(w[2][3].z, 3, 1e-12);
}

// One warning at `place` that says `why`, and the box drawn unturned.
::testing::AssertionResult refused_orient(const std::string& text, const std::string& place, const std::string& why) {
  Diagnostics diag;
  const std::optional<Skeleton> s = build_text(text, diag);
  if (!s) return ::testing::AssertionFailure() << "not loaded: " << all_messages(diag);
  if (diag.warnings.size() != 1u) return ::testing::AssertionFailure() << "not one warning: " << all_messages(diag);
  const std::string m = skel::format_diagnostic(diag.warnings[0]);
  if (m.find(place) == std::string::npos || m.find(why) == std::string::npos)
    return ::testing::AssertionFailure() << "want '" << why << "' at " << place << ": " << m;
  if (s->joints[0].orient != glm::dmat3(1.0)) return ::testing::AssertionFailure() << "the matrix was used";
  return ::testing::AssertionSuccess();
}

TEST(Orient, NotARotationIsALocatedWarningAndIsNotUsed) {
  EXPECT_TRUE(refused_orient("balljoint a {\n  orient 2 0 0 0 1 0 0 0 1\n}\n", "in.skel:2:3:", "not a rotation"));
}

TEST(Orient, SkewedColumnsAreNotARotation) {
  EXPECT_TRUE(refused_orient("balljoint a { orient 1 0.1 0 0 1 0 0 0 1 }", "in.skel:1:15:", "perpendicular"));
}

TEST(Orient, AReflectionIsNotARotation) {
  EXPECT_TRUE(refused_orient("balljoint a {\n\n    orient -1 0 0 0 1 0 0 0 1 }", "in.skel:3:5:", "reflection"));
}

TEST(Orient, WithinTheToleranceIsARotation) {
  // Six decimals, as exporters print a turn of 30 degrees about x.
  Diagnostics diag;
  const std::optional<Skeleton> s =
      build_text("balljoint a { orient 1 0 0 0 0.866025 -0.5 0 0.5 0.866025 }", diag);
  ASSERT_TRUE(s) << all_messages(diag);
  EXPECT_TRUE(diag.warnings.empty()) << all_messages(diag);
  EXPECT_NEAR(s->joints[0].orient[1][2], 0.5, 1e-12);  // column 2, row 3
}

TEST(Orient, NineNumbersAreNeeded) {
  Diagnostics diag;
  EXPECT_FALSE(build_text("balljoint a { orient 1 0 0 0 1 0 }", diag));
  ASSERT_EQ(diag.errors.size(), 1u);
  EXPECT_NE(all_messages(diag).find("9 numbers"), std::string::npos) << all_messages(diag);
}

// A box-less file: root with bones up 1 (a), along x 2 (b) and a zero
// offset (z, skipped); a's bone 0.5 along z to the leaf c; b, c, z leaves.
constexpr std::string_view kBoxless =
    "balljoint root {\n"
    "  balljoint a { offset 0 1 0  balljoint c { offset 0 0 0.5 } }\n"
    "  balljoint b { offset 2 0 0 }\n"
    "  balljoint z { offset 0 0 0 }\n"
    "}\n";

TEST(Bones, AFileWithoutBoxesDrawsBonesAlongEachChildOffset) {
  Diagnostics diag;
  const std::optional<Skeleton> s = build_text(kBoxless, diag);
  ASSERT_TRUE(s) << all_messages(diag);
  EXPECT_EQ(s->shape, JointShape::kBones);
  const std::vector<glm::dmat4> w = world_from_joints(*s, rest_pose(*s));
  const DrawnShape shape(*s);
  // root: bones to a and b; a: its bone to c; c, b, z: one tip each.
  ASSERT_EQ(shape.piece_count(), 6u);
  const size_t root = 0, a = 1, z = 4;  // c is 2, b 3
  EXPECT_EQ(shape.first_piece(root), 0u);
  EXPECT_EQ(shape.first_piece(a), 2u);
  EXPECT_EQ(shape.first_piece(z + 1), 6u);
  for (size_t p = 0; p < 6; ++p) EXPECT_EQ(shape.joint_of(p), p < 2 ? root : p - 1) << p;
  auto piece = [&](size_t i) { return bounds_of(piece_corners_world(shape.piece(i), w[shape.joint_of(i)])); };
  // The bone to a: 0.05 of its length 1 on each side, from the pivot up to a.
  expect_bounds(piece(0), {-0.05, 0, -0.05}, {0.05, 1, 0.05}, "root to a");
  // The bone to b lies along x: 2 long, 0.1 on each side.
  expect_bounds(piece(1), {0, -0.1, -0.1}, {2, 0.1, 0.1}, "root to b");
  // a's bone runs from a's pivot (0, 1, 0) 0.5 along z, 0.025 thick.
  expect_bounds(piece(2), {-0.025, 0.975, 0}, {0.025, 1.025, 0.5}, "a to c");
  // Leaves: cubes of half side 0.1 of their offset's length about their pivots...
  expect_bounds(piece(3), {-0.05, 0.95, 0.45}, {0.05, 1.05, 0.55}, "c tip");
  expect_bounds(piece(4), {1.8, -0.2, -0.2}, {2.2, 0.2, 0.2}, "b tip");
  // ...or, with no offset, 0.1 of the mean bone length (1 + 0.5 + 2) / 3.
  const double h = 0.1 * 3.5 / 3;
  expect_bounds(piece(5), {-h, -h, -h}, {h, h, h}, "z tip");
  // The skeleton's bounds are those of what is drawn.
  const Bounds all = skeleton_bounds(*s, w);
  expect_bounds(all, {-h, -0.2, -0.2}, {2.2, 1.05, 0.55}, "all");
  EXPECT_EQ(all_box_corners(*s, w).size(), 6u * 8u);
}

TEST(Bones, AVeryLongBoneIsSizedAsTwoMeanBones) {
  // Four bones 1 long and one 20 long: the mean is 24 / 5 = 4.8, so the
  // long bone is 0.05 · 9.6 = 0.48 thick on each side (not 1), and the
  // tip at its end a cube of half side 0.1 · 9.6 = 0.96 (not 2). The short
  // ones keep 0.05 · 1 and tips of 0.1 · 1.
  Diagnostics diag;
  const std::optional<Skeleton> s = build_text(
      "balljoint r {\n"
      "  balljoint a { offset 0 1 0 } balljoint b { offset 1 0 0 } balljoint c { offset -1 0 0 }\n"
      "  balljoint d { offset 0 0 1 } balljoint wing { offset 0 20 0 }\n"
      "}\n",
      diag);
  ASSERT_TRUE(s) << all_messages(diag);
  ASSERT_EQ(s->shape, JointShape::kBones);
  const std::vector<glm::dmat4> w = world_from_joints(*s, rest_pose(*s));
  const DrawnShape shape(*s);
  // r's five bones (pieces 0..4), then the tips of a, b, c, d, wing.
  ASSERT_EQ(shape.piece_count(), 10u);
  auto piece = [&](size_t i) { return bounds_of(piece_corners_world(shape.piece(i), w[shape.joint_of(i)])); };
  expect_bounds(piece(4), {-0.48, 0, -0.48}, {0.48, 20, 0.48}, "the long bone");
  expect_bounds(piece(0), {-0.05, 0, -0.05}, {0.05, 1, 0.05}, "a short bone");
  expect_bounds(piece(9), {-0.96, 20 - 0.96, -0.96}, {0.96, 20 + 0.96, 0.96}, "the long bone's tip");
  expect_bounds(piece(5), {-0.1, 0.9, -0.1}, {0.1, 1.1, 0.1}, "a short bone's tip");
}

TEST(Bones, OneBoxAnywhereKeepsTheBoxes) {
  Diagnostics diag;
  const std::optional<Skeleton> s =
      build_text("balljoint r { balljoint a { offset 0 1 0 boxmax 0.2 0.2 0.2 } }", diag);
  ASSERT_TRUE(s) << all_messages(diag);
  EXPECT_EQ(s->shape, JointShape::kBoxes);
  const DrawnShape shape(*s);
  ASSERT_EQ(shape.piece_count(), 2u);
  // Joint r draws its default cube, not a bone.
  expect_bounds(bounds_of(piece_corners_world(shape.piece(0), glm::dmat4(1.0))), glm::dvec3(-0.1), glm::dvec3(0.1),
                "r");
}

TEST(Bones, AFileWithNoBoneToDrawKeepsTheBoxes) {
  // No boxes, but every child on its parent's pivot: bones would draw nothing.
  Diagnostics diag;
  const std::optional<Skeleton> s = build_text("balljoint r { balljoint a { } balljoint b { offset 0 0 0 } }", diag);
  ASSERT_TRUE(s) << all_messages(diag);
  EXPECT_EQ(s->shape, JointShape::kBoxes);
}

TEST(Bones, LoadOptionsChooseTheShape) {
  test_support::TempDir dir("drawn_shape_");
  const std::string boxless = dir.file("boxless.skel"), boxed = dir.file("boxed.skel");
  test_support::write_bytes(boxless, std::string(kBoxless));
  test_support::write_bytes(boxed, std::string(kOrientRig));
  for (auto [path, option, expected] :
       {std::tuple{boxless, JointShape::kAuto, JointShape::kBones}, {boxless, JointShape::kBoxes, JointShape::kBoxes},
        {boxed, JointShape::kAuto, JointShape::kBoxes}, {boxed, JointShape::kBones, JointShape::kBones}}) {
    Diagnostics diag;
    LoadOptions o;
    o.shape = option;
    const std::optional<Skeleton> s = load_skeleton(path, o, diag);
    ASSERT_TRUE(s) << all_messages(diag);
    EXPECT_EQ(s->shape, expected) << path << " " << joint_shape_name(option);
  }
}

TEST(Bones, ABonesRigOfBoxesIgnoresOrient) {
  // In bones mode every bone lies along its offset whatever orient says.
  Diagnostics diag;
  std::optional<Skeleton> s = build_text(kOrientRig, diag);
  ASSERT_TRUE(s);
  s->shape = JointShape::kBones;
  const std::vector<glm::dmat4> w = world_from_joints(*s, rest_pose(*s));
  const DrawnShape shape(*s);
  ASSERT_EQ(shape.piece_count(), 3u);  // root to arm, arm to hand, the hand's tip
  // arm to hand: 0.4 along the arm's y, which the root's quarter turn puts
  // along -x: from the arm's pivot (0.5, 2, 3) to (0.1, 2, 3).
  expect_bounds(bounds_of(piece_corners_world(shape.piece(1), w[1])), {0.1, 2 - 0.02, 3 - 0.02},
                {0.5, 2 + 0.02, 3 + 0.02}, "arm to hand");
}

TEST(Bones, RotationFromYTurnsYOntoTheDirection) {
  for (glm::dvec3 d : {glm::dvec3(0, 1, 0), glm::dvec3(0, -1, 0), glm::dvec3(1, 0, 0), glm::dvec3(0, 0, -1),
                       glm::normalize(glm::dvec3(1, 2, 3)), glm::normalize(glm::dvec3(1e-9, -1, 0))}) {
    const glm::dmat3 r = rotation_from_y(d);
    const glm::dvec3 y = r * glm::dvec3(0, 1, 0);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(y[a], d[a], 1e-12) << d.x << "," << d.y << "," << d.z;
    // A rotation: orthonormal columns, determinant +1.
    EXPECT_NEAR(glm::determinant(r), 1.0, 1e-12);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) EXPECT_NEAR(glm::dot(r[i], r[j]), i == j ? 1.0 : 0.0, 1e-12);
  }
}

TEST(Bones, ShapeNamesRoundTrip) {
  for (JointShape s : {JointShape::kAuto, JointShape::kBoxes, JointShape::kBones}) {
    JointShape back = JointShape::kAuto;
    EXPECT_TRUE(parse_joint_shape(joint_shape_name(s), back));
    EXPECT_EQ(back, s);
  }
  JointShape out;
  EXPECT_FALSE(parse_joint_shape("box", out));
}

}  // namespace
}  // namespace skel
