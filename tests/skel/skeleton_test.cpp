// Tests of skel/skeleton: the builder from parse tree to flat skeleton (the
// sample files test.skel, dragon.skel, wasp.skel and tube.skel; every default;
// names generated for unnamed joints; boxes and limits written max first,
// swapped with a located warning; pose clamping; the DOFs each joint type
// activates; the pose read through rest_pose), load_skeleton (strict mode,
// missing files), and validate() with one block per broken invariant.
#include "skel/skeleton.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <string_view>

#include "skel/pose.h"
#include "skel/skel_parser.h"
#include "tests/test_support.h"

namespace skel {
namespace {

using test_support::all_messages;
using test_support::data_file;

// Parses and builds text; nullopt if either fails.
std::optional<Skeleton> build_text(std::string_view text, Diagnostics& diag) {
  const std::optional<SkelFile> file = parse_skel(text, "in.skel", diag);
  if (!file) return std::nullopt;
  return build_skeleton(*file, diag);
}

// Builds text that must build with no error and no warning.
Skeleton build_clean(std::string_view text) {
  Diagnostics diag;
  const std::optional<Skeleton> s = build_text(text, diag);
  EXPECT_TRUE(s.has_value());
  EXPECT_TRUE(diag.errors.empty() && diag.warnings.empty()) << all_messages(diag);
  return s.value_or(Skeleton{});
}

// Loads a sample file that must load with no warning.
Skeleton load_sample(const char* name) {
  Diagnostics diag;
  const std::optional<Skeleton> s = load_skeleton(data_file(name), LoadOptions{}, diag);
  EXPECT_TRUE(s.has_value()) << all_messages(diag);
  EXPECT_TRUE(diag.warnings.empty()) << all_messages(diag);
  return s.value_or(Skeleton{});
}

// Writes text to a file of the test's own in the temporary folder.
std::string write_temp(const std::string& name, std::string_view text) {
  const std::string path = ::testing::TempDir() + "skeleton_test_" + name;
  std::ofstream out(path, std::ios::binary);
  out << text;
  return path;
}

// The value DOF `d` of joint `j` takes in the skeleton's rest pose.
double rest(const Skeleton& s, size_t j, int d) { return rest_pose(s).dofs.at(j)[size_t(d)]; }

// Whether the rest pose clamps what the file writes for that DOF.
bool clamped(const Skeleton& s, size_t j, int d) { return rest(s, j, d) != s.joints[j].dofs[size_t(d)].written; }

// Which of the six DOFs are active, as a string like "100000" (RotX only).
std::string active_mask(const Joint& j) {
  std::string s;
  for (const DofState& d : j.dofs) s += d.active ? '1' : '0';
  return s;
}

::testing::AssertionResult IsVec(const glm::dvec3& v, double x, double y, double z) {
  if (v.x != x || v.y != y || v.z != z) {
    return ::testing::AssertionFailure() << "got (" << v.x << ", " << v.y << ", " << v.z << "), want (" << x << ", "
                                         << y << ", " << z << ")";
  }
  return ::testing::AssertionSuccess();
}

// --------------------------------------------------------- sample files

TEST(BuildSkeleton, TestSkelHasItsSixJointsInFileOrder) {
  const Skeleton s = load_sample("test.skel");
  ASSERT_EQ(s.joints.size(), 6u);
  const char* kNames[] = {"root", "head", "hip_l", "knee_l", "hip_r", "knee_r"};
  const int kParents[] = {-1, 0, 0, 2, 0, 4};
  const int kDepths[] = {0, 1, 1, 2, 1, 2};
  for (int i = 0; i < 6; ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(s.joints[i].name, kNames[i]);
    EXPECT_FALSE(s.joints[i].name_generated);
    EXPECT_EQ(s.joints[i].parent, kParents[i]);
    EXPECT_EQ(s.joints[i].depth, kDepths[i]);
    EXPECT_EQ(s.joints[i].type, JointType::kBall);
  }
  EXPECT_EQ(s.source, data_file("test.skel"));
  EXPECT_EQ(validate(s), "");
}

TEST(BuildSkeleton, TestSkelOffsetsAndBoxesAreAsWritten) {
  const Skeleton s = load_sample("test.skel");
  ASSERT_EQ(s.joints.size(), 6u);
  EXPECT_TRUE(IsVec(s.joints[0].box_min, -0.2, -0.3, -0.15));
  EXPECT_TRUE(IsVec(s.joints[0].box_max, 0.2, 0.3, 0.15));
  EXPECT_TRUE(IsVec(s.joints[1].offset, 0, 0.3, 0));
  EXPECT_TRUE(IsVec(s.joints[1].box_min, -0.1, 0, -0.1));
  EXPECT_TRUE(IsVec(s.joints[2].offset, -0.1, -0.3, 0));
  EXPECT_TRUE(IsVec(s.joints[4].offset, 0.1, -0.3, 0));
  EXPECT_TRUE(IsVec(s.joints[5].offset, 0, -0.3, 0));
  EXPECT_TRUE(IsVec(s.joints[5].box_min, -0.05, -0.3, -0.05));
  EXPECT_TRUE(IsVec(s.joints[5].box_max, 0.05, 0, 0.05));
}

TEST(BuildSkeleton, TestSkelRightKneePoseIsClampedIntoItsLimits) {
  const Skeleton s = load_sample("test.skel");
  ASSERT_EQ(s.joints.size(), 6u);
  const Joint& knee = s.joints[5];
  ASSERT_EQ(knee.name, "knee_r");
  // pose -3 1 2 within x [-2, 0], y [0, 0], z [0, 0].
  const double kWritten[] = {-3, 1, 2};
  const double kValue[] = {-2, 0, 0};
  const double kMin[] = {-2, 0, 0};
  const double kMax[] = {0, 0, 0};
  for (int d = kRotX; d <= kRotZ; ++d) {
    SCOPED_TRACE(d);
    EXPECT_TRUE(knee.dofs[d].active);
    EXPECT_EQ(knee.dofs[d].min, kMin[d]);
    EXPECT_EQ(knee.dofs[d].max, kMax[d]);
    EXPECT_EQ(knee.dofs[d].written, kWritten[d]);
    EXPECT_EQ(rest(s, 5, d), kValue[d]);
    EXPECT_TRUE(clamped(s, 5, d));
  }
}

TEST(BuildSkeleton, TestSkelPoseWithinLimitsIsNotClamped) {
  const Skeleton s = load_sample("test.skel");
  ASSERT_EQ(s.joints.size(), 6u);
  const DofState& y = s.joints[0].dofs[kRotY];  // root: pose 0 0.1 0, no limits
  EXPECT_EQ(rest(s, 0, kRotY), 0.1);
  EXPECT_EQ(y.written, 0.1);
  for (size_t i = 0; i < 5; ++i) {
    for (int d = 0; d < kDofCount; ++d) EXPECT_FALSE(clamped(s, i, d)) << i << " " << d;
  }
}

TEST(BuildSkeleton, DragonLoadsWithRepeatedNamesAndParentsFirst) {
  const Skeleton s = load_sample("dragon.skel");
  ASSERT_EQ(s.joints.size(), 81u);
  int roots = 0;
  int max_depth = 0;
  for (size_t i = 0; i < s.joints.size(); ++i) {
    const Joint& j = s.joints[i];
    EXPECT_LT(j.parent, static_cast<int>(i)) << i;
    EXPECT_GE(j.parent, -1) << i;
    roots += j.parent < 0;
    if (j.parent >= 0) {
      EXPECT_EQ(j.depth, s.joints[j.parent].depth + 1) << i;
    }
    max_depth = std::max(max_depth, j.depth);
  }
  EXPECT_EQ(roots, 1);
  EXPECT_EQ(max_depth, 12);  // 13 levels, body_1 down to tail_12 or jaw
  EXPECT_EQ(s.joints[0].name, "body_1");
  EXPECT_EQ(std::count_if(s.joints.begin(), s.joints.end(),
                          [](const Joint& j) { return j.name == "knuckle_1_2_right_1"; }),
            3);
  std::set<std::string> distinct;
  for (const Joint& j : s.joints) distinct.insert(j.name);
  EXPECT_LT(distinct.size(), s.joints.size());
  EXPECT_EQ(validate(s), "");
}

TEST(BuildSkeleton, DragonLockedDofsHoldTheirWrittenValue) {
  const Skeleton s = load_sample("dragon.skel");
  ASSERT_EQ(s.joints.size(), 81u);
  // body_1: rotxlimit -0.11 -0.11, pose -0.11 0 0.
  EXPECT_EQ(s.joints[0].dofs[kRotX].min, -0.11);
  EXPECT_EQ(s.joints[0].dofs[kRotX].max, -0.11);
  EXPECT_EQ(rest(s, 0, kRotX), -0.11);
  EXPECT_FALSE(clamped(s, 0, kRotX));
  // elbow_right_1: rotylimit -0.66 -0.66, rotzlimit 0 2.66, pose 0 -0.66 0.66.
  ASSERT_EQ(s.joints[2].name, "elbow_right_1");
  EXPECT_EQ(rest(s, 2, kRotY), -0.66);
  EXPECT_EQ(rest(s, 2, kRotZ), 0.66);
  EXPECT_EQ(s.joints[2].dofs[kRotZ].max, 2.66);
}

TEST(BuildSkeleton, WaspLoads) {
  const Skeleton s = load_sample("wasp.skel");
  ASSERT_EQ(s.joints.size(), 23u);
  EXPECT_EQ(s.joints[0].name, "root");
  EXPECT_EQ(s.joints[1].name, "head");
  EXPECT_EQ(s.joints[1].parent, 0);
  EXPECT_TRUE(IsVec(s.joints[1].offset, 0, 0, -0.4));
  EXPECT_EQ(validate(s), "");
}

TEST(BuildSkeleton, TubeLoads) {
  const Skeleton s = load_sample("tube.skel");
  ASSERT_EQ(s.joints.size(), 2u);
  EXPECT_EQ(s.joints[0].name, "shoulder");
  EXPECT_EQ(s.joints[1].name, "elbow");
  EXPECT_EQ(s.joints[1].parent, 0);
  EXPECT_TRUE(IsVec(s.joints[1].offset, 0, -0.5, 0));
  EXPECT_EQ(rest(s, 1, kRotZ), 1.0);
  EXPECT_EQ(validate(s), "");
}

// ------------------------------------------------------------ defaults

TEST(BuildSkeleton, EveryPropertyNotWrittenTakesItsDefault) {
  const Skeleton s = build_clean("balljoint a { }");
  ASSERT_EQ(s.joints.size(), 1u);
  const Joint& j = s.joints[0];
  EXPECT_EQ(j.name, "a");
  EXPECT_EQ(j.parent, -1);
  EXPECT_EQ(j.depth, 0);
  EXPECT_EQ(j.loc.line, 1);
  EXPECT_TRUE(IsVec(j.offset, 0, 0, 0));
  EXPECT_TRUE(IsVec(j.box_min, -0.1, -0.1, -0.1));
  EXPECT_TRUE(IsVec(j.box_max, 0.1, 0.1, 0.1));
  for (int d = 0; d < kDofCount; ++d) {
    SCOPED_TRACE(d);
    EXPECT_EQ(j.dofs[d].min, -100000.0);
    EXPECT_EQ(j.dofs[d].max, 100000.0);
    EXPECT_EQ(rest(s, 0, d), 0.0);
    EXPECT_FALSE(clamped(s, 0, d));
  }
  EXPECT_EQ(active_mask(j), "111000");  // a ball joint: three rotations
}

TEST(BuildSkeleton, DepthsFollowParentsInAForest) {
  const Skeleton s = build_clean(
      "balljoint a { balljoint b { balljoint c { } } balljoint d { } }\n"
      "balljoint e { balljoint f { } }");
  ASSERT_EQ(s.joints.size(), 6u);
  const int kParents[] = {-1, 0, 1, 0, -1, 4};
  const int kDepths[] = {0, 1, 2, 1, 0, 1};
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(s.joints[i].parent, kParents[i]) << i;
    EXPECT_EQ(s.joints[i].depth, kDepths[i]) << i;
  }
  EXPECT_EQ(validate(s), "");
}

TEST(BuildSkeleton, UnnamedJointsGetGeneratedNames) {
  const Skeleton s = build_clean("balljoint { balljoint named { } balljoint { } hingejoint { } }");
  ASSERT_EQ(s.joints.size(), 4u);
  EXPECT_EQ(s.joints[1].name, "named");
  EXPECT_FALSE(s.joints[1].name_generated);
  std::set<std::string> generated;
  for (int i : {0, 2, 3}) {
    SCOPED_TRACE(i);
    EXPECT_TRUE(s.joints[i].name_generated);
    EXPECT_FALSE(s.joints[i].name.empty());
    EXPECT_NE(s.joints[i].name, "named");
    generated.insert(s.joints[i].name);
  }
  EXPECT_EQ(generated.size(), 3u);  // each its own
}

// ------------------------------------------- things written the wrong way

TEST(BuildSkeleton, BoxWrittenMaxFirstIsSwappedWithALocatedWarning) {
  {  // x written max first; boxmin on line 2, boxmax on line 3.
    Diagnostics diag;
    const auto s = build_text("balljoint a {\n  boxmin 0.2 -0.1 -0.3\n  boxmax -0.3 0.1 0.3\n}", diag);
    ASSERT_TRUE(s.has_value()) << all_messages(diag);
    EXPECT_TRUE(IsVec(s->joints[0].box_min, -0.3, -0.1, -0.3));
    EXPECT_TRUE(IsVec(s->joints[0].box_max, 0.2, 0.1, 0.3));
    ASSERT_EQ(diag.warnings.size(), 1u) << all_messages(diag);
    EXPECT_TRUE(diag.errors.empty());
    const int line = diag.warnings[0].loc.line;
    EXPECT_TRUE(line == 2 || line == 3) << format_diagnostic(diag.warnings[0]);
    EXPECT_EQ(diag.warnings[0].loc.column, 3);
    EXPECT_EQ(validate(*s), "");
  }
  {  // boxmin alone, above the default boxmax 0.1 on x: the box is [0.1, 0.5].
    Diagnostics diag;
    const auto s = build_text("balljoint a {\r\n\r\n  boxmin 0.5 -0.1 -0.1\r\n}", diag);
    ASSERT_TRUE(s.has_value()) << all_messages(diag);
    EXPECT_TRUE(IsVec(s->joints[0].box_min, 0.1, -0.1, -0.1));
    EXPECT_TRUE(IsVec(s->joints[0].box_max, 0.5, 0.1, 0.1));
    ASSERT_EQ(diag.warnings.size(), 1u) << all_messages(diag);
    EXPECT_EQ(diag.warnings[0].loc.line, 3);
    EXPECT_EQ(diag.warnings[0].loc.column, 3);
  }
  {  // All three axes the wrong way round: the same box as written the right way.
    Diagnostics diag;
    const auto s = build_text("balljoint a { boxmin 1 2 3 boxmax -1 -2 -3 }", diag);
    ASSERT_TRUE(s.has_value()) << all_messages(diag);
    EXPECT_TRUE(IsVec(s->joints[0].box_min, -1, -2, -3));
    EXPECT_TRUE(IsVec(s->joints[0].box_max, 1, 2, 3));
    EXPECT_FALSE(diag.warnings.empty());
  }
}

TEST(BuildSkeleton, LimitWrittenMaxFirstIsTheIntervalBetweenWithAWarning) {
  Diagnostics diag;
  const auto s = build_text("balljoint a {\n  rotzlimit -0.4 -0.5\n  pose 0 0 -0.45\n}", diag);
  ASSERT_TRUE(s.has_value()) << all_messages(diag);
  const DofState& z = s->joints[0].dofs[kRotZ];
  EXPECT_EQ(z.min, -0.5);
  EXPECT_EQ(z.max, -0.4);
  EXPECT_EQ(rest(*s, 0, kRotZ), -0.45);  // inside the interval: kept
  ASSERT_EQ(diag.warnings.size(), 1u) << all_messages(diag);
  EXPECT_EQ(diag.warnings[0].loc.line, 2);
  EXPECT_EQ(diag.warnings[0].loc.column, 3);
  EXPECT_EQ(validate(*s), "");
}

TEST(BuildSkeleton, PoseOutsideASwappedLimitIsClampedIntoIt) {
  Diagnostics diag;
  const auto s = build_text("balljoint a { rotzlimit -0.4 -0.5 }", diag);  // pose z 0
  ASSERT_TRUE(s.has_value()) << all_messages(diag);
  EXPECT_EQ(rest(*s, 0, kRotZ), -0.4);
  EXPECT_TRUE(clamped(*s, 0, kRotZ));
}

// ------------------------------------------------------------ joint types

TEST(BuildSkeleton, HingeTurnsAboutXByDefaultAndLocksTheOtherRotationsAtZero) {
  const Skeleton s = build_clean("hingejoint h { pose 0.3 0.4 0.5 }");
  ASSERT_EQ(s.joints.size(), 1u);
  const Joint& j = s.joints[0];
  EXPECT_EQ(j.type, JointType::kHinge);
  EXPECT_EQ(active_mask(j), "100000");
  EXPECT_EQ(rest(s, 0, kRotX), 0.3);
  EXPECT_EQ(rest(s, 0, kRotY), 0.0);
  EXPECT_EQ(rest(s, 0, kRotZ), 0.0);
  EXPECT_EQ(j.dofs[kRotY].written, 0.4);  // kept as written, locked by the type
  for (int d = kTransX; d <= kTransZ; ++d) EXPECT_EQ(rest(s, 0, d), 0.0);
  EXPECT_EQ(validate(s), "");
}

TEST(BuildSkeleton, HingeWithActivateDofRotZTurnsAboutZOnly) {
  const Skeleton s = build_clean("hingejoint h {\n  activateDOF RotZ\n  pose 0.1 0.2 0.4\n}");
  ASSERT_EQ(s.joints.size(), 1u);
  const Joint& j = s.joints[0];
  EXPECT_EQ(active_mask(j), "001000");
  EXPECT_EQ(rest(s, 0, kRotX), 0.0);
  EXPECT_EQ(rest(s, 0, kRotY), 0.0);
  EXPECT_EQ(rest(s, 0, kRotZ), 0.4);
}

TEST(BuildSkeleton, HingeWithTwoActivateDofLinesHasBothAxes) {
  const Skeleton s = build_clean("hingejoint h { activateDOF RotY activateDOF RotX pose 0.1 0.2 0.4 }");
  ASSERT_EQ(s.joints.size(), 1u);
  EXPECT_EQ(active_mask(s.joints[0]), "110000");
  EXPECT_EQ(rest(s, 0, kRotX), 0.1);
  EXPECT_EQ(rest(s, 0, kRotY), 0.2);
  EXPECT_EQ(rest(s, 0, kRotZ), 0.0);
}

TEST(BuildSkeleton, HingePoseIsClampedToItsLimit) {
  const Skeleton s = build_clean("hingejoint h { activateDOF RotZ rotzlimit 0 0.3 pose 0 0 0.4 }");
  ASSERT_EQ(s.joints.size(), 1u);
  EXPECT_EQ(rest(s, 0, kRotZ), 0.3);
  EXPECT_EQ(s.joints[0].dofs[kRotZ].written, 0.4);
  EXPECT_TRUE(clamped(s, 0, kRotZ));
}

TEST(BuildSkeleton, PrismaticPoseIsATranslationClampedToItsLimit) {
  {
    const Skeleton s = build_clean("prismaticjoint p { activateDOF TransX transxlimit -0.2 0.3 pose 0.7 0.5 0.5 }");
    ASSERT_EQ(s.joints.size(), 1u);
    const Joint& j = s.joints[0];
    EXPECT_EQ(j.type, JointType::kPrismatic);
    EXPECT_EQ(active_mask(j), "000100");
    EXPECT_EQ(rest(s, 0, kTransX), 0.3);
    EXPECT_EQ(j.dofs[kTransX].written, 0.7);
    EXPECT_EQ(rest(s, 0, kTransY), 0.0);
    EXPECT_EQ(rest(s, 0, kTransZ), 0.0);
    for (int d = kRotX; d <= kRotZ; ++d) EXPECT_EQ(rest(s, 0, d), 0.0) << d;
    EXPECT_EQ(validate(s), "");
  }
  {
    const Skeleton s = build_clean("prismaticjoint p { activateDOF TransY transylimit 0 1 pose 0.5 0.25 0.5 }");
    ASSERT_EQ(s.joints.size(), 1u);
    EXPECT_EQ(active_mask(s.joints[0]), "000010");
    EXPECT_EQ(rest(s, 0, kTransY), 0.25);
    EXPECT_FALSE(clamped(s, 0, kTransY));
  }
}

TEST(BuildSkeleton, FixedJointHasNoActiveDofs) {
  const Skeleton s = build_clean("fixedjoint f { offset 1 2 3 pose 0.1 0.2 0.3 }");
  ASSERT_EQ(s.joints.size(), 1u);
  const Joint& j = s.joints[0];
  EXPECT_EQ(j.type, JointType::kFixed);
  EXPECT_EQ(active_mask(j), "000000");
  for (int d = 0; d < kDofCount; ++d) EXPECT_EQ(rest(s, 0, d), 0.0) << d;
  EXPECT_TRUE(IsVec(j.offset, 1, 2, 3));
  EXPECT_EQ(validate(s), "");
}

TEST(BuildSkeleton, FreeJointHasSixActiveDofsWithTranslationsAtZero) {
  const Skeleton s = build_clean("freejoint r { offset 0 1 0 pose 0.1 0.2 0.3 }");
  ASSERT_EQ(s.joints.size(), 1u);
  const Joint& j = s.joints[0];
  EXPECT_EQ(j.type, JointType::kFree);
  EXPECT_EQ(active_mask(j), "111111");
  EXPECT_EQ(rest(s, 0, kRotX), 0.1);
  EXPECT_EQ(rest(s, 0, kRotY), 0.2);
  EXPECT_EQ(rest(s, 0, kRotZ), 0.3);
  for (int d = kTransX; d <= kTransZ; ++d) EXPECT_EQ(rest(s, 0, d), 0.0) << d;
}

TEST(BuildSkeleton, ActivateDofOnABallJointChangesNothing) {
  Diagnostics diag;
  const auto s = build_text("balljoint b { activateDOF RotX pose 0.1 0.2 0.3 }", diag);
  ASSERT_TRUE(s.has_value()) << all_messages(diag);
  EXPECT_EQ(active_mask(s->joints[0]), "111000");
  EXPECT_EQ(rest(*s, 0, kRotY), 0.2);
  EXPECT_EQ(rest(*s, 0, kRotZ), 0.3);
}

TEST(BuildSkeleton, HundredThousandDeepChainBuilds) {
  constexpr int kDepth = 100000;
  std::string text;
  for (int i = 0; i < kDepth; ++i) text += "balljoint j{offset 0 1 0\n";
  text.append(kDepth, '}');
  const Skeleton s = build_clean(text);
  ASSERT_EQ(s.joints.size(), size_t{kDepth});
  EXPECT_EQ(s.joints.back().depth, kDepth - 1);
  EXPECT_EQ(s.joints.back().parent, kDepth - 2);
  EXPECT_EQ(validate(s), "");
}

TEST(BuildSkeleton, EmptyParseTreeIsAnError) {
  Diagnostics diag;
  SkelFile file;
  file.path = "empty.skel";
  EXPECT_FALSE(build_skeleton(file, diag).has_value());
  ASSERT_EQ(diag.errors.size(), 1u);
  EXPECT_EQ(diag.errors[0].file, "empty.skel");
}

// ------------------------------------------------------------ load_skeleton

TEST(LoadSkeleton, StrictModeTurnsAParserWarningIntoAnError) {
  const std::string path = write_temp("unknown_keyword.skel", "balljoint a {\n  preRotation 1 0 0 0 1 0 0 0 1\n}\n");
  {
    Diagnostics diag;
    const auto s = load_skeleton(path, LoadOptions{}, diag);
    ASSERT_TRUE(s.has_value()) << all_messages(diag);
    EXPECT_EQ(diag.warnings.size(), 1u);
    EXPECT_TRUE(diag.errors.empty());
  }
  {
    Diagnostics diag;
    const auto s = load_skeleton(path, LoadOptions{.strict = true}, diag);
    EXPECT_FALSE(s.has_value());
    ASSERT_EQ(diag.errors.size(), 1u) << all_messages(diag);
    EXPECT_EQ(diag.errors[0].severity, Severity::kError);
    EXPECT_EQ(diag.errors[0].file, path);
    EXPECT_EQ(diag.errors[0].loc.line, 2);
    EXPECT_EQ(diag.errors[0].loc.column, 3);
    EXPECT_TRUE(diag.warnings.empty());
  }
}

TEST(LoadSkeleton, StrictModeTurnsABuilderWarningIntoAnError) {
  const std::string path = write_temp("swapped_limit.skel", "balljoint a {\r  rotzlimit -0.4 -0.5\r}\r");
  Diagnostics diag;
  EXPECT_FALSE(load_skeleton(path, LoadOptions{.strict = true}, diag).has_value());
  ASSERT_EQ(diag.errors.size(), 1u) << all_messages(diag);
  EXPECT_EQ(diag.errors[0].loc.line, 2);
}

TEST(LoadSkeleton, StrictModeLoadsACleanFile) {
  Diagnostics diag;
  const auto s = load_skeleton(data_file("dragon.skel"), LoadOptions{.strict = true}, diag);
  ASSERT_TRUE(s.has_value()) << all_messages(diag);
  EXPECT_EQ(s->joints.size(), 81u);
}

TEST(LoadSkeleton, MalformedFileGivesTheParserError) {
  const std::string path = write_temp("unclosed.skel", "balljoint a {\n  offset 0 0 0\n");
  Diagnostics diag;
  EXPECT_FALSE(load_skeleton(path, LoadOptions{}, diag).has_value());
  ASSERT_EQ(diag.errors.size(), 1u);
  EXPECT_EQ(diag.errors[0].loc.line, 3);
  EXPECT_EQ(diag.errors[0].loc.column, 1);
}

TEST(LoadSkeleton, MissingFileIsAnErrorNotACrash) {
  Diagnostics diag;
  const std::string path = data_file("no_such_skeleton.skel");
  EXPECT_FALSE(load_skeleton(path, LoadOptions{}, diag).has_value());
  ASSERT_FALSE(diag.errors.empty());
  EXPECT_EQ(diag.errors[0].file, path);
}

TEST(LoadSkeleton, DirectoryIsAnErrorNotACrash) {
  Diagnostics diag;
  EXPECT_FALSE(load_skeleton(SKELRAY_DATA_DIR, LoadOptions{}, diag).has_value());
  EXPECT_FALSE(diag.errors.empty());
}

// ----------------------------------------------------------------- validate

// A small valid skeleton: a root and one child.
Skeleton two_joints() {
  Skeleton s;
  s.joints.resize(2);
  s.joints[1].parent = 0;
  s.joints[1].depth = 1;
  for (Joint& j : s.joints) {
    for (int d = kRotX; d <= kRotZ; ++d) j.dofs[d].active = true;
  }
  return s;
}

TEST(Validate, AcceptsAValidSkeleton) { EXPECT_EQ(validate(two_joints()), ""); }

TEST(Validate, ReportsEachBrokenInvariant) {
  const double kNaN = std::numeric_limits<double>::quiet_NaN();
  const double kInf = std::numeric_limits<double>::infinity();
  {  // Parent after its child.
    Skeleton s = two_joints();
    s.joints[0].parent = 1;
    EXPECT_NE(validate(s), "");
  }
  {  // A joint its own parent.
    Skeleton s = two_joints();
    s.joints[1].parent = 1;
    EXPECT_NE(validate(s), "");
  }
  {  // Parent index below -1.
    Skeleton s = two_joints();
    s.joints[1].parent = -2;
    EXPECT_NE(validate(s), "");
  }
  {  // NaN offset.
    Skeleton s = two_joints();
    s.joints[1].offset.y = kNaN;
    EXPECT_NE(validate(s), "");
  }
  {  // Infinite box corner.
    Skeleton s = two_joints();
    s.joints[0].box_max.z = kInf;
    EXPECT_NE(validate(s), "");
  }
  {  // Box min above max.
    Skeleton s = two_joints();
    s.joints[1].box_min.x = 0.5;
    EXPECT_NE(validate(s), "");
  }
  {  // DOF min above max.
    Skeleton s = two_joints();
    s.joints[1].dofs[kRotY].min = 1;
    s.joints[1].dofs[kRotY].max = 0;
    EXPECT_NE(validate(s), "");
  }
  {  // NaN written pose (the parser refuses one; the builder's check must too).
    Skeleton s = two_joints();
    s.joints[0].dofs[kRotZ].written = kNaN;
    EXPECT_NE(validate(s), "");
  }
}

}  // namespace
}  // namespace skel
