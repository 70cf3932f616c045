// The film a render writes: linear, premultiplied RGBA per pixel, and the AOVs.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace tracer {

// Cryptomatte ranks kept per pixel (three EXR layers of two ranks each).
constexpr int kCryptoRanks = 6;

// What `joint_id` holds where the centre ray hits no joint.
constexpr float kIdBackground = -1.0f;
constexpr float kIdGround = -2.0f;
// What `depth` holds where the centre ray hits nothing (Blender's convention).
constexpr float kDepthBackground = 1e10f;

// One Cryptomatte rank: the ID (a hash as float bits) and its coverage.
struct CryptoRank {
  float id = 0.0f;
  float coverage = 0.0f;
};

// Pixels row by row from the top-left. Colour is linear and premultiplied
// by alpha (alpha = fraction of the pixel covered by geometry). The AOV
// vectors are empty unless the render asked for them.
struct Film {
  int width = 0;
  int height = 0;
  std::vector<glm::vec4> rgba = {};

  // Data layers from one unfiltered ray through each pixel's centre.
  std::vector<float> depth = {};          // planar: distance along the view axis
  std::vector<glm::vec3> normal = {};     // world space, facing the camera; 0 on a miss
  std::vector<glm::vec3> position = {};   // world space; 0 on a miss
  std::vector<float> joint_id = {};       // joint index, kIdGround or kIdBackground

  // Filtered layers: means over all samples, like the beauty (so a pixel
  // half covered holds half the value).
  std::vector<glm::vec3> albedo = {};
  std::vector<float> occlusion = {};  // sky visibility at the hit (1 unoccluded)
  std::vector<float> shadow = {};     // fraction of the ground's light the skeleton blocks

  // Cryptomatte per key (0: joint names, 1: limbs), kCryptoRanks per pixel,
  // ranked by coverage; the coverages of a pixel sum to its alpha.
  std::vector<CryptoRank> crypto[2] = {};

  // Samples each pixel took (with AOVs, adaptive sampling or variance; else empty).
  std::vector<float> samples = {};
  // The mean over a pixel's samples of their luminance squared (Rec. 709
  // weights), with RenderSettings::variance; with `samples` and the
  // colour's luminance it gives the variance of the mean (variance_of_mean).
  std::vector<float> lum_sq = {};
  // The sum of the colour (RGB) of each pixel's first `half_count` samples
  // (with RenderSettings::variance, not adaptive): the two halves of a
  // Sobol sequence are each well spread, so their difference measures the
  // error of the mean as it is, where the samples' spread (lum_sq)
  // overstates it: stratified points converge faster than independent ones.
  std::vector<glm::vec3> rgb_half = {};
  uint32_t half_count = 0;
  // With edge refinement (RenderSettings::edge_spp): the samples every
  // pixel took; the band's pixels took more. 0 without.
  uint32_t base_samples = 0;

  // Filled by denoise_film: the colour as rendered (rgba then holds the
  // denoised colour) and the variance of each pixel's mean luminance.
  std::vector<glm::vec4> noisy = {};
  std::vector<float> variance = {};

  bool has_aovs() const { return !depth.empty(); }
  size_t index(int x, int y) const { return size_t(y) * size_t(width) + size_t(x); }
  glm::vec4& at(int x, int y) { return rgba[index(x, y)]; }
  const glm::vec4& at(int x, int y) const { return rgba[index(x, y)]; }
};

}  // namespace tracer
