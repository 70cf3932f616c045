// End-to-end tests of the skelray program: it is run as a separate process on
// files written to a fresh temporary folder, and its images are read back.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <OpenImageIO/imageio.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/test_support.h"

namespace {

namespace fs = std::filesystem;

const std::string kData = SKELRAY_DATA_DIR;
const std::string kTestSkel = kData + "/test.skel";

// ---- helpers: folders, files, running the program --------------------------

// This program's temporary folders.
struct TempDir : test_support::TempDir {
  TempDir() : test_support::TempDir("skelray_cli_test_") {}
};

using test_support::file_bytes;
using test_support::write_bytes;

using test_support::quote;
using test_support::run_skelray;
using test_support::RunResult;

using test_support::Image;
using test_support::read_image;

// The bounding box of the pixels with alpha >= 0.5 (inclusive indices).
struct PixelBox {
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  int count = 0;
  bool empty() const { return count == 0; }
};

PixelBox alpha_box(const Image& img, float threshold = 0.5f) {
  PixelBox b;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      if (img.at(x, y, 3) < threshold) continue;
      b.x0 = std::min(b.x0, x);
      b.x1 = std::max(b.x1, x);
      b.y0 = std::min(b.y0, y);
      b.y1 = std::max(b.y1, y);
      ++b.count;
    }
  }
  return b;
}

int count_alpha_above(const Image& img, float threshold) {
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) n += img.at(x, y, 3) > threshold;
  return n;
}

using test_support::str;
using test_support::vec_arg;

// ---- independent geometry: FK of test.skel and a pinhole projection ---------

// Column-vector matrices, written out here (glm stores columns: m[col][row]).
glm::dmat4 translate(double x, double y, double z) {
  glm::dmat4 m(1.0);
  m[3] = glm::dvec4(x, y, z, 1);
  return m;
}
glm::dmat4 rot_x(double a) {
  glm::dmat4 m(1.0);
  m[1] = glm::dvec4(0, std::cos(a), std::sin(a), 0);
  m[2] = glm::dvec4(0, -std::sin(a), std::cos(a), 0);
  return m;
}
glm::dmat4 rot_y(double a) {
  glm::dmat4 m(1.0);
  m[0] = glm::dvec4(std::cos(a), 0, -std::sin(a), 0);
  m[2] = glm::dvec4(std::sin(a), 0, std::cos(a), 0);
  return m;
}

struct Box {
  glm::dmat4 world;
  glm::dvec3 lo, hi;
};

// The posed boxes of test.skel, from its text: the root turned 0.1 about y,
// the right knee clamped to x = -2 (its y and z rotations are locked at 0).
std::vector<Box> test_skel_boxes() {
  const glm::dmat4 root = rot_y(0.1);
  const glm::dmat4 head = root * translate(0, 0.3, 0);
  const glm::dmat4 hip_l = root * translate(-0.1, -0.3, 0);
  const glm::dmat4 knee_l = hip_l * translate(0, -0.3, 0);
  const glm::dmat4 hip_r = root * translate(0.1, -0.3, 0);
  const glm::dmat4 knee_r = hip_r * translate(0, -0.3, 0) * rot_x(-2.0);
  const glm::dvec3 leg_lo(-0.05, -0.3, -0.05), leg_hi(0.05, 0, 0.05);
  return {{root, {-0.2, -0.3, -0.15}, {0.2, 0.3, 0.15}},
          {head, {-0.1, 0, -0.1}, {0.1, 0.2, 0.1}},
          {hip_l, leg_lo, leg_hi},
          {knee_l, leg_lo, leg_hi},
          {hip_r, leg_lo, leg_hi},
          {knee_r, leg_lo, leg_hi}};
}

// Corner k has x from hi if bit 0 is set, y if bit 1, z if bit 2.
std::vector<glm::dvec3> corners(const Box& b) {
  std::vector<glm::dvec3> out;
  for (int k = 0; k < 8; ++k) {
    const glm::dvec4 p((k & 1) ? b.hi.x : b.lo.x, (k & 2) ? b.hi.y : b.lo.y, (k & 4) ? b.hi.z : b.lo.z, 1);
    out.push_back(glm::dvec3(b.world * p));
  }
  return out;
}

struct Pinhole {
  glm::dvec3 position, look_at, up;
  double fov_deg;
  int width, height;
};

// Continuous pixel coordinates of `p` (0,0 the top-left corner of the image).
glm::dvec2 project(const Pinhole& c, const glm::dvec3& p) {
  const glm::dvec3 fwd = glm::normalize(c.look_at - c.position);
  const glm::dvec3 right = glm::normalize(glm::cross(fwd, c.up));
  const glm::dvec3 up = glm::cross(right, fwd);
  const glm::dvec3 d = p - c.position;
  const double depth = glm::dot(d, fwd);
  const double sx = glm::dot(d, right) / depth, sy = glm::dot(d, up) / depth;
  const double t = std::tan(c.fov_deg * M_PI / 360.0), aspect = double(c.width) / c.height;
  return {(0.5 + 0.5 * sx / (t * aspect)) * c.width, (0.5 - 0.5 * sy / t) * c.height};
}

struct ContinuousBox {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
};

ContinuousBox projected_box(const Pinhole& c, const std::vector<glm::dvec3>& points) {
  ContinuousBox b;
  for (const glm::dvec3& p : points) {
    const glm::dvec2 q = project(c, p);
    b.x0 = std::min(b.x0, q.x);
    b.x1 = std::max(b.x1, q.x);
    b.y0 = std::min(b.y0, q.y);
    b.y1 = std::max(b.y1, q.y);
  }
  return b;
}

std::vector<std::string> camera_args(const Pinhole& c) {
  return {"--camera-pos", vec_arg(c.position), "--look-at", vec_arg(c.look_at), "--up", vec_arg(c.up),
          "--fov", str(c.fov_deg), "--width", std::to_string(c.width), "--height", std::to_string(c.height)};
}

// A pixel is covered (alpha >= 0.5) when its centre, at index + 0.5, lies
// inside the silhouette, so the first covered index is about x0 and one past
// the last about x1; allow one pixel for the filter and the sampling noise.
void expect_box_matches(const PixelBox& got, const ContinuousBox& want) {
  ASSERT_FALSE(got.empty());
  EXPECT_NEAR(got.x0, want.x0, 1.0);
  EXPECT_NEAR(got.x1 + 1, want.x1, 1.0);
  EXPECT_NEAR(got.y0, want.y0, 1.0);
  EXPECT_NEAR(got.y1 + 1, want.y1, 1.0);
}

std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// ---- a tiny JSON reader (enough to check `skelray info --json`) -------------

struct Json {
  enum Kind { kNull, kBool, kNumber, kString, kArray, kObject } kind = kNull;
  double number = 0;
  std::string text;
  std::vector<Json> items;
  std::vector<std::pair<std::string, Json>> members;

  const Json* get(const std::string& key) const {
    for (const auto& [k, v] : members)
      if (k == key) return &v;
    return nullptr;
  }
};

class JsonReader {
 public:
  explicit JsonReader(const std::string& s) : s_(s) {}

  // The whole text as one value, or nothing if it is not valid JSON.
  bool parse(Json& out) {
    if (!value(out)) return false;
    skip_space();
    return i_ == s_.size();
  }

 private:
  void skip_space() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\t' || s_[i_] == '\r')) ++i_;
  }
  bool literal(const char* word) {
    const size_t n = std::char_traits<char>::length(word);
    if (s_.compare(i_, n, word) != 0) return false;
    i_ += n;
    return true;
  }
  bool string(std::string& out) {
    if (s_[i_] != '"') return false;
    ++i_;
    while (i_ < s_.size() && s_[i_] != '"') {
      if (static_cast<unsigned char>(s_[i_]) < 0x20) return false;
      if (s_[i_] == '\\') {
        ++i_;
        if (i_ >= s_.size()) return false;
        const char e = s_[i_];
        if (e == 'u') {
          if (i_ + 4 >= s_.size()) return false;
          out += '?';
          i_ += 5;
          continue;
        }
        if (std::string("\"\\/bfnrt").find(e) == std::string::npos) return false;
        out += e;
        ++i_;
        continue;
      }
      out += s_[i_++];
    }
    if (i_ >= s_.size()) return false;
    ++i_;
    return true;
  }
  bool value(Json& out) {
    skip_space();
    if (i_ >= s_.size()) return false;
    const char c = s_[i_];
    if (c == '{') {
      out.kind = Json::kObject;
      ++i_;
      skip_space();
      if (s_[i_] == '}') return ++i_, true;
      while (true) {
        skip_space();
        std::string key;
        if (!string(key)) return false;
        skip_space();
        if (s_[i_] != ':') return false;
        ++i_;
        Json v;
        if (!value(v)) return false;
        out.members.emplace_back(std::move(key), std::move(v));
        skip_space();
        if (s_[i_] == ',') { ++i_; continue; }
        if (s_[i_] == '}') return ++i_, true;
        return false;
      }
    }
    if (c == '[') {
      out.kind = Json::kArray;
      ++i_;
      skip_space();
      if (s_[i_] == ']') return ++i_, true;
      while (true) {
        Json v;
        if (!value(v)) return false;
        out.items.push_back(std::move(v));
        skip_space();
        if (s_[i_] == ',') { ++i_; continue; }
        if (s_[i_] == ']') return ++i_, true;
        return false;
      }
    }
    if (c == '"') {
      out.kind = Json::kString;
      return string(out.text);
    }
    if (literal("true") || literal("false")) return out.kind = Json::kBool, true;
    if (literal("null")) return out.kind = Json::kNull, true;
    // A number: JSON grammar -?(0|[1-9]d*)(.d+)?([eE][+-]?d+)?
    const size_t start = i_;
    if (s_[i_] == '-') ++i_;
    if (i_ >= s_.size() || !std::isdigit(static_cast<unsigned char>(s_[i_]))) return false;
    if (s_[i_] == '0') ++i_;
    else while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
    if (i_ < s_.size() && s_[i_] == '.') {
      ++i_;
      if (i_ >= s_.size() || !std::isdigit(static_cast<unsigned char>(s_[i_]))) return false;
      while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
    }
    if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
      ++i_;
      if (i_ < s_.size() && (s_[i_] == '+' || s_[i_] == '-')) ++i_;
      if (i_ >= s_.size() || !std::isdigit(static_cast<unsigned char>(s_[i_]))) return false;
      while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
    }
    out.kind = Json::kNumber;
    out.number = std::strtod(s_.substr(start, i_ - start).c_str(), nullptr);
    return true;
  }

  const std::string& s_;
  size_t i_ = 0;
};

std::vector<double> numbers(const Json* array) {
  std::vector<double> out;
  if (!array || array->kind != Json::kArray) return out;
  for (const Json& v : array->items) out.push_back(v.kind == Json::kNumber ? v.number : NAN);
  return out;
}

// ---- the fixture -------------------------------------------------------------

class Cli : public ::testing::Test {
 protected:
  RunResult run(const std::vector<std::string>& args) { return run_skelray(args, logs_); }
  TempDir dir_;   // inputs and outputs
  TempDir logs_;  // captured stdout/stderr, kept apart so dir_ shows only outputs
};

using cli_render = Cli;
using cli_determinism = Cli;
using cli_malformed = Cli;
using cli_info = Cli;
using cli_strict = Cli;
using cli_options = Cli;
using cli_deep = Cli;
using cli_flat = Cli;

const std::vector<std::string> kSmallQuiet = {"--width", "64", "--height", "48", "--spp", "1", "-q"};

// ---- a. the silhouette lands where the geometry says -------------------------

TEST_F(cli_render, AlphaMaskBoundsMatchProjectedBoxCorners) {
  const Pinhole cam{{0, -0.3, 4}, {0, -0.3, 0}, {0, 1, 0}, 30.0, 200, 150};
  const std::string out = dir_.file("mask.exr");
  const RunResult r = run(concat({"render", kTestSkel, "--transparent", "--no-ground", "--aov", "none", "--spp", "4", "-q", "-o", out},
                                 camera_args(cam)));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Image img = read_image(out);
  ASSERT_TRUE(img.ok);
  ASSERT_EQ(img.width, 200);
  ASSERT_EQ(img.height, 150);
  ASSERT_EQ(img.channels, 4);
  std::vector<glm::dvec3> points;
  for (const Box& b : test_skel_boxes())
    for (const glm::dvec3& p : corners(b)) points.push_back(p);
  const ContinuousBox want = projected_box(cam, points);
  // The whole skeleton is in view, not touching the border.
  ASSERT_GT(want.x0, 2);
  ASSERT_LT(want.x1, cam.width - 2);
  ASSERT_GT(want.y0, 2);
  ASSERT_LT(want.y1, cam.height - 2);
  expect_box_matches(alpha_box(img), want);
}

// The same from a raised three-quarter camera, where the bent right knee and
// the root's turn move the extremes: a wrong pose or clamp would show.
TEST_F(cli_render, AlphaMaskBoundsMatchFromAnObliqueCamera) {
  const Pinhole cam{{2.2, 1.0, 2.6}, {0, -0.25, 0}, {0, 1, 0}, 35.0, 160, 120};
  const std::string out = dir_.file("oblique.exr");
  const RunResult r = run(concat({"render", kTestSkel, "--transparent", "--no-ground", "--aov", "none", "--spp", "4", "-q", "-o", out},
                                 camera_args(cam)));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Image img = read_image(out);
  ASSERT_TRUE(img.ok);
  ASSERT_EQ(img.channels, 4);
  std::vector<glm::dvec3> points;
  for (const Box& b : test_skel_boxes())
    for (const glm::dvec3& p : corners(b)) points.push_back(p);
  const ContinuousBox want = projected_box(cam, points);
  ASSERT_GT(want.x0, 2);
  ASSERT_LT(want.x1, cam.width - 2);
  ASSERT_GT(want.y0, 2);
  ASSERT_LT(want.y1, cam.height - 2);
  expect_box_matches(alpha_box(img), want);
}

TEST_F(cli_render, EmptyPixelsArePremultipliedBlack) {
  const Pinhole cam{{0, -0.3, 4}, {0, -0.3, 0}, {0, 1, 0}, 30.0, 120, 90};
  const std::string out = dir_.file("premul.exr");
  const RunResult r = run(concat({"render", kTestSkel, "--transparent", "--no-ground", "--aov", "none", "--spp", "4", "-q", "-o", out},
                                 camera_args(cam)));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Image img = read_image(out);
  ASSERT_TRUE(img.ok);
  ASSERT_EQ(img.channels, 4);
  int empty = 0, lit = 0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const float a = img.at(x, y, 3);
      EXPECT_GE(a, 0.0f);
      EXPECT_LE(a, 1.0f);
      for (int ch = 0; ch < 3; ++ch) {
        const float c = img.at(x, y, ch);
        if (a == 0.0f) {
          EXPECT_EQ(c, 0.0f) << "pixel " << x << "," << y;
        }
        EXPECT_GE(c, 0.0f);
      }
      empty += a == 0.0f;
      lit += a == 1.0f && (img.at(x, y, 0) + img.at(x, y, 1) + img.at(x, y, 2)) > 0.0f;
    }
  }
  // Most of the frame is background; the covered part is lit.
  EXPECT_GT(empty, img.width * img.height / 2);
  EXPECT_GT(lit, 50);
}

// ---- b. determinism ----------------------------------------------------------

// The two renders of each pair run in different seconds on purpose: a file
// that embeds the time of writing (TIFF DateTime, PNG tIME) is then caught.
// PNG and TIFF must be byte-identical. The EXR header records the command
// line (which names the output file and --threads) and the render time, so
// its bytes legitimately differ; instead every channel of it (RGBA and every
// AOV layer, read as float) must agree exactly.
TEST_F(cli_determinism, ThreadCountDoesNotChangeTheBytes) {
  const std::vector<std::string> common = {"render", kTestSkel, "--width", "96", "--height", "72",
                                           "--spp", "4", "--seed", "7", "-q"};
  const std::vector<std::string> exts = {".png", ".exr", ".tif"};
  for (const std::string& ext : exts) ASSERT_EQ(run(concat(common, {"--threads", "1", "-o", dir_.file("t1" + ext)})).exit_code, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  for (const std::string& ext : exts) ASSERT_EQ(run(concat(common, {"--threads", "2", "-o", dir_.file("t2" + ext)})).exit_code, 0);
  for (const std::string& ext : exts) {
    const std::string one = file_bytes(dir_.file("t1" + ext));
    ASSERT_FALSE(one.empty());
    if (ext != ".exr") {
      EXPECT_TRUE(one == file_bytes(dir_.file("t2" + ext))) << ext << ": --threads 1 and --threads 2 wrote different bytes";
    }
    // The pixels themselves agree exactly whatever the bytes: every channel.
    const Image i1 = read_image(dir_.file("t1" + ext)), i2 = read_image(dir_.file("t2" + ext));
    ASSERT_TRUE(i1.ok && i2.ok) << ext;
    ASSERT_EQ(i1.channels, i2.channels) << ext;
    if (ext == ".exr") {
      EXPECT_GT(i1.channels, 4) << "the default EXR carries the AOV layers";
    }
    EXPECT_TRUE(i1.pixels == i2.pixels) << ext << ": pixels differ";
  }
}

TEST_F(cli_determinism, AnotherSeedGivesOtherBytes) {
  const std::vector<std::string> common = {"render", kTestSkel, "--width", "96", "--height", "72", "--spp", "4", "-q"};
  for (const char* ext : {".png", ".exr"}) {
    const std::string a = dir_.file(std::string("s7") + ext), c = dir_.file(std::string("s8") + ext);
    ASSERT_EQ(run(concat(common, {"--seed", "7", "-o", a})).exit_code, 0);
    ASSERT_EQ(run(concat(common, {"--seed", "8", "-o", c})).exit_code, 0);
    EXPECT_FALSE(file_bytes(a) == file_bytes(c)) << ext << ": seeds 7 and 8 gave the same image";
    const Image ia = read_image(a), ic = read_image(c);
    ASSERT_TRUE(ia.ok && ic.ok);
    EXPECT_FALSE(ia.pixels == ic.pixels) << ext << ": seeds 7 and 8 gave the same pixels";
  }
}

// ---- c. malformed input: exit 2, no output, located message ------------------

struct BadFile {
  const char* name;
  std::string text;
  int line, column;  // where the error is; 0 when no location applies
};

std::vector<BadFile> bad_files() {
  static const char kNul[] = "balljoint root {\n  off\0set 0 0 0\n}\n";
  return {
      // End of file inside the joint: reported where the file ends.
      {"missing_brace", "balljoint root {\n  offset 0 0 0\n", 3, 1},
      {"missing_brace_no_newline", "balljoint root {\n  balljoint child {\n  }", 3, 4},
      {"extra_brace", "balljoint root {\n}\n}\n", 3, 1},
      // "  offset 1 2 }": the '}' stands where the third number belongs.
      {"too_few_numbers", "balljoint root {\n  offset 1 2 }\n", 2, 14},
      {"too_few_numbers_at_eof", "balljoint root {\n  boxmin 1", 2, 11},
      // A tab counts as one column: "\tboxmin -0.1 abc 0.1".
      {"word_for_number", "balljoint root {\n\tboxmin -0.1 abc 0.1\n}\n", 2, 14},
      // Columns count code points: "é" is one column, two bytes.
      {"word_after_utf8_name", "balljoint h\xC3\xA9" "ad { offset x 0 0 }\n", 1, 25},
      {"nan", "balljoint root {\n  pose 0 nan 0\n}\n", 2, 10},
      {"inf", "balljoint root {\n  offset inf 0 0\n}\n", 2, 10},
      {"minus_inf", "balljoint root {\n  rotxlimit -inf 0\n}\n", 2, 13},
      {"overflow", "balljoint root {\n  boxmax 1 1e400 1\n}\n", 2, 12},
      {"hex_number", "balljoint root {\n  offset 0x10 0 0\n}\n", 2, 10},
      // Empty: about the file as a whole, no line or column (0, 0).
      {"no_joint_empty_file", "", 0, 0},
      {"no_joint_blank_lines", "\n\n   \n", 0, 0},
      {"no_joint_only_unknown_words", "preRotation 1 0 0\n", 2, 1},
      {"control_byte", "balljoint root {\n  offset 0 \x01\x02 0\n}\n", 2, 12},
      {"nul_byte", std::string(kNul, sizeof kNul - 1), 2, 6},
      {"invalid_utf8", "balljoint r\xFF" "oot {\n}\n", 1, 12},
      {"crlf_lines", "balljoint root {\r\n  offset 1 2 }\r\n", 2, 14},
      {"cr_lines", "balljoint root {\r  offset 0 zz 0\r}\r", 2, 12},
  };
}

// The located message "FILE:LINE:COL: error:" ("FILE: error:" at line 0,
// a message about the whole file).
std::string location(const std::string& path, int line, int column) {
  if (line == 0) return path + ": error:";
  return path + ":" + std::to_string(line) + ":" + std::to_string(column) + ": error:";
}

TEST_F(cli_malformed, EachCaseExitsTwoWritesNothingAndPointsAtTheProblem) {
  for (const BadFile& bad : bad_files()) {
    SCOPED_TRACE(bad.name);
    const std::string input = dir_.file(std::string(bad.name) + ".skel");
    write_bytes(input, bad.text);
    const std::string out = dir_.file(std::string(bad.name) + ".png");
    const RunResult r = run(concat({"render", input, "-o", out}, kSmallQuiet));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_NE(r.err.find(location(input, bad.line, bad.column)), std::string::npos)
        << "expected " << location(input, bad.line, bad.column) << " in: " << r.err;
    // info shares the loader; check it reports the same place on a few cases
    // (every run of the program costs about half a second of start-up here).
    const std::string name = bad.name;
    if (name == "missing_brace" || name == "word_for_number" || name == "nan" || name == "control_byte") {
      const RunResult info = run({"info", input});
      EXPECT_EQ(info.exit_code, 2);
      EXPECT_NE(info.err.find(location(input, bad.line, bad.column)), std::string::npos) << info.err;
    }
  }
  // Only the inputs are there: no image and no temporary file.
  for (const std::string& name : dir_.entries()) EXPECT_EQ(fs::path(name).extension(), ".skel") << name;
}

TEST_F(cli_malformed, ExistingOutputIsLeftByteForByteUntouched) {
  const char kSentinel[] = "not an image\0\x01\xFF keep me";
  const std::string sentinel(kSentinel, sizeof kSentinel - 1);
  int i = 0;
  for (const BadFile& bad : bad_files()) {
    SCOPED_TRACE(bad.name);
    const std::string input = dir_.file(std::string(bad.name) + ".skel");
    write_bytes(input, bad.text);
    const char* ext = (i++ % 2) ? ".png" : ".exr";
    const std::string out = dir_.file(std::string("existing_") + bad.name + ext);
    write_bytes(out, sentinel);
    const RunResult r = run(concat({"render", input, "--transparent", "-o", out}, kSmallQuiet));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_TRUE(file_bytes(out) == sentinel) << ext;
  }
  EXPECT_EQ(dir_.entries().size(), 2 * bad_files().size());  // inputs and sentinels only
}

// dragon.skel ends lines with CR CR LF. Read as CR then CRLF that is two line
// breaks, the way editors number such a file (and the skel layer's own tests
// say so), so the error below is on line 3; bare CR is one break.
TEST_F(cli_malformed, CrCrLfLineNumbersMatchAnEditor) {
  const std::string input = dir_.file("crcrlf.skel");
  write_bytes(input, "balljoint root {\r\r\n  offset 0 zz 0\r\r\n}\r\r\n");
  const std::string out = dir_.file("crcrlf.png");
  const RunResult r = run(concat({"render", input, "-o", out}, kSmallQuiet));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_NE(r.err.find(location(input, 3, 12)), std::string::npos) << r.err;
}

TEST_F(cli_malformed, NonexistentInputFileExitsTwo) {
  const std::string input = dir_.file("does_not_exist.skel");
  const std::string out = dir_.file("out.png"), kept = dir_.file("kept.png");
  write_bytes(kept, "keep");
  const RunResult r = run(concat({"render", input, "-o", out}, kSmallQuiet));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(input), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(run(concat({"render", input, "-o", kept}, kSmallQuiet)).exit_code, 2);
  EXPECT_EQ(file_bytes(kept), "keep");
  EXPECT_EQ(run({"info", input, "--json"}).exit_code, 2);
}

TEST_F(cli_malformed, InputThatIsAFolderExitsTwo) {
  const std::string out = dir_.file("out.png");
  fs::create_directories(dir_.path() / "folder.skel");
  const RunResult r = run(concat({"render", dir_.file("folder.skel"), "-o", out}, kSmallQuiet));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(cli_malformed, UnknownOutputExtensionExitsTwo) {
  for (const char* name : {"out.bmp", "out.png.txt"}) {
    const std::string out = dir_.file(name);
    const RunResult r = run(concat({"render", kTestSkel, "-o", out}, kSmallQuiet));
    EXPECT_EQ(r.exit_code, 2) << name;
    EXPECT_FALSE(fs::exists(out)) << name;
  }
  const std::string kept = dir_.file("kept.bmp");
  write_bytes(kept, "BM old bytes");
  EXPECT_EQ(run(concat({"render", kTestSkel, "-o", kept}, kSmallQuiet)).exit_code, 2);
  EXPECT_EQ(file_bytes(kept), "BM old bytes");
  EXPECT_EQ(dir_.entries(), std::set<std::string>{"kept.bmp"});
}

TEST_F(cli_malformed, OutputThatIsAFolderExitsTwoAndKeepsIt) {
  const fs::path folder = dir_.path() / "taken.png";
  fs::create_directories(folder / "child");
  const RunResult r = run(concat({"render", kTestSkel, "-o", folder.string()}, kSmallQuiet));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(fs::is_directory(folder / "child"));
  EXPECT_EQ(dir_.entries(), std::set<std::string>{"taken.png"});
}

// ---- d. info ----------------------------------------------------------------

TEST_F(cli_info, TextNamesEveryJointAndMarksTheClampedKnee) {
  const RunResult r = run({"info", kTestSkel});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("6 joints"), std::string::npos) << r.out;
  std::vector<std::string> lines;
  for (size_t start = 0; start < r.out.size();) {
    const size_t end = r.out.find('\n', start);
    lines.push_back(r.out.substr(start, end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  for (const char* name : {"root", "head", "hip_l", "knee_l", "hip_r", "knee_r"}) {
    const std::string word = std::string(" ") + name + " ";
    const auto line = std::find_if(lines.begin(), lines.end(),
                                   [&](const std::string& l) { return l.find(word) != std::string::npos; });
    ASSERT_NE(line, lines.end()) << name << " missing from:\n" << r.out;
    const bool clamped = line->find("clamp") != std::string::npos;
    EXPECT_EQ(clamped, std::string(name) == "knee_r") << *line;
    if (std::string(name) == "knee_r") {
      EXPECT_NE(line->find("-2"), std::string::npos) << *line;       // the value in use
      EXPECT_NE(line->find("-3, 1, 2"), std::string::npos) << *line;  // the value written
    }
  }
}

TEST_F(cli_info, JsonHasTheTreeMatricesAndCorners) {
  const RunResult r = run({"info", kTestSkel, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  Json doc;
  ASSERT_TRUE(JsonReader(r.out).parse(doc)) << "not valid JSON:\n" << r.out;
  ASSERT_EQ(doc.kind, Json::kObject);
  const Json* joints = doc.get("joints");
  ASSERT_TRUE(joints && joints->kind == Json::kArray);
  ASSERT_EQ(joints->items.size(), 6u);

  const std::vector<Box> boxes = test_skel_boxes();
  const char* names[] = {"root", "head", "hip_l", "knee_l", "hip_r", "knee_r"};
  const int parents[] = {-1, 0, 0, 2, 0, 4};
  glm::dvec3 lo(1e300), hi(-1e300);
  for (size_t i = 0; i < 6; ++i) {
    SCOPED_TRACE(names[i]);
    const Json& j = joints->items[i];
    ASSERT_EQ(j.kind, Json::kObject);
    ASSERT_TRUE(j.get("name"));
    EXPECT_EQ(j.get("name")->text, names[i]);
    ASSERT_TRUE(j.get("parent") && j.get("parent")->kind == Json::kNumber);
    EXPECT_EQ(j.get("parent")->number, parents[i]);
    const std::vector<double> local = numbers(j.get("local")), world = numbers(j.get("world"));
    ASSERT_EQ(local.size(), 16u);
    ASSERT_EQ(world.size(), 16u);
    // Row-major: element 4r + c is row r, column c.
    for (int r4 = 0; r4 < 4; ++r4)
      for (int c = 0; c < 4; ++c) EXPECT_NEAR(world[4 * r4 + c], boxes[i].world[c][r4], 1e-12) << r4 << "," << c;
    for (int c = 0; c < 4; ++c) {
      EXPECT_EQ(local[12 + c], c == 3 ? 1.0 : 0.0);
      EXPECT_EQ(world[12 + c], c == 3 ? 1.0 : 0.0);
    }
    const Json* cs = j.get("corners");
    ASSERT_TRUE(cs && cs->kind == Json::kArray);
    ASSERT_EQ(cs->items.size(), 8u);
    const std::vector<glm::dvec3> want = corners(boxes[i]);
    for (int k = 0; k < 8; ++k) {
      const std::vector<double> p = numbers(&cs->items[k]);
      ASSERT_EQ(p.size(), 3u);
      for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(p[a], want[k][a], 1e-9) << "corner " << k;
        lo[a] = std::min(lo[a], p[a]);
        hi[a] = std::max(hi[a], p[a]);
      }
    }
  }
  // The local matrix of the root is Ry(0.1) alone; of head T(0, 0.3, 0).
  const std::vector<double> root_local = numbers(joints->items[0].get("local"));
  EXPECT_NEAR(root_local[0], std::cos(0.1), 1e-12);
  EXPECT_NEAR(root_local[2], std::sin(0.1), 1e-12);
  EXPECT_NEAR(root_local[8], -std::sin(0.1), 1e-12);
  const std::vector<double> head_local = numbers(joints->items[1].get("local"));
  EXPECT_NEAR(head_local[7], 0.3, 1e-12);

  // hip_l's pivot: Ry(0.1) · (-0.1, -0.3, 0).
  const std::vector<double> hip_l = numbers(joints->items[2].get("world"));
  EXPECT_NEAR(hip_l[3], -0.1 * std::cos(0.1), 1e-9);
  EXPECT_NEAR(hip_l[7], -0.3, 1e-9);
  EXPECT_NEAR(hip_l[11], 0.1 * std::sin(0.1), 1e-9);

  // The clamped pose of knee_r.
  const std::vector<double> pose = numbers(joints->items[5].get("pose"));
  ASSERT_EQ(pose.size(), 3u);
  EXPECT_EQ(pose[0], -2.0);
  EXPECT_EQ(pose[1], 0.0);
  EXPECT_EQ(pose[2], 0.0);

  const Json* bounds = doc.get("bounds");
  ASSERT_TRUE(bounds && bounds->kind == Json::kObject);
  const std::vector<double> bmin = numbers(bounds->get("min")), bmax = numbers(bounds->get("max"));
  ASSERT_EQ(bmin.size(), 3u);
  ASSERT_EQ(bmax.size(), 3u);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(bmin[a], lo[a], 1e-9);
    EXPECT_NEAR(bmax[a], hi[a], 1e-9);
  }
  // Head top at 0.5, left shin bottom at -0.9.
  EXPECT_NEAR(bmax[1], 0.5, 1e-9);
  EXPECT_NEAR(bmin[1], -0.9, 1e-9);
}

TEST_F(cli_info, JsonEscapesOddNames) {
  const std::string input = dir_.file("names.skel");
  write_bytes(input, "balljoint a\"b\\c { }\nballjoint { }\n");
  const RunResult r = run({"info", input, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  Json doc;
  ASSERT_TRUE(JsonReader(r.out).parse(doc)) << r.out;
  const Json* joints = doc.get("joints");
  ASSERT_TRUE(joints);
  ASSERT_EQ(joints->items.size(), 2u);
  EXPECT_EQ(joints->items[0].get("name")->text, "a\"b\\c");
  EXPECT_FALSE(joints->items[1].get("name")->text.empty());  // a generated name
  EXPECT_EQ(joints->items[1].get("parent")->number, -1);
}

// ---- e. strict mode ----------------------------------------------------------

TEST_F(cli_strict, WarningIsLocatedAndOnlyStrictFails) {
  const std::string input = dir_.file("warn.skel");
  // "    preRotation ..." on line 3: the unknown keyword starts at column 5.
  write_bytes(input, "balljoint root {\n  offset 0 0 0\n    preRotation 1 0 0 0 1 0 0 0 1\n}\n");
  const std::string loose = dir_.file("loose.png"), strict = dir_.file("strict.png");
  const RunResult ok = run(concat({"render", input, "-o", loose}, kSmallQuiet));
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_TRUE(fs::exists(loose));
  EXPECT_NE(ok.err.find(input + ":3:5: warning:"), std::string::npos) << ok.err;

  const RunResult bad = run(concat({"render", input, "--strict", "-o", strict}, kSmallQuiet));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_FALSE(fs::exists(strict));
  EXPECT_NE(bad.err.find(input + ":3:5: error:"), std::string::npos) << bad.err;

  const RunResult info = run({"info", input});
  EXPECT_EQ(info.exit_code, 0);
  EXPECT_NE(info.err.find(input + ":3:5: warning:"), std::string::npos) << info.err;
  EXPECT_EQ(run({"info", input, "--strict"}).exit_code, 2);
  EXPECT_EQ(run({"info", input, "--strict", "--json"}).exit_code, 2);
}

TEST_F(cli_strict, RepeatedKeywordAndSwappedBoxAreWarnings) {
  const std::string input = dir_.file("warn2.skel");
  write_bytes(input,
              "balljoint root {\n  offset 0 0 0\n  offset 0 0 0\n  boxmin 0.1 0.1 0.1\n  boxmax -0.1 -0.1 -0.1\n}\n");
  const RunResult ok = run({"info", input});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(ok.err.find(input + ":3:3: warning:"), std::string::npos) << ok.err;
  EXPECT_EQ(run({"info", input, "--strict"}).exit_code, 2);
  const std::string out = dir_.file("x.png");
  EXPECT_EQ(run(concat({"render", input, "--strict", "-o", out}, kSmallQuiet)).exit_code, 2);
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(cli_strict, CleanFilePassesStrict) {
  const std::string out = dir_.file("clean.png");
  const RunResult r = run(concat({"render", kTestSkel, "--strict", "-o", out}, kSmallQuiet));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out));
  EXPECT_EQ(r.err, "");  // -q and no warnings: nothing to say
}

// ---- f. output formats, sizes, views and options -----------------------------

TEST_F(cli_options, PngIsRgbWithoutTransparentAndRgbaWithIt) {
  const std::string rgb = dir_.file("rgb.png"), rgba = dir_.file("rgba.png");
  ASSERT_EQ(run(concat({"render", kTestSkel, "-o", rgb}, kSmallQuiet)).exit_code, 0);
  ASSERT_EQ(run(concat({"render", kTestSkel, "--transparent", "-o", rgba}, kSmallQuiet)).exit_code, 0);
  const Image a = read_image(rgb), b = read_image(rgba);
  ASSERT_TRUE(a.ok);
  ASSERT_TRUE(b.ok);
  EXPECT_EQ(a.channels, 3);
  EXPECT_EQ(a.format, OIIO::TypeDesc::UINT8);
  EXPECT_EQ(b.channels, 4);
  EXPECT_EQ(b.format, OIIO::TypeDesc::UINT8);
  EXPECT_EQ(a.width, 64);
  EXPECT_EQ(a.height, 48);
  // With alpha the background is transparent; without it the sky fills it.
  EXPECT_GT(count_alpha_above(b, 0.99f), 0);
  int clear = 0;
  for (int y = 0; y < b.height; ++y)
    for (int x = 0; x < b.width; ++x) clear += b.at(x, y, 3) == 0.0f;
  EXPECT_GT(clear, 0);
}

TEST_F(cli_options, DefaultSizeIs960By540) {
  const std::string out = dir_.file("default.png");
  const RunResult r = run({"render", kTestSkel, "--spp", "1", "-q", "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Image img = read_image(out);
  ASSERT_TRUE(img.ok);
  EXPECT_EQ(img.width, 960);
  EXPECT_EQ(img.height, 540);
  // Only --height given: the width stays at its default.
  const std::string tall = dir_.file("tall.png");
  ASSERT_EQ(run({"render", kTestSkel, "--spp", "1", "-q", "--height", "20", "-o", tall}).exit_code, 0);
  const Image t = read_image(tall);
  EXPECT_EQ(t.width, 960);
  EXPECT_EQ(t.height, 20);
}

TEST_F(cli_options, EveryViewShowsTheSkeletonInsideTheFrame) {
  std::vector<std::vector<float>> images;
  for (const char* view : {"front", "back", "left", "right", "top", "three-quarter"}) {
    SCOPED_TRACE(view);
    const std::string out = dir_.file(std::string(view) + ".png");
    const RunResult r = run({"render", kTestSkel, "--view", view, "--transparent", "--no-ground", "--width", "80",
                             "--height", "60", "--spp", "2", "-q", "-o", out});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Image img = read_image(out);
    ASSERT_TRUE(img.ok);
    ASSERT_EQ(img.channels, 4);
    const PixelBox b = alpha_box(img);
    ASSERT_FALSE(b.empty());
    EXPECT_GT(b.count, 40);
    // Auto-framing: the skeleton fills the frame in one direction at least,
    // and keeps off the border.
    EXPECT_TRUE(b.x1 - b.x0 + 1 >= 0.6 * img.width || b.y1 - b.y0 + 1 >= 0.6 * img.height)
        << b.x0 << ".." << b.x1 << " x " << b.y0 << ".." << b.y1;
    EXPECT_GE(b.x0, 1);
    EXPECT_GE(b.y0, 1);
    EXPECT_LE(b.x1, img.width - 2);
    EXPECT_LE(b.y1, img.height - 2);
    images.push_back(img.pixels);
  }
  // Six cameras, six different pictures.
  for (size_t i = 0; i < images.size(); ++i)
    for (size_t j = i + 1; j < images.size(); ++j) EXPECT_FALSE(images[i] == images[j]) << i << " vs " << j;
}

TEST_F(cli_options, UnknownViewExitsTwo) {
  const std::string out = dir_.file("sideways.png");
  const RunResult r = run(concat({"render", kTestSkel, "--view", "sideways", "-o", out}, kSmallQuiet));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("sideways"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(cli_options, BadNumericOptionsExitTwoAndWriteNothing) {
  const std::vector<std::vector<std::string>> bad = {
      {"--width", "0"},
      {"--spp", "0"},
      {"--threads", "-1"},
      {"--camera-pos", "1,2"},
      {"--look-at", "0,0,0"},                          // needs --camera-pos
      {"--camera-pos", "0,0,3", "--fov", "180"},
      {"--camera-pos", "0,5,0", "--look-at", "0,0,0"},  // up parallel to the view
      {"--colors", "rainbow"},
      {"--no-such-option"},
  };
  for (const auto& opts : bad) {
    std::string label;
    for (const auto& o : opts) label += o + " ";
    SCOPED_TRACE(label);
    const std::string out = dir_.file("bad.png");
    std::vector<std::string> args = concat({"render", kTestSkel, "-o", out, "-q", "--spp", "1"}, opts);
    const bool sized = std::find(opts.begin(), opts.end(), "--width") != opts.end() ||
                       std::find(opts.begin(), opts.end(), "--height") != opts.end();
    if (!sized) args = concat(args, {"--width", "32", "--height", "24"});
    const RunResult r = run(args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
  EXPECT_TRUE(dir_.entries().empty());
}

TEST_F(cli_options, MissingArgumentsExitTwo) {
  EXPECT_EQ(run({}).exit_code, 2);
  EXPECT_EQ(run({"render", kTestSkel}).exit_code, 2);  // no -o
  EXPECT_EQ(run({"paint", kTestSkel}).exit_code, 2);
  EXPECT_EQ(run({"--version"}).exit_code, 0);
}

TEST_F(cli_options, UnwritableOutputFolderFailsWithoutLeavingFiles) {
  const std::string out = dir_.file("no/such/folder/out.png");
  const RunResult r = run(concat({"render", kTestSkel, "-o", out}, kSmallQuiet));
  // Checked before rendering: exit 2 (bad input) since the output folder check
  // was added; 1 (a write failure) would also be acceptable.
  EXPECT_TRUE(r.exit_code == 2 || r.exit_code == 1) << r.exit_code << ": " << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(dir_.entries().empty());
}

TEST_F(cli_options, SuccessfulRenderReplacesAnExistingFile) {
  const std::string out = dir_.file("replace.png");
  write_bytes(out, "old");
  ASSERT_EQ(run(concat({"render", kTestSkel, "-o", out}, kSmallQuiet)).exit_code, 0);
  const Image img = read_image(out);
  ASSERT_TRUE(img.ok);
  EXPECT_EQ(img.width, 64);
  EXPECT_EQ(dir_.entries(), std::set<std::string>{"replace.png"});
}

TEST_F(cli_options, EveryOutputFormatIsWritten) {
  for (const char* ext : {".jpg", ".tiff", ".hdr", ".PNG"}) {
    const std::string out = dir_.file(std::string("fmt") + ext);
    const RunResult r = run(concat({"render", kTestSkel, "-o", out}, kSmallQuiet));
    EXPECT_EQ(r.exit_code, 0) << ext << ": " << r.err;
    const Image img = read_image(out);
    EXPECT_TRUE(img.ok) << ext;
    EXPECT_EQ(img.width, 64) << ext;
  }
}

// HDR images cannot hold alpha; a transparent render to .hdr should still be
// written (as RGB, like JPEG), not fail.
TEST_F(cli_options, TransparentHdrIsWritten) {
  const std::string out = dir_.file("alpha.hdr");
  const RunResult r = run(concat({"render", kTestSkel, "--transparent", "-o", out}, kSmallQuiet));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const Image img = read_image(out);
  EXPECT_TRUE(img.ok);
  EXPECT_EQ(img.channels, 3);
  EXPECT_EQ(dir_.entries(), std::set<std::string>{"alpha.hdr"});
}

TEST_F(cli_options, ColorOptionSetsTheAlbedo) {
  // Radiance is albedo times light, channel by channel: an albedo of (1, 0, 0)
  // leaves no green or blue anywhere (no ground, no sky in the background).
  const std::string red = dir_.file("red.exr");
  ASSERT_EQ(run(concat({"render", kTestSkel, "--transparent", "--no-ground", "--color", "1,0,0", "-o", red},
                       kSmallQuiet))
                .exit_code,
            0);
  const Image img = read_image(red);
  ASSERT_TRUE(img.ok);
  double r = 0, gb = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      r += img.at(x, y, 0);
      gb += img.at(x, y, 1) + img.at(x, y, 2);
    }
  EXPECT_GT(r, 0.0);
  EXPECT_EQ(gb, 0.0);  // Lambert: light times an albedo of zero
}

// ---- g. a very deep chain ------------------------------------------------------

std::string deep_chain(int depth) {
  std::string s;
  s.reserve(size_t(depth) * 80);
  for (int i = 0; i < depth; ++i)
    s += "balljoint j" + std::to_string(i) + " {\noffset 0 0.001 0\nboxmin -2 0 -2\nboxmax 2 0.001 2\n";
  for (int i = 0; i < depth; ++i) s += "}\n";
  return s;
}

TEST_F(cli_deep, HundredThousandDeepChainRendersAndInfoWorks) {
  const int depth = 100000;
  const std::string input = dir_.file("deep.skel");
  write_bytes(input, deep_chain(depth));

  const std::string out = dir_.file("deep.exr");
  const RunResult r = run({"render", input, "--transparent", "--no-ground", "--width", "64", "--height", "48",
                           "--spp", "4", "-q", "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Image img = read_image(out);
  ASSERT_TRUE(img.ok);
  // Slabs 0.001 high and 4 wide stacked into a column 100 units high:
  // auto-framed, it spans most of the image height.
  const PixelBox b = alpha_box(img, 0.01f);
  ASSERT_FALSE(b.empty());
  EXPECT_GE(b.y1 - b.y0 + 1, 40);

  // Joint j_k's pivot is at y = (k+1)·0.001, so the chain's boxes reach
  // 100000·0.001 + 0.001 = 100.001.
  const std::string json = dir_.file("deep.json");
  const int status = std::system((quote(SKELRAY_BINARY) + " info " + quote(input) + " --json > " + quote(json)).c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const std::string text = file_bytes(json);
  size_t joints = 0;
  for (size_t p = text.find("\"parent\": "); p != std::string::npos; p = text.find("\"parent\": ", p + 1)) ++joints;
  EXPECT_EQ(joints, size_t(depth));
  EXPECT_NE(text.find("\"parent\": " + std::to_string(depth - 2)), std::string::npos);
  const size_t at = text.find("\"bounds\"");
  ASSERT_NE(at, std::string::npos);
  Json bounds;
  std::string tail = text.substr(text.find('{', at));
  tail = tail.substr(0, tail.find('}') + 1);
  ASSERT_TRUE(JsonReader(tail).parse(bounds)) << tail;
  const std::vector<double> bmin = numbers(bounds.get("min")), bmax = numbers(bounds.get("max"));
  ASSERT_EQ(bmax.size(), 3u);
  ASSERT_EQ(bmin.size(), 3u);
  EXPECT_NEAR(bmax[1], 100.001, 1e-6);
  EXPECT_NEAR(bmin[1], 0.001, 1e-12);
  EXPECT_NEAR(bmax[0], 2.0, 1e-12);
  EXPECT_NEAR(bmin[2], -2.0, 1e-12);

  // The text form too: it must finish, and in output linear in the joints
  // (not, say, an indentation of 2·depth spaces per line: 10 GB).
  const std::string size_file = dir_.file("deep.txt.size");
  const int s2 = std::system(
      (quote(SKELRAY_BINARY) + " info " + quote(input) + " | head -c 200000000 | wc -c > " + quote(size_file))
          .c_str());
  ASSERT_TRUE(WIFEXITED(s2) && WEXITSTATUS(s2) == 0);
  const long long bytes = std::atoll(file_bytes(size_file).c_str());
  EXPECT_GT(bytes, 100000LL * 20);
  EXPECT_LT(bytes, 100000LL * 1000);
}

// ---- h. zero-thickness boxes ---------------------------------------------------

// A 1×1 plate through the origin, flat on `axis`, seen face-on from 3 units
// along that axis: its projection is the rectangle of its four corners.
TEST_F(cli_flat, ZeroThicknessBoxesRenderAsRectangles) {
  for (int axis = 0; axis < 3; ++axis) {
    SCOPED_TRACE("flat on axis " + std::to_string(axis));
    glm::dvec3 lo(-0.5, -0.4, -0.3), hi(0.5, 0.4, 0.3);
    lo[axis] = hi[axis] = 0;
    const std::string input = dir_.file("plate" + std::to_string(axis) + ".skel");
    write_bytes(input, "balljoint plate {\n  boxmin " + str(lo.x) + " " + str(lo.y) + " " + str(lo.z) +
                           "\n  boxmax " + str(hi.x) + " " + str(hi.y) + " " + str(hi.z) + "\n}\n");
    glm::dvec3 eye(0), up(0, 1, 0);
    eye[axis] = 3;
    if (axis == 1) up = {0, 0, -1};
    const Pinhole cam{eye, {0, 0, 0}, up, 40.0, 80, 60};
    const std::string out = dir_.file("plate" + std::to_string(axis) + ".exr");
    const RunResult r = run(concat({"render", input, "--transparent", "--no-ground", "--spp", "4", "-q", "-o", out},
                                   camera_args(cam)));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Image img = read_image(out);
    ASSERT_TRUE(img.ok);
    std::vector<glm::dvec3> points;
    for (int k = 0; k < 8; ++k)
      points.push_back({(k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z});
    expect_box_matches(alpha_box(img), projected_box(cam, points));
    // The plate is lit (the sky sees its face): covered pixels are not black.
    double sum = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x)
        if (img.at(x, y, 3) == 1.0f) sum += img.at(x, y, 0) + img.at(x, y, 1) + img.at(x, y, 2);
    EXPECT_GT(sum, 0.0);
  }
}

TEST_F(cli_flat, FlatBoxesWithAutoFramingAndTheGround) {
  const std::string input = dir_.file("flat.skel");
  write_bytes(input,
              "balljoint root {\n  boxmin -0.3 -0.3 0\n  boxmax 0.3 0.3 0\n"
              "  balljoint wing {\n    offset 0.3 0 0\n    boxmin 0 0 -0.2\n    boxmax 0.6 0 0.2\n  }\n}\n");
  for (const char* view : {"front", "three-quarter"}) {
    SCOPED_TRACE(view);
    const std::string out = dir_.file(std::string("flat_") + view + ".png");
    const RunResult r = run({"render", input, "--view", view, "--transparent", "--width", "80", "--height", "60",
                             "--spp", "2", "-q", "-o", out});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Image img = read_image(out);
    ASSERT_TRUE(img.ok);
    EXPECT_GT(count_alpha_above(img, 0.0f), 20);
  }
}

TEST_F(cli_flat, BoxesWithNoAreaRenderEmpty) {
  // Zero extent on two axes (a line) or three (a point): nothing to hit.
  const std::string input = dir_.file("lines.skel");
  write_bytes(input,
              "balljoint line {\n  boxmin 0 -0.5 0\n  boxmax 0 0.5 0\n"
              "  balljoint point {\n    boxmin 0 0 0\n    boxmax 0 0 0\n  }\n}\n");
  const std::string out = dir_.file("lines.exr");
  const RunResult r = run(concat({"render", input, "--transparent", "--no-ground", "-o", out}, kSmallQuiet));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Image img = read_image(out);
  ASSERT_TRUE(img.ok);
  EXPECT_EQ(count_alpha_above(img, 0.0f), 0);
}

}  // namespace
