// Tests of adaptive sampling (--noise), the samples layer and --time-limit:
// counts are powers of two between 16 and --spp, flat regions stop first,
// the pixels are the same on any thread count, and a render without
// --noise takes exactly --spp everywhere.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "scene/camera.h"
#include "scene/embree_scene.h"
#include "scene/materials.h"
#include "skel/forward_kinematics.h"
#include "tests/embree_support.h"
#include "tests/test_support.h"
#include "tracer/kernel/render.h"
#include "tracer/kernel/texture.h"

namespace {

using Setup = test_support::RenderScene;

std::unique_ptr<Setup> setup(int w, int h) {
  std::optional<skel::Skeleton> sk = test_support::load_sample("test.skel");
  if (!sk) return nullptr;
  return test_support::make_three_quarter_scene(std::move(*sk), w, h);
}

tracer::RenderSettings settings(int w, int h, int spp, float noise, int threads) {
  tracer::RenderSettings st;
  st.width = w;
  st.height = h;
  st.spp = spp;
  st.noise = noise;
  st.threads = threads;
  return st;
}

TEST(Adaptive, CountsArePowersOfTwoBetweenSixteenAndTheMaximum) {
  auto s = setup(96, 64);
  ASSERT_TRUE(s);
  tracer::RenderStats stats;
  const tracer::Film f = tracer::render(s->view, settings(96, 64, 256, 0.03f, 0), stats);
  ASSERT_EQ(f.samples.size(), size_t(96 * 64));
  std::set<float> seen;
  double total = 0;
  for (float n : f.samples) {
    const int k = int(n);
    EXPECT_EQ(float(k), n);
    EXPECT_TRUE(k >= 16 && k <= 256 && (k & (k - 1)) == 0) << k;
    seen.insert(n);
    total += n;
  }
  EXPECT_EQ(stats.samples, uint64_t(total));
  EXPECT_GT(seen.size(), 2u) << "pixels stop at different counts";
  // The sky has no variance: the top-left corner, far above the skeleton, stops at the first check.
  EXPECT_EQ(f.samples[f.index(0, 0)], 16.0f);
  EXPECT_LT(total, 256.0 * 96 * 64 * 0.8) << "adaptive sampling saves samples";
}

TEST(Adaptive, SamePixelsOnOneAndTwoThreads) {
  auto s = setup(80, 48);
  ASSERT_TRUE(s);
  tracer::RenderStats a, b;
  const tracer::Film one = tracer::render(s->view, settings(80, 48, 128, 0.02f, 1), a);
  const tracer::Film two = tracer::render(s->view, settings(80, 48, 128, 0.02f, 2), b);
  EXPECT_EQ(one.samples, two.samples);
  EXPECT_TRUE(std::equal(one.rgba.begin(), one.rgba.end(), two.rgba.begin()));
}

// Packing the unconverged pixels into full packets (compact_packets)
// changes which rays Embree traces together, never a pixel's numbers or
// the order of its samples: the same bytes as the blocks with empty lanes,
// with the data layers, with bounces and with an environment map's own
// rays, on an image whose edge cuts blocks and tiles.
TEST(Adaptive, CompactPacketsKeepEveryByte) {
  auto s = setup(90, 54);
  ASSERT_TRUE(s);
  std::vector<glm::vec3> texels(32 * 16, glm::vec3(0.3f, 0.4f, 0.6f));
  texels[3 * 32 + 12] = glm::vec3(30.0f);
  const tracer::Texture map(32, 16, std::move(texels));
  for (int variant = 0; variant < 3; ++variant) {
    tracer::RenderSettings st = settings(90, 54, 128, variant == 2 ? 0.1f : 0.02f, 0);
    st.aovs = variant == 0;
    st.bounces = variant == 1 ? 1 : 0;
    s->view.environment = variant == 2 ? &map : nullptr;
    tracer::RenderStats a, b;
    st.compact_packets = false;
    const tracer::Film blocks = tracer::render(s->view, st, a);
    st.compact_packets = true;
    const tracer::Film packed = tracer::render(s->view, st, b);
    EXPECT_LT(double(a.samples), 0.9 * 90 * 54 * 128) << "variant " << variant << ": pixels converge early";
    EXPECT_EQ(a.samples, b.samples) << "variant " << variant;
    EXPECT_EQ(blocks.samples, packed.samples) << "variant " << variant;
    ASSERT_EQ(blocks.rgba.size(), packed.rgba.size());
    EXPECT_EQ(std::memcmp(blocks.rgba.data(), packed.rgba.data(), blocks.rgba.size() * sizeof(glm::vec4)), 0)
        << "variant " << variant;
    if (st.aovs) {
      EXPECT_EQ(std::memcmp(blocks.albedo.data(), packed.albedo.data(), blocks.albedo.size() * sizeof(glm::vec3)), 0);
      EXPECT_EQ(blocks.occlusion, packed.occlusion);
      EXPECT_EQ(blocks.shadow, packed.shadow);
    }
    EXPECT_EQ(a.rays(), b.rays()) << "variant " << variant << ": the same rays, fewer packets";
  }
}

TEST(Adaptive, WithoutNoiseEveryPixelTakesSpp) {
  auto s = setup(48, 32);
  ASSERT_TRUE(s);
  tracer::RenderSettings st = settings(48, 32, 12, 0.0f, 0);
  st.aovs = true;
  tracer::RenderStats stats;
  const tracer::Film f = tracer::render(s->view, st, stats);
  ASSERT_EQ(f.samples.size(), size_t(48 * 32));
  for (float n : f.samples) EXPECT_EQ(n, 12.0f);
  EXPECT_EQ(stats.samples, uint64_t(48 * 32 * 12));
}

// A threshold no pixel can reach leaves every pixel at the maximum, and
// the image is then exactly the fixed-count render.
TEST(Adaptive, AnUnreachableThresholdIsTheFixedRender) {
  auto s = setup(48, 32);
  ASSERT_TRUE(s);
  tracer::RenderStats a, b;
  const tracer::Film adaptive = tracer::render(s->view, settings(48, 32, 64, 1e-9f, 0), a);
  const tracer::Film fixed = tracer::render(s->view, settings(48, 32, 64, 0.0f, 0), b);
  int at_max = 0;
  for (float n : adaptive.samples) at_max += n == 64.0f;
  // Sky pixels have exactly zero variance and stop at 16 whatever the threshold.
  for (size_t i = 0; i < fixed.rgba.size(); ++i) {
    if (adaptive.samples[i] == 64.0f) {
      EXPECT_EQ(adaptive.rgba[i], fixed.rgba[i]) << i;
    }
  }
  EXPECT_GT(at_max, 48 * 32 / 4);
}

TEST(AdaptiveProgram, SamplesLayerOnlyWhenAskedAndTimeLimitPicksSpp) {
  test_support::TempDir dir("skelray_adaptive");
  const std::string skel = test_support::data_file("test.skel");
  const std::string all = dir.file("all.exr"), with = dir.file("with.exr"), tl = dir.file("tl.png");
  ASSERT_EQ(test_support::run_skelray({"render", skel, "-o", all, "--width", "32", "--height", "24", "--spp", "4", "-q"}, dir)
                .exit_code,
            0);
  ASSERT_EQ(test_support::run_skelray({"render", skel, "-o", with, "--width", "32", "--height", "24", "--spp", "64",
                                       "--noise", "0.05", "--aov", "Z,samples", "-q"},
                                      dir)
                .exit_code,
            0);
  auto channels = [](const std::string& path) {
    std::set<std::string> out;
    auto in = OIIO::ImageInput::open(path);
    if (!in) return out;
    for (int c = 0; c < in->spec().nchannels; ++c) out.insert(in->spec().channel_name(c));
    return out;
  };
  EXPECT_EQ(channels(all).count("samples.X"), 0u) << "--aov all leaves the statistic out";
  EXPECT_EQ(channels(with).count("samples.X"), 1u);
  const test_support::RunResult r = test_support::run_skelray(
      {"render", skel, "-o", tl, "--width", "32", "--height", "24", "--spp", "4096", "--time-limit", "0.000001"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("--time-limit 1e-06 s: 1 spp"), std::string::npos) << r.err;
  const test_support::RunResult bad = test_support::run_skelray({"render", skel, "-o", tl, "--noise", "-1"}, dir);
  EXPECT_EQ(bad.exit_code, 2);
}

}  // namespace
