// The EXR layers: AOV names, their channels, and the lossless compressions.
#include "tracer/output/exr_layers.h"

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <type_traits>
#include <sstream>

#include <Imath/half.h>

#include "tracer/output/cryptomatte.h"

namespace tracer {

const std::vector<std::string> kAovNames = {"Z",      "N",       "P",           "albedo",     "AO",
                                            "shadow", "jointId", "CryptoJoint", "CryptoLimb", "samples"};

std::string parse_aov_list(const std::string& text, std::vector<std::string>& out) {
  out.clear();
  std::stringstream ss(text);
  std::string name;
  while (std::getline(ss, name, ',')) {
    if (name == "all") {
      // Every compositing layer; "samples" (a render statistic) only when named.
      for (const std::string& n : kAovNames)
        if (n != "samples" && std::find(out.begin(), out.end(), n) == out.end()) out.push_back(n);
      continue;
    }
    if (name == "none" || name.empty()) continue;
    if (std::find(kAovNames.begin(), kAovNames.end(), name) == kAovNames.end()) {
      std::string known;
      for (const std::string& n : kAovNames) known += (known.empty() ? "" : ", ") + n;
      return "--aov expects a comma-separated list of " + known + " (or all, none), found '" + name + "'";
    }
    if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
  }
  return {};
}

bool is_exr_compression(const std::string& name) {
  const std::string base = name.substr(0, name.find(':'));  // "dwaa:45" carries a level
  for (const char* n : {"none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab", "htj2k"})
    if (base == n) return true;
  return false;
}

bool is_lossless_exr_compression(const std::string& name) {
  return name == "none" || name == "rle" || name == "zips" || name == "zip" || name == "piz";
}

ExrDate exr_date(std::time_t now) {
  std::tm tm{};
  ExrDate d;
  const char* env = std::getenv("SOURCE_DATE_EPOCH");
  char* end = nullptr;
  const long long fixed = env ? std::strtoll(env, &end, 10) : 0;
  if (env && *env && end && *end == '\0') {
    const std::time_t t = static_cast<std::time_t>(fixed);
    gmtime_r(&t, &tm);
  } else {
    localtime_r(&now, &tm);
    d.utc_offset = float(-tm.tm_gmtoff);
  }
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y:%m:%d %H:%M:%S", &tm);
  d.cap_date = buf;
  return d;
}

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
