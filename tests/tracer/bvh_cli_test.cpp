// End-to-end tests of BVH files on the command line: `info --time --json`
// against FK written out here with rotation matrices composed by hand in
// the file's channel order, --up-axis and --scale, sequences at the file's
// own rate (1 / Frame Time) and at --fps, --frames counting the file's
// frames from 0, --time stills, and refusals (a located parse error, --anim
// with a BVH file, --scale on a .skel) with nothing written.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/test_support.h"

namespace {

using test_support::RunResult;
using test_support::TempDir;
using test_support::data_file;
using test_support::run_skelray;
using test_support::write_bytes;

class BvhCli : public ::testing::Test {
 protected:
  TempDir dir_{"bvh_cli_"};
  RunResult run(const std::vector<std::string>& args) { return run_skelray(args, dir_); }
  nlohmann::json info_json(const std::vector<std::string>& args) {
    std::vector<std::string> all = {"info", "--json"};
    all.insert(all.end(), args.begin(), args.end());
    const RunResult r = run(all);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(r.out);
  }
};

struct V3 {
  double x, y, z;
};
// Rotations by `deg` degrees about x, y, z applied to a column vector.
V3 rx(double deg, V3 v) {
  const double c = std::cos(deg * M_PI / 180), s = std::sin(deg * M_PI / 180);
  return {v.x, c * v.y - s * v.z, s * v.y + c * v.z};
}
V3 ry(double deg, V3 v) {
  const double c = std::cos(deg * M_PI / 180), s = std::sin(deg * M_PI / 180);
  return {c * v.x + s * v.z, v.y, -s * v.x + c * v.z};
}
V3 rz(double deg, V3 v) {
  const double c = std::cos(deg * M_PI / 180), s = std::sin(deg * M_PI / 180);
  return {c * v.x - s * v.y, s * v.x + c * v.y, v.z};
}

std::string first_line(const std::string& text) { return text.substr(0, text.find('\n')); }

V3 world_pivot(const nlohmann::json& joint) {
  const nlohmann::json& w = joint["world"];
  return {w[3].get<double>(), w[7].get<double>(), w[11].get<double>()};
}

TEST_F(BvhCli, InfoPosesTheFileAtTimeAsItsChannelsSay) {
  // test_simple.bvh, frame 1 (at 0.033333333 s): every channel 1. Base at
  // its position channels (1, 1, 1), turned Rz·Rx·Ry (ZXY, as listed) by
  // 1° each; End 15 along Base's z.
  const nlohmann::json doc = info_json({data_file("test_simple.bvh"), "--time", "0.033333333"});
  ASSERT_EQ(doc["joints"].size(), 2u);
  EXPECT_EQ(doc["joint_shape"], "bones");
  const V3 base = world_pivot(doc["joints"][0]), end = world_pivot(doc["joints"][1]);
  const V3 arm = rz(1, rx(1, ry(1, {0, 0, 15})));
  EXPECT_NEAR(base.x, 1, 1e-12);
  EXPECT_NEAR(base.y, 1, 1e-12);
  EXPECT_NEAR(base.z, 1, 1e-12);
  EXPECT_NEAR(end.x, 1 + arm.x, 1e-12);
  EXPECT_NEAR(end.y, 1 + arm.y, 1e-12);
  EXPECT_NEAR(end.z, 1 + arm.z, 1e-12);
  // Half-way to frame 1: every channel 0.5.
  const nlohmann::json half = info_json({data_file("test_simple.bvh"), "--time", "0.0166666665"});
  const V3 half_end = world_pivot(half["joints"][1]), half_arm = rz(0.5, rx(0.5, ry(0.5, {0, 0, 15})));
  EXPECT_NEAR(half_end.x, 0.5 + half_arm.x, 1e-9);
  EXPECT_NEAR(half_end.z, 0.5 + half_arm.z, 1e-9);
  // Z up turned to y up and centimetres to metres: (x, y, z) → (x, z, −y) / 100.
  const nlohmann::json up = info_json({data_file("test_simple.bvh"), "--time", "0.033333333", "--up-axis", "z",
                                       "--scale", "0.01"});
  const V3 up_end = world_pivot(up["joints"][1]);
  EXPECT_NEAR(up_end.x, (1 + arm.x) / 100, 1e-12);
  EXPECT_NEAR(up_end.y, (1 + arm.z) / 100, 1e-12);
  EXPECT_NEAR(up_end.z, -(1 + arm.y) / 100, 1e-12);
}

TEST_F(BvhCli, ASequencePlaysTheFileAtItsOwnRateOrAtFps) {
  const std::string file = data_file("test_simple.bvh");
  std::vector<std::string> base = {"render", file, "-q", "--width", "48", "--height", "32", "--spp", "1"};
  auto with = [&](std::vector<std::string> more) {
    std::vector<std::string> a = base;
    a.insert(a.end(), more.begin(), more.end());
    return a;
  };
  // 2 frames, 0.033333333 s apart: at its own rate, frames 0 and 1.
  RunResult r = run(with({"-o", dir_.file("own/f.####.png")}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir_.file("own/f.0000.png")));
  EXPECT_TRUE(std::filesystem::exists(dir_.file("own/f.0001.png")));
  EXPECT_FALSE(std::filesystem::exists(dir_.file("own/f.0002.png")));
  // At 61 fps the 0.033333333 s span holds frames at 0, 1/61 and 2/61 s
  // (at 60 the third, 2/60 s, would be 3e-10 s past the last frame).
  r = run(with({"--fps", "61", "-o", dir_.file("sixty/f.####.png")}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir_.file("sixty/f.0002.png")));
  EXPECT_FALSE(std::filesystem::exists(dir_.file("sixty/f.0003.png")));
  // --frames counts the file's frames from 0.
  r = run(with({"--frames", "1-1", "-o", dir_.file("one/f.####.png")}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir_.file("one/f.0000.png")));
  EXPECT_TRUE(std::filesystem::exists(dir_.file("one/f.0001.png")));
  // --time: one still.
  r = run(with({"--time", "0.02", "-o", dir_.file("still.png")}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir_.file("still.png")));
}

TEST_F(BvhCli, RefusalsNameThePlaceAndWriteNothing) {
  const std::string bad = dir_.file("bad.bvh"), out = dir_.file("o.png");
  write_bytes(bad,
              "HIERARCHY\r\nROOT r\r\n{\r\n\tOFFSET 0 0 0\r\n\tCHANNELS 3 Xposition Yposition Zrotation\r\n}\r\n"
              "MOTION\r\nFrames: 2\r\nFrame Time: 0.1\r\n1 2 3\r\n4 5\r\n");
  RunResult r = run({"render", bad, "-o", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(first_line(r.err), bad + ":11:1: error: expected 3 numbers in frame 1 (line 11), found 2");
  r = run({"info", bad});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(first_line(r.err), bad + ":11:1: error: expected 3 numbers in frame 1 (line 11), found 2");
  r = run({"render", data_file("walk01.bvh"), "--anim", data_file("wasp_walk.anim"), "-o", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("is a BVH file, which carries its own motion"), std::string::npos) << r.err;
  r = run({"render", data_file("test.skel"), "--scale", "2", "-o", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--scale and --up-axis read BVH files"), std::string::npos) << r.err;
  r = run({"info", data_file("walk01.bvh"), "--up-axis", "x"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--up-axis expects y or z, found 'x'"), std::string::npos) << r.err;
  r = run({"render", data_file("walk01.bvh"), "--scale", "0", "-o", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
