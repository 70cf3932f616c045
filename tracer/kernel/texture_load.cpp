// Texture images read through OpenImageIO, with a memory check before decoding (in the media module).
#include "tracer/kernel/texture.h"

#include <algorithm>
#include <cmath>

#include <OpenImageIO/imageio.h>

#include "skel/input_file.h"

namespace tracer {
namespace {

float srgb_to_linear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

// OpenImageIO's message, on one line (its readers may give several).
std::string one_line(std::string message) {
  while (!message.empty() && message.back() == '\n') message.pop_back();
  for (size_t p; (p = message.find('\n')) != std::string::npos;) message.replace(p, 1, "; ");
  return message;
}

// `message` with every mention of `path` (quoted or bare) said as "the
// file": the caller names the file once, at the start of its line.
std::string without_path(std::string message, const std::string& path) {
  if (path.empty()) return message;
  for (const std::string& form : {"\"" + path + "\"", "'" + path + "'", path})
    for (size_t p = 0; (p = message.find(form, p)) != std::string::npos; p += 8)  // past "the file"
      message.replace(p, form.size(), "the file");
  return message;
}

}  // namespace

std::unique_ptr<Texture> Texture::load(const std::string& path, uint64_t max_memory, std::string& error) {
  // OpenImageIO only ever sees a regular file: a FIFO would block its open
  // and /dev/zero would keep its format probing reading forever.
  {
    skel::Diagnostics diag;
    if (!skel::InputFile::open(path, diag)) {
      error = diag.errors.empty() ? "cannot open file" : diag.errors.front().message;
      return nullptr;
    }
  }
  // Opening reads the header only: the size is checked before any texel is decoded.
  std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path);
  if (!in) {
    error = without_path(one_line(OIIO::geterror()), path);
    if (error.empty()) error = "cannot read it";
    return nullptr;
  }
  const OIIO::ImageSpec spec = in->spec();
  const long long texels = (long long)spec.width * spec.height;
  if (spec.width < 1 || spec.height < 1 || spec.nchannels < 1 || texels > kMaxTextureTexels) {
    error = "the image is " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
            " texels; expected 1 to 16384x16384";
    return nullptr;
  }
  const int w = spec.width, h = spec.height;
  const int channels = std::min(spec.nchannels, 3);
  if (const uint64_t need = texture_decode_bytes(texels, spec.nchannels, int(spec.pixel_bytes(true)));
      need > max_memory) {
    error = "the image is " + std::to_string(w) + "x" + std::to_string(h) + " texels and needs about " +
            std::to_string(need >> 20) + " MiB to decode, more than the memory limit (--max-memory) of " +
            std::to_string(max_memory >> 20) + " MiB";
    return nullptr;
  }
  const std::string space = spec.get_string_attribute("oiio:ColorSpace");
  const bool linear = spec.format.basetype == OIIO::TypeDesc::FLOAT ||
                      spec.format.basetype == OIIO::TypeDesc::HALF || space == "Linear" || space == "linear";
  std::vector<float> raw(size_t(texels) * size_t(channels));
  // The first subimage's finest level, as floats (8- and 16-bit scaled to [0, 1]).
  if (!in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, raw.data())) {
    error = without_path(one_line(in->geterror()), path);
    if (error.empty()) error = "cannot read its texels";
    return nullptr;
  }
  in->close();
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

}  // namespace tracer
