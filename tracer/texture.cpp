#include "tracer/texture.h"

#include <algorithm>
#include <cmath>

#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>

namespace tracer {
namespace {

float srgb_to_linear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

// The process's shared texture system, never destroyed: destroying a
// private one (create(false)) trips AddressSanitizer's new-delete size
// check inside OpenImageIO 2.4 (it deletes its implementation through the
// base type), and the shared one costs nothing until used.
OIIO::TextureSystem* texture_system() {
  static OIIO::TextureSystem* ts = OIIO::TextureSystem::create(true);
  return ts;
}

// Drops the file from the texture cache on every path out of load(): the
// texels are copied out, and a file changed on disk must be read afresh.
struct TextureSystemRef {
  OIIO::TextureSystem* ts = texture_system();
  OIIO::ustring name;
  ~TextureSystemRef() {
    if (!name.empty()) ts->invalidate(name, true);
  }
};

}  // namespace

std::unique_ptr<Texture> Texture::load(const std::string& path, std::string& error) {
  TextureSystemRef ref;
  const OIIO::ustring name(path);
  ref.name = name;
  const OIIO::ImageSpec* spec = ref.ts->imagespec(name);
  if (!spec) {
    error = ref.ts->geterror();
    if (error.empty()) error = "cannot read '" + path + "'";
    return nullptr;
  }
  const long long texels = (long long)spec->width * spec->height;
  if (spec->width < 1 || spec->height < 1 || spec->nchannels < 1 || texels > kMaxTextureTexels) {
    error = "'" + path + "' is " + std::to_string(spec->width) + "x" + std::to_string(spec->height) +
            " texels; expected 1 to 16384x16384";
    return nullptr;
  }
  const int w = spec->width, h = spec->height;
  const int channels = std::min(spec->nchannels, 3);
  const std::string space = spec->get_string_attribute("oiio:ColorSpace");
  const bool linear = spec->format.basetype == OIIO::TypeDesc::FLOAT ||
                      spec->format.basetype == OIIO::TypeDesc::HALF || space == "Linear" || space == "linear";
  std::vector<float> raw(size_t(texels) * size_t(channels));
  OIIO::TextureOpt opt;
  if (!ref.ts->get_texels(name, opt, 0, spec->x, spec->x + w, spec->y, spec->y + h, spec->z, spec->z + 1, 0, channels,
                          OIIO::TypeDesc::FLOAT, raw.data())) {
    error = ref.ts->geterror();
    if (error.empty()) error = "cannot read the texels of '" + path + "'";
    return nullptr;
  }
  std::vector<glm::vec3> rgb(static_cast<size_t>(texels));
  for (size_t i = 0; i < rgb.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      float v = raw[i * size_t(channels) + size_t(std::min(c, channels - 1))];
      if (!std::isfinite(v)) v = 0;
      rgb[i][c] = linear ? std::max(v, 0.0f) : srgb_to_linear(std::clamp(v, 0.0f, 1.0f));
    }
  }
  return std::make_unique<Texture>(w, h, std::move(rgb));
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
  auto wrap = [](int i, int n) { return ((i % n) + n) % n; };
  const int x0 = wrap(int(fx), width_), x1 = wrap(int(fx) + 1, width_);
  const int y0 = wrap(int(fy), height_), y1 = wrap(int(fy) + 1, height_);
  auto at = [&](int xi, int yi) { return texels_[size_t(yi) * size_t(width_) + size_t(xi)]; };
  return (at(x0, y0) * (1 - ax) + at(x1, y0) * ax) * (1 - ay) + (at(x0, y1) * (1 - ax) + at(x1, y1) * ax) * ay;
}

}  // namespace tracer
