// Tests of skel/skin. The parser: every block with its values read back,
// any block order, glued braces, LF/CR/CRLF, unknown and repeated blocks,
// the weight-normalisation warning and its count, and every malformed input
// in its own block with its exact line:col (under CR and CRLF too), a huge
// declared count failing fast. check_skin: each mismatch against a
// skeleton. Skinning: results against matrices composed by the test's own
// 4x4 code (rotations written out, rigid inverses as [R^T | -R^T t]): rigid
// following, a 50/50 vertex halfway between the two rigid results, a
// non-uniform scale's inverse-transpose normal worked out by hand, the bind
// pose as the identity, unit normals, a skeleton past the inline joint
// table. The samples: counts from data/README.md, check_skin with their
// skeletons, the wasp skinned in its .skel pose against the skeleton's boxes.
#include "skel/skin.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <initializer_list>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "skel/forward_kinematics.h"
#include "tests/test_support.h"

namespace skel {
namespace {

using namespace std::literals;
using test_support::all_messages;
using test_support::data_file;

// A small valid mesh; the line numbers are those the error tests use.
const std::string kBase =
    "positions 3 {\n"                           // 1
    " 0 0 0\n"                                  // 2
    " 1 0 0\n"                                  // 3
    " 0 1 0\n"                                  // 4
    "}\n"                                       // 5
    "normals 3 {\n"                             // 6
    " 0 0 1\n"                                  // 7
    " 0 0 1\n"                                  // 8
    " 0 0 2\n"                                  // 9
    "}\n"                                       // 10
    "skinweights 3 {\n"                         // 11
    " 1 0 1\n"                                  // 12
    " 1 1 1\n"                                  // 13
    " 2 0 0.5 1 0.5\n"                          // 14
    "}\n"                                       // 15
    "triangles 1 {\n"                           // 16
    " 0 1 2\n"                                  // 17
    "}\n"                                       // 18
    "bindings 2 {\n"                            // 19
    " matrix { 1 0 0 0 1 0 0 0 1 0 0 0 }\n"     // 20
    " matrix { 1 0 0 0 1 0 0 0 1 0 1 0 }\n"     // 21
    "}\n";                                      // 22

// kBase with the one occurrence of `from` replaced by `to`.
std::string edited(std::string_view from, std::string_view to, std::string text = kBase) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  EXPECT_EQ(text.find(from, at + 1), std::string::npos) << "not unique: " << from;
  if (at == std::string::npos) return text;
  return text.replace(at, from.size(), to);
}

// `text` with every "\n" replaced by `eol`.
std::string with_eol(std::string_view text, std::string_view eol) {
  std::string out;
  for (char c : text) {
    if (c == '\n') out += eol;
    else out += c;
  }
  return out;
}

SkinMesh parse_clean(std::string_view text, const std::string& path = "in.skin") {
  Diagnostics diag;
  std::optional<SkinMesh> m = parse_skin(text, path, diag);
  EXPECT_TRUE(m.has_value()) << all_messages(diag);
  EXPECT_TRUE(diag.errors.empty() && diag.warnings.empty()) << all_messages(diag);
  return m.value_or(SkinMesh{});
}

// Text must fail: no result, exactly one error at line:column in "bad.skin"
// whose message contains every one of `parts`.
::testing::AssertionResult FailsAt(std::string_view text, int line, int column,
                                   std::initializer_list<std::string_view> parts) {
  Diagnostics diag;
  const std::optional<SkinMesh> m = parse_skin(text, "bad.skin", diag);
  return test_support::single_error_at(m.has_value(), diag, "bad.skin", line, column, parts);
}

// ---------------------------------------------------------------- parser

TEST(ParseSkin, EveryBlock) {
  const SkinMesh m = parse_clean(
      "positions 2 {\n 0.5 -1 2e-1\n .25 3 -4\n}\n"
      "normals 2 {\n 0 0 1\n 0 3 4\n}\n"
      "texcoords 2 {\n 0 1\n 0.5 0.25\n}\n"
      "skinweights 2 {\n 1 1 1.0\n 2 0 0.25 1 0.75\n}\n"
      "triangles 2 {\n 0 1 1\n 1 0 0\n}\n"
      "bindings 2 {\n"
      " matrix {\n  1 0 0\n  0 1 0\n  0 0 1\n  0 0.95 -0.15\n }\n"
      " matrix {\n  0 1 0\n  -1 0 0\n  0 0 1\n  1 2 3\n }\n"
      "}\n"
      "material chitin {\n texture tex/wasp.png\n}\n",
      "models/wasp.skin");
  EXPECT_EQ(m.path, "models/wasp.skin");
  ASSERT_EQ(m.positions.size(), 2u);
  EXPECT_EQ(m.positions[0], glm::dvec3(0.5, -1, 0.2));
  EXPECT_EQ(m.positions[1], glm::dvec3(0.25, 3, -4));
  ASSERT_EQ(m.normals.size(), 2u);
  EXPECT_EQ(m.normals[1], glm::dvec3(0, 3, 4));  // kept as written; skinning normalizes
  ASSERT_EQ(m.texcoords.size(), 2u);
  EXPECT_EQ(m.texcoords[1], glm::dvec2(0.5, 0.25));
  EXPECT_EQ(m.influence_begin, (std::vector<int>{0, 1, 3}));
  ASSERT_EQ(m.influences.size(), 3u);
  EXPECT_EQ(m.influences[0].joint, 1);
  EXPECT_EQ(m.influences[0].weight, 1.0f);
  EXPECT_EQ(m.influences[1].joint, 0);
  EXPECT_EQ(m.influences[1].weight, 0.25f);
  EXPECT_EQ(m.influences[2].joint, 1);
  EXPECT_EQ(m.influences[2].weight, 0.75f);
  ASSERT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(m.triangles[0], (std::array<int, 3>{0, 1, 1}));
  EXPECT_EQ(m.triangles[1], (std::array<int, 3>{1, 0, 0}));
  ASSERT_EQ(m.bindings.size(), 2u);
  // Rows a b c d are the columns of B (glm indexes columns first).
  EXPECT_EQ(m.bindings[0][3], glm::dvec4(0, 0.95, -0.15, 1));
  EXPECT_EQ(m.bindings[1][0], glm::dvec4(0, 1, 0, 0));
  EXPECT_EQ(m.bindings[1][1], glm::dvec4(-1, 0, 0, 0));
  EXPECT_EQ(m.bindings[1][2], glm::dvec4(0, 0, 1, 0));
  EXPECT_EQ(m.bindings[1][3], glm::dvec4(1, 2, 3, 1));
  // B maps the joint's x axis to its a row: (1,0,0) -> (0,1,0).
  EXPECT_EQ(m.bindings[1] * glm::dvec4(1, 0, 0, 0), glm::dvec4(0, 1, 0, 0));
  EXPECT_EQ(m.material_name, "chitin");
  EXPECT_EQ(m.texture, "models/tex/wasp.png");
}

TEST(ParseSkin, TexturePathsResolveAgainstTheSkinFile) {
  const std::string mat = "material m { texture skin.png }\n";
  EXPECT_EQ(parse_clean(kBase + mat, "a.skin").texture, "skin.png");
  EXPECT_EQ(parse_clean(kBase + mat, "/data/meshes/a.skin").texture, "/data/meshes/skin.png");
  EXPECT_EQ(parse_clean(kBase + "material m { texture /abs/skin.png }", "/data/a.skin").texture, "/abs/skin.png");
  const SkinMesh none = parse_clean(kBase + "material plain { }");
  EXPECT_EQ(none.material_name, "plain");
  EXPECT_EQ(none.texture, "");
  EXPECT_EQ(parse_clean(kBase).material_name, "");
  EXPECT_TRUE(parse_clean(kBase).texcoords.empty());
}

TEST(ParseSkin, BlocksInAnyOrderWithGluedBraces) {
  const SkinMesh m = parse_clean(
      "material m{texture t.png}bindings 1{matrix{1 0 0 0 1 0 0 0 1 0 0 0}}triangles 0{}"
      "skinweights 1{1 0 1}normals 1{0 1 0}positions 1{7 8 9}");
  EXPECT_EQ(m.positions, (std::vector<glm::dvec3>{{7, 8, 9}}));
  EXPECT_EQ(m.normals, (std::vector<glm::dvec3>{{0, 1, 0}}));
  EXPECT_TRUE(m.triangles.empty());
  EXPECT_EQ(m.bindings.size(), 1u);
  EXPECT_EQ(m.texture, "t.png");
}

TEST(ParseSkin, AcceptsEveryLineBreak) {
  for (std::string_view eol : {"\n"sv, "\r"sv, "\r\n"sv}) {
    const SkinMesh m = parse_clean(with_eol(kBase, eol));
    EXPECT_EQ(m.positions.size(), 3u);
    EXPECT_EQ(m.influences.size(), 4u);
    EXPECT_EQ(m.bindings.size(), 2u);
  }
}

TEST(ParseSkin, WeightsNotSummingToOneAreNormalizedWithOneWarningThatCounts) {
  Diagnostics diag;
  const auto m = parse_skin(edited("skinweights 3 {\n 1 0 1\n 1 1 1\n 2 0 0.5 1 0.5\n}",
                                   "skinweights 3 {\n 1 0 2\n 1 1 1.00005\n 2 0 0.3 1 0.3\n}"),
                            "in.skin", diag);
  ASSERT_TRUE(m.has_value()) << all_messages(diag);
  ASSERT_EQ(diag.warnings.size(), 1u) << all_messages(diag);
  EXPECT_EQ(diag.warnings[0].loc.line, 11);
  EXPECT_EQ(diag.warnings[0].loc.column, 1);
  // 2 and 0.6 are off; 1.00005 is within 1e-4 (but still normalized).
  EXPECT_NE(diag.warnings[0].message.find("the weights of 2 vertices do not sum to 1"), std::string::npos)
      << diag.warnings[0].message;
  ASSERT_EQ(m->influences.size(), 4u);
  EXPECT_FLOAT_EQ(m->influences[0].weight, 1.0f);
  EXPECT_FLOAT_EQ(m->influences[1].weight, 1.0f);
  EXPECT_FLOAT_EQ(m->influences[2].weight, 0.5f);
  EXPECT_FLOAT_EQ(m->influences[3].weight, 0.5f);

  Diagnostics one;
  ASSERT_TRUE(parse_skin(edited("\n 1 1 1\n", "\n 1 1 0.5\n"), "in.skin", one).has_value());
  ASSERT_EQ(one.warnings.size(), 1u);
  EXPECT_NE(one.warnings[0].message.find("of 1 vertex do"), std::string::npos) << one.warnings[0].message;
}

TEST(ParseSkin, UnknownKeywordsWarnAndAreSkipped) {
  Diagnostics diag;
  const std::string text = "exporter 3 1\n" + edited(" matrix { 1 0 0 0 1 0 0 0 1 0 0 0 }\n",
                                                    " jointname { root }\n matrix { 1 0 0 0 1 0 0 0 1 0 0 0 }\n") +
                           "extras group { a b { c } }\nmaterial m {\n shininess 30\n texture t.png\n}\n";
  const auto m = parse_skin(text, "in.skin", diag);
  ASSERT_TRUE(m.has_value()) << all_messages(diag);
  EXPECT_EQ(m->bindings.size(), 2u);
  EXPECT_EQ(m->texture, "t.png");
  ASSERT_EQ(diag.warnings.size(), 4u) << all_messages(diag);
  EXPECT_EQ(diag.warnings[0].loc.line, 1);
  EXPECT_NE(diag.warnings[0].message.find("'exporter' skipped with the 2 numbers"), std::string::npos);
  EXPECT_EQ(diag.warnings[1].loc.line, 21);
  EXPECT_EQ(diag.warnings[1].loc.column, 2);
  EXPECT_EQ(diag.warnings[2].loc.line, 25);
  EXPECT_EQ(diag.warnings[3].loc.line, 27);
  EXPECT_EQ(diag.warnings[3].loc.column, 2);
}

TEST(ParseSkin, RepeatedBlocksWarnAndKeepTheLast) {
  Diagnostics diag;
  const auto m = parse_skin(kBase + "triangles 2 { 0 1 2 2 1 0 }\nmaterial a { }\nmaterial b { texture x y texture z }",
                            "in.skin", diag);
  ASSERT_TRUE(m.has_value()) << all_messages(diag);
  EXPECT_EQ(m->triangles.size(), 2u);
  EXPECT_EQ(m->material_name, "b");
  EXPECT_EQ(m->texture, "z");
  ASSERT_EQ(diag.warnings.size(), 4u) << all_messages(diag);
  EXPECT_EQ(diag.warnings[0].loc.line, 23);
  EXPECT_NE(diag.warnings[0].message.find("'triangles' block given twice (first at 16:1)"), std::string::npos);
  EXPECT_NE(diag.warnings[1].message.find("'material' block given twice (first at 24:1)"), std::string::npos);
  // `texture x y`: y is an unknown word, then texture repeats.
  EXPECT_NE(diag.warnings[2].message.find("'y'"), std::string::npos) << diag.warnings[2].message;
  EXPECT_NE(diag.warnings[3].message.find("'texture' given twice"), std::string::npos);
}

// ---------------------------------------------------------------- parser errors

TEST(ParseSkinErrors, MissingBlocks) {
  EXPECT_TRUE(FailsAt("", 0, 0, {"file is empty"}));
  EXPECT_TRUE(FailsAt(edited("bindings 2 {\n matrix { 1 0 0 0 1 0 0 0 1 0 0 0 }\n matrix { 1 0 0 0 1 0 0 0 1 0 1 0 }\n}\n", ""),
                      19, 1, {"expected a 'bindings N { ... }' block"}));
  EXPECT_TRUE(FailsAt(edited("normals 3 {\n 0 0 1\n 0 0 1\n 0 0 2\n}\n", ""), 18, 1, {"'normals N { ... }'"}));
}

TEST(ParseSkinErrors, ABlockHoldingOtherThanItsCountSaysBothAtTheBlock) {
  EXPECT_TRUE(FailsAt(edited("positions 3 {", "positions 4 {"), 1, 1, {"the 'positions 4' block holds 3 vertices, not 4"}));
  EXPECT_TRUE(FailsAt(edited("normals 3 {", "normals 4 {"), 6, 1, {"the 'normals 4' block holds 3 normals, not 4"}));
  EXPECT_TRUE(FailsAt(edited("skinweights 3 {", "skinweights 2 {"), 11, 1, {"'skinweights 2' block holds 3 vertices, not 2"}));
  EXPECT_TRUE(FailsAt(edited(" 0 1 2\n}", " 0 1 2 2 1 0\n}"), 16, 1, {"the 'triangles 1' block holds 2 triangles, not 1"}));
  EXPECT_TRUE(FailsAt(edited("bindings 2 {", "bindings 3 {"), 19, 1, {"the 'bindings 3' block holds 2 matrices, not 3"}));
  EXPECT_TRUE(FailsAt(kBase + "texcoords 3 { 0 0 1 1 }", 23, 1, {"the 'texcoords 3' block holds 2 texture coordinates, not 3"}));
  EXPECT_TRUE(FailsAt(edited("bindings 2 {", "bindings 1 {"), 19, 1, {"holds 2 matrices, not 1"}));
}

TEST(ParseSkinErrors, PerVertexBlocksMustMatchPositions) {
  EXPECT_TRUE(FailsAt(edited("positions 3 {\n 0 0 0\n 1 0 0\n 0 1 0\n", "positions 4 {\n 0 0 0\n 1 0 0\n 0 1 0 5 5 5\n"), 6,
                      1, {"the 'normals 3' block holds 3 normals but the 'positions 4' block at 1:1 holds 4 vertices"}));
  EXPECT_TRUE(FailsAt(kBase + "texcoords 2 {\n 0 0\n 1 1\n}", 23, 1,
                      {"'texcoords 2' block holds 2 texture coordinates but the 'positions 3' block at 1:1 holds 3"}));
}

TEST(ParseSkinErrors, IndicesOutOfRange) {
  EXPECT_TRUE(FailsAt(edited(" 0 1 2\n}", " 0 1 3\n}"), 17, 6,
                      {"expected a vertex index below 3 (the 'positions 3' block at 1:1) in triangle 0, found 3"}));
  EXPECT_TRUE(FailsAt(edited(" 0 1 2\n}", " 0 -1 2\n}"), 17, 4,
                      {"expected the second vertex index of triangle 0 >= 0, found '-1'"}));
  EXPECT_TRUE(FailsAt(edited(" 0 1 2\n}", " 0 1 2.5\n}"), 17, 6, {"whole number", "'2.5'"}));
  EXPECT_TRUE(FailsAt(edited("\n 1 1 1\n", "\n 1 -1 1\n"), 13, 4,
                      {"expected the joint index of attachment 0 of vertex 1 >= 0, found '-1'"}));
  EXPECT_TRUE(FailsAt(edited("\n 1 1 1\n", "\n 1 2 1\n"), 13, 4,
                      {"expected a joint index below 2 (the 'bindings 2' block at 19:1) in attachment 0 of vertex 1, found 2"}));
  EXPECT_TRUE(FailsAt(edited("\n 1 1 1\n", "\n 1 3000000000 1\n"), 13, 4, {"below 2147483648"}));
}

TEST(ParseSkinErrors, NanAndInfinity) {
  EXPECT_TRUE(FailsAt(edited("\n 1 0 0\n 0 1 0\n}", "\n 1 nan 0\n 0 1 0\n}"), 3, 4, {"finite", "the y of vertex 1", "'nan'"}));
  EXPECT_TRUE(FailsAt(edited(" 0 0 2\n", " 0 0 -inf\n"), 9, 6, {"finite", "the z of normal 2"}));
  EXPECT_TRUE(FailsAt(edited(" 2 0 0.5 1 0.5\n", " 2 0 0.5 1 1e999\n"), 14, 12, {"finite", "the weight of attachment 1 of vertex 2"}));
  EXPECT_TRUE(FailsAt(edited(" matrix { 1 0 0 0 1 0 0 0 1 0 1 0 }", " matrix { 1 0 0 0 1 0 0 0 1 0 NaN 0 }"), 21, 31,
                      {"finite", "number 2 of row d (origin) of matrix 1"}));
  EXPECT_TRUE(FailsAt(kBase + "texcoords 3 { 0 0 1 1 INF 0 }", 23, 23, {"finite", "the u of texture coordinate 2"}));
}

TEST(ParseSkinErrors, MalformedTokens) {
  EXPECT_TRUE(FailsAt(edited("\n 0 0 0\n", "\n 0 0.5x 0\n"), 2, 4, {"expected a number as the y of vertex 0, found '0.5x'"}));
  EXPECT_TRUE(FailsAt(edited("positions 3 {", "positions abc {"), 1, 11, {"expected a number as the count after 'positions', found 'abc'"}));
  EXPECT_TRUE(FailsAt(edited("positions 3 {", "positions 2.5 {"), 1, 11, {"whole number >= 0", "'2.5'"}));
  EXPECT_TRUE(FailsAt(edited("positions 3 {", "positions -1 {"), 1, 11, {"whole number >= 0", "'-1'"}));
  EXPECT_TRUE(FailsAt(edited("positions 3 {", "positions {"), 1, 11, {"expected a number as the count after 'positions', found '{'"}));
  EXPECT_TRUE(FailsAt(edited("positions 3 {", "positions 3"), 2, 2, {"expected '{' after 'positions 3', found '0'"}));
  EXPECT_TRUE(FailsAt(edited(" 1 0 1\n", " 1.5 0 1\n"), 12, 2, {"whole number >= 0 as the number of attachments of vertex 0"}));
  EXPECT_TRUE(FailsAt(edited(" 1 0 1\n", " 1 0 -1\n"), 12, 6, {"expected a weight >= 0", "'-1'"}));
  EXPECT_TRUE(FailsAt(edited(" 1 0 1\n", " 1 x 1\n"), 12, 4, {"expected a number as the joint index of attachment 0 of vertex 0, found 'x'"}));
}

TEST(ParseSkinErrors, ZeroWeightsNormalsAndSingularBindings) {
  EXPECT_TRUE(FailsAt(edited(" 1 0 1\n", " 1 0 0\n"), 12, 2, {"vertex 0", "weights that sum to 0"}));
  EXPECT_TRUE(FailsAt(edited(" 1 0 1\n", " 0\n"), 12, 2, {"vertex 0", "no attachments"}));
  EXPECT_TRUE(FailsAt(edited(" 0 0 2\n", " 0 0 0\n"), 9, 2, {"expected a non-zero normal as normal 2"}));
  EXPECT_TRUE(FailsAt(edited(" matrix { 1 0 0 0 1 0 0 0 1 0 0 0 }", " matrix { 1 0 0 0 1 0 0 0 0 0 0 0 }"), 20, 2,
                      {"expected an invertible bind matrix as matrix 0, found one with determinant 0"}));
}

TEST(ParseSkinErrors, MatricesOfTheWrongSize) {
  EXPECT_TRUE(FailsAt(edited(" matrix { 1 0 0 0 1 0 0 0 1 0 0 0 }", " matrix { 1 0 0 0 1 0 0 0 1 0 0 }"), 20, 33,
                      {"expected a number as number 3 of row d (origin) of matrix 0, found '}'"}));
  EXPECT_TRUE(FailsAt(edited(" matrix { 1 0 0 0 1 0 0 0 1 0 0 0 }", " matrix { 1 0 0 0 1 0 0 0 1 0 0 0 7 }"), 20, 35,
                      {"expected '}' after the 12 numbers of matrix 0 opened at 20:2, found '7'"}));
  EXPECT_TRUE(FailsAt(edited("1 0 1 0 }\n}", "1 0 1 0 }\n 7 }"), 22, 2, {"found number '7' (too many numbers in the previous matrix?)"}));
  EXPECT_TRUE(FailsAt(edited(" matrix { 1 0 0 0 1 0 0 0 1 0 0 0 }", " matrix 1 0 0 0 1 0 0 0 1 0 0 0 }"), 20, 9,
                      {"expected '{' after 'matrix', found '1'"}));
}

TEST(ParseSkinErrors, MissingAndStrayBraces) {
  EXPECT_TRUE(FailsAt("positions 3 {\n 0 0 0\n", 3, 1,
                      {"expected '}' to close the 'positions 3' block opened at 1:1 (1 vertex read), found end of file"}));
  EXPECT_TRUE(FailsAt(edited("0 1 0\n}\nnormals", "0 1 0\n\nnormals"), 6, 1,
                      {"found 'normals' inside the 'positions 3' block opened at 1:1 (missing '}'?)"}));
  EXPECT_TRUE(FailsAt(edited("\n 0 1 0\n}", "\n 0 1\n}"), 5, 1, {"expected a number as the z of vertex 2, found '}'"}));
  EXPECT_TRUE(FailsAt(edited("\n 0 1 0\n}", "\n 0 1 0 {\n}"), 4, 8, {"expected a vertex (x y z) or '}', found '{'"}));
  EXPECT_TRUE(FailsAt(kBase + "}", 23, 1, {"expected a block (positions,", "found '}'"}));
  EXPECT_TRUE(FailsAt(kBase + "{", 23, 1, {"found '{'"}));
  EXPECT_TRUE(FailsAt(kBase + "5", 23, 1, {"found number '5'"}));
  EXPECT_TRUE(FailsAt(kBase + "matrix { }", 23, 1, {"found 'matrix' outside a 'bindings' block"}));
  EXPECT_TRUE(FailsAt(kBase + "texture a.png", 23, 1, {"found 'texture' outside a 'material' block"}));
  EXPECT_TRUE(FailsAt(kBase + "extras {", 23, 9, {"expected '}' to close block 'extras' opened at 23:8"}));
}

TEST(ParseSkinErrors, MalformedMaterials) {
  EXPECT_TRUE(FailsAt(kBase + "material { texture a.png }", 23, 10, {"expected a material name after 'material', found '{'"}));
  EXPECT_TRUE(FailsAt(kBase + "material m texture a.png }", 23, 12, {"expected '{' after 'material m', found 'texture'"}));
  EXPECT_TRUE(FailsAt(kBase + "material m { texture }", 23, 22, {"expected a file name after 'texture', found '}'"}));
  EXPECT_TRUE(FailsAt(kBase + "material m { texture a.png", 23, 27,
                      {"expected '}' to close the 'material m' block opened at 23:1, found end of file"}));
  EXPECT_TRUE(FailsAt(kBase + "material m { 5 }", 23, 14, {"expected 'texture' or '}'", "'5'"}));
  EXPECT_TRUE(FailsAt(kBase + "material m { texture a.png\npositions 1 { 0 0 0 } }", 24, 1, {"'positions'", "(missing '}'?)"}));
}

TEST(ParseSkinErrors, SameLocationsUnderCrAndCrlf) {
  for (std::string_view eol : {"\r"sv, "\r\n"sv}) {
    EXPECT_TRUE(FailsAt(with_eol(edited(" 0 1 2\n}", " 0 1 3\n}"), eol), 17, 6, {"below 3"}));
    EXPECT_TRUE(FailsAt(with_eol(edited("\n 1 1 1\n", "\n 1 -1 1\n"), eol), 13, 4, {">= 0"}));
    EXPECT_TRUE(FailsAt(with_eol(edited("normals 3 {", "normals 4 {"), eol), 6, 1, {"holds 3 normals, not 4"}));
    EXPECT_TRUE(FailsAt(with_eol(edited(" 0 0 2\n", " 0 0 -inf\n"), eol), 9, 6, {"finite"}));
    EXPECT_TRUE(FailsAt(with_eol("positions 3 {\n 0 0 0\n", eol), 3, 1, {"end of file"}));
    EXPECT_TRUE(FailsAt(with_eol(kBase + "material m { texture }", eol), 23, 22, {"file name"}));
  }
}

TEST(ParseSkinErrors, AHugeCountIsNotTrustedForAllocation) {
  const auto start = std::chrono::steady_clock::now();
  EXPECT_TRUE(FailsAt("positions 4000000000 {\n 0 0 0\n 1 0 0\n}\n", 1, 1,
                      {"the 'positions 4000000000' block holds 2 vertices, not 4000000000"}));
  EXPECT_TRUE(FailsAt(edited("triangles 1 {", "triangles 1e300 {"), 16, 1, {"holds 1 triangle, not 1e300"}));
  // K is not trusted either: the pairs run into the '}'.
  EXPECT_TRUE(FailsAt(edited("\n 1 0 1\n", "\n 4000000000 0 1\n"), 15, 1,
                      {"expected a number as the joint index of attachment 5 of vertex 0, found '}'"}));
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
}

TEST(ParseSkinErrors, ByteLevelErrorsComeFromTheLexer) {
  EXPECT_TRUE(FailsAt("positions 1 {\n \x01 }", 2, 2, {"control byte"}));
}

TEST(LoadSkin, MissingFileAndStrictMode) {
  Diagnostics diag;
  EXPECT_FALSE(load_skin("/nonexistent/wasp.skin", {}, diag).has_value());
  ASSERT_EQ(diag.errors.size(), 1u);
  EXPECT_EQ(diag.errors[0].loc.line, 0);  // about the whole file

  test_support::TempDir dir("skelray_skin_");
  const std::string path = dir.file("odd.skin");
  test_support::write_bytes(path, with_eol("fps 24\n" + kBase, "\r\n"));
  Diagnostics lenient;
  const auto m = load_skin(path, {}, lenient);
  ASSERT_TRUE(m.has_value()) << all_messages(lenient);
  EXPECT_EQ(m->path, path);
  EXPECT_EQ(lenient.warnings.size(), 1u);
  Diagnostics strict;
  EXPECT_FALSE(load_skin(path, LoadOptions{true}, strict).has_value());
  ASSERT_EQ(strict.errors.size(), 1u);
  EXPECT_EQ(strict.errors[0].loc.line, 1);
}

// ---------------------------------------------------------------- check_skin

Skeleton skeleton_of(size_t joints) {
  Skeleton s;
  s.source = "hand.skel";
  s.joints.resize(joints);
  return s;
}

TEST(CheckSkin, EachMismatch) {
  const SkinMesh good = parse_clean(kBase);
  EXPECT_EQ(check_skin(good, skeleton_of(2)), "");
  EXPECT_EQ(check_skin(good, skeleton_of(3)), "expected one binding per joint of skeleton 'hand.skel' (3 joints), found 2 bindings in skin 'in.skin'");

  SkinMesh m = good;
  m.influences[3].joint = 5;  // vertex 2's second attachment
  EXPECT_EQ(check_skin(m, skeleton_of(2)),
            "skin 'in.skin': vertex 2 is bound to joint 5, beyond skeleton 'hand.skel' with 2 joints (0..1)");
  m = good;
  m.influences[0].joint = -1;
  EXPECT_NE(check_skin(m, skeleton_of(2)).find("vertex 0 is bound to joint -1"), std::string::npos);

  m = good;
  m.normals.pop_back();
  EXPECT_EQ(check_skin(m, skeleton_of(2)), "skin 'in.skin' has 3 vertices but 2 normals");
  m = good;
  m.texcoords.assign(2, glm::dvec2(0));
  EXPECT_EQ(check_skin(m, skeleton_of(2)), "skin 'in.skin' has 3 vertices but 2 texture coordinates");
  m.texcoords.assign(3, glm::dvec2(0));
  EXPECT_EQ(check_skin(m, skeleton_of(2)), "");
  m = good;
  m.positions.push_back({0, 0, 0});
  m.normals.push_back({0, 0, 1});
  EXPECT_EQ(check_skin(m, skeleton_of(2)), "skin 'in.skin' has 4 vertices but skin weights for 3 vertices");
  m = good;
  m.influence_begin.back() = 3;
  EXPECT_NE(check_skin(m, skeleton_of(2)).find("influence table"), std::string::npos);
  m = good;
  m.triangles[0][1] = 3;
  EXPECT_EQ(check_skin(m, skeleton_of(2)), "skin 'in.skin': triangle 0 uses vertex 3, beyond its 3 vertices");
}

// ---------------------------------------------------------------- skinning, with the test's own matrices

// A 4x4 matrix, row-major: m[row][column], column vectors.
struct M4 {
  double m[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
};

M4 mul(const M4& a, const M4& b) {
  M4 r;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      r.m[i][j] = 0;
      for (int k = 0; k < 4; ++k) r.m[i][j] += a.m[i][k] * b.m[k][j];
    }
  return r;
}

glm::dvec3 apply(const M4& a, glm::dvec3 p, double w = 1) {
  const double in[4] = {p.x, p.y, p.z, w};
  double out[3];
  for (int i = 0; i < 3; ++i) out[i] = a.m[i][0] * in[0] + a.m[i][1] * in[1] + a.m[i][2] * in[2] + a.m[i][3] * in[3];
  return {out[0], out[1], out[2]};
}

// Rotation by `deg` about x (axis 0) or z (axis 2), then translation t: [R | t].
M4 rigid(int axis, double deg, glm::dvec3 t) {
  const double c = std::cos(deg * std::numbers::pi / 180), s = std::sin(deg * std::numbers::pi / 180);
  M4 r;
  if (axis == 0) {
    r.m[1][1] = c; r.m[1][2] = -s;
    r.m[2][1] = s; r.m[2][2] = c;
  } else {
    r.m[0][0] = c; r.m[0][1] = -s;
    r.m[1][0] = s; r.m[1][1] = c;
  }
  r.m[0][3] = t.x; r.m[1][3] = t.y; r.m[2][3] = t.z;
  return r;
}

// [R | t]^-1 = [R^T | -R^T t].
M4 rigid_inverse(const M4& a) {
  M4 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = a.m[j][i];
  for (int i = 0; i < 3; ++i) r.m[i][3] = -(r.m[i][0] * a.m[0][3] + r.m[i][1] * a.m[1][3] + r.m[i][2] * a.m[2][3]);
  return r;
}

glm::dmat4 to_glm(const M4& a) {
  glm::dmat4 g;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) g[c][r] = a.m[r][c];
  return g;
}

M4 from_glm(const glm::dmat4& g) {
  M4 a;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) a.m[r][c] = g[c][r];
  return a;
}

void expect_near(glm::vec3 got, glm::dvec3 want, double tol, const std::string& what) {
  EXPECT_NEAR(got.x, want.x, tol) << what;
  EXPECT_NEAR(got.y, want.y, tol) << what;
  EXPECT_NEAR(got.z, want.z, tol) << what;
}

// Three vertices: on joint 0 alone, on joint 1 alone, half on each.
SkinMesh two_joint_mesh(const M4& b0, const M4& b1) {
  SkinMesh m;
  m.positions = {{1, 2, 3}, {-0.5, 0.25, 2}, {0.3, -1, 0.7}};
  m.normals = {{0, 0, 1}, {1, 0, 0}, {0, 0.6, 0.8}};
  m.influence_begin = {0, 1, 2, 4};
  m.influences = {{0, 1.0f}, {1, 1.0f}, {0, 0.5f}, {1, 0.5f}};
  m.bindings = {to_glm(b0), to_glm(b1)};
  return m;
}

TEST(SkinVertices, RigidFollowersAndAHalfwayVertex) {
  const M4 b0 = rigid(2, 30, {1, 0, 0}), b1 = rigid(0, -20, {0, 1, 0.5});
  const M4 w0 = rigid(2, 90, {0, 2, 0}), w1 = rigid(0, 45, {1, 1, 1});
  const SkinMesh mesh = two_joint_mesh(b0, b1);
  const M4 s0 = mul(w0, rigid_inverse(b0)), s1 = mul(w1, rigid_inverse(b1));
  std::vector<glm::vec3> p, n;
  skin_vertices(mesh, {to_glm(w0), to_glm(w1)}, p, n);
  ASSERT_EQ(p.size(), 3u);
  ASSERT_EQ(n.size(), 3u);
  expect_near(p[0], apply(s0, mesh.positions[0]), 1e-5, "rigid on joint 0");
  expect_near(p[1], apply(s1, mesh.positions[1]), 1e-5, "rigid on joint 1");
  const glm::dvec3 half = (apply(s0, mesh.positions[2]) + apply(s1, mesh.positions[2])) * 0.5;
  expect_near(p[2], half, 1e-5, "halfway between the rigid results");
  // Rigid matrices: the inverse transpose is the rotation itself.
  expect_near(n[0], apply(s0, mesh.normals[0], 0), 1e-6, "normal on joint 0");
  expect_near(n[1], apply(s1, mesh.normals[1], 0), 1e-6, "normal on joint 1");
  const glm::dvec3 nh = apply(s0, mesh.normals[2], 0) + apply(s1, mesh.normals[2], 0);
  expect_near(n[2], nh / std::sqrt(nh.x * nh.x + nh.y * nh.y + nh.z * nh.z), 1e-6, "blended normal");
}

TEST(SkinVertices, NonUniformScaleUsesTheInverseTransposeForNormals) {
  SkinMesh m;
  m.positions = {{1, 1, 0}};
  m.normals = {{1, 1, 0}};  // of the plane x + y = const
  m.influence_begin = {0, 1};
  m.influences = {{0, 1.0f}};
  m.bindings = {glm::dmat4(1.0)};
  M4 scale;
  scale.m[0][0] = 2;
  std::vector<glm::vec3> p, n;
  skin_vertices(m, {to_glm(scale)}, p, n);
  // x stretched by 2: the point goes to (2, 1, 0); the plane x/2 + y = const
  // has normal (1/2, 1, 0), normalized: (1, 2, 0)/sqrt(5).
  expect_near(p[0], {2, 1, 0}, 1e-6, "scaled point");
  expect_near(n[0], glm::dvec3(1, 2, 0) / std::sqrt(5.0), 1e-6, "scaled normal");
}

TEST(SkinVertices, TheBindPoseLeavesEverythingInPlace) {
  const M4 b0 = rigid(2, 30, {1, 0, 0}), b1 = rigid(0, -20, {0, 1, 0.5});
  const SkinMesh mesh = two_joint_mesh(b0, b1);
  std::vector<glm::vec3> p, n;
  skin_vertices(mesh, mesh.bindings, p, n);
  for (size_t v = 0; v < 3; ++v) {
    expect_near(p[v], mesh.positions[v], 1e-6, "vertex " + std::to_string(v));
    expect_near(n[v], mesh.normals[v], 1e-6, "normal " + std::to_string(v));  // already unit
  }
}

TEST(SkinVertices, ReusesOutputsOfTheRightSize) {
  const SkinMesh mesh = two_joint_mesh(rigid(2, 10, {0, 0, 0}), rigid(0, 10, {0, 0, 0}));
  std::vector<glm::vec3> p(3), n(3);
  const glm::vec3* p_data = p.data();
  const glm::vec3* n_data = n.data();
  skin_vertices(mesh, mesh.bindings, p, n);
  EXPECT_EQ(p.data(), p_data);
  EXPECT_EQ(n.data(), n_data);
  std::vector<glm::vec3> big(10), big_n(1);
  skin_vertices(mesh, mesh.bindings, big, big_n);
  EXPECT_EQ(big.size(), 3u);
  EXPECT_EQ(big_n.size(), 3u);
}

TEST(SkinVertices, SeventyJoints) {
  const size_t joints = 70;
  SkinMesh m;
  m.positions = {{1, 0, 0}, {0, 1, 0}};
  m.normals = {{0, 1, 0}, {1, 0, 0}};
  m.influence_begin = {0, 1, 2};
  m.influences = {{static_cast<int>(joints - 1), 1.0f}, {0, 1.0f}};
  m.bindings.assign(joints, glm::dmat4(1.0));
  std::vector<glm::dmat4> world(joints, glm::dmat4(1.0));
  const M4 w = rigid(2, 90, {0, 0, 5});
  world[joints - 1] = to_glm(w);
  std::vector<glm::vec3> p, n;
  skin_vertices(m, world, p, n);
  expect_near(p[0], {0, 1, 5}, 1e-6, "last joint");  // (1,0,0) turned 90 degrees about z, raised by 5
  expect_near(n[0], {-1, 0, 0}, 1e-6, "last joint's normal");
  expect_near(p[1], {0, 1, 0}, 1e-6, "joint 0 unmoved");
}

// ---------------------------------------------------------------- the samples

struct Sample {
  SkinMesh mesh;
  Skeleton skeleton;
};

std::optional<Sample> load_pair(const std::string& skin, const std::string& skel) {
  Diagnostics diag;
  std::optional<SkinMesh> m = load_skin(data_file(skin), {}, diag);
  EXPECT_TRUE(m.has_value()) << all_messages(diag);
  EXPECT_TRUE(diag.warnings.empty()) << all_messages(diag);
  std::optional<Skeleton> s = test_support::load_sample(skel);
  if (!m || !s) return std::nullopt;
  return Sample{std::move(*m), std::move(*s)};
}

TEST(Samples, WaspLoadsWithItsCountsAndFitsWaspSkel) {
  const auto wasp = load_pair("wasp.skin", "wasp.skel");
  ASSERT_TRUE(wasp.has_value());
  const SkinMesh& m = wasp->mesh;
  EXPECT_EQ(m.positions.size(), 694u);
  EXPECT_EQ(m.normals.size(), 694u);
  EXPECT_EQ(m.influence_begin.size(), 695u);
  EXPECT_EQ(m.triangles.size(), 1236u);
  EXPECT_EQ(m.bindings.size(), 23u);
  EXPECT_TRUE(m.texcoords.empty());
  EXPECT_EQ(m.positions[0], glm::dvec3(0.12623, 0.73017, -0.92655));  // first line of the block
  EXPECT_EQ(m.bindings[0][3], glm::dvec4(0, 0.95, -0.15, 1));         // the root, bound at height 0.95
  EXPECT_EQ(check_skin(m, wasp->skeleton), "");
  const auto test = test_support::load_sample("test.skel");
  ASSERT_TRUE(test.has_value());
  EXPECT_NE(check_skin(m, *test).find("23 bindings"), std::string::npos);
}

TEST(Samples, TubeLoadsWithItsCountsAndFitsTubeSkel) {
  const auto tube = load_pair("tube.skin", "tube.skel");
  ASSERT_TRUE(tube.has_value());
  EXPECT_EQ(tube->mesh.positions.size(), 240u);
  EXPECT_EQ(tube->mesh.triangles.size(), 456u);
  EXPECT_EQ(tube->mesh.bindings.size(), 2u);
  EXPECT_EQ(check_skin(tube->mesh, tube->skeleton), "");
}

TEST(Samples, WaspInTheBindPoseStaysPut) {
  const auto wasp = load_pair("wasp.skin", "wasp.skel");
  ASSERT_TRUE(wasp.has_value());
  const SkinMesh& m = wasp->mesh;
  std::vector<glm::vec3> p, n;
  skin_vertices(m, m.bindings, p, n);
  ASSERT_EQ(p.size(), m.positions.size());
  for (size_t v = 0; v < p.size(); ++v) {
    expect_near(p[v], m.positions[v], 1e-6, "vertex " + std::to_string(v));
    expect_near(n[v], glm::normalize(m.normals[v]), 1e-6, "normal " + std::to_string(v));
  }
}

// The wasp in its .skel pose (root at the origin, the bind pose had it at
// height 0.95): vertices bound to one joint follow W·B⁻¹ composed here, all
// normals are unit, and the skinned mesh's box sits on the skeleton's boxes:
// on each axis the centres differ by at most a tenth of the skeleton's
// extent and the two intervals overlap by at least 90% of the shorter one.
// (Skinned with the bind-pose offsets instead, the mesh would sit 0.95 too
// high, its y centre off by more than half the skeleton's height.)
TEST(Samples, WaspInItsSkelPoseCoversItsSkeleton) {
  const auto wasp = load_pair("wasp.skin", "wasp.skel");
  ASSERT_TRUE(wasp.has_value());
  const SkinMesh& m = wasp->mesh;
  const std::vector<glm::dmat4> world = world_from_joints(wasp->skeleton, rest_pose(wasp->skeleton));
  std::vector<glm::vec3> p, n;
  skin_vertices(m, world, p, n);

  size_t single = 0;
  for (size_t v = 0; v < m.positions.size(); ++v) {
    EXPECT_NEAR(glm::length(glm::dvec3(n[v])), 1.0, 1e-5) << "normal " << v;
    if (m.influence_begin[v + 1] - m.influence_begin[v] != 1) continue;
    const int j = m.influences[static_cast<size_t>(m.influence_begin[v])].joint;
    const M4 s = mul(from_glm(world[static_cast<size_t>(j)]), rigid_inverse(from_glm(m.bindings[static_cast<size_t>(j)])));
    expect_near(p[v], apply(s, m.positions[v]), 1e-5, "vertex " + std::to_string(v));
    ++single;
  }
  EXPECT_GT(single, 100u);

  Bounds mesh_box;
  for (const glm::vec3& q : p) mesh_box.extend(glm::dvec3(q));
  const Bounds skel_box = skeleton_bounds(wasp->skeleton, world);
  for (int a = 0; a < 3; ++a) {
    EXPECT_LE(std::fabs(mesh_box.center()[a] - skel_box.center()[a]), 0.1 * skel_box.extent()[a]) << "axis " << a;
    const double overlap = std::min(mesh_box.max[a], skel_box.max[a]) - std::max(mesh_box.min[a], skel_box.min[a]);
    EXPECT_GE(overlap, 0.9 * std::min(mesh_box.extent()[a], skel_box.extent()[a])) << "axis " << a;
  }
}

}  // namespace
}  // namespace skel
