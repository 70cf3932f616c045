// Tests of skel/skel_parser: every keyword of the format and of its joint-type
// extensions, what is left unset, any number of children and any depth
// (a 100,000-deep chain, parsed without recursion), names as written, unnamed
// and duplicate-named joints, repeated and unknown keywords (warnings at their
// place), forests; and every malformed input, each in its own block, with its
// exact line:col under LF, CRLF, bare CR and CR CR LF line breaks, and a
// message that says what was expected and what was found.
#include "skel/skel_parser.h"

#include <gtest/gtest.h>

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

#include "tests/test_support.h"

namespace skel {
namespace {

using namespace std::literals;

using test_support::all_messages;
using test_support::data_file;

// Parses text that must parse with no error and no warning; an empty file
// (and a test failure) otherwise.
SkelFile parse_clean(std::string_view text) {
  Diagnostics diag;
  std::optional<SkelFile> file = parse_skel(text, "in.skel", diag);
  EXPECT_TRUE(file.has_value());
  EXPECT_TRUE(diag.errors.empty() && diag.warnings.empty()) << all_messages(diag);
  return file.value_or(SkelFile{});
}

// Text must fail to parse: no result, exactly one error, at line:column, in
// file "bad.skel", its message containing every one of `parts`.
::testing::AssertionResult FailsAt(std::string_view text, int line, int column,
                                   std::initializer_list<std::string_view> parts) {
  Diagnostics diag;
  const std::optional<SkelFile> file = parse_skel(text, "bad.skel", diag);
  return test_support::single_error_at(file.has_value(), diag, "bad.skel", line, column, parts);
}

::testing::AssertionResult IsVec3(const Vec3Field& f, double x, double y, double z, int line, int column) {
  if (!f.given || f.value[0] != x || f.value[1] != y || f.value[2] != z || f.loc.line != line ||
      f.loc.column != column) {
    return ::testing::AssertionFailure() << "got given=" << f.given << " (" << f.value[0] << ", " << f.value[1]
                                         << ", " << f.value[2] << ") at " << f.loc.line << ":" << f.loc.column;
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult IsRange(const RangeField& f, double first, double second, int line, int column) {
  if (!f.given || f.first != first || f.second != second || f.loc.line != line || f.loc.column != column) {
    return ::testing::AssertionFailure() << "got given=" << f.given << " (" << f.first << ", " << f.second
                                         << ") at " << f.loc.line << ":" << f.loc.column;
  }
  return ::testing::AssertionSuccess();
}

// ------------------------------------------------------------ what is read

TEST(ParseSkel, ReadsEveryBallJointKeywordWithItsLocation) {
  const SkelFile f = parse_clean(
      "balljoint root {\n"
      "  offset 1 2 3\n"
      "  boxmin -1 -2 -3\n"
      "  boxmax 4 5 6\n"
      "  rotxlimit -0.5 0.5\n"
      "  rotylimit -1 1\n"
      "  rotzlimit -1.5 1.5\n"
      "  pose 0.1 0.2 0.3\n"
      "}\n");
  ASSERT_EQ(f.joints.size(), 1u);
  const JointNode& j = f.joints[0];
  EXPECT_EQ(j.type, JointType::kBall);
  EXPECT_EQ(j.name, "root");
  EXPECT_EQ(j.loc.line, 1);
  EXPECT_EQ(j.loc.column, 1);
  EXPECT_EQ(j.parent, -1);
  EXPECT_TRUE(IsVec3(j.offset, 1, 2, 3, 2, 3));
  EXPECT_TRUE(IsVec3(j.boxmin, -1, -2, -3, 3, 3));
  EXPECT_TRUE(IsVec3(j.boxmax, 4, 5, 6, 4, 3));
  EXPECT_TRUE(IsRange(j.limits[kRotX], -0.5, 0.5, 5, 3));
  EXPECT_TRUE(IsRange(j.limits[kRotY], -1, 1, 6, 3));
  EXPECT_TRUE(IsRange(j.limits[kRotZ], -1.5, 1.5, 7, 3));
  EXPECT_TRUE(IsVec3(j.pose, 0.1, 0.2, 0.3, 8, 3));
  EXPECT_FALSE(j.limits[kTransX].given);
  EXPECT_TRUE(j.activated.empty());
}

TEST(ParseSkel, PropertiesNotWrittenAreNotGiven) {
  const SkelFile f = parse_clean("balljoint a { }");
  ASSERT_EQ(f.joints.size(), 1u);
  const JointNode& j = f.joints[0];
  EXPECT_FALSE(j.offset.given);
  EXPECT_FALSE(j.boxmin.given);
  EXPECT_FALSE(j.boxmax.given);
  EXPECT_FALSE(j.pose.given);
  for (int d = 0; d < kDofCount; ++d) EXPECT_FALSE(j.limits[d].given) << d;
  // The builder fills defaults; an unset pose must read as zero there.
  EXPECT_EQ(j.pose.value[0], 0.0);
  EXPECT_EQ(j.pose.value[1], 0.0);
  EXPECT_EQ(j.pose.value[2], 0.0);
}

TEST(ParseSkel, ReadsEveryJointType) {
  const SkelFile f = parse_clean(
      "balljoint b { }\n"
      "hingejoint h { }\n"
      "prismaticjoint p { }\n"
      "fixedjoint f { }\n"
      "freejoint r { }\n");
  ASSERT_EQ(f.joints.size(), 5u);
  EXPECT_EQ(f.joints[0].type, JointType::kBall);
  EXPECT_EQ(f.joints[1].type, JointType::kHinge);
  EXPECT_EQ(f.joints[2].type, JointType::kPrismatic);
  EXPECT_EQ(f.joints[3].type, JointType::kFixed);
  EXPECT_EQ(f.joints[4].type, JointType::kFree);
  EXPECT_EQ(f.joints[4].name, "r");
  EXPECT_EQ(f.joints[4].loc.line, 5);
}

TEST(ParseSkel, ReadsTranslationLimits) {
  const SkelFile f = parse_clean(
      "freejoint r {\n"
      " transxlimit -1 1\n"
      " transylimit -2 2\n"
      " transzlimit 3 -3\n"
      "}");
  ASSERT_EQ(f.joints.size(), 1u);
  const JointNode& j = f.joints[0];
  EXPECT_TRUE(IsRange(j.limits[kTransX], -1, 1, 2, 2));
  EXPECT_TRUE(IsRange(j.limits[kTransY], -2, 2, 3, 2));
  EXPECT_TRUE(IsRange(j.limits[kTransZ], 3, -3, 4, 2));  // as written, max first
  EXPECT_FALSE(j.limits[kRotX].given);
}

TEST(ParseSkel, ReadsActivateDofLinesInOrder) {
  const SkelFile f = parse_clean(
      "hingejoint h {\r\n"
      "  activateDOF RotZ\r\n"
      "  activateDOF RotX\r\n"
      "}\r\n"
      "prismaticjoint p { activateDOF TransX activateDOF TransY activateDOF TransZ activateDOF RotY }");
  ASSERT_EQ(f.joints.size(), 2u);
  const auto& h = f.joints[0].activated;
  ASSERT_EQ(h.size(), 2u);
  EXPECT_EQ(h[0].dof, kRotZ);
  EXPECT_EQ(h[0].loc.line, 2);
  EXPECT_EQ(h[0].loc.column, 3);
  EXPECT_EQ(h[1].dof, kRotX);
  EXPECT_EQ(h[1].loc.line, 3);
  const auto& p = f.joints[1].activated;
  ASSERT_EQ(p.size(), 4u);
  EXPECT_EQ(p[0].dof, kTransX);
  EXPECT_EQ(p[1].dof, kTransY);
  EXPECT_EQ(p[2].dof, kTransZ);
  EXPECT_EQ(p[3].dof, kRotY);
}

TEST(ParseSkel, AJointMayHaveAnyNumberOfChildren) {
  std::string text = "balljoint root {\n";
  constexpr int kChildren = 12;
  for (int i = 0; i < kChildren; ++i) text += "  balljoint c" + std::to_string(i) + " { }\n";
  text += "}\n";
  const SkelFile f = parse_clean(text);
  ASSERT_EQ(f.joints.size(), size_t{kChildren + 1});
  for (int i = 1; i <= kChildren; ++i) {
    EXPECT_EQ(f.joints[i].parent, 0) << i;
    EXPECT_EQ(f.joints[i].name, "c" + std::to_string(i - 1));
    EXPECT_EQ(f.joints[i].loc.line, i + 1);
  }
}

TEST(ParseSkel, ParentsFollowNestingAndLaterPropertiesBelongToTheOpenJoint) {
  const SkelFile f = parse_clean(
      "balljoint a {\n"
      "  balljoint b {\n"
      "    balljoint c { }\n"
      "  }\n"
      "  balljoint d { offset 1 0 0 }\n"
      "  pose 0 0 1\n"
      "}\n");
  ASSERT_EQ(f.joints.size(), 4u);
  EXPECT_EQ(f.joints[0].parent, -1);
  EXPECT_EQ(f.joints[1].parent, 0);
  EXPECT_EQ(f.joints[2].parent, 1);
  EXPECT_EQ(f.joints[3].parent, 0);
  EXPECT_EQ(f.joints[3].name, "d");
  EXPECT_TRUE(f.joints[3].offset.given);
  EXPECT_FALSE(f.joints[3].pose.given);
  EXPECT_TRUE(IsVec3(f.joints[0].pose, 0, 0, 1, 6, 3));
}

TEST(ParseSkel, SeveralTopLevelJointsMakeAForest) {
  const SkelFile f = parse_clean(
      "balljoint a { balljoint a1 { } }\n"
      "balljoint b { }\r"
      "balljoint c { balljoint c1 { } }");
  ASSERT_EQ(f.joints.size(), 5u);
  EXPECT_EQ(f.joints[0].parent, -1);
  EXPECT_EQ(f.joints[1].parent, 0);
  EXPECT_EQ(f.joints[2].parent, -1);
  EXPECT_EQ(f.joints[3].parent, -1);
  EXPECT_EQ(f.joints[4].parent, 3);
  EXPECT_EQ(f.joints[3].loc.line, 3);
}

TEST(ParseSkel, NamesAreKeptAsWritten) {
  const SkelFile f = parse_clean(
      "balljoint knuckle_1_2_right_1 { }\n"
      "balljoint leg.L { }\n"
      "balljoint \xE8\x82\xA9 { }\n"
      "balljoint 42 { }\n"
      "balljoint offset { }\n");
  ASSERT_EQ(f.joints.size(), 5u);
  EXPECT_EQ(f.joints[0].name, "knuckle_1_2_right_1");
  EXPECT_EQ(f.joints[1].name, "leg.L");
  EXPECT_EQ(f.joints[2].name, "\xE8\x82\xA9");
  EXPECT_EQ(f.joints[3].name, "42");
  EXPECT_EQ(f.joints[4].name, "offset");
}

TEST(ParseSkel, UnnamedJointsHaveAnEmptyName) {
  const SkelFile f = parse_clean(
      "balljoint {\n"
      " balljoint{ offset 0 1 0 }\n"
      "}");
  ASSERT_EQ(f.joints.size(), 2u);
  EXPECT_EQ(f.joints[0].name, "");
  EXPECT_EQ(f.joints[1].name, "");
  EXPECT_EQ(f.joints[1].parent, 0);
  EXPECT_EQ(f.joints[1].loc.line, 2);
  EXPECT_EQ(f.joints[1].loc.column, 2);
  EXPECT_TRUE(IsVec3(f.joints[1].offset, 0, 1, 0, 2, 13));
}

TEST(ParseSkel, DuplicateNamesAreDistinctJoints) {
  const SkelFile f = parse_clean("balljoint x { balljoint x { offset 1 0 0 } balljoint x { offset 2 0 0 } }");
  ASSERT_EQ(f.joints.size(), 3u);
  for (const JointNode& j : f.joints) EXPECT_EQ(j.name, "x");
  EXPECT_EQ(f.joints[1].parent, 0);
  EXPECT_EQ(f.joints[2].parent, 0);
  EXPECT_EQ(f.joints[1].offset.value[0], 1.0);
  EXPECT_EQ(f.joints[2].offset.value[0], 2.0);
}

TEST(ParseSkel, BracesGluedToWordsAndToEachOther) {
  const SkelFile f = parse_clean("balljoint root{balljoint leg{offset 1 2 3}}balljoint tail{}");
  ASSERT_EQ(f.joints.size(), 3u);
  EXPECT_EQ(f.joints[0].name, "root");
  EXPECT_EQ(f.joints[1].name, "leg");
  EXPECT_EQ(f.joints[1].parent, 0);
  EXPECT_TRUE(IsVec3(f.joints[1].offset, 1, 2, 3, 1, 30));
  EXPECT_EQ(f.joints[2].name, "tail");
  EXPECT_EQ(f.joints[2].parent, -1);
}

TEST(ParseSkel, JointLocationsCountEveryLineBreakStyle) {
  // Line 1 ends CR, line 2 CRLF, line 3 CR CR LF (so line 4 is empty), line 5 LF, line 6 CR.
  const SkelFile f = parse_clean(
      "balljoint a {\r"
      "  balljoint b {\r\n"
      "  }\r\r\n"
      "  balljoint c {\n"
      "  }\r"
      "}");
  ASSERT_EQ(f.joints.size(), 3u);
  EXPECT_EQ(f.joints[0].loc.line, 1);
  EXPECT_EQ(f.joints[1].loc.line, 2);
  EXPECT_EQ(f.joints[1].loc.column, 3);
  EXPECT_EQ(f.joints[2].loc.line, 5);
  EXPECT_EQ(f.joints[2].loc.column, 3);
}

TEST(ParseSkel, RepeatedKeywordKeepsTheLastValueAndWarnsAtTheSecond) {
  Diagnostics diag;
  const auto f = parse_skel(
      "balljoint a {\n"
      "  offset 1 2 3\n"
      "  pose 0 0 0\n"
      "  offset 4 5 6\n"
      "  rotxlimit 0 1\r\n"
      "\trotxlimit -1 2\n"
      "}",
      "in.skel", diag);
  ASSERT_TRUE(f.has_value()) << all_messages(diag);
  ASSERT_EQ(f->joints.size(), 1u);
  EXPECT_TRUE(IsVec3(f->joints[0].offset, 4, 5, 6, 4, 3));
  EXPECT_TRUE(IsRange(f->joints[0].limits[kRotX], -1, 2, 6, 2));
  ASSERT_EQ(diag.warnings.size(), 2u) << all_messages(diag);
  EXPECT_EQ(diag.warnings[0].severity, Severity::kWarning);
  EXPECT_EQ(diag.warnings[0].file, "in.skel");
  EXPECT_EQ(diag.warnings[0].loc.line, 4);
  EXPECT_EQ(diag.warnings[0].loc.column, 3);
  EXPECT_NE(diag.warnings[0].message.find("offset"), std::string::npos) << diag.warnings[0].message;
  EXPECT_EQ(diag.warnings[1].loc.line, 6);
  EXPECT_EQ(diag.warnings[1].loc.column, 2);
  EXPECT_NE(diag.warnings[1].message.find("rotxlimit"), std::string::npos) << diag.warnings[1].message;
}

TEST(ParseSkel, UnknownKeywordIsSkippedWithItsNumbersAndALocatedWarning) {
  Diagnostics diag;
  const auto f = parse_skel(
      "balljoint a {\n"
      "  offset 1 2 3\n"
      "  preRotation 1 0 0 0 1 0 0 0 1\n"
      "  pose 0.5 0 0\n"
      "  balljoint b { }\n"
      "}",
      "in.skel", diag);
  ASSERT_TRUE(f.has_value()) << all_messages(diag);
  ASSERT_EQ(f->joints.size(), 2u);
  EXPECT_TRUE(IsVec3(f->joints[0].offset, 1, 2, 3, 2, 3));
  EXPECT_TRUE(IsVec3(f->joints[0].pose, 0.5, 0, 0, 4, 3));
  EXPECT_EQ(f->joints[1].parent, 0);
  EXPECT_TRUE(diag.errors.empty());
  ASSERT_EQ(diag.warnings.size(), 1u) << all_messages(diag);
  EXPECT_EQ(diag.warnings[0].loc.line, 3);
  EXPECT_EQ(diag.warnings[0].loc.column, 3);
  EXPECT_NE(diag.warnings[0].message.find("preRotation"), std::string::npos) << diag.warnings[0].message;
}

TEST(ParseSkel, UnknownKeywordWithoutNumbersOrBetweenJointsIsSkipped) {
  {  // No numbers: the next keyword is read as usual.
    Diagnostics diag;
    const auto f = parse_skel("balljoint a {\r  hidden\r  offset 1 2 3\r}", "in.skel", diag);
    ASSERT_TRUE(f.has_value()) << all_messages(diag);
    EXPECT_TRUE(IsVec3(f->joints[0].offset, 1, 2, 3, 3, 3));
    ASSERT_EQ(diag.warnings.size(), 1u);
    EXPECT_EQ(diag.warnings[0].loc.line, 2);
    EXPECT_EQ(diag.warnings[0].loc.column, 3);
  }
  {  // At top level, between two joints.
    Diagnostics diag;
    const auto f = parse_skel("balljoint a { }\r\nscale 2\r\nballjoint b { }", "in.skel", diag);
    ASSERT_TRUE(f.has_value()) << all_messages(diag);
    ASSERT_EQ(f->joints.size(), 2u);
    EXPECT_EQ(f->joints[1].parent, -1);
    ASSERT_EQ(diag.warnings.size(), 1u);
    EXPECT_EQ(diag.warnings[0].loc.line, 2);
    EXPECT_EQ(diag.warnings[0].loc.column, 1);
  }
}

TEST(ParseSkel, HundredThousandNestedJointsParseWithoutRecursion) {
  constexpr int kDepth = 100000;
  std::string text;
  text.reserve(kDepth * 16);
  for (int i = 0; i < kDepth; ++i) text += "balljoint j{\n";
  text.append(kDepth, '}');
  const SkelFile f = parse_clean(text);
  ASSERT_EQ(f.joints.size(), size_t{kDepth});
  int wrong_parents = 0;
  for (int i = 0; i < kDepth; ++i) wrong_parents += f.joints[i].parent != i - 1;
  EXPECT_EQ(wrong_parents, 0);
  EXPECT_EQ(f.joints.back().loc.line, kDepth);
}

TEST(ParseSkelFile, ReadsTestSkelAsWritten) {
  Diagnostics diag;
  const auto f = parse_skel_file(data_file("test.skel"), diag);
  ASSERT_TRUE(f.has_value()) << all_messages(diag);
  EXPECT_TRUE(diag.warnings.empty()) << all_messages(diag);
  ASSERT_EQ(f->joints.size(), 6u);
  const JointNode& knee = f->joints[5];
  EXPECT_EQ(knee.name, "knee_r");
  // The parse tree keeps the pose as written; clamping is the builder's job.
  EXPECT_EQ(knee.pose.value[0], -3.0);
  EXPECT_EQ(knee.pose.value[1], 1.0);
  EXPECT_EQ(knee.pose.value[2], 2.0);
  EXPECT_EQ(knee.limits[kRotX].first, -2.0);
  EXPECT_EQ(knee.limits[kRotX].second, 0.0);
}

TEST(ParseSkelFile, ReadsDragonWithItsBareCrAndCrCrLfLines) {
  Diagnostics diag;
  const auto f = parse_skel_file(data_file("dragon.skel"), diag);
  ASSERT_TRUE(f.has_value()) << all_messages(diag);
  EXPECT_TRUE(diag.warnings.empty()) << all_messages(diag);
  ASSERT_EQ(f->joints.size(), 81u);
  // From the bytes: 7 property lines end CR, then the pose line ends CR CR LF
  // (two breaks), so each joint starts 9 lines after its parent, one tab deeper.
  EXPECT_EQ(f->joints[1].name, "shoulder_right_1");
  EXPECT_EQ(f->joints[1].loc.line, 10);
  EXPECT_EQ(f->joints[1].loc.column, 2);
  EXPECT_EQ(f->joints[2].name, "elbow_right_1");
  EXPECT_EQ(f->joints[2].loc.line, 19);
  EXPECT_EQ(f->joints[2].loc.column, 3);
}

TEST(ParseSkelFile, MissingFileIsAnErrorNotACrash) {
  Diagnostics diag;
  const std::string path = data_file("no_such_file.skel");
  const auto f = parse_skel_file(path, diag);
  EXPECT_FALSE(f.has_value());
  ASSERT_EQ(diag.errors.size(), 1u);
  EXPECT_EQ(diag.errors[0].file, path);
  // About the file as a whole: no line or column.
  EXPECT_EQ(diag.errors[0].loc.line, 0);
  EXPECT_EQ(diag.errors[0].loc.column, 0);
}

// ------------------------------------------------------- malformed inputs

TEST(ParseSkelErrors, ErrorIsFormattedAsFileLineColumn) {
  Diagnostics diag;
  EXPECT_FALSE(parse_skel("balljoint a {\r  offset 1 x 3\r}", "bad.skel", diag).has_value());
  ASSERT_EQ(diag.errors.size(), 1u);
  const std::string s = format_diagnostic(diag.errors[0]);
  EXPECT_EQ(s.rfind("bad.skel:2:12: error: ", 0), 0u) << s;
}

TEST(ParseSkelErrors, MissingClosingBraceIsAnErrorAtEndOfFile) {
  EXPECT_TRUE(FailsAt("balljoint root {\n  offset 0 0 0\n", 3, 1, {"expected", "'}'", "end of file", "root"}));
  // Bare CR; the inner joint is closed, the outer one is not.
  EXPECT_TRUE(FailsAt("balljoint root {\r  balljoint leg {\r  }\r", 4, 1, {"expected", "'}'", "root"}));
  // CRLF, the text ending in spaces after 4 + 10 columns.
  EXPECT_TRUE(FailsAt("balljoint a {\r\n  balljoint b {\r\n    pose 0 0 0  ", 3, 17,
                      {"expected", "'}'", "'b'", "end of file"}));
  // CR CR LF.
  EXPECT_TRUE(FailsAt("balljoint a {\r\r\n", 3, 1, {"expected", "end of file"}));
}

TEST(ParseSkelErrors, ExtraClosingBrace) {
  EXPECT_TRUE(FailsAt("balljoint a {\r\n}\r\n}", 3, 1, {"expected", "'}'"}));
  EXPECT_TRUE(FailsAt("balljoint a { } }", 1, 17, {"expected", "'}'"}));
  EXPECT_TRUE(FailsAt("balljoint a {\r}\r\r\n}", 4, 1, {"expected", "'}'"}));
  EXPECT_TRUE(FailsAt("}", 1, 1, {"expected", "'}'"}));
}

TEST(ParseSkelErrors, KeywordWithTooFewNumbers) {
  EXPECT_TRUE(FailsAt("balljoint a {\n  offset 1 2 }", 2, 14, {"expected", "offset", "'}'"}));
  EXPECT_TRUE(FailsAt("balljoint a {\r  rotxlimit -2 }\r", 2, 16, {"expected", "rotxlimit", "'}'"}));
  EXPECT_TRUE(FailsAt("balljoint a {\r\n  pose 1 2", 2, 11, {"expected", "pose", "end of file"}));
  // A joint keyword where the third number belongs.
  EXPECT_TRUE(FailsAt("balljoint a {\n  boxmin 1 2 balljoint b { } }", 2, 14, {"expected", "boxmin", "'balljoint'"}));
  EXPECT_TRUE(FailsAt("balljoint a {\n  transzlimit\n}", 3, 1, {"expected", "transzlimit", "'}'"}));
}

TEST(ParseSkelErrors, WordWhereANumberBelongs) {
  EXPECT_TRUE(FailsAt("balljoint a {\r  offset 1 x 3\r}", 2, 12, {"expected", "number", "'x'"}));
  EXPECT_TRUE(FailsAt("balljoint a {\r\n\r\n  pose 0 0 zero\r\n}", 3, 12, {"expected", "number", "'zero'"}));
  EXPECT_TRUE(FailsAt("balljoint a {\n  offset 1,5 0 0\n}", 2, 10, {"expected", "number", "'1,5'"}));
  EXPECT_TRUE(FailsAt("balljoint a {\n  rotylimit 0x1p3 1\n}", 2, 13, {"expected", "number", "'0x1p3'"}));
}

TEST(ParseSkelErrors, NanAndInfinityValues) {
  EXPECT_TRUE(FailsAt("balljoint a {\n  pose nan 0 0\n}", 2, 8, {"expected", "finite", "'nan'"}));
  EXPECT_TRUE(FailsAt("balljoint a {\r  boxmax 0 inf 0\r}", 2, 12, {"expected", "finite", "'inf'"}));
  // CR CR LF is two line breaks: rotzlimit is on line 3.
  EXPECT_TRUE(FailsAt("balljoint a {\r\r\n  rotzlimit -inf 0\r\r\n}", 3, 13, {"expected", "finite", "'-inf'"}));
}

TEST(ParseSkelErrors, OverflowingNumber) {
  EXPECT_TRUE(FailsAt("balljoint a {\n  offset 0 0 1e999\n}", 2, 14, {"expected", "finite", "'1e999'"}));
  EXPECT_TRUE(FailsAt("balljoint a {\r\n  transxlimit -1e999 0\r\n}", 2, 15, {"expected", "'-1e999'"}));
}

TEST(ParseSkelErrors, FileWithNoJoint) {
  // Empty: about the whole file (line 0), not a place in it.
  EXPECT_TRUE(FailsAt("", 0, 0, {"file is empty"}));
  EXPECT_TRUE(FailsAt("  \n\t\r\n ", 0, 0, {"file is empty (nothing but white space)", "expected a .skel skeleton"}));
  EXPECT_TRUE(FailsAt("\xEF\xBB\xBF", 0, 0, {"file is empty"}));
  {  // Only an unknown keyword: a warning for it, then the error at end of file.
    Diagnostics diag;
    EXPECT_FALSE(parse_skel("preRotation 1 0 0 0 1 0 0 0 1\n", "bad.skel", diag).has_value());
    ASSERT_EQ(diag.errors.size(), 1u);
    EXPECT_EQ(diag.errors[0].loc.line, 2);
    EXPECT_EQ(diag.errors[0].loc.column, 1);
    EXPECT_NE(diag.errors[0].message.find("expected"), std::string::npos);
    ASSERT_EQ(diag.warnings.size(), 1u);
    EXPECT_EQ(diag.warnings[0].loc.line, 1);
  }
}

TEST(ParseSkelErrors, BinaryBytes) {
  EXPECT_TRUE(FailsAt("balljoint a {\n\0\x01\x02\x03"sv, 2, 1, {"expected", "0x00"}));
  EXPECT_TRUE(FailsAt("\x89PNG\r\n\x1a\n", 1, 1, {"expected", "0x89"}));
  EXPECT_TRUE(FailsAt("balljoint a {\r  offset 1 2 3\r  \xFE\xFF\r}", 3, 3, {"expected", "0xFE"}));
}

TEST(ParseSkelErrors, MissingOpenBraceAfterTheName) {
  EXPECT_TRUE(FailsAt("balljoint leg\n  offset 1 2 3\n}", 2, 3, {"expected", "'{'", "'offset'"}));
  EXPECT_TRUE(FailsAt("balljoint", 1, 10, {"expected", "'{'", "end of file"}));
  EXPECT_TRUE(FailsAt("balljoint a b {", 1, 13, {"expected", "'{'", "'b'"}));
  EXPECT_TRUE(FailsAt("balljoint a }", 1, 13, {"expected", "'{'", "'}'"}));
  EXPECT_TRUE(FailsAt("balljoint a {\r\n  hingejoint h\r\n  }\r\n}", 3, 3, {"expected", "'{'", "'}'"}));
}

TEST(ParseSkelErrors, OpenBraceWhereNoJointOpens) {
  EXPECT_TRUE(FailsAt("{\n}", 1, 1, {"expected", "'{'"}));
  EXPECT_TRUE(FailsAt("  \r\n {", 2, 2, {"expected", "'{'"}));
  EXPECT_TRUE(FailsAt("balljoint a { }\r{", 2, 1, {"expected", "'{'"}));
  // Inside a joint, not after a joint name.
  EXPECT_TRUE(FailsAt("balljoint a {\n  {\n}", 2, 3, {"expected", "'{'"}));
}

TEST(ParseSkelErrors, PropertyOutsideAnyJoint) {
  EXPECT_TRUE(FailsAt("offset 1 2 3", 1, 1, {"expected", "'offset'"}));
  EXPECT_TRUE(FailsAt("balljoint a { }\r\npose 0 0 0", 2, 1, {"expected", "'pose'"}));
}

TEST(ParseSkelErrors, ActivateDofWithABadValue) {
  EXPECT_TRUE(FailsAt("hingejoint h {\n  activateDOF RotW\n}", 2, 15, {"expected", "RotX", "'RotW'"}));
  EXPECT_TRUE(FailsAt("hingejoint h {\r  activateDOF }", 2, 15, {"expected", "RotX", "'}'"}));
  EXPECT_TRUE(FailsAt("prismaticjoint p {\r\n  activateDOF 1\r\n}", 2, 15, {"expected", "TransX", "'1'"}));
  EXPECT_TRUE(FailsAt("hingejoint h { activateDOF", 1, 27, {"expected", "end of file"}));
}

}  // namespace
}  // namespace skel
