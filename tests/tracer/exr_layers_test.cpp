// Tests of the multi-channel EXR that `skelray render ... -o out.exr` writes:
// channel names and types, the data layers against analytic geometry,
// Cryptomatte IDs, manifest and mattes, the camera matrices, the shadow
// catcher, the compression guard and the PNG bit depth.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <OpenImageIO/imageio.h>
#include <sys/wait.h>

#include "tests/test_support.h"
#include "tracer/output/cryptomatte.h"

namespace {

const std::string kTestSkel = std::string(SKELRAY_DATA_DIR) + "/test.skel";
const std::vector<std::string> kTestSkelJoints = {"root", "head", "hip_l", "knee_l", "hip_r", "knee_r"};

struct TempDir : test_support::TempDir {
  TempDir() : test_support::TempDir("skelray_exr_layers_test_") {}
};

// ---- running the program -------------------------------------------------------

using test_support::run_program;
using test_support::RunResult;

std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

using test_support::str;
using test_support::vec_arg;

std::string hex8(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%08x", v);
  return buf;
}

using test_support::Exr;
using test_support::read_exr;

// ---- independent geometry of test.skel and a pinhole camera -----------------------

glm::dmat4 rot_y(double a) {
  glm::dmat4 m(1.0);
  m[0] = glm::dvec4(std::cos(a), 0, -std::sin(a), 0);
  m[2] = glm::dvec4(std::sin(a), 0, std::cos(a), 0);
  return m;
}

// The root of test.skel: box [-0.2,-0.3,-0.15]..[0.2,0.3,0.15] turned 0.1 about y at the origin.
const glm::dmat4 kRootWorld = rot_y(0.1);
const glm::dvec3 kRootLo(-0.2, -0.3, -0.15), kRootHi(0.2, 0.3, 0.15);
glm::dvec3 root_point(const glm::dvec3& local) { return glm::dvec3(kRootWorld * glm::dvec4(local, 1)); }

struct Pinhole {
  glm::dvec3 position, look_at, up;
  double fov_deg;
  int width, height;

  glm::dvec3 forward() const { return glm::normalize(look_at - position); }
  glm::dvec3 right() const { return glm::normalize(glm::cross(forward(), up)); }
  glm::dvec3 true_up() const { return glm::cross(right(), forward()); }
  double tan_half() const { return std::tan(fov_deg * M_PI / 360.0); }
  double aspect() const { return double(width) / height; }

  // Continuous pixel coordinates of `p` (0,0 the top-left corner of the image).
  glm::dvec2 project(const glm::dvec3& p) const {
    const glm::dvec3 d = p - position;
    const double depth = glm::dot(d, forward());
    const double sx = glm::dot(d, right()) / depth, sy = glm::dot(d, true_up()) / depth;
    return {(0.5 + 0.5 * sx / (tan_half() * aspect())) * width, (0.5 - 0.5 * sy / tan_half()) * height};
  }
  // The (unnormalised) direction of the ray through continuous pixel coordinates (fx, fy).
  glm::dvec3 ray(double fx, double fy) const {
    const double sx = 2.0 * fx / width - 1.0, sy = 1.0 - 2.0 * fy / height;
    return forward() + right() * (sx * tan_half() * aspect()) + true_up() * (sy * tan_half());
  }
  std::vector<std::string> args() const {
    return {"--camera-pos", vec_arg(position), "--look-at", vec_arg(look_at), "--up", vec_arg(up),
            "--fov", str(fov_deg), "--width", std::to_string(width), "--height", std::to_string(height)};
  }
};

const Pinhole kFront{{0, -0.3, 4}, {0, -0.3, 0}, {0, 1, 0}, 30.0, 200, 150};

// ---- a tiny JSON object reader: {"key": "value", ...} with string values ----------

bool parse_string_object(const std::string& s, std::map<std::string, std::string>& out) {
  size_t i = 0;
  auto space = [&] {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  };
  auto string = [&](std::string& v) {
    if (i >= s.size() || s[i] != '"') return false;
    ++i;
    while (i < s.size() && s[i] != '"') {
      if (s[i] == '\\') {
        if (++i >= s.size()) return false;
        if (s[i] == 'u') return false;  // not needed here
        const char* esc = "\"\\/bfnrt";
        const char* rep = "\"\\/\b\f\n\r\t";
        const char* at = std::strchr(esc, s[i]);
        if (!at || !*at) return false;
        v += rep[at - esc];
        ++i;
        continue;
      }
      v += s[i++];
    }
    if (i >= s.size()) return false;
    ++i;
    return true;
  };
  space();
  if (i >= s.size() || s[i] != '{') return false;
  ++i;
  space();
  if (i < s.size() && s[i] == '}') {
    ++i;
  } else {
    while (true) {
      space();
      std::string k, v;
      if (!string(k)) return false;
      space();
      if (i >= s.size() || s[i] != ':') return false;
      ++i;
      space();
      if (!string(v)) return false;
      if (out.count(k)) return false;  // a name listed twice
      out[k] = v;
      space();
      if (i < s.size() && s[i] == ',') {
        ++i;
        continue;
      }
      if (i < s.size() && s[i] == '}') {
        ++i;
        break;
      }
      return false;
    }
  }
  space();
  return i == s.size();
}

TEST(exr_json_reader, ParsesObjectsAndRejectsBadOnes) {
  std::map<std::string, std::string> m;
  EXPECT_TRUE(parse_string_object(R"( {"a":"1", "b\"c" : "x\\y"} )", m));
  EXPECT_EQ(m.size(), 2u);
  EXPECT_EQ(m["b\"c"], "x\\y");
  m.clear();
  EXPECT_TRUE(parse_string_object("{}", m));
  for (const char* bad : {"", "{", R"({"a":1})", R"({"a":"1",})", R"({"a":"1"} x)", R"({"a":"1","a":"2"})"}) {
    m.clear();
    EXPECT_FALSE(parse_string_object(bad, m)) << bad;
  }
}

// ---- the fixture ----------------------------------------------------------------

class Exr_ : public ::testing::Test {
 protected:
  RunResult run(const std::vector<std::string>& args) { return run_program(SKELRAY_BINARY, args, logs_); }
  // Renders test.skel to `name` in the output folder with `args` (plus -q) and reads it back.
  Exr render(const std::string& name, const std::vector<std::string>& args) {
    const std::string out = dir_.file(name);
    const RunResult r = run(concat(concat({"render", kTestSkel, "-q", "-o", out}, args), {}));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    Exr e = read_exr(out);
    EXPECT_TRUE(e.ok) << out;
    return e;
  }
  TempDir dir_, logs_;
};

using exr_channels = Exr_;
using exr_data_layers = Exr_;
using exr_cryptomatte = Exr_;
using exr_camera = Exr_;
using exr_catcher = Exr_;
using exr_compression = Exr_;
using png_bits = Exr_;

const std::vector<std::string> kSmall = {"--width", "96", "--height", "64", "--spp", "4"};

std::set<std::string> expected_channels() {
  std::set<std::string> s = {"R", "G", "B", "A", "Z", "N.X", "N.Y", "N.Z", "P.X", "P.Y", "P.Z",
                             "albedo.R", "albedo.G", "albedo.B", "AO.Y", "shadow.Y", "jointId.X"};
  for (const char* layer : {"CryptoJoint", "CryptoLimb"})
    for (int k = 0; k < 3; ++k)
      for (const char* c : {"R", "G", "B", "A"}) s.insert(std::string(layer) + "0" + std::to_string(k) + "." + c);
  return s;
}

// ---- a. channel names and types ------------------------------------------------------

TEST_F(exr_channels, DefaultRenderHasHalfRgbaAndFloatLayers) {
  const Exr e = render("default.exr", kSmall);
  ASSERT_TRUE(e.ok);
  std::set<std::string> names;
  for (int c = 0; c < e.spec.nchannels; ++c) names.insert(e.spec.channel_name(c));
  EXPECT_EQ(names, expected_channels());
  EXPECT_EQ(size_t(e.spec.nchannels), expected_channels().size()) << "a channel is listed twice";
  for (const std::string& n : names) {
    const bool rgba = n == "R" || n == "G" || n == "B" || n == "A";
    EXPECT_EQ(e.format(n), rgba ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT) << n;
  }
}

TEST_F(exr_channels, ExrFloatMakesRgbaFloat) {
  const Exr e = render("float.exr", concat(kSmall, {"--exr-float"}));
  ASSERT_TRUE(e.ok);
  EXPECT_EQ(size_t(e.spec.nchannels), expected_channels().size());
  for (int c = 0; c < e.spec.nchannels; ++c)
    EXPECT_EQ(e.spec.channelformat(c), OIIO::TypeDesc::FLOAT) << e.spec.channel_name(c);
}

TEST_F(exr_channels, AovListPicksLayers) {
  const Exr e = render("some.exr", concat(kSmall, {"--aov", "Z,jointId"}));
  ASSERT_TRUE(e.ok);
  std::set<std::string> names;
  for (int c = 0; c < e.spec.nchannels; ++c) names.insert(e.spec.channel_name(c));
  EXPECT_EQ(names, (std::set<std::string>{"R", "G", "B", "A", "Z", "jointId.X"}));
  const RunResult bad = run(concat({"render", kTestSkel, "-q", "-o", dir_.file("bad.exr"), "--aov", "Q"}, kSmall));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir_.file("bad.exr")));
}

// Blender's multilayer reader takes a channel as "[layer.]pass.C" with C one
// letter (or a bare R, G, B, A, Z): "AO" or "jointId" alone is an "unknown
// channel token" and the layer is dropped; Nuke files a bare name under
// "other". Every channel but the top-level RGBA and Z has a pass and a
// one-letter channel.
TEST_F(exr_channels, EveryLayerIsPassDotOneLetter) {
  const Exr e = render("names.exr", concat(kSmall, {"--aov", "all,samples"}));
  ASSERT_TRUE(e.ok);
  ASSERT_GT(e.spec.nchannels, 5);
  for (int c = 0; c < e.spec.nchannels; ++c) {
    const std::string n = e.spec.channel_name(c);
    if (n == "R" || n == "G" || n == "B" || n == "A" || n == "Z") continue;
    const size_t dot = n.rfind('.');
    ASSERT_NE(dot, std::string::npos) << n << ": no channel after a dot";
    EXPECT_GT(dot, 0u) << n;
    EXPECT_EQ(n.size(), dot + 2) << n << ": the channel is not one letter";
    EXPECT_TRUE(std::isupper(static_cast<unsigned char>(n.back()))) << n;
  }
  for (const char* n : {"AO.Y", "jointId.X", "samples.X", "shadow.Y"}) EXPECT_TRUE(e.has(n)) << n;
}

// oiiotool and exrheader (OpenEXR's own reader) list every channel by the
// same names.
TEST_F(exr_channels, OiiotoolAndExrheaderListEveryChannel) {
  const std::string out = dir_.file("listed.exr");
  ASSERT_EQ(run(concat({"render", kTestSkel, "-q", "-o", out, "--aov", "all,samples"}, kSmall)).exit_code, 0);
  std::set<std::string> want = expected_channels();
  want.insert("samples.X");
  const RunResult oiio = run_program("oiiotool", {"--info", "-v", out}, logs_);
  if (oiio.exit_code == 127) GTEST_SKIP() << "oiiotool is not installed (Debian package openimageio-tools)";
  ASSERT_EQ(oiio.exit_code, 0) << oiio.err;
  // "    channel list: R (half), G (half), B (half), A (half), Z (float), AO.Y (float), ..."
  const size_t at = oiio.out.find("channel list: ");
  ASSERT_NE(at, std::string::npos) << oiio.out;
  const size_t from = at + std::strlen("channel list: ");
  std::string list = oiio.out.substr(from, oiio.out.find('\n', from) - from);
  std::set<std::string> listed;
  for (size_t i = 0; i <= list.size();) {
    const size_t comma = std::min(list.find(", ", i), list.size());
    const std::string item = list.substr(i, comma - i);
    listed.insert(item.substr(0, item.find(" (")));
    i = comma + 2;
  }
  EXPECT_EQ(listed, want) << list;
  const RunResult hdr = run_program("exrheader", {out}, logs_);
  if (hdr.exit_code == 127) GTEST_SKIP() << "exrheader is not installed (Debian package openexr)";
  ASSERT_EQ(hdr.exit_code, 0) << hdr.err;
  // "    AO.Y, 32-bit floating-point, sampling 1 1"
  for (const std::string& n : want) EXPECT_NE(hdr.out.find("    " + n + ", "), std::string::npos) << n;
}

// ---- b. data layers at a pixel aimed at the root's +z face -----------------------------

TEST_F(exr_data_layers, CentreRayOnTheRootFrontFaceMatchesTheGeometry) {
  const Pinhole& cam = kFront;
  const Exr e = render("data.exr", concat({"--no-ground", "--transparent", "--spp", "4"}, cam.args()));
  ASSERT_TRUE(e.ok);
  ASSERT_EQ(e.width, cam.width);
  const glm::dvec3 n = glm::dvec3(kRootWorld * glm::dvec4(0, 0, 1, 0));
  ASSERT_NEAR(n.x, std::sin(0.1), 1e-12);
  ASSERT_NEAR(n.z, std::cos(0.1), 1e-12);
  // Several points spread over the face, each well inside it.
  for (const glm::dvec3 local : {glm::dvec3(0, 0, 0.15), glm::dvec3(0.1, -0.15, 0.15), glm::dvec3(-0.12, 0.2, 0.15)}) {
    const glm::dvec2 q = cam.project(root_point(local));
    const int px = int(std::floor(q.x)), py = int(std::floor(q.y));
    // The centre ray of that pixel, met with the face plane n·x = 0.15.
    const glm::dvec3 d = cam.ray(px + 0.5, py + 0.5);
    const double t = (0.15 - glm::dot(n, cam.position)) / glm::dot(n, d);
    const glm::dvec3 hit = cam.position + t * d;
    const glm::dvec3 hit_local = glm::dvec3(glm::inverse(kRootWorld) * glm::dvec4(hit, 1));
    ASSERT_LT(std::abs(hit_local.x), 0.19);
    ASSERT_LT(std::abs(hit_local.y), 0.29);
    const double depth = glm::dot(hit - cam.position, cam.forward());
    SCOPED_TRACE("pixel " + std::to_string(px) + "," + std::to_string(py));
    EXPECT_NEAR(e.at(px, py, "Z"), depth, 1e-3 * depth);
    EXPECT_NEAR(e.at(px, py, "N.X"), n.x, 1e-4);
    EXPECT_NEAR(e.at(px, py, "N.Y"), n.y, 1e-4);
    EXPECT_NEAR(e.at(px, py, "N.Z"), n.z, 1e-4);
    EXPECT_NEAR(e.at(px, py, "P.X"), hit.x, 1e-3);
    EXPECT_NEAR(e.at(px, py, "P.Y"), hit.y, 1e-3);
    EXPECT_NEAR(e.at(px, py, "P.Z"), hit.z, 1e-3);
    EXPECT_EQ(e.at(px, py, "jointId.X"), 0.0f);
    EXPECT_EQ(e.at(px, py, "A"), 1.0f);
  }
  // The head, above the root: joint 1.
  {
    const glm::dvec2 q = cam.project(root_point({0, 0.4, 0.1}));
    EXPECT_EQ(e.at(int(q.x), int(q.y), "jointId.X"), 1.0f);
  }
  // Background: the corners see nothing.
  for (const auto& [x, y] : {std::pair{0, 0}, std::pair{cam.width - 1, 0}, std::pair{0, cam.height - 1}}) {
    EXPECT_EQ(e.at(x, y, "jointId.X"), -1.0f);
    EXPECT_EQ(e.at(x, y, "Z"), 1e10f);
    EXPECT_EQ(e.at(x, y, "A"), 0.0f);
    for (const char* c : {"N.X", "N.Y", "N.Z", "P.X", "P.Y", "P.Z"}) EXPECT_EQ(e.at(x, y, c), 0.0f) << c;
  }
}

TEST_F(exr_data_layers, VisibleGroundHasJointIdMinusTwoAndAnUpNormal) {
  const Exr e = render("ground.exr", kSmall);
  ASSERT_TRUE(e.ok);
  // The bottom row, under the auto-framed skeleton, sees the ground.
  int ground = 0;
  for (int x = 0; x < e.width; ++x) {
    if (e.at(x, e.height - 1, "jointId.X") != -2.0f) continue;
    ++ground;
    EXPECT_NEAR(e.at(x, e.height - 1, "N.Y"), 1.0f, 1e-5);
    EXPECT_LT(e.at(x, e.height - 1, "Z"), 1e9f);
  }
  EXPECT_GT(ground, e.width / 2);
}

// ---- c. Cryptomatte ------------------------------------------------------------------------

TEST(exr_crypto_ids, MurmurAndIdsMatchPsyopsTestVectors) {
  const std::vector<std::pair<std::string, uint32_t>> vectors = {
      {"hello", 0x248bfa47u}, {"cube", 0xd9682f08u},    {"sphere", 0x591e9a8du},  {"plane", 0x2e2136b8u},
      {"bunny", 0x13851a76u}, {"default", 0x42c9679fu}, {"m\xc3\xa4" "dchen", 0x6a4e5613u}};
  for (const auto& [name, bits] : vectors) {
    EXPECT_EQ(hex8(tracer::murmur3_32(name)), hex8(bits)) << name;
    EXPECT_EQ(hex8(tracer::crypto_id_bits(tracer::crypto_id(name))), hex8(bits)) << name;
  }
  EXPECT_NEAR(tracer::crypto_id("hello"), 6.07056271024e-17, 1e-26);
  EXPECT_EQ(tracer::crypto_key("hello"), "248bfa4");
}

TEST(exr_crypto_ids, ExponentIsClampedToNormalFinite) {
  EXPECT_EQ(tracer::crypto_id_bits(tracer::crypto_id_float(0x00000000u)), 0x00800000u);  // not zero/denormal
  EXPECT_EQ(tracer::crypto_id_bits(tracer::crypto_id_float(0x807fffffu)), 0x80ffffffu);
  EXPECT_EQ(tracer::crypto_id_bits(tracer::crypto_id_float(0x7f800000u)), 0x7f000000u);  // not infinity
  EXPECT_EQ(tracer::crypto_id_bits(tracer::crypto_id_float(0xffffffffu)), 0xff7fffffu);  // not NaN
  EXPECT_EQ(tracer::crypto_id_bits(tracer::crypto_id_float(0x248bfa47u)), 0x248bfa47u);  // normal: unchanged
  for (uint32_t h : {0u, 0x7fffffffu, 0xffffffffu, 0x00400000u}) EXPECT_TRUE(std::isnormal(tracer::crypto_id_float(h)));
}

TEST_F(exr_cryptomatte, HeaderNamesEveryJointUnderItsKey) {
  const Exr e = render("crypto.exr", concat(kSmall, {"--no-ground"}));
  ASSERT_TRUE(e.ok);
  const std::string key = tracer::crypto_key("CryptoJoint");
  ASSERT_EQ(key.size(), 7u);
  const std::string meta = "cryptomatte/" + key + "/";
  EXPECT_EQ(e.string_attr(meta + "name"), "CryptoJoint");
  EXPECT_EQ(e.string_attr(meta + "hash"), "MurmurHash3_32");
  EXPECT_EQ(e.string_attr(meta + "conversion"), "uint32_to_float32");
  std::map<std::string, std::string> manifest;
  ASSERT_TRUE(parse_string_object(e.string_attr(meta + "manifest"), manifest)) << e.string_attr(meta + "manifest");
  EXPECT_EQ(manifest.size(), kTestSkelJoints.size());
  for (const std::string& j : kTestSkelJoints) {
    ASSERT_TRUE(manifest.count(j)) << j;
    EXPECT_EQ(manifest[j], hex8(tracer::crypto_id_bits(tracer::crypto_id(j)))) << j;
  }
  // The limb layer has its own key and manifest.
  const std::string limb_meta = "cryptomatte/" + tracer::crypto_key("CryptoLimb") + "/";
  EXPECT_EQ(e.string_attr(limb_meta + "name"), "CryptoLimb");
  std::map<std::string, std::string> limbs;
  ASSERT_TRUE(parse_string_object(e.string_attr(limb_meta + "manifest"), limbs));
  EXPECT_FALSE(limbs.empty());
  for (const auto& [name, hex] : limbs) EXPECT_EQ(hex, hex8(tracer::crypto_id_bits(tracer::crypto_id(name)))) << name;
}

TEST_F(exr_cryptomatte, VisibleGroundIsInTheManifest) {
  const Exr e = render("crypto_ground.exr", kSmall);
  ASSERT_TRUE(e.ok);
  std::map<std::string, std::string> manifest;
  ASSERT_TRUE(parse_string_object(e.string_attr("cryptomatte/" + tracer::crypto_key("CryptoJoint") + "/manifest"),
                                  manifest));
  EXPECT_EQ(manifest.size(), kTestSkelJoints.size() + 1);
  EXPECT_TRUE(manifest.count("ground"));
}

// A skeleton written to `path` with joints named `names`, each the child of
// the one before.
void write_chain(const std::string& path, const std::vector<std::string>& names) {
  std::string text, close;
  for (const std::string& n : names) {
    text += "balljoint " + n + " { offset 0 0.3 0\n";
    close += "}\n";
  }
  test_support::write_bytes(path, text + close);
}

TEST(exr_crypto_names, RepeatedNamesTakeTheirIndex) {
  TempDir dir;
  // 0 a, 1 b, 2 a, 3 ground, 4 c#2, 5 a#1, 6 d#, 7 e#x
  write_chain(dir.file("names.skel"), {"a", "b", "a", "ground", "c#2", "a#1", "d#", "e#x"});
  skel::Diagnostics diag;
  const std::optional<skel::Skeleton> s = skel::load_skeleton(dir.file("names.skel"), {}, diag);
  ASSERT_TRUE(s) << test_support::all_messages(diag);
  ASSERT_EQ(s->joints.size(), 8u);
  // Repeated names, the ground's, and names that end like an index get "#"
  // and their own index; the rest are kept.
  const std::vector<std::string> want = {"a#0", "b", "a#2", "ground#3", "c#2#4", "a#1#5", "d#", "e#x"};
  EXPECT_EQ(tracer::crypto_joint_names(*s), want);
  // A chain is one limb, named after its root.
  EXPECT_EQ(tracer::limb_names(*s), std::vector<std::string>(8, "a#0"));
}

// dragon.skel repeats eight names three times each (knuckle_1_2_right_1 is
// joints 5, 8 and 11): all 81 joints get mattes of their own.
TEST_F(exr_cryptomatte, JointsThatShareANameHaveSeparateMattes) {
  const std::optional<skel::Skeleton> dragon = test_support::load_sample("dragon.skel");
  ASSERT_TRUE(dragon);
  ASSERT_EQ(dragon->joints.size(), 81u);
  std::map<std::string, int> uses;
  for (const skel::Joint& j : dragon->joints) ++uses[j.name];
  std::vector<std::string> names;
  for (size_t i = 0; i < dragon->joints.size(); ++i) {
    const std::string& n = dragon->joints[i].name;
    names.push_back(uses[n] == 1 ? n : n + "#" + std::to_string(i));
  }
  ASSERT_EQ(dragon->joints[5].name, "knuckle_1_2_right_1");
  ASSERT_EQ(dragon->joints[8].name, "knuckle_1_2_right_1");
  EXPECT_EQ(names[8], "knuckle_1_2_right_1#8");

  const std::string out = dir_.file("dragon.exr");
  const std::vector<std::string> cam = {"--width", "320", "--height", "240", "--spp", "8", "--no-ground", "--exr-float",
                                        "--camera-pos", "-6.5,-1.2,3", "--look-at", "-6.5,-1.6,0.2", "--fov", "40"};
  ASSERT_EQ(run(concat({"render", test_support::data_file("dragon.skel"), "-q", "-o", out}, cam)).exit_code, 0);
  const Exr e = read_exr(out);
  ASSERT_TRUE(e.ok);
  std::map<std::string, std::string> manifest;
  ASSERT_TRUE(parse_string_object(e.string_attr("cryptomatte/" + tracer::crypto_key("CryptoJoint") + "/manifest"),
                                  manifest));
  EXPECT_EQ(manifest.size(), 81u);
  for (const std::string& n : names) {
    ASSERT_TRUE(manifest.count(n)) << n;
    EXPECT_EQ(manifest[n], hex8(tracer::crypto_id_bits(tracer::crypto_id(n)))) << n;
  }
  // Where a pixel's centre ray hits joint j (jointId) and one ID covers most
  // of the pixel, that ID is the one of j's own name.
  std::map<int, int> checked;
  for (int y = 0; y < e.height; ++y)
    for (int x = 0; x < e.width; ++x) {
      const float id = e.at(x, y, "jointId.X");
      if (id < 0 || e.at(x, y, "CryptoJoint00.G") < 0.9f) continue;
      const int j = int(id);
      ASSERT_LT(size_t(j), names.size());
      EXPECT_EQ(e.at(x, y, "CryptoJoint00.R"), tracer::crypto_id(names[size_t(j)])) << "joint " << j << " at " << x << "," << y;
      ++checked[j];
    }
  // Two joints of one name are both in view: on main their IDs were one.
  int knuckles = 0;
  for (int j : {5, 8, 11}) knuckles += checked[j] > 0;
  std::printf("knuckle_1_2_right_1 pixels checked: #5 %d, #8 %d, #11 %d; %zu joints in view\n", checked[5], checked[8],
              checked[11], checked.size());
  EXPECT_GE(knuckles, 2) << "the camera no longer sees the knuckle_1_2_right_1 joints";
}

// The matte of `id` at a pixel: the coverage of every rank holding that ID.
float matte(const Exr& e, const std::string& layer, float id, int x, int y) {
  float m = 0;
  for (int k = 0; k < 3; ++k) {
    const std::string p = layer + "0" + std::to_string(k) + ".";
    if (e.at(x, y, p + "R") == id) m += e.at(x, y, p + "G");
    if (e.at(x, y, p + "B") == id) m += e.at(x, y, p + "A");
  }
  return m;
}

TEST_F(exr_cryptomatte, MattesDecodeAndCoveragesSumToAlpha) {
  const Pinhole& cam = kFront;
  const Exr e = render("matte.exr", concat({"--no-ground", "--transparent", "--exr-float", "--spp", "16"}, cam.args()));
  ASSERT_TRUE(e.ok);
  const float root = tracer::crypto_id("root"), head = tracer::crypto_id("head");
  // Well inside the root's front face.
  const glm::dvec2 in = cam.project(root_point({0, -0.05, 0.15}));
  EXPECT_GT(matte(e, "CryptoJoint", root, int(in.x), int(in.y)), 0.95f);
  EXPECT_LT(matte(e, "CryptoJoint", head, int(in.x), int(in.y)), 0.05f);
  // Well inside the head.
  const glm::dvec2 h = cam.project(root_point({0, 0.4, 0.1}));
  EXPECT_GT(matte(e, "CryptoJoint", head, int(h.x), int(h.y)), 0.95f);
  EXPECT_EQ(matte(e, "CryptoJoint", root, int(h.x), int(h.y)), 0.0f);
  // Far from the skeleton: nothing.
  EXPECT_EQ(matte(e, "CryptoJoint", root, 0, 0), 0.0f);
  EXPECT_EQ(matte(e, "CryptoJoint", root, cam.width - 1, cam.height / 2), 0.0f);
  // Every pixel: the ranks' coverages sum to alpha, in both layers; and the
  // root's matte is non-zero only near its silhouette.
  int edge = 0;
  for (int y = 0; y < e.height; ++y)
    for (int x = 0; x < e.width; ++x) {
      const float a = e.at(x, y, "A");
      for (const char* layer : {"CryptoJoint", "CryptoLimb"}) {
        float sum = 0;
        for (int k = 0; k < 3; ++k) {
          const std::string p = std::string(layer) + "0" + std::to_string(k) + ".";
          sum += e.at(x, y, p + "G") + e.at(x, y, p + "A");
        }
        EXPECT_NEAR(sum, a, 1e-3f) << layer << " at " << x << "," << y;
      }
      edge += a > 0.01f && a < 0.99f;
    }
  EXPECT_GT(edge, 0) << "no anti-aliased edge pixels: the coverage check would be trivial";
}

// ---- d. the header: exrheader, worldToCamera, worldToNDC ---------------------------

// Row vector (p, 1) times the stored matrix, divided by w.
glm::dvec3 transform_row(const std::array<float, 16>& m, const glm::dvec3& p) {
  double out[4];
  for (int c = 0; c < 4; ++c) out[c] = p.x * m[c] + p.y * m[4 + c] + p.z * m[8 + c] + m[12 + c];
  return glm::dvec3(out[0], out[1], out[2]) / out[3];
}

TEST_F(exr_camera, ExrheaderReadsTheFileAndListsTheMatrices) {
  const std::string out = dir_.file("header.exr");
  ASSERT_EQ(run(concat({"render", kTestSkel, "-q", "-o", out}, kSmall)).exit_code, 0);
  const RunResult r = run_program("exrheader", {out}, logs_);
  if (r.exit_code == 127) GTEST_SKIP() << "exrheader is not installed (Debian package openexr)";
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("worldToCamera"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("worldToNDC"), std::string::npos);
  EXPECT_NE(r.out.find("cryptomatte/"), std::string::npos);
  EXPECT_NE(r.out.find("screenWindowWidth"), std::string::npos);
}

TEST_F(exr_camera, MatricesProjectWorldPointsToTheirPixels) {
  const Pinhole& cam = kFront;
  const Exr e = render("cam.exr", concat({"--no-ground", "--transparent", "--spp", "4"}, cam.args()));
  ASSERT_TRUE(e.ok);
  std::array<float, 16> w2c{}, w2ndc{};
  ASSERT_TRUE(e.matrix("worldToCamera", w2c));
  ASSERT_TRUE(e.matrix("worldToNDC", w2ndc));
  // Camera space: the eye at the origin, the look-at point straight ahead on +z, x right, y up.
  const glm::dvec3 eye = transform_row(w2c, cam.position);
  EXPECT_NEAR(glm::length(eye), 0.0, 1e-5);
  const glm::dvec3 ahead = transform_row(w2c, cam.look_at);
  EXPECT_NEAR(ahead.x, 0.0, 1e-5);
  EXPECT_NEAR(ahead.y, 0.0, 1e-5);
  EXPECT_NEAR(ahead.z, glm::length(cam.look_at - cam.position), 1e-5);
  EXPECT_GT(transform_row(w2c, cam.look_at + glm::dvec3(1, 0, 0)).x, 0.0);  // world +x is right here
  EXPECT_GT(transform_row(w2c, cam.look_at + glm::dvec3(0, 1, 0)).y, 0.0);  // and +y is up
  // screenWindowWidth: the window on the z = 1 plane.
  const float sww = e.spec.get_float_attribute("screenWindowWidth", -1);
  EXPECT_NEAR(sww, 2 * cam.tan_half() * cam.aspect(), 1e-5);
  // NDC: the look-at point is the image centre.
  const glm::dvec3 centre = transform_row(w2ndc, cam.look_at);
  EXPECT_NEAR(centre.x, 0.5, 1e-5);
  EXPECT_NEAR(centre.y, 0.5, 1e-5);
  // Every corner of the root box lands where the pinhole puts it (y down).
  for (int k = 0; k < 8; ++k) {
    const glm::dvec3 local((k & 1) ? kRootHi.x : kRootLo.x, (k & 2) ? kRootHi.y : kRootLo.y,
                           (k & 4) ? kRootHi.z : kRootLo.z);
    const glm::dvec3 p = root_point(local);
    const glm::dvec3 ndc = transform_row(w2ndc, p);
    const glm::dvec2 want = cam.project(p);
    EXPECT_NEAR(ndc.x, want.x / cam.width, 1e-3) << "corner " << k;
    EXPECT_NEAR(ndc.y, want.y / cam.height, 1e-3) << "corner " << k;
  }
  // And the render agrees: a point on the front face maps through worldToNDC
  // to a pixel that shows the root there.
  const glm::dvec3 p = root_point({0.08, 0.1, 0.15});
  const glm::dvec3 ndc = transform_row(w2ndc, p);
  const int px = int(ndc.x * cam.width), py = int(ndc.y * cam.height);
  EXPECT_EQ(e.at(px, py, "jointId.X"), 0.0f);
  EXPECT_NEAR(e.at(px, py, "P.X"), p.x, 0.01);
  EXPECT_NEAR(e.at(px, py, "P.Y"), p.y, 0.01);
}

// Sets an environment variable for the programs a test runs, and puts the
// old value back afterwards.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    setenv(name, value, 1);
    tzset();
  }
  ~ScopedEnv() {
    if (old_) setenv(name_.c_str(), old_->c_str(), 1);
    else unsetenv(name_.c_str());
    tzset();
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  std::string name_;
  std::optional<std::string> old_;
};

// capDate is local time ("YYYY:MM:DD HH:MM:SS") and UTC = local + utcOffset
// (OpenEXR's standard attributes). In a zone 5 h 30 min east of UTC:
TEST_F(exr_camera, CapDateIsTheLocalTimeOfTheRender) {
  const ScopedEnv zone("TZ", "XST-5:30");  // POSIX: local = UTC + 5:30, no tz database needed
  const std::time_t before = std::time(nullptr);
  const Exr e = render("dated.exr", kSmall);
  const std::time_t after = std::time(nullptr);
  ASSERT_TRUE(e.ok);
  // OpenImageIO reads capDate back as DateTime.
  const std::string cap = e.string_attr("DateTime");
  std::set<std::string> allowed;
  for (std::time_t t = before; t <= after; ++t) {
    const std::time_t local = t + 5 * 3600 + 30 * 60;
    std::tm tm{};
    gmtime_r(&local, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y:%m:%d %H:%M:%S", &tm);
    allowed.insert(buf);
  }
  EXPECT_TRUE(allowed.count(cap)) << "capDate " << cap << ", expected one of " << *allowed.begin() << " .. "
                                  << *allowed.rbegin();
  EXPECT_EQ(e.spec.get_float_attribute("utcOffset", 1.0f), -19800.0f);
}

// SOURCE_DATE_EPOCH (reproducible builds) fixes the stamp: a whole number of
// seconds since 1970, in UTC. 31536000 s is 365 days: 1 January 1971.
TEST_F(exr_camera, SourceDateEpochFixesCapDate) {
  const ScopedEnv zone("TZ", "XST-5:30");
  const ScopedEnv epoch("SOURCE_DATE_EPOCH", "31536000");
  const Exr e = render("fixed.exr", kSmall);
  ASSERT_TRUE(e.ok);
  EXPECT_EQ(e.string_attr("DateTime"), "1971:01:01 00:00:00");
  EXPECT_EQ(e.spec.get_float_attribute("utcOffset", 1.0f), 0.0f);
  const RunResult r = run_program("exrheader", {dir_.file("fixed.exr")}, logs_);
  if (r.exit_code == 127) GTEST_SKIP() << "exrheader is not installed (Debian package openexr)";
  EXPECT_NE(r.out.find("capDate (type string): \"1971:01:01 00:00:00\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("utcOffset (type float): 0"), std::string::npos) << r.out;
}

// ---- e. the shadow catcher -----------------------------------------------------------

TEST_F(exr_catcher, ShadowGoesToAlphaOverPremultipliedBlack) {
  // A camera pulled back so the bottom corners see ground a few metres from
  // the skeleton (the auto-framed view's bottom row is close enough to its
  // feet that the skeleton blocks some sky there: ~2% alpha, physically right).
  const std::vector<std::string> cam = {"--width", "160", "--height", "120", "--camera-pos", "0,1.5,7",
                                        "--look-at", "0,-0.6,0", "--fov", "50"};
  const Exr e = render("catcher.exr", concat(cam, {"--spp", "16", "--ground", "catcher", "--exr-float"}));
  ASSERT_TRUE(e.ok);
  {
    // The same view with the ground visible: the bottom corners are ground.
    const Exr v = render("visible.exr", concat(cam, {"--spp", "1", "--aov", "jointId"}));
    ASSERT_TRUE(v.ok);
    EXPECT_EQ(v.at(0, v.height - 1, "jointId.X"), -2.0f);
    EXPECT_EQ(v.at(v.width - 1, v.height - 1, "jointId.X"), -2.0f);
  }
  // Catcher-only pixels: no skeleton sample in them (coverage 0 in every rank).
  auto skeleton_coverage = [&](int x, int y) {
    float sum = 0;
    for (int k = 0; k < 3; ++k) {
      const std::string p = "CryptoJoint0" + std::to_string(k) + ".";
      sum += e.at(x, y, p + "G") + e.at(x, y, p + "A");
    }
    return sum;
  };
  float max_alpha = 0, max_shadow = 0;
  int catcher_only = 0;
  for (int y = 0; y < e.height; ++y)
    for (int x = 0; x < e.width; ++x) {
      if (skeleton_coverage(x, y) != 0.0f) continue;
      ++catcher_only;
      EXPECT_EQ(e.at(x, y, "R"), 0.0f) << x << "," << y;
      EXPECT_EQ(e.at(x, y, "G"), 0.0f) << x << "," << y;
      EXPECT_EQ(e.at(x, y, "B"), 0.0f) << x << "," << y;
      EXPECT_EQ(e.at(x, y, "jointId.X"), -1.0f) << "the catcher is not an object";
      const float a = e.at(x, y, "A");
      if (a > max_alpha) {
        max_alpha = a;
        max_shadow = e.at(x, y, "shadow.Y");
      }
    }
  EXPECT_GT(catcher_only, e.width * e.height / 2);
  EXPECT_GT(max_alpha, 0.2f) << "no shadow on the catcher";
  EXPECT_GT(max_shadow, 0.2f) << "shadow.Y where alpha is darkest";
  // Lit ground far from the skeleton: the bottom corners.
  for (int x : {0, e.width - 1}) {
    EXPECT_EQ(skeleton_coverage(x, e.height - 1), 0.0f);
    EXPECT_LT(e.at(x, e.height - 1, "A"), 0.02f) << "corner " << x;
    EXPECT_LT(e.at(x, e.height - 1, "shadow.Y"), 0.02f) << "corner " << x;
  }
  // The skeleton itself stays opaque.
  int opaque = 0;
  for (int y = 0; y < e.height; ++y)
    for (int x = 0; x < e.width; ++x) opaque += skeleton_coverage(x, y) > 0.999f && e.at(x, y, "A") > 0.999f;
  EXPECT_GT(opaque, 50);
}

// ---- f. lossy compression and the data layers ------------------------------------------

TEST_F(exr_compression, LossyWithAovsExitsTwoAndWritesNothing) {
  for (const char* c : {"dwaa", "dwab", "b44", "pxr24"}) {
    const RunResult r = run(concat({"render", kTestSkel, "-q", "-o", dir_.file("lossy.exr"), "--exr-compression", c},
                                   kSmall));
    EXPECT_EQ(r.exit_code, 2) << c;
    EXPECT_NE(r.err.find("lossy"), std::string::npos) << r.err;
  }
  EXPECT_TRUE(dir_.entries().empty());
}

TEST_F(exr_compression, LossyWithoutAovsIsWritten) {
  const Exr e = render("dwaa.exr", concat(kSmall, {"--exr-compression", "dwaa", "--aov", "none"}));
  ASSERT_TRUE(e.ok);
  EXPECT_EQ(e.spec.nchannels, 4);
  EXPECT_EQ(e.string_attr("compression").rfind("dwaa", 0), 0u) << e.string_attr("compression");
}

TEST_F(exr_compression, LosslessOnesKeepTheLayers) {
  for (const char* c : {"none", "piz", "zips"}) {
    const Exr e = render(std::string(c) + ".exr", concat(kSmall, {"--exr-compression", c}));
    ASSERT_TRUE(e.ok) << c;
    EXPECT_EQ(size_t(e.spec.nchannels), expected_channels().size()) << c;
  }
  const RunResult bad = run(concat({"render", kTestSkel, "-q", "-o", dir_.file("x.exr"), "--exr-compression", "lzw"},
                                   kSmall));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir_.file("x.exr")));
}

// ---- g. PNG bit depth -----------------------------------------------------------------

OIIO::TypeDesc png_format(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) return OIIO::TypeDesc::UNKNOWN;
  const OIIO::TypeDesc f = in->spec().format;
  in->close();
  return f;
}

TEST_F(png_bits, SixteenOnRequestEightByDefault) {
  const std::string p8 = dir_.file("p8.png"), p16 = dir_.file("p16.png");
  ASSERT_EQ(run(concat({"render", kTestSkel, "-q", "-o", p8}, kSmall)).exit_code, 0);
  ASSERT_EQ(run(concat({"render", kTestSkel, "-q", "-o", p16, "--png-bits", "16"}, kSmall)).exit_code, 0);
  EXPECT_EQ(png_format(p8), OIIO::TypeDesc::UINT8);
  EXPECT_EQ(png_format(p16), OIIO::TypeDesc::UINT16);
  // The same picture, to 8-bit precision plus the dither.
  const test_support::Image a = test_support::read_image(p8), b = test_support::read_image(p16);
  ASSERT_TRUE(a.ok && b.ok);
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  for (size_t i = 0; i < a.pixels.size(); ++i) ASSERT_NEAR(a.pixels[i], b.pixels[i], 2.5f / 255) << i;
  const RunResult bad = run(concat({"render", kTestSkel, "-q", "-o", dir_.file("p12.png"), "--png-bits", "12"}, kSmall));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir_.file("p12.png")));
}

}  // namespace
