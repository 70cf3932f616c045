#include "tracer/exr_layers.h"

#include <algorithm>
#include <functional>
#include <sstream>

#include "tracer/cryptomatte.h"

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

void make_exr(const Film& film, const ExrOptions& o, OIIO::ImageSpec& spec, std::vector<float>& pixels) {
  const size_t n = size_t(film.width) * size_t(film.height);
  auto wants = [&](const char* layer) {
    return film.has_aovs() && std::find(o.aovs.begin(), o.aovs.end(), layer) != o.aovs.end();
  };
  // Each channel: its name, whether it is half, and how to read it from the film.
  struct Channel {
    std::string name;
    bool half;
    std::function<float(size_t)> value;
  };
  std::vector<Channel> channels;
  const bool beauty_half = !o.full_float;
  for (int c = 0; c < 4; ++c)
    channels.push_back({std::string(1, "RGBA"[c]), beauty_half, [&film, c](size_t i) { return film.rgba[i][c]; }});
  if (wants("Z")) channels.push_back({"Z", false, [&](size_t i) { return film.depth[i]; }});
  auto vec3_layer = [&](const char* layer, const char* axes, const std::vector<glm::vec3>& v) {
    for (int c = 0; c < 3; ++c)
      channels.push_back({std::string(layer) + "." + axes[c], false, [&v, c](size_t i) { return v[i][c]; }});
  };
  if (wants("N")) vec3_layer("N", "XYZ", film.normal);
  if (wants("P")) vec3_layer("P", "XYZ", film.position);
  if (wants("albedo")) vec3_layer("albedo", "RGB", film.albedo);
  if (wants("AO")) channels.push_back({"AO", false, [&](size_t i) { return film.occlusion[i]; }});
  if (wants("shadow")) channels.push_back({"shadow.Y", false, [&](size_t i) { return film.shadow[i]; }});
  if (wants("jointId")) channels.push_back({"jointId", false, [&](size_t i) { return film.joint_id[i]; }});
  if (wants("samples") && !film.samples.empty())
    channels.push_back({"samples", false, [&](size_t i) { return film.samples[i]; }});
  for (int key = 0; key < 2; ++key) {
    const std::string layer = kCryptoLayerNames[key];
    if (!wants(layer.c_str())) continue;
    // Layer k holds ranks 2k and 2k+1 as (id, coverage, id, coverage).
    for (int k = 0; k < kCryptoRanks / 2; ++k) {
      const std::string prefix = layer + (k < 10 ? "0" : "") + std::to_string(k) + ".";
      for (int c = 0; c < 4; ++c) {
        const int rank = 2 * k + c / 2;
        const bool id = c % 2 == 0;
        channels.push_back({prefix + "RGBA"[c], false, [&film, key, rank, id](size_t i) {
                              const CryptoRank& r = film.crypto[key][i * kCryptoRanks + size_t(rank)];
                              return id ? r.id : r.coverage;
                            }});
      }
    }
    const std::string meta = "cryptomatte/" + crypto_key(layer) + "/";
    spec.attribute(meta + "name", layer);
    spec.attribute(meta + "hash", "MurmurHash3_32");
    spec.attribute(meta + "conversion", "uint32_to_float32");
    spec.attribute(meta + "manifest", crypto_manifest(o.crypto_names[key]));
  }

  const int nch = int(channels.size());
  OIIO::ImageSpec s(film.width, film.height, nch, OIIO::TypeDesc::FLOAT);
  s.extra_attribs = spec.extra_attribs;
  s.channelnames.clear();
  s.channelformats.clear();
  for (const Channel& ch : channels) {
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

  pixels.resize(n * size_t(nch));
  for (size_t i = 0; i < n; ++i)
    for (int c = 0; c < nch; ++c) pixels[i * size_t(nch) + size_t(c)] = channels[size_t(c)].value(i);
}

}  // namespace tracer
