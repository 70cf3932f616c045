// 32-bit hashes: MurmurHash3 for names (Cryptomatte) and for seeding sample patterns.
#pragma once

#include <cstdint>
#include <string>

namespace tracer {

// MurmurHash3_x86_32 of `bytes` with `seed`.
uint32_t murmur3_32(const std::string& bytes, uint32_t seed = 0);

namespace murmur3 {

constexpr uint32_t rotl(uint32_t x, int r) { return (x << r) | (x >> (32 - r)); }

// One 4-byte block into the running hash.
constexpr uint32_t mix_block(uint32_t h, uint32_t k) {
  k *= 0xcc9e2d51u;
  k = rotl(k, 15);
  k *= 0x1b873593u;
  h ^= k;
  h = rotl(h, 13);
  return h * 5u + 0xe6546b64u;
}

// The final avalanche, given the input length in bytes.
constexpr uint32_t finalize(uint32_t h, uint32_t length) {
  h ^= length;
  h ^= h >> 16;
  h *= 0x85ebca6bu;
  h ^= h >> 13;
  h *= 0xc2b2ae35u;
  h ^= h >> 16;
  return h;
}

}  // namespace murmur3

// A well-mixed hash of up to four words: MurmurHash3 of their 16 bytes
// (built without them). Inline, so that lane loops of it vectorise.
constexpr uint32_t hash_words(uint32_t a, uint32_t b = 0, uint32_t c = 0, uint32_t d = 0) {
  uint32_t h = 0x9747b28cu;
  h = murmur3::mix_block(h, a);
  h = murmur3::mix_block(h, b);
  h = murmur3::mix_block(h, c);
  h = murmur3::mix_block(h, d);
  return murmur3::finalize(h, 16);
}

}  // namespace tracer
