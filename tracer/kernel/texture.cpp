// Texture images: bilinear lookups and the memory a decode needs (they are read in texture_load.cpp).
#include "tracer/kernel/texture.h"

#include <algorithm>
#include <cmath>

namespace tracer {

uint64_t texture_decode_bytes(long long texels, int channels, int native_texel_bytes) {
  // The float texels OpenImageIO converts into (up to 3 channels), the
  // linear RGB kept, and one whole image in the file's own format, which
  // some readers (PNG) hold while decoding: an upper bound, 15-30 % above
  // the peaks measured (see texture.h).
  const int kept = std::clamp(channels, 1, 3);
  return uint64_t(texels) * (uint64_t(4 * kept) + 12u + uint64_t(std::max(native_texel_bytes, 0)));
}

glm::vec2 latlong_uv(const glm::vec3& d) {
  constexpr float kPi = 3.14159265358979f;
  return {0.5f + std::atan2(d.x, -d.z) / (2.0f * kPi), 0.5f + std::asin(std::clamp(d.y, -1.0f, 1.0f)) / kPi};
}

Texture::Texture(int width, int height, std::vector<glm::vec3> texels)
    : width_(width), height_(height), texels_(std::move(texels)) {}

glm::vec3 Texture::sample(glm::vec2 uv) const {
  if (!std::isfinite(uv.x) || !std::isfinite(uv.y) || std::abs(uv.x) > 1e6f || std::abs(uv.y) > 1e6f) uv = glm::vec2(0);
  // Texel centres at (i + 0.5) / width; rows stored top first, v upward.
  const float x = (uv.x - std::floor(uv.x)) * float(width_) - 0.5f;
  const float y = (1.0f - (uv.y - std::floor(uv.y))) * float(height_) - 0.5f;
  const float fx = std::floor(x), fy = std::floor(y);
  const float ax = x - fx, ay = y - fy;
  // int(fx) lies in [-1, width] (the fraction above may round up to 1), so
  // one step wraps it: the same as ((i % n) + n) % n without its divisions,
  // which cost a fifth of an environment-lit render.
  auto wrap = [](int i, int n) { return i < 0 ? i + n : i >= n ? i - n : i; };
  const int x0 = wrap(int(fx), width_), x1 = wrap(int(fx) + 1, width_);
  const int y0 = wrap(int(fy), height_), y1 = wrap(int(fy) + 1, height_);
  auto at = [&](int xi, int yi) { return texels_[size_t(yi) * size_t(width_) + size_t(xi)]; };
  return (at(x0, y0) * (1 - ax) + at(x1, y0) * ax) * (1 - ay) + (at(x0, y1) * (1 - ax) + at(x1, y1) * ax) * ay;
}

}  // namespace tracer
