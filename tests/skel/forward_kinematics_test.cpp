// Tests of skel/forward_kinematics. Expected values never come from the
// library's own matrix code: local matrices are checked against
// T(offset)·Rz·Ry·Rx built here from Rodrigues axis-angle matrices and
// against rotations of basis vectors worked out by hand; test.skel's world
// matrices against closed forms derived by hand; dragon.skel's deepest chains
// against rigid transforms composed with quaternions from the offsets and
// poses read off the file; a 100,000-deep chain against the sum of its
// offsets and against the closed form of a regular polygon; a pose with
// DOF edits and a moved root against hand-worked matrices, the skeleton
// left as it was. Box corners, all_box_corners, skeleton_bounds and Bounds
// are covered too.
#include "skel/forward_kinematics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include "skel/skel_parser.h"
#include "tests/test_support.h"

namespace skel {
namespace {

constexpr double kPi = std::numbers::pi;

using test_support::all_messages;
using test_support::data_file;

Skeleton load_sample(const char* name) {
  Diagnostics diag;
  const auto s = load_skeleton(data_file(name), LoadOptions{}, diag);
  EXPECT_TRUE(s.has_value()) << all_messages(diag);
  return s.value_or(Skeleton{});
}

Skeleton build_text(const std::string& text) {
  Diagnostics diag;
  const auto file = parse_skel(text, "in.skel", diag);
  EXPECT_TRUE(file.has_value()) << all_messages(diag);
  if (!file) return {};
  const auto s = build_skeleton(*file, diag);
  EXPECT_TRUE(s.has_value()) << all_messages(diag);
  return s.value_or(Skeleton{});
}

// ---- Independent 4x4 matrices, row-major: m[row][col]; no glm involved.

struct M4 {
  double m[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
};

M4 mul(const M4& a, const M4& b) {
  M4 r;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a.m[i][k] * b.m[k][j];
      r.m[i][j] = s;
    }
  }
  return r;
}

M4 translation(double x, double y, double z) {
  M4 r;
  r.m[0][3] = x;
  r.m[1][3] = y;
  r.m[2][3] = z;
  return r;
}

// Rodrigues: R = cos·I + (1 - cos)·a·aᵀ + sin·[a]×, for a unit axis a.
M4 axis_angle(double ax, double ay, double az, double angle) {
  const double c = std::cos(angle), s = std::sin(angle), t = 1 - c;
  const double a[3] = {ax, ay, az};
  const double cross[3][3] = {{0, -az, ay}, {az, 0, -ax}, {-ay, ax, 0}};
  M4 r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r.m[i][j] = (i == j ? c : 0) + t * a[i] * a[j] + s * cross[i][j];
  }
  return r;
}

// T(offset + t) · Rz · Ry · Rx for the given DOF values.
M4 expected_local(const glm::dvec3& offset, double rx, double ry, double rz, const glm::dvec3& t = {0, 0, 0}) {
  return mul(mul(mul(translation(offset.x + t.x, offset.y + t.y, offset.z + t.z), axis_angle(0, 0, 1, rz)),
                 axis_angle(0, 1, 0, ry)),
             axis_angle(1, 0, 0, rx));
}

glm::dvec3 apply(const M4& a, double x, double y, double z) {
  const double v[4] = {x, y, z, 1};
  double r[3];
  for (int i = 0; i < 3; ++i) r[i] = a.m[i][0] * v[0] + a.m[i][1] * v[1] + a.m[i][2] * v[2] + a.m[i][3] * v[3];
  return {r[0], r[1], r[2]};
}

// glm is column-major: got[col][row].
::testing::AssertionResult MatNear(const glm::dmat4& got, const M4& want, double tol) {
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      if (!(std::abs(got[c][r] - want.m[r][c]) <= tol)) {
        return ::testing::AssertionFailure() << "row " << r << " col " << c << ": got " << got[c][r] << ", want "
                                             << want.m[r][c];
      }
    }
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult VecNear(const glm::dvec3& got, const glm::dvec3& want, double tol) {
  if (!(std::abs(got.x - want.x) <= tol && std::abs(got.y - want.y) <= tol && std::abs(got.z - want.z) <= tol)) {
    return ::testing::AssertionFailure() << "got (" << got.x << ", " << got.y << ", " << got.z << "), want ("
                                         << want.x << ", " << want.y << ", " << want.z << ")";
  }
  return ::testing::AssertionSuccess();
}

// The local matrix of a joint with all six DOFs active at the given values
// (no clamping): the child of a root, so its offset is the skeleton's.
glm::dmat4 local_at(glm::dvec3 offset, double rx, double ry, double rz, glm::dvec3 t = {0, 0, 0}) {
  Skeleton s;
  s.joints.resize(2);
  s.joints[1].parent = 0;
  s.joints[1].offset = offset;
  for (DofState& d : s.joints[1].dofs) d.active = true;
  Pose p = rest_pose(s);
  p.dofs[1] = {rx, ry, rz, t.x, t.y, t.z};
  return local_from_joint(s, p, 1);
}

glm::dvec3 rotate_dir(const glm::dmat4& m, glm::dvec3 v) { return glm::dvec3(m * glm::dvec4(v, 0.0)); }

// --------------------------------------------------------- local_from_joint

TEST(LocalFromJoint, ZeroPoseAndOffsetIsTheIdentity) {
  EXPECT_TRUE(MatNear(local_at({}, 0, 0, 0), M4{}, 0.0));
}

TEST(LocalFromJoint, EqualsTranslationTimesRzRyRxBuiltIndependently) {
  const struct {
    glm::dvec3 offset;
    double x, y, z;
  } kCases[] = {{{0, 0, 0}, 0.3, 0, 0},       {{0, 0, 0}, 0, -0.7, 0},     {{0, 0, 0}, 0, 0, 1.1},
                {{1, 2, 3}, 0.3, -0.7, 1.1},  {{-0.1, -0.3, 0}, -2, 1, 2}, {{0.5, 0, -4}, 3.0, 2.5, -2.9},
                {{0, 0.3, 0}, -0.41, 0.5, -0.87}};
  for (const auto& c : kCases) {
    SCOPED_TRACE(testing::Message() << "pose " << c.x << " " << c.y << " " << c.z);
    EXPECT_TRUE(MatNear(local_at(c.offset, c.x, c.y, c.z),
                        expected_local(c.offset, c.x, c.y, c.z), 1e-12));
  }
}

TEST(LocalFromJoint, EachAxisTurnsRightHanded) {
  const double q = kPi / 2;
  // Rx(90°) takes y to z, Ry(90°) takes z to x, Rz(90°) takes x to y.
  EXPECT_TRUE(VecNear(rotate_dir(local_at({}, q, 0, 0), {0, 1, 0}), {0, 0, 1}, 1e-12));
  EXPECT_TRUE(VecNear(rotate_dir(local_at({}, 0, q, 0), {0, 0, 1}), {1, 0, 0}, 1e-12));
  EXPECT_TRUE(VecNear(rotate_dir(local_at({}, 0, 0, q), {1, 0, 0}), {0, 1, 0}, 1e-12));
}

TEST(LocalFromJoint, RotatesAboutXFirstThenYThenZ) {
  const double q = kPi / 2;
  // y --Rx--> z --Ry--> x. (With y applied first, y would stay y, then go to z.)
  EXPECT_TRUE(VecNear(rotate_dir(local_at({}, q, q, 0), {0, 1, 0}), {1, 0, 0}, 1e-12));
  // z --Ry--> x --Rz--> y. (With z applied first: z stays z, then goes to x.)
  EXPECT_TRUE(VecNear(rotate_dir(local_at({}, 0, q, q), {0, 0, 1}), {0, 1, 0}, 1e-12));
  // y --Rx--> z --Ry--> x --Rz--> y.
  EXPECT_TRUE(VecNear(rotate_dir(local_at({}, q, q, q), {0, 1, 0}), {0, 1, 0}, 1e-12));
  // x --Rx--> x --Ry--> -z --Rz--> -z.
  EXPECT_TRUE(VecNear(rotate_dir(local_at({}, q, q, q), {1, 0, 0}), {0, 0, -1}, 1e-12));
}

TEST(LocalFromJoint, OffsetIsATranslationAfterTheRotation) {
  const glm::dmat4 m = local_at({1, 2, 3}, 0.4, -1.2, 2.0);
  // The pivot (the joint's origin) lands on the offset whatever the pose.
  EXPECT_TRUE(VecNear(glm::dvec3(m * glm::dvec4(0, 0, 0, 1)), {1, 2, 3}, 1e-12));
  EXPECT_EQ(m[0][3], 0.0);
  EXPECT_EQ(m[1][3], 0.0);
  EXPECT_EQ(m[2][3], 0.0);
  EXPECT_EQ(m[3][3], 1.0);
}

TEST(LocalFromJoint, TranslationDofsAddToTheOffset) {
  {  // A prismatic joint built from text: T(offset + t), no rotation.
    const Skeleton s = build_text("prismaticjoint p { offset 1 0 0 activateDOF TransY pose 0 0.25 0 }");
    ASSERT_EQ(s.joints.size(), 1u);
    EXPECT_TRUE(MatNear(local_from_joint(s, rest_pose(s), 0), translation(1, 0.25, 0), 1e-15));
  }
  {  // A free joint: T(offset + t) · Rz · Ry · Rx.
    EXPECT_TRUE(MatNear(local_at({1, 2, 3}, 0.2, 0.3, 0.4, {0.5, -1, 2}),
                        expected_local({1, 2, 3}, 0.2, 0.3, 0.4, {0.5, -1, 2}), 1e-12));
  }
  {  // A fixed joint: T(offset) whatever pose was written.
    const Skeleton s = build_text("fixedjoint f { offset 0 2 0 pose 1 1 1 }");
    ASSERT_EQ(s.joints.size(), 1u);
    EXPECT_TRUE(MatNear(local_from_joint(s, rest_pose(s), 0), translation(0, 2, 0), 0.0));
  }
}

TEST(LocalFromJoint, TheFirstRootTakesItsOffsetFromThePose) {
  const Skeleton s = build_text("balljoint r { offset 1 2 3 balljoint c { offset 0 1 0 } }");
  ASSERT_EQ(s.joints.size(), 2u);
  Pose p = rest_pose(s);
  EXPECT_TRUE(VecNear(p.root_offset, {1, 2, 3}, 0.0));  // the rest pose has the file's
  p.root_offset = {-4, 5, 0.5};
  EXPECT_TRUE(MatNear(local_from_joint(s, p, 0), translation(-4, 5, 0.5), 0.0));
  // A child keeps its own offset: only the root moves.
  EXPECT_TRUE(MatNear(local_from_joint(s, p, 1), translation(0, 1, 0), 0.0));
}

// -------------------------------------------------------- test.skel by hand

// World matrices of test.skel worked out by hand. The root turns by θ = 0.1
// about y, Ry(θ) = [[c 0 s] [0 1 0] [-s 0 c]]; no other joint turns except
// knee_r, whose clamped pose is x = -2, so W = Ry(θ) · T(0.1, -0.6, 0) · Rx(-2).
struct TestSkelByHand {
  double c = std::cos(0.1), s = std::sin(0.1);
  double c2 = std::cos(2.0), s2 = std::sin(2.0);

  // Ry(θ) with the translation column p.
  M4 ry_at(glm::dvec3 p) const {
    M4 m;
    m.m[0][0] = c;  m.m[0][2] = s;
    m.m[2][0] = -s; m.m[2][2] = c;
    m.m[0][3] = p.x; m.m[1][3] = p.y; m.m[2][3] = p.z;
    return m;
  }
  M4 root() const { return ry_at({0, 0, 0}); }
  M4 head() const { return ry_at({0, 0.3, 0}); }                // Ry·(0, 0.3, 0)
  M4 hip_l() const { return ry_at({-0.1 * c, -0.3, 0.1 * s}); }  // Ry·(-0.1, -0.3, 0)
  M4 knee_l() const { return ry_at({-0.1 * c, -0.6, 0.1 * s}); } // Ry·(-0.1, -0.6, 0)
  M4 hip_r() const { return ry_at({0.1 * c, -0.3, -0.1 * s}); }  // Ry·(0.1, -0.3, 0)
  M4 knee_r() const {
    // Columns of Ry(θ)·Rx(-2): Rx(-2) has columns (1,0,0), (0,c2,-s2), (0,s2,c2).
    M4 m = ry_at({0.1 * c, -0.6, -0.1 * s});
    m.m[0][0] = c;  m.m[0][1] = -s2 * s; m.m[0][2] = c2 * s;
    m.m[1][0] = 0;  m.m[1][1] = c2;      m.m[1][2] = s2;
    m.m[2][0] = -s; m.m[2][1] = -s2 * c; m.m[2][2] = c2 * c;
    return m;
  }
  std::vector<M4> all() const { return {root(), head(), hip_l(), knee_l(), hip_r(), knee_r()}; }
};

TEST(WorldFromJoints, TestSkelMatchesHandWorkedMatrices) {
  const Skeleton s = load_sample("test.skel");
  ASSERT_EQ(s.joints.size(), 6u);
  const std::vector<glm::dmat4> w = world_from_joints(s, rest_pose(s));
  ASSERT_EQ(w.size(), 6u);
  const std::vector<M4> want = TestSkelByHand{}.all();
  for (int i = 0; i < 6; ++i) EXPECT_TRUE(MatNear(w[i], want[i], 1e-12)) << s.joints[i].name;
}

TEST(WorldFromJoints, TestSkelHipPivotsTurnWithTheRoot) {
  const Skeleton s = load_sample("test.skel");
  ASSERT_EQ(s.joints.size(), 6u);
  const std::vector<glm::dmat4> w = world_from_joints(s, rest_pose(s));
  const double c = std::cos(0.1), sn = std::sin(0.1);
  EXPECT_TRUE(VecNear(glm::dvec3(w[2][3]), {-0.1 * c, -0.3, 0.1 * sn}, 1e-12));  // hip_l
  EXPECT_TRUE(VecNear(glm::dvec3(w[4][3]), {0.1 * c, -0.3, -0.1 * sn}, 1e-12));  // hip_r
  // Both hips stay 0.1 from the spine axis (y), as a rotation about y keeps distances to it.
  EXPECT_NEAR(std::hypot(w[2][3].x, w[2][3].z), 0.1, 1e-12);
}

TEST(WorldFromJoints, TestSkelRightShinPointsWhereTheClampedKneeSendsIt) {
  const Skeleton s = load_sample("test.skel");
  ASSERT_EQ(s.joints.size(), 6u);
  const std::vector<glm::dmat4> w = world_from_joints(s, rest_pose(s));
  // The shin runs along the knee's local -y. Bent by x = -2 (not the written -3):
  // Rx(-2)·(0,-1,0) = (0, -cos 2, sin 2), then turned by the root's Ry(0.1).
  const double c = std::cos(0.1), sn = std::sin(0.1);
  const glm::dvec3 shin_local(0, -std::cos(2.0), std::sin(2.0));
  const glm::dvec3 shin(c * shin_local.x + sn * shin_local.z, shin_local.y, -sn * shin_local.x + c * shin_local.z);
  EXPECT_TRUE(VecNear(rotate_dir(w[5], {0, -1, 0}), shin, 1e-12));
}

// Skeletons are compared field by field: the pose must leave them alone.
void expect_same_skeleton(const Skeleton& a, const Skeleton& b) {
  ASSERT_EQ(a.joints.size(), b.joints.size());
  for (size_t i = 0; i < a.joints.size(); ++i) {
    const Joint &x = a.joints[i], &y = b.joints[i];
    EXPECT_EQ(x.offset, y.offset) << i;
    EXPECT_EQ(x.parent, y.parent) << i;
    for (int d = 0; d < kDofCount; ++d) {
      EXPECT_EQ(x.dofs[d].written, y.dofs[d].written) << i << " " << d;
      EXPECT_EQ(x.dofs[d].active, y.dofs[d].active) << i << " " << d;
      EXPECT_EQ(x.dofs[d].min, y.dofs[d].min) << i << " " << d;
      EXPECT_EQ(x.dofs[d].max, y.dofs[d].max) << i << " " << d;
    }
  }
}

TEST(WorldFromJoints, TestSkelWithEditedDofsMatchesHandWorkedMatrices) {
  const Skeleton s = load_sample("test.skel");
  ASSERT_EQ(s.joints.size(), 6u);
  const Skeleton before = s;
  // knee_l bent by a = 0.8 about x: W = Ry(θ) · T(-0.1, -0.6, 0) · Rx(a), and
  // Ry(θ)·Rx(a) = [[c, s·sin a, s·cos a], [0, cos a, -sin a], [-s, c·sin a, c·cos a]].
  // knee_r asked for x = 5 is clamped to its limit 0 and no longer bends.
  Pose p = rest_pose(s);
  set_dof(p, s, 3, kRotX, 0.8);
  set_dof(p, s, 5, kRotX, 5.0);
  const std::vector<glm::dmat4> w = world_from_joints(s, p);
  const TestSkelByHand h;
  const double ca = std::cos(0.8), sa = std::sin(0.8);
  M4 knee_l = h.knee_l();
  knee_l.m[0][0] = h.c;  knee_l.m[0][1] = h.s * sa; knee_l.m[0][2] = h.s * ca;
  knee_l.m[1][0] = 0;    knee_l.m[1][1] = ca;       knee_l.m[1][2] = -sa;
  knee_l.m[2][0] = -h.s; knee_l.m[2][1] = h.c * sa; knee_l.m[2][2] = h.c * ca;
  const M4 knee_r = h.ry_at({0.1 * h.c, -0.6, -0.1 * h.s});
  const std::vector<M4> want = {h.root(), h.head(), h.hip_l(), knee_l, h.hip_r(), knee_r};
  for (int i = 0; i < 6; ++i) EXPECT_TRUE(MatNear(w[i], want[i], 1e-12)) << s.joints[i].name;
  expect_same_skeleton(s, before);
  // The rest pose is still what the file gives.
  EXPECT_TRUE(MatNear(world_from_joints(s, rest_pose(s))[3], h.knee_l(), 1e-12));
}

TEST(WorldFromJoints, AMovedRootMovesEveryPivotByTheSameAmount) {
  const Skeleton s = load_sample("test.skel");
  const Pose rest = rest_pose(s);
  Pose p = rest;
  p.root_offset = {1, 2, 3};
  const std::vector<glm::dmat4> w0 = world_from_joints(s, rest), w1 = world_from_joints(s, p);
  ASSERT_EQ(w1.size(), 6u);
  for (size_t i = 0; i < 6; ++i) {
    EXPECT_TRUE(VecNear(glm::dvec3(w1[i][3]), glm::dvec3(w0[i][3]) + glm::dvec3(1, 2, 3), 1e-12)) << i;
    EXPECT_TRUE(VecNear(rotate_dir(w1[i], {0, 1, 0}), rotate_dir(w0[i], {0, 1, 0}), 1e-15)) << i;
  }
}

TEST(BoxCornersWorld, AreTheWorldMatrixTimesEachCornerInBitOrder) {
  const Skeleton s = load_sample("test.skel");
  ASSERT_EQ(s.joints.size(), 6u);
  const std::vector<glm::dmat4> w = world_from_joints(s, rest_pose(s));
  const M4 knee = TestSkelByHand{}.knee_r();
  const std::array<glm::dvec3, 8> corners = box_corners_world(s.joints[5], w[5]);
  // knee_r's box: [-0.05, 0.05] × [-0.3, 0] × [-0.05, 0.05].
  for (int k = 0; k < 8; ++k) {
    const double x = (k & 1) ? 0.05 : -0.05;
    const double y = (k & 2) ? 0.0 : -0.3;
    const double z = (k & 4) ? 0.05 : -0.05;
    EXPECT_TRUE(VecNear(corners[k], apply(knee, x, y, z), 1e-12)) << "corner " << k;
  }
}

TEST(BoxCornersWorld, OfAnUnturnedJointAreTheBoxMovedByItsPivot) {
  Joint j;
  j.box_min = {-1, -2, -3};
  j.box_max = {4, 5, 6};
  glm::dmat4 w(1.0);
  w[3] = glm::dvec4(10, 20, 30, 1);
  const std::array<glm::dvec3, 8> c = box_corners_world(j, w);
  EXPECT_EQ(c[0], glm::dvec3(9, 18, 27));
  EXPECT_EQ(c[1], glm::dvec3(14, 18, 27));
  EXPECT_EQ(c[2], glm::dvec3(9, 25, 27));
  EXPECT_EQ(c[4], glm::dvec3(9, 18, 36));
  EXPECT_EQ(c[7], glm::dvec3(14, 25, 36));
}

TEST(AllBoxCorners, ListsEightCornersPerJointInJointOrder) {
  const Skeleton s = load_sample("test.skel");
  ASSERT_EQ(s.joints.size(), 6u);
  const std::vector<glm::dmat4> w = world_from_joints(s, rest_pose(s));
  const std::vector<glm::dvec3> all = all_box_corners(s, w);
  ASSERT_EQ(all.size(), 48u);
  const std::vector<M4> hand = TestSkelByHand{}.all();
  for (int i = 0; i < 6; ++i) {
    const Joint& j = s.joints[i];
    for (int k = 0; k < 8; ++k) {
      const glm::dvec3 corner((k & 1) ? j.box_max.x : j.box_min.x, (k & 2) ? j.box_max.y : j.box_min.y,
                              (k & 4) ? j.box_max.z : j.box_min.z);
      EXPECT_TRUE(VecNear(all[8 * i + k], apply(hand[i], corner.x, corner.y, corner.z), 1e-12)) << i << " " << k;
    }
  }
}

TEST(SkeletonBounds, TestSkelIsTheTightBoxAroundEveryCorner) {
  const Skeleton s = load_sample("test.skel");
  ASSERT_EQ(s.joints.size(), 6u);
  const std::vector<glm::dmat4> w = world_from_joints(s, rest_pose(s));
  const Bounds b = skeleton_bounds(s, w);
  ASSERT_FALSE(b.empty());
  // The tight box around the hand-computed corners.
  glm::dvec3 lo(1e9), hi(-1e9);
  const std::vector<M4> hand = TestSkelByHand{}.all();
  for (int i = 0; i < 6; ++i) {
    const Joint& j = s.joints[i];
    for (int k = 0; k < 8; ++k) {
      const glm::dvec3 p = apply(hand[i], (k & 1) ? j.box_max.x : j.box_min.x, (k & 2) ? j.box_max.y : j.box_min.y,
                                 (k & 4) ? j.box_max.z : j.box_min.z);
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], p[a]);
        hi[a] = std::max(hi[a], p[a]);
      }
    }
  }
  EXPECT_TRUE(VecNear(b.min, lo, 1e-12));
  EXPECT_TRUE(VecNear(b.max, hi, 1e-12));
  // A turn about y keeps heights: the top is the head box's (pivot 0.3 plus
  // 0.2), the bottom the left shin box's (pivot -0.6 minus 0.3); the bent
  // right shin stays above it.
  EXPECT_NEAR(b.max.y, 0.5, 1e-12);
  EXPECT_NEAR(b.min.y, -0.9, 1e-12);
}

TEST(SkeletonBounds, ContainsEveryCornerOfDragon) {
  const Skeleton s = load_sample("dragon.skel");
  ASSERT_EQ(s.joints.size(), 81u);
  const std::vector<glm::dmat4> w = world_from_joints(s, rest_pose(s));
  const Bounds b = skeleton_bounds(s, w);
  const std::vector<glm::dvec3> corners = all_box_corners(s, w);
  ASSERT_EQ(corners.size(), 81u * 8u);
  int outside = 0;
  glm::dvec3 lo(1e9), hi(-1e9);
  for (const glm::dvec3& p : corners) {
    for (int a = 0; a < 3; ++a) {
      outside += p[a] < b.min[a] || p[a] > b.max[a];
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  }
  EXPECT_EQ(outside, 0);
  EXPECT_EQ(b.min, lo);  // and no larger than needed
  EXPECT_EQ(b.max, hi);
}

// ------------------------------------------------- dragon.skel, quaternions

// A rigid transform as a unit quaternion and a translation:
// x ↦ q·x + t; composition (a∘b)(x) = a(b(x)).
struct Rigid {
  glm::dquat q = glm::dquat(1, 0, 0, 0);
  glm::dvec3 t = {0, 0, 0};
};

Rigid compose(const Rigid& a, const Rigid& b) { return {a.q * b.q, a.t + a.q * b.t}; }

// A joint's local transform: turn about x, then y, then z; then move by offset.
Rigid local_rigid(glm::dvec3 offset, glm::dvec3 pose) {
  const glm::dquat qx = glm::angleAxis(pose.x, glm::dvec3(1, 0, 0));
  const glm::dquat qy = glm::angleAxis(pose.y, glm::dvec3(0, 1, 0));
  const glm::dquat qz = glm::angleAxis(pose.z, glm::dvec3(0, 0, 1));
  return {qz * qy * qx, offset};
}

::testing::AssertionResult RigidNear(const glm::dmat4& got, const Rigid& want, double tol) {
  const glm::dvec3 axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int c = 0; c < 3; ++c) {
    const glm::dvec3 col = want.q * axes[c];
    if (auto r = VecNear(glm::dvec3(got[c]), col, tol); !r) return r << " (column " << c << ")";
    if (got[c][3] != 0.0) return ::testing::AssertionFailure() << "bottom row not 0 in column " << c;
  }
  if (auto r = VecNear(glm::dvec3(got[3]), want.t, tol); !r) return r << " (translation)";
  return ::testing::AssertionSuccess();
}

struct ChainLink {
  int index;  // position in the file
  const char* name;
  glm::dvec3 offset;
  glm::dvec3 pose;  // all inside their limits in the file
};

// Composes a chain root-first with quaternions and checks every link's
// world matrix, and that each link is the next one's parent.
void check_chain(const Skeleton& s, const std::vector<glm::dmat4>& w, const std::vector<ChainLink>& chain) {
  Rigid world;
  int parent = -1;
  for (const ChainLink& link : chain) {
    SCOPED_TRACE(link.name);
    ASSERT_LT(link.index, static_cast<int>(s.joints.size()));
    const Joint& j = s.joints[link.index];
    ASSERT_EQ(j.name, link.name);
    ASSERT_EQ(j.parent, parent);
    world = compose(world, local_rigid(link.offset, link.pose));
    EXPECT_TRUE(RigidNear(w[link.index], world, 1e-9));
    parent = link.index;
  }
}

TEST(WorldFromJoints, DragonTailTwelveLevelsDownMatchesQuaternionChain) {
  const Skeleton s = load_sample("dragon.skel");
  ASSERT_EQ(s.joints.size(), 81u);
  const std::vector<glm::dmat4> w = world_from_joints(s, rest_pose(s));
  // From dragon.skel: body_1 and its tail chain, the deepest path (depth 12).
  const std::vector<ChainLink> chain = {
      {0, "body_1", {0, 0, 0}, {-0.11, 0, 0}},     {25, "tail_1", {0, 0, 0}, {-0.09, -0.19, 0}},
      {26, "tail_2", {0, 0, -2}, {0.04, -0.35, 0}},  {27, "tail_3", {0, 0, -2}, {-0.08, -0.42, 0}},
      {28, "tail_4", {0, 0, -2}, {0.01, -0.48, 0}},  {29, "tail_5", {0, 0, -2}, {-0.03, -0.28, 0}},
      {30, "tail_6", {0, 0, -2}, {0.02, -0.23, 0}},  {31, "tail_7", {0, 0, -2}, {-0.16, -0.45, 0}},
      {32, "tail_8", {0, 0, -2}, {-0.05, -0.35, 0}}, {33, "tail_9", {0, 0, -2}, {0, -0.25, 0}},
      {34, "tail_10", {0, 0, -2}, {0, -0.29, 0}},    {35, "tail_11", {0, 0, -2}, {0, -0.3, 0}},
      {36, "tail_12", {0, 0, -2}, {0, -0.29, 0}},
  };
  check_chain(s, w, chain);
  EXPECT_EQ(s.joints[36].depth, 12);
}

TEST(WorldFromJoints, DragonRightHandFingerMatchesQuaternionChain) {
  const Skeleton s = load_sample("dragon.skel");
  ASSERT_EQ(s.joints.size(), 81u);
  const std::vector<glm::dmat4> w = world_from_joints(s, rest_pose(s));
  // The wrist turns about all three axes, so the x-y-z order matters here.
  const std::vector<ChainLink> chain = {
      {0, "body_1", {0, 0, 0}, {-0.11, 0, 0}},
      {1, "shoulder_right_1", {-2, -0.5, 1}, {0, 0, 0.06}},
      {2, "elbow_right_1", {-2, 0, 0}, {0, -0.66, 0.66}},
      {3, "wrist_right_1", {-2, 0, 0}, {-0.41, 0.5, -0.87}},
      {4, "knuckle_1_1_right_1", {-1, 0, -0.5}, {0, -0.66, 0}},
      {5, "knuckle_1_2_right_1", {-0.5, 0, 0}, {0, 0, 0}},
      {6, "knuckle_1_3_right_1", {-0.5, 0, 0}, {0, 0, 0}},
  };
  check_chain(s, w, chain);
}

TEST(BoxCornersWorld, DragonTailTipCornersMatchQuaternionChain) {
  const Skeleton s = load_sample("dragon.skel");
  ASSERT_EQ(s.joints.size(), 81u);
  const std::vector<glm::dmat4> w = world_from_joints(s, rest_pose(s));
  Rigid world = compose(local_rigid({0, 0, 0}, {-0.11, 0, 0}), local_rigid({0, 0, 0}, {-0.09, -0.19, 0}));
  const double kTailPoseX[] = {0.04, -0.08, 0.01, -0.03, 0.02, -0.16, -0.05, 0, 0, 0, 0};
  const double kTailPoseY[] = {-0.35, -0.42, -0.48, -0.28, -0.23, -0.45, -0.35, -0.25, -0.29, -0.3, -0.29};
  for (int k = 0; k < 11; ++k) world = compose(world, local_rigid({0, 0, -2}, {kTailPoseX[k], kTailPoseY[k], 0}));
  // tail_12's box: boxmin -0.05 -1 -2, boxmax 0.05 -0.6 0.
  const std::array<glm::dvec3, 8> c = box_corners_world(s.joints[36], w[36]);
  for (int k = 0; k < 8; ++k) {
    const glm::dvec3 local((k & 1) ? 0.05 : -0.05, (k & 2) ? -0.6 : -1.0, (k & 4) ? 0.0 : -2.0);
    EXPECT_TRUE(VecNear(c[k], world.q * local + world.t, 1e-9)) << "corner " << k;
  }
}

// ------------------------------------------------------ other skeletons

TEST(WorldFromJoints, EachRootOfAForestStartsFromTheIdentity) {
  const Skeleton s = build_text(
      "balljoint a { offset 1 0 0 pose 0 0 1.5 balljoint a1 { offset 0 1 0 } }\n"
      "balljoint b { offset 0 0 5 pose 0.5 0 0 }");
  ASSERT_EQ(s.joints.size(), 3u);
  const std::vector<glm::dmat4> w = world_from_joints(s, rest_pose(s));
  EXPECT_TRUE(MatNear(w[2], expected_local({0, 0, 5}, 0.5, 0, 0), 1e-12));
  EXPECT_TRUE(MatNear(w[1], mul(expected_local({1, 0, 0}, 0, 0, 1.5), translation(0, 1, 0)), 1e-12));
}

TEST(WorldFromJoints, HundredThousandDeepChainPivotsAreTheSumsOfOffsets) {
  constexpr int kDepth = 100000;
  std::string text;
  for (int i = 0; i < kDepth; ++i) text += "balljoint j{offset 0 1 0\n";
  text.append(kDepth, '}');
  const Skeleton s = build_text(text);
  ASSERT_EQ(s.joints.size(), size_t{kDepth});
  const std::vector<glm::dmat4> w = world_from_joints(s, rest_pose(s));
  ASSERT_EQ(w.size(), size_t{kDepth});
  int wrong = 0;
  for (int i = 0; i < kDepth; ++i) wrong += w[i][3] != glm::dvec4(0, i + 1, 0, 1);  // exact: sums of 1.0
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(w.back()[3].y, 100000.0);
}

TEST(WorldFromJoints, HundredThousandDeepTurningChainClosesARegularPolygon) {
  // Each joint: offset (1, 0, 0) and a turn θ = 2π/N about z. Joint k's pivot
  // is Σ_{i=0..k} (cos iθ, sin iθ) = (1 - e^{i(k+1)θ}) / (1 - e^{iθ}) in the
  // complex plane; the last one returns to the origin.
  constexpr int kDepth = 100000;
  const double theta = 2 * kPi / kDepth;
  char pose[64];
  std::snprintf(pose, sizeof pose, "pose 0 0 %.17g\n", theta);
  std::string text;
  for (int i = 0; i < kDepth; ++i) text += std::string("balljoint j{offset 1 0 0 ") + pose;
  text.append(kDepth, '}');
  const Skeleton s = build_text(text);
  ASSERT_EQ(s.joints.size(), size_t{kDepth});
  const std::vector<glm::dmat4> w = world_from_joints(s, rest_pose(s));
  const std::complex<double> step = std::polar(1.0, theta);
  for (int k : {0, 1, 999, kDepth / 4 - 1, kDepth / 2 - 1, kDepth - 2, kDepth - 1}) {
    SCOPED_TRACE(k);
    const std::complex<double> p = (1.0 - std::polar(1.0, (k + 1) * theta)) / (1.0 - step);
    EXPECT_TRUE(VecNear(glm::dvec3(w[k][3]), {p.real(), p.imag(), 0}, 1e-6));
  }
  EXPECT_TRUE(VecNear(glm::dvec3(w.back()[3]), {0, 0, 0}, 1e-6));
}

// ------------------------------------------------------------------ Bounds

TEST(Bounds, StartsEmptyAndGrowsToHoldEachPoint) {
  Bounds b;
  EXPECT_TRUE(b.empty());
  b.extend({1, 2, 3});
  EXPECT_FALSE(b.empty());
  EXPECT_EQ(b.min, glm::dvec3(1, 2, 3));
  EXPECT_EQ(b.max, glm::dvec3(1, 2, 3));
  b.extend({-1, 5, 0});
  EXPECT_EQ(b.min, glm::dvec3(-1, 2, 0));
  EXPECT_EQ(b.max, glm::dvec3(1, 5, 3));
  EXPECT_EQ(b.center(), glm::dvec3(0, 3.5, 1.5));
  EXPECT_EQ(b.extent(), glm::dvec3(2, 3, 3));
}

}  // namespace
}  // namespace skel
