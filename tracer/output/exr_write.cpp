// A film's EXR channels and header for OpenImageIO, written in bands of rows (in the media module).
#include "tracer/output/exr_write.h"

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <memory>
#include <type_traits>

#include <Imath/half.h>

#include "tracer/output/cryptomatte.h"

namespace tracer {

std::vector<ExrChannel> make_exr(const Film& film, const ExrOptions& o, OIIO::ImageSpec& spec) {
  auto wants = [&](const char* layer) {
    return film.has_aovs() && std::find(o.aovs.begin(), o.aovs.end(), layer) != o.aovs.end();
  };
  std::vector<ExrChannel> channels;
  // The float `offset` bytes into each element of `v`.
  auto add = [&](std::string name, bool half, const auto& v, size_t offset) {
    using Element = typename std::decay_t<decltype(v)>::value_type;
    channels.push_back({std::move(name), half, reinterpret_cast<const std::byte*>(v.data()) + offset, sizeof(Element)});
  };
  for (int c = 0; c < 4; ++c) add(std::string(1, "RGBA"[c]), !o.full_float, film.rgba, size_t(c) * sizeof(float));
  if (wants("Z")) add("Z", false, film.depth, 0);
  auto vec3_layer = [&](const char* layer, const char* axes, const std::vector<glm::vec3>& v) {
    for (int c = 0; c < 3; ++c) add(std::string(layer) + "." + axes[c], false, v, size_t(c) * sizeof(float));
  };
  if (wants("N")) vec3_layer("N", "XYZ", film.normal);
  if (wants("P")) vec3_layer("P", "XYZ", film.position);
  if (wants("albedo")) vec3_layer("albedo", "RGB", film.albedo);
  // A one-channel layer is "layer.C" too: Blender's multilayer reader drops
  // a bare "AO" ("unknown channel token"), Nuke files it under "other".
  // Y for a grey fraction (OpenEXR's luminance); X for a number, as
  // Blender's own IndexOB.X.
  if (wants("AO")) add("AO.Y", false, film.occlusion, 0);
  if (wants("shadow")) add("shadow.Y", false, film.shadow, 0);
  if (wants("jointId")) add("jointId.X", false, film.joint_id, 0);
  if (wants("samples") && !film.samples.empty()) add("samples.X", false, film.samples, 0);
  // A denoised film: the beauty above is the filter's, the colour as
  // rendered and the variance it went by are kept for the compositor.
  if (!film.noisy.empty())
    for (int c = 0; c < 3; ++c)
      add(std::string("noisy.") + "RGB"[c], !o.full_float, film.noisy, size_t(c) * sizeof(float));
  if (!film.variance.empty()) add("variance.Y", false, film.variance, 0);
  for (int key = 0; key < 2; ++key) {
    const std::string layer = kCryptoLayerNames[key];
    if (!wants(layer.c_str())) continue;
    // Layer k holds ranks 2k and 2k+1 as (id, coverage, id, coverage).
    for (int k = 0; k < kCryptoRanks / 2; ++k) {
      const std::string prefix = layer + (k < 10 ? "0" : "") + std::to_string(k) + ".";
      for (int c = 0; c < 4; ++c) {
        const size_t rank = size_t(2 * k + c / 2);
        const size_t field = c % 2 == 0 ? offsetof(CryptoRank, id) : offsetof(CryptoRank, coverage);
        const std::byte* first = reinterpret_cast<const std::byte*>(film.crypto[key].data());
        channels.push_back({prefix + "RGBA"[c], false, first + rank * sizeof(CryptoRank) + field,
                            kCryptoRanks * sizeof(CryptoRank)});
      }
    }
    const std::string meta = "cryptomatte/" + crypto_key(layer) + "/";
    spec.attribute(meta + "name", layer);
    spec.attribute(meta + "hash", "MurmurHash3_32");
    spec.attribute(meta + "conversion", "uint32_to_float32");
    spec.attribute(meta + "manifest", crypto_manifest(o.crypto_names[key]));
  }

  OIIO::ImageSpec s(film.width, film.height, int(channels.size()), OIIO::TypeDesc::FLOAT);
  s.extra_attribs = spec.extra_attribs;
  s.channelnames.clear();
  s.channelformats.clear();
  for (const ExrChannel& ch : channels) {
    s.channelnames.push_back(ch.name);
    s.channelformats.push_back(ch.half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
  }
  s.alpha_channel = 3;
  s.z_channel = wants("Z") ? 4 : -1;
  s.attribute("compression", o.compression);
  for (const auto& [k, v] : o.strings) s.attribute(k, v);
  for (const auto& [k, v] : o.floats) s.attribute(k, v);
  for (const auto& [k, m] : o.matrices) s.attribute(k, OIIO::TypeMatrix44, m.data());
  spec = s;
  return channels;
}

namespace {

// Rows [y0, y1) into `out` in the file's layout (OpenImageIO's TypeUnknown:
// each pixel's channels in order, as half or float).
void fill_exr_rows(const std::vector<ExrChannel>& channels, int width, int y0, int y1, std::byte* out) {
  for (size_t i = size_t(y0) * size_t(width); i < size_t(y1) * size_t(width); ++i) {
    for (const ExrChannel& ch : channels) {
      float v;
      std::memcpy(&v, ch.base + i * ch.stride, sizeof v);
      if (ch.half) {
        const Imath::half h(v);
        const uint16_t bits = h.bits();
        std::memcpy(out, &bits, sizeof bits);
        out += sizeof bits;
      } else {
        std::memcpy(out, &v, sizeof v);
        out += sizeof v;
      }
    }
  }
}

}  // namespace

bool write_exr_pixels(OIIO::ImageOutput& out, const OIIO::ImageSpec& spec, const std::vector<ExrChannel>& channels) {
  // Memory stays a band's (about 16 MB), not a second film: with every
  // layer a pixel has 41 channels. A band is whole 32-row blocks (ZIP, PIZ,
  // B44 compress 16 or 32 rows together), so OpenEXR still compresses
  // several blocks at once on its threads.
  const size_t row_bytes = spec.scanline_bytes(true);
  const int rows = std::max(32, int((size_t(16) << 20) / std::max<size_t>(row_bytes, 1)) / 32 * 32);
  std::unique_ptr<std::byte[]> band(new std::byte[row_bytes * size_t(std::min(rows, spec.height))]);
  for (int y0 = 0; y0 < spec.height; y0 += rows) {
    const int y1 = std::min(spec.height, y0 + rows);
    fill_exr_rows(channels, spec.width, y0, y1, band.get());
    if (!out.write_scanlines(y0, y1, 0, OIIO::TypeUnknown, band.get())) return false;
  }
  return true;
}

}  // namespace tracer
