// `skelray export`'s glTF files as Blender 3.4's importer reads them: bone heads,
// the meshes on the bones and the skinned mesh where `skelray info --json`
// puts the joints, corners and skinned vertices, at several frames
// (blender_gltf.py drives Blender). Skipped where no `blender` can be run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/test_support.h"

namespace {

using nlohmann::json;
using test_support::run_program;
using test_support::RunResult;

const std::string kWasp = test_support::data_file("wasp.skel");
const std::string kWalk = test_support::data_file("wasp_walk.anim");
const std::string kWaspSkin = test_support::data_file("wasp.skin");

double distance(const json& a, const std::array<double, 3>& b) {
  return std::hypot(a[0].get<double>() - b[0], a[1].get<double>() - b[1], a[2].get<double>() - b[2]);
}

std::array<double, 3> point(const json& p) { return {p[0].get<double>(), p[1].get<double>(), p[2].get<double>()}; }

// A joint's name as the export gives it (the README's Cryptomatte names):
// its own where no other joint has it, it is not "ground" and does not end
// in '#' and digits; else the name, '#' and its index.
std::vector<std::string> expected_names(const json& info) {
  std::map<std::string, int> uses;
  for (const json& j : info["joints"]) ++uses[j["name"].get<std::string>()];
  std::vector<std::string> out;
  for (size_t i = 0; i < info["joints"].size(); ++i) {
    const std::string n = info["joints"][i]["name"];
    const size_t hash = n.rfind('#');
    const bool indexed = hash != std::string::npos && hash + 1 < n.size() &&
                         n.find_first_not_of("0123456789", hash + 1) == std::string::npos;
    out.push_back(uses[n] == 1 && n != "ground" && !indexed ? n : n + "#" + std::to_string(i));
  }
  return out;
}

class blender_gltf : public test_support::BlenderTest {
 protected:

  std::string export_file(const std::string& name, const std::vector<std::string>& args) {
    const std::string out = dir_.file(name);
    std::vector<std::string> all = {"export", "-q", "-o", out};
    all.insert(all.end(), args.begin(), args.end());
    const RunResult r = test_support::run_skelray(all, logs_);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return out;
  }

  // What Blender's importer makes of `file` at `frames` (at `fps`).
  json blender_read(const std::string& file, int fps, const std::vector<int>& frames) {
    const std::string out = file + ".blender.json";
    std::vector<std::string> args = {"-b", "--factory-startup", "--python-exit-code", "1", "--python",
                                     SKELRAY_BLENDER_GLTF_SCRIPT, "--", file, out, std::to_string(fps)};
    for (int f : frames) args.push_back(std::to_string(f));
    const RunResult r = run_program("blender", args, logs_);
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    std::ifstream in(out);
    if (!in) return json();
    return json::parse(in);
  }

  json info(const std::vector<std::string>& args) {
    std::vector<std::string> all = {"info", "--json"};
    all.insert(all.end(), args.begin(), args.end());
    const RunResult r = test_support::run_skelray(all, logs_);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return json::parse(r.out);
  }

  // Blender's frame `seen` against info's joints: every bone head on its
  // joint's pivot, every vertex of a joint's mesh on one of the corners of
  // its drawn pieces (and every corner taken), the skinned vertices on
  // info's, all within 1e-4 of the skeleton's size.
  void compare(const json& seen, const json& at, bool skinned) {
    const json& b = at["bounds"];
    double size = 0;
    for (int k = 0; k < 3; ++k) size = std::max(size, b["max"][k].get<double>() - b["min"][k].get<double>());
    const double tol = 1e-4 * size;
    const std::vector<std::string> names = expected_names(at);
    ASSERT_EQ(seen["bones"].size(), names.size());
    for (size_t i = 0; i < names.size(); ++i) {
      SCOPED_TRACE(names[i]);
      const json& w = at["joints"][i]["world"];  // row-major
      ASSERT_TRUE(seen["bones"].contains(names[i]));
      EXPECT_LT(distance(seen["bones"][names[i]], {w[3].get<double>(), w[7].get<double>(), w[11].get<double>()}), tol);
      const json& corners = at["joints"][i]["corners"];
      if (corners.empty()) {
        EXPECT_FALSE(seen["boxes"].contains(names[i]));
        continue;
      }
      ASSERT_TRUE(seen["boxes"].contains(names[i]));
      const json& verts = seen["boxes"][names[i]];
      EXPECT_EQ(verts.size(), corners.size() * 3);  // 24 vertices a box (flat faces), 8 corners
      std::set<size_t> taken;
      for (const json& v : verts) {
        size_t best = 0;
        double d = 1e300;
        for (size_t c = 0; c < corners.size(); ++c)
          if (const double dc = distance(v, point(corners[c])); dc < d) d = dc, best = c;
        EXPECT_LT(d, tol);
        taken.insert(best);
      }
      EXPECT_EQ(taken.size(), corners.size());
    }
    if (!skinned) return;
    const json& want = at["skin"]["vertices"];
    ASSERT_EQ(seen["skin"].size(), want.size());
    double worst = 0;
    for (size_t v = 0; v < want.size(); ++v) worst = std::max(worst, distance(seen["skin"][v], point(want[v])));
    EXPECT_LT(worst, tol);
  }

  test_support::TempDir dir_{"skelray_blender_gltf_test_"};
};

// The issue's case: the wasp walking, with its skin, at four frames of 24
// fps (times 0, 13/24, 50/24 and 4 s, the last frame), keys Blender holds
// exactly; one vertex group per joint on the skinned mesh.
TEST_F(blender_gltf, WaspWalkWithSkinImportsWhereInfoPutsIt) {
  const std::string glb = export_file("wasp.glb", {kWasp, "--anim", kWalk, "--skin", kWaspSkin});
  const std::vector<int> frames = {0, 13, 50, 96};
  const json seen = blender_read(glb, 24, frames);
  ASSERT_TRUE(seen.is_object());
  EXPECT_EQ(seen["armatures"], 1);
  EXPECT_EQ(seen["skinned_meshes"], 1);
  const json first = info({kWasp});
  const std::vector<std::string> names = expected_names(first);
  std::vector<std::string> groups = seen["vertex_groups"];
  std::sort(groups.begin(), groups.end());
  std::vector<std::string> want = names;
  std::sort(want.begin(), want.end());
  EXPECT_EQ(groups, want);
  for (int f : frames) {
    SCOPED_TRACE("frame " + std::to_string(f));
    const json at = info({kWasp, "--anim", kWalk, "--skin", kWaspSkin, "--time", test_support::str(f / 24.0)});
    compare(seen["frames"][std::to_string(f)], at, true);
  }
}

// The same file as JSON (.gltf, the buffer a data URI), at another rate:
// 10 fps keys, frame 7 is 0.7 s.
TEST_F(blender_gltf, JsonGltfAtTenFramesPerSecond) {
  const std::string gltf = export_file("wasp.gltf", {kWasp, "--anim", kWalk, "--fps", "10"});
  const json seen = blender_read(gltf, 10, {7, 40});
  ASSERT_TRUE(seen.is_object());
  compare(seen["frames"]["7"], info({kWasp, "--anim", kWalk, "--time", "0.7"}), false);
  compare(seen["frames"]["40"], info({kWasp, "--anim", kWalk, "--time", "4"}), false);
}

// Stills: test.skel (a clamped pose) as bones too, and dragon.skel, whose
// joints 5, 8 and 11 share the name knuckle_1_2_right_1.
TEST_F(blender_gltf, StillsAndRepeatedNames) {
  const std::string test_skel = test_support::data_file("test.skel"), dragon = test_support::data_file("dragon.skel");
  for (const std::string shape : {"boxes", "bones"}) {
    SCOPED_TRACE(shape);
    const std::string glb = export_file("test_" + shape + ".glb", {test_skel, "--joint-shape", shape});
    compare(blender_read(glb, 24, {0})["frames"]["0"], info({test_skel, "--joint-shape", shape}), false);
  }
  const json seen = blender_read(export_file("dragon.glb", {dragon}), 24, {0});
  ASSERT_TRUE(seen.is_object());
  for (const char* n : {"knuckle_1_2_right_1#5", "knuckle_1_2_right_1#8", "knuckle_1_2_right_1#11"})
    EXPECT_TRUE(seen["frames"]["0"]["bones"].contains(n)) << n;
  compare(seen["frames"]["0"], info({dragon}), false);
}

// A forest of two roots whose joints repeat names (and one named as an
// index would be): one armature, every joint in place.
TEST_F(blender_gltf, ForestWithRepeatedNames) {
  const std::string skel = dir_.file("forest.skel");
  std::ofstream(skel) << "balljoint arm { offset 1 0 0 pose 0 0 0.5\n"
                         "  balljoint arm { offset 0 1 0 pose 0.3 0 0 }\n"
                         "  balljoint hand#1 { offset 0 0.5 0.5 } }\n"
                         "balljoint arm { offset -1 2 0 pose 0 1 0\n"
                         "  balljoint tip { offset 0 0 1 } }\n";
  const json seen = blender_read(export_file("forest.glb", {skel}), 24, {0});
  ASSERT_TRUE(seen.is_object());
  EXPECT_EQ(seen["armatures"], 1);
  const json at = info({skel});
  EXPECT_EQ(expected_names(at)[0], "arm#0");
  EXPECT_EQ(expected_names(at)[2], "hand#1#2");
  compare(seen["frames"]["0"], at, false);
}

}  // namespace
