// Tests of skel/pose: the pose as written and the rest pose (clamped, the
// locked DOFs at 0, the root's offset), clamp_pose, set_dof clamping into the
// limits without touching the skeleton, and validate(skeleton, pose) with one
// block per broken rule.
#include "skel/pose.h"

#include <gtest/gtest.h>

#include <array>
#include <limits>
#include <string>

#include "skel/skel_parser.h"
#include "tests/test_support.h"

namespace skel {
namespace {

using test_support::all_messages;

using Dofs = std::array<double, kDofCount>;

Skeleton build_clean(const std::string& text) {
  Diagnostics diag;
  const auto file = parse_skel(text, "in.skel", diag);
  std::optional<Skeleton> s;
  if (file) s = build_skeleton(*file, diag);
  EXPECT_TRUE(s.has_value()) << all_messages(diag);
  EXPECT_TRUE(diag.warnings.empty()) << all_messages(diag);
  return s.value_or(Skeleton{});
}

// A root ball joint with limits on x, and a hinge child that turns about z
// only: its x and y are locked, whatever the file writes.
constexpr const char* kTwoJoints =
    "balljoint r { offset 1 2 3 rotxlimit -0.5 0.5 pose 1 0.2 -0.3\n"
    "  hingejoint h { offset 0 1 0 activateDOF RotZ rotzlimit 0 1 pose 0.4 0.6 0.7 } }";

// ------------------------------------------------------ written and rest

TEST(WrittenPose, IsWhatTheFileWritesUnclamped) {
  const Skeleton s = build_clean(kTwoJoints);
  ASSERT_EQ(s.joints.size(), 2u);
  const Pose p = written_pose(s);
  EXPECT_EQ(p.root_offset, glm::dvec3(1, 2, 3));
  ASSERT_EQ(p.dofs.size(), 2u);
  EXPECT_EQ(p.dofs[0], (Dofs{1, 0.2, -0.3, 0, 0, 0}));
  EXPECT_EQ(p.dofs[1], (Dofs{0.4, 0.6, 0.7, 0, 0, 0}));
}

TEST(RestPose, ClampsIntoTheLimitsAndLocksInactiveDofsAtZero) {
  const Skeleton s = build_clean(kTwoJoints);
  const Pose p = rest_pose(s);
  EXPECT_EQ(p.root_offset, glm::dvec3(1, 2, 3));  // the first root's offset, as written
  ASSERT_EQ(p.dofs.size(), 2u);
  EXPECT_EQ(p.dofs[0], (Dofs{0.5, 0.2, -0.3, 0, 0, 0}));  // x clamped to 0.5
  EXPECT_EQ(p.dofs[1], (Dofs{0, 0, 0.7, 0, 0, 0}));       // only z is free
  EXPECT_EQ(validate(s, p), "");
}

TEST(RestPose, OfAnEmptySkeletonIsEmpty) {
  const Pose p = rest_pose(Skeleton{});
  EXPECT_TRUE(p.dofs.empty());
  EXPECT_EQ(p.root_offset, glm::dvec3(0));
}

TEST(ClampPose, TakesAnyValuesIntoTheLimits) {
  const Skeleton s = build_clean(kTwoJoints);
  Pose p = rest_pose(s);
  p.dofs[0] = {-7, 9, 1, 2, 3, 4};  // a ball joint's translations are locked
  p.dofs[1] = {1, 1, -1, 0, 0, 0};
  clamp_pose(s, p);
  EXPECT_EQ(p.dofs[0], (Dofs{-0.5, 9, 1, 0, 0, 0}));
  EXPECT_EQ(p.dofs[1], (Dofs{0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(validate(s, p), "");
}

// ------------------------------------------------------------------ set_dof

TEST(SetDof, ClampsIntoTheLimits) {
  Skeleton s;
  s.joints.resize(1);
  s.joints[0].dofs[kRotX] = DofState{.active = true, .min = -1, .max = 0.5};
  Pose p = rest_pose(s);
  set_dof(p, s, 0, kRotX, 2.0);
  EXPECT_EQ(p.dofs[0][kRotX], 0.5);
  set_dof(p, s, 0, kRotX, -3.0);
  EXPECT_EQ(p.dofs[0][kRotX], -1.0);
  set_dof(p, s, 0, kRotX, 0.25);
  EXPECT_EQ(p.dofs[0][kRotX], 0.25);
  EXPECT_EQ(s.joints[0].dofs[kRotX].written, 0.0);  // the skeleton keeps what the file wrote
}

TEST(SetDof, InactiveDofStaysLockedAtZero) {
  Skeleton s;
  s.joints.resize(1);
  Pose p = rest_pose(s);
  set_dof(p, s, 0, kTransY, 0.7);
  EXPECT_EQ(p.dofs[0][kTransY], 0.0);
}

TEST(SetDof, ChangesThatDofOnly) {
  const Skeleton s = build_clean(kTwoJoints);
  const Pose rest = rest_pose(s);
  Pose p = rest;
  set_dof(p, s, 1, kRotZ, 0.25);
  EXPECT_EQ(p.dofs[1][kRotZ], 0.25);
  p.dofs[1][kRotZ] = rest.dofs[1][kRotZ];
  EXPECT_EQ(p, rest);
  EXPECT_EQ(rest_pose(s), rest);  // the skeleton's own pose did not move
}

// ----------------------------------------------------------------- validate

TEST(ValidatePose, ReportsEachBrokenRule) {
  const double kNaN = std::numeric_limits<double>::quiet_NaN();
  const Skeleton s = build_clean(kTwoJoints);
  {  // One joint short.
    Pose p = rest_pose(s);
    p.dofs.pop_back();
    EXPECT_NE(validate(s, p), "");
  }
  {  // A NaN root offset.
    Pose p = rest_pose(s);
    p.root_offset.y = kNaN;
    EXPECT_NE(validate(s, p), "");
  }
  {  // A NaN DOF value.
    Pose p = rest_pose(s);
    p.dofs[0][kRotZ] = kNaN;
    EXPECT_NE(validate(s, p), "");
  }
  {  // An inactive DOF off zero.
    Pose p = rest_pose(s);
    p.dofs[1][kRotX] = 0.1;
    EXPECT_NE(validate(s, p), "");
  }
  {  // An active DOF outside its limits.
    Pose p = rest_pose(s);
    p.dofs[0][kRotX] = 0.6;
    EXPECT_NE(validate(s, p), "");
  }
}

}  // namespace
}  // namespace skel
