// `render --camera-chan`'s Nuke .chan files as Blender 3.4's .chan importer reads
// them (blender_chan.py), against each frame's EXR worldToCamera and the
// field of view rendered with; and which run of a farm writes the file.
// The Blender cases skip where no `blender` can be run.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/test_support.h"
#include "tracer/output/camera_chan.h"

namespace {

using nlohmann::json;
using test_support::run_program;
using test_support::RunResult;

const std::string kTestSkel = test_support::data_file("test.skel");
constexpr int kWidth = 64, kHeight = 36;

std::vector<std::string> chan_lines(const std::string& path) {
  std::vector<std::string> out;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

class blender_chan : public test_support::BlenderTest {
 protected:
  // Renders test.skel as EXR with --camera-chan, then checks every frame's
  // camera as Blender imports it against the frame's worldToCamera: the
  // importer's camera (looking down its -z) times worldToCamera (OpenEXR's
  // camera space looks down +z) is diag(1, 1, -1, 1), and its vertical
  // angle is the --fov rendered with.
  void check(const std::string& name, const std::vector<std::string>& args, double fov,
             const std::vector<std::string>& frames) {
    SCOPED_TRACE(name);
    const std::string chan = dir_.file(name + ".chan");
    std::vector<std::string> all = {"render", kTestSkel, "-q", "--width", std::to_string(kWidth), "--height",
                                    std::to_string(kHeight), "--spp", "1", "--aov", "none", "--camera-chan", chan,
                                    "--fov", test_support::str(fov)};
    all.insert(all.end(), args.begin(), args.end());
    const RunResult r = test_support::run_skelray(all, logs_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_EQ(chan_lines(chan).size(), frames.size());
    const std::string out = dir_.file(name + ".json");
    // The sensor in the image's aspect, so the imported camera frames the image.
    const RunResult b = run_program("blender",
                                    {"-b", "--factory-startup", "--python-exit-code", "1", "--python",
                                     SKELRAY_BLENDER_CHAN_SCRIPT, "--", chan, out, "32",
                                     test_support::str(32.0 * kHeight / kWidth)},
                                    logs_);
    ASSERT_EQ(b.exit_code, 0) << b.out << b.err;
    std::ifstream in(out);
    const json seen = json::parse(in);
    ASSERT_EQ(seen.size(), frames.size());
    for (const std::string& f : frames) {
      SCOPED_TRACE("frame " + f);
      const std::string exr_path = dir_.file(name + (frames.size() > 1 ? "." + f : "") + ".exr");  // turn.1001.exr, top.exr
      const test_support::Exr exr = test_support::read_exr(exr_path);
      ASSERT_TRUE(exr.ok) << exr_path;
      std::array<float, 16> w{};
      ASSERT_TRUE(exr.matrix("worldToCamera", w));
      ASSERT_TRUE(seen.contains(f));
      const json& m = seen[f]["matrix"];
      double worst = 0;
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
          // (worldToCamera as a column-vector matrix, the transpose of what is stored) · Blender's matrix_world.
          double p = 0;
          for (int k = 0; k < 4; ++k) p += double(w[size_t(4 * k + i)]) * m[k][j].get<double>();
          const double want = i != j ? 0 : i == 2 ? -1 : 1;
          worst = std::max(worst, std::abs(p - want));
        }
      EXPECT_LT(worst, 1e-4);
      EXPECT_NEAR(seen[f]["angle_y"].get<double>(), fov, 1e-4);
    }
  }

  test_support::TempDir dir_{"skelray_blender_chan_test_"};
};

// A turntable of four frames numbered from 1001 (y turning 0, 90, 180, 270
// degrees, the x tilt -15), and stills: the top view (straight down, where
// ZXY angles lose z) and an explicit camera off every axis.
TEST_F(blender_chan, ImportedCameraIsTheRenderedOne) {
  check("turn", {"--turntable", "4", "--start-frame", "1001", "-o", dir_.file("turn.####.exr")}, 40,
        {"1001", "1002", "1003", "1004"});
  check("top", {"--view", "top", "-o", dir_.file("top.exr")}, 35, {"0"});
  check("free", {"--camera-pos", "1.5,-0.7,2.2", "--look-at", "0.2,0.1,-0.3", "--up", "0.2,1,0.1", "-o",
                 dir_.file("free.exr")},
        22.5, {"0"});
}

// ZXY angles put back together are the rotation they came from, at the
// poles too; a frame's rotation is a rotation (right-handed).
TEST(camera_chan, EulerZxyRoundTrip) {
  auto rot = [](int axis, double deg) {
    const double a = deg * M_PI / 180, c = std::cos(a), s = std::sin(a);
    glm::dmat3 r(1.0);
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    r[u][u] = c, r[v][v] = c, r[u][v] = s, r[v][u] = -s;  // [column][row]
    return r;
  };
  for (const glm::dvec3 e : {glm::dvec3(-15, 90, 0), glm::dvec3(30, -120, 45), glm::dvec3(-90, 33, 0),
                             glm::dvec3(90, -150, 0), glm::dvec3(0, 180, -170)}) {
    const glm::dmat3 r = rot(1, e.y) * rot(0, e.x) * rot(2, e.z);
    const glm::dvec3 back = tracer::euler_zxy_degrees(r);
    const glm::dmat3 again = rot(1, back.y) * rot(0, back.x) * rot(2, back.z);
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(again[c][k], r[c][k], 1e-12) << e.x << " " << e.y << " " << e.z;
    if (std::abs(e.x) < 90) {
      EXPECT_NEAR(glm::length(back - e), 0, 1e-9);
    }
  }
  scene::Camera cam;
  cam.position = {1, 2, 3};
  cam.look_at = {0, 0.5, -1};
  scene::CameraFrame f;
  ASSERT_EQ(scene::make_camera_frame(cam, 64, 36, f), "");
  EXPECT_NEAR(glm::determinant(tracer::chan_rotation(f)), 1.0, 1e-6);
}

// A --chunk part writes no .chan (it holds only its frames); the assembly
// writes every frame's, the bytes a plain run writes. Refusals are made
// before rendering: a missing folder, the skeleton as the .chan.
TEST(camera_chan, ChunksLeaveItToTheAssembly) {
  test_support::TempDir dir{"skelray_chan_chunk_"}, logs{"skelray_chan_chunk_logs_"};
  const std::vector<std::string> base = {"render", kTestSkel, "-q", "--width", "32", "--height", "18", "--spp", "1",
                                         "--turntable", "5"};
  auto run = [&](const std::string& out, const std::string& chan, std::vector<std::string> more) {
    std::vector<std::string> all = base;
    all.insert(all.end(), {"-o", dir.file(out), "--camera-chan", chan});
    all.insert(all.end(), more.begin(), more.end());
    return test_support::run_skelray(all, logs);
  };
  ASSERT_EQ(run("plain.####.png", dir.file("plain.chan"), {}).exit_code, 0);
  const std::string chan = dir.file("farm.chan");
  ASSERT_EQ(run("farm.####.png", chan, {"--chunk", "1/2"}).exit_code, 0);
  ASSERT_EQ(run("farm.####.png", chan, {"--chunk", "2/2"}).exit_code, 0);
  EXPECT_FALSE(std::filesystem::exists(chan));
  ASSERT_EQ(run("farm.####.png", chan, {"--assemble"}).exit_code, 0);
  EXPECT_EQ(chan_lines(chan).size(), 5u);
  EXPECT_EQ(test_support::file_bytes(chan), test_support::file_bytes(dir.file("plain.chan")));

  const RunResult missing = run("x.png", dir.file("none/x.chan"), {});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("does not exist"), std::string::npos) << missing.err;
  const RunResult input = run("y.png", kTestSkel, {});
  EXPECT_EQ(input.exit_code, 2);
  EXPECT_NE(input.err.find("--camera-chan"), std::string::npos) << input.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.0000.png")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("y.0000.png")));
}

}  // namespace
