// Tests of --denoise through the render: the film's squared luminance against
// one-sample renders, its variance against the spread over seeds, the filtered
// film against a converged reference (overall and at joints' edges), the EXR's
// noisy and variance layers, and the same pixels on any thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "scene/camera.h"
#include "scene/embree_scene.h"
#include "scene/materials.h"
#include "skel/forward_kinematics.h"
#include "tests/embree_support.h"
#include "tests/test_support.h"
#include "tracer/cli/bench_support.h"
#include "tracer/kernel/denoise.h"
#include "tracer/kernel/render.h"

namespace {

using Setup = test_support::RenderScene;
using test_support::TempDir;

std::unique_ptr<Setup> setup(const char* file, int w, int h) {
  std::optional<skel::Skeleton> sk = test_support::load_sample(file);
  if (!sk) return nullptr;
  return test_support::make_three_quarter_scene(std::move(*sk), w, h);
}

tracer::RenderSettings settings(int w, int h, int spp, uint32_t seed = 0) {
  tracer::RenderSettings st;
  st.width = w;
  st.height = h;
  st.spp = spp;
  st.seed = seed;
  st.threads = 2;
  st.aovs = true;
  st.variance = true;
  return st;
}

float lum(const glm::vec4& c) { return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b; }

TEST(DenoiseRender, TheFilmKeepsTheMeanOfEachSamplesSquaredLuminance) {
  // Sample i alone is what a render of sample_count 1 from first_sample i
  // holds: the mean of those squares is what the full render's lum_sq says.
  auto s = setup("test.skel", 40, 32);
  ASSERT_TRUE(s);
  const int spp = 8;
  tracer::RenderStats stats;
  tracer::RenderSettings st = settings(40, 32, spp);
  const tracer::Film full = tracer::render(s->view, st, stats);
  ASSERT_EQ(full.lum_sq.size(), full.rgba.size());
  std::vector<double> squares(full.rgba.size(), 0.0);
  for (int i = 0; i < spp; ++i) {
    st.first_sample = i;
    st.sample_count = 1;
    const tracer::Film one = tracer::render(s->view, st, stats);
    for (size_t p = 0; p < one.rgba.size(); ++p) squares[p] += double(lum(one.rgba[p])) * lum(one.rgba[p]);
  }
  for (size_t p = 0; p < full.rgba.size(); ++p) {
    ASSERT_EQ(full.samples[p], float(spp));
    ASSERT_NEAR(full.lum_sq[p], squares[p] / spp, 1e-5 * std::max(1.0, squares[p])) << "pixel " << p;
  }
}

TEST(DenoiseRender, TheVarianceOfTheMeanMatchesTheSpreadOverSeeds) {
  // With independent random points (Sobol's stratified points spread less
  // than independent ones, so less than their samples' variance says), the
  // variance of a pixel's mean over many seeds is what one render predicts.
  auto s = setup("test.skel", 48, 32);
  ASSERT_TRUE(s);
  const int seeds = 48, spp = 4;
  const size_t pixels = 48 * 32;
  std::vector<double> sum(pixels, 0), sum_sq(pixels, 0), predicted(pixels, 0);
  for (int seed = 0; seed < seeds; ++seed) {
    tracer::RenderSettings st = settings(48, 32, spp, uint32_t(seed) * 7919u + 1u);
    st.random_sampling = true;
    tracer::RenderStats stats;
    const tracer::Film f = tracer::render(s->view, st, stats);
    std::vector<float> v;
    tracer::film_variance(f, v);
    for (size_t p = 0; p < pixels; ++p) {
      const double l = lum(f.rgba[p]);
      sum[p] += l;
      sum_sq[p] += l * l;
      predicted[p] += v[p];
    }
  }
  double observed_total = 0, predicted_total = 0;
  for (size_t p = 0; p < pixels; ++p) {
    const double mean = sum[p] / seeds;
    observed_total += (sum_sq[p] / seeds - mean * mean) * seeds / (seeds - 1);
    predicted_total += predicted[p] / seeds;
  }
  ASSERT_GT(predicted_total, 0);
  // Summed over 1536 pixels of 48 renders each, both sums are within a few
  // per cent of the true total; 15 % leaves room for the pixels whose few
  // bright samples dominate.
  EXPECT_NEAR(observed_total / predicted_total, 1.0, 0.15)
      << "observed " << observed_total << ", predicted " << predicted_total;
}

// The error of raw and denoised `spp`-sample films of `file` against a
// 1024-sample reference: over the image, and within two pixels of a joint's edge.
struct Errors {
  double raw = 0, denoised = 0, raw_edge = 0, denoised_edge = 0, raw_inner = 0, denoised_inner = 0;
};

Errors errors_at(const Setup& s, const tracer::Film& reference, int spp) {
  tracer::RenderStats stats;
  tracer::Film f = tracer::render(s.view, settings(reference.width, reference.height, spp, 99), stats);
  const tracer::Film raw = f;
  tracer::DenoiseBuffers buffers;
  std::string error;
  EXPECT_TRUE(tracer::denoise_film(f, tracer::render_denoise_params(), buffers, error)) << error;
  EXPECT_EQ(f.noisy, raw.rgba) << "the colour as rendered is kept";
  // The benchmark's measures (bench --convergence --denoise).
  const std::vector<bool> edge = tracer::joint_edge_pixels(reference, 2);
  std::vector<bool> inner(edge.size());
  for (size_t i = 0; i < edge.size(); ++i) inner[i] = !edge[i];
  Errors e;
  e.raw = tracer::rgb_rmse(raw, reference);
  e.denoised = tracer::rgb_rmse(f, reference);
  e.raw_edge = tracer::rgb_rmse(raw, reference, edge);
  e.denoised_edge = tracer::rgb_rmse(f, reference, edge);
  e.raw_inner = tracer::rgb_rmse(raw, reference, inner);
  e.denoised_inner = tracer::rgb_rmse(f, reference, inner);
  std::printf("%d spp: raw %.5f denoised %.5f; within 2 px of a joint's edge raw %.5f denoised %.5f; elsewhere raw "
              "%.5f denoised %.5f\n",
              spp, e.raw, e.denoised, e.raw_edge, e.denoised_edge, e.raw_inner, e.denoised_inner);
  return e;
}

TEST(DenoiseRender, ADenoisedFilmIsCloserToTheReferenceAwayFromEdgesAndNoWorseAtThemAtFewSamples) {
  // What the filter achieves on these scenes (see the README's Denoising
  // section): Sobol's samples leave little noise at 16 spp and the small
  // images are mostly edges, so the gains are at few samples and away from
  // the joints' edges; at the edges the mixed pixels are kept as rendered.
  for (const char* file : {"test.skel", "dragon.skel"}) {
    const int W = 192, H = 108;
    auto s = setup(file, W, H);
    ASSERT_TRUE(s) << file;
    tracer::RenderStats stats;
    const tracer::Film reference = tracer::render(s->view, settings(W, H, 1024, 7), stats);
    std::printf("%s, %dx%d, against 1024 spp:\n", file, W, H);
    const Errors at4 = errors_at(*s, reference, 4), at16 = errors_at(*s, reference, 16);
    EXPECT_LT(at4.denoised_inner, 0.7 * at4.raw_inner) << file;
    EXPECT_LT(at16.denoised_inner, 0.85 * at16.raw_inner) << file;
    EXPECT_LT(at4.denoised, 0.85 * at4.raw) << file;
    EXPECT_LT(at16.denoised, at16.raw) << file;
    // At the edges: no worse at 4 spp, and within 10 % at 16 (mixed pixels
    // stay near how they were rendered, their neighbours are filtered).
    EXPECT_LT(at4.denoised_edge, at4.raw_edge) << file;
    EXPECT_LT(at16.denoised_edge, 1.1 * at16.raw_edge) << file;
  }
}

TEST(DenoiseRender, AFilmWithoutGuidesOrVarianceIsRefusedAndLeftAsItIs) {
  auto s = setup("test.skel", 16, 16);
  ASSERT_TRUE(s);
  tracer::RenderStats stats;
  tracer::RenderSettings st = settings(16, 16, 4);
  st.aovs = false;
  tracer::Film f = tracer::render(s->view, st, stats);
  const std::vector<glm::vec4> before = f.rgba;
  tracer::DenoiseBuffers buffers;
  std::string error;
  EXPECT_FALSE(tracer::denoise_film(f, tracer::render_denoise_params(), buffers, error));
  EXPECT_NE(error.find("guides"), std::string::npos) << error;
  EXPECT_EQ(f.rgba, before);
  EXPECT_TRUE(f.noisy.empty());
  st.aovs = true;
  st.variance = false;
  f = tracer::render(s->view, st, stats);
  EXPECT_FALSE(tracer::denoise_film(f, tracer::render_denoise_params(), buffers, error));
  EXPECT_NE(error.find("variance"), std::string::npos) << error;
}

TEST(DenoiseRender, WithoutDenoiseTheBeautyIsTheSameBitsWithOrWithoutVariance) {
  // Keeping the squared luminance moves the render off its fast path; the
  // colour it sums must not change.
  auto s = setup("dragon.skel", 64, 40);
  ASSERT_TRUE(s);
  tracer::RenderStats stats;
  tracer::RenderSettings st = settings(64, 40, 8);
  st.aovs = false;
  st.variance = false;
  const tracer::Film plain = tracer::render(s->view, st, stats);
  st.variance = true;
  const tracer::Film kept = tracer::render(s->view, st, stats);
  EXPECT_EQ(plain.rgba, kept.rgba);
}

// ---- edge refinement ---------------------------------------------------------------

// Whether any pixel within 2 of (x, y) has another centre-ray joint ID.
bool near_joint_edge(const tracer::Film& f, int x, int y) {
  for (int qy = std::max(y - 2, 0); qy <= std::min(y + 2, f.height - 1); ++qy)
    for (int qx = std::max(x - 2, 0); qx <= std::min(x + 2, f.width - 1); ++qx)
      if (f.joint_id[f.index(qx, qy)] != f.joint_id[f.index(x, y)]) return true;
  return false;
}

TEST(EdgeRefinement, TheBandTakesEdgeSppAndTheRestIsTheSameBitsAsWithout) {
  // dragon.skel: many joints' edges over the ground and over each other.
  auto s = setup("dragon.skel", 96, 64);
  ASSERT_TRUE(s);
  tracer::RenderStats stats;
  const tracer::RenderSettings plain_st = settings(96, 64, 8, 5);
  tracer::RenderSettings st = plain_st;
  st.edge_spp = 64;
  const tracer::Film plain = tracer::render(s->view, plain_st, stats);
  const tracer::Film refined = tracer::render(s->view, st, stats);
  EXPECT_EQ(refined.base_samples, 8u);
  EXPECT_EQ(plain.base_samples, 0u);
  EXPECT_EQ(refined.joint_id, plain.joint_id) << "the same centre rays";
  int band = 0, kept = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 96; ++x) {
      const size_t i = refined.index(x, y);
      const float n = refined.samples[i];
      if (near_joint_edge(refined, x, y)) {
        ASSERT_EQ(n, 64.0f) << x << "," << y;
      }
      ASSERT_TRUE(n == 8.0f || n == 64.0f) << x << "," << y;
      if (n == 64.0f) {
        ++band;
        continue;
      }
      // Its own samples met one surface, and none within 2 changes ID.
      ASSERT_EQ(refined.crypto[0][i * tracer::kCryptoRanks + 1].coverage, 0.0f) << x << "," << y;
      ASSERT_EQ(refined.rgba[i], plain.rgba[i]) << x << "," << y;
      ASSERT_EQ(refined.rgb_half[i], plain.rgb_half[i]) << x << "," << y;
      ++kept;
    }
  EXPECT_GT(band, 96 * 64 / 10);
  EXPECT_GT(kept, 96 * 64 / 3);
  EXPECT_EQ(stats.samples, uint64_t(band) * 64 + uint64_t(kept) * 8);
}

TEST(EdgeRefinement, TheBandComesCloserToTheReference) {
  // The band's 64 samples are all 64 points of the sequence: its error is
  // a plain 64-spp render's, below the 8-spp one's by about 4^0.5 or more.
  auto s = setup("dragon.skel", 96, 64);
  ASSERT_TRUE(s);
  tracer::RenderStats stats;
  tracer::RenderSettings st = settings(96, 64, 8, 5);
  const tracer::Film reference = tracer::render(s->view, settings(96, 64, 2048, 77), stats);
  const tracer::Film plain = tracer::render(s->view, st, stats);
  st.edge_spp = 64;
  const tracer::Film refined = tracer::render(s->view, st, stats);
  tracer::RenderSettings st64 = settings(96, 64, 64, 5);
  const tracer::Film plain64 = tracer::render(s->view, st64, stats);
  std::vector<bool> band(refined.rgba.size());
  for (size_t i = 0; i < band.size(); ++i) band[i] = refined.samples[i] == 64.0f;
  const double e8 = tracer::rgb_rmse(plain, reference, band), e = tracer::rgb_rmse(refined, reference, band),
               e64 = tracer::rgb_rmse(plain64, reference, band);
  std::printf("band RMSE: 8 spp %.5f, refined to 64 %.5f, plain 64 %.5f\n", e8, e, e64);
  EXPECT_LT(e, e8 / 2);
  EXPECT_NEAR(e, e64, 0.15 * e64);
}

TEST(EdgeRefinement, SameBitsOnOneThreadAndThree) {
  auto s = setup("dragon.skel", 80, 56);
  ASSERT_TRUE(s);
  tracer::RenderStats stats;
  tracer::RenderSettings st = settings(80, 56, 4, 3);
  st.edge_spp = 32;
  st.threads = 1;
  const tracer::Film one = tracer::render(s->view, st, stats);
  st.threads = 3;
  const tracer::Film three = tracer::render(s->view, st, stats);
  EXPECT_EQ(one.rgba, three.rgba);
  EXPECT_EQ(one.samples, three.samples);
}

TEST(EdgeRefinement, IsOffBelowTwiceSppAdaptiveInPassesOrWithoutAovs) {
  auto s = setup("test.skel", 48, 32);
  ASSERT_TRUE(s);
  tracer::RenderStats stats;
  auto all_took = [](const tracer::Film& f, float n) {
    return std::all_of(f.samples.begin(), f.samples.end(), [&](float v) { return v == n; });
  };
  tracer::RenderSettings st = settings(48, 32, 8, 1);
  st.edge_spp = 15;  // below 2 x 8
  EXPECT_TRUE(all_took(tracer::render(s->view, st, stats), 8.0f));
  st.edge_spp = 64;
  st.first_sample = 0;
  st.sample_count = 4;  // a pass of the view
  EXPECT_TRUE(all_took(tracer::render(s->view, st, stats), 4.0f));
  st.sample_count = 0;
  st.aovs = false;  // no joint IDs to find the band by
  st.variance = false;
  const tracer::Film no_aovs = tracer::render(s->view, st, stats);
  EXPECT_TRUE(no_aovs.samples.empty());
  EXPECT_EQ(stats.samples, uint64_t(48 * 32 * 8));
  st.aovs = true;
  st.noise = 0.5f;  // adaptive: its own rounds
  for (float n : tracer::render(s->view, st, stats).samples) EXPECT_LE(n, 8.0f);
}

// ---- through the command line ------------------------------------------------------

TEST(DenoiseCli, TheExrKeepsTheRawColourAndTheVarianceBesideTheDenoisedBeauty) {
  TempDir dir("denoise_exr");
  const std::vector<std::string> common = {"render", test_support::data_file("test.skel"), "--width", "64",
                                           "--height", "40", "--spp", "8", "--quiet"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = common;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  ASSERT_EQ(test_support::run_skelray(with({"-o", dir.file("plain.exr"), "--aov", "none"}), dir).exit_code, 0);
  ASSERT_EQ(test_support::run_skelray(with({"-o", dir.file("dn.exr"), "--denoise", "--aov", "samples,jointId"}), dir)
                .exit_code,
            0);
  const std::vector<std::string> flat_args = {"-o", dir.file("flat.exr"), "--denoise", "--edge-spp", "0", "--aov", "none"};
  ASSERT_EQ(test_support::run_skelray(with(flat_args), dir).exit_code, 0);
  const test_support::Exr plain = test_support::read_exr(dir.file("plain.exr"));
  const test_support::Exr dn = test_support::read_exr(dir.file("dn.exr"));
  const test_support::Exr flat = test_support::read_exr(dir.file("flat.exr"));
  ASSERT_TRUE(plain.ok && dn.ok && flat.ok);
  for (const char* name : {"R", "G", "B", "A", "noisy.R", "noisy.G", "noisy.B", "variance.Y"})
    ASSERT_TRUE(dn.has(name) && flat.has(name)) << name;
  EXPECT_FALSE(plain.has("noisy.R"));
  EXPECT_EQ(dn.format("noisy.R"), OIIO::TypeDesc::HALF) << "as the beauty";
  EXPECT_EQ(dn.format("variance.Y"), OIIO::TypeDesc::FLOAT);
  // The edge band: the pixels within 2 of a change of the joint ID took
  // 8 x 8 samples (the default --edge-spp), all others 8.
  auto near_edge = [&](int x, int y) {
    for (int qy = std::max(y - 2, 0); qy <= std::min(y + 2, 39); ++qy)
      for (int qx = std::max(x - 2, 0); qx <= std::min(x + 2, 63); ++qx)
        if (dn.at(qx, qy, "jointId.X") != dn.at(x, y, "jointId.X")) return true;
    return false;
  };
  int changed = 0, band = 0;
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 64; ++x) {
      const float samples = dn.at(x, y, "samples.X");
      if (near_edge(x, y)) {
        ASSERT_EQ(samples, 64.0f) << x << "," << y;
      } else {
        ASSERT_TRUE(samples == 8.0f || samples == 64.0f) << x << "," << y << ": " << samples;
      }
      band += samples == 64.0f;
      for (int c = 0; c < 3; ++c) {
        const std::string ch(1, "RGB"[c]);
        // The same samples as the render without --denoise, bit for bit,
        // but in the band; everywhere with --edge-spp 0.
        if (samples == 8.0f) {
          ASSERT_EQ(dn.at(x, y, "noisy." + ch), plain.at(x, y, ch)) << x << "," << y;
        }
        ASSERT_EQ(flat.at(x, y, "noisy." + ch), plain.at(x, y, ch)) << x << "," << y;
        changed += flat.at(x, y, ch) != plain.at(x, y, ch);
      }
      ASSERT_EQ(dn.at(x, y, "A"), plain.at(x, y, "A")) << "alpha passes through";
      const float v = dn.at(x, y, "variance.Y");
      ASSERT_TRUE(std::isfinite(v) && v >= 0) << x << "," << y;
    }
  EXPECT_GT(band, 64) << "test.skel's joints have edges in view";
  EXPECT_LT(band, 64 * 40 / 2);
  EXPECT_GT(changed, 64 * 40 / 4) << "the beauty is the filtered colour";
  // OpenEXR's own reader lists the layers by those names and types
  // ("    noisy.R, 16-bit floating-point, sampling 1 1"), with the time
  // the filter took.
  const test_support::RunResult hdr = test_support::run_program("exrheader", {dir.file("dn.exr")}, dir);
  if (hdr.exit_code == 127) GTEST_SKIP() << "exrheader is not installed (Debian package openexr)";
  ASSERT_EQ(hdr.exit_code, 0) << hdr.err;
  for (const char* c : {"noisy.R", "noisy.G", "noisy.B"})
    EXPECT_NE(hdr.out.find(std::string("    ") + c + ", 16-bit floating-point"), std::string::npos) << c;
  EXPECT_NE(hdr.out.find("    variance.Y, 32-bit floating-point"), std::string::npos) << hdr.out;
  EXPECT_NE(hdr.out.find("skelray/denoiseTime"), std::string::npos) << hdr.out;
}

TEST(DenoiseCli, AnEdgeSppOutOfRangeIsRefusedBeforeAnythingIsWritten) {
  TempDir dir("denoise_edge_spp");
  for (const char* bad : {"-2", "1048577"}) {
    const test_support::RunResult r = test_support::run_skelray(
        {"render", test_support::data_file("test.skel"), "-o", dir.file("x.png"), "--denoise", "--edge-spp", bad}, dir);
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_NE(r.err.find("--edge-spp must be -1 (8 x --spp), 0 (none) or a sample count"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.file("x.png")));
  }
  // Below twice --spp the band would take no sample more: refused, not ignored.
  const test_support::RunResult r = test_support::run_skelray(
      {"render", test_support::data_file("test.skel"), "-o", dir.file("x.png"), "--denoise", "--spp", "16",
       "--edge-spp", "20"},
      dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--edge-spp must be 0 (none) or at least twice --spp (32), found 20"), std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.png")));
}

TEST(DenoiseCli, DenoisedPixelsAreTheSameOnAnyThreadCount) {
  TempDir dir("denoise_threads");
  for (const char* ext : {".png", ".exr"}) {
    std::string files[2];
    for (int t = 0; t < 2; ++t) {
      files[t] = dir.file(std::string("t") + std::to_string(t) + ext);
      ASSERT_EQ(test_support::run_skelray({"render", test_support::data_file("dragon.skel"), "-o", files[t], "--width",
                                           "96", "--height", "64", "--spp", "4", "--denoise", "--threads",
                                           t == 0 ? "1" : "3", "--quiet"},
                                          dir)
                    .exit_code,
                0);
    }
    const test_support::Image a = test_support::read_image(files[0]), b = test_support::read_image(files[1]);
    ASSERT_TRUE(a.ok && b.ok);
    EXPECT_EQ(a.pixels, b.pixels) << ext;
  }
}

TEST(DenoiseCli, ASequenceDenoisesEveryFrameAndSaysSo) {
  TempDir dir("denoise_sequence");
  const test_support::RunResult r =
      test_support::run_skelray({"render", test_support::data_file("test.skel"), "-o", dir.file("f_####.exr"),
                                 "--turntable", "3", "--width", "32", "--height", "24", "--spp", "4", "--denoise"},
                                dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (int f = 0; f < 3; ++f) {  // turntable frames count from 0
    char name[32];
    std::snprintf(name, sizeof name, "f_%04d.exr", f);
    const test_support::Exr e = test_support::read_exr(dir.file(name));
    ASSERT_TRUE(e.ok) << name;
    EXPECT_TRUE(e.has("noisy.R") && e.has("variance.Y")) << name;
  }
  EXPECT_NE(r.err.find("denoised in"), std::string::npos) << r.err;
}

}  // namespace
