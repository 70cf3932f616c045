// MurmurHash3 (32-bit) for names and for seeding sample patterns.
#include "tracer/kernel/hash.h"

namespace tracer {

using murmur3::finalize;
using murmur3::mix_block;
using murmur3::rotl;

uint32_t murmur3_32(const std::string& bytes, uint32_t seed) {
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  const size_t n = bytes.size();
  uint32_t h = seed;
  size_t i = 0;
  for (; i + 4 <= n; i += 4)  // little-endian blocks, as on x86
    h = mix_block(h, uint32_t(data[i]) | uint32_t(data[i + 1]) << 8 | uint32_t(data[i + 2]) << 16 |
                         uint32_t(data[i + 3]) << 24);
  uint32_t k = 0;
  switch (n & 3) {
    case 3: k ^= uint32_t(data[i + 2]) << 16; [[fallthrough]];
    case 2: k ^= uint32_t(data[i + 1]) << 8; [[fallthrough]];
    case 1:
      k ^= uint32_t(data[i]);
      k *= 0xcc9e2d51u;
      k = rotl(k, 15);
      k *= 0x1b873593u;
      h ^= k;
  }
  return finalize(h, uint32_t(n));
}

}  // namespace tracer
