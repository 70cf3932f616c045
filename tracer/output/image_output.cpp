// Image kinds by extension and the display transform (tone curves, sRGB) of display images.
#include "tracer/output/image_output.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace tracer {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
  return ext;
}

ImageKind image_kind_for(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".exr" || ext == ".hdr") return ImageKind::kLinear;
  if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".tif" || ext == ".tiff") return ImageKind::kDisplay;
  return ImageKind::kUnknown;
}

bool parse_tone_map(const std::string& name, ToneMap& out) {
  if (name == "aces") out = ToneMap::kAces;
  else if (name == "filmic") out = ToneMap::kFilmic;
  else if (name == "shoulder") out = ToneMap::kShoulder;
  else if (name == "none") out = ToneMap::kClip;
  else return false;
  return true;
}

float tone_map(float x, ToneMap curve) {
  if (!(x > 0.0f)) return 0.0f;  // negative or NaN
  x = std::min(x, 1e6f);         // every curve is flat there; the rationals would overflow to inf/inf

  switch (curve) {
    case ToneMap::kAces:
      // Narkowicz 2015, "ACES Filmic Tone Mapping Curve", with his 0.6
      // exposure so that scene-linear 1 lands near display 0.8 as in the RRT.
      x *= 0.6f;
      return std::clamp(x * (2.51f * x + 0.03f) / (x * (2.43f * x + 0.59f) + 0.14f), 0.0f, 1.0f);
    case ToneMap::kFilmic: {
      // Hable 2010, with his constants; exposure bias 2, normalized to the white point.
      auto h = [](float v) {
        constexpr float A = 0.15f, B = 0.50f, C = 0.10f, D = 0.20f, E = 0.02f, F = 0.30f;
        return ((v * (A * v + C * B) + D * E) / (v * (A * v + B) + D * F)) - E / F;
      };
      constexpr float kWhite = 11.2f;
      return std::clamp(h(2.0f * x) / h(kWhite), 0.0f, 1.0f);
    }
    case ToneMap::kShoulder: {
      // Identity up to the knee, then an exponential shoulder with slope 1 at
      // the knee that approaches 1: highlights roll off instead of clipping.
      constexpr float kKnee = 0.8f;
      if (x > kKnee) x = kKnee + (1.0f - kKnee) * (1.0f - std::exp(-(x - kKnee) / (1.0f - kKnee)));
      return x;
    }
    case ToneMap::kClip:
      return std::min(x, 1.0f);
  }
  return x;
}

float display_encode(float x, ToneMap curve) {
  x = tone_map(x, curve);
  return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

}  // namespace tracer
