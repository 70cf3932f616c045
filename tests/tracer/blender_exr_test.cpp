// skelray's EXRs as Blender 3.4's compositor reads them: an Image node offers
// every layer skelray writes, of the right type, with no "unknown channel
// token" (blender_exr_layers.py drives Blender), and Blender reads the same
// numbers the file holds. Skipped where no `blender` can be run.
#include <gtest/gtest.h>

#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "tests/test_support.h"

namespace {

using test_support::Exr;
using test_support::read_exr;
using test_support::run_program;
using test_support::RunResult;

const std::string kTestSkel = test_support::data_file("test.skel");
constexpr int kWidth = 64, kHeight = 48;

// The Image node's outputs, per file: name → socket type.
using Passes = std::map<std::string, std::string>;

// What Blender makes of skelray's layers: a pass per layer, named as the
// layer (Z is Blender's Depth, RGBA its Combined and Alpha); one channel is a
// VALUE, three or four an RGBA colour.
Passes passes_for(const std::vector<std::string>& layers) {
  Passes p = {{"Combined", "RGBA"}, {"Alpha", "VALUE"}};
  for (const std::string& l : layers) {
    if (l == "Z") p["Depth"] = "VALUE";
    else if (l == "AO" || l == "shadow" || l == "jointId" || l == "samples") p[l] = "VALUE";
    else if (l == "N" || l == "P" || l == "albedo") p[l] = "RGBA";
    else
      for (const char* k : {"00", "01", "02"}) p[l + k] = "RGBA";
  }
  return p;
}

const std::vector<std::string> kAll = {"Z",      "N",       "P",           "albedo",    "AO",
                                       "shadow", "jointId", "CryptoJoint", "CryptoLimb"};

class blender_exr : public test_support::BlenderTest {
 protected:
  // Renders test.skel at kWidth × kHeight to `name` with `args`.
  std::string render(const std::string& name, const std::vector<std::string>& args) {
    const std::string out = dir_.file(name);
    std::vector<std::string> all = {"render", kTestSkel, "-q", "-o", out, "--width", std::to_string(kWidth),
                                    "--height", std::to_string(kHeight)};
    all.insert(all.end(), args.begin(), args.end());
    const RunResult r = test_support::run_skelray(all, logs_);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return out;
  }
  test_support::TempDir dir_{"skelray_blender_exr_test_"};
};

TEST_F(blender_exr, ImageNodeOffersEveryLayerAndReadsItsNumbers) {
  // 0: every layer and the samples statistic, RGBA float, over a shadow
  // catcher (so alpha, shadow and samples vary); 1: the default file; 2: two
  // single-channel layers alone.
  const std::vector<std::string> files = {
      render("all.exr", {"--aov", "all,samples", "--exr-float", "--ground", "catcher", "--spp", "32", "--noise", "0.05"}),
      render("default.exr", {"--spp", "4"}), render("two.exr", {"--spp", "4", "--aov", "AO,jointId"})};
  std::vector<std::string> with_samples = kAll;
  with_samples.push_back("samples");
  const std::vector<Passes> want = {passes_for(with_samples), passes_for(kAll), passes_for({"AO", "jointId"})};

  std::vector<std::string> args = {"-b", "--factory-startup", "--python-exit-code", "1",
                                   "--python", SKELRAY_BLENDER_SCRIPT, "--", dir_.path().string(),
                                   std::to_string(kWidth), std::to_string(kHeight)};
  args.insert(args.end(), files.begin(), files.end());
  const RunResult r = run_program("blender", args, logs_);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::string said = r.out + r.err;
  // Blender's reader says so where it drops a channel.
  for (const char* complaint : {"unknown channel token", "bad channel name", "channel with no rect"})
    EXPECT_EQ(said.find(complaint), std::string::npos) << said;

  std::vector<Passes> got(files.size());
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    std::string tag, name, type;
    size_t file = 0;
    if (!(words >> tag >> file >> name >> type) || tag != "PASS" || file >= got.size()) continue;
    EXPECT_FALSE(got[file].count(name)) << name << " listed twice";
    got[file][name] = type;
  }
  for (size_t i = 0; i < files.size(); ++i) EXPECT_EQ(got[i], want[i]) << files[i];

  // Each pass of file 0, through Blender's Composite node, against the
  // channels it came from: the same floats.
  const Exr source = read_exr(files[0]);
  ASSERT_TRUE(source.ok);
  const std::map<std::string, std::vector<std::string>> from = {
      {"Alpha", {"A"}},
      {"Depth", {"Z"}},
      {"AO", {"AO.Y"}},
      {"shadow", {"shadow.Y"}},
      {"jointId", {"jointId.X"}},
      {"samples", {"samples.X"}},
      {"N", {"N.X", "N.Y", "N.Z"}},
      {"P", {"P.X", "P.Y", "P.Z"}},
      {"albedo", {"albedo.R", "albedo.G", "albedo.B"}},
      {"CryptoJoint00", {"CryptoJoint00.R", "CryptoJoint00.G", "CryptoJoint00.B"}},
      {"CryptoLimb00", {"CryptoLimb00.R", "CryptoLimb00.G", "CryptoLimb00.B"}}};
  for (const auto& [pass, channels] : from) {
    SCOPED_TRACE(pass);
    const Exr seen = read_exr(dir_.file("0_" + pass + ".exr"));
    ASSERT_TRUE(seen.ok) << "Blender wrote no " << pass;
    ASSERT_EQ(seen.width, kWidth);
    ASSERT_EQ(seen.height, kHeight);
    int differ = 0, varied = 0;
    for (int y = 0; y < kHeight; ++y)
      for (int x = 0; x < kWidth; ++x)
        for (size_t c = 0; c < 3; ++c) {
          // A one-channel pass comes out grey.
          const std::string& ch = channels[channels.size() == 1 ? 0 : c];
          differ += seen.at(x, y, std::string(1, "RGB"[c])) != source.at(x, y, ch);
          varied += source.at(x, y, ch) != source.at(0, 0, ch);
        }
    EXPECT_EQ(differ, 0) << "values Blender read differently";
    EXPECT_GT(varied, 0) << "a constant layer would prove little";
  }
}

// dragon.skel's joints 5, 8 and 11 are all knuckle_1_2_right_1: Blender's
// Cryptomatte node, asked for "knuckle_1_2_right_1#8", picks joint 8 alone.
TEST_F(blender_exr, CryptomatteNodePicksOneOfJointsThatShareAName) {
  constexpr int w = 320, h = 240;
  const std::string exr = dir_.file("dragon.exr");
  const RunResult r = test_support::run_skelray(
      {"render", test_support::data_file("dragon.skel"), "-q", "-o", exr, "--width", std::to_string(w), "--height",
       std::to_string(h), "--spp", "8", "--no-ground", "--camera-pos", "-6.5,-1.2,3", "--look-at", "-6.5,-1.6,0.2",
       "--fov", "40"},
      logs_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const RunResult b = run_program("blender",
                                  {"-b", "--factory-startup", "--python-exit-code", "1", "--python",
                                   SKELRAY_BLENDER_SCRIPT, "--", dir_.path().string(), std::to_string(w),
                                   std::to_string(h), exr, "--matte", "CryptoJoint", "knuckle_1_2_right_1#8"},
                                  logs_);
  ASSERT_EQ(b.exit_code, 0) << b.out << b.err;
  const Exr source = read_exr(exr), matte = read_exr(dir_.file("matte.exr"));
  ASSERT_TRUE(source.ok);
  ASSERT_TRUE(matte.ok) << b.out;
  ASSERT_EQ(matte.width, w);
  // Pixels well inside one joint (its ID covers nearly all of them).
  std::map<int, std::pair<int, int>> inside;  // joint → (pixels, pixels the matte takes)
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float id = source.at(x, y, "jointId.X");
      if (id < 0 || source.at(x, y, "CryptoJoint00.G") < 0.95f) continue;
      auto& [pixels, taken] = inside[int(id)];
      ++pixels;
      taken += matte.at(x, y, "R") > 0.5f;
    }
  ASSERT_GT(inside[8].first, 50) << "the camera no longer sees joint 8";
  EXPECT_EQ(inside[8].second, inside[8].first) << "the matte misses some of joint 8";
  for (const auto& [joint, counts] : inside) {
    if (joint != 8) {
      EXPECT_EQ(counts.second, 0) << "the matte takes joint " << joint;
    }
  }
  EXPECT_GT(inside[11].first, 50) << "joint 11, of the same name, is in view";
}

}  // namespace
