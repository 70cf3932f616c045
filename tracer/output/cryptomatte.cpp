// Cryptomatte: MurmurHash3 IDs as floats, manifests, joint and limb names.
#include "tracer/output/cryptomatte.h"

#include "tracer/output/json_text.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>

namespace tracer {
namespace {

std::string hex8(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%08x", v);
  return buf;
}

}  // namespace

float crypto_id_float(uint32_t hash) {
  const uint32_t mantissa = hash & ((1u << 23) - 1);
  const uint32_t exponent = std::clamp((hash >> 23) & 0xFFu, 1u, 254u);
  const uint32_t bits = (hash & 0x80000000u) | (exponent << 23) | mantissa;
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

float crypto_id(const std::string& name) { return crypto_id_float(murmur3_32(name)); }

uint32_t crypto_id_bits(float id) {
  uint32_t bits;
  std::memcpy(&bits, &id, sizeof bits);
  return bits;
}

// Psyop's reference implementations (Nuke, Arnold) take the digits of the
// float-converted ID, which differs from the raw hash only when the exponent
// had to be fixed.
std::string crypto_key(const std::string& layer_name) { return hex8(crypto_id_bits(crypto_id(layer_name))).substr(0, 7); }

std::string crypto_manifest(const std::vector<std::string>& names) {
  std::map<std::string, uint32_t> unique;  // sorted: the manifest is deterministic
  for (const std::string& n : names) unique.emplace(n, crypto_id_bits(crypto_id(n)));
  std::string out = "{";
  for (const auto& [name, bits] : unique) {
    if (out.size() > 1) out += ",";
    out += json_string(name) + ":\"" + hex8(bits) + "\"";
  }
  return out + "}";
}

std::vector<std::string> crypto_joint_names(const skel::Skeleton& skeleton) {
  std::map<std::string, int> uses;
  for (const skel::Joint& j : skeleton.joints) ++uses[j.name];
  // A name that ends in "#" and digits reads as one this function made.
  auto reads_as_indexed = [](const std::string& name) {
    const size_t hash = name.rfind('#');
    return hash != std::string::npos && hash + 1 < name.size() &&
           name.find_first_not_of("0123456789", hash + 1) == std::string::npos;
  };
  std::vector<std::string> out;
  out.reserve(skeleton.joints.size());
  for (size_t i = 0; i < skeleton.joints.size(); ++i) {
    const std::string& name = skeleton.joints[i].name;
    const bool keep = uses[name] == 1 && name != kCryptoGroundName && !reads_as_indexed(name);
    out.push_back(keep ? name : name + "#" + std::to_string(i));
  }
  return out;
}

std::vector<std::string> limb_names(const skel::Skeleton& skeleton) {
  const std::vector<int> start = skel::limb_starts(skeleton);
  const std::vector<std::string> names = crypto_joint_names(skeleton);
  std::vector<std::string> limb(start.size());
  for (size_t i = 0; i < start.size(); ++i) limb[i] = names[size_t(start[i])];
  return limb;
}

}  // namespace tracer
