// Tests of image output: the display transform, each format read back, atomic replacement.
#include "tracer/output/image_output.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "tests/test_support.h"

namespace {

namespace fs = std::filesystem;
using tracer::display_encode;
using tracer::Film;
using tracer::ImageKind;
using tracer::image_kind_for;
using tracer::write_image;

// The sRGB transfer function (IEC 61966-2-1), written out here independently.
double srgb(double linear) {
  return linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
}

// The expected display value: identity below the 0.8 knee, then the
// exponential shoulder 0.8 + 0.2·(1 − e^{−(x−0.8)/0.2}), then sRGB.
double expected_display(double linear) {
  double x = std::max(linear, 0.0);
  if (x > 0.8) x = 0.8 + 0.2 * (1.0 - std::exp(-(x - 0.8) / 0.2));
  return srgb(x);
}

// A fresh, empty folder for one test, removed afterwards.
struct TempDir : test_support::TempDir {
  TempDir() : test_support::TempDir("skelray_image_output_test_") {}
};

using test_support::Image;
using test_support::file_bytes;
using test_support::read_image;
using test_support::write_bytes;

// A 3×2 film with opaque, partly covered and empty pixels; colours are
// premultiplied (each channel <= alpha, except the bright ones above 1).
Film test_film() {
  Film f;
  f.width = 3;
  f.height = 2;
  f.rgba = {
      {0.0f, 0.0f, 0.0f, 0.0f},       {0.25f, 0.5f, 0.125f, 1.0f}, {0.1f, 0.05f, 0.2f, 0.5f},
      {2.0f, 0.9f, 0.001f, 1.0f},     {0.03f, 0.06f, 0.09f, 0.25f}, {0.5f, 0.5f, 0.5f, 1.0f},
  };
  return f;
}

// ---- image_kind_for --------------------------------------------------------

TEST(image_output_kind_for, KnowsEachExtensionCaseInsensitively) {
  EXPECT_EQ(image_kind_for("a.exr"), ImageKind::kLinear);
  EXPECT_EQ(image_kind_for("a.EXR"), ImageKind::kLinear);
  EXPECT_EQ(image_kind_for("dir.png/a.hdr"), ImageKind::kLinear);
  EXPECT_EQ(image_kind_for("a.png"), ImageKind::kDisplay);
  EXPECT_EQ(image_kind_for("a.Png"), ImageKind::kDisplay);
  EXPECT_EQ(image_kind_for("a.jpg"), ImageKind::kDisplay);
  EXPECT_EQ(image_kind_for("a.jpeg"), ImageKind::kDisplay);
  EXPECT_EQ(image_kind_for("a.tif"), ImageKind::kDisplay);
  EXPECT_EQ(image_kind_for("a.TIFF"), ImageKind::kDisplay);
  EXPECT_EQ(image_kind_for("a.bmp"), ImageKind::kUnknown);
  EXPECT_EQ(image_kind_for("a"), ImageKind::kUnknown);
  EXPECT_EQ(image_kind_for("a.exr.txt"), ImageKind::kUnknown);
  EXPECT_EQ(image_kind_for("png"), ImageKind::kUnknown);
}

// ---- display_encode --------------------------------------------------------

TEST(image_output_display_encode, ZeroAndNegativeGiveZero) {
  EXPECT_EQ(display_encode(0.0f), 0.0f);
  EXPECT_EQ(display_encode(-0.5f), 0.0f);
  EXPECT_EQ(display_encode(-1e30f), 0.0f);
}

TEST(image_output_display_encode, IsTheSrgbCurveBelowTheKnee) {
  // 1.055 · 0.5^(1/2.4) − 0.055 = 0.73536...
  EXPECT_NEAR(display_encode(0.5f), 0.735357, 1e-5);
  // The linear segment of sRGB.
  EXPECT_NEAR(display_encode(0.002f), 12.92 * 0.002, 1e-6);
  EXPECT_NEAR(display_encode(0.0031308f), 12.92 * 0.0031308, 1e-5);
  // 0.18 (mid grey) → 0.4614.
  EXPECT_NEAR(display_encode(0.18f), 1.055 * std::pow(0.18, 1 / 2.4) - 0.055, 1e-5);
  for (double x : {0.01, 0.1, 0.3, 0.6, 0.79}) EXPECT_NEAR(display_encode(float(x)), srgb(x), 1e-5) << x;
}

TEST(image_output_display_encode, RollsOffAboveTheKnee) {
  // At x = 1: 0.8 + 0.2(1 − e⁻¹) = 0.926424, then sRGB → 0.96732.
  EXPECT_NEAR(display_encode(1.0f), srgb(0.8 + 0.2 * (1 - std::exp(-1.0))), 1e-5);
  EXPECT_LT(display_encode(1.0f), 1.0f);  // 1.0 is not clipped: it is below white
  for (double x : {0.81, 0.9, 1.5, 2.0, 3.0}) EXPECT_NEAR(display_encode(float(x)), expected_display(x), 1e-5) << x;
}

// ---- tone curves --------------------------------------------------------------

// Narkowicz's ACES fit with his 0.6 exposure, and Hable's filmic curve with
// exposure bias 2 and white 11.2, written out here from the papers' formulas.
double aces_fit(double x) {
  x *= 0.6;
  return std::clamp(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}
double hable(double v) {
  const double A = 0.15, B = 0.50, C = 0.10, D = 0.20, E = 0.02, F = 0.30;
  return (v * (A * v + C * B) + D * E) / (v * (A * v + B) + D * F) - E / F;
}

TEST(image_output_tone_map, AcesAndFilmicFollowTheirFormulas) {
  using tracer::ToneMap;
  for (double x : {0.0, 0.01, 0.18, 0.5, 1.0, 2.0, 8.0}) {
    EXPECT_NEAR(tracer::tone_map(float(x), ToneMap::kAces), aces_fit(x), 1e-6) << x;
    EXPECT_NEAR(tracer::tone_map(float(x), ToneMap::kFilmic), std::clamp(hable(2 * x) / hable(11.2), 0.0, 1.0), 1e-6)
        << x;
    EXPECT_NEAR(tracer::tone_map(float(x), ToneMap::kClip), std::min(x, 1.0), 1e-7) << x;
  }
  // Filmic reaches white exactly at its white point (x = 11.2 / 2 with the bias).
  EXPECT_NEAR(tracer::tone_map(5.6f, ToneMap::kFilmic), 1.0, 1e-6);
  EXPECT_EQ(tracer::tone_map(-1.0f, ToneMap::kAces), 0.0f);
  EXPECT_EQ(tracer::tone_map(1e30f, ToneMap::kAces), 1.0f);
}

TEST(image_output_tone_map, EveryCurveIsMonotonicWithinZeroAndOne) {
  using tracer::ToneMap;
  for (ToneMap c : {ToneMap::kAces, ToneMap::kFilmic, ToneMap::kShoulder, ToneMap::kClip}) {
    float previous = 0.0f;
    for (int i = 0; i <= 20000; ++i) {
      const float v = tracer::tone_map(float(i) * 1e-3f, c);
      EXPECT_GE(v, previous) << int(c) << " at " << i;
      EXPECT_LE(v, 1.0f);
      previous = v;
    }
  }
}

TEST(image_output_tone_map, NamesParse) {
  tracer::ToneMap t;
  EXPECT_TRUE(tracer::parse_tone_map("aces", t) && t == tracer::ToneMap::kAces);
  EXPECT_TRUE(tracer::parse_tone_map("filmic", t) && t == tracer::ToneMap::kFilmic);
  EXPECT_TRUE(tracer::parse_tone_map("none", t) && t == tracer::ToneMap::kClip);
  EXPECT_FALSE(tracer::parse_tone_map("reinhard", t));
}

TEST(image_output_tone_map, ExposureScalesDisplayImagesOnly) {
  TempDir dir;
  Film film;
  film.width = 2;
  film.height = 1;
  film.rgba = {glm::vec4(0.1f, 0.2f, 0.3f, 1), glm::vec4(0.05f, 0.01f, 0.4f, 1)};
  tracer::ImageOptions o;
  o.png_bits = 16;
  o.tone = tracer::ToneMap::kClip;
  o.exposure = 2.0f;  // +1 EV
  ASSERT_EQ(write_image(film, dir.file("a.png"), o), "");
  ASSERT_EQ(write_image(film, dir.file("a.exr"), o), "");
  const test_support::Image png = test_support::read_image(dir.file("a.png"));
  const test_support::Image exr = test_support::read_image(dir.file("a.exr"));
  ASSERT_TRUE(png.ok && exr.ok);
  for (int px = 0; px < 2; ++px) {
    for (int c = 0; c < 3; ++c) {
      const double want = srgb(2.0 * film.rgba[size_t(px)][c]);
      EXPECT_NEAR(png.pixels[size_t(px * png.channels + c)], want, 1.0 / 65535 + 1e-6) << px << c;
      EXPECT_NEAR(exr.pixels[size_t(px * exr.channels + c)], film.rgba[size_t(px)][c], 1e-3) << "EXR untouched";
    }
  }
}

TEST(image_output_display_encode, IsContinuousAtTheKnee) {
  EXPECT_NEAR(display_encode(0.8f), display_encode(0.8001f), 1e-4);
  EXPECT_NEAR(display_encode(0.7999f), display_encode(0.8f), 1e-4);
}

TEST(image_output_display_encode, IsMonotonicAndNeverAboveOne) {
  float previous = display_encode(0.0f);
  for (int i = 1; i <= 200000; ++i) {
    const float x = float(i) * 1e-4f;  // up to 20
    const float y = display_encode(x);
    ASSERT_GE(y, previous) << "x = " << x;
    ASSERT_LE(y, 1.0f) << "x = " << x;
    previous = y;
  }
}

TEST(image_output_display_encode, ApproachesOneForHugeValues) {
  EXPECT_NEAR(display_encode(10.0f), 1.0f, 1e-6);
  EXPECT_NEAR(display_encode(1e6f), 1.0f, 1e-6);
  EXPECT_LE(display_encode(1e30f), 1.0f);
  EXPECT_NEAR(display_encode(1e30f), 1.0f, 1e-6);
  EXPECT_NEAR(display_encode(INFINITY), 1.0f, 1e-6);
}

// ---- write_image: formats read back ----------------------------------------

// Every layer of a film too tall for one of the bands write_image hands
// OpenEXR (about 16 MB of rows: 32 rows at this width), each channel's
// value a different formula of its pixel, so a channel read from the wrong
// place, a band written at the wrong rows or a row left out shows.
TEST(image_output_write_image, ExrOfEveryLayerOverSeveralBandsReadsBackEachChannel) {
  TempDir dir;
  Film film;
  film.width = 2048;
  film.height = 70;  // bands of 32, 32 and 6 rows
  const size_t n = size_t(film.width) * size_t(film.height);
  auto f = [](size_t i, int channel) { return float(i % 9973) * 0.25f + float(channel) * 1000.0f; };
  film.rgba.resize(n);
  film.depth.resize(n);
  film.normal.resize(n);
  film.position.resize(n);
  film.albedo.resize(n);
  film.occlusion.resize(n);
  film.shadow.resize(n);
  film.joint_id.resize(n);
  film.samples.resize(n);
  for (auto& key : film.crypto) key.resize(n * tracer::kCryptoRanks);
  for (size_t i = 0; i < n; ++i) {
    // RGBA is half: small integers are exact in it.
    film.rgba[i] = glm::vec4(float(i % 7), float(i % 11), float(i % 13), float(i % 2));
    film.depth[i] = f(i, 1);
    film.normal[i] = glm::vec3(f(i, 2), f(i, 3), f(i, 4));
    film.position[i] = glm::vec3(f(i, 5), f(i, 6), f(i, 7));
    film.albedo[i] = glm::vec3(f(i, 8), f(i, 9), f(i, 10));
    film.occlusion[i] = f(i, 11);
    film.shadow[i] = f(i, 12);
    film.joint_id[i] = f(i, 13);
    film.samples[i] = f(i, 14);
    for (int key = 0; key < 2; ++key)
      for (int r = 0; r < tracer::kCryptoRanks; ++r)
        film.crypto[key][i * tracer::kCryptoRanks + size_t(r)] = {f(i, 100 + 10 * key + r), f(i, 200 + 10 * key + r)};
  }
  tracer::ImageOptions o;
  o.exr.aovs = tracer::kAovNames;
  for (int key = 0; key < 2; ++key) o.exr.crypto_names[key] = {"a"};
  ASSERT_EQ(write_image(film, dir.file("a.exr"), o), "");
  const test_support::Exr exr = test_support::read_exr(dir.file("a.exr"));
  ASSERT_TRUE(exr.ok);
  ASSERT_EQ(exr.spec.nchannels, 4 + 1 + 9 + 3 + 1 + 2 * 12);
  std::vector<std::pair<std::string, int>> want = {{"Z", 1},        {"N.X", 2},       {"N.Y", 3}, {"N.Z", 4},
                                                   {"P.X", 5},      {"P.Y", 6},       {"P.Z", 7}, {"albedo.R", 8},
                                                   {"albedo.G", 9}, {"albedo.B", 10}, {"AO.Y", 11}, {"shadow.Y", 12},
                                                   {"jointId.X", 13}, {"samples.X", 14}};
  for (int key = 0; key < 2; ++key)
    for (int layer = 0; layer < 3; ++layer)
      for (int c = 0; c < 4; ++c) {
        const int rank = 2 * layer + c / 2;
        want.push_back({std::string(key ? "CryptoLimb0" : "CryptoJoint0") + char('0' + layer) + "." + "RGBA"[c],
                        (c % 2 == 0 ? 100 : 200) + 10 * key + rank});
      }
  int wrong = 0;
  for (int y = 0; y < film.height; ++y)
    for (int x = 0; x < film.width; ++x) {
      const size_t i = film.index(x, y);
      for (int c = 0; c < 4; ++c) wrong += exr.at(x, y, std::string(1, "RGBA"[c])) != film.rgba[i][c];
      for (const auto& [name, channel] : want) wrong += exr.at(x, y, name) != f(i, channel);
    }
  EXPECT_EQ(wrong, 0);
}

// Options for an EXR stored as float32 RGBA (the default is half).
tracer::ImageOptions full_float_exr(bool with_alpha) {
  tracer::ImageOptions o;
  o.with_alpha = with_alpha;
  o.exr.full_float = true;
  return o;
}

TEST(image_output_write_image, ExrReadsBackExactLinearPremultipliedRgba) {
  TempDir dir;
  const Film film = test_film();
  const std::string path = dir.file("out.exr");
  ASSERT_EQ(write_image(film, path, full_float_exr(false)), "");
  const Image img = read_image(path);
  ASSERT_TRUE(img.ok);
  EXPECT_EQ(img.width, 3);
  EXPECT_EQ(img.height, 2);
  ASSERT_EQ(img.channels, 4);  // EXR is always RGBA, with_alpha or not
  EXPECT_EQ(img.format, OIIO::TypeDesc::FLOAT);
  for (size_t i = 0; i < film.rgba.size(); ++i)
    for (int ch = 0; ch < 4; ++ch) EXPECT_EQ(img.pixels[i * 4 + ch], film.rgba[i][ch]) << "pixel " << i << " ch " << ch;
}

TEST(image_output_write_image, ExrWithAlphaIsTheSame) {
  TempDir dir;
  const Film film = test_film();
  ASSERT_EQ(write_image(film, dir.file("a.exr"), full_float_exr(true)), "");
  const Image img = read_image(dir.file("a.exr"));
  ASSERT_TRUE(img.ok);
  ASSERT_EQ(img.channels, 4);
  EXPECT_EQ(img.format, OIIO::TypeDesc::FLOAT);
  for (size_t i = 0; i < film.rgba.size(); ++i)
    for (int ch = 0; ch < 4; ++ch) EXPECT_EQ(img.pixels[i * 4 + ch], film.rgba[i][ch]);
}

// By default RGBA is stored as half: every channel is half and reads back
// within half precision (11 significant bits, relative error <= 2^-11).
TEST(image_output_write_image, DefaultExrIsHalfWithinHalfPrecision) {
  TempDir dir;
  const Film film = test_film();
  const std::string path = dir.file("half.exr");
  ASSERT_EQ(write_image(film, path, false), "");
  const Image img = read_image(path);
  ASSERT_TRUE(img.ok);
  ASSERT_EQ(img.channels, 4);
  EXPECT_EQ(img.format, OIIO::TypeDesc::HALF);
  {
    auto in = OIIO::ImageInput::open(path);
    ASSERT_TRUE(in);
    const OIIO::ImageSpec& spec = in->spec();
    for (int c = 0; c < spec.nchannels; ++c)
      EXPECT_EQ(spec.channelformat(c), OIIO::TypeDesc::HALF) << spec.channel_name(c);
    in->close();
  }
  for (size_t i = 0; i < film.rgba.size(); ++i)
    for (int ch = 0; ch < 4; ++ch) {
      const float want = film.rgba[i][ch];
      EXPECT_NEAR(img.pixels[i * 4 + ch], want, 1e-3f * std::abs(want)) << "pixel " << i << " ch " << ch;
    }
}

// 8-bit output is dithered (±1 level, triangular) before rounding, so a
// value may land up to 1.5 levels from the exact encoding.
constexpr double kDitherTolerance = 1.5 / 255.0 + 1e-6;

TEST(image_output_write_image, PngWithoutAlphaIsEightBitRgbOfTheEncodedFilm) {
  TempDir dir;
  const Film film = test_film();
  const std::string path = dir.file("out.png");
  ASSERT_EQ(write_image(film, path, false), "");
  const Image img = read_image(path);
  ASSERT_TRUE(img.ok);
  EXPECT_EQ(img.width, 3);
  EXPECT_EQ(img.height, 2);
  ASSERT_EQ(img.channels, 3);
  EXPECT_EQ(img.format, OIIO::TypeDesc::UINT8);
  for (size_t i = 0; i < film.rgba.size(); ++i) {
    for (int ch = 0; ch < 3; ++ch) {
      // No alpha: the premultiplied colour is shown as is (over black).
      EXPECT_NEAR(img.pixels[i * 3 + ch], expected_display(film.rgba[i][ch]), kDitherTolerance)
          << "pixel " << i << " ch " << ch;
    }
  }
}

TEST(image_output_write_image, PngWithAlphaStoresStraightColour) {
  TempDir dir;
  const Film film = test_film();
  const std::string path = dir.file("out.png");
  ASSERT_EQ(write_image(film, path, true), "");
  const Image img = read_image(path);
  ASSERT_TRUE(img.ok);
  ASSERT_EQ(img.channels, 4);
  EXPECT_EQ(img.format, OIIO::TypeDesc::UINT8);
  for (size_t i = 0; i < film.rgba.size(); ++i) {
    const glm::vec4 p = film.rgba[i];
    EXPECT_NEAR(img.pixels[i * 4 + 3], p.a, 0.5 / 255.0 + 1e-6) << "alpha of pixel " << i;  // alpha is not dithered
    for (int ch = 0; ch < 3; ++ch) {
      const double straight = p.a > 0 ? double(p[ch]) / double(p.a) : 0.0;
      EXPECT_NEAR(img.pixels[i * 4 + ch], expected_display(straight), kDitherTolerance) << "pixel " << i << " ch " << ch;
    }
  }
  // The half-covered pixel (0.1, 0.05, 0.2, 0.5) is (0.2, 0.1, 0.4) straight:
  // brighter than its premultiplied encoding would be.
  EXPECT_GT(img.pixels[2 * 4 + 0], expected_display(0.1) + 2.0 / 255.0);
}

TEST(image_output_write_image, TiffIsSixteenBit) {
  TempDir dir;
  const Film film = test_film();
  const std::string path = dir.file("out.tif");
  ASSERT_EQ(write_image(film, path, true), "");
  const Image img = read_image(path);
  ASSERT_TRUE(img.ok);
  ASSERT_EQ(img.channels, 4);
  EXPECT_EQ(img.format, OIIO::TypeDesc::UINT16);
  for (size_t i = 0; i < film.rgba.size(); ++i) {
    const glm::vec4 p = film.rgba[i];
    EXPECT_NEAR(img.pixels[i * 4 + 3], p.a, 1.0 / 65535.0);
    for (int ch = 0; ch < 3; ++ch) {
      const double straight = p.a > 0 ? double(p[ch]) / double(p.a) : 0.0;
      EXPECT_NEAR(img.pixels[i * 4 + ch], expected_display(straight), 2.0 / 65535.0);
    }
  }
}

TEST(image_output_write_image, JpegNeverHasAlpha) {
  TempDir dir;
  const Film film = test_film();
  const std::string path = dir.file("out.jpg");
  ASSERT_EQ(write_image(film, path, true), "");
  const Image img = read_image(path);
  ASSERT_TRUE(img.ok);
  EXPECT_EQ(img.channels, 3);
  EXPECT_EQ(img.width, 3);
  EXPECT_EQ(img.height, 2);
}

TEST(image_output_write_image, HdrIsLinearRgb) {
  TempDir dir;
  const Film film = test_film();
  const std::string path = dir.file("out.hdr");
  ASSERT_EQ(write_image(film, path, false), "");
  const Image img = read_image(path);
  ASSERT_TRUE(img.ok);
  ASSERT_EQ(img.channels, 3);
  // RGBE keeps an 8-bit mantissa per channel, shared exponent: relative to
  // the pixel's largest channel the error is below 1/128.
  for (size_t i = 0; i < film.rgba.size(); ++i) {
    const glm::vec4 p = film.rgba[i];
    const double biggest = std::max({p.r, p.g, p.b});
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(img.pixels[i * 3 + ch], p[ch], biggest / 128.0 + 1e-6);
  }
}

TEST(image_output_write_image, UppercaseExtensionWritesThatFormat) {
  TempDir dir;
  const Film film = test_film();
  const std::string path = dir.file("OUT.EXR");
  ASSERT_EQ(write_image(film, path, false), "");
  const Image img = read_image(path);
  ASSERT_TRUE(img.ok);
  EXPECT_EQ(img.channels, 4);
  EXPECT_EQ(img.pixels[4 + 1], 0.5f);
  EXPECT_EQ(dir.entries(), std::set<std::string>{"OUT.EXR"});
}

TEST(image_output_write_image, RelativePathInTheCurrentFolder) {
  TempDir dir;
  const fs::path before = fs::current_path();
  fs::current_path(dir.path());
  const std::string err = write_image(test_film(), "relative.png", false);
  fs::current_path(before);
  EXPECT_EQ(err, "");
  EXPECT_EQ(dir.entries(), std::set<std::string>{"relative.png"});
}

// ---- write_image: failures and atomicity -----------------------------------

TEST(image_output_write_image, UnknownExtensionFailsAndCreatesNothing) {
  TempDir dir;
  for (const char* name : {"out.bmp", "out", "out.exr.txt", "out.gif"}) {
    const std::string err = write_image(test_film(), dir.file(name), false);
    EXPECT_NE(err, "") << name;
    EXPECT_FALSE(fs::exists(dir.file(name))) << name;
  }
  EXPECT_TRUE(dir.entries().empty());
}

TEST(image_output_write_image, UnknownExtensionLeavesAnExistingFileUntouched) {
  TempDir dir;
  const std::string path = dir.file("keep.bmp");
  write_bytes(path, "old contents");
  EXPECT_NE(write_image(test_film(), path, false), "");
  EXPECT_EQ(file_bytes(path), "old contents");
  EXPECT_EQ(dir.entries(), std::set<std::string>{"keep.bmp"});
}

TEST(image_output_write_image, NonexistentFolderFailsAndLeavesNothing) {
  TempDir dir;
  for (const char* ext : {".exr", ".png", ".tif"}) {
    const std::string path = dir.file(std::string("missing/out") + ext);
    const std::string err = write_image(test_film(), path, true);
    EXPECT_NE(err, "") << ext;
    EXPECT_FALSE(fs::exists(path)) << ext;
  }
  EXPECT_FALSE(fs::exists(dir.file("missing")));
  EXPECT_TRUE(dir.entries().empty());
}

TEST(image_output_write_image, ExistingFileIsReplacedOnSuccess) {
  TempDir dir;
  for (const char* name : {"old.exr", "old.png"}) {
    const std::string path = dir.file(name);
    write_bytes(path, "not an image at all");
    ASSERT_EQ(write_image(test_film(), path, true), "") << name;
    const Image img = read_image(path);
    ASSERT_TRUE(img.ok) << name;
    EXPECT_EQ(img.width, 3);
    EXPECT_EQ(img.height, 2);
  }
  EXPECT_EQ(dir.entries(), (std::set<std::string>{"old.exr", "old.png"}));
}

// A write that fails part-way (a full disk, a file size limit) keeps the
// old file: tests/tracer/hostile_output_test.cpp, for every format.

TEST(image_output_write_image, TargetThatIsAFolderFailsAndLeavesNoTemporary) {
  TempDir dir;
  const fs::path target = dir.path() / "taken.png";
  fs::create_directories(target / "child");
  EXPECT_NE(write_image(test_film(), target.string(), false), "");
  EXPECT_TRUE(fs::is_directory(target / "child"));
  EXPECT_EQ(dir.entries(), std::set<std::string>{"taken.png"});
}

// A 0×0 film cannot be written (OpenImageIO refuses it when opening the
// file); the failure must keep the old file and leave no temporary behind.
TEST(image_output_write_image, EmptyFilmFailsAndLeavesNoTemporary) {
  for (const char* name : {"empty.exr", "empty.png", "empty.tif"}) {
    TempDir dir;
    const std::string path = dir.file(name);
    write_bytes(path, "old");
    Film empty;
    EXPECT_NE(write_image(empty, path, false), "") << name;
    EXPECT_EQ(file_bytes(path), "old") << name;
    EXPECT_EQ(dir.entries(), std::set<std::string>{name}) << "temporary left behind for " << name;
  }
}

// HDR (RGBE) has no alpha channel: like JPEG it must drop alpha rather
// than fail when alpha is asked for (skelray render --transparent -o x.hdr).
TEST(image_output_write_image, HdrWithAlphaIsWrittenAsRgb) {
  TempDir dir;
  const Film film = test_film();
  const std::string path = dir.file("alpha.hdr");
  EXPECT_EQ(write_image(film, path, true), "");
  const Image img = read_image(path);
  ASSERT_TRUE(img.ok);
  EXPECT_EQ(img.channels, 3);
  EXPECT_EQ(dir.entries(), std::set<std::string>{"alpha.hdr"});
}

TEST(image_output_write_image, RepeatedWritesLeaveOnlyTheImages) {
  TempDir dir;
  const Film film = test_film();
  for (int round = 0; round < 3; ++round)
    for (const char* name : {"a.exr", "a.png", "a.tif", "a.jpg", "a.hdr"})
      ASSERT_EQ(write_image(film, dir.file(name), round % 2 == 0 && std::string(name) != "a.hdr"), "") << name;
  EXPECT_EQ(dir.entries(), (std::set<std::string>{"a.exr", "a.png", "a.tif", "a.jpg", "a.hdr"}));
}

TEST(image_output_write_image, SameFilmGivesTheSameBytes) {
  TempDir dir;
  const Film film = test_film();
  for (const char* ext : {".exr", ".png"}) {
    ASSERT_EQ(write_image(film, dir.file(std::string("x") + ext), true), "");
    ASSERT_EQ(write_image(film, dir.file(std::string("y") + ext), true), "");
    EXPECT_EQ(file_bytes(dir.file(std::string("x") + ext)), file_bytes(dir.file(std::string("y") + ext))) << ext;
  }
}

}  // namespace
