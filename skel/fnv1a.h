// FNV-1a 64: the hash that names the bytes of an input file in an image's provenance.
#pragma once

#include <cstdint>
#include <string_view>

namespace skel {

// The 64-bit FNV-1a hash of `bytes` (offset basis 14695981039346656037,
// prime 1099511628211); 14695981039346656037 for no bytes.
constexpr uint64_t fnv1a64(std::string_view bytes) {
  uint64_t h = 14695981039346656037ull;
  for (char c : bytes) h = (h ^ uint8_t(c)) * 1099511628211ull;
  return h;
}

}  // namespace skel
