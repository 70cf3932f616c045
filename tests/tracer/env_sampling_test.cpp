// Tests of the environment map's importance sampling (tracer/kernel/env_sampling.h) and its use
// in the render: the distribution's draws against quadratures written here, and the render's
// multiple importance sampling against the cosine-only estimator it must agree with on average.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "scene/camera.h"
#include "tests/embree_support.h"
#include "tests/test_support.h"
#include "tracer/kernel/env_sampling.h"
#include "tracer/kernel/render.h"
#include "tracer/kernel/texture.h"

namespace {

constexpr double kPi = 3.14159265358979323846;

double luminance(const glm::vec3& c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

// The cell (column, row from the top) of a W×H lat-long map that the
// lookup of direction d falls in.
void cell_of(const glm::vec3& d, int w, int h, int& i, int& j) {
  const glm::vec2 uv = tracer::latlong_uv(d);
  i = std::clamp(int(uv.x * float(w)), 0, w - 1);
  j = std::clamp(int((1.0f - uv.y) * float(h)), 0, h - 1);
}

// A 16×8 map of uneven texels, with a block of black texels wide enough
// (4×3) that some cells see no light at all through the bilinear lookup.
tracer::Texture uneven_map() {
  const int w = 16, h = 8;
  std::vector<glm::vec3> t(size_t(w * h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float a = float((x * 7 + y * 3) % 11) / 10.0f;
      t[size_t(y * w + x)] = glm::vec3(0.2f + a, 0.1f + 0.5f * a * a, 1.0f - 0.8f * a);
    }
  for (int y = 3; y < 6; ++y)
    for (int x = 9; x < 13; ++x) t[size_t(y * w + x)] = glm::vec3(0.0f);
  t[size_t(1 * w + 2)] = glm::vec3(40.0f, 30.0f, 20.0f);  // a bright texel
  return tracer::Texture(w, h, std::move(t));
}

// Draws land in each cell in proportion to the integral over the cell of
// the luminance the map's own lookup (Texture::sample, bilinear) gives
// there, times sin θ at the row's centre: the integral by the midpoint rule
// on 16×16 points a cell, exact for the lookup, which is bilinear between
// texel centres (the half-cell lines are lines of the grid).
TEST(EnvDistribution, DrawsFollowLuminanceTimesSinTheta) {
  const tracer::Texture map = uneven_map();
  const tracer::EnvDistribution env(map);
  const int w = map.width(), h = map.height();
  ASSERT_FALSE(env.empty());
  std::vector<double> expected(size_t(w * h));
  double total = 0;
  constexpr int kSub = 16;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      double q = 0;
      for (int b = 0; b < kSub; ++b)
        for (int a = 0; a < kSub; ++a) {
          const float u = (float(i) + (float(a) + 0.5f) / kSub) / float(w);
          const float v = 1.0f - (float(j) + (float(b) + 0.5f) / kSub) / float(h);
          q += luminance(map.sample({u, v}));
        }
      expected[size_t(j * w + i)] = q * std::sin(kPi * (j + 0.5) / h);
      total += expected[size_t(j * w + i)];
    }
  std::mt19937 rng(12345);
  std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
  constexpr int kDraws = 1000000;
  std::vector<int> count(size_t(w * h), 0);
  for (int n = 0; n < kDraws; ++n) {
    const tracer::EnvSample s = env.sample({uniform(rng), uniform(rng)});
    ASSERT_GT(s.pdf, 0.0f);
    ASSERT_NEAR(glm::length(s.direction), 1.0f, 1e-5f);
    int i, j;
    cell_of(s.direction, w, h, i, j);
    ++count[size_t(j * w + i)];
  }
  int dark = 0;
  for (int c = 0; c < w * h; ++c) {
    const double p = expected[size_t(c)] / total;
    const double sigma = std::sqrt(kDraws * p * (1 - p));
    EXPECT_NEAR(count[size_t(c)], kDraws * p, 5 * sigma + 2) << "cell " << c % w << "," << c / w;
    if (p == 0) {
      ++dark;
      EXPECT_EQ(count[size_t(c)], 0) << "a cell the lookup gives no light is never drawn";
    }
  }
  EXPECT_EQ(dark, 2 * 1) << "the 4x3 black block leaves a 2x1 core the lookup's neighbours never reach";
}

// pdf() is the density sample() draws with: the same number for a drawn
// direction (but within a hair of a cell's edge, where the direction's
// lookup may fall in the neighbour), and it integrates to 1 over the sphere.
TEST(EnvDistribution, PdfIsTheDrawsDensity) {
  const tracer::Texture map = uneven_map();
  const tracer::EnvDistribution env(map);
  const int w = map.width(), h = map.height();
  std::mt19937 rng(777);
  std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
  int compared = 0;
  for (int n = 0; n < 100000; ++n) {
    const tracer::EnvSample s = env.sample({uniform(rng), uniform(rng)});
    const glm::vec2 uv = tracer::latlong_uv(s.direction);
    const float fx = uv.x * float(w), fy = (1.0f - uv.y) * float(h);
    if (std::abs(fx - std::round(fx)) < 1e-3f || std::abs(fy - std::round(fy)) < 1e-3f) continue;
    ++compared;
    ASSERT_NEAR(env.pdf(s.direction), s.pdf, 2e-4f * s.pdf) << "draw " << n;
  }
  EXPECT_GT(compared, 95000);
  // The midpoint rule in (θ, φ), with dω = sin θ dθ dφ.
  constexpr int kTheta = 1600, kPhi = 3200;
  double integral = 0;
  for (int a = 0; a < kTheta; ++a) {
    const double theta = (a + 0.5) / kTheta * kPi;
    for (int b = 0; b < kPhi; ++b) {
      const double phi = (b + 0.5) / kPhi * 2 * kPi;
      const glm::vec3 d(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
      integral += env.pdf(d) * std::sin(theta) * (kPi / kTheta) * (2 * kPi / kPhi);
    }
  }
  EXPECT_NEAR(integral, 1.0, 2e-3);
}

// A map with no light (black, negative or NaN texels) has nothing to draw:
// the render then keeps its cosine rays alone.
TEST(EnvDistribution, MapWithoutLightIsEmpty) {
  const tracer::Texture map(4, 2, {glm::vec3(0), glm::vec3(-1), glm::vec3(NAN), glm::vec3(0), glm::vec3(0),
                                   glm::vec3(-5, 0, 0), glm::vec3(0), glm::vec3(0)});
  const tracer::EnvDistribution env(map);
  EXPECT_TRUE(env.empty());
  EXPECT_EQ(env.sample({0.3f, 0.6f}).pdf, 0.0f);
  EXPECT_EQ(env.pdf(glm::vec3(0, 1, 0)), 0.0f);
}

using Scene = test_support::RenderScene;

// One box on the ground under sky light alone (the sun off), seen from
// above and to the side, so the frame holds lit faces, the ground and the
// box's shadow on it.
std::unique_ptr<Scene> box_scene() {
  std::optional<skel::Skeleton> sk =
      test_support::skeleton_from_text("balljoint box { offset 0 0 0 boxmin -0.5 0 -0.5 boxmax 0.5 1.5 0.5 }\n");
  if (!sk) return nullptr;
  auto s = test_support::make_render_scene(std::move(*sk));
  s->view.joint_albedo = {glm::vec3(0.7f, 0.5f, 0.3f)};
  s->view.lighting.sun.irradiance = glm::vec3(0);
  scene::Camera cam;
  cam.position = {2.5, 2.0, 3.0};
  cam.look_at = {0, 0.5, 0};
  EXPECT_EQ(scene::make_camera_frame(cam, 64, 48, s->view.camera), "");
  return s;
}

tracer::Film render(const Scene& s, int spp, uint32_t seed, bool importance, int threads = 0, int bounces = 0) {
  tracer::RenderSettings st;
  st.bounces = bounces;
  st.width = 64;
  st.height = 48;
  st.spp = spp;
  st.seed = seed;
  st.threads = threads;
  st.transparent = true;  // the background counts 0 whatever the sky: only light on surfaces is compared
  st.env_importance = importance;
  tracer::RenderStats stats;
  return tracer::render(s.view, st, stats);
}

double image_mean(const tracer::Film& f) {
  double sum = 0;
  for (const glm::vec4& p : f.rgba) sum += double(p.r) + double(p.g) + double(p.b);
  return sum / (3.0 * double(f.rgba.size()));
}

// The image's mean from `runs` renders of other seeds, and its standard
// error from their spread.
struct Mean {
  double value = 0, error = 0;
};
Mean mean_of_runs(const Scene& s, int spp, int runs, bool importance, uint32_t first_seed, int bounces = 0) {
  std::vector<double> m;
  for (int r = 0; r < runs; ++r)
    m.push_back(image_mean(render(s, spp, first_seed + uint32_t(r), importance, 0, bounces)));
  double sum = 0, sq = 0;
  for (double x : m) sum += x;
  const double mean = sum / runs;
  for (double x : m) sq += (x - mean) * (x - mean);
  return {mean, std::sqrt(sq / (runs - 1) / runs)};
}

// A map of one radiance everywhere lights the scene as the uniform sky of
// that radiance does: the map rays and the weights they share with the
// cosine rays add up to the same light.
TEST(EnvImportance, ConstantMapGivesTheUniformSky) {
  auto s = box_scene();
  ASSERT_TRUE(s);
  const glm::vec3 radiance(0.6f, 0.5f, 0.4f);
  s->view.lighting.sky.radiance = radiance;
  const Mean uniform = mean_of_runs(*s, 256, 4, true, 10);
  const tracer::Texture map(8, 4, std::vector<glm::vec3>(32, radiance));
  s->view.environment = &map;
  const Mean mis = mean_of_runs(*s, 256, 4, true, 20);
  const double error = std::hypot(uniform.error, mis.error);
  std::printf("constant map: MIS %.6f, uniform sky %.6f, standard error %.6f\n", mis.value, uniform.value, error);
  EXPECT_LT(error, 2e-3 * uniform.value) << "the comparison is tight";
  EXPECT_NEAR(mis.value, uniform.value, std::max(4 * error, 2e-4 * uniform.value));
  // With two bounces: every vertex's map ray and the escaping bounce rays
  // share the sky as the cosine rays alone take it.
  s->view.environment = nullptr;
  const Mean uniform2 = mean_of_runs(*s, 128, 4, true, 30, 2);
  s->view.environment = &map;
  const Mean mis2 = mean_of_runs(*s, 128, 4, true, 40, 2);
  const double error2 = std::hypot(uniform2.error, mis2.error);
  std::printf("constant map, 2 bounces: MIS %.6f, uniform sky %.6f, standard error %.6f\n", mis2.value, uniform2.value,
              error2);
  EXPECT_GT(uniform2.value, 1.05 * uniform.value) << "bounces add light";
  EXPECT_LT(error2, 2e-3 * uniform2.value) << "the comparison is tight";
  EXPECT_NEAR(mis2.value, uniform2.value, std::max(4 * error2, 2e-4 * uniform2.value));
}

// A dim sky with a sun of 4×4 texels at 10^4 times its radiance: cosine
// rays find the sun in about 1 % of samples, the map's rays nearly always.
// The two agree on average (the MIS estimator is unbiased), and at 64 spp
// the MIS render's error against a converged one is several times lower;
// both without bounces and with one.
TEST(EnvImportance, SunMapAgreesWithCosineAndIsLessNoisy) {
  auto s = box_scene();
  ASSERT_TRUE(s);
  const int w = 128, h = 64;
  std::vector<glm::vec3> t(size_t(w * h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      t[size_t(y * w + x)] = y < h / 2 ? glm::vec3(0.3f, 0.4f, 0.6f) * (1.0f - float(y) / h) : glm::vec3(0.05f);
  int si, sj;
  cell_of(glm::normalize(glm::vec3(0.6f, 1.0f, 0.3f)), w, h, si, sj);
  for (int y = sj - 2; y < sj + 2; ++y)
    for (int x = si - 2; x < si + 2; ++x) t[size_t(y * w + x)] = glm::vec3(0.4f, 0.4f, 0.35f) * 1e4f;
  const tracer::Texture map(w, h, std::move(t));
  s->view.environment = &map;

  const Mean cosine = mean_of_runs(*s, 512, 8, false, 100);  // 4096 cosine samples a pixel
  const Mean mis = mean_of_runs(*s, 256, 4, true, 200);
  const double error = std::hypot(cosine.error, mis.error);
  std::printf("sun map: MIS %.5f +- %.5f, cosine only %.5f +- %.5f\n", mis.value, mis.error, cosine.value,
              cosine.error);
  EXPECT_LT(error, 0.01 * cosine.value) << "the comparison is tight";
  EXPECT_NEAR(mis.value, cosine.value, 4 * error);

  const tracer::Film reference = render(*s, 4096, 1, true);
  auto rmse = [](const tracer::Film& f, const tracer::Film& ref) {
    double sum = 0;
    for (size_t i = 0; i < f.rgba.size(); ++i)
      for (int c = 0; c < 3; ++c) sum += std::pow(double(f.rgba[i][c]) - double(ref.rgba[i][c]), 2);
    return std::sqrt(sum / (3.0 * double(f.rgba.size())));
  };
  const double e_cos = rmse(render(*s, 64, 7, false), reference), e_mis = rmse(render(*s, 64, 7, true), reference);
  std::printf("sun map at 64 spp: RMSE cosine only %.5f, MIS %.5f (%.1fx lower)\n", e_cos, e_mis, e_cos / e_mis);
  EXPECT_GT(e_cos, 3 * e_mis);

  // With one bounce the map is sampled at both vertices, the same on average.
  const Mean cosine1 = mean_of_runs(*s, 256, 8, false, 300, 1);
  const Mean mis1 = mean_of_runs(*s, 128, 4, true, 400, 1);
  const double error1 = std::hypot(cosine1.error, mis1.error);
  std::printf("sun map, 1 bounce: MIS %.5f +- %.5f, cosine only %.5f +- %.5f\n", mis1.value, mis1.error,
              cosine1.value, cosine1.error);
  EXPECT_GT(cosine1.value, cosine.value) << "the bounce adds light";
  EXPECT_LT(error1, 0.01 * cosine1.value) << "the comparison is tight";
  EXPECT_NEAR(mis1.value, cosine1.value, 4 * error1);
  const tracer::Film reference1 = render(*s, 2048, 1, true, 0, 1);
  const double e_cos1 = rmse(render(*s, 64, 7, false, 0, 1), reference1);
  const double e_mis1 = rmse(render(*s, 64, 7, true, 0, 1), reference1);
  std::printf("sun map, 1 bounce, at 64 spp: RMSE cosine only %.5f, MIS %.5f (%.1fx lower)\n", e_cos1, e_mis1,
              e_cos1 / e_mis1);
  EXPECT_GT(e_cos1, 3 * e_mis1);
}

// The map's rays are drawn from (seed, pixel, sample, dimension) as every
// other number: any thread count renders the same bits.
TEST(EnvImportance, SameBitsOnAnyThreadCount) {
  auto s = box_scene();
  ASSERT_TRUE(s);
  std::vector<glm::vec3> t(32 * 16, glm::vec3(0.2f));
  t[3 * 32 + 20] = glm::vec3(500.0f);
  const tracer::Texture map(32, 16, std::move(t));
  s->view.environment = &map;
  const tracer::Film one = render(*s, 16, 3, true, 1), two = render(*s, 16, 3, true, 2);
  ASSERT_EQ(one.rgba.size(), two.rgba.size());
  EXPECT_EQ(std::memcmp(one.rgba.data(), two.rgba.data(), one.rgba.size() * sizeof(glm::vec4)), 0);
}

}  // namespace
