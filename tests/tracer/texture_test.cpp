// Tests of tracer/texture: bilinear lookups against hand-worked texel
// blends, OpenGL's v-up convention, wrap-around, and loading through
// OpenImageIO with sRGB decoding by the sRGB formula.
#include "tracer/kernel/texture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <OpenImageIO/imageio.h>

#include "tests/test_support.h"

namespace {

using tracer::Texture;

// 2×2 texels, rows top first: red green / blue white.
Texture two_by_two() {
  return Texture(2, 2, {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}});
}

void expect_rgb(const glm::vec3& got, const glm::vec3& want, const char* what) {
  EXPECT_NEAR(got.r, want.r, 1e-6) << what;
  EXPECT_NEAR(got.g, want.g, 1e-6) << what;
  EXPECT_NEAR(got.b, want.b, 1e-6) << what;
}

TEST(Texture, TexelCentresGiveTheTexelsWithVUp) {
  const Texture t = two_by_two();
  // Texel centres sit at (i + 0.5) / 2; v = 0.75 is the top row.
  expect_rgb(t.sample({0.25f, 0.75f}), {1, 0, 0}, "top left");
  expect_rgb(t.sample({0.75f, 0.75f}), {0, 1, 0}, "top right");
  expect_rgb(t.sample({0.25f, 0.25f}), {0, 0, 1}, "bottom left");
  expect_rgb(t.sample({0.75f, 0.25f}), {1, 1, 1}, "bottom right");
}

TEST(Texture, BetweenCentresIsBilinear) {
  const Texture t = two_by_two();
  expect_rgb(t.sample({0.5f, 0.75f}), {0.5f, 0.5f, 0}, "between red and green");
  expect_rgb(t.sample({0.5f, 0.5f}), {0.5f, 0.5f, 0.5f}, "the middle: the mean of all four");
  // A quarter of the way from red's centre toward green's: 0.75 red, 0.25 green.
  expect_rgb(t.sample({0.375f, 0.75f}), {0.75f, 0.25f, 0}, "a quarter across");
}

TEST(Texture, CoordinatesWrapAround) {
  const Texture t = two_by_two();
  expect_rgb(t.sample({1.25f, 0.75f}), t.sample({0.25f, 0.75f}), "u + 1");
  expect_rgb(t.sample({-0.75f, -1.25f}), t.sample({0.25f, 0.75f}), "negative u and v");
  // At u = 0 the left edge blends the last column with the first.
  expect_rgb(t.sample({0.0f, 0.75f}), {0.5f, 0.5f, 0}, "the seam");
  expect_rgb(t.sample({NAN, 0.5f}), t.sample({0, 0}), "a NaN coordinate reads as 0");
}

TEST(Texture, LoadsAnEightBitPngAsLinear) {
  test_support::TempDir dir("skelray_texture");
  const std::string path = dir.file("t.png");
  {
    // One row of two texels: sRGB 128 grey and pure sRGB (255, 0, 64).
    const unsigned char px[] = {128, 128, 128, 255, 0, 64};
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out);
    ASSERT_TRUE(out->open(path, OIIO::ImageSpec(2, 1, 3, OIIO::TypeDesc::UINT8)));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, px));
    out->close();
  }
  std::string error;
  const auto t = Texture::load(path, ~uint64_t{0}, error);
  ASSERT_TRUE(t) << error;
  EXPECT_EQ(t->width(), 2);
  EXPECT_EQ(t->height(), 1);
  auto srgb = [](double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); };
  const glm::vec3 grey = t->sample({0.25f, 0.5f});
  EXPECT_NEAR(grey.r, srgb(128 / 255.0), 1e-3);
  const glm::vec3 pink = t->sample({0.75f, 0.5f});
  EXPECT_NEAR(pink.r, 1.0, 1e-3);
  EXPECT_NEAR(pink.g, 0.0, 1e-3);
  EXPECT_NEAR(pink.b, srgb(64 / 255.0), 1e-3);
}

TEST(Texture, AMissingFileIsAnErrorNotACrash) {
  std::string error;
  EXPECT_FALSE(Texture::load("/nonexistent/skelray/texture.png", ~uint64_t{0}, error));
  EXPECT_FALSE(error.empty());
}

}  // namespace
