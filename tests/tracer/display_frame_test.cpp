// Tests of frames read back for showing: straight alpha kept from PNGs,
// grey frames, linear frames through the display transform, and a contact
// sheet of a half-transparent frame composited once. Expected values are
// computed here by hand from the sRGB curve and the stored bytes.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "tests/test_support.h"
#include "tracer/output/contact_sheet.h"
#include "tracer/output/display_frame.h"
#include "tracer/output/image_output.h"

namespace {

using test_support::read_image;
using test_support::TempDir;

// The sRGB curve, written out.
float srgb(float x) { return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1 / 2.4f) - 0.055f; }

TEST(DisplayFrame, APngKeepsItsStraightColourUnderHalfAlpha) {
  TempDir dir("skelray_display_frame_");
  const std::string png = dir.file("a.png");
  // 4x2 pixels of colour (200, 100, 50) under alpha 128.
  std::vector<uint8_t> px;
  for (int i = 0; i < 8; ++i) px.insert(px.end(), {200, 100, 50, 128});
  ASSERT_EQ(tracer::write_display_pixels(png, 4, 2, px, 4), "");
  tracer::FrameHeader header;
  ASSERT_EQ(tracer::read_frame_header(png, header), "");
  EXPECT_EQ(header.width, 4);
  EXPECT_EQ(header.height, 2);
  EXPECT_TRUE(header.has_alpha);
  EXPECT_FALSE(header.linear);
  tracer::FrameRgba frame;
  ASSERT_EQ(tracer::read_frame_rgba(png, frame), "");
  ASSERT_EQ(frame.rgba.size(), 4u * 2 * 4);
  // As stored: OpenImageIO would multiply the alpha in unless told not to.
  EXPECT_FLOAT_EQ(frame.rgba[0], 200 / 255.0f);
  EXPECT_FLOAT_EQ(frame.rgba[1], 100 / 255.0f);
  EXPECT_FLOAT_EQ(frame.rgba[2], 50 / 255.0f);
  EXPECT_FLOAT_EQ(frame.rgba[3], 128 / 255.0f);
  float shown[4];
  tracer::display_pixel(frame.rgba.data(), false, {}, shown);
  EXPECT_FLOAT_EQ(shown[0], 200 / 255.0f);
  EXPECT_FLOAT_EQ(shown[3], 128 / 255.0f);
}

TEST(DisplayFrame, AGreyFrameWithAlphaIsGreyInAllThree) {
  TempDir dir("skelray_display_frame_");
  const std::string png = dir.file("ga.png");
  // Two channels: grey 90 and alpha 255.
  OIIO::ImageSpec spec(2, 1, 2, OIIO::TypeDesc::UINT8);
  spec.alpha_channel = 1;
  const uint8_t px[4] = {90, 255, 90, 255};
  auto out = OIIO::ImageOutput::create(png);
  ASSERT_TRUE(out && out->open(png, spec) && out->write_image(OIIO::TypeDesc::UINT8, px) && out->close());
  tracer::FrameRgba frame;
  ASSERT_EQ(tracer::read_frame_rgba(png, frame), "");
  EXPECT_TRUE(frame.header.has_alpha);
  for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(frame.rgba[size_t(c)], 90 / 255.0f) << c;
  EXPECT_FLOAT_EQ(frame.rgba[3], 1.0f);
}

TEST(DisplayFrame, ALinearPixelIsUnpremultipliedExposedToneMappedAndEncoded) {
  // Premultiplied linear (0.1, 0.2, 0.05) under alpha 0.5: straight
  // (0.2, 0.4, 0.1); times exposure 2: (0.4, 0.8, 0.2); no curve (clip):
  // then sRGB.
  const float p[4] = {0.1f, 0.2f, 0.05f, 0.5f};
  float shown[4];
  tracer::display_pixel(p, true, {2.0f, tracer::ToneMap::kClip}, shown);
  EXPECT_NEAR(shown[0], srgb(0.4f), 1e-6);
  EXPECT_NEAR(shown[1], srgb(0.8f), 1e-6);
  EXPECT_NEAR(shown[2], srgb(0.2f), 1e-6);
  EXPECT_FLOAT_EQ(shown[3], 0.5f);
  // Nothing there, or NaN: black and transparent.
  const float empty[4] = {0, 0, 0, 0}, bad[4] = {NAN, 0.5f, 0.5f, NAN};
  tracer::display_pixel(empty, true, {}, shown);
  EXPECT_EQ(shown[0], 0.0f);
  EXPECT_EQ(shown[3], 0.0f);
  tracer::display_pixel(bad, true, {}, shown);
  EXPECT_EQ(shown[0], 0.0f);
  EXPECT_EQ(shown[1], 0.0f);
  EXPECT_EQ(shown[3], 0.0f);
}

TEST(DisplayFrame, AContactSheetShowsAHalfTransparentPngOverItsGreyOnce) {
  TempDir dir("skelray_display_frame_");
  const std::string png = dir.file("a.png"), sheet = dir.file("sheet.png");
  std::vector<uint8_t> px;
  for (int i = 0; i < 16; ++i) px.insert(px.end(), {200, 100, 50, 128});
  ASSERT_EQ(tracer::write_display_pixels(png, 4, 4, px, 4), "");
  tracer::ContactSheetOptions options;
  options.thumb_size = 4;
  ASSERT_EQ(tracer::write_contact_sheet({png}, sheet, options), "");
  const test_support::Image im = read_image(sheet);
  ASSERT_TRUE(im.ok);
  ASSERT_EQ(im.width, 4);
  // colour·a + grey·(1 − a), a = 128/255: 200 → 125.8, 100 → 75.5, 50 → 50.5.
  // (Multiplying the alpha in twice gave 200 → 75.8.)
  const float a = 128 / 255.0f, grey = tracer::kSheetBackground;
  const float want[3] = {200 * a + grey * (1 - a), 100 * a + grey * (1 - a), 50 * a + grey * (1 - a)};
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x)
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(im.at(x, y, c) * 255, want[c], 0.51) << x << "," << y << " " << c;
}

}  // namespace
