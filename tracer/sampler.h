// Deterministic sample patterns: every number comes from (seed, pixel, sample, dimension).
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>

#include "tracer/hash.h"

namespace tracer {

// The first `count` points of the 2-D Sobol sequence (van der Corput in x,
// Sobol's second dimension in y) as 32-bit fixed point. It is a (0,2)-
// sequence: for a power-of-two count every elementary interval of that area
// (count strata in x, in y, and every 2^a × 2^b grid in between) holds
// exactly one point; other counts are a prefix of it.
struct SobolTable {
  explicit SobolTable(uint32_t count);
  uint32_t count;
  std::vector<uint32_t> x, y;
};

// How one pixel draws its points of one sample dimension: a random digit
// scramble (XOR of the fixed-point coordinates, which keeps every elementary
// interval's point count) and a rotation of the sample index (so the
// dimensions of one pixel are not paired alike).
struct Scramble {
  uint32_t x_mask = 0;
  uint32_t y_mask = 0;
  uint32_t offset = 0;
};

// The sample dimensions a camera path uses; each gets its own scramble.
// kDimTime is drawn only with motion blur, kDimLayer only where the skin is
// drawn over the boxes (which of the two a sample sees).
enum SampleDim : uint32_t { kDimPixel = 0, kDimSun = 1, kDimSky = 2, kDimTime = 3, kDimLayer = 4, kDimCount = 5 };

// The scramble of dimension `dim` at `pixel` for a render seeded with `seed`.
Scramble scramble_for(uint32_t seed, uint32_t pixel, uint32_t dim, uint32_t count);

// Sample `index` (< table.count) of a scrambled pattern, in [0, 1)².
inline glm::vec2 sample_2d(const SobolTable& table, const Scramble& s, uint32_t index) {
  uint32_t i = index + s.offset;
  if (i >= table.count) i -= table.count;
  constexpr float kScale = 1.0f / 16777216.0f;  // 24 bits: exact in a float, below 1
  return {float((table.x[i] ^ s.x_mask) >> 8) * kScale, float((table.y[i] ^ s.y_mask) >> 8) * kScale};
}

// Maps u in [0,1) to an offset in [-1, 1] distributed as the tent filter of
// radius 1 pixel (filter importance sampling: every sample has weight 1).
float tent_offset(float u);

}  // namespace tracer
