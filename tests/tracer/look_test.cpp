// The typed look: names read once into enums, errors naming their option, one table for the CLI and the view.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <variant>

#include "tests/test_support.h"
#include "tracer/job/look.h"

namespace {

using test_support::TempDir;

TEST(MakeLook, ReadsEveryNameIntoItsValue) {
  tracer::LookOptions o;
  o.material = "normals";
  o.colors = "joint";
  o.lights = "three-point";
  o.tonemap = "filmic";  // overridden: see below
  o.exposure = 1.5;
  o.filter = "blackman-harris";
  o.filter_width = 2.5;
  o.bounces = 3;
  o.env_strength = 0.25;
  o.sun_strength = 2;
  o.sun_angle = 10;
  o.sun_dir = "0,0,-3";
  tracer::Look look;
  ASSERT_EQ(tracer::make_look(o, look), "");
  EXPECT_EQ(look.material, scene::Material::kNormals);
  EXPECT_EQ(look.colors, scene::ColorMode::kJoint);
  EXPECT_EQ(look.lights, tracer::LightRig::kThreePoint);
  // The normals material is data shown as colour: no tone curve, whatever --tonemap says.
  EXPECT_EQ(look.tone, tracer::ToneMap::kClip);
  EXPECT_FLOAT_EQ(look.exposure, std::exp2(1.5f));
  EXPECT_EQ(look.filter, tracer::FilterKind::kBlackmanHarris);
  EXPECT_EQ(look.filter_radius, 2.5f);
  EXPECT_EQ(look.bounces, 3);
  EXPECT_EQ(look.env_strength, 0.25f);
  EXPECT_EQ(look.light_strength, 2.0f);
  EXPECT_EQ(look.lighting.sun.angle_deg, 10.0f);
  EXPECT_EQ(look.lighting.sun.direction, glm::vec3(0, 0, -1));
  // The sun's irradiance is the default one doubled.
  EXPECT_EQ(look.lighting.sun.irradiance, scene::Lighting{}.sun.irradiance * 2.0f);
  EXPECT_FALSE(look.color.has_value());

  o.material = "colour";
  o.tonemap = "none";
  o.color = "0.2,0.4,0.8";
  ASSERT_EQ(tracer::make_look(o, look), "");
  EXPECT_EQ(look.tone, tracer::ToneMap::kClip);  // "none" is the plain clip
  ASSERT_TRUE(look.color.has_value());
  EXPECT_EQ(*look.color, glm::vec3(0.2f, 0.4f, 0.8f));
  EXPECT_EQ(look.colors, scene::ColorMode::kSingle);  // --color implies one colour
}

TEST(MakeLook, EachWrongValueNamesItsOptionAndLeavesTheLookAlone) {
  struct Case {
    void (*set)(tracer::LookOptions&);
    const char* option;
  };
  const Case cases[] = {
      {[](tracer::LookOptions& o) { o.tonemap = "reinhard"; }, "--tonemap"},
      {[](tracer::LookOptions& o) { o.exposure = 40; }, "--exposure"},
      {[](tracer::LookOptions& o) { o.bounces = 5; }, "--bounces"},
      {[](tracer::LookOptions& o) { o.env_strength = -1; }, "--env-strength"},
      {[](tracer::LookOptions& o) { o.filter = "mitchell"; }, "--filter"},
      {[](tracer::LookOptions& o) { o.filter_width = 17; }, "--filter-width"},
      {[](tracer::LookOptions& o) { o.colors = "rainbow"; }, "--colors"},
      {[](tracer::LookOptions& o) { o.material = "metal"; }, "--material"},
      {[](tracer::LookOptions& o) { o.color = "red"; }, "--color"},
      {[](tracer::LookOptions& o) { o.sun_strength = std::nan(""); }, "--sun-strength"},
      {[](tracer::LookOptions& o) { o.lights = "four-point"; }, "--lights"},
      {[](tracer::LookOptions& o) { o.sun_angle = 90; }, "--sun-angle"},
      {[](tracer::LookOptions& o) { o.sun_dir = "0,0,0"; }, "--sun-dir"},
  };
  for (const Case& c : cases) {
    tracer::LookOptions o;
    c.set(o);
    tracer::Look look;
    look.bounces = 4;  // a marker: a refused look must not be half-written
    const std::string err = tracer::make_look(o, look);
    EXPECT_EQ(err.rfind(c.option, 0), 0u) << c.option << ": " << err;
    EXPECT_EQ(look.bounces, 4) << c.option;
  }
}

TEST(LookTable, EveryOptionDiffersFromItsDefaultInTheArgumentsAndRegistersOnBothCommands) {
  // Each row, set away from its default, shows in look_arguments as its
  // flag, and no other row does; and both commands' help lists it.
  TempDir dir("look_test");
  const auto render_help = test_support::run_skelray({"render", "--help"}, dir);
  const auto view_help = test_support::run_skelray({"view", "--help"}, dir);
  EXPECT_EQ(tracer::look_arguments(tracer::LookOptions{}), "");
  for (const tracer::LookOption& row : tracer::look_options()) {
    tracer::LookOptions o;
    std::visit(
        [&](auto member) {
          using T = std::decay_t<decltype(o.*member)>;
          if constexpr (std::is_same_v<T, std::string>) o.*member = "a b";
          else if constexpr (std::is_same_v<T, double>) o.*member = 0.1;
          else if constexpr (std::is_same_v<T, int>) o.*member = 2;
          else if constexpr (std::is_same_v<T, bool>) o.*member = true;
          else o.*member = skel::JointShape::kBones;
        },
        row.member);
    const std::string args = tracer::look_arguments(o);
    const std::string flag = row.flag;
    if (std::holds_alternative<bool tracer::LookOptions::*>(row.member)) {
      EXPECT_EQ(args, " " + flag) << "a flag takes no value";
    } else {
      std::string value = args.substr(std::min(args.size(), flag.size() + 2));
      EXPECT_EQ(args.rfind(" " + flag + " ", 0), 0u) << args;
      EXPECT_TRUE(value == "'a b'" || value == "0.10000000000000001" || value == "2" || value == "bones")
          << flag << ": " << value;
    }
    EXPECT_NE(render_help.out.find(flag), std::string::npos) << flag;
    EXPECT_NE(view_help.out.find(flag), std::string::npos) << flag;
  }
}

}  // namespace
