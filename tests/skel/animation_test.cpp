// Tests of skel/animation. Curve values are checked against the Hermite
// basis written out here with slopes worked out by hand for each tangent
// rule, and against closed forms (linear tangents reproduce the polyline;
// cycle_offset of a straight segment is the straight line); extrapolation
// modes before and after the keys, the repeat boundaries, single-key and
// empty channels, huge and NaN times. The parser: every keyword, glued and
// numbered channels, unknown keywords, and every malformed input in its own
// block with its exact line:col under LF, CR and CRLF. The sample walk:
// loading, fitting wasp.skel and not test.skel, joint positions against FK
// composed here from rotation matrices written out by hand and channel
// values evaluated by the test's own key tables (read off the file).
// Sampling: where each channel goes, the skeleton left unchanged, and the
// same pose at the same time whatever was sampled before.
#include "skel/animation.h"

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <initializer_list>
#include <limits>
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

// The cubic Hermite curve on [t0, t1] with end slopes m0, m1 (value per second).
double hermite(double t0, double v0, double m0, double t1, double v1, double m1, double t) {
  const double h = t1 - t0, s = (t - t0) / h;
  const double h00 = 2 * s * s * s - 3 * s * s + 1;
  const double h10 = s * s * s - 2 * s * s + s;
  const double h01 = -2 * s * s * s + 3 * s * s;
  const double h11 = s * s * s - s * s;
  return h00 * v0 + h10 * h * m0 + h01 * v1 + h11 * h * m1;
}

Tangent rule(TangentRule r, double slope = 0) { return {r, slope}; }
const Tangent kFlat = rule(TangentRule::kFlat);
const Tangent kLinear = rule(TangentRule::kLinear);
const Tangent kSmooth = rule(TangentRule::kSmooth);

Channel make_channel(std::vector<Key> keys, Extrapolation before = Extrapolation::kConstant,
                     Extrapolation after = Extrapolation::kConstant) {
  Channel c;
  c.before = before;
  c.after = after;
  c.keys = std::move(keys);
  return c;
}

// Keys (0,0) (1,1) (3,0), every tangent `tan`: segment slopes 1 and -0.5.
Channel small_curve(Tangent tan) {
  return make_channel({{0, 0, tan, tan}, {1, 1, tan, tan}, {3, 0, tan, tan}});
}

// ---------------------------------------------------------------- tangents

TEST(EvaluateChannel, SmoothTangentsUseNeighboursAndFallBackToLinearAtTheEnds) {
  const Channel c = small_curve(kSmooth);
  // Key 0 out: its one segment, slope 1. Key 1: (0 - 0) / (3 - 0) = 0.
  // Key 2 in: its one segment, slope -0.5.
  EXPECT_NEAR(evaluate_channel(c, 0.5), hermite(0, 0, 1, 1, 1, 0, 0.5), 1e-12);
  EXPECT_NEAR(evaluate_channel(c, 0.5), 0.625, 1e-12);  // 0.125·1 + 0.5·1
  EXPECT_NEAR(evaluate_channel(c, 2.0), hermite(1, 1, 0, 3, 0, -0.5, 2.0), 1e-12);
  EXPECT_NEAR(evaluate_channel(c, 2.0), 0.625, 1e-12);  // 0.5·1 + (-0.125)·2·(-0.5)
  EXPECT_NEAR(evaluate_channel(c, 2.5), hermite(1, 1, 0, 3, 0, -0.5, 2.5), 1e-12);
}

TEST(EvaluateChannel, LinearTangentsReproduceThePolyline) {
  const Channel c = small_curve(kLinear);
  EXPECT_NEAR(evaluate_channel(c, 0.25), 0.25, 1e-12);
  EXPECT_NEAR(evaluate_channel(c, 0.5), 0.5, 1e-12);
  EXPECT_NEAR(evaluate_channel(c, 2.0), 0.5, 1e-12);
  EXPECT_NEAR(evaluate_channel(c, 2.5), 0.25, 1e-12);
}

TEST(EvaluateChannel, FlatTangentsHaveZeroSlope) {
  const Channel c = small_curve(kFlat);
  EXPECT_NEAR(evaluate_channel(c, 0.5), 0.5, 1e-12);
  EXPECT_NEAR(evaluate_channel(c, 0.25), 0.15625, 1e-12);  // 3·(1/16) - 2·(1/64)
  EXPECT_NEAR(evaluate_channel(c, 2.0), 0.5, 1e-12);
  EXPECT_NEAR(evaluate_channel(c, 1.5), 1 - 0.15625, 1e-12);
}

TEST(EvaluateChannel, ExplicitSlopesAreValuePerSecond) {
  const Channel c = make_channel({{0, 0, kFlat, rule(TangentRule::kExplicit, 2)},
                                  {1, 1, rule(TangentRule::kExplicit, -1), rule(TangentRule::kExplicit, 3)},
                                  {3, 0, rule(TangentRule::kExplicit, 0.5), kFlat}});
  EXPECT_NEAR(evaluate_channel(c, 0.5), 0.875, 1e-12);  // 0.125·2 + 0.5 + (-0.125)·(-1)
  // Span 2: slopes scaled by 2: 0.5 + 0.125·2·3 - 0.125·2·0.5.
  EXPECT_NEAR(evaluate_channel(c, 2.0), 0.5 + 0.75 - 0.125, 1e-12);
  EXPECT_NEAR(evaluate_channel(c, 2.0), hermite(1, 1, 3, 3, 0, 0.5, 2.0), 1e-12);
}

TEST(EvaluateChannel, MixedRulesOnEachSideOfAKey) {
  // Key 1 comes in linear (slope of 0→1 = 1) and leaves flat.
  const Channel c = make_channel({{0, 0, kFlat, kSmooth}, {1, 1, kLinear, kFlat}, {3, 0, kSmooth, kFlat}});
  EXPECT_NEAR(evaluate_channel(c, 0.5), hermite(0, 0, 1, 1, 1, 1, 0.5), 1e-12);
  EXPECT_NEAR(evaluate_channel(c, 0.5), 0.5, 1e-12);
  EXPECT_NEAR(evaluate_channel(c, 2.0), hermite(1, 1, 0, 3, 0, -0.5, 2.0), 1e-12);
}

TEST(EvaluateChannel, KeysTakeTheirValuesExactly) {
  for (Tangent tan : {kFlat, kLinear, kSmooth}) {
    const Channel c = small_curve(tan);
    EXPECT_EQ(evaluate_channel(c, 0), 0);
    EXPECT_EQ(evaluate_channel(c, 1), 1);
    EXPECT_EQ(evaluate_channel(c, 3), 0);
  }
}

// ---------------------------------------------------------------- extrapolation

// Keys (1,2) (3,6), linear: the line 2 + 2·(t - 1); period 2, offset 4.
Channel line_channel(Extrapolation before, Extrapolation after) {
  return make_channel({{1, 2, kLinear, kLinear}, {3, 6, kLinear, kLinear}}, before, after);
}
double line(double t) { return 2 + 2 * (t - 1); }

TEST(Extrapolation, ConstantHoldsTheEndValues) {
  const Channel c = line_channel(Extrapolation::kConstant, Extrapolation::kConstant);
  EXPECT_EQ(evaluate_channel(c, 0.0), 2);
  EXPECT_EQ(evaluate_channel(c, -100.0), 2);
  EXPECT_EQ(evaluate_channel(c, 3.5), 6);
  EXPECT_EQ(evaluate_channel(c, 1e6), 6);
}

TEST(Extrapolation, LinearContinuesAlongTheEndSlopes) {
  const Channel c = line_channel(Extrapolation::kLinear, Extrapolation::kLinear);
  EXPECT_NEAR(evaluate_channel(c, 0.0), 0, 1e-12);
  EXPECT_NEAR(evaluate_channel(c, -2.0), -4, 1e-12);
  EXPECT_NEAR(evaluate_channel(c, 5.0), 10, 1e-12);
  // Smooth rules on the outer side take the one segment too.
  const Channel s = make_channel({{1, 2, kSmooth, kSmooth}, {3, 6, kSmooth, kSmooth}}, Extrapolation::kLinear,
                                 Extrapolation::kLinear);
  EXPECT_NEAR(evaluate_channel(s, 0.0), 0, 1e-12);
  EXPECT_NEAR(evaluate_channel(s, 5.0), 10, 1e-12);
  // Explicit and flat outer tangents give their own slope.
  const Channel e = make_channel({{1, 2, rule(TangentRule::kExplicit, 3), kLinear}, {3, 6, kLinear, kFlat}},
                                 Extrapolation::kLinear, Extrapolation::kLinear);
  EXPECT_NEAR(evaluate_channel(e, 0.0), -1, 1e-12);
  EXPECT_NEAR(evaluate_channel(e, 5.0), 6, 1e-12);
  // Three keys: the outer slope is that of the end segment, not the middle.
  const Channel three = make_channel({{0, 0, kLinear, kLinear}, {1, 1, kLinear, kLinear}, {3, 0, kLinear, kLinear}},
                                     Extrapolation::kLinear, Extrapolation::kLinear);
  EXPECT_NEAR(evaluate_channel(three, -1.0), -1, 1e-12);
  EXPECT_NEAR(evaluate_channel(three, 5.0), -1, 1e-12);
}

TEST(Extrapolation, CycleRepeatsTheKeyedSpan) {
  const Channel c = line_channel(Extrapolation::kCycle, Extrapolation::kCycle);
  EXPECT_NEAR(evaluate_channel(c, 3.5), line(1.5), 1e-12);
  EXPECT_NEAR(evaluate_channel(c, 6.5), line(2.5), 1e-12);
  EXPECT_NEAR(evaluate_channel(c, 0.5), line(2.5), 1e-12);
  EXPECT_NEAR(evaluate_channel(c, -2.25), line(1.75), 1e-12);
  // A Hermite curve repeats too.
  Channel curve = small_curve(kSmooth);
  curve.before = curve.after = Extrapolation::kCycle;
  EXPECT_NEAR(evaluate_channel(curve, 3.5), 0.625, 1e-12);
  EXPECT_NEAR(evaluate_channel(curve, 5.0), 0.625, 1e-12);
  EXPECT_NEAR(evaluate_channel(curve, -2.5), 0.625, 1e-12);
  EXPECT_NEAR(evaluate_channel(curve, -1.0), 0.625, 1e-12);
}

TEST(Extrapolation, EachRepeatStartsAtItsFirstKey) {
  const Channel c = line_channel(Extrapolation::kCycle, Extrapolation::kCycle);
  // The last key itself is inside the keyed span: its own value.
  EXPECT_EQ(evaluate_channel(c, 3.0), 6);
  // Whole periods away from the first key, outside the keys: the first value.
  EXPECT_EQ(evaluate_channel(c, 5.0), 2);
  EXPECT_EQ(evaluate_channel(c, 7.0), 2);
  EXPECT_EQ(evaluate_channel(c, -1.0), 2);
  EXPECT_EQ(evaluate_channel(c, -3.0), 2);
  const Channel o = line_channel(Extrapolation::kCycleOffset, Extrapolation::kCycleOffset);
  EXPECT_EQ(evaluate_channel(o, 5.0), 2 + 2 * 4);
  EXPECT_EQ(evaluate_channel(o, -1.0), 2 - 4);
}

TEST(Extrapolation, CycleOffsetShiftsEachRepeatByLastMinusFirst) {
  // A straight span repeated with its offset is the straight line itself.
  const Channel c = line_channel(Extrapolation::kCycleOffset, Extrapolation::kCycleOffset);
  for (double t : {3.5, 4.0, 6.25, 11.0, 0.5, -0.75, -5.5}) EXPECT_NEAR(evaluate_channel(c, t), line(t), 1e-9) << t;
  Channel curve = small_curve(kSmooth);  // last - first = 0: no drift
  curve.before = curve.after = Extrapolation::kCycleOffset;
  EXPECT_NEAR(evaluate_channel(curve, 3.5), 0.625, 1e-12);
  const Channel drift = make_channel({{0, 1, kFlat, kFlat}, {1, 3, kFlat, kFlat}}, Extrapolation::kCycleOffset,
                                     Extrapolation::kCycleOffset);
  EXPECT_NEAR(evaluate_channel(drift, 2.5), 2 + 2 * 2, 1e-12);   // repeat 2, mid-span value 2
  EXPECT_NEAR(evaluate_channel(drift, -0.5), 2 - 2, 1e-12);      // repeat -1
}

TEST(Extrapolation, BounceRunsOddRepeatsBackwards) {
  const Channel c = line_channel(Extrapolation::kBounce, Extrapolation::kBounce);
  EXPECT_NEAR(evaluate_channel(c, 3.5), line(2.5), 1e-12);   // repeat 1, backwards
  EXPECT_NEAR(evaluate_channel(c, 4.5), line(1.5), 1e-12);
  EXPECT_NEAR(evaluate_channel(c, 5.5), line(1.5), 1e-12);   // repeat 2, forwards
  EXPECT_NEAR(evaluate_channel(c, 0.5), line(1.5), 1e-12);   // repeat -1, backwards
  EXPECT_NEAR(evaluate_channel(c, -0.5), line(2.5), 1e-12);
  EXPECT_NEAR(evaluate_channel(c, -1.5), line(2.5), 1e-12);  // repeat -2 (from -3), forwards
  EXPECT_EQ(evaluate_channel(c, 5.0), 2);   // repeat 2 starts at its first key
  EXPECT_EQ(evaluate_channel(c, -1.0), 6);  // repeat -1 starts (backwards) at the last key
}

TEST(Extrapolation, BeforeAndAfterAreIndependent) {
  const Channel c = line_channel(Extrapolation::kLinear, Extrapolation::kCycle);
  EXPECT_NEAR(evaluate_channel(c, 0.0), 0, 1e-12);
  EXPECT_NEAR(evaluate_channel(c, 3.5), line(1.5), 1e-12);
  const Channel d = line_channel(Extrapolation::kBounce, Extrapolation::kConstant);
  EXPECT_NEAR(evaluate_channel(d, 0.5), line(1.5), 1e-12);
  EXPECT_EQ(evaluate_channel(d, 9.0), 6);
}

TEST(EvaluateChannel, SingleKeyIsConstantWhateverTheModes) {
  for (Extrapolation m : {Extrapolation::kConstant, Extrapolation::kLinear, Extrapolation::kCycle,
                          Extrapolation::kCycleOffset, Extrapolation::kBounce}) {
    const Channel c = make_channel({{2, 0.95, rule(TangentRule::kExplicit, 5), rule(TangentRule::kExplicit, 5)}}, m, m);
    for (double t : {-10.0, 0.0, 2.0, 3.0, 1e300}) EXPECT_EQ(evaluate_channel(c, t), 0.95);
  }
}

TEST(EvaluateChannel, NoKeysIsZero) {
  EXPECT_EQ(evaluate_channel(Channel{}, 0.0), 0);
  EXPECT_EQ(evaluate_channel(Channel{}, 1e300), 0);
  EXPECT_EQ(evaluate_channel(Channel{}, std::nan("")), 0);
}

TEST(EvaluateChannel, HugeAndNanTimesStayFinite) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (Extrapolation m : {Extrapolation::kConstant, Extrapolation::kLinear, Extrapolation::kCycle,
                          Extrapolation::kCycleOffset, Extrapolation::kBounce}) {
    Channel curve = small_curve(kSmooth);
    curve.before = curve.after = m;
    for (double t : {1e300, -1e300, 1e17, -1e17, std::numeric_limits<double>::max()}) {
      EXPECT_TRUE(std::isfinite(evaluate_channel(curve, t))) << t;
    }
    EXPECT_EQ(evaluate_channel(curve, nan), 0);  // the first key's value
    const Channel steep = make_channel({{0, 0, kLinear, kLinear}, {1e-300, 1, kLinear, kLinear}}, m, m);
    EXPECT_TRUE(std::isfinite(evaluate_channel(steep, 1e300)));
    EXPECT_TRUE(std::isfinite(evaluate_channel(steep, -1e300)));
  }
  Channel c = small_curve(kSmooth);
  c.after = Extrapolation::kCycle;
  const double v = evaluate_channel(c, 1e300);  // some phase of the curve
  EXPECT_GE(v, -0.1);
  EXPECT_LE(v, 1.1);
}

TEST(EvaluateChannel, GuardsAHandBuiltChannelWithRepeatedTimes) {
  const Channel c = make_channel({{1, 4, kLinear, kLinear}, {1, 5, kLinear, kLinear}}, Extrapolation::kCycle,
                                 Extrapolation::kBounce);
  for (double t : {0.0, 1.0, 2.0, 1e300}) EXPECT_TRUE(std::isfinite(evaluate_channel(c, t)));
}

// ---------------------------------------------------------------- parser

Animation parse_clean(std::string_view text) {
  Diagnostics diag;
  std::optional<Animation> a = parse_anim(text, "in.anim", diag);
  EXPECT_TRUE(a.has_value());
  EXPECT_TRUE(diag.errors.empty() && diag.warnings.empty()) << all_messages(diag);
  return a.value_or(Animation{});
}

// Text must fail: no result, exactly one error at line:column in "bad.anim"
// whose message contains every one of `parts`.
::testing::AssertionResult FailsAt(std::string_view text, int line, int column,
                                   std::initializer_list<std::string_view> parts) {
  Diagnostics diag;
  const std::optional<Animation> a = parse_anim(text, "bad.anim", diag);
  return test_support::single_error_at(a.has_value(), diag, "bad.anim", line, column, parts);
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

TEST(ParseAnim, EveryKeyword) {
  const Animation a = parse_clean(
      "animation {\n"
      "  range -1.5 4\n"
      "  numchannels 2\n"
      "  channel {\n"
      "    extrapolate linear bounce\n"
      "    keys 3 {\n"
      "      -1 0.5 flat linear\n"
      "      0 1e-1 smooth -2.5\n"
      "      2.5 -3 .25 flat\n"
      "    }\n"
      "  }\n"
      "  channel 1 {\n"
      "    extrapolate cycle cycle_offset\n"
      "    keys 0 { }\n"
      "  }\n"
      "}\n");
  EXPECT_EQ(a.path, "in.anim");
  EXPECT_EQ(a.range_start, -1.5);
  EXPECT_EQ(a.range_end, 4);
  ASSERT_EQ(a.channels.size(), 2u);
  const Channel& c = a.channels[0];
  EXPECT_EQ(c.loc.line, 4);
  EXPECT_EQ(c.loc.column, 3);
  EXPECT_EQ(c.before, Extrapolation::kLinear);
  EXPECT_EQ(c.after, Extrapolation::kBounce);
  ASSERT_EQ(c.keys.size(), 3u);
  EXPECT_EQ(c.keys[0].time, -1);
  EXPECT_EQ(c.keys[0].value, 0.5);
  EXPECT_EQ(c.keys[0].in.rule, TangentRule::kFlat);
  EXPECT_EQ(c.keys[0].out.rule, TangentRule::kLinear);
  EXPECT_EQ(c.keys[1].value, 0.1);
  EXPECT_EQ(c.keys[1].in.rule, TangentRule::kSmooth);
  EXPECT_EQ(c.keys[1].out.rule, TangentRule::kExplicit);
  EXPECT_EQ(c.keys[1].out.slope, -2.5);
  EXPECT_EQ(c.keys[2].time, 2.5);
  EXPECT_EQ(c.keys[2].in.rule, TangentRule::kExplicit);
  EXPECT_EQ(c.keys[2].in.slope, 0.25);
  EXPECT_EQ(c.keys[2].out.rule, TangentRule::kFlat);
  EXPECT_EQ(a.channels[1].before, Extrapolation::kCycle);
  EXPECT_EQ(a.channels[1].after, Extrapolation::kCycleOffset);
  EXPECT_TRUE(a.channels[1].keys.empty());
  EXPECT_EQ(a.channels[1].loc.line, 12);
}

TEST(ParseAnim, DefaultsWhenLeftOut) {
  const Animation a = parse_clean("animation { channel { } }");
  EXPECT_EQ(a.range_start, 0);
  EXPECT_EQ(a.range_end, 0);
  ASSERT_EQ(a.channels.size(), 1u);
  EXPECT_EQ(a.channels[0].before, Extrapolation::kConstant);
  EXPECT_EQ(a.channels[0].after, Extrapolation::kConstant);
  EXPECT_TRUE(a.channels[0].keys.empty());
  EXPECT_TRUE(parse_clean("animation{}").channels.empty());
}

TEST(ParseAnim, GluedBracesAndNumberedChannels) {
  const Animation a = parse_clean("animation{numchannels 2 channel 0{keys 1{0 1 flat flat}}channel 1{}}");
  ASSERT_EQ(a.channels.size(), 2u);
  EXPECT_EQ(a.channels[0].keys.size(), 1u);
  EXPECT_EQ(a.channels[0].keys[0].value, 1);
  const Animation b = parse_clean("animation {\n channel 0 {}\n channel 1{}\n}\n");
  EXPECT_EQ(b.channels.size(), 2u);
  EXPECT_EQ(b.channels[1].loc.line, 3);
  EXPECT_EQ(b.channels[1].loc.column, 2);
}

TEST(ParseAnim, AChannelNumberedOutOfOrderWarnsAndKeepsFileOrder) {
  Diagnostics diag;
  const auto a = parse_anim("animation {\n  channel 14{ keys 1 { 0 7 flat flat } }\n}", "in.anim", diag);
  ASSERT_TRUE(a.has_value()) << all_messages(diag);
  ASSERT_EQ(a->channels.size(), 1u);
  EXPECT_EQ(a->channels[0].keys[0].value, 7);
  ASSERT_EQ(diag.warnings.size(), 1u);
  EXPECT_EQ(diag.warnings[0].loc.line, 2);
  EXPECT_EQ(diag.warnings[0].loc.column, 11);
  EXPECT_NE(diag.warnings[0].message.find("14"), std::string::npos);
}

TEST(ParseAnim, NumchannelsDisagreeingWithTheBlocksWarns) {
  Diagnostics diag;
  const auto a = parse_anim("animation {\n  numchannels 3\n  channel { }\n}", "in.anim", diag);
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->channels.size(), 1u);
  ASSERT_EQ(diag.warnings.size(), 1u);
  EXPECT_EQ(diag.warnings[0].loc.line, 2);
  EXPECT_NE(diag.warnings[0].message.find("3"), std::string::npos);
  EXPECT_NE(diag.warnings[0].message.find("1 channel"), std::string::npos);
}

TEST(ParseAnim, UnknownKeywordsWarnAndAreSkippedWithTheirNumbers) {
  Diagnostics diag;
  const auto a = parse_anim(
      "version 2\n"
      "animation {\n"
      "  fps 24 30\n"
      "  range 0 2\n"
      "  meta { author x { y } }\n"
      "  channel {\n"
      "    color 1 0 0\n"
      "    keys 1 { 0 3 flat flat }\n"
      "    note\n"
      "  }\n"
      "}\n",
      "in.anim", diag);
  ASSERT_TRUE(a.has_value()) << all_messages(diag);
  EXPECT_EQ(a->range_end, 2);
  ASSERT_EQ(a->channels.size(), 1u);
  EXPECT_EQ(a->channels[0].keys[0].value, 3);
  ASSERT_EQ(diag.warnings.size(), 5u) << all_messages(diag);
  EXPECT_EQ(diag.warnings[0].loc.line, 1);
  EXPECT_EQ(diag.warnings[1].loc.line, 3);
  EXPECT_NE(diag.warnings[1].message.find("2 numbers"), std::string::npos);
  EXPECT_EQ(diag.warnings[2].loc.line, 5);
  EXPECT_EQ(diag.warnings[3].loc.line, 7);
  EXPECT_EQ(diag.warnings[3].loc.column, 5);
  EXPECT_EQ(diag.warnings[4].loc.line, 9);
}

TEST(ParseAnim, RepeatedKeywordsWarnAndKeepTheLast) {
  Diagnostics diag;
  const auto a = parse_anim("animation { range 0 1 range 2 3 channel { extrapolate cycle cycle "
                            "extrapolate bounce linear keys 1 { 0 1 flat flat } keys 1 { 0 2 flat flat } } }",
                            "in.anim", diag);
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->range_start, 2);
  EXPECT_EQ(a->channels[0].before, Extrapolation::kBounce);
  EXPECT_EQ(a->channels[0].keys[0].value, 2);
  EXPECT_EQ(diag.warnings.size(), 3u) << all_messages(diag);
}

TEST(ParseAnim, AcceptsEveryLineBreak) {
  const std::string text = "animation {\n range 0 1\n channel {\n  keys 2 {\n   0 1 flat flat\n   1 2 flat flat\n  }\n }\n}\n";
  for (std::string_view eol : {"\n"sv, "\r"sv, "\r\n"sv}) {
    const Animation a = parse_clean(with_eol(text, eol));
    ASSERT_EQ(a.channels.size(), 1u);
    EXPECT_EQ(a.channels[0].keys.size(), 2u);
    EXPECT_EQ(a.channels[0].loc.line, 3);
  }
}

TEST(ParseAnimErrors, NoAnimationBlock) {
  EXPECT_TRUE(FailsAt("", 0, 0, {"file is empty"}));
  EXPECT_TRUE(FailsAt("range 0 1", 1, 1, {"expected 'animation {'", "'range'"}));
  EXPECT_TRUE(FailsAt("\n\n  12", 3, 3, {"expected 'animation {'", "number '12'"}));
  EXPECT_TRUE(FailsAt("channel { }", 1, 1, {"'channel'"}));
  EXPECT_TRUE(FailsAt("{ }", 1, 1, {"expected 'animation {'", "'{'"}));
}

TEST(ParseAnimErrors, MissingOpenBraces) {
  EXPECT_TRUE(FailsAt("animation\n  range 0 1\n}", 2, 3, {"expected '{' after 'animation'", "'range'"}));
  EXPECT_TRUE(FailsAt("animation {\n  channel\n    keys 0 { }\n  }\n}", 3, 5, {"or '{' after 'channel'", "'keys'"}));
  EXPECT_TRUE(FailsAt("animation {\n  channel 3\n  }\n}", 3, 3, {"expected '{' after 'channel 3'", "'}'"}));
  EXPECT_TRUE(FailsAt("animation { channel { keys 1 0 0 flat flat } } }", 1, 30,
                      {"expected '{' after 'keys 1'", "'0'"}));
}

TEST(ParseAnimErrors, MissingCloseBraces) {
  EXPECT_TRUE(FailsAt("animation {\n  range 0 1\n", 3, 1, {"'}' to close 'animation' opened at 1:1", "end of file"}));
  EXPECT_TRUE(FailsAt("animation {\n  channel {\n    keys 0 { }\n", 4, 1,
                      {"'}' to close the channel opened at 2:3", "end of file"}));
  EXPECT_TRUE(FailsAt("animation {\n  channel {\n    keys 1 {\n      0 1 flat flat\n", 5, 1,
                      {"'}' to close the 'keys 1' block opened at 3:5", "end of file"}));
  // A channel left open runs into the next one.
  EXPECT_TRUE(FailsAt("animation {\n  channel {\n  channel {\n  }\n}", 3, 3,
                      {"inside the channel opened at 2:3", "'channel'"}));
  EXPECT_TRUE(FailsAt("animation {\n  channel {\n    keys 0 {\n    extrapolate cycle cycle\n  }\n}", 4, 5,
                      {"expected '}' to close the 'keys 0' block opened at 3:5", "'extrapolate'"}));
}

TEST(ParseAnimErrors, ExtraBraces) {
  EXPECT_TRUE(FailsAt("animation {\n}\n}", 3, 1, {"expected end of file after the animation block closed at 2:1", "'}'"}));
  EXPECT_TRUE(FailsAt("animation {\n  {\n}", 2, 3, {"'range', 'numchannels', 'channel' or '}'", "'{'"}));
  EXPECT_TRUE(FailsAt("animation { channel { { } } }", 1, 23, {"'extrapolate', 'keys' or '}'", "'{'"}));
  EXPECT_TRUE(FailsAt("animation { channel { keys 1 { { 0 0 flat flat } } } }", 1, 32, {"'{'"}));
  EXPECT_TRUE(FailsAt("animation { } animation { }", 1, 15, {"expected end of file", "'animation'"}));
}

TEST(ParseAnimErrors, WrongTokenWhereANumberBelongs) {
  EXPECT_TRUE(FailsAt("animation {\n  range 0 x\n}", 2, 11, {"expected a number as the second value of 'range'", "'x'"}));
  EXPECT_TRUE(FailsAt("animation {\n  range 0\n}", 3, 1, {"second value of 'range'", "'}'"}));
  EXPECT_TRUE(FailsAt("animation { numchannels many }", 1, 25, {"value of 'numchannels'", "'many'"}));
  EXPECT_TRUE(FailsAt("animation { numchannels 2.5 }", 1, 25, {"whole number of channels", "'2.5'"}));
  EXPECT_TRUE(FailsAt("animation { channel x { } }", 1, 21, {"channel index", "'x'"}));
  EXPECT_TRUE(FailsAt("animation { channel -1 { } }", 1, 21, {"channel index", "'-1'"}));
  EXPECT_TRUE(FailsAt("animation { channel { keys { } } }", 1, 28, {"number of keys after 'keys'", "'{'"}));
  EXPECT_TRUE(FailsAt("animation { channel { keys 1.5 { } } }", 1, 28, {"whole number of keys", "'1.5'"}));
  EXPECT_TRUE(FailsAt("animation { channel { keys 1 { zero 1 flat flat } } }", 1, 32,
                      {"expected a number as the time of key 1", "'zero'"}));
  EXPECT_TRUE(FailsAt("animation { channel { keys 1 { 0 flat flat flat } } }", 1, 34,
                      {"the value of key 1", "'flat'"}));
  EXPECT_TRUE(FailsAt("animation { channel { keys 1 { 0 1 flat } } }", 1, 41,
                      {"the out-tangent of key 1", "'}'"}));
}

TEST(ParseAnimErrors, StrayNumbersWhereAKeywordBelongs) {
  EXPECT_TRUE(FailsAt("animation {\n  range 0 1 2\n}", 2, 13, {"number '2'", "too many numbers"}));
  EXPECT_TRUE(FailsAt("animation { channel { extrapolate cycle cycle 3 } }", 1, 47, {"'extrapolate', 'keys' or '}'", "'3'"}));
}

TEST(ParseAnimErrors, KeywordsInTheWrongBlock) {
  EXPECT_TRUE(FailsAt("animation { keys 0 { } }", 1, 13, {"outside any channel", "'keys'"}));
  EXPECT_TRUE(FailsAt("animation { channel { range 0 1 } }", 1, 23, {"inside the channel", "'range'"}));
}

TEST(ParseAnimErrors, NanAndInfinity) {
  EXPECT_TRUE(FailsAt("animation { range 0 inf }", 1, 21, {"finite", "'inf'"}));
  EXPECT_TRUE(FailsAt("animation { channel { keys 1 { nan 1 flat flat } } }", 1, 32, {"finite", "time of key 1", "'nan'"}));
  EXPECT_TRUE(FailsAt("animation { channel { keys 1 { 0 -inf flat flat } } }", 1, 34, {"finite", "value of key 1"}));
  EXPECT_TRUE(FailsAt("animation { channel { keys 1 { 0 1 NaN flat } } }", 1, 36, {"finite slope", "in-tangent"}));
  EXPECT_TRUE(FailsAt("animation { channel { keys 1 { 0 1 flat 1e999 } } }", 1, 41, {"finite slope", "out-tangent"}));
}

TEST(ParseAnimErrors, UnknownTangentRule) {
  EXPECT_TRUE(FailsAt("animation {\n channel {\n  keys 1 {\n   0 1 smoth flat\n  }\n }\n}", 4, 8,
                      {"tangent rule (flat, linear, smooth or a slope)", "in-tangent of key 1", "'smoth'"}));
  EXPECT_TRUE(FailsAt("animation { channel { keys 1 { 0 1 flat Linear } } }", 1, 41, {"out-tangent", "'Linear'"}));
}

TEST(ParseAnimErrors, UnknownExtrapolationMode) {
  EXPECT_TRUE(FailsAt("animation {\n channel {\n  extrapolate cycel cycle\n }\n}", 3, 15,
                      {"extrapolation mode (constant, linear, cycle, cycle_offset or bounce)", "'cycel'"}));
  EXPECT_TRUE(FailsAt("animation { channel { extrapolate cycle } }", 1, 41, {"after the keys", "'}'"}));
}

TEST(ParseAnimErrors, KeyCountDisagreesWithTheKeys) {
  EXPECT_TRUE(FailsAt("animation {\n channel {\n  keys 3 {\n   0 1 flat flat\n   1 2 flat flat\n  }\n }\n}", 6, 3,
                      {"'keys 3' block opened at 3:3 holds 2 keys, not 3", "found '}'"}));
  EXPECT_TRUE(FailsAt("animation {\n channel {\n  keys 1 {\n   0 1 flat flat\n   1 2 flat flat\n  }\n }\n}", 5, 4,
                      {"expected '}' after 1 keys", "'1'", "holds 2 keys, not 1"}));
  EXPECT_TRUE(FailsAt("animation { channel { keys 0 { 0 1 flat flat } } }", 1, 32, {"holds 1 keys, not 0"}));
}

TEST(ParseAnimErrors, KeyTimesMustIncrease) {
  EXPECT_TRUE(FailsAt("animation {\n channel {\n  keys 3 {\n   0 1 flat flat\n   1 2 flat flat\n   1 3 flat flat\n"
                      "  }\n }\n}",
                      6, 4, {"increasing order", "'1' of key 3", "'1' of key 2"}));
  EXPECT_TRUE(FailsAt("animation { channel { keys 2 { 0.5 1 flat flat -0.5 2 flat flat } } }", 1, 48,
                      {"increasing order", "'-0.5' of key 2", "'0.5' of key 1"}));
}

TEST(ParseAnimErrors, SameLocationsUnderCrAndCrlf) {
  const std::string text = "animation {\n channel {\n  keys 3 {\n   0 1 flat flat\n   1 2 flat flat\n  }\n }\n}";
  const std::string tangent = "animation {\n channel {\n  keys 1 {\n   0 1 smoth flat\n  }\n }\n}";
  const std::string eof = "animation {\n  channel {\n    keys 0 { }\n";
  for (std::string_view eol : {"\r"sv, "\r\n"sv}) {
    EXPECT_TRUE(FailsAt(with_eol(text, eol), 6, 3, {"holds 2 keys, not 3"}));
    EXPECT_TRUE(FailsAt(with_eol(tangent, eol), 4, 8, {"'smoth'"}));
    EXPECT_TRUE(FailsAt(with_eol(eof, eol), 4, 1, {"end of file"}));
  }
}

TEST(ParseAnimErrors, AHugeKeyCountIsNotTrustedForAllocation) {
  const auto start = std::chrono::steady_clock::now();
  EXPECT_TRUE(FailsAt("animation {\n channel {\n  keys 1000000000 {\n   0 1 flat flat\n   1 2 flat flat\n  }\n }\n}",
                      6, 3, {"holds 2 keys, not 1000000000"}));
  EXPECT_TRUE(FailsAt("animation { channel { keys 1e300 { 0 1 flat flat } } }", 1, 50, {"holds 1 key, not 1e300"}));
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
}

TEST(ParseAnimErrors, ByteLevelErrorsComeFromTheLexer) {
  EXPECT_TRUE(FailsAt("animation {\n \x01 }", 2, 2, {"control byte"}));
}

TEST(LoadAnimation, MissingFileAndStrictMode) {
  Diagnostics diag;
  EXPECT_FALSE(load_animation("/nonexistent/walk.anim", {}, diag).has_value());
  ASSERT_EQ(diag.errors.size(), 1u);
  EXPECT_EQ(diag.errors[0].loc.line, 0);  // about the whole file

  test_support::TempDir dir("skelray_anim_");
  const std::string path = dir.file("odd.anim");
  test_support::write_bytes(path, "animation {\r\n  fps 24\r\n  channel { }\r\n}\r\n");
  Diagnostics lenient;
  const auto a = load_animation(path, {}, lenient);
  ASSERT_TRUE(a.has_value()) << all_messages(lenient);
  EXPECT_EQ(a->path, path);
  EXPECT_EQ(lenient.warnings.size(), 1u);
  Diagnostics strict;
  EXPECT_FALSE(load_animation(path, LoadOptions{true}, strict).has_value());
  ASSERT_EQ(strict.errors.size(), 1u);
  EXPECT_EQ(strict.errors[0].loc.line, 2);
  EXPECT_EQ(strict.errors[0].loc.column, 3);
}

// ---------------------------------------------------------------- check / apply

TEST(CheckAnimation, CountsChannelsAgainstJoints) {
  Skeleton s;
  s.source = "two.skel";
  s.joints.resize(2);
  s.joints[1].parent = 0;
  Animation a;
  a.channels.resize(9);
  EXPECT_EQ(check_animation(a, s), "");
  a.channels.resize(8);
  EXPECT_EQ(check_animation(a, s), "animation has 8 channels, skeleton 'two.skel' with 2 joints needs 3 + 3*2 = 9");
}

// A skeleton of one joint of each type under a ball root, DOFs as the builder sets them.
Skeleton typed_skeleton() {
  Skeleton s;
  s.joints.resize(5);
  const JointType types[5] = {JointType::kBall, JointType::kHinge, JointType::kPrismatic, JointType::kFixed,
                              JointType::kFree};
  for (int i = 0; i < 5; ++i) {
    Joint& j = s.joints[i];
    j.type = types[i];
    j.parent = i == 0 ? -1 : 0;
    j.offset = {1, 2, 3};
  }
  for (int d : {kRotX, kRotY, kRotZ}) s.joints[0].dofs[d].active = true;
  s.joints[1].dofs[kRotZ].active = true;
  s.joints[2].dofs[kTransY].active = true;
  for (DofState& d : s.joints[4].dofs) d.active = true;
  s.joints[1].dofs[kRotZ].min = -0.5;
  s.joints[1].dofs[kRotZ].max = 0.5;
  return s;
}

// Every channel of `typed_skeleton`: value 10 + c at t = 0, rising 1 per second.
Animation rising_channels() {
  Animation a;
  a.channels.resize(3 + 3 * 5);
  for (size_t c = 0; c < a.channels.size(); ++c)
    a.channels[c] = make_channel({{0, 10.0 + double(c), kLinear, kLinear}, {1, 11.0 + double(c), kLinear, kLinear}});
  return a;
}

TEST(SampleAnimation, ChannelsGoToTheRootOffsetAndThePoseValuesOfEachType) {
  const Skeleton s = typed_skeleton();
  const Animation a = rising_channels();
  ASSERT_EQ(check_animation(a, s), "");
  Pose p = rest_pose(s);
  sample_animation(a, 0.5, s, p);
  EXPECT_EQ(p.root_offset, glm::dvec3(10.5, 11.5, 12.5));
  EXPECT_EQ(s.joints[0].offset, glm::dvec3(1, 2, 3));  // the skeleton keeps its own
  using Dofs = std::array<double, kDofCount>;
  EXPECT_EQ(p.dofs[0], (Dofs{13.5, 14.5, 15.5, 0, 0, 0}));
  // Hinge about z: channel 3 + 3 + 2 = 8, clamped to 0.5; x and y locked.
  EXPECT_EQ(p.dofs[1], (Dofs{0, 0, 0.5, 0, 0, 0}));
  // Prismatic along y: channel 9 + 1 = 10 as a translation.
  EXPECT_EQ(p.dofs[2], (Dofs{0, 0, 0, 0, 20.5, 0}));
  EXPECT_EQ(p.dofs[3], (Dofs{}));  // fixed
  // Free: rotations from channels 15..17, translations untouched.
  EXPECT_EQ(p.dofs[4], (Dofs{25.5, 26.5, 27.5, 0, 0, 0}));
  EXPECT_EQ(validate(s, p), "");
}

TEST(SampleAnimation, UnclampedKeepsWhatTheChannelsAsk) {
  const Skeleton s = typed_skeleton();
  Pose p = written_pose(s);
  sample_animation_unclamped(rising_channels(), 0.5, s, p);
  EXPECT_EQ(p.root_offset, glm::dvec3(10.5, 11.5, 12.5));
  EXPECT_EQ(p.dofs[1][kRotX], 16.5);  // locked, but asked for
  EXPECT_EQ(p.dofs[1][kRotZ], 18.5);  // beyond the limit 0.5
  EXPECT_EQ(p.dofs[2][kTransY], 20.5);
  EXPECT_EQ(p.dofs[4][kTransX], 0);  // no channel drives it
  clamp_pose(s, p);
  Pose clamped = rest_pose(s);
  sample_animation(rising_channels(), 0.5, s, clamped);
  EXPECT_EQ(p, clamped);
}

TEST(SampleAnimation, LeavesTheDofsNoChannelDrives) {
  const Skeleton s = typed_skeleton();
  Pose p = rest_pose(s);
  set_dof(p, s, 4, kTransY, 0.75);  // a free joint's translation: no channel
  set_dof(p, s, 0, kRotX, -0.25);   // the root's x: channel 3
  sample_animation(rising_channels(), 0, s, p);
  EXPECT_EQ(p.dofs[4][kTransY], 0.75);
  EXPECT_EQ(p.dofs[0][kRotX], 13.0);
}

// A skeleton compared field by field with the one it was copied from.
void expect_same_skeleton(const Skeleton& a, const Skeleton& b) {
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.source_hash, b.source_hash);
  ASSERT_EQ(a.joints.size(), b.joints.size());
  for (size_t i = 0; i < a.joints.size(); ++i) {
    const Joint &x = a.joints[i], &y = b.joints[i];
    EXPECT_EQ(x.name, y.name) << i;
    EXPECT_EQ(x.parent, y.parent) << i;
    EXPECT_EQ(x.offset, y.offset) << i;
    EXPECT_EQ(x.box_min, y.box_min) << i;
    EXPECT_EQ(x.box_max, y.box_max) << i;
    for (int d = 0; d < kDofCount; ++d) {
      EXPECT_EQ(x.dofs[d].active, y.dofs[d].active) << i << " " << d;
      EXPECT_EQ(x.dofs[d].min, y.dofs[d].min) << i << " " << d;
      EXPECT_EQ(x.dofs[d].max, y.dofs[d].max) << i << " " << d;
      EXPECT_EQ(x.dofs[d].written, y.dofs[d].written) << i << " " << d;
    }
  }
}

// ---------------------------------------------------------------- the sample walk

Animation load_walk() {
  Diagnostics diag;
  const auto a = load_animation(data_file("wasp_walk.anim"), LoadOptions{}, diag);
  EXPECT_TRUE(a.has_value()) << all_messages(diag);
  EXPECT_TRUE(diag.warnings.empty()) << all_messages(diag);
  return a.value_or(Animation{});
}

Skeleton load_skel(const char* name) {
  Diagnostics diag;
  const auto s = load_skeleton(data_file(name), LoadOptions{}, diag);
  EXPECT_TRUE(s.has_value()) << all_messages(diag);
  return s.value_or(Skeleton{});
}

TEST(WaspWalk, LoadsAndFitsWaspButNotTest) {
  const Animation a = load_walk();
  EXPECT_EQ(a.range_start, 0);
  EXPECT_EQ(a.range_end, 4);
  ASSERT_EQ(a.channels.size(), 72u);
  EXPECT_EQ(a.channels[14].loc.line, 111);  // `channel 14{`
  EXPECT_EQ(a.channels[14].loc.column, 3);
  EXPECT_EQ(a.channels[2].before, Extrapolation::kCycleOffset);
  EXPECT_EQ(a.channels[10].keys[0].time, -1);  // keys at negative times
  const Skeleton wasp = load_skel("wasp.skel");
  EXPECT_EQ(wasp.joints.size(), 23u);
  EXPECT_EQ(check_animation(a, wasp), "");
  const Skeleton small = load_skel("test.skel");
  const std::string why = check_animation(a, small);
  EXPECT_NE(why.find("72"), std::string::npos) << why;
  EXPECT_NE(why.find("21"), std::string::npos) << why;
  EXPECT_NE(why.find("6 joints"), std::string::npos) << why;
}

// The test's own evaluation of a channel read off wasp_walk.anim: keys with
// 'L' (linear), 'S' (smooth) or 'F' (flat) on both sides, cycling; the times
// used below stay off the repeat boundaries, so shifting by whole periods
// into [first, last] is all the extrapolation needed.
struct TestKey { double t, v; char rule; };

double test_channel(const std::vector<TestKey>& k, double t) {
  const double period = k.back().t - k.front().t;
  while (t > k.back().t) t -= period;
  while (t < k.front().t) t += period;
  size_t i = 0;
  while (t > k[i + 1].t) ++i;
  auto slope = [&](size_t j, bool out) {
    const size_t n = k.size();
    if (k[j].rule == 'F') return 0.0;
    if (k[j].rule == 'S' && j > 0 && j + 1 < n) return (k[j + 1].v - k[j - 1].v) / (k[j + 1].t - k[j - 1].t);
    size_t a = out ? j : j - 1;  // the segment on that side
    if (j == 0) a = 0;
    if (j + 1 == n) a = n - 2;
    return (k[a + 1].v - k[a].v) / (k[a + 1].t - k[a].t);
  };
  return hermite(k[i].t, k[i].v, slope(i, true), k[i + 1].t, k[i + 1].v, slope(i + 1, false), t);
}

// Channels 24-29: hip_01_r (joint 7) and knee_01_r (joint 8), x y z each.
const std::vector<TestKey> kHipX = {{0, -0.541324, 'L'}, {0.333333, 0.072210, 'S'}, {0.666667, 0.212521, 'L'},
                                    {1.333333, -0.044630, 'S'}, {2, -0.536567, 'L'}};
const std::vector<TestKey> kHipY = {{0, 0.718820, 'L'}, {0.333333, 0.763906, 'S'}, {0.666667, 0.476630, 'L'},
                                    {1.333333, 0.720817, 'S'}, {2, 0.724400, 'L'}};
const std::vector<TestKey> kHipZ = {{0, 1.467731, 'L'}, {0.333333, 2.258883, 'S'}, {0.666667, 2.484656, 'L'},
                                    {1.333333, 2.068993, 'S'}, {2, 1.463294, 'L'}};
const std::vector<TestKey> kKneeX = {{0, -0.008901, 'L'}, {0.333333, 0, 'S'}, {0.666667, 0, 'L'},
                                     {1.333333, 0, 'S'}, {2, -0.008901, 'L'}};
const std::vector<TestKey> kKneeY = {{0, 0.003529, 'L'}, {0.333333, 0, 'S'}, {0.666667, 0, 'L'},
                                     {1.333333, 0, 'S'}, {2, 0.003529, 'L'}};
const std::vector<TestKey> kKneeZ = {{0, -1.193145, 'L'}, {0.333333, -1.770028, 'S'}, {0.666667, -2.016670, 'L'},
                                     {1.333333, -1.677247, 'S'}, {2, -1.193148, 'L'}};

// Row-major 3x3 matrices and the rotations about each axis, written out.
using M3 = std::array<std::array<double, 3>, 3>;
M3 mul(const M3& a, const M3& b) {
  M3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r[i][j] += a[i][k] * b[k][j];
  return r;
}
glm::dvec3 mul(const M3& a, glm::dvec3 v) {
  return {a[0][0] * v.x + a[0][1] * v.y + a[0][2] * v.z, a[1][0] * v.x + a[1][1] * v.y + a[1][2] * v.z,
          a[2][0] * v.x + a[2][1] * v.y + a[2][2] * v.z};
}
M3 rot_x(double a) { return {{{1, 0, 0}, {0, std::cos(a), -std::sin(a)}, {0, std::sin(a), std::cos(a)}}}; }
M3 rot_y(double a) { return {{{std::cos(a), 0, std::sin(a)}, {0, 1, 0}, {-std::sin(a), 0, std::cos(a)}}}; }
M3 rot_z(double a) { return {{{std::cos(a), -std::sin(a), 0}, {std::sin(a), std::cos(a), 0}, {0, 0, 1}}}; }
M3 rot_zyx(double x, double y, double z) { return mul(rot_z(z), mul(rot_y(y), rot_x(x))); }

TEST(WaspWalk, JointPositionsMatchFkComposedByHand) {
  const Animation a = load_walk();
  const Skeleton wasp = load_skel("wasp.skel");
  ASSERT_EQ(check_animation(a, wasp), "");
  ASSERT_EQ(wasp.joints[7].name, "hip_01_r");
  ASSERT_EQ(wasp.joints[8].name, "knee_01_r");
  // From wasp.skel: hip_01_r offset (0.25, -0.35, 0.3) under the root,
  // knee_01_r offset (0, -0.5, 0) under the hip; no limits.
  const glm::dvec3 hip_offset(0.25, -0.35, 0.3), knee_offset(0, -0.5, 0), shin_tip(0, -1.2, 0);
  for (double t : {0.1, 0.5, 1.1, 1.7, 2.7, 5.3, -0.6, 13.9}) {
    Pose pose = rest_pose(wasp);
    sample_animation(a, t, wasp, pose);
    const std::vector<glm::dmat4> world = world_from_joints(wasp, pose);
    // Root: x 0, y 0.95 (constant), z the line 0.45 - 0.45·t (a straight
    // cycle_offset span); no rotation (its channels are constant 0).
    const glm::dvec3 root(0, 0.95, 0.45 - 0.45 * t);
    EXPECT_NEAR(world[0][3].x, root.x, 1e-9) << t;
    EXPECT_NEAR(world[0][3].y, root.y, 1e-9) << t;
    EXPECT_NEAR(world[0][3].z, root.z, 1e-9) << t;
    const M3 hip = rot_zyx(test_channel(kHipX, t), test_channel(kHipY, t), test_channel(kHipZ, t));
    const M3 knee = mul(hip, rot_zyx(test_channel(kKneeX, t), test_channel(kKneeY, t), test_channel(kKneeZ, t)));
    const glm::dvec3 hip_pos = root + hip_offset;
    const glm::dvec3 knee_pos = hip_pos + mul(hip, knee_offset);
    const glm::dvec3 tip = knee_pos + mul(knee, shin_tip);
    const glm::dvec3 got_hip(world[7][3]), got_knee(world[8][3]);
    const glm::dvec3 got_tip(world[8] * glm::dvec4(shin_tip, 1.0));
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(got_hip[c], hip_pos[c], 1e-9) << t;
      EXPECT_NEAR(got_knee[c], knee_pos[c], 1e-6) << t;  // key values have 6 digits: rounding only
      EXPECT_NEAR(got_tip[c], tip[c], 1e-6) << t;
    }
  }
}

TEST(WaspWalk, CyclesRepeatWithTheirPeriodAndTheRootWalksForward) {
  const Animation a = load_walk();
  int cycling = 0;
  for (const Channel& c : a.channels) {
    if (c.keys.size() < 2 || c.before != Extrapolation::kCycle || c.after != Extrapolation::kCycle) continue;
    ++cycling;
    const double period = c.keys.back().time - c.keys.front().time;
    for (double t : {0.05, 0.4, 0.9, 1.6, 3.3}) {
      const double v = evaluate_channel(c, t);
      EXPECT_NEAR(evaluate_channel(c, t + period), v, 1e-9);
      EXPECT_NEAR(evaluate_channel(c, t + 3 * period), v, 1e-9);
      EXPECT_NEAR(evaluate_channel(c, t - 2 * period), v, 1e-9);
    }
  }
  EXPECT_GE(cycling, 30);
  const Channel& z = a.channels[2];
  const double step = z.keys.back().value - z.keys.front().value;  // -0.9 per 2 s
  EXPECT_NEAR(step, -0.9, 1e-12);
  for (double t : {0.3, 1.0, 2.5, 7.75}) EXPECT_NEAR(evaluate_channel(z, t + 2) - evaluate_channel(z, t), step, 1e-9);
  const Skeleton wasp = load_skel("wasp.skel");
  Pose pose = rest_pose(wasp);
  sample_animation(a, 0, wasp, pose);
  const double z0 = world_from_joints(wasp, pose)[0][3].z;
  sample_animation(a, 4, wasp, pose);
  const double z4 = world_from_joints(wasp, pose)[0][3].z;
  EXPECT_NEAR(z4 - z0, 2 * step, 1e-9);  // two periods in the range 0..4: 1.8 towards the head (-z)
}

TEST(WaspWalk, SamplingLeavesTheSkeletonAsLoaded) {
  const Animation a = load_walk();
  const Skeleton wasp = load_skel("wasp.skel");
  const Skeleton before = wasp;
  const Pose rest = rest_pose(wasp);
  Pose pose = rest;
  for (double t : {0.0, 1.3, 3.9, -2.5}) sample_animation(a, t, wasp, pose);
  EXPECT_NE(pose, rest);  // the walk moved it
  expect_same_skeleton(wasp, before);
  EXPECT_EQ(rest_pose(wasp), rest);
}

TEST(WaspWalk, SamplingTwiceAtOneTimeGivesOnePoseWhateverCameBetween) {
  const Animation a = load_walk();
  const Skeleton wasp = load_skel("wasp.skel");
  Pose first = rest_pose(wasp);
  sample_animation(a, 1.7, wasp, first);
  EXPECT_EQ(validate(wasp, first), "");
  Pose again = rest_pose(wasp);
  for (double t : {0.2, 3.1, -7.0, 100.5}) sample_animation(a, t, wasp, again);
  EXPECT_NE(again, first);  // the times between moved it away
  sample_animation(a, 1.7, wasp, again);
  EXPECT_EQ(again, first);
  Pose fresh = rest_pose(wasp);
  sample_animation(a, 1.7, wasp, fresh);
  EXPECT_EQ(fresh, first);
}

}  // namespace
}  // namespace skel
