// Texture images for the skinned mesh, read through OpenImageIO's texture system.
#pragma once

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
  // Reads the finest level of `path` through an OpenImageIO TextureSystem
  // (so any format OpenImageIO reads, tiled or MIP-mapped, works). 8- and
  // 16-bit images are taken as sRGB-encoded and linearized, float and half
  // ones (and any tagged linear) as linear already. A grey image gives
  // grey, alpha is ignored. On failure returns null and sets `error`.
  static std::unique_ptr<Texture> load(const std::string& path, std::string& error);

  // Builds one from linear RGB texels, rows top to bottom (for tests).
  Texture(int width, int height, std::vector<glm::vec3> texels);

  // The colour at texture coordinate `uv` (any real values: the image repeats).
  glm::vec3 sample(glm::vec2 uv) const;

  int width() const { return width_; }
  int height() const { return height_; }

 private:
  int width_;
  int height_;
  std::vector<glm::vec3> texels_;
};

// The latitude-longitude (equirectangular) coordinate of unit direction
// `d`: u = 0.5 + atan2(x, −z) / 2π (−z, the front camera's view, in the
// middle), v = 0.5 + asin(y) / π (the zenith on the top row).
glm::vec2 latlong_uv(const glm::vec3& d);

// The largest texture loaded, in texels (a 16384×16384 image): past it the
// texture is refused with a warning rather than filling memory.
constexpr long long kMaxTextureTexels = 16384LL * 16384LL;

}  // namespace tracer
