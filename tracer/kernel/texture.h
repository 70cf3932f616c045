// Texture images for the skinned mesh and the environment, read through OpenImageIO (in the media module).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace tracer {

// An RGB image in linear floats, sampled bilinearly with wrap-around.
// Texture coordinates follow OpenGL and Blender: (0, 0) is the image's
// bottom-left corner, v grows upward.
class Texture {
 public:
  // Reads the finest level of the first image in `path` through OpenImageIO
  // (any format it reads, tiled or MIP-mapped). 8- and 16-bit images are
  // taken as sRGB-encoded and linearized, float and half ones (and any
  // tagged linear) as linear already. A grey image gives grey, alpha is
  // ignored. What is not a regular file (a FIFO, /dev/zero) is refused
  // before OpenImageIO sees it, and an image whose decoding would need more
  // than `max_memory` bytes (texture_decode_bytes, from the header) before
  // any texel is decoded. On failure returns null and sets `error` to what
  // is wrong, never naming the file (OpenImageIO's own mentions of it read
  // "the file"): the caller names it once, where it was given.
  static std::unique_ptr<Texture> load(const std::string& path, uint64_t max_memory, std::string& error);

  // Builds one from linear RGB texels, rows top to bottom (for tests).
  Texture(int width, int height, std::vector<glm::vec3> texels);

  // The colour at texture coordinate `uv` (any real values: the image repeats).
  glm::vec3 sample(glm::vec2 uv) const;

  int width() const { return width_; }
  int height() const { return height_; }
  // The texel at column x, row y (rows top to bottom), both in range.
  const glm::vec3& texel(int x, int y) const { return texels_[size_t(y) * size_t(width_) + size_t(x)]; }

 private:
  int width_;
  int height_;
  std::vector<glm::vec3> texels_;
};

// The latitude-longitude (equirectangular) coordinate of unit direction
// `d`: u = 0.5 + atan2(x, −z) / 2π (−z, the front camera's view, in the
// middle), v = 0.5 + asin(y) / π (the zenith on the top row).
glm::vec2 latlong_uv(const glm::vec3& d);

// The bytes loading a `texels`-texel image of `channels` channels, each
// texel `native_texel_bytes` in the file's own format, takes at its peak: 4
// per float channel read (up to 3), 12 for the RGB kept, and one whole image
// in the file's format (PNG's reader holds one while decoding). Measured
// (peak resident size less a render without the image, 4096x4096): 23.4
// bytes per texel for RGB and RGBA 8-bit PNGs and a half-float RGB EXR,
// against 27, 28 and 30 estimated.
uint64_t texture_decode_bytes(long long texels, int channels, int native_texel_bytes);

// The largest texture loaded, in texels (a 16384×16384 image): past it the
// texture is refused with a warning rather than filling memory.
constexpr long long kMaxTextureTexels = 16384LL * 16384LL;

}  // namespace tracer
