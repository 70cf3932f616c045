// Tests of the denoiser on hand-made images: edges kept, flat fields smoothed, guides obeyed, thread counts alike.
#include "tracer/kernel/denoise.h"

#include <gtest/gtest.h>

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "tracer/kernel/film.h"
#include "tracer/kernel/hash.h"

namespace {

using tracer::DenoiseInput;
using tracer::DenoiseParams;

// A hand-made film: colour, variance and every guide, all pixels one
// surface facing the camera at depth 5 with albedo 1 until a test says
// otherwise.
struct TestImage {
  int width = 0, height = 0;
  std::vector<glm::vec4> rgba;
  std::vector<float> variance;
  std::vector<glm::vec3> albedo, normal;
  std::vector<float> depth, joint_id;
  // Each half's mean (sample_pixel_halves), for the choice of levels.
  std::vector<glm::vec3> half_a, half_b;
  std::vector<float> half_share, samples;

  TestImage(int w, int h)
      : width(w),
        height(h),
        rgba(size_t(w) * h, glm::vec4(0, 0, 0, 1)),
        variance(size_t(w) * h, 0.0f),
        albedo(size_t(w) * h, glm::vec3(1)),
        normal(size_t(w) * h, glm::vec3(0, 0, 1)),
        depth(size_t(w) * h, 5.0f),
        joint_id(size_t(w) * h, 0.0f) {}
  size_t at(int x, int y) const { return size_t(y) * size_t(width) + size_t(x); }
  DenoiseInput input() const {
    DenoiseInput in{width, height, rgba, variance, albedo, normal, depth, joint_id};
    in.half_a = half_a;
    in.half_b = half_b;
    in.half_share = half_share;
    in.samples = samples;
    return in;
  }
};

// A uniform number in [0, 1) from (seed, index): the same on every machine.
double uniform(uint32_t seed, uint32_t index) {
  return (tracer::hash_words(seed, index, 0x9e37u, 0x79b9u) >> 8) * (1.0 / 16777216.0);
}

// A standard normal number (Box-Muller) from (seed, index).
double gaussian(uint32_t seed, uint32_t index) {
  const double u1 = 1.0 - uniform(seed, 2 * index), u2 = uniform(seed, 2 * index + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

// Sets pixel i to the mean of `samples` grey samples of true value `truth`
// and spread `sigma` each, its variance estimated from those samples (as a
// render would keep their sums), so the variance input is itself noisy.
void sample_pixel(TestImage& im, size_t i, float truth, float sigma, int samples, uint32_t seed) {
  double sum = 0, sum_sq = 0;
  for (int s = 0; s < samples; ++s) {
    const double v = truth + sigma * gaussian(seed, uint32_t(i * samples + s));
    sum += v;
    sum_sq += v * v;
  }
  const float mean = float(sum / samples);
  im.rgba[i] = glm::vec4(mean, mean, mean, 1.0f);
  im.variance[i] = tracer::variance_of_mean(sum, sum_sq, samples);
}

// sample_pixel, and the means of the first and the second half of those
// samples kept as a render keeps them (rgb_half).
void sample_pixel_halves(TestImage& im, size_t i, float truth, float sigma, int samples, uint32_t seed) {
  const size_t n = im.rgba.size();
  im.half_a.resize(n);
  im.half_b.resize(n);
  im.half_share.resize(n, 0.5f);
  double sum[2] = {0, 0}, sum_sq = 0;
  for (int s = 0; s < samples; ++s) {
    const double v = truth + sigma * gaussian(seed, uint32_t(i * samples + s));
    sum[s < samples / 2] += v;
    sum_sq += v * v;
  }
  const float mean = float((sum[0] + sum[1]) / samples);
  im.rgba[i] = glm::vec4(mean, mean, mean, 1.0f);
  im.variance[i] = tracer::variance_of_mean(sum[0] + sum[1], sum_sq, samples);
  im.half_a[i] = glm::vec3(float(sum[1] / (samples / 2)));
  im.half_b[i] = glm::vec3(float(sum[0] / (samples - samples / 2)));
}

// The choice of levels as --denoise makes it.
DenoiseParams choosing() {
  DenoiseParams p;
  p.select_radius = 3;
  return p;
}

std::vector<glm::vec4> run(const TestImage& im, const DenoiseParams& params = {}) {
  std::vector<glm::vec4> out;
  std::string error;
  EXPECT_TRUE(tracer::denoise(im.input(), params, out, error)) << error;
  return out;
}

// Root mean square of (r - truth) over the pixels `keep` selects.
double rmse(const std::vector<glm::vec4>& px, const TestImage& im, const std::function<float(int, int)>& truth) {
  double sum = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const double d = px[im.at(x, y)].r - truth(x, y);
      sum += d * d;
    }
  return std::sqrt(sum / (double(im.width) * im.height));
}

// --- variance_of_mean ---

TEST(VarianceOfMean, MatchesTheUnbiasedSampleVarianceOverN) {
  // Samples 1, 2, 3, 4: mean 2.5, squared deviations 2.25 + 0.25 + 0.25 +
  // 2.25 = 5, unbiased variance 5 / 3, that of the mean 5 / 12.
  EXPECT_NEAR(tracer::variance_of_mean(10, 30, 4), 5.0 / 12.0, 1e-7);
  // Two samples 0 and 1: variance 1/2, of the mean 1/4.
  EXPECT_NEAR(tracer::variance_of_mean(1, 1, 2), 0.25, 1e-7);
}

TEST(VarianceOfMean, IsZeroForOneSampleNoneOrEqualSamples) {
  EXPECT_EQ(tracer::variance_of_mean(0.7, 0.49, 1), 0.0f);
  EXPECT_EQ(tracer::variance_of_mean(0, 0, 0), 0.0f);
  // Eight samples of 0.1 summed in float: rounding may make sum_sq / n a
  // little less than mean²; the result is clamped, never negative.
  float sum = 0, sum_sq = 0;
  for (int i = 0; i < 8; ++i) {
    sum += 0.1f;
    sum_sq += 0.1f * 0.1f;
  }
  EXPECT_GE(tracer::variance_of_mean(sum, sum_sq, 8), 0.0f);
  EXPECT_LT(tracer::variance_of_mean(sum, sum_sq, 8), 1e-8f);
}

TEST(VarianceOfMean, FillsEveryPixel) {
  const std::vector<float> sum = {10, 1, 3}, sum_sq = {30, 1, 9}, n = {4, 2, 1};
  std::vector<float> out(3, -1.0f);
  tracer::variance_of_mean(sum, sum_sq, n, out);
  EXPECT_NEAR(out[0], 5.0 / 12.0, 1e-7);
  EXPECT_NEAR(out[1], 0.25, 1e-7);
  EXPECT_EQ(out[2], 0.0f);
}

// --- edges ---

// A step from 0.2 (x < 48) to 0.8 under noise of 0.3 per pixel (a mean of
// 16 samples of spread 1.2): the step is two of the noise's standard
// deviations, so colour alone cannot find it. `split` makes the guides
// show it (or not).
TestImage noisy_step(const std::function<void(TestImage&, int x, int y, bool left)>& split, float spread = 1.2f) {
  TestImage im(96, 48);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const bool left = x < 48;
      sample_pixel(im, im.at(x, y), left ? 0.2f : 0.8f, spread, 16, 11);
      split(im, x, y, left);
    }
  return im;
}

// How a filtered step came out: the largest pixel left of the edge and the
// smallest right of it; over the pixels two or more from the edge, the
// largest error of a pixel and of a column's mean (a blur across the edge
// shifts the columns beside it), and the raw image's largest error there.
struct StepResult {
  float left_max = -1e9f, right_min = 1e9f;
  float pixel_error = 0, column_error = 0, raw_pixel_error = 0;
};

StepResult measure_step(const TestImage& im, const std::vector<glm::vec4>& out) {
  StepResult r;
  for (int x = 0; x < im.width; ++x) {
    const bool left = x < 48, far = x <= 45 || x >= 50;
    const float truth = left ? 0.2f : 0.8f;
    double column = 0;
    for (int y = 0; y < im.height; ++y) {
      const float v = out[im.at(x, y)].r;
      column += v;
      if (left) r.left_max = std::max(r.left_max, v);
      else r.right_min = std::min(r.right_min, v);
      if (far) {
        r.pixel_error = std::max(r.pixel_error, std::abs(v - truth));
        r.raw_pixel_error = std::max(r.raw_pixel_error, std::abs(im.rgba[im.at(x, y)].r - truth));
      }
    }
    if (far) r.column_error = std::max(r.column_error, float(std::abs(column / im.height - truth)));
  }
  return r;
}

// The step kept: no pixel past the midpoint 0.5 on either side; two or more
// pixels from the edge every column's mean within 0.03 of its side's value
// and every pixel within 0.12 (the raw noise's extremes are about 1.2).
void expect_step_kept(const TestImage& im) {
  const StepResult r = measure_step(im, run(im));
  EXPECT_LT(r.left_max, 0.5f);
  EXPECT_GT(r.right_min, 0.5f);
  EXPECT_LT(r.column_error, 0.03f);
  EXPECT_LT(r.pixel_error, 0.12f);
  EXPECT_GT(r.raw_pixel_error, 0.8f);  // the input was as noisy as said
}

TEST(Denoise, StepEdgeShownByJointIdsStaysAStep) {
  expect_step_kept(noisy_step([](TestImage& t, int x, int y, bool left) { t.joint_id[t.at(x, y)] = left ? 3 : 4; }));
}

TEST(Denoise, StepEdgeShownByNormalsStaysAStep) {
  // One joint; the right side faces the camera, the left side faces x
  // (n · n = 0: a crease).
  expect_step_kept(noisy_step([](TestImage& t, int x, int y, bool left) {
    if (left) t.normal[t.at(x, y)] = glm::vec3(1, 0, 0);
  }));
}

TEST(Denoise, StepEdgeShownByDepthStaysAStep) {
  // One joint, one normal; the left side is a surface behind the right.
  expect_step_kept(noisy_step([](TestImage& t, int x, int y, bool left) {
    if (left) t.depth[t.at(x, y)] = 9.0f;
  }));
}

TEST(Denoise, StepEdgeTheGuidesDoNotShowIsBlurred) {
  // The control: with every guide alike on both sides the same step is
  // blurred across, so the tests above see a filter that ignores a guide.
  const TestImage im = noisy_step([](TestImage&, int, int, bool) {});
  const StepResult r = measure_step(im, run(im));
  EXPECT_TRUE(r.left_max > 0.5f || r.right_min < 0.5f || r.column_error > 0.03f)
      << r.left_max << " " << r.right_min << " " << r.column_error;
}

// --- the choice of each pixel's level from the two halves ---

// A shadow's edge from 0.2 to 0.8, in the colour only (no guide shows
// it), under noise of 0.05 per pixel, the halves kept, and the variance
// input 25 times the noise's: as the samples' spread overstates the error
// of a stratified mean, so the colour weight takes the step for noise.
TestImage overstated_shadow() {
  TestImage im(96, 48);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      sample_pixel_halves(im, im.at(x, y), x < 48 ? 0.2f : 0.8f, 0.2f, 16, 11);
      im.variance[im.at(x, y)] *= 25.0f;
    }
  return im;
}

// The largest error of a column's mean over the four columns beside the edge
// (x = 46..49), where a blur across the edge moves the means toward 0.5.
float edge_column_error(const TestImage& im, const std::vector<glm::vec4>& out) {
  float worst = 0;
  for (int x = 46; x < 50; ++x) {
    double column = 0;
    for (int y = 0; y < im.height; ++y) column += out[im.at(x, y)].r;
    worst = std::max(worst, float(std::abs(column / im.height - (x < 48 ? 0.2 : 0.8))));
  }
  return worst;
}

TEST(Denoise, ChosenLevelsStopShortOfAShadowTheVarianceHides) {
  // Without the choice every pixel takes the last level and the means
  // beside the edge move toward 0.5; with it, the error of each level
  // against the other half (which carries the true noise) grows with the
  // level there, so those pixels stop short, while far from the edge the
  // field is still smoothed.
  const TestImage im = overstated_shadow();
  const auto blurred = run(im), chosen = run(im, choosing());
  const float blur = edge_column_error(im, blurred), kept = edge_column_error(im, chosen);
  EXPECT_GT(blur, 0.08f) << "the control blurs";
  EXPECT_LT(kept, blur / 2) << "blurred " << blur << ", chosen " << kept;
  double raw = 0, far = 0, count = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      if (x > 36 && x < 60) continue;  // 12 or more from the edge
      const float truth = x < 48 ? 0.2f : 0.8f;
      raw += std::pow(im.rgba[im.at(x, y)].r - truth, 2);
      far += std::pow(chosen[im.at(x, y)].r - truth, 2);
      count += 1;
    }
  EXPECT_LT(std::sqrt(far / count), std::sqrt(raw / count) / 3) << "the flat parts are filtered";
}

// A flat field of 0.5 filtered: its error below a quarter of the raw one
// (about 0.1), and its mean kept (no bias from the colour weight).
void expect_flat_field_smoothed(const TestImage& im, const std::vector<glm::vec4>& out) {
  const auto truth = [](int, int) { return 0.5f; };
  const double before = rmse(im.rgba, im, truth), after = rmse(out, im, truth);
  EXPECT_NEAR(before, 0.1, 0.005);
  EXPECT_LT(after, before / 4) << "before " << before << ", after " << after;
  double mean = 0;
  for (const glm::vec4& p : out) mean += p.r;
  EXPECT_NEAR(mean / double(out.size()), 0.5, 0.005);
}

TEST(Denoise, ChosenLevelsSmoothAFlatFieldAndKeepItsMean) {
  // A flat field: every level's error against the other half is its noise,
  // least at the last level nearly everywhere.
  TestImage im(128, 128);
  for (size_t i = 0; i < im.rgba.size(); ++i) sample_pixel_halves(im, i, 0.5f, 0.4f, 16, 7);
  expect_flat_field_smoothed(im, run(im, choosing()));
}

TEST(Denoise, PixelsOfMoreThanTheBaseSamplesAreKeptAsTheyCame) {
  // Edge refinement's band took more samples: it is passed through, and
  // the rest filtered.
  TestImage im(32, 16);
  im.samples.assign(im.rgba.size(), 16.0f);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      sample_pixel(im, im.at(x, y), 0.5f, 0.4f, 16, 5);
      if (x >= 14 && x < 18) im.samples[im.at(x, y)] = 128.0f;
    }
  DenoiseParams p;
  p.base_samples = 16;
  const auto out = run(im, p);
  int filtered = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const size_t i = im.at(x, y);
      if (x >= 14 && x < 18) {
        ASSERT_EQ(out[i], im.rgba[i]) << x << "," << y;
      } else {
        filtered += out[i] != im.rgba[i];
      }
    }
  EXPECT_GT(filtered, 28 * 16 * 9 / 10);
}

// --- flat fields ---

TEST(Denoise, FlatNoisyFieldConvergesToItsMean) {
  // 0.5 everywhere, each pixel the mean of 16 samples of spread 0.4: the
  // raw error is about 0.1; the filter must take it below a quarter of that
  // and keep the mean (no bias from the colour weight).
  TestImage im(128, 128);
  for (size_t i = 0; i < im.rgba.size(); ++i) sample_pixel(im, i, 0.5f, 0.4f, 16, 7);
  expect_flat_field_smoothed(im, run(im));
}

TEST(Denoise, SlantedSurfaceIsOneSurface) {
  // The depth slopes by 0.05 per pixel (the ground seen at an angle): the
  // depth weight follows the slope and still smooths the noise.
  TestImage im(96, 96);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      sample_pixel(im, im.at(x, y), 0.5f, 0.4f, 16, 8);
      im.depth[im.at(x, y)] = 2.0f + 0.05f * float(x) + 0.02f * float(y);
    }
  const auto truth = [](int, int) { return 0.5f; };
  EXPECT_LT(rmse(run(im), im, truth), rmse(im.rgba, im, truth) / 4);
}

// --- a pixel's own guides ---

// Columns of one pixel alternating between joints 1 (0.3) and 2 (0.7),
// each pixel's noise (0.3) larger than the difference, so colour cannot
// tell the two apart and only the joint IDs can.
TestImage interleaved(bool ids) {
  TestImage im(96, 96);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const size_t i = im.at(x, y);
      const bool odd = x % 2 == 1;
      sample_pixel(im, i, odd ? 0.7f : 0.3f, 1.2f, 16, 5);
      im.joint_id[i] = ids && odd ? 2.0f : 1.0f;
    }
  return im;
}

// The mean of the filtered red over the even (0.3) and odd (0.7) columns.
std::pair<double, double> column_means(const TestImage& im, const std::vector<glm::vec4>& out) {
  double even = 0, odd = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) (x % 2 ? odd : even) += out[im.at(x, y)].r;
  const double half = double(im.width / 2) * im.height;
  return {even / half, odd / half};
}

TEST(Denoise, OwnGuidesDecideNeighboursNotTheirColours) {
  const TestImage im = interleaved(true);
  const auto out = run(im);
  const auto [even, odd] = column_means(im, out);
  EXPECT_NEAR(even, 0.3, 0.01);
  EXPECT_NEAR(odd, 0.7, 0.01);
  // And each joint is smoothed among its own pixels.
  const auto truth = [](int x, int) { return x % 2 ? 0.7f : 0.3f; };
  EXPECT_LT(rmse(out, im, truth), rmse(im.rgba, im, truth) / 3);
}

TEST(Denoise, WithoutTheJointIdsTheInterleavedColumnsMix) {
  // The control: the same colours as one joint mix towards 0.5, so the
  // test above would see a filter that ignored the IDs.
  const TestImage im = interleaved(false);
  const auto [even, odd] = column_means(im, run(im));
  EXPECT_GT(even, 0.4);
  EXPECT_LT(odd, 0.6);
}

// --- clean images ---

TEST(Denoise, ZeroVarianceLeavesACleanImageUnchanged) {
  // Every pixel its own colour, albedo and coverage, all one surface: with
  // no noise the colour weight lets no neighbour in.
  TestImage im(40, 30);
  for (size_t i = 0; i < im.rgba.size(); ++i) {
    const uint32_t k = uint32_t(i) * 8;
    const float a = 0.25f + 0.75f * float(uniform(1, k));
    im.albedo[i] = a * glm::vec3(uniform(1, k + 1), uniform(1, k + 2), uniform(1, k + 3));
    im.rgba[i] = glm::vec4(a * glm::vec3(uniform(1, k + 4), uniform(1, k + 5), uniform(1, k + 6)), a);
  }
  const auto out = run(im);
  for (size_t i = 0; i < im.rgba.size(); ++i)
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(out[i][c], im.rgba[i][c], 1e-6f) << "pixel " << i << " channel " << c;
}

TEST(Denoise, SharpShadowEdgeWithLowVarianceStaysSharp) {
  // A shadow is in the colour only: every guide the same on both sides.
  // The colour weight alone keeps the edge where the variance says the
  // step (0.6) is far beyond the noise (0.01).
  TestImage im(64, 32);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) sample_pixel(im, im.at(x, y), x < 32 ? 0.8f : 0.2f, 0.04f, 16, 3);
  const auto out = run(im);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      ASSERT_NEAR(out[im.at(x, y)].r, x < 32 ? 0.8f : 0.2f, 0.03f) << "at " << x << "," << y;
}

TEST(Denoise, NoisyShadowEdgeBlursOnlyAtTheEdge) {
  // The same shadow under noise of 0.1 (the step is six times that): the
  // first level's colour weight lets some of the other side in, but the
  // variance is filtered along, so each later level's weight is narrower
  // than the last and the blur stays within a pixel of the edge.
  const TestImage im = noisy_step([](TestImage&, int, int, bool) {}, 0.4f);
  const StepResult r = measure_step(im, run(im));
  EXPECT_LT(r.column_error, 0.02f);
  EXPECT_LT(r.left_max, 0.5f);
  EXPECT_GT(r.right_min, 0.5f);
}

// 4-pixel checks of albedo 0.5 and 0.8 under light 1 whose noise (0.25 per
// pixel) is near the checks' contrast; with or without the albedo guide.
TestImage noisy_checks(bool albedo) {
  TestImage im(64, 64);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const size_t i = im.at(x, y);
      const float a = ((x / 4 + y / 4) % 2) ? 0.8f : 0.5f;
      sample_pixel(im, i, 1.0f, 1.0f, 16, 9);
      im.rgba[i] *= glm::vec4(a, a, a, 1);
      im.variance[i] *= a * a;
      im.albedo[i] = glm::vec3(a);
    }
  if (!albedo) im.albedo.clear();
  return im;
}

// The largest error of the mean over the 0.5 checks and over the 0.8 ones.
float check_mean_error(const TestImage& im, const std::vector<glm::vec4>& out) {
  double sum[2] = {0, 0}, count[2] = {0, 0};
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const int k = (x / 4 + y / 4) % 2;
      sum[k] += out[im.at(x, y)].r;
      count[k] += 1;
    }
  return float(std::max(std::abs(sum[0] / count[0] - 0.5), std::abs(sum[1] / count[1] - 0.8)));
}

TEST(Denoise, TextureInTheAlbedoIsKept) {
  // Dividing by the albedo filters the light only, which is flat, so the
  // checks come back sharp and clean.
  TestImage im = noisy_checks(true);
  const auto out = run(im);
  EXPECT_LT(check_mean_error(im, out), 0.01f);
  std::vector<float> truth(im.rgba.size());
  for (size_t i = 0; i < truth.size(); ++i) truth[i] = im.albedo[i].r;
  const auto at = [&](int x, int y) { return truth[im.at(x, y)]; };
  EXPECT_LT(rmse(out, im, at), rmse(im.rgba, im, at) / 4);
}

TEST(Denoise, WithoutTheAlbedoTheChecksBlur) {
  // The control: the same colours filtered as they are mix the checks.
  const TestImage im = noisy_checks(false);
  EXPECT_GT(check_mean_error(im, run(im)), 0.03f);
}

// --- coverage ---

TEST(Denoise, EmptyPixelsStayAndLendNothing) {
  // The left half covers nothing (alpha 0) but shows a bright sky, a
  // gradient; the right half is a noisy joint of 0.3 beside it, with no ID
  // to tell them apart: the sky stays bit for bit and none of it reaches
  // the joint.
  TestImage im(64, 32);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const size_t i = im.at(x, y);
      if (x < 32) {
        im.rgba[i] = glm::vec4(4.0f + 0.01f * float(x), 5.0f, 6.0f + 0.013f * float(y), 0.0f);
        im.variance[i] = 1.0f;
        im.albedo[i] = glm::vec3(0);
        im.normal[i] = glm::vec3(0);
        im.depth[i] = tracer::kDepthBackground;
      } else {
        sample_pixel(im, i, 0.3f, 0.2f, 16, 4);
      }
    }
  DenoiseParams no_ids;
  no_ids.match_joint = false;
  const auto out = run(im, no_ids);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const size_t i = im.at(x, y);
      if (x < 32) {
        ASSERT_EQ(std::memcmp(&out[i], &im.rgba[i], sizeof(glm::vec4)), 0) << "at " << x << "," << y;
      } else {
        ASSERT_NEAR(out[i].r, 0.3f, 0.05f) << "at " << x << "," << y;
        ASSERT_EQ(out[i].a, 1.0f);
      }
    }
}

TEST(Denoise, AlphaPassesThroughAndPartCoverageIsDividedOut) {
  // A joint of colour 0.6 whose pixels cover 1, 0.5 or 0.25 of their area
  // (premultiplied: colour and albedo scaled alike): alpha comes back as it
  // was, and each pixel's colour is its coverage times 0.6.
  TestImage im(48, 48);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const size_t i = im.at(x, y);
      const float cover = x % 3 == 0 ? 1.0f : x % 3 == 1 ? 0.5f : 0.25f;
      sample_pixel(im, i, 0.6f, 0.1f, 16, 6);
      im.rgba[i] *= cover;
      im.variance[i] *= cover * cover;
      im.albedo[i] = glm::vec3(cover);
    }
  const auto out = run(im);
  for (size_t i = 0; i < out.size(); ++i) {
    ASSERT_EQ(out[i].a, im.rgba[i].a);
    ASSERT_NEAR(out[i].r, 0.6f * im.rgba[i].a, 0.05f * im.rgba[i].a) << "pixel " << i;
  }
}

// --- determinism ---

TEST(Denoise, SameBitsOnOneThreadAndOnMany) {
  // An odd size, every guide varied: joints in blocks, normals and depths
  // that wander, variance and colour per pixel.
  TestImage im(97, 61);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const size_t i = im.at(x, y);
      const uint32_t k = uint32_t(i) * 4;
      sample_pixel(im, i, float(x) / 97.0f, 0.3f, 4, 2);
      im.rgba[i].g *= 0.5f;
      im.albedo[i] = glm::vec3(0.2f + 0.8f * float(uniform(3, k)));
      im.joint_id[i] = float((x / 20 + y / 15) % 4) - 2.0f;
      im.normal[i] = glm::normalize(glm::vec3(float(uniform(3, k + 1)) - 0.5f, float(uniform(3, k + 2)) - 0.5f, 1.0f));
      im.depth[i] = 3.0f + float(x + y) * 0.01f + 0.05f * float(uniform(3, k + 3));
    }
  for (int choose = 0; choose < 2; ++choose) {
    if (choose)  // the halves, each pixel's level chosen from them
      for (int y = 0; y < im.height; ++y)
        for (int x = 0; x < im.width; ++x) sample_pixel_halves(im, im.at(x, y), float(x) / 97.0f, 0.3f, 4, 2);
    const auto on = [&](int threads) {
      tbb::global_control allow(tbb::global_control::max_allowed_parallelism, size_t(threads));
      tbb::task_arena arena(threads);
      std::vector<glm::vec4> out;
      arena.execute([&] { out = run(im, choose ? choosing() : DenoiseParams{}); });
      return out;
    };
    const auto one = on(1);
    for (int threads : {2, 3, 8}) {
      const auto many = on(threads);
      ASSERT_EQ(many.size(), one.size());
      EXPECT_EQ(std::memcmp(many.data(), one.data(), one.size() * sizeof(glm::vec4)), 0)
          << threads << " threads, choosing " << choose;
    }
  }
}

TEST(Denoise, ReusedBuffersGiveTheSameBits) {
  // One DenoiseBuffers through calls of other sizes and guides: each result
  // is the fresh call's, bit for bit (nothing of the last call is read).
  TestImage big(50, 40), small(20, 10);
  for (size_t i = 0; i < big.rgba.size(); ++i) sample_pixel(big, i, 0.4f, 0.5f, 4, 21);
  for (size_t i = 0; i < small.rgba.size(); ++i) sample_pixel(small, i, 0.7f, 0.5f, 4, 22);
  DenoiseInput small_in = small.input();
  small_in.normal = {};
  small_in.albedo = {};
  tracer::DenoiseBuffers buffers;
  std::string error;
  for (const DenoiseInput& in : {big.input(), small_in, big.input()}) {
    std::vector<glm::vec4> fresh, reused;
    ASSERT_TRUE(tracer::denoise(in, {}, fresh, error)) << error;
    ASSERT_TRUE(tracer::denoise(in, {}, reused, error, buffers)) << error;
    ASSERT_EQ(fresh.size(), reused.size());
    EXPECT_EQ(std::memcmp(fresh.data(), reused.data(), fresh.size() * sizeof(glm::vec4)), 0);
  }
}

// --- refusals ---

TEST(Denoise, RefusesSpansOfTheWrongSizeAndBadParameters) {
  TestImage im(8, 4);
  std::vector<glm::vec4> out = {glm::vec4(7)};
  std::string error;
  DenoiseInput in = im.input();
  in.variance = std::span<const float>(im.variance.data(), 31);
  EXPECT_FALSE(tracer::denoise(in, {}, out, error));
  EXPECT_EQ(error, "denoise: variance holds 31 pixels, expected 32");
  EXPECT_EQ(out.size(), 1u);  // untouched

  in = im.input();
  in.normal = std::span<const glm::vec3>(im.normal.data(), 5);
  EXPECT_EQ(tracer::denoise_error(in, {}), "denoise: normal holds 5 pixels, expected 32 (or none)");
  in.normal = {};  // a guide left out is fine
  EXPECT_EQ(tracer::denoise_error(in, {}), "");

  in = im.input();
  in.width = 0;
  EXPECT_EQ(tracer::denoise_error(in, {}), "denoise: expected a positive width and height, found 0x4");

  DenoiseParams p;
  p.levels = 17;
  EXPECT_EQ(tracer::denoise_error(im.input(), p), "denoise: expected levels in 0..16, found 17");
  p = {};
  p.colour_sigma = 0;
  EXPECT_EQ(tracer::denoise_error(im.input(), p), "denoise: expected a positive colour_sigma");
  p = {};
  p.normal_power = -1;
  EXPECT_EQ(tracer::denoise_error(im.input(), p), "denoise: expected normal_power in 0..65536, found -1");
  p = {};
  p.depth_epsilon = 0;
  EXPECT_EQ(tracer::denoise_error(im.input(), p), "denoise: expected a positive depth_epsilon");
  p = {};
  p.select_radius = 17;
  EXPECT_EQ(tracer::denoise_error(im.input(), p), "denoise: expected select_radius in 0..16, found 17");
  p = {};
  p.base_samples = -1;
  EXPECT_EQ(tracer::denoise_error(im.input(), p), "denoise: expected a base_samples of 0 or more");

  // The halves come as three spans or none.
  for (size_t i = 0; i < im.rgba.size(); ++i) sample_pixel_halves(im, i, 0.5f, 0.1f, 4, 1);
  EXPECT_EQ(tracer::denoise_error(im.input(), choosing()), "");
  in = im.input();
  in.half_b = {};
  EXPECT_EQ(tracer::denoise_error(in, {}), "denoise: expected half_a, half_b and half_share together, or none of them");
  in = im.input();
  in.half_a = std::span<const glm::vec3>(im.half_a.data(), 5);
  EXPECT_EQ(tracer::denoise_error(in, {}), "denoise: half_a holds 5 pixels, expected 32 (or none)");
}

TEST(Denoise, NoLevelsGivesTheInputBack) {
  TestImage im(16, 16);
  for (size_t i = 0; i < im.rgba.size(); ++i) sample_pixel(im, i, 0.5f, 0.4f, 4, 1);
  DenoiseParams p;
  p.levels = 0;
  const auto out = run(im, p);
  for (size_t i = 0; i < out.size(); ++i) ASSERT_NEAR(out[i].r, im.rgba[i].r, 1e-6f);
}

// --- timing (not a test: run with --gtest_also_run_disabled_tests) ---

TEST(Denoise, DISABLED_Time1280x720) {
  TestImage im(1280, 720);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const size_t i = im.at(x, y);
      sample_pixel(im, i, 0.5f, 0.4f, 4, 12);
      im.joint_id[i] = float((x / 64 + y / 64) % 7);
    }
  const auto time_on = [&](int threads) {
    tbb::task_arena arena(threads);
    std::vector<glm::vec4> out;
    std::string error;
    tracer::DenoiseBuffers buffers;  // as the view would keep them
    double best = 1e9;
    arena.execute([&] {
      tracer::denoise(im.input(), {}, out, error, buffers);  // warm up
      for (int rep = 0; rep < 5; ++rep) {
        const auto start = std::chrono::steady_clock::now();
        tracer::denoise(im.input(), {}, out, error, buffers);
        best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      }
    });
    std::printf("denoise 1280x720, 5 levels, %d threads: %.1f ms (best of 5)\n", threads, best * 1e3);
  };
  time_on(1);
  time_on(tbb::this_task_arena::max_concurrency());
}

}  // namespace
