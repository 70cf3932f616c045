// The real BVH files as Blender 3.4's own importer reads them: every joint's
// world position at the first, second, middle and last frames, from the
// pose bones' heads (blender_bvh_heads.py), against `skelray info FILE
// --time T --json` at those frames' times, to 1e-4 of the skeleton's size.
// An independent reading of the channel orders, the position channels
// replacing the root's OFFSET, CRLF and tabs. Skipped where no `blender`
// can be run.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/test_support.h"

namespace {

using test_support::run_program;
using test_support::RunResult;

class blender_bvh : public test_support::BlenderTest {
 protected:
  test_support::TempDir dir_{"skelray_blender_bvh_test_"};
};

struct RealFile {
  const char* name;
  int frames;          // counted with awk: the lines after 'Frame Time:'
  double frame_time;   // as the file writes it
};

TEST_F(blender_bvh, JointPositionsMatchBlendersImporterAtSeveralFrames) {
  for (const RealFile& f : {RealFile{"walk01.bvh", 101, 0.0416667}, RealFile{"bvh_test2.bvh", 61, 0.008333},
                            RealFile{"test_simple.bvh", 2, 0.033333333}}) {
    SCOPED_TRACE(f.name);
    const std::string path = test_support::data_file(f.name), out = dir_.file(std::string(f.name) + ".json");
    const std::set<int> frames = {0, 1, f.frames / 2, f.frames - 1};
    std::vector<std::string> args = {"-b", "--factory-startup", "--python-exit-code", "1",
                                     "--python", SKELRAY_BLENDER_BVH_SCRIPT, "--", path, out};
    for (int k : frames) args.push_back(std::to_string(k));
    const RunResult b = run_program("blender", args, logs_);
    ASSERT_EQ(b.exit_code, 0) << b.out << b.err;
    std::ifstream in(out);
    const nlohmann::json blender = nlohmann::json::parse(in);
    for (int k : frames) {
      SCOPED_TRACE("frame " + std::to_string(k));
      std::ostringstream time;
      time.precision(17);
      time << k * f.frame_time;
      const RunResult r = test_support::run_skelray({"info", path, "--time", time.str(), "--json"}, logs_);
      ASSERT_EQ(r.exit_code, 0) << r.err;
      const nlohmann::json doc = nlohmann::json::parse(r.out);
      // The skeleton's size: the diagonal of what is drawn.
      double size = 0;
      for (int a = 0; a < 3; ++a) {
        const double e = doc["bounds"]["max"][a].get<double>() - doc["bounds"]["min"][a].get<double>();
        size += e * e;
      }
      size = std::sqrt(size);
      ASSERT_GT(size, 1.0);
      const nlohmann::json& heads = blender["heads"][std::to_string(k)];
      ASSERT_EQ(heads.size(), doc["joints"].size());
      double worst = 0;
      for (const nlohmann::json& j : doc["joints"]) {
        const std::string name = j["name"].get<std::string>();
        ASSERT_TRUE(heads.contains(name)) << name;
        const nlohmann::json& w = j["world"];
        double d2 = 0;
        for (int a = 0; a < 3; ++a) {
          const double d = w[size_t(4 * a + 3)].get<double>() - heads[name][size_t(a)].get<double>();
          d2 += d * d;
        }
        worst = std::max(worst, std::sqrt(d2));
        EXPECT_LE(std::sqrt(d2), 1e-4 * size) << name;
      }
      std::printf("%s frame %d: worst joint %.3g of size %.4g\n", f.name, k, worst, size);
    }
  }
}

}  // namespace
